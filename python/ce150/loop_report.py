"""The loop analysis's table and figure (``python -m ce150 loops OUTDIR``): closed-loop poles
and margins of the linear presets about the elevation range, and the best fixed elevation PID."""

from __future__ import annotations

import math
import os
from typing import List

import numpy as np

from ce150 import loops
from ce150._files import write_atomic

DEG = math.pi / 180.0
#: Table rows, degrees; the figure's grid is every 5°.
TABLE_ELEVATIONS = (-45, -30, -15, 0, 15, 20, 30, 45)


def _fmt(v: float, digits: int = 2) -> str:
    return "∞" if not math.isfinite(v) else f"{v:.{digits}f}"


def table() -> str:
    """Markdown: per preset and elevation, the worst closed-loop pole and the margins at u1."""
    lines = [
        "| preset | loop | " + " | ".join(f"{e:+d}°" for e in TABLE_ELEVATIONS) + " |",
        "| --- | --- | " + " | ".join("---" for _ in TABLE_ELEVATIONS) + " |",
    ]
    rows = [(p, True) for p in loops.LINEAR_PRESETS] + [("pid", False)]
    for preset, coupled in rows:
        pts = loops.analyse(preset, [e * DEG for e in TABLE_ELEVATIONS], coupled=coupled)
        cells = []
        for p in pts:
            cell = f"{p.worst:+.3f}"
            if p.worst < 0:
                cell += f" ({_fmt(p.gain_margin, 1)} dB, {_fmt(p.phase_margin, 1)}°)"
            cells.append(cell)
        loop = "both axes" if coupled else "elevation alone"
        lines.append(f"| `{preset}` | {loop} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def best_pid_line() -> str:
    grid = [e * DEG for e in range(-45, 46, 10)]
    out = []
    for coupled in (False, True):
        gains, worst = loops.best_pid(grid, coupled=coupled)
        loop = "both axes" if coupled else "elevation alone"
        out.append(
            f"- best fixed elevation PID over [−45°, +45°] ({loop}): kp = {gains['kp']:.3f}, "
            f"ki = {gains['ki']:.4f}, kd = {gains['kd']:.3f}; worst closed-loop pole "
            f"{worst:+.3f} s⁻¹"
        )
    return "\n".join(out) + "\n"


def write(outdir: str) -> List[str]:
    """Writes ``loops.md`` (table and the PID search) and ``loops-poles.png`` into `outdir`
    (atomically); returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(outdir, exist_ok=True)
    text = table() + "\n" + best_pid_line()
    md = os.path.join(outdir, "loops.md")

    def put_text(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)

    write_atomic(md, put_text)

    grid = np.arange(-45, 46, 5)
    fig, ax = plt.subplots(figsize=(7, 4))
    for preset, coupled, style in [(p, True, "-") for p in loops.LINEAR_PRESETS] + [
        ("pid", False, "--")
    ]:
        pts = loops.analyse(preset, [e * DEG for e in grid], coupled=coupled)
        label = preset + ("" if coupled else " (elevation alone)")
        ax.plot(grid, [p.worst for p in pts], style, marker="o", ms=3, label=label)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("trim elevation ψ [°]")
    ax.set_ylabel("largest real part of the closed-loop poles [1/s]")
    ax.set_title("Linearised closed loops about the elevation range")
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(outdir, "loops-poles.png")
    try:
        write_atomic(png, lambda tmp: fig.savefig(tmp, dpi=90, format="png"))
    finally:
        plt.close(fig)
    return [md, png]
