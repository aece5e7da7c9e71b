"""simulate, sweep and read_mcap: thin Python around the native module."""

from __future__ import annotations

import json
import os
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from ce150 import _native
from ce150._native import Scenario

ScenarioLike = Union[str, "os.PathLike[str]", Scenario]


def _scenario(scenario: ScenarioLike) -> Scenario:
    """A built-in name, a TOML path, or a Scenario."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        s = os.fspath(scenario)
        if s in Scenario.builtins():
            return Scenario.builtin(s)
        if s.endswith(".toml") or os.path.exists(s):
            return Scenario.load(s)
        raise ValueError(
            f"unknown scenario `{s}` (built-in: {', '.join(Scenario.builtins())}; "
            "or a path to a .toml file)"
        )
    raise TypeError(
        f"scenario: expected a built-in name, a .toml path or a ce150.Scenario, "
        f"got {type(scenario).__name__}"
    )


@dataclass
class SimulationResult:
    """One run: the arrays (one entry per controller sample), metrics and the scenario.

    Arrays: ``t`` (s); ``psi``, ``phi`` (rad) and ``psi_dot``, ``phi_dot`` (rad/s), the true
    state; ``w1``, ``w2`` rotor speeds (MU); ``psi_measured``, ``phi_measured``; ``psi_ref``,
    ``phi_ref`` (raw references) and ``psi_ref_smoothed``, ``phi_ref_smoothed``; ``u1``, ``u2``
    (MU); ``saturated1``, ``saturated2``, ``fault`` (bool); ``psi_sigma``, ``phi_sigma``
    (rad/s); ``psi_disturbance_estimate``, ``phi_disturbance_estimate`` (rad/s², τ̂_dis/a_N);
    ``psi_velocity_estimate``, ``phi_velocity_estimate`` (rad/s); ``psi_disturbance``,
    ``phi_disturbance`` (applied, rad/s²). Also attributes: ``result.psi`` is
    ``result.arrays["psi"]``.
    """

    scenario: Scenario
    preset: str
    arrays: Dict[str, np.ndarray]
    metrics: Dict[str, Dict[str, float]]
    table: str

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(f"'SimulationResult' has no attribute '{name}'")

    def to_mcap(self, path: Union[str, "os.PathLike[str]"], *, force: bool = False) -> str:
        """Writes the MCAP log `ce150-sim run` writes (atomically; an existing file is kept
        unless ``force``). Returns the path."""
        return os.fspath(
            _native.write_mcap(
                self.scenario, self.arrays, os.fspath(path), preset=self.preset, force=force
            )
        )


def simulate(scenario: ScenarioLike, **overrides: Any) -> SimulationResult:
    """Runs a scenario (a built-in name, a TOML path or a Scenario) with the GIL released.

    ``overrides`` are those of ``Scenario.replace`` (``preset``, ``duration``, ``dt``,
    ``substeps``, ``uncertainty``, ``plant_seed``, ``gains``, ...). The numbers are those of
    ``ce150-sim run`` for the same scenario, bit for bit.
    """
    sc = _scenario(scenario)
    if overrides:
        sc = sc.replace(**overrides)
    arrays, metrics, table = _native.simulate(sc)
    return SimulationResult(sc, sc.preset, arrays, metrics, table)


@dataclass
class Draw:
    """One draw of a sweep: its index and seed, the relative deviation of each coefficient
    (order of ``PARAMETER_NAMES``), and metrics (as ``SimulationResult.metrics``) or the error."""

    index: int
    seed: int
    relative: List[float]
    metrics: Optional[Dict[str, Dict[str, float]]] = None
    error: Optional[str] = None

    @property
    def ok(self) -> bool:
        return self.error is None

    def deviations(self) -> Dict[str, float]:
        """Relative deviation by parameter name."""
        return dict(zip(_native.PARAMETER_NAMES, self.relative))


@dataclass
class SweepResult:
    """A Monte Carlo sweep: every draw, sorted by index."""

    scenario: Scenario
    preset: str
    uncertainty: float
    seed: int
    draws: List[Draw] = field(default_factory=list)

    def values(self, axis: str, metric: str) -> np.ndarray:
        """One metric of one axis ("elevation" or "azimuth") over the successful draws."""
        if metric not in _native.METRIC_NAMES:
            raise ValueError(f"metric: unknown `{metric}` (metrics: {', '.join(_native.METRIC_NAMES)})")
        if axis not in ("elevation", "azimuth"):
            raise ValueError(f"axis: expected 'elevation' or 'azimuth', got {axis!r}")
        return np.array([d.metrics[axis][metric] for d in self.draws if d.metrics is not None])

    def distribution(self, axis: str, metric: str) -> Dict[str, float]:
        """Median, 95th percentile (nearest rank) and worst, as ``ce150-sim sweep`` prints."""
        v = np.sort(self.values(axis, metric))
        if v.size == 0:
            return {"median": float("nan"), "p95": float("nan"), "worst": float("nan")}
        rank = min(max(int(np.ceil(0.95 * v.size)), 1), v.size)
        return {"median": float(np.median(v)), "p95": float(v[rank - 1]), "worst": float(v[-1])}

    def worst(self) -> Optional[Draw]:
        """The successful draw with the largest IAE summed over both axes."""
        ok = [d for d in self.draws if d.metrics is not None]
        if not ok:
            return None
        return max(ok, key=lambda d: d.metrics["elevation"]["iae"] + d.metrics["azimuth"]["iae"])  # type: ignore[index]

    @property
    def failures(self) -> List[Draw]:
        return [d for d in self.draws if d.error is not None]


def _draws(raw: Sequence[Dict[str, Any]]) -> List[Draw]:
    return [
        Draw(r["index"], r["seed"], list(r["relative"]), r.get("metrics"), r.get("error"))
        for r in raw
    ]


def _sweep_chunk(
    scenario: Scenario, start: int, stop: int, uncertainty: float, seed: int, preset: Optional[str]
) -> List[Draw]:
    """One chunk of a sweep, for an executor's worker (module level, so it pickles)."""
    return _draws(
        _native.sweep_range(
            scenario, start, stop, uncertainty=uncertainty, seed=seed, preset=preset, threads=1
        )
    )


def sweep(
    scenario: ScenarioLike,
    n: int,
    uncertainty: float = 0.3,
    seed: int = 0,
    executor: Optional[Executor] = None,
    *,
    preset: Optional[str] = None,
    chunk_size: Optional[int] = None,
) -> SweepResult:
    """Monte Carlo over ``n`` uniform ±``uncertainty`` draws of the plant's coefficients.

    Without ``executor`` it runs in Rust on all cores (GIL released, Ctrl-C stops it). With
    one, chunks of draws go through ``executor.submit`` (a process pool, Dask's
    ``Client.get_executor()``, ...). Draw i depends only on (seed, i), so the numbers are the
    same either way.
    """
    if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= 10_000_000:
        raise ValueError(f"n must be an integer in 1..=10000000 (got {n!r})")
    sc = _scenario(scenario)
    p = preset if preset is not None else sc.preset
    if executor is None:
        raw = _native.sweep_range(sc, 0, n, uncertainty=uncertainty, seed=seed, preset=p)
        draws = _draws(raw)
    else:
        size = chunk_size or max(1, n // 16)
        futures = [
            executor.submit(_sweep_chunk, sc, i, min(i + size, n), uncertainty, seed, p)
            for i in range(0, n, size)
        ]
        draws = sorted((d for f in futures for d in f.result()), key=lambda d: d.index)
    return SweepResult(sc, p, uncertainty, seed, draws)


@dataclass
class McapLog:
    """An MCAP log read back: per topic, a dict of numpy arrays (``log_time`` in ns plus one
    array per message field), and the metadata records by name."""

    topics: Dict[str, Dict[str, np.ndarray]]
    metadata: Dict[str, Dict[str, str]]

    def __getitem__(self, topic: str) -> Dict[str, np.ndarray]:
        return self.topics[topic]


def read_mcap(path: Union[str, "os.PathLike[str]"]) -> McapLog:
    """Reads a log written by ``ce150-sim run`` or ``SimulationResult.to_mcap`` with the
    ``mcap`` package."""
    from mcap.reader import make_reader

    columns: Dict[str, Dict[str, List[Any]]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for _schema, channel, message in reader.iter_messages():
            cols = columns.setdefault(channel.topic, {"log_time": []})
            cols["log_time"].append(message.log_time)
            for k, v in json.loads(message.data).items():
                cols.setdefault(k, []).append(v)
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    topics = {
        t: {
            k: np.array(v, dtype=np.uint64 if k == "log_time" else None)
            for k, v in cols.items()
        }
        for t, cols in columns.items()
    }
    return McapLog(topics, metadata)
