#!/usr/bin/env bash
# Negative controls: every check that guards a promise is made to face a broken promise and must
# fail. Prints one line per control, "control NAME: check failed as it must (N s)", or an error,
# and exits non-zero if any check did not fail.
#
# usage: scripts/negative-controls.sh [NAME...]   (default: all, in this order)
#   golden      crates/ce150-core/tests/golden.rs against a copy of the table with one value
#               moved by 3e-9 (3 × its tolerance)
#   no-alloc    crates/ce150-core/tests/no_alloc.rs with an allocation planted in the
#               controller's step, then in the plant's derivatives (only the closed-loop part
#               of the test runs those)
#   fuzz        scripts/fuzz.sh's check against planted crash, timeout and memory failures
#   callgrind   scripts/check-instructions.sh against recorded counts divided by 1.2 (every step
#               20 % dearer than recorded)
#   firmware    scripts/check-firmware.sh with altered host checksums and final errors, cost
#               targets lowered to a tenth, and the no-panic check run from the entry point (its
#               own soft-float control runs too)
#   ffi         scripts/check-ffi.sh with a line added to the generated header (the staleness
#               check must fail; seconds)
#   ffi-qemu    scripts/check-ffi.sh with the firmware's checksums altered and the cost bounds
#               lowered to one instruction (both boards must fail both; two minutes)
#
# Nothing in the working tree changes: the Rust tests run in a copy of it (under
# target/negative-controls, removed afterwards), the scripts take their plants from environment
# variables, and the firmware outputs in target/firmware are put back as they were. Once built
# (as the test command leaves things) each control takes seconds, the firmware's half a minute;
# the first run compiles the core's test dependencies into target/negative-controls (a minute).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
ctl="$root/target/negative-controls"
mkdir -p "$ctl"
exec 9> "$ctl/.lock"
flock 9 # one run at a time: the copy and its build directory are shared
work=$(mktemp -d)
tree="$ctl/tree"

# Files the controls plant copies of and must leave as they were.
guarded() {
  git ls-files -co --exclude-standard crates/ce150-core benches/instructions.txt fuzz/corpus \
    | sort | xargs sha256sum 2>/dev/null || true
}
before=$(guarded)
cleanup() {
  if [ -d "$work/firmware.bak" ]; then
    rm -rf target/firmware
    mv "$work/firmware.bak" target/firmware
  fi
  rm -rf "$work" "$tree"
}
trap cleanup EXIT

status=0
pass() { echo "control $1: check failed as it must ($2 s)"; }
flunk() { # NAME MESSAGE [LOG]
  echo "control $1: ERROR: $2" >&2
  [ -z "${3:-}" ] || tail -n 30 "$3" | sed 's/^/  | /' >&2
  status=1
}

# expect_failure NAME LOG PATTERN... -- COMMAND...: the control passes when COMMAND exits
# non-zero and its output (kept in LOG) matches every extended regex PATTERN.
expect_failure() {
  local name=$1 log=$2 start=$SECONDS
  shift 2
  local patterns=()
  while [ "$1" != -- ]; do patterns+=("$1"); shift; done
  shift
  if "$@" >"$log" 2>&1; then
    flunk "$name" "the check passed with the promise broken" "$log"
    return
  fi
  local p
  for p in "${patterns[@]}"; do
    if ! grep -Eq -- "$p" "$log"; then
      flunk "$name" "the check failed, but not with /$p/" "$log"
      return
    fi
  done
  pass "$name" $((SECONDS - start))
}

# A copy of the working tree (tracked and untracked files, not ignored ones); new modification
# times, so that cargo rebuilds what the plants change.
copy_tree() {
  rm -rf "$tree"
  mkdir -p "$tree"
  git ls-files -co --exclude-standard -z \
    | tar --null --ignore-failed-read -T - -cf - 2>/dev/null | tar -xmf - -C "$tree"
}

# plant FILE REGEX LINE: inserts LINE after the first line of FILE matching REGEX; fails if none.
plant() {
  python3 - "$@" <<'PY'
import re, sys
path, regex, line = sys.argv[1:]
lines = open(path).read().split("\n")
hits = [i for i, l in enumerate(lines) if re.search(regex, l)]
if not hits:
    sys.exit(f"plant: no line matches /{regex}/ in {path}")
lines.insert(hits[0] + 1, line)
open(path, "w").write("\n".join(lines))
PY
}

core_test() { # TEST: one of ce150-core's integration tests, in the copy
  (cd "$tree" && CARGO_TARGET_DIR="$ctl/target" cargo test --quiet -p ce150-core --test "$1")
}

control_golden() {
  copy_tree
  python3 - "$tree/crates/ce150-core/tests/data/golden_actuator_aware.csv" <<'PY'
import sys
path = sys.argv[1]
head, *rows = open(path).read().splitlines()
cells = rows[29].split(",")
cells[1] = f"{float(cells[1]) + 3e-9:.17e}"  # ψ at t = 3 s, 3 × the tolerance of 1e-9
rows[29] = ",".join(cells)
open(path, "w").write("\n".join([head, *rows]) + "\n")
PY
  expect_failure golden "$work/golden.log" "row 29 column 1: table" -- core_test golden
}

control_no_alloc() {
  copy_tree
  local src="$tree/crates/ce150-core/src"
  echo "extern crate alloc; // planted by scripts/negative-controls.sh" >> "$src/lib.rs"
  local planted="drop(core::hint::black_box(alloc::boxed::Box::new(0u8))); // planted allocation"
  plant "$src/controller.rs" '^    pub fn step\(&self, s: &mut ControllerState<S>.*\{$' "$planted"
  expect_failure no-alloc-controller "$work/no-alloc-1.log" "left: [1-9]" "no_step_function_allocates" \
    -- core_test no_alloc
  copy_tree
  echo "extern crate alloc; // planted by scripts/negative-controls.sh" >> "$src/lib.rs"
  plant "$src/plant.rs" '^    pub fn derivatives\(&self, x: &PlantState<T>.*\{$' "$planted"
  expect_failure no-alloc-plant "$work/no-alloc-2.log" "left: [1-9]" "closed loop" \
    -- core_test no_alloc
}

control_fuzz() {
  # fuzz.sh asserts its own controls; here it must succeed (each planted failure turned it red).
  local start=$SECONDS log="$work/fuzz.log" name
  if FUZZ_CONTROL=only bash scripts/fuzz.sh >"$log" 2>&1 \
    && [ "$(grep -c 'check failed as it must' "$log")" -ge 4 ]; then
    for name in $(sed -n 's/^fuzz: control \([^ ]*\) \([A-Z]*\): check failed as it must$/\1-\2/p' "$log"); do
      pass "fuzz-$name" $((SECONDS - start))
    done
  else
    flunk fuzz "the fuzz check did not fail on every planted failure" "$log"
  fi
}

control_callgrind() {
  local lowered="$work/instructions.txt"
  awk '/^#/ { print; next } NF == 2 { printf "%s %d\n", $1, $2 / 1.2; next } { print }' \
    benches/instructions.txt > "$lowered"
  local patterns=() name
  for name in $(awk '!/^#/ && NF == 2 { print $1 }' benches/instructions.txt); do
    patterns+=("instructions: $name is more than 10 % dearer")
  done
  expect_failure callgrind "$work/callgrind.log" "${patterns[@]}" \
    -- env CE150_INSTRUCTIONS_FILE="$lowered" bash scripts/check-instructions.sh
}

control_firmware() {
  [ ! -d target/firmware ] || cp -a target/firmware "$work/firmware.bak"
  local log="$work/firmware.log" start=$SECONDS
  if CE150_FIRMWARE_PLANT=checksum,tolerance,cost,panic bash scripts/check-firmware.sh >"$log" 2>&1; then
    flunk firmware "the firmware check passed with every promise broken" "$log"
    return
  fi
  local took=$((SECONDS - start)) spec name n pattern
  # name, occurrences (both targets, or the fixed-point one alone), message
  for spec in \
    "firmware-checksum|1|thumbv6m-none-eabi fixed-point trajectory differs from the host's" \
    "firmware-tolerance|2|final errors differ from the host's by more than 10 µrad" \
    "firmware-instructions|2|bound exceeded: instructions per step" \
    "firmware-worst-step|2|bound exceeded: worst step" \
    "firmware-flash|2|bound exceeded: controller flash bytes" \
    "firmware-state|2|bound exceeded: state bytes" \
    "firmware-no-panic|2|panic path reachable from the step" \
    "firmware-indirect-call|1|the graph cannot prove what it reaches"; do
    IFS='|' read -r name n pattern <<< "$spec"
    # How many targets' sections of the log (each starts "firmware: TARGET under qemu") say it.
    local got
    got=$(awk -v p="$pattern" '/^firmware: thumbv[^ ]* under qemu/ { s++ }
      s && index($0, p) && !(s in seen) { seen[s]; n++ } END { print n + 0 }' "$log")
    if [ "$got" -ge "$n" ]; then
      pass "$name" "$took"
    else
      flunk "$name" "expected /$pattern/ for $n target(s), found $got" "$log"
    fi
  done
  if grep -q "the soft-float check did not flag" "$log"; then
    flunk firmware-soft-float "the soft-float control did not flag the M0 plant" "$log"
  else
    pass firmware-soft-float "$took"
  fi
}

control_ffi() {
  expect_failure ffi-header "$work/ffi-header.log" "include/ce150.h is stale" -- \
    env CE150_FFI_PLANT=header bash scripts/check-ffi.sh
}

control_ffi_qemu() {
  local log="$work/ffi-qemu.log" start=$SECONDS
  if CE150_FFI_PLANT=checksum,cost bash scripts/check-ffi.sh >"$log" 2>&1; then
    flunk ffi-qemu "the C API check passed with every promise broken" "$log"
    return
  fi
  local took=$((SECONDS - start)) spec name pattern got
  for spec in \
    "ffi-checksum|checksum [0-9a-f]* differs from the Rust firmware's" \
    "ffi-replay|replay [0-9a-f]* differs from the Rust firmware's" \
    "ffi-cost|bound exceeded: SysTick replay mean"; do
    IFS='|' read -r name pattern <<< "$spec"
    got=$(grep -Ec -- "$pattern" "$log" || true)
    if [ "$got" -ge 2 ]; then
      pass "$name" "$took"
    else
      flunk "$name" "expected /$pattern/ for both boards, found $got" "$log"
    fi
  done
}

names=("$@")
[ ${#names[@]} -gt 0 ] || names=(golden no-alloc fuzz callgrind firmware ffi ffi-qemu)
for n in "${names[@]}"; do
  case $n in
    golden) control_golden ;;
    no-alloc) control_no_alloc ;;
    fuzz) control_fuzz ;;
    callgrind) control_callgrind ;;
    firmware) control_firmware ;;
    ffi) control_ffi ;;
    ffi-qemu) control_ffi_qemu ;;
    *) echo "negative-controls: unknown control $n" >&2; exit 2 ;;
  esac
done

rm -rf "$tree"
if [ "$(guarded)" != "$before" ]; then
  echo "negative-controls: ERROR: files changed during the run:" >&2
  diff <(echo "$before") <(guarded) | sed -n 's/^> [0-9a-f]*  /  /p' >&2
  status=1
fi
[ "$status" = 0 ] || { echo "negative-controls: FAILED" >&2; exit 1; }
echo "negative-controls: every check failed on its planted failure"
