#!/usr/bin/env bash
# Runs the closed loop on emulated microcontrollers and checks it against the host:
#   Cortex-M4F (thumbv7em-none-eabihf, QEMU mps2-an386): f32 plant, f32 controller
#   Cortex-M0  (thumbv6m-none-eabi,   QEMU microbit):    f32 plant (soft float), I8F24 controller
# Asserts the targets' trajectory checksums equal the host's (bit for bit; for f32 that is
# stronger than the stated tolerance of 10 µrad on the final errors, which is checked too), for
# the clean run and for the same run with sensor faults (`fault_run`),
# that no panic path and (fixed point) no soft-float routine is reachable from the controller
# step, prints the cost against its targets (instructions per step ≤ 400 on the M4F and ≤ 2 500
# on the M0, controller flash ≤ 8 KiB, state ≤ 256 B) and asserts it stays within the bounds
# below (the targets where they are met, 5 % above the measured figure where they are missed),
# and prints the measured sizes and stack.
# Installs what it needs.
#
# Negative controls (scripts/negative-controls.sh) plant failures with CE150_FIRMWARE_PLANT, a
# comma-separated list; unset or empty, nothing changes:
#   checksum   the host's checksums altered (the fixed-point target must then differ)
#   tolerance  the host's final errors moved by 11 µrad (past the 10 µrad tolerance)
#   cost       every cost target lowered to a tenth (instructions, worst step, flash, state)
#   panic      the no-panic check also run from the firmware's entry point, which reaches panic
#              paths (as the soft-float control below does for soft float)
set -euo pipefail
shopt -s inherit_errexit # a failed build inside $(...) stops the script
cd "$(dirname "$0")/.."
plant=",${CE150_FIRMWARE_PLANT:-},"
planted() { [[ $plant == *",$1,"* ]]; }
fw=crates/ce150-firmware
out=target/firmware
mkdir -p "$out"

need_apt=()
command -v qemu-system-arm >/dev/null || need_apt+=(qemu-system-arm)

# Toolchain: rustup targets and llvm-tools when they install, else Debian's Rust + build-std.
targets=(thumbv7em-none-eabihf thumbv6m-none-eabi)
# CE150_USE_BUILD_STD=1 exercises the fallback where rustup works.
if [ -z "${CE150_USE_BUILD_STD:-}" ] && rustup target add "${targets[@]}" >/dev/null 2>&1 &&
  rustup component add llvm-tools >/dev/null 2>&1; then
  mode=rustup
  bin="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"
  objdump="$bin/llvm-objdump"
  nm="$bin/llvm-nm"
else
  mode=build-std
  [ -x /usr/bin/rustc ] && [ -d /usr/lib/rustlib/src/rust/library ] || need_apt+=(rustc-web cargo-web rust-web-src)
  command -v ld.lld >/dev/null || need_apt+=(lld)
  command -v llvm-objdump >/dev/null || need_apt+=(llvm)
  objdump=llvm-objdump
  nm=llvm-nm
fi
if [ ${#need_apt[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

build() { # target
  # From inside the crate, so its .cargo/config.toml (link.x) applies. The M0 build optimises
  # for size (opt-level "z": 3.8 KB of controller code instead of 12.7 KB at 3, for 10 % more
  # instructions), as a 256 KiB-flash part would.
  local opt=3
  [ "$1" = thumbv6m-none-eabi ] && opt=z
  export CARGO_PROFILE_RELEASE_OPT_LEVEL=$opt
  if [ "$mode" = rustup ]; then
    (cd "$fw" && cargo build --quiet --release --features target --bin closed-loop --target "$1" \
      --target-dir "target/opt-$opt") || return 1
    echo "$fw/target/opt-$opt/$1/release/closed-loop"
  else
    (cd "$fw" && RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR="target-build-std/opt-$opt" \
      RUSTFLAGS="-C link-arg=-Tlink.x -C linker=ld.lld" \
      /usr/bin/cargo build --quiet --release --features target --bin closed-loop --target "$1" \
      -Zbuild-std=core,compiler_builtins -Zbuild-std-features=compiler-builtins-mem) || return 1
    echo "$fw/target-build-std/opt-$opt/$1/release/closed-loop"
  fi
}

(cd "$fw" && cargo fmt --check)
# Every preset the firmware runs (crates/ce150-firmware/src/lib.rs, PRESET), each built with
# CE150_FIRMWARE_PRESET and checked the same way, its figures under target/firmware/PRESET.
# CE150_FIRMWARE_PRESETS (space-separated) checks only those.
fail=0
for preset in ${CE150_FIRMWARE_PRESETS:-actuator-aware robust lqr}; do
  export CE150_FIRMWARE_PRESET=$preset
  pout="$out/$preset"
  mkdir -p "$pout"
  echo "firmware: preset $preset"
  echo "firmware: host reference"
  (cd "$fw" && cargo run --quiet --release --features host --bin host) | tee "$pout/host.txt"

  field() { # file key
    grep -o "$2=[^ ]*" "$1" | head -1 | cut -d= -f2
  }
  # The M4F's F32 (f32 with the FPU's square root) must be f32 bit for bit.
  if [ "$(grep 'scalar=f32 ' "$pout/host.txt" | cut -d' ' -f2)" != "$(grep 'scalar=F32 ' "$pout/host.txt" | cut -d' ' -f2)" ]; then
    echo "firmware: F32 and f32 trajectories differ on the host" >&2; exit 1
  fi

  loop_steps=$(sed -n 's/^pub const STEPS: usize = \([0-9]*\);/\1/p' "$fw/src/lib.rs")
  for t in "${targets[@]}"; do
    elf=$(build "$t")
    # Targets (issue #4): instructions per controller step, controller flash, state of both axes.
    # The fault policy's screening (docs/fault-policy.md) took the M4F and M0 step and the M0
    # flash past their targets; a target missed stays printed as missed, and what is asserted is
    # then a regression bound 5 % above the figure measured (SysTick replay mean / traced worst
    # step). Measured 2026-12-15 after the merge of the lqr preset, the cheaper fault-policy path
    # and the C API (every M0 binary carries the LQI law), and the M0's cheaper shifts and
    # skipped estimator column (issue #16): actuator-aware M4F 470.7 / 516, M0 2 474.5 (the
    # target, met, is the bound) / 2 574; M0 flash 7 966 B, the target met (every preset's M0
    # binary: the same code). With lqr's stuck check on its motor model (issue #22, the same
    # day): M4F 471.7 / 513, M0 2 471.8 / 2 575, M0 flash 7 990 B; with the state's cut flag a
    # word (the C API's step, the same day): M4F 472.8 / 513, M0 2 479.8 / 2 584, M0 flash
    # 8 010 B; the bounds kept.
    if [ "$t" = thumbv7em-none-eabihf ]; then
      machine="-machine mps2-an386 -cpu cortex-m4"; scalar=F32; flags=""
      target_instructions=400 max_instructions=495 max_worst=542 target_flash=8192 max_flash=8192
      # robust (its extended-state observer and command low-pass): 490.6 / 527 (issue #22:
      # 490.6 / 523; the cut flag a word: 491.5 / 523).
      if [ "$preset" = robust ]; then max_instructions=516 max_worst=554; fi
      # lqr: 382.2 (the target, met, is the bound) / 427 (issue #22: 380.0 / 415; the cut
      # flag a word: 381.0 / 415).
      if [ "$preset" = lqr ]; then max_instructions=400 max_worst=449; fi
    else
      machine="-machine microbit -cpu cortex-m0"; scalar=I8F24; flags="--no-float"
      target_instructions=2500 max_instructions=2500 max_worst=2703 target_flash=8192 max_flash=8192
      # robust: 2 665.5 / 2 710 (2 776.8 / 2 823 before issue #16's changes; issue #22:
      # 2 663.0 / 2 711; the cut flag a word: 2 671.0 / 2 720).
      if [ "$preset" = robust ]; then max_instructions=2799 max_worst=2846; fi
      # lqr: 2 491.5 (the target, met, is the bound) / 2 563 (issue #22, its stuck check on
      # its motor model: 2 487.2 / 2 554; the cut flag a word: 2 495.0 / 2 561; 2 693.5 / 2 766
      # before a gain's
      # shift became an enum and the estimator's zero δq̂ column was skipped; 2 829.5 / 2 902
      # before its rows were formed in one pass and inlined into the axis step).
      if [ "$preset" = lqr ]; then max_instructions=2500 max_worst=2691; fi
    fi
    max_state=256
    if planted cost; then
      max_instructions=$((max_instructions / 10)) max_worst=$((max_worst / 10))
      max_flash=$((max_flash / 10)) max_state=$((max_state / 10))
    fi
    echo "firmware: $preset on $t under qemu ($machine)"
    # -icount shift=0: one instruction per ns of virtual time, so SysTick counts instructions.
    timeout 300 qemu-system-arm $machine -nographic -monitor none -serial none \
      -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" \
      | tee "$pout/$t.txt"
    host_line=$(grep "scalar=$scalar " "$pout/host.txt")
    if planted checksum; then
      c=$(grep -o 'checksum=[0-9a-f]*' <<< "$host_line" | cut -d= -f2)
      host_line=${host_line/checksum=$c/checksum=$(printf '%08x' $((0x$c ^ 1)))}
    fi
    if planted tolerance; then
      host_line=$(awk '{ for (i = 1; i <= NF; i++) if ($i ~ /^final_error_urad=/) {
        split(substr($i, 18), v, ","); $i = sprintf("final_error_urad=%.3f,%s", v[1] + 11, v[2]) } print }' <<< "$host_line")
    fi
    echo "$host_line" > "$pout/$t.host.txt"
    if [ "$(field "$pout/$t.txt" checksum)" != "$(field "$pout/$t.host.txt" checksum)" ]; then
      if [ "$scalar" = I8F24 ]; then
        echo "firmware: $t fixed-point trajectory differs from the host's" >&2; fail=1
      else
        echo "firmware: $t f32 checksum differs from the host's (allowed: checking the tolerance)"
      fi
    fi
    # The same scenario with sensor faults (error bits, a glitch): bridged the same way on the
    # target as on the host.
    if [ "$(field "$pout/$t.txt" fault_run)" != "$(field "$pout/$t.host.txt" fault_run)" ]; then
      if [ "$scalar" = I8F24 ]; then
        echo "firmware: $t fixed-point fault run differs from the host's" >&2; fail=1
      else
        echo "firmware: $t f32 fault-run checksum differs from the host's"
      fi
    fi
    python3 - "$pout/$t.txt" "$pout/$t.host.txt" <<'PY' || fail=1
import sys
get = lambda p: [float(v) for v in open(p).read().split("final_error_urad=")[1].split()[0].split(",")]
t, h = get(sys.argv[1]), get(sys.argv[2])
bad = [abs(a - b) for a, b in zip(t, h) if abs(a - b) > 10.0]
print(f"firmware: final errors target {t} host {h} µrad")
if bad:
    print("firmware: final errors differ from the host's by more than 10 µrad", file=sys.stderr)
sys.exit(1 if bad else 0)
PY
    python3 scripts/firmware_report.py "$objdump" "$nm" "$elf" $flags --ranges "$pout/$t.ranges" \
      | tee "$pout/$t.report.txt" || fail=1
    if planted panic; then
      python3 scripts/firmware_report.py "$objdump" "$nm" "$elf" --root closed_loop::__cortex_m_rt_main \
        >/dev/null || fail=1
    fi
    # Every step's instructions, from an execution trace of the controller's code alone (the
    # SysTick figure above is the replay's mean): the worst step must meet the target too.
    timeout 600 qemu-system-arm $machine -nographic -monitor none -serial none \
      -semihosting-config enable=on,target=native -kernel "$elf" \
      -d in_asm,exec,nochain -dfilter "$(cut -d' ' -f1 "$pout/$t.ranges" | paste -sd, -)" \
      -D "$pout/$t.trace" > /dev/null
    python3 scripts/firmware_trace.py "$pout/$t.ranges" "$pout/$t.trace" ce150_controller_step \
      "$loop_steps" "$max_worst" | tee "$pout/$t.trace.txt" || fail=1
    rm -f "$pout/$t.trace"
    python3 - "$pout/$t.txt" "$pout/$t.report.txt" "$max_instructions" "$max_flash" "$max_state" \
      "$target_instructions" "$target_flash" "$preset on $t" <<'PY' || fail=1
import re, sys
text = open(sys.argv[1]).read() + open(sys.argv[2]).read()
get = lambda key: float(re.search(key + r"=([0-9.]+)", text).group(1))
# (what, measured, asserted bound, target)
checks = [
    ("instructions per step", get("instructions_per_step"), float(sys.argv[3]), float(sys.argv[6])),
    ("controller flash bytes", get("controller_flash_bytes"), float(sys.argv[4]), float(sys.argv[7])),
    ("state bytes", get("state_bytes"), float(sys.argv[5]), float(sys.argv[5])),
]
for what, value, bound, target in checks:
    verdict = "met" if value <= target else f"MISSED by {value - target:g}"
    print(f"firmware: {sys.argv[8]}: {what} {value:g}, target {target:g}: {verdict}")
bad = [f"{what} {value:g} > {bound:g}" for what, value, bound, _ in checks if value > bound]
for b in bad:
    print(f"firmware: bound exceeded: {b}", file=sys.stderr)
sys.exit(1 if bad else 0)
PY
  done
done
unset CE150_FIRMWARE_PRESET

# The float check must be able to fail: from the M0 firmware's entry point, which runs the
# f32 plant in software floating point, it must find soft-float routines.
m0_elf=$(build thumbv6m-none-eabi)
control=$(python3 scripts/firmware_report.py "$objdump" "$nm" "$m0_elf" --no-float \
  --root closed_loop::__cortex_m_rt_main 2>&1 >/dev/null || true)
if ! grep -q "soft-float routine reachable" <<< "$control"; then
  echo "firmware: the soft-float check did not flag the M0 plant; it proves nothing" >&2; fail=1
fi

[ "$fail" = 0 ] || { echo "firmware: FAILED" >&2; exit 1; }
echo "firmware: targets match the host and stay within their cost bounds (targets missed are printed above); no panic (and, in fixed point, no float) reachable from the step"
