#!/usr/bin/env bash
# Checks the C API (crates/ce150-ffi, include/ce150.h, docs/c-api.md):
#   1. the header is what cbindgen generates from the crate now (not stale);
#   2. it compiles warning-free as C99 and as C++17 (-Wall -Wextra -Wpedantic -Werror);
#   3. the host C test (crates/ce150-ffi/tests/host.c) under AddressSanitizer and
#      UndefinedBehaviorSanitizer: the golden table of crates/ce150-core/tests/data through the
#      double API to 1e-9, the float and Q7.24 APIs against it, and every bad input;
#   4. the C example (examples/c) built by arm-none-eabi-gcc against the Rust static library,
#      under QEMU on the Cortex-M4F (float) and the Cortex-M0 (Q7.24): its trajectory checksum
#      and replay checksum equal the Rust firmware's bit for bit, no panic path is reachable
#      from its step, and its step cost, counted as the firmware's is (SysTick over the same
#      replay, and scripts/firmware_trace.py over an execution trace), is within 5 % of the
#      firmware's. Like with like: the firmware's step is built with its `report` feature, which
#      keeps what the C step reports besides the commands (the fault flag, the rejected axes, the
#      policy's mode; the plain firmware step drops them and the compiler with them, about 20
#      instructions on the M4F); the plain step's figures, which scripts/check-firmware.sh leaves
#      in target/firmware, are printed beside them.
# Installs what it needs (Debian's gcc-arm-none-eabi, libnewlib-arm-none-eabi, qemu-system-arm;
# the rustup targets; cbindgen with `cargo install` into target/tools).
#
# usage: scripts/check-ffi.sh [--bless]   (--bless writes the generated header to include/)
#
# Negative controls (scripts/negative-controls.sh ffi) plant failures with CE150_FFI_PLANT, a
# comma-separated list; unset or empty, nothing changes:
#   header    the generated header gets one more line (the staleness check must fail)
#   checksum  the firmware's checksums altered (both targets must then differ)
#   cost      the cost bounds lowered to zero instructions
set -euo pipefail
shopt -s inherit_errexit
cd "$(dirname "$0")/.."
plant=",${CE150_FFI_PLANT:-},"
planted() { [[ $plant == *",$1,"* ]]; }
out=target/ffi
mkdir -p "$out"
fw=crates/ce150-firmware
cbindgen_version=0.29.4

need_apt=()
command -v arm-none-eabi-gcc >/dev/null || need_apt+=(gcc-arm-none-eabi)
[ -e /usr/lib/arm-none-eabi/include/stdint.h ] || need_apt+=(libnewlib-arm-none-eabi)
command -v qemu-system-arm >/dev/null || need_apt+=(qemu-system-arm)
command -v g++ >/dev/null || need_apt+=(g++)
if [ ${#need_apt[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi
targets=(thumbv7em-none-eabihf thumbv6m-none-eabi)
if ! rustup target add "${targets[@]}" >/dev/null 2>&1 || ! rustup component add llvm-tools >/dev/null 2>&1; then
  echo "ffi: the C example needs the rustup targets ${targets[*]} and llvm-tools" >&2
  exit 1
fi
bin="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"
cbindgen=target/tools/cbindgen/bin/cbindgen
if [ ! -x "$cbindgen" ] || [ "$("$cbindgen" --version)" != "cbindgen $cbindgen_version" ]; then
  cargo install --quiet --locked cbindgen --version "$cbindgen_version" --root target/tools/cbindgen
fi

echo "ffi: header"
"$cbindgen" --quiet --config crates/ce150-ffi/cbindgen.toml --crate ce150-ffi \
  --output "$out/ce150.h" crates/ce150-ffi
if [ "${1:-}" = --bless ]; then
  cp "$out/ce150.h" include/ce150.h
  echo "ffi: include/ce150.h written"
fi
planted header && echo "/* planted */" >> "$out/ce150.h"
if ! diff -u include/ce150.h "$out/ce150.h" > "$out/header.diff"; then
  head -40 "$out/header.diff" >&2
  echo "ffi: include/ce150.h is stale: run scripts/check-ffi.sh --bless and commit it" >&2
  exit 1
fi
printf '#include "ce150.h"\nint main(void) { return ce150_version() == CE150_VERSION ? 0 : 1; }\n' \
  > "$out/header.c"
cp "$out/header.c" "$out/header.cpp"
strict=(-Wall -Wextra -Wpedantic -Werror -Iinclude -fsyntax-only)
gcc -std=c99 "${strict[@]}" "$out/header.c"
g++ -std=c++17 "${strict[@]}" "$out/header.cpp"
arm-none-eabi-gcc -std=c99 -mcpu=cortex-m0 -mthumb "${strict[@]}" "$out/header.c"
echo "ffi: the header compiles warning-free as C99 and C++17 (host) and C99 (arm-none-eabi)"

echo "ffi: host C test (ASan, UBSan)"
cargo build --quiet -p ce150-ffi --release
gcc -std=c99 -D_DEFAULT_SOURCE -Wall -Wextra -Wpedantic -Werror -g -O1 -Iinclude \
  -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer \
  crates/ce150-ffi/tests/host.c target/release/libce150.a -lm -lpthread -ldl -o "$out/host"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  "$out/host" crates/ce150-core/tests/data/golden_actuator_aware.csv

echo "ffi: Rust firmware reference"
(cd "$fw" && cargo run --quiet --release --features host --bin host) > "$out/firmware-host.txt"
field() { # text key: the value, or nothing (a missing key is reported by the caller)
  { grep -o "$2=[^ ]*" <<< "$1" || true; } | head -1 | cut -d= -f2
}

fail=0
for t in "${targets[@]}"; do
  if [ "$t" = thumbv7em-none-eabihf ]; then
    board=m4f opt=3 scalar=F32 entry=ce150_f32_step machine="-machine mps2-an386 -cpu cortex-m4"
  else
    board=m0 opt=z scalar=I8F24 entry=ce150_q24_step machine="-machine microbit -cpu cortex-m0"
  fi
  # The target, 5 % above the firmware's figure, asserted on both boards (2026-12-15: M4F
  # SysTick 493.7 against 492.8, +0.2 %, traced 481.0 against 475.0, +1.3 %; M0 SysTick 2 494.0
  # against 2 490.0, +0.2 %, traced 2 489.2 against 2 470.0, +0.8 %).
  bound=1.05 traced_bound=1.05
  if planted cost; then bound=0 traced_bound=0; fi
  # The Rust firmware on the same board with its step's report kept: its replay checksum,
  # SysTick cost and traced cost. In scripts/check-firmware.sh's target directory, whose
  # dependencies it shares (cargo keeps both builds of the firmware crate itself, so switching
  # between them only copies the binary).
  fw_elf="$fw/target/opt-$opt/$t/release/closed-loop"
  (cd "$fw" && CARGO_PROFILE_RELEASE_OPT_LEVEL=$opt cargo build --quiet --release \
    --features target,report --bin closed-loop --target "$t" --target-dir "target/opt-$opt")
  timeout 300 qemu-system-arm $machine -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$fw_elf" > "$out/$t.firmware.txt"
  make --quiet -C examples/c TARGET=$board OUT="../../$out/$board" >/dev/null
  elf="$out/$board/closed-loop.elf"
  echo "ffi: C example on $t under qemu ($machine)"
  timeout 300 qemu-system-arm $machine -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" 2>&1 \
    | tee "$out/$t.txt" || { echo "ffi: $t: the C example failed" >&2; exit 1; }
  # (SYS_WRITE0, which the example prints with, goes to QEMU's stderr.)
  c_line=$(tr '\n' ' ' < "$out/$t.txt")
  host_line=$(grep "scalar=$scalar " "$out/firmware-host.txt" || true)
  fw_line=$(cat "$out/$t.firmware.txt")
  if planted checksum; then
    c=$(field "$host_line" checksum)
    host_line=${host_line/checksum=$c/checksum=$(printf '%08x' $((0x$c ^ 1)))}
    c=$(field "$fw_line" replay)
    fw_line=${fw_line/replay=$c/replay=$(printf '%08x' $((0x$c ^ 1)))}
  fi
  for key in checksum replay; do
    # The trajectory's checksum from the host reference, the replay's from the firmware's run.
    if [ "$key" = replay ]; then want=$(field "$fw_line" $key); else want=$(field "$host_line" $key); fi
    got=$(field "$c_line" $key)
    if [ -z "$got" ] || [ "$got" != "$want" ]; then
      echo "ffi: $t: the C example's $key $got differs from the Rust firmware's $want" >&2
      fail=1
    else
      echo "ffi: $t: $key $got equals the Rust firmware's"
    fi
  done
  # Each step's call graph (no panic path reachable, as for the firmware's step), and its
  # instructions from an execution trace (no -icount: it may cut blocks short).
  for who in c firmware; do
    if [ "$who" = c ]; then e=$elf root=$entry; else e=$fw_elf root=ce150_controller_step; fi
    python3 scripts/firmware_report.py "$bin/llvm-objdump" "$bin/llvm-nm" "$e" --root "$root" \
      $([ "$board" = m0 ] && echo --no-float) --ranges "$out/$t.$who.ranges" \
      > "$out/$t.$who.report.txt" || fail=1
    timeout 600 qemu-system-arm $machine -nographic -monitor none -serial none \
      -semihosting-config enable=on,target=native -kernel "$e" \
      -d in_asm,exec,nochain -dfilter "$(cut -d' ' -f1 "$out/$t.$who.ranges" | paste -sd, -)" \
      -D "$out/$t.trace" > /dev/null 2>&1
    python3 scripts/firmware_trace.py "$out/$t.$who.ranges" "$out/$t.trace" "$root" 6000 \
      > "$out/$t.$who.trace.txt" || fail=1
    rm -f "$out/$t.trace"
  done
  cat "$out/$t.c.trace.txt"
  # The plain firmware step's figures, when scripts/check-firmware.sh has left them (the test
  # command runs it first): printed, not asserted.
  plain_s="" plain_t=""
  if [ -f "target/firmware/$t.txt" ] && [ -f "target/firmware/$t.trace.txt" ]; then
    plain_s=$(field "$(tr '\n' ' ' < "target/firmware/$t.txt")" instructions_per_step)
    plain_t=$(field "$(cat "target/firmware/$t.trace.txt")" loop_mean)
  fi
  python3 - "$t" "$bound" "$traced_bound" "$(field "$c_line" instructions_per_step)" \
    "$(field "$fw_line" instructions_per_step)" "$(field "$(cat "$out/$t.c.trace.txt")" loop_mean)" \
    "$(field "$(cat "$out/$t.firmware.trace.txt")" loop_mean)" "$plain_s" "$plain_t" <<'PY' || fail=1
import sys
t, bound, traced_bound, c, f, ct, ft, ps, pt = sys.argv[1:]
bad = []
for what, ours, theirs, plain, bound in [
    ("SysTick replay mean", c, f, ps, bound),
    ("traced loop mean", ct, ft, pt, traced_bound),
]:
    ours, theirs = float(ours), float(theirs)
    print(f"ffi: {t}: {what} {ours:g} instructions a step, the firmware's (with its report) "
          f"{theirs:g}: +{100 * (ours / theirs - 1):.1f} %, target +5 %: "
          f"{'met' if ours <= 1.05 * theirs else 'MISSED'}")
    if plain:
        print(f"ffi: {t}: {what}: the plain firmware step (no report) {float(plain):g}, "
              f"+{100 * (ours / float(plain) - 1):.1f} % (not asserted)")
    if ours > float(bound) * theirs:
        bad.append(f"{what} {ours:g} > {float(bound) * theirs:g}")
for b in bad:
    print(f"ffi: {t}: bound exceeded: {b}", file=sys.stderr)
sys.exit(1 if bad else 0)
PY
done

[ "$fail" = 0 ] || { echo "ffi: FAILED" >&2; exit 1; }
echo "ffi: header fresh and strict-clean, host C test passed under sanitizers, the C example matches the Rust firmware bit for bit on both boards"
