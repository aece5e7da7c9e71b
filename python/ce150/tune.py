"""Gain tuning by optimisation over a scenario's metrics (scipy's differential evolution).

Example, the paper's preset retuned on a shortened ``nominal`` scenario::

    import ce150
    sc = ce150.Scenario.builtin("nominal").replace(duration=25.0)
    r = ce150.tune(sc, "paper", {"elevation_k": (0.5, 8.0), "elevation_k1": (0.5, 4.0),
                                 "elevation_l1": (0.3, 30.0), "elevation_l2": (1.0, 12.0)})
    print(r.gains, r.objective, r.baseline)

Every evaluation is one ``simulate`` (a few ms for a minute of flight), or, with
``draws > 0``, a sweep over that many parameter draws with the same seed every time (common
random numbers), scored by the worst draw: a robust design.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Sequence, Tuple

from ce150 import _native
from ce150._api import ScenarioLike, _scenario, simulate, sweep

Metrics = Dict[str, Dict[str, float]]

#: The axes as ``metrics`` names them (elevation, azimuth); a gain name prefixed with one and
#: ``_`` sets that axis only, unprefixed both.
_AXES = tuple(_native.AXES)


def default_objective(m: Metrics) -> float:
    """Σ over both axes of IAE (rad·s) + 5 × ``sse_max`` (rad), the largest |error| in the
    steady-state window at the end of any hold of the reference: rewards fast tracking and
    penalises an offset or a limit cycle."""
    return sum(m[a]["iae"] + 5.0 * m[a]["sse_max"] for a in _AXES)


@dataclass
class TuneResult:
    """What ``tune`` found: the best ``gains``, their ``objective``, the ``baseline`` (the
    objective at the preset's own gains), the number of ``evaluations`` and every score in
    evaluation order (``history``, +inf for an invalid gain combination)."""

    gains: Dict[str, float]
    objective: float
    baseline: float
    evaluations: int
    history: List[float] = field(default_factory=list)


def _check_gain_names(names: Sequence[str]) -> None:
    """``ValueError`` for a name that is not a gain (the names ``Controller`` takes)."""
    known = _native.GAIN_NAMES
    valid = set(known) | {f"{a}_{g}" for a in _AXES for g in known}
    for n in names:
        if n not in valid:
            raise ValueError(
                f"bounds: unknown gain `{n}` (gains: {', '.join(known)}, each optionally "
                f"prefixed {' or '.join(a + '_' for a in _AXES)})"
            )


def _check_bounds(bounds: Mapping[str, Tuple[float, float]]) -> List[Tuple[float, float]]:
    """Each gain's (low, high) as floats: ``ValueError`` unless two finite numbers in order."""
    out = []
    for n, b in bounds.items():
        v = [float(x) for x in b]
        if len(v) != 2 or not (math.isfinite(v[0]) and math.isfinite(v[1]) and v[0] <= v[1]):
            raise ValueError(f"bounds[{n!r}]: expected finite (low, high), low <= high, got {b!r}")
        out.append((v[0], v[1]))
    return out


def tune(
    scenario: ScenarioLike,
    preset: str,
    bounds: Mapping[str, Tuple[float, float]],
    *,
    objective: Callable[[Metrics], float] = default_objective,
    draws: int = 0,
    uncertainty: float = 0.3,
    seed: int = 0,
    maxiter: int = 20,
    popsize: int = 8,
    rng_seed: int = 1,
) -> TuneResult:
    """Minimises ``objective(metrics)`` over the gains in ``bounds`` (names as for
    ``Controller``: ``k``, ``elevation_k1``, ``azimuth_l2``, ...), starting from the preset's
    own gains. With ``draws > 0`` the score is the worst over a sweep of that many draws.
    An unknown preset or gain name raises ``ValueError``; an invalid gain combination scores
    +inf."""
    from scipy.optimize import differential_evolution

    if preset not in _native.PRESETS:
        raise ValueError(f"unknown preset `{preset}` (presets: {', '.join(_native.PRESETS)})")
    if not bounds:
        raise ValueError("bounds: name at least one gain")
    names = list(bounds)
    limits = _check_bounds(bounds)
    _check_gain_names(names)
    sc = _scenario(scenario).replace(preset=preset)
    history: List[float] = []

    def score(gains: Dict[str, float]) -> float:
        try:
            s = sc.replace(gains=gains)
            if draws > 0:
                r = sweep(s, draws, uncertainty=uncertainty, seed=seed)
                vals = [objective(d.metrics) for d in r.draws if d.metrics is not None]
                if len(vals) < draws:
                    return math.inf
                return max(vals)
            return objective(simulate(s).metrics)
        except ValueError:
            return math.inf

    def f(x: Any) -> float:
        v = score(dict(zip(names, map(float, x))))
        history.append(v)
        # Differential evolution needs a finite number; +inf stays in the history.
        return v if math.isfinite(v) else 1e30

    baseline = score({})
    res = differential_evolution(
        f,
        limits,
        maxiter=maxiter,
        popsize=popsize,
        seed=rng_seed,
        polish=False,
        tol=1e-6,
    )
    gains = dict(zip(names, map(float, res.x)))
    return TuneResult(gains, float(res.fun), baseline, int(res.nfev), history)
