#!/usr/bin/env bash
# Deterministic instruction counts of the inner loops under Callgrind, checked against the
# counts in benches/instructions.txt: fails when a step gets more than 10 % dearer (so a
# regression shows on a noisy machine). `--bless` rewrites the file with the new counts.
# Counts depend on the compiler; they were recorded with the toolchain the test command uses.
# CE150_INSTRUCTIONS_FILE checks against (or blesses) another file instead: the negative control
# (scripts/negative-controls.sh) gives it the recorded counts divided by 1.2, as if every step
# had got 20 % dearer.
set -euo pipefail
cd "$(dirname "$0")/.."
file=${CE150_INSTRUCTIONS_FILE:-benches/instructions.txt}
bless=${1:-}

if ! command -v valgrind >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq valgrind >/dev/null
fi
cargo build --quiet --release --example instructions
exe=${CARGO_TARGET_DIR:-target}/release/examples/instructions
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# name  function-to-collect  steps
workloads="controller_f64_paper count_controller 10000
controller_i8f24_paper count_controller 10000
controller_f64 count_controller 10000
controller_f32 count_controller 10000
controller_i8f24 count_controller 10000
observer_f64 count_observer 10000
sliding_f64 count_sliding 10000
plant_f64 count_plant 10000
plant_f32 count_plant 10000
closed_loop_second count_closed_loop_second 10"

fail=0
new=""
while read -r name fn steps; do
  valgrind --tool=callgrind --callgrind-out-file="$work/$name.out" \
    --toggle-collect="*$fn*" "$exe" "$name" >/dev/null 2>"$work/$name.err" \
    || { cat "$work/$name.err" >&2; exit 1; }
  total=$(sed -n 's/^totals: *\([0-9]*\).*/\1/p' "$work/$name.out")
  per=$(( total / steps ))
  old=$(awk -v n="$name" '$1 == n { print $2 }' "$file" 2>/dev/null || true)
  new+="$name $per"$'\n'
  if [ -z "$old" ]; then
    echo "instructions: $name $per (no recorded count)"
    [ "$bless" = --bless ] || fail=1
  else
    pct=$(( (per - old) * 100 / old ))
    echo "instructions: $name $per (recorded $old, ${pct} %)"
    if [ "$bless" != --bless ] && [ $(( per * 100 )) -gt $(( old * 110 )) ]; then
      echo "instructions: $name is more than 10 % dearer than recorded" >&2
      fail=1
    fi
  fi
done <<< "$workloads"

if [ "$bless" = --bless ]; then
  {
    echo "# Instructions per step (closed_loop_second: per simulated second at 1 kHz), counted by"
    echo "# Callgrind on x86_64 with the rustup toolchain; scripts/check-instructions.sh --bless."
    echo "# controller_*: both axes, actuator-aware preset; controller_*_paper: the paper preset."
    printf '%s' "$new"
  } > "$file"
  echo "instructions: wrote $file"
fi
[ "$fail" = 0 ] || exit 1
