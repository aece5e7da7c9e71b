#!/usr/bin/env bash
# Builds the libFuzzer targets in fuzz/ with the coverage instrumentation cargo-fuzz adds
# (stable -C flags, no sanitizer: no nightly toolchain needed) and runs each for
# FUZZ_SECONDS (default 15) from the seed corpus in fuzz/corpus. The step fails when a target
# crashes (a panic or a deadly signal), exceeds the memory limit (-rss_limit_mb) or hangs on one
# input longer than FUZZ_TIMEOUT seconds (default 10): libFuzzer's exit status is non-zero, and
# the failing input is copied to fuzz/artifacts/ and its path printed. Each run writes its
# artifacts into a fresh directory, so inputs left in fuzz/artifacts by an earlier run neither
# fail a clean run nor hide a new failure. New corpus entries go to a temporary directory, not
# the repository.
#
# Negative control first (FUZZ_CONTROL=0 skips it, FUZZ_CONTROL=only runs nothing else): the
# targets built with the `planted-failure` feature (fuzz/fuzz_targets/planted.rs) crash, hang or
# exhaust memory on a marker input; run on a corpus holding that input, each must make the check
# below fail. It takes a few seconds.
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
seconds=${FUZZ_SECONDS:-15}
timeout=${FUZZ_TIMEOUT:-10}
rss_mb=2048
targets=(controller_step scenario_file link_frame)
host=$(rustc -vV | sed -n 's/^host: //p')
export RUSTFLAGS="--cfg fuzzing -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares"
release="target/$host/release"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Both builds write the same binary names; the lock keeps a concurrent run of this script from
# picking up the planted ones.
mkdir -p target
exec 9> target/.fuzz-sh.lock
flock 9
if [ "${FUZZ_CONTROL:-1}" != 0 ]; then
  cargo build --quiet --release --target "$host" --features planted-failure
  mkdir -p "$work/planted"
  for t in "${targets[@]}"; do cp "$release/$t" "$work/planted/$t"; done
fi
cargo build --quiet --release --target "$host"
mkdir -p "$work/bin"
for t in "${targets[@]}"; do cp "$release/$t" "$work/bin/$t"; done
flock -u 9

# fuzz_one NAME BINARY SECONDS TIMEOUT RSS_MB KEEP CORPUS...: runs BINARY on the corpus
# directories (new entries go to the first) and returns 1 when libFuzzer exits non-zero or leaves
# a crash-, oom-, leak- or timeout- input; those inputs are copied to KEEP and their paths
# printed. Prints the summary lines of the run, and the end of its log on failure.
fuzz_one() {
  local name=$1 exe=$2 secs=$3 tmo=$4 rss=$5 keep=$6
  shift 6
  local art="$work/artifacts/$name" log="$work/$name.log" status=0
  rm -rf "$art"
  mkdir -p "$art"
  "$exe" -max_total_time="$secs" -timeout="$tmo" -rss_limit_mb="$rss" -max_len=4096 \
    -artifact_prefix="$art/" -print_final_stats=1 "$@" >"$log" 2>&1 || status=$?
  grep -E "^(stat::number_of_executed_units|stat::new_units_added|#[0-9]+[[:space:]]+DONE)" "$log" || true
  local found=()
  local f
  for f in "$art"/crash-* "$art"/oom-* "$art"/leak-* "$art"/timeout-*; do
    [ -e "$f" ] && found+=("$f")
  done
  if [ "$status" = 0 ] && [ ${#found[@]} = 0 ]; then
    return 0
  fi
  echo "fuzz: $name FAILED (libFuzzer exit status $status)" >&2
  { grep -E -A1 "panicked at" "$log" | head -4; grep -E "ERROR: libFuzzer" "$log" | head -2; } >&2 || true
  tail -n 25 "$log" | sed 's/^/  | /' >&2
  mkdir -p "$keep"
  for f in "${found[@]}"; do
    cp "$f" "$keep/"
    echo "fuzz: $name failing input: $keep/$(basename "$f")" >&2
  done
  [ ${#found[@]} -gt 0 ] || echo "fuzz: $name left no input (see the log above)" >&2
  return 1
}

if [ "${FUZZ_CONTROL:-1}" != 0 ]; then
  # The check must be able to fail: each planted kind, on a corpus holding only its marker, for
  # 2 s at most, with limits the markers exceed within about a second.
  start=$SECONDS
  bad=0
  for plant in controller_step:CRASH link_frame:CRASH scenario_file:CRASH scenario_file:TIMEOUT scenario_file:OOM; do
    t=${plant%%:*}
    kind=${plant#*:}
    corpus="$work/control-$t-$kind"
    mkdir -p "$corpus"
    printf 'CE150-PLANTED-%s' "$kind" > "$corpus/marker"
    kind_lower=$(tr '[:upper:]' '[:lower:]' <<< "$kind")
    if fuzz_one "control-$t-$kind" "$work/planted/$t" 2 1 256 "$work/kept/$t-$kind" \
      -runs=1000 "$corpus" >"$work/control.out" 2>&1; then
      echo "fuzz: control $t $kind: the check passed a planted failure; it proves nothing" >&2
      cat "$work/control.out" >&2
      bad=1
    elif ! compgen -G "$work/kept/$t-$kind/$kind_lower-*" >/dev/null; then
      echo "fuzz: control $t $kind: failed, but left no $kind_lower- input" >&2
      cat "$work/control.out" >&2
      bad=1
    else
      echo "fuzz: control $t $kind: check failed as it must"
    fi
  done
  [ "$bad" = 0 ] || exit 1
  echo "fuzz: controls took $((SECONDS - start)) s"
  [ "${FUZZ_CONTROL:-1}" != only ] || exit 0
fi

fail=0
for t in "${targets[@]}"; do
  mkdir -p "$work/corpus/$t"
  echo "fuzz: $t for ${seconds} s"
  fuzz_one "$t" "$work/bin/$t" "$seconds" "$timeout" "$rss_mb" "$PWD/artifacts" \
    "$work/corpus/$t" "corpus/$t" || fail=1
done
[ "$fail" = 0 ] || { echo "fuzz: FAILED (inputs in fuzz/artifacts/)" >&2; exit 1; }
echo "fuzz: no crash, no memory limit exceeded, no timeout"
