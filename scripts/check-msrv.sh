#!/usr/bin/env bash
# Builds and tests ce150-core at its declared MSRV (`rust-version` in its Cargo.toml) with
# Debian's Rust of exactly that version, as a project depending on it would: the crate as
# `cargo package` makes it, its dependencies resolved afresh by the MSRV-aware resolver (the
# workspace's lock file pins versions that need a newer Rust). Debian's rustc-web, cargo-web and
# libstd-rust-web-dev of that version are unpacked under target/msrv, beside whatever Rust the
# machine has, and the shared libraries they need are installed with apt-get. The fresh
# resolution uses the package registry, or without it the crates earlier runs downloaded.
set -euo pipefail
shopt -s inherit_errexit
cd "$(dirname "$0")/.."
work=$PWD/target/msrv
msrv=$(sed -n 's/^rust-version = "\([0-9.]*\)"$/\1/p' crates/ce150-core/Cargo.toml)
[ -n "$msrv" ] || { echo "msrv: no rust-version in crates/ce150-core/Cargo.toml" >&2; exit 1; }
root=$work/rust-$msrv
export DEBIAN_FRONTEND=noninteractive

debian_version() { # Debian's version string of rustc-web $msrv.x, or nothing
  apt-cache madison rustc-web 2>/dev/null | awk -v v="$msrv" '
    { split($3, a, "+"); n = split(a[1], p, ".") }
    n == 3 && p[1] "." p[2] == v { print $3; exit }'
}

if ! [ -x "$root/usr/bin/cargo" ]; then
  deb=$(debian_version)
  if [ -z "$deb" ]; then
    apt-get update -qq
    deb=$(debian_version)
  fi
  [ -n "$deb" ] || { echo "msrv: Debian has no rustc-web $msrv" >&2; exit 1; }
  echo "msrv: unpacking Debian's Rust $deb"
  series=$(cut -d. -f1,2 <<< "$msrv")
  pkgs=(rustc-web cargo-web libstd-rust-web-dev "libstd-rust-web-$series")
  rm -rf "$work/debs" "$root.partial"
  mkdir -p "$work/debs" "$root.partial"
  # apt-get download warns (on stderr) that it cannot drop privileges into this directory.
  (cd "$work/debs" && apt-get download -qq "${pkgs[@]/%/=$deb}" 2> download.log) ||
    { cat "$work/debs/download.log" >&2; exit 1; }
  # Their other dependencies (first alternative of each, no version): shared libraries, the C
  # linker. Installed as ordinary packages; they do not conflict with another Rust.
  deps=()
  for f in "$work"/debs/*.deb; do
    dpkg-deb -x "$f" "$root.partial"
    while read -r d; do
      case " ${pkgs[*]} " in *" $d "*) ;; *) deps+=("$d") ;; esac
    done < <(dpkg-deb -f "$f" Depends | tr ',' '\n' | sed 's/|.*//; s/(.*)//; s/[[:space:]]//g' | sed '/^$/d')
  done
  missing=()
  for d in $(printf '%s\n' "${deps[@]}" | sort -u); do
    dpkg-query -W -f='${Status}' "$d" 2>/dev/null | grep -q '^install ok installed' || missing+=("$d")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
  mv "$root.partial" "$root"
fi

# rustc finds its standard library beside itself; its driver library needs the search path.
driver=$(ls "$root"/usr/lib/*/librustc_driver-*.so)
export LD_LIBRARY_PATH=${driver%/*}${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
export RUSTC=$root/usr/bin/rustc RUSTDOC=$root/usr/bin/rustdoc
export CARGO_RESOLVER_INCOMPATIBLE_RUST_VERSIONS=fallback
cargo_msrv=$root/usr/bin/cargo
"$RUSTC" -V | grep -q "^rustc $msrv\.0 " || { echo "msrv: $("$RUSTC" -V) is not $msrv" >&2; exit 1; }

echo "msrv: packaging ce150-core"
rm -rf "$work/package"
# The toolchain of the workspace packs it (the MSRV's cargo would have to read the workspace's
# newer lock file); --allow-dirty so that uncommitted work is checked too.
pack() { env -u RUSTC -u RUSTDOC cargo package --quiet -p ce150-core --allow-dirty --no-verify \
  --target-dir "$work/package" "$@"; }
pack || pack --offline # without the registry: what earlier runs cached
crate=$(ls "$work"/package/package/ce150-core-*.crate)
src=$work/package/src
mkdir -p "$src"
# Extracted files carry the archive's fixed date: touch them, or cargo would take a changed crate
# for the one it built last time.
tar -xzmf "$crate" -C "$src"
pkg=$(ls -d "$src"/ce150-core-*)
# Its own workspace (it is unpacked inside this repository's), resolved anew.
rm -f "$pkg/Cargo.lock"
printf '\n[workspace]\n' >> "$pkg/Cargo.toml"

echo "msrv: building and testing ce150-core with $("$RUSTC" -V | cut -d' ' -f1-2)"
(
  cd "$pkg"
  export CARGO_TARGET_DIR=$work/build
  "$cargo_msrv" generate-lockfile --quiet || "$cargo_msrv" generate-lockfile --quiet --offline
  "$cargo_msrv" build --quiet --locked --lib
  "$cargo_msrv" test --quiet --locked
)
versions=$(grep -A1 -E '^name = "(nalgebra|proptest)"$' "$pkg/Cargo.lock" | paste -sd' ' |
  sed 's/name = "\([a-z]*\)" version = "\([^"]*\)"/\1 \2/g; s/ -- /, /g')
echo "msrv: ce150-core builds and passes its tests on Rust $msrv ($versions)"
