#!/usr/bin/env bash
# Builds the libFuzzer targets in fuzz/ with the coverage instrumentation cargo-fuzz adds
# (stable -C flags, no sanitizer: no nightly toolchain needed) and runs each for
# FUZZ_SECONDS (default 15) from the seed corpus in fuzz/corpus. A crash fails, leaving the
# input in fuzz/artifacts. New corpus entries go to a temporary directory, not the repository.
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
seconds=${FUZZ_SECONDS:-15}
host=$(rustc -vV | sed -n 's/^host: //p')
RUSTFLAGS="--cfg fuzzing -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares" \
  cargo build --quiet --release --target "$host"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p artifacts
for t in controller_step scenario_file; do
  mkdir -p "$work/$t"
  echo "fuzz: $t for ${seconds} s"
  "target/$host/release/$t" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=4096 \
    -artifact_prefix=artifacts/ -print_final_stats=1 "$work/$t" "corpus/$t" 2>&1 \
    | grep -E "^(stat::number_of_executed_units|stat::new_units_added|==|.*(panicked|deadly signal|ERROR))" || true
  # libFuzzer exits non-zero on a crash; grep above would hide that, so check for artifacts.
  if ls artifacts/crash-* artifacts/oom-* artifacts/timeout-* >/dev/null 2>&1; then
    echo "fuzz: $t found a failing input (fuzz/artifacts)" >&2
    exit 1
  fi
done
echo "fuzz: no crash"
