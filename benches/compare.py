"""The same closed loop written four ways, timed in one process: the CE150 plant (model.md §2)
under the paper's DOB-SMC (reference filter, filtered-difference velocity, sign law, observer,
propeller inverse), the `nominal` step program, 40 s at 1 kHz.

1. python-control: plant and controller as discrete-time `nlsys` (the plant one RK4 step per
   sample), interconnected and run by `input_output_response`;
2. plain numpy + scipy: a Python loop, the plant in numpy with RK4, observer coefficients by
   `scipy.linalg.expm`;
3. ce150's Python `simulate`;
4. the Rust CLI (`ce150-sim run`, wall time of the process).

Run: `bash scripts/compare.sh` (builds the wheel and a venv with python-control). Prints each
time, the ratios, and each run's IAE as a check that it is the same loop.
"""

from __future__ import annotations

import math
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.linalg

import ce150

DT, T = 1e-3, 40.0
N = int(round(T / DT))
P = ce150.Params()
SC = ce150.Scenario.builtin("nominal").replace(duration=T, preset="paper")
REF = np.array([SC.reference_at(k * DT) for k in range(N)])
A_N = P.a_psi
GAINS = {"k": (4.0, 1.0), "k1": (1.8, 4.0), "l1": (0.6, 1.2), "l2": (1.7, 1.7)}
PROP = ((P.a1, P.b1), (P.a2, P.b2))
OMEGA_REF, TAU_V = 2.0, 0.005


def plant_rhs(x, u):
    psi, dpsi, phi, dphi, x1, w1, x2, w2, xr = x
    u1, u2 = u
    tau1 = P.a1 * w1 * abs(w1) + P.b1 * w1
    tau2 = P.a2 * w2 * abs(w2) + P.b2 * w2
    s, c = math.sin(psi), math.cos(psi)
    tau_r = P.k_r * (xr + (P.t_z / P.t_p) * (u1 - xr))
    return np.array([
        dpsi,
        (tau1 - P.c_cf * dphi * dphi * s * c - P.b_psi * dpsi - P.mgl * c - P.k_g * dphi * w1 * s) / P.a_psi,
        dphi,
        (tau2 - P.b_phi * dphi - tau_r) / (P.a_psi * c),
        (u1 - x1) / P.t1, (x1 - w1) / P.t1, (u2 - x2) / P.t2, (x2 - w2) / P.t2, (u1 - xr) / P.t_p,
    ])


def rk4(x, u, h=DT):
    k1 = plant_rhs(x, u)
    k2 = plant_rhs(x + 0.5 * h * k1, u)
    k3 = plant_rhs(x + 0.5 * h * k2, u)
    k4 = plant_rhs(x + h * k3, u)
    x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    # Inelastic hard stops (model.md §2).
    for i, lo, hi in ((0, P.psi_min, P.psi_max), (2, P.phi_min, P.phi_max)):
        if x[i] > hi or x[i] < lo:
            x[i] = min(max(x[i], lo), hi)
            if (x[i] >= hi and x[i + 1] > 0) or (x[i] <= lo and x[i + 1] < 0):
                x[i + 1] = 0.0
    return x


class Controller:
    """The paper preset in Python floats. State: per axis reference lags (3), velocity filter
    (q_prev, v), observer (v̂, d̂, q_prev, a)."""

    def __init__(self):
        a = OMEGA_REF * DT
        p = math.exp(-a)
        self.ref = (p, a * p, 0.5 * a * a * p)
        self.va = math.exp(-DT / TAU_V)
        self.obs = []
        for i in range(2):
            l1, l2 = GAINS["l1"][i], GAINS["l2"][i]
            phi = scipy.linalg.expm(np.array([[-l2, -1.0], [l1, 0.0]]) * DT)
            self.obs.append((phi[0, 0], phi[0, 1], phi[1, 0], phi[1, 1]))

    @staticmethod
    def initial(q, u_acc):
        # [lag1, lag2, lag3, q_prev, v, vhat, dhat, q_obs, a] per axis
        return [[q[i]] * 3 + [q[i], 0.0, 0.0, u_acc[i], q[i], u_acc[i]] for i in range(2)]

    def step(self, s, q, r):
        u = [0.0, 0.0]
        for i in range(2):
            x = s[i]
            p, ap, a2p = self.ref
            d1, d2, d3 = x[0] - r[i], x[1] - r[i], x[2] - r[i]
            x[0], x[1], x[2] = r[i] + p * d1, r[i] + ap * d1 + p * d2, r[i] + a2p * d1 + ap * d2 + p * d3
            qr, qdr, qddr = x[2], OMEGA_REF * (x[1] - x[2]), OMEGA_REF**2 * (x[0] - 2 * x[1] + x[2])
            x[4] = self.va * x[4] + (1 - self.va) / DT * (q[i] - x[3])
            x[3] = q[i]
            f00, f01, f10, f11 = self.obs[i]
            w = (q[i] - x[7]) / DT
            dv, dd = x[5] - w, x[6] - x[8]
            x[5], x[6], x[7] = w + f00 * dv + f01 * dd, x[8] + f10 * dv + f11 * dd, q[i]
            e, ed = q[i] - qr, x[4] - qdr
            sigma = ed + GAINS["k1"][i] * e
            qdd = qddr - GAINS["k1"][i] * ed - GAINS["k"][i] * (sigma > 0) + GAINS["k"][i] * (sigma < 0)
            acc = qdd + x[6]
            a, b = PROP[i]
            m = (math.sqrt(b * b + 4 * a * A_N * abs(acc)) - b) / (2 * a)
            ui = max(-1.0, min(1.0, math.copysign(m, acc)))
            x[8] = (a * ui * abs(ui) + b * ui) / A_N
            u[i] = ui
        return u


def initial_state():
    u1, u2 = P.trim(0.0)
    x = np.array([0.0, 0.0, 0.0, 0.0, u1, u1, u2, u2, u1])
    acc0 = [(a * u * abs(u) + b * u) / A_N for (a, b), u in zip(PROP, (u1, u2))]
    return x, Controller.initial([0.0, 0.0], acc0)


def iae(psi):
    return float(np.sum(np.abs(psi - REF[: len(psi), 0])) * DT)


def run_numpy():
    x, s = initial_state()
    ctl = Controller()
    psi = np.empty(N)
    for k in range(N):
        psi[k] = x[0]
        u = ctl.step(s, (x[0], x[2]), REF[k])
        x = rk4(x, u)
    return psi


def run_control():
    import control as ct

    ctl = Controller()
    x0, s0 = initial_state()
    flat0 = np.array([v for axis in s0 for v in axis])

    def unflat(xc):
        return [list(xc[:9]), list(xc[9:])]

    def ctl_update(t, xc, y, params):
        s = unflat(xc)
        ctl.step(s, (y[0], y[1]), (y[2], y[3]))
        return np.array(s[0] + s[1])

    def ctl_output(t, xc, y, params):
        return np.array(ctl.step(unflat(xc), (y[0], y[1]), (y[2], y[3])))

    plant = ct.nlsys(lambda t, x, u, p: rk4(x, u), lambda t, x, u, p: x[[0, 2]],
                     inputs=["u1", "u2"], outputs=["psi", "phi"], states=9, dt=DT, name="plant")
    controller = ct.nlsys(ctl_update, ctl_output, inputs=["psi", "phi", "psi_ref", "phi_ref"],
                          outputs=["u1", "u2"], states=18, dt=DT, name="controller")
    loop = ct.interconnect([plant, controller], inplist=["controller.psi_ref", "controller.phi_ref"],
                           outlist=["plant.psi"], connections=[
                               ["plant.u1", "controller.u1"], ["plant.u2", "controller.u2"],
                               ["controller.psi", "plant.psi"], ["controller.phi", "plant.phi"]], dt=DT)
    t = np.arange(N) * DT
    r = ct.input_output_response(loop, t, REF.T, np.concatenate([x0, flat0]))
    return np.asarray(r.outputs).reshape(-1)


def timed(f):
    t = time.perf_counter()
    out = f()
    return time.perf_counter() - t, out


def main() -> int:
    cli = os.environ.get("CE150_SIM_BIN", "target/release/ce150-sim")
    rows = []
    runs = [timed(lambda: ce150.simulate(SC)) for _ in range(5)]
    t_py, r = min(runs, key=lambda x: x[0])
    rows.append(("ce150 Python simulate (best of 5)", t_py, iae(r.psi)))
    with tempfile.TemporaryDirectory() as d:
        f = os.path.join(d, "s.toml")
        with open(f, "w") as fh:
            fh.write(f'base = "nominal"\nduration = {T}\n[controller]\npreset = "paper"\n')
        best = min(timed(lambda: subprocess.run([cli, "run", f, "--no-log"], check=True, capture_output=True))[0]
                   for _ in range(5))
    rows.append(("ce150-sim CLI (process wall time, best of 5)", best, float("nan")))
    t_np, psi = timed(run_numpy)
    rows.append(("numpy + scipy, Python loop", t_np, iae(psi)))
    t_ct, psi = timed(run_control)
    rows.append(("python-control nlsys + interconnect", t_ct, iae(psi)))
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print("| implementation | seconds | × ce150 Python | IAE ψ [rad·s] |")
    print("| --- | --- | --- | --- |")
    for name, t, e in rows:
        print(f"| {name} | {t:.4f} | {t / t_py:.1f} | {e:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
