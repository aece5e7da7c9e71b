#!/usr/bin/env python3
"""Executed instructions of every controller step, from QEMU's execution trace.

usage: firmware_trace.py RANGES TRACE ENTRY_NAME LOOP_STEPS [MAX]

RANGES is firmware_report.py's `--ranges` file (the functions reachable from the step); TRACE
is `qemu-system-arm -d in_asm,exec,nochain -dfilter RANGES` (without `-icount`, which may cut
blocks short): each translated block's instructions once ("IN:" listings), then one "Trace"
line per block executed. A step's instructions are those of the blocks from the entry of
ENTRY_NAME to the block that returns from it (`pop {.., pc}` or `bx lr` in ENTRY_NAME), its
callees included; library routines the plant shares with the controller, run between steps,
are not counted. The first LOOP_STEPS steps are the closed loop, the rest the firmware's
replay. Prints the mean and worst step of each and fails if the worst step exceeds MAX.
"""

import re
import sys


def main() -> int:
    ranges, trace, entry_name, loop_steps, *rest = sys.argv[1:]
    limit = float(rest[0]) if rest else None
    entry = end = None
    for line in open(ranges):
        span, name = line.split(maxsplit=1)
        if name.strip() == entry_name:
            entry, size = (int(v, 16) for v in span.split("+"))
            end = entry + size
    if entry is None:
        print(f"firmware: {entry_name} not in {ranges}", file=sys.stderr)
        return 1
    block = re.compile(r"\[[0-9a-f]+/([0-9a-f]+)/")
    ret = re.compile(r"\s(pop\s.*\bpc\b|bx\s+lr)")
    size, returns, start, steps, inside = {}, set(), None, [], False
    with open(trace, errors="replace") as f:
        for line in f:
            if line.startswith("Trace"):
                pc = int(block.search(line).group(1), 16)
                if pc == entry:
                    steps.append(0)
                    inside = True
                if inside:
                    steps[-1] += size[pc]
                    inside = pc not in returns
            elif line.startswith("IN:"):
                start = None
            elif line.startswith("0x"):
                pc = int(line.split(":", 1)[0], 16)
                if start is None:
                    start = pc
                    size[start] = 0
                    returns.discard(start)
                size[start] += 1
                if entry <= pc < end and ret.search(line):
                    returns.add(start)
    n = int(loop_steps)
    if len(steps) <= n:
        print(f"firmware: {len(steps)} steps traced, expected more than {n}", file=sys.stderr)
        return 1
    loop, replay = steps[:n], steps[n:]
    worst = max(max(loop), max(replay))
    print(
        f"traced_steps={len(steps)} loop_mean={sum(loop) / len(loop):.1f} loop_worst={max(loop)} "
        f"loop_best={min(loop)} replay_mean={sum(replay) / len(replay):.1f} "
        f"replay_worst={max(replay)}"
    )
    if limit is not None and worst > limit:
        print(f"firmware: bound exceeded: worst step {worst} > {limit:g} instructions",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
