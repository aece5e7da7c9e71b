#!/usr/bin/env bash
# Proves ce150-core is no_std: builds checks/no-std (a staticlib instantiating the f32 controller
# and plant) for an FPU Cortex-M4F and an FPU-less Cortex-M0. Uses the rustup targets when they
# can be installed; otherwise Debian's Rust with its library source and -Zbuild-std=core.
set -euo pipefail
cd "$(dirname "$0")/.."
targets=(thumbv7em-none-eabihf thumbv6m-none-eabi)
crate=checks/no-std

# CE150_USE_BUILD_STD=1 exercises the fallback where rustup works.
if [ -z "${CE150_USE_BUILD_STD:-}" ] && rustup target add "${targets[@]}" >/dev/null 2>&1; then
  for t in "${targets[@]}"; do
    echo "no_std: building for $t (rustup target)"
    cargo build --quiet --release --manifest-path "$crate/Cargo.toml" --target "$t"
  done
else
  echo "no_std: rustup cannot add the targets; using Debian's Rust with -Zbuild-std=core"
  if ! [ -x /usr/bin/rustc ] || ! [ -d /usr/lib/rustlib/src/rust/library ]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq rustc-web cargo-web rust-web-src lld >/dev/null
  fi
  for t in "${targets[@]}"; do
    echo "no_std: building for $t (build-std)"
    RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR="$crate/target-build-std" \
      /usr/bin/cargo build --quiet --release -Zbuild-std=core \
      --manifest-path "$crate/Cargo.toml" --target "$t"
  done
fi
echo "no_std: ce150-core builds for ${targets[*]}"
