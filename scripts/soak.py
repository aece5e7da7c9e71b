"""Soak run: hours of the `rig` scenario with faults on a schedule, as one would try a controller
before leaving it on a rig overnight. Reports wall time, peak resident memory, the fault
counter against the injected faults, and the worst tracking error of each period; with
--check it asserts the bounds (exit 1 if one is missed).

  python scripts/soak.py                      # 24 simulated hours, periods of one hour
  python scripts/soak.py --hours 0.1667 --period 120 --check   # the test command's 10 minutes

Each period repeats the same reference cycle (60 s of steps on both axes) and the same faults:
a 5 ms NaN burst on both encoders and a 20 ms dropout of the elevation encoder every cycle, a
saturating gust (30 rad/s² on the elevation for 0.3 s) every cycle, and once a period a 2 s
stuck azimuth encoder and a 200 ms loss of the command link (the motors keep the last command
they received; the controller does not know).

Needs the `mcap` package (the test venv has it) and the CLI (CE150_SIM_BIN or a release build).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CYCLE = 60.0  # s
# (at, elevation, azimuth) holds of one cycle, degrees.
HOLDS = [(0.0, 0.0, 0.0), (15.0, 20.0, 60.0), (30.0, -10.0, -60.0), (45.0, 0.0, 0.0)]
GUST = 30.0  # rad/s², well beyond what the main rotor can hold against
GUST_SECONDS = 0.3
CHANNELS = "elevation,azimuth,elevation_reference,azimuth_reference,fault"
LOG_RATE = 100  # Hz


def scenario(duration: float, period: float) -> str:
    cycles = int(duration // CYCLE) + 1
    out = [
        'base = "rig"',
        'name = "soak"',
        f'description = "soak: {duration:g} s of rig with faults on a schedule"',
        f"duration = {duration!r}",
    ]
    for axis, col in (("elevation", 1), ("azimuth", 2)):
        for c in range(cycles):
            for h in HOLDS:
                out += [f"[[reference.{axis}]]", f"at = {c * CYCLE + h[0]!r}", f"hold_deg = {h[col]!r}"]
    out += [
        "[[disturbance.elevation]]", 'kind = "pulse"', "at = 46.0",
        f"duration = {GUST_SECONDS!r}", f"every = {CYCLE!r}", f"value = {GUST!r}",
    ]
    out += [
        "[[fault]]", 'kind = "nan"', "at = 16.0", "duration = 0.0045", f"every = {CYCLE!r}",
        "[[fault]]", 'kind = "stuck"', 'axis = "elevation"', "at = 17.0", "duration = 0.0195",
        f"every = {CYCLE!r}",
        "[[fault]]", 'kind = "stuck"', 'axis = "azimuth"', "at = 31.0", "duration = 1.9995",
        f"every = {period!r}",
        "[[fault]]", 'kind = "command_loss"', "at = 2.0", "duration = 0.1995", f"every = {period!r}",
    ]
    return "\n".join(out) + "\n"


def worst_per_period(log: Path, period: float) -> list[float]:
    from mcap.reader import make_reader

    worst: dict[int, float] = {}
    with open(log, "rb") as f:
        state: dict[int, float] = {}
        for _schema, channel, message in make_reader(f).iter_messages(topics=["/state", "/reference"]):
            v = json.loads(message.data)
            k = message.log_time
            if channel.topic == "/state":
                state[k] = v["elevation"], v["azimuth"]  # type: ignore[assignment]
            else:
                q = state.pop(k, None)
                if q is None:
                    continue
                t = k / 1e9
                # Steady state only: the last 5 s of each 15 s hold (right after a step the
                # error is the step itself, the same in every period whatever the controller).
                if (t % 15.0) < 10.0:
                    continue
                e = max(abs(q[0] - v["elevation_reference"]), abs(q[1] - v["azimuth_reference"]))  # type: ignore[index]
                p = int(t // period)
                worst[p] = max(worst.get(p, 0.0), e)
    return [worst[p] for p in sorted(worst)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hours", type=float, default=24.0, help="simulated hours (default 24)")
    ap.add_argument("--period", type=float, default=3600.0, help="report period, s (default 3600)")
    ap.add_argument("--check", action="store_true", help="assert the bounds")
    ap.add_argument("--keep", type=Path, help="keep the log at this path")
    a = ap.parse_args()
    duration = round(a.hours * 3600.0 / a.period) * a.period
    cli = os.environ.get("CE150_SIM_BIN") or str(
        Path(__file__).resolve().parents[1] / "target" / "release" / "ce150-sim"
    )
    with tempfile.TemporaryDirectory(prefix="ce150-soak-") as tmp:
        tmp_path = Path(tmp)
        (tmp_path / "soak.toml").write_text(scenario(duration, a.period))
        log = a.keep or tmp_path / "soak.mcap"
        start = time.monotonic()
        run = subprocess.run(
            [cli, "run", str(tmp_path / "soak.toml"), "--out", str(log), "--force",
             "--log-rate", str(LOG_RATE), "--channels", CHANNELS],
            capture_output=True, text=True,
        )
        wall = time.monotonic() - start
        if run.returncode != 0:
            print(run.stderr, file=sys.stderr)
            return 1
        peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        faults = next(line for line in run.stdout.splitlines() if line.startswith("faults:"))
        rejected, injected = (int(w) for w in faults.split() if w.isdigit())
        worst = worst_per_period(log, a.period)
        size = log.stat().st_size
    print(f"soak: {duration / 3600:g} simulated hours of rig in {wall:.1f} s wall, "
          f"peak resident {peak_mb:.1f} MB, log {size / 1e6:.1f} MB at {LOG_RATE} Hz")
    print(f"faults: {rejected} samples rejected by the fault policy, {injected} injected "
          f"({5 * int(duration // CYCLE)} of them NaN)")
    print("worst steady-state |e| per period, deg: " + ", ".join(f"{w * 57.29577951308232:.3f}" for w in worst))
    if not a.check:
        return 0
    failed = []
    if peak_mb >= 100:
        failed.append(f"peak resident {peak_mb:.1f} MB (bound 100 MB)")
    nan_samples = 5 * int(duration // CYCLE)
    if rejected < nan_samples:
        # Every NaN sample must be rejected; a dropout or a stuck encoder repeats a plausible
        # value, which the policy rejects only once it is implausible (docs/fault-policy.md).
        failed.append(f"{rejected} samples rejected, fewer than the {nan_samples} NaN samples injected")
    if len(worst) < 2 or abs(worst[-1] - worst[0]) > 0.1 * worst[0]:
        failed.append(f"drift: first period {worst[0]:.6f} rad, last {worst[-1]:.6f} rad (bound 10 %)")
    for f in failed:
        print(f"soak: FAILED: {f}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
