"""An LQR design with integral action on both angles (LQI) on the plant's linearisation (extra
``[control]``): the first half of the ``lqr`` preset of issue 16, the design on the host. The
preset itself (an observer for the motor states, scheduling over the elevation, anti-windup,
the coefficients in the core's f32 and I8F24 step) is not implemented yet (docs/linear.md).

The augmented plant is the linearisation about the trim at (`elevation`, `azimuth`) with two
integrators ξ̇ = y − r of the angles' errors: ż = [[A, 0], [C, 0]] z + [[B], [0]] u, z = (x −
x₀, ξ), and the law u = u₀ − K z minimises ∫ zᵀQz + uᵀRu.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import control as ct
import numpy as np
import numpy.typing as npt

from ce150._native import Params, Plant

__all__ = ["DEFAULT_Q", "DEFAULT_R", "LqiDesign", "design"]

_Array = npt.NDArray[np.float64]

#: State weights (9 plant states in ``STATE_NAMES`` order, then the two error integrals).
DEFAULT_Q: _Array = np.diag([30.0, 1.0, 10.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0, 3.0])
#: Input weights (u1, u2), 1/MU².
DEFAULT_R: _Array = np.diag([1.0, 1.0])


@dataclass
class LqiDesign:
    """An LQI design about one operating point."""

    #: Gain K (2×11), MU per unit of the augmented state.
    gain: _Array
    #: The operating point: state (9,) and inputs (2,).
    state: _Array
    u: _Array
    #: Augmented A and B (11×11, 11×2).
    a: _Array
    b: _Array
    #: The designed closed-loop poles, eig(A − BK), s⁻¹.
    poles: npt.NDArray[np.complex128]


def _weight(m: _Array, n: int, name: str, definite: bool) -> _Array:
    m = np.asarray(m, dtype=np.float64)
    if m.shape != (n, n):
        raise ValueError(f"{name}: expected shape ({n}, {n}), got {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ValueError(f"{name}: every value must be finite")
    if not np.allclose(m, m.T):
        raise ValueError(f"{name}: must be symmetric")
    low = float(np.min(np.linalg.eigvalsh(m)))
    if (definite and low <= 0) or low < 0:
        kind = "positive definite" if definite else "positive semidefinite"
        raise ValueError(f"{name}: must be {kind} (smallest eigenvalue {low:.3g})")
    return m


def design(
    elevation: float = 0.0,
    azimuth: float = 0.0,
    *,
    q: Optional[_Array] = None,
    r: Optional[_Array] = None,
    params: Optional[Params] = None,
) -> LqiDesign:
    """The LQI gain about the trim at (`elevation`, `azimuth`) (rad) for weights `q` (11×11,
    symmetric positive semidefinite) and `r` (2×2, symmetric positive definite); a
    ``ValueError`` names the weight that is not, or the operating point the plant cannot hold."""
    qm = _weight(DEFAULT_Q if q is None else q, 11, "q", definite=False)
    rm = _weight(DEFAULT_R if r is None else r, 2, "r", definite=True)
    plant = Plant(params)
    x0, u0 = plant.operating_point(elevation, azimuth)
    a, b, c = plant.linearize(elevation, azimuth)
    aa = np.block([[a, np.zeros((9, 2))], [c, np.zeros((2, 2))]])
    bb = np.vstack([b, np.zeros((2, 2))])
    k, _, poles = ct.lqr(aa, bb, qm, rm)
    return LqiDesign(np.asarray(k), x0, np.array(u0), aa, bb, np.asarray(poles))
