#!/usr/bin/env python3
"""Static checks and sizes of the firmware's controller step, from the linked ELF.

usage: firmware_report.py OBJDUMP NM ELF [--no-float] [--root FUNCTION] [--ranges FILE]

Builds the call graph of `ce150_controller_step` from the disassembly (every direct `bl`/`b`
target, and every function address in a function's literal pool, which is how size-optimised
Thumb code calls through a register), transitively, and fails if any reachable function is a
panic path, makes an indirect call whose target is not such a constant, or, with --no-float,
is a soft-float routine. `--root` starts the graph elsewhere (the negative control). Prints the
controller's code size (sum of the reachable functions), the read-only tables that code loads
the addresses of, their sum (the controller's flash), and the core's .data/.bss symbols.
`--ranges` writes the reachable functions' address ranges, one `0xSTART+0xSIZE NAME` a line, for
the instruction trace (firmware_trace.py).
"""

import bisect
import re
import struct
import subprocess
import sys

PANIC = re.compile(r"panic|unwrap_failed|expect_failed|rust_begin_unwind|slice_index|_fmt|unreachable")
# compiler-rt / compiler_builtins soft-float entry points (single and double precision).
SOFT_FLOAT = re.compile(
    r"^__aeabi_(f|d|i2f|ui2f|l2f|ul2f|i2d|ui2d|l2d|ul2d|f2|d2|cf|cd)|"
    r"^__(add|sub|mul|div|neg)(sf|df)3$|^__(eq|ne|lt|le|gt|ge|un)(sf|df)2$|"
    r"^__(fix|float)(un)?(s|d)?(si|di|sf|df)|^__extendsfdf2$|^__truncdfsf2$|"
    r"^<?libm::|^sqrtf?$|^(sin|cos|exp|log|pow)f?$"
)
ROOT = "ce150_controller_step"


def words_at(elf: str):
    """A reader of 32-bit little-endian words at virtual addresses of an ELF32 file's
    allocated sections (where literal pools live)."""
    data = open(elf, "rb").read()
    shoff, = struct.unpack_from("<I", data, 0x20)
    shentsize, shnum = struct.unpack_from("<HH", data, 0x2E)
    sections = []
    for i in range(shnum):
        _, typ, flags, addr, off, size = struct.unpack_from("<IIIIII", data, shoff + i * shentsize)
        if flags & 2 and typ == 1:  # SHF_ALLOC, SHT_PROGBITS
            sections.append((addr, off, size))

    def read(addr: int):
        for a, off, size in sections:
            if a <= addr and addr + 4 <= a + size:
                return struct.unpack_from("<I", data, off + addr - a)[0]
        return None

    return read


def main() -> int:
    objdump, nm, elf, *flags = sys.argv[1:]
    no_float = "--no-float" in flags
    root = flags[flags.index("--root") + 1] if "--root" in flags else ROOT
    ranges_file = flags[flags.index("--ranges") + 1] if "--ranges" in flags else None
    dis = subprocess.run(
        [objdump, "-d", "--no-show-raw-insn", "-C", elf], capture_output=True, text=True, check=True
    ).stdout
    funcs: dict = {}
    starts: dict = {}
    current = None
    header = re.compile(r"^([0-9a-f]+) <(.+)>:$")
    word = re.compile(r"\s\.word\s+0x([0-9a-f]+)")
    # `ldr rN, [pc, #k] @ 0xADDR`: a literal-pool load; the word at ADDR may be a callee.
    literal = re.compile(r"\sldr(?:\.w)?\s+r\d+, \[pc, #-?(?:0x)?[0-9a-f]+\]\s+@ 0x([0-9a-f]+)")
    read = words_at(elf)
    # Targets by address: demangled names contain '<' and '>' themselves.
    call = re.compile(r"\s(?:bl|blx|b|b\.w)\s+(?:0x)?([0-9a-f]+) <")
    indirect = re.compile(r"\sblx\s+r\d+")
    for line in dis.splitlines():
        m = header.match(line)
        if m and re.fullmatch(r"\$[atd](\..*)?", m.group(2)):
            continue  # ARM mapping symbols (code/data markers), not functions
        if m:
            current = m.group(2)
            starts[int(m.group(1), 16)] = current
            funcs[current] = {"calls": set(), "targets": set(), "indirect": False, "words": set()}
            continue
        if current is None:
            continue
        c = call.search(line)
        if c:
            funcs[current]["targets"].add(int(c.group(1), 16))
        if indirect.search(line):
            funcs[current]["indirect"] = True
        w = word.search(line)
        if w:
            funcs[current]["words"].add(int(w.group(1), 16) & ~1)
        lit = literal.search(line)
        if lit:
            v = read(int(lit.group(1), 16))
            if v is not None:
                funcs[current]["words"].add(v & ~1)
    # Branch targets to the functions containing them; literal-pool constants that are function
    # addresses are callees too (blx through a register).
    order = sorted(starts)
    def containing(addr):
        i = bisect.bisect_right(order, addr) - 1
        return starts[order[i]] if i >= 0 else None
    for name, f in funcs.items():
        f["calls"] |= {g for g in map(containing, f["targets"]) if g and g != name}
    for f in funcs.values():
        pool = {starts[a] for a in f["words"] if a in starts}
        f["calls"] |= pool
        if f["indirect"] and pool:
            f["indirect"] = False
    # A Rust path matches with or without its trailing `::h<hash>`.
    roots = [f for f in funcs if re.fullmatch(re.escape(root) + r"(::h[0-9a-f]{16})?", f)]
    if not roots:
        print(f"firmware: {root} not found in {elf}", file=sys.stderr)
        return 1
    seen, todo = set(), roots
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        todo.extend(funcs.get(f, {}).get("calls", ()))
    sizes = {}
    out = subprocess.run([nm, "-S", "-C", "--size-sort", elf], capture_output=True, text=True, check=True).stdout
    data = []
    objects = []  # read-only data: (address, size, name)
    for line in out.splitlines():
        parts = line.split(maxsplit=3)
        if len(parts) == 4:
            addr, size, kind, name = parts
            sizes[name] = int(size, 16)
            if kind.lower() in ("d", "b") and "ce150_core" in name:
                data.append((name, int(size, 16)))
            if kind.lower() == "r":
                objects.append((int(addr, 16), int(size, 16), name))
    # Tables the reachable code addresses through its literal pools are flash it needs too.
    pool_words = set().union(*(funcs.get(f, {}).get("words", set()) for f in seen))
    rodata = {name: size for a, size, name in objects if any(a <= w < a + size for w in pool_words)}
    if ranges_file:
        with open(ranges_file, "w") as f:
            for a in sorted(starts):
                if starts[a] in seen:
                    f.write(f"{a:#x}+{sizes.get(starts[a], 0):#x} {starts[a]}\n")
    bad = []
    for f in sorted(seen):
        if PANIC.search(f):
            bad.append(f"panic path reachable from the step: {f}")
        if funcs.get(f, {}).get("indirect"):
            bad.append(f"indirect call in {f}: the graph cannot prove what it reaches")
        if no_float and SOFT_FLOAT.search(f):
            bad.append(f"soft-float routine reachable from {root}: {f}")
    text = sum(sizes.get(f, 0) for f in seen)
    tables = sum(rodata.values())
    print(f"reachable_functions={len(seen)} controller_text_bytes={text} "
          f"controller_rodata_bytes={tables} controller_flash_bytes={text + tables} "
          f"core_data_bss_bytes={sum(s for _, s in data)}")
    for f in sorted(seen, key=lambda f: -sizes.get(f, 0)):
        print(f"  {sizes.get(f, 0):6d}  {f}")
    for name, size in sorted(rodata.items(), key=lambda kv: -kv[1]):
        print(f"  {size:6d}  {name} (read-only data)")
    for b in bad:
        print(f"firmware: {b}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
