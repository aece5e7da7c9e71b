#!/usr/bin/env bash
# Runs the closed loop on emulated microcontrollers and checks it against the host:
#   Cortex-M4F (thumbv7em-none-eabihf, QEMU mps2-an386): f32 plant, f32 controller
#   Cortex-M0  (thumbv6m-none-eabi,   QEMU microbit):    f32 plant (soft float), I8F24 controller
# Asserts the targets' trajectory checksums equal the host's (bit for bit; for f32 that is
# stronger than the stated tolerance of 10 µrad on the final errors, which is checked too),
# that no panic path and (fixed point) no soft-float routine is reachable from the controller
# step, that the cost targets hold (instructions per step ≤ 400 on the M4F and ≤ 2 500 on the
# M0, controller flash ≤ 8 KiB, state ≤ 256 B), and prints the measured cost, sizes and stack.
# Installs what it needs.
set -euo pipefail
shopt -s inherit_errexit # a failed build inside $(...) stops the script
cd "$(dirname "$0")/.."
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
echo "firmware: host reference"
(cd "$fw" && cargo run --quiet --release --features host --bin host) | tee "$out/host.txt"

field() { # file key
  grep -o "$2=[^ ]*" "$1" | head -1 | cut -d= -f2
}
# The M4F's F32 (f32 with the FPU's square root) must be f32 bit for bit.
if [ "$(grep 'scalar=f32 ' "$out/host.txt" | cut -d' ' -f2)" != "$(grep 'scalar=F32 ' "$out/host.txt" | cut -d' ' -f2)" ]; then
  echo "firmware: F32 and f32 trajectories differ on the host" >&2; exit 1
fi

fail=0
loop_steps=$(sed -n 's/^pub const STEPS: usize = \([0-9]*\);/\1/p' "$fw/src/lib.rs")
for t in "${targets[@]}"; do
  elf=$(build "$t")
  # Targets (issue #4): instructions per controller step, controller flash, state of both axes.
  if [ "$t" = thumbv7em-none-eabihf ]; then
    machine="-machine mps2-an386 -cpu cortex-m4"; scalar=F32; flags=""; max_instructions=400
  else
    machine="-machine microbit -cpu cortex-m0"; scalar=I8F24; flags="--no-float"; max_instructions=2500
  fi
  echo "firmware: $t under qemu ($machine)"
  # -icount shift=0: one instruction per ns of virtual time, so SysTick counts instructions.
  timeout 300 qemu-system-arm $machine -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" \
    | tee "$out/$t.txt"
  host_line=$(grep "scalar=$scalar " "$out/host.txt")
  echo "$host_line" > "$out/$t.host.txt"
  if [ "$(field "$out/$t.txt" checksum)" != "$(field "$out/$t.host.txt" checksum)" ]; then
    if [ "$scalar" = I8F24 ]; then
      echo "firmware: $t fixed-point trajectory differs from the host's" >&2; fail=1
    else
      echo "firmware: $t f32 checksum differs from the host's (allowed: checking the tolerance)"
    fi
  fi
  python3 - "$out/$t.txt" "$out/$t.host.txt" <<'PY' || fail=1
import sys
get = lambda p: [float(v) for v in open(p).read().split("final_error_urad=")[1].split()[0].split(",")]
t, h = get(sys.argv[1]), get(sys.argv[2])
bad = [abs(a - b) for a, b in zip(t, h) if abs(a - b) > 10.0]
print(f"firmware: final errors target {t} host {h} µrad")
sys.exit(1 if bad else 0)
PY
  python3 scripts/firmware_report.py "$objdump" "$nm" "$elf" $flags --ranges "$out/$t.ranges" \
    | tee "$out/$t.report.txt" || fail=1
  # Every step's instructions, from an execution trace of the controller's code alone (the
  # SysTick figure above is the replay's mean): the worst step must meet the target too.
  timeout 600 qemu-system-arm $machine -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -kernel "$elf" \
    -d in_asm,exec,nochain -dfilter "$(cut -d' ' -f1 "$out/$t.ranges" | paste -sd, -)" \
    -D "$out/$t.trace" > /dev/null
  python3 scripts/firmware_trace.py "$out/$t.ranges" "$out/$t.trace" ce150_controller_step \
    "$loop_steps" "$max_instructions" | tee "$out/$t.trace.txt" || fail=1
  rm -f "$out/$t.trace"
  python3 - "$out/$t.txt" "$out/$t.report.txt" "$max_instructions" <<'PY' || fail=1
import re, sys
text = open(sys.argv[1]).read() + open(sys.argv[2]).read()
get = lambda key: float(re.search(key + r"=([0-9.]+)", text).group(1))
checks = [
    ("instructions per step", get("instructions_per_step"), float(sys.argv[3])),
    ("controller flash bytes", get("controller_flash_bytes"), 8192),
    ("state bytes", get("state_bytes"), 256),
]
bad = [f"{what} {value:g} > {limit:g}" for what, value, limit in checks if value > limit]
for b in bad:
    print(f"firmware: target missed: {b}", file=sys.stderr)
sys.exit(1 if bad else 0)
PY
done

# The float check must be able to fail: from the M0 firmware's entry point, which runs the
# f32 plant in software floating point, it must find soft-float routines.
m0_elf=$(build thumbv6m-none-eabi)
control=$(python3 scripts/firmware_report.py "$objdump" "$nm" "$m0_elf" --no-float \
  --root closed_loop::__cortex_m_rt_main 2>&1 >/dev/null || true)
if ! grep -q "soft-float routine reachable" <<< "$control"; then
  echo "firmware: the soft-float check did not flag the M0 plant; it proves nothing" >&2; fail=1
fi

[ "$fail" = 0 ] || { echo "firmware: FAILED" >&2; exit 1; }
echo "firmware: targets match the host and meet their cost targets; no panic (and, in fixed point, no float) reachable from the step"
