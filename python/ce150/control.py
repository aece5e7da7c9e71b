"""The CE150 for python-control (extra ``[control]``, python-control >= 0.10).

``statespace`` is the plant linearised by the core (``Plant.linearize``, analytic Jacobians) as
a ``control.StateSpace``; ``nonlinear_system`` is the plant as a discrete-time
``control.NonlinearIOSystem`` whose update function is the Rust RK4 step (``Plant.step``), so
``control.input_output_response`` runs the nonlinear plant. Names of states, inputs and outputs
come from the native module (``STATE_NAMES``, ``INPUT_NAMES``, ``AXES``).
"""

from __future__ import annotations

from typing import Any, Optional

import control as ct
import numpy as np
import numpy.typing as npt

from ce150._native import AXES, INPUT_NAMES, STATE_NAMES, Params, Plant

__all__ = ["nonlinear_system", "statespace"]


def statespace(
    elevation: float = 0.0,
    azimuth: float = 0.0,
    *,
    params: Optional[Params] = None,
    state: Optional[npt.NDArray[np.float64]] = None,
    u: Optional[npt.NDArray[np.float64]] = None,
) -> ct.StateSpace:
    """The plant linearised about the trim at (`elevation`, `azimuth`) (rad), or about `state`
    and `u` if both are given: ẋ = A x + B u, y = C x (deviations from the operating point),
    inputs (u1, u2) in MU, outputs (elevation, azimuth) in rad. Errors as ``Plant.linearize``.
    """
    a, b, c = Plant(params).linearize(elevation, azimuth, state=state, u=u)
    return ct.ss(
        a,
        b,
        c,
        np.zeros((c.shape[0], b.shape[1])),
        states=list(STATE_NAMES),
        inputs=list(INPUT_NAMES),
        outputs=list(AXES),
        name="ce150-linear",
    )


def nonlinear_system(
    dt: float = 0.001, *, params: Optional[Params] = None, name: str = "ce150"
) -> ct.NonlinearIOSystem:
    """The nonlinear plant sampled every `dt` s (one RK4 step of the core per sample, inputs
    held and saturated to ±u_max, hard stops): state as ``Plant.state``, inputs (u1, u2) in MU,
    outputs (elevation, azimuth) in rad. ``dt`` in (0, 0.1] s."""
    if not (isinstance(dt, (int, float)) and 0.0 < float(dt) <= 0.1):
        raise ValueError(f"dt must be in (0, 0.1] s (got {dt!r})")
    plant = Plant(params)
    step = plant.step
    h = float(dt)

    def update(
        _t: float, x: npt.NDArray[np.float64], u: npt.NDArray[np.float64], _p: Any
    ) -> npt.NDArray[np.float64]:
        return step(np.asarray(x, dtype=np.float64), np.asarray(u, dtype=np.float64), h)

    def output(
        _t: float, x: npt.NDArray[np.float64], _u: npt.NDArray[np.float64], _p: Any
    ) -> npt.NDArray[np.float64]:
        return np.asarray(x, dtype=np.float64)[[0, 2]]

    return ct.nlsys(
        update,
        output,
        states=list(STATE_NAMES),
        inputs=list(INPUT_NAMES),
        outputs=list(AXES),
        dt=h,
        name=name,
    )
