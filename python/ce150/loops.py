"""Loop analysis of the presets whose law is linear near an operating point (extra
``[control]``): ``pid``; ``dob`` (α = 1) everywhere below saturation; ``actuator-aware`` inside
its boundary layer. ``paper`` (the sign law) has no linear region and is left out.

Nothing here re-writes a law. Each preset's controller is the Rust one (``ce150.Controller``),
identified about the trim: its responses to impulses of ±10⁻⁵ rad on one measured angle, their
central difference, are the Markov sequence of its linearisation, from which the eigensystem
realisation algorithm (Ho–Kalman/ERA, an SVD of the Hankel matrix) gives a minimal state-space
model; ``identify`` checks that the model reproduces the sequence. The plant is
``Plant.linearize`` discretised with a zero-order hold at the controller's sample time, so the
loop is the sampled one (no computation delay, as every built-in scenario but ``rig``).

- ``closed_loop_poles``: eigenvalues of the sampled closed loop, both axes, mapped to
  s = ln(z)/dt (s⁻¹);
- ``margins``: gain and phase margins of the elevation loop broken at the plant input u1 (the
  azimuth loop closed);
- ``best_pid``: the fixed elevation PID gains that minimise the worst real part of the
  closed-loop poles over the elevation range, the finding of ``docs/results.md``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import control as ct
import numpy as np
import numpy.typing as npt
import scipy.linalg
import scipy.optimize

from ce150._native import STATE_NAMES, Controller, Plant

__all__ = [
    "LINEAR_PRESETS",
    "LoopPoint",
    "analyse",
    "best_pid",
    "closed_loop_poles",
    "identify",
    "margins",
]

#: The presets with a linear region, in table order.
LINEAR_PRESETS = ("pid", "dob", "actuator-aware")

_Array = npt.NDArray[np.float64]
#: (A, B, C, D) of one axis's controller, from its measured angle (rad) to its command (MU).
Realisation = Tuple[_Array, _Array, _Array, float]

_EPS = 1e-5
# Hankel rows (more than any controller's order) 50 samples apart, and columns: spans of 2 s
# on both sides resolve the slowest controller poles (0 and the observer's −1.7 s⁻¹ of `dob`).
_ROWS, _STRIDE, _COLS = 40, 50, 2000


def _markov(
    preset: str, elevation: float, dt: float, axis: int, n: int, gains: Dict[str, float]
) -> _Array:
    _, u0 = Plant().operating_point(elevation, 0.0)
    q0 = (elevation, 0.0)
    runs = []
    for e in (-_EPS, _EPS):
        c = Controller(preset, dt, None, **gains)
        c.reset(q0[0], q0[1], u0[0], u0[1])
        out = np.empty((n, 2))
        for k in range(n):
            q = [q0[0], q0[1]]
            if k == 0:
                q[axis] += e
            out[k] = c.step(q[0], q[1], q0[0], q0[1])
        runs.append(out)
    # Central differences: a smooth nonlinearity (the propeller inverse's root) leaves an error
    # of order ε², not ε.
    h = (runs[1] - runs[0]) / (2 * _EPS)
    other = h[:, 1 - axis]
    if np.max(np.abs(other)) > 1e-9 * max(1.0, float(np.max(np.abs(h[:, axis])))):
        raise RuntimeError(f"{preset}: the axes' controllers are coupled; the analysis assumes not")
    return np.asarray(h[:, axis])


def identify(
    preset: str,
    elevation: float = 0.0,
    axis: int = 0,
    *,
    dt: float = 1e-3,
    rows: int = _ROWS,
    stride: int = _STRIDE,
    cols: int = _COLS,
    tol: float = 1e-7,
    gains: Optional[Dict[str, float]] = None,
) -> Realisation:
    """The linearisation of `preset`'s controller on `axis` (0 elevation, 1 azimuth) about the
    trim at `elevation` (rad): x⁺ = A x + B q, u = C x + D q in deviations, q in rad, u in MU.
    ``gains``: overrides as ``Controller`` takes them. The Hankel matrix has `rows` rows `stride` samples apart
    and `cols` columns (a long span at the cost of a small SVD). Raises ``RuntimeError`` if the
    realisation does not reproduce the impulse response to 10⁻⁶ of its peak."""
    n = max(rows - 1, 19) * stride + cols + 2
    h = _markov(preset, elevation, dt, axis, n, gains or {})
    # Dense first rows for the fast modes, then strided ones for the slow.
    offsets = np.unique(np.concatenate([np.arange(min(rows, 20)), np.arange(rows) * stride]))
    idx = offsets[:, None] + np.arange(cols)[None, :]
    h0 = h[1 + idx]
    h1 = h[2 + idx]
    u, s, vt = np.linalg.svd(h0, full_matrices=False)
    r = int(np.sum(s > tol * s[0]))
    sq = np.sqrt(s[:r])
    a = (u[:, :r] / sq).T @ h1 @ (vt[:r].T / sq)
    b = sq[:, None] * vt[:r, :1]
    c = u[:1, :r] * sq
    d = float(h[0])
    x = b
    worst = 0.0
    for k in range(1, n):
        worst = max(worst, abs(float((c @ x)[0, 0]) - h[k]))
        x = a @ x
    if worst > 1e-6 * float(np.max(np.abs(h))):
        raise RuntimeError(f"{preset}: the realisation misses the impulse response by {worst:.2e}")
    return a, b, c, d


@functools.lru_cache(maxsize=512)
def _plant(elevation: float, dt: float, coupled: bool) -> Tuple[_Array, _Array, _Array]:
    """The plant linearised at the trim and sampled with a zero-order hold; without
    `coupled`, the terms that couple the axes at the trim (the gyroscopic torque on the
    elevation, the reaction torque and the inertia's slope on the azimuth) are zeroed."""
    a, b, c = Plant().linearize(elevation, 0.0)
    if not coupled:
        i = {name: k for k, name in enumerate(STATE_NAMES)}
        a[i["elevation_rate"], i["azimuth_rate"]] = 0.0
        a[i["azimuth_rate"], i["elevation"]] = 0.0
        a[i["azimuth_rate"], i["reaction_lag"]] = 0.0
        b[i["azimuth_rate"], 0] = 0.0
    ad, bd = _zoh(a, b, dt)
    return ad, bd, c


def _loop(elevation: float, ctrl: Sequence[Realisation], dt: float, coupled: bool) -> _Array:
    """The sampled closed loop's matrix."""
    ad, bd, c = _plant(elevation, dt, coupled)
    n = ad.shape[0]
    (a1, b1, c1, d1), (a2, b2, c2, d2) = ctrl
    n1, n2 = a1.shape[0], a2.shape[0]
    m = n + n1 + n2
    big = np.zeros((m, m))
    # u1 = c1 x1 + d1 ψ, u2 = c2 x2 + d2 φ.
    k = np.zeros((2, m))
    k[0, :n] = d1 * c[0]
    k[0, n : n + n1] = c1[0]
    k[1, :n] = d2 * c[1]
    k[1, n + n1 :] = c2[0]
    big[:n] = np.hstack([ad, np.zeros((n, n1 + n2))]) + bd @ k
    big[n : n + n1, :n] = b1 @ c[:1]
    big[n : n + n1, n : n + n1] = a1
    big[n + n1 :, :n] = b2 @ c[1:]
    big[n + n1 :, n + n1 :] = a2
    return big


def _zoh(a: _Array, b: _Array, dt: float) -> Tuple[_Array, _Array]:
    n, m = b.shape
    e = scipy.linalg.expm(np.block([[a, b], [np.zeros((m, n + m))]]) * dt)
    return e[:n, :n], e[:n, n:]


def closed_loop_poles(
    elevation: float, ctrl: Sequence[Realisation], dt: float = 1e-3, coupled: bool = True
) -> npt.NDArray[np.complex128]:
    """Poles of the sampled closed loop about the trim at `elevation`, as s = ln(z)/dt (s⁻¹);
    `coupled=False`: each axis alone (see ``_plant``)."""
    big = _loop(elevation, ctrl, dt, coupled)
    z = np.linalg.eigvals(big).astype(complex)
    return np.asarray(np.log(z) / dt)


def margins(
    elevation: float, ctrl: Sequence[Realisation], dt: float = 1e-3, coupled: bool = True
) -> Tuple[float, float]:
    """(gain margin in dB, phase margin in degrees) of the elevation loop broken at u1, the
    azimuth loop closed (``inf`` where the loop never crosses). With an unstable closed loop
    they certify nothing (the table shows them for the stable points)."""
    ad, bd, c = _plant(elevation, dt, coupled)
    n = ad.shape[0]
    (a1, b1, c1, d1), (a2, b2, c2, d2) = ctrl
    n1, n2 = a1.shape[0], a2.shape[0]
    m = n + n1 + n2
    # Input v drives u1; u2 from the azimuth controller; output −(c1 x1 + d1 ψ).
    aa = np.zeros((m, m))
    aa[:n, :n] = ad + bd[:, 1:] @ (d2 * c[1:])
    aa[:n, n + n1 :] = bd[:, 1:] @ c2
    aa[n : n + n1, :n] = b1 @ c[:1]
    aa[n : n + n1, n : n + n1] = a1
    aa[n + n1 :, :n] = b2 @ c[1:]
    aa[n + n1 :, n + n1 :] = a2
    bb = np.zeros((m, 1))
    bb[:n] = bd[:, :1]
    cc = np.zeros((1, m))
    cc[0, :n] = -d1 * c[0]
    cc[0, n : n + n1] = -c1[0]
    loop = ct.ss(aa, bb, cc, np.zeros((1, 1)), dt)
    # On a dense grid up to the Nyquist frequency: every gain crossover (|L| = 1) gives a phase
    # margin 180° + ∠L, every phase crossover (∠L = −180° mod 360°) a gain margin −|L| in dB;
    # the smallest in magnitude count.
    w = np.logspace(-3, math.log10(math.pi / dt), 20000)
    fr = np.asarray(loop(np.exp(1j * w * dt))).reshape(-1)
    mag = np.abs(fr)
    ph = np.degrees(np.unwrap(np.angle(fr)))
    pm = math.inf
    for i in np.nonzero(np.diff(np.sign(mag - 1.0)))[0]:
        pm = min(pm, float(ph[i] % 360.0 - 180.0), key=abs)
    gm_db = math.inf
    shifted = ph % 360.0 - 180.0
    for i in np.nonzero((np.diff(np.sign(shifted)) != 0) & (np.abs(np.diff(shifted)) < 180))[0]:
        gm_db = min(gm_db, float(-20.0 * math.log10(mag[i])), key=abs)
    return gm_db, pm


@dataclass
class LoopPoint:
    """One operating point of one preset."""

    preset: str
    #: Elevation of the trim, rad.
    elevation: float
    #: Closed-loop poles, s⁻¹.
    poles: npt.NDArray[np.complex128]
    #: Gain margin (dB) and phase margin (°) at u1.
    gain_margin: float
    phase_margin: float

    @property
    def worst(self) -> float:
        """Largest real part of the closed-loop poles, s⁻¹ (> 0: unstable)."""
        return float(np.max(self.poles.real))


def analyse(
    preset: str,
    elevations: Sequence[float],
    dt: float = 1e-3,
    coupled: bool = True,
    **gains: float,
) -> List[LoopPoint]:
    """The closed loop of `preset` about the trim at each of `elevations` (rad)."""
    out = []
    for psi in elevations:
        ctrl = (
            identify(preset, psi, 0, dt=dt, gains=gains),
            identify(preset, psi, 1, dt=dt, gains=gains),
        )
        gm, pm = margins(psi, ctrl, dt, coupled)
        out.append(LoopPoint(preset, psi, closed_loop_poles(psi, ctrl, dt, coupled), gm, pm))
    return out


def best_pid(
    elevations: Sequence[float],
    dt: float = 1e-3,
    coupled: bool = True,
    starts: Optional[Sequence[Tuple[float, float, float]]] = None,
) -> Tuple[Dict[str, float], float]:
    """The elevation PID gains (kp, ki, kd; the preset's filter and azimuth loop) that minimise
    the worst real part of the closed-loop poles over `elevations`, by Nelder–Mead in log-gains
    from several starts. Returns the gains and that worst real part (s⁻¹). The PID controller
    is the same at every trim, so it is identified once per gain set."""
    az = identify("pid", 0.0, 1, dt=dt, stride=1, cols=600)

    def worst(logk: _Array) -> float:
        g = dict(zip(("elevation_kp", "elevation_ki", "elevation_kd"), np.exp(logk)))
        try:
            el = identify("pid", 0.0, 0, dt=dt, stride=1, cols=600, gains=g)
        except (RuntimeError, ValueError):
            return 1e3
        return max(
            float(np.max(closed_loop_poles(p, (el, az), dt, coupled).real)) for p in elevations
        )

    best: Tuple[float, Any] = (math.inf, None)
    for s in starts or [(0.1, 0.01, 0.1), (0.5, 0.1, 0.3)]:
        r = scipy.optimize.minimize(
            worst,
            np.log(s),
            method="Nelder-Mead",
            options={"xatol": 1e-3, "fatol": 1e-4, "maxiter": 150},
        )
        if r.fun < best[0]:
            best = (float(r.fun), r.x)
    kp, ki, kd = (float(v) for v in np.exp(best[1]))
    return {"kp": kp, "ki": ki, "kd": kd}, best[0]
