"""Step costs of the Python bridges, timed in one process:

1. ``ce150.control.nonlinear_system`` (the Rust RK4 step as python-control's update function)
   against the same plant written in Python (model.md §2, numpy, RK4, hard stops) as a
   discrete-time ``control.nlsys``, both run by ``control.input_output_response`` for 10 s at
   1 kHz; the final states agree as a check that it is the same plant;
2. one ``step`` of ``ce150.gym.CE150Env``, bare and through ``gymnasium.make`` (whose wrappers
   check the call order and the first step), in µs.

Run: ``bash scripts/bench-bridges.sh`` (builds the wheel and a venv with python-control and
gymnasium). Not part of the test command.
"""

from __future__ import annotations

import math
import platform
import sys
import time

import control as ct
import gymnasium
import numpy as np

import ce150
from ce150 import control as cc
from ce150 import gym as cgym

P = ce150.Params()
DT = 1e-3


def plant_rhs(x: np.ndarray, u: np.ndarray) -> np.ndarray:
    psi, dpsi, phi, dphi, x1, w1, x2, w2, xr = x
    u1, u2 = u
    tau1 = P.a1 * w1 * abs(w1) + P.b1 * w1
    tau2 = P.a2 * w2 * abs(w2) + P.b2 * w2
    s, c = math.sin(psi), math.cos(psi)
    tau_r = P.k_r * (xr + (P.t_z / P.t_p) * (u1 - xr))
    return np.array(
        [
            dpsi,
            (tau1 - P.c_cf * dphi * dphi * s * c - P.b_psi * dpsi - P.mgl * c
             - P.k_g * dphi * w1 * s) / P.a_psi,
            dphi,
            (tau2 - P.b_phi * dphi - tau_r) / (P.a_psi * c),
            (u1 - x1) / P.t1,
            (x1 - w1) / P.t1,
            (u2 - x2) / P.t2,
            (x2 - w2) / P.t2,
            (u1 - xr) / P.t_p,
        ]
    )


def rk4(x: np.ndarray, u: np.ndarray, h: float = DT) -> np.ndarray:
    u = np.clip(u, -P.u_max, P.u_max)
    k1 = plant_rhs(x, u)
    k2 = plant_rhs(x + 0.5 * h * k1, u)
    k3 = plant_rhs(x + 0.5 * h * k2, u)
    k4 = plant_rhs(x + h * k3, u)
    x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    for i, lo, hi in ((0, P.psi_min, P.psi_max), (2, P.phi_min, P.phi_max)):
        if x[i] >= hi or x[i] <= lo:
            x[i] = min(max(x[i], lo), hi)
            if (x[i] >= hi and x[i + 1] > 0) or (x[i] <= lo and x[i + 1] < 0):
                x[i + 1] = 0.0
    return np.clip(x, [-np.inf] * 4 + [-P.u_max] * 5, [np.inf] * 4 + [P.u_max] * 5)


def best(f, n: int = 3) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> int:
    print(f"{platform.processor() or platform.machine()}, Python {sys.version.split()[0]}, "
          f"python-control {ct.__version__}, gymnasium {gymnasium.__version__}")
    x0, u0 = ce150.Plant().operating_point(0.0, 0.0)
    t = np.arange(0.0, 10.0 + DT / 2, DT)
    u = np.tile(np.array(u0)[:, None], (1, t.size))
    u[0, t >= 1.0] += 0.05
    u[1, t >= 2.0] -= 0.1
    rust = cc.nonlinear_system(DT)
    py = ct.nlsys(lambda _t, x, u, _p: rk4(x, u), lambda _t, x, _u, _p: x[[0, 2]],
                  states=9, inputs=2, outputs=2, dt=DT)
    res = {}

    def run(sys_, key):
        res[key] = ct.input_output_response(sys_, t, u, x0)

    t_rust = best(lambda: run(rust, "rust"))
    t_py = best(lambda: run(py, "py"))
    diff = np.max(np.abs(res["rust"].states[:, -1] - res["py"].states[:, -1]))
    n = t.size
    print(f"input_output_response, {n} samples: Rust step {t_rust:.3f} s "
          f"({1e6 * t_rust / n:.1f} µs a sample), Python plant {t_py:.3f} s "
          f"({1e6 * t_py / n:.1f} µs a sample): {t_py / t_rust:.2f}× ; "
          f"final states differ by {diff:.2e}")
    if diff > 1e-9:
        print("the two plants disagree", file=sys.stderr)
        return 1

    for label, env in (
        ("bare CE150Env", cgym.CE150Env("nominal")),
        ("gymnasium.make", gymnasium.make(cgym.ENV_ID, scenario="nominal")),
    ):
        env.reset(seed=0)
        a = np.array(u0)
        m = 20_000

        def steps() -> None:
            for _ in range(m):
                env.step(a)

        dt_step = best(steps) / m
        print(f"{label}: step {1e6 * dt_step:.2f} µs (target ≤ 5 µs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
