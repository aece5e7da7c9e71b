"""Gain tuning by optimisation over a scenario's metrics (scipy's differential evolution).

Example, the paper's preset retuned on a shortened ``nominal`` scenario::

    import ce150
    sc = ce150.Scenario.builtin("nominal").replace(duration=25.0)
    r = ce150.tune(sc, "paper", {"psi_k": (0.5, 8.0), "psi_k1": (0.5, 4.0),
                                 "psi_l1": (0.3, 30.0), "psi_l2": (1.0, 12.0)})
    print(r.gains, r.objective, r.baseline)

Every evaluation is one ``simulate`` (a few ms for a minute of flight), or, with
``draws > 0``, a sweep over that many parameter draws with the same seed every time (common
random numbers), scored by the worst draw: a robust design.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

from ce150 import _native
from ce150._api import ScenarioLike, _scenario, simulate, sweep

Metrics = Dict[str, Dict[str, float]]


def default_objective(m: Metrics) -> float:
    """IAE of both axes (rad·s) plus 5 × their worst steady-state error (rad) times the run's
    holds: rewards fast tracking and no limit cycle."""
    return sum(m[a]["iae"] + 5.0 * m[a]["sse_max"] for a in ("elevation", "azimuth"))


@dataclass
class TuneResult:
    """What ``tune`` found."""

    gains: Dict[str, float]
    objective: float
    baseline: float
    evaluations: int
    history: List[float] = field(default_factory=list)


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
    ``Controller``: ``k``, ``psi_k1``, ``phi_l2``, ...). With ``draws > 0`` the score is the
    worst over a sweep of that many draws. Invalid gain combinations score +inf."""
    from scipy.optimize import differential_evolution

    if preset not in _native.PRESETS:
        raise ValueError(f"unknown preset `{preset}` (presets: {', '.join(_native.PRESETS)})")
    if not bounds:
        raise ValueError("bounds: name at least one gain")
    names = list(bounds)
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
        return v if math.isfinite(v) else 1e30

    baseline = score({})
    res = differential_evolution(
        f,
        [tuple(map(float, bounds[n])) for n in names],
        maxiter=maxiter,
        popsize=popsize,
        seed=rng_seed,
        polish=False,
        tol=1e-6,
    )
    gains = dict(zip(names, map(float, res.x)))
    return TuneResult(gains, float(res.fun), baseline, int(res.nfev), history)
