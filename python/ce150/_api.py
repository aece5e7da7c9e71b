"""simulate, sweep and read_mcap: thin Python around the native module."""

from __future__ import annotations

import json
import os
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ce150 import _native
from ce150._native import Scenario

ScenarioLike = Union[str, "os.PathLike[str]", Scenario]


def _scenario(scenario: ScenarioLike) -> Scenario:
    """A built-in name, a TOML path, or a Scenario (resolved as ``ce150-sim`` resolves it)."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        return Scenario.resolve(os.fspath(scenario))
    raise TypeError(
        f"scenario: expected a built-in name, a .toml path or a ce150.Scenario, "
        f"got {type(scenario).__name__}"
    )


#: Every array of a run (one per channel of the simulator's table): name -> (unit, topic,
#: dtype, description). The MCAP log has the same names (``t`` is its message time).
CHANNELS: Dict[str, Tuple[str, Optional[str], str, str]] = {
    name: (unit, topic, kind, description)
    for name, unit, topic, kind, description in _native.CHANNELS
}


@dataclass
class SimulationResult:
    """One run: the arrays (one entry per controller sample), metrics and the scenario.

    ``arrays`` has one array per channel of ``CHANNELS`` (name -> unit, MCAP topic, dtype,
    description), e.g. ``t`` (s), ``elevation`` and ``azimuth`` (rad), ``u1`` and ``u2`` (MU),
    ``u1_saturated`` (bool); they are attributes too: ``result.elevation`` is
    ``result.arrays["elevation"]``. ``metrics[axis][name]`` for axis ``"elevation"`` or
    ``"azimuth"`` and a name of ``METRIC_NAMES``, SI units.
    """

    scenario: Scenario
    preset: str
    arrays: Dict[str, np.ndarray]
    metrics: Dict[str, Dict[str, float]]
    table: str
    #: One array entry per this many controller samples (the metrics are at the full rate).
    every: int = 1

    def __getattr__(self, name: str) -> np.ndarray:
        arrays: Dict[str, np.ndarray] = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(f"'SimulationResult' has no attribute '{name}'")

    def to_mcap(self, path: Union[str, "os.PathLike[str]"], *, force: bool = False) -> str:
        """Writes the MCAP log `ce150-sim run` writes (atomically; an existing file is kept
        unless ``force``). Returns the path. Needs every channel at the full rate: for a
        decimated or partial log, ``ce150-sim run --log-every N --channels ...``."""
        if self.every != 1:
            raise ValueError(
                f"to_mcap needs the full-rate arrays (this result keeps 1 sample in {self.every});"
                " run ce150-sim run --log-every for a decimated log"
            )
        missing = [name for name in CHANNELS if name not in self.arrays]
        if missing:
            raise ValueError(
                f"to_mcap needs every channel (this result has no {', '.join(missing)});"
                " run ce150-sim run --channels for a log of some channels"
            )
        return os.fspath(
            _native.write_mcap(
                self.scenario, self.arrays, os.fspath(path), preset=self.preset, force=force
            )
        )


def simulate(
    scenario: ScenarioLike,
    *,
    every: int = 1,
    channels: Optional[Sequence[str]] = None,
    **overrides: Any,
) -> SimulationResult:
    """Runs a scenario (a built-in name, a TOML path or a Scenario) with the GIL released.

    ``preset`` runs another preset than the scenario's, as ``ce150-sim run --preset`` does: with
    that preset's published gains (the scenario's gain overrides belong to its own preset).
    Other ``overrides`` are those of ``Scenario.replace`` (``duration``, ``dt``, ``substeps``,
    ``uncertainty``, ``plant_seed``, ``gains``, ...). The numbers are those of ``ce150-sim run``
    for the same scenario, bit for bit.

    ``every=N`` keeps one sample in N and ``channels=[...]`` only those arrays (channel names or
    topics such as ``"/state"``; ``t`` always), so long runs fit in memory; the metrics are
    computed at the full rate either way.
    """
    if not isinstance(every, int) or isinstance(every, bool):
        raise TypeError(f"every: expected an int, got {type(every).__name__}")
    if every < 1:
        raise ValueError(f"every must be at least 1 (got {every})")
    if channels is not None and (
        isinstance(channels, str) or not all(isinstance(c, str) for c in channels)
    ):
        raise TypeError("channels: expected a list of channel or topic names")
    sc = _scenario(scenario)
    preset = overrides.pop("preset", None)
    if preset is not None and not isinstance(preset, str):
        raise TypeError(f"preset: expected a str, got {type(preset).__name__}")
    if overrides:
        sc = sc.replace(**overrides)
    p = preset if preset is not None else sc.preset
    names = None if channels is None else list(channels)
    arrays, metrics, table = _native.simulate(sc, preset=p, every=every, channels=names)
    return SimulationResult(sc, p, arrays, metrics, table, every)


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
            raise ValueError(
                f"metric: unknown {metric!r} (metrics: {', '.join(_native.METRIC_NAMES)})"
            )
        if axis not in _native.AXES:
            raise ValueError(f"axis: expected one of {', '.join(_native.AXES)}, got {axis!r}")
        return np.array([d.metrics[axis][metric] for d in self.draws if d.metrics is not None])

    def distribution(self, axis: str, metric: str) -> Dict[str, float]:
        """Median, 95th percentile (nearest rank) and worst, as ``ce150-sim sweep`` prints."""
        median, p95, worst = _native.distribution(self.values(axis, metric).tolist())
        return {"median": median, "p95": p95, "worst": worst}

    def worst(self) -> Optional[Draw]:
        """The successful draw ``ce150-sim sweep`` calls worst (largest IAE, both axes)."""
        ok = [d for d in self.draws if d.metrics is not None]
        i = _native.worst([d.metrics for d in ok if d.metrics is not None])
        return None if i is None else ok[i]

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
    if not isinstance(n, int) or isinstance(n, bool):
        raise TypeError(f"n: expected an int, got {type(n).__name__}")
    if n < 1:
        raise ValueError(f"n must be at least 1 (got {n})")
    sc = _scenario(scenario)
    p = preset if preset is not None else sc.preset
    # Checks n, the uncertainty and the scenario as ``ce150-sim sweep`` does, before any work.
    _native.sweep_range(sc, n, n, uncertainty=uncertainty, seed=seed, preset=p)
    if executor is None:
        raw = _native.sweep_range(sc, 0, n, uncertainty=uncertainty, seed=seed, preset=p)
        draws = _draws(raw)
    else:
        if chunk_size is None:
            size = max(1, n // 16)
        elif not isinstance(chunk_size, int) or isinstance(chunk_size, bool):
            raise TypeError(f"chunk_size: expected an int, got {type(chunk_size).__name__}")
        elif chunk_size < 1:
            raise ValueError(f"chunk_size must be at least 1 (got {chunk_size})")
        else:
            size = chunk_size
        if not callable(getattr(executor, "submit", None)):
            raise TypeError(
                f"executor: expected a concurrent.futures.Executor, got {type(executor).__name__}"
            )
        futures = [
            executor.submit(_sweep_chunk, sc, i, min(i + size, n), uncertainty, seed, p)
            for i in range(0, n, size)
        ]
        draws = sorted((d for f in futures for d in f.result()), key=lambda d: d.index)
    return SweepResult(sc, p, uncertainty, seed, draws)


@dataclass
class McapLog:
    """An MCAP log read back: per topic, a dict of numpy arrays (``log_time`` in ns plus one
    array per message field, named as the channels of ``CHANNELS``), and the metadata records
    by name. ``log.arrays`` (or ``log["elevation"]``) has every channel by the same names
    ``simulate`` uses, ``t`` in s."""

    topics: Dict[str, Dict[str, np.ndarray]]
    metadata: Dict[str, Dict[str, str]]

    @property
    def arrays(self) -> Dict[str, np.ndarray]:
        out: Dict[str, np.ndarray] = {}
        for name, (_unit, topic, _kind, _description) in CHANNELS.items():
            if topic is None:
                first = next((t for _, t, _, _ in CHANNELS.values() if t in self.topics), None)
                if first is not None:
                    out[name] = self.topics[first]["log_time"].astype(np.float64) / 1e9
            elif topic in self.topics and name in self.topics[topic]:
                out[name] = self.topics[topic][name]
        return out

    def __getitem__(self, name: str) -> Dict[str, np.ndarray] | np.ndarray:
        if name in self.topics:
            return self.topics[name]
        arrays = self.arrays
        if name in arrays:
            return arrays[name]
        raise KeyError(f"{name!r} is neither a topic nor a channel of this log")


def read_mcap(path: Union[str, "os.PathLike[str]"]) -> McapLog:
    """Reads a log written by ``ce150-sim run`` or ``SimulationResult.to_mcap`` with the
    ``mcap`` package. A file that is not a readable MCAP log raises ``ValueError`` naming it;
    one that cannot be opened, ``OSError``."""
    from mcap.reader import make_reader

    name = os.fspath(path)
    columns: Dict[str, Dict[str, List[Any]]] = {}
    try:
        with open(name, "rb") as f:
            reader = make_reader(f)
            for _schema, channel, message in reader.iter_messages():
                cols = columns.setdefault(channel.topic, {"log_time": []})
                cols["log_time"].append(message.log_time)
                for k, v in json.loads(message.data).items():
                    cols.setdefault(k, []).append(v)
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    except OSError as e:
        raise OSError(e.errno, f"cannot read {name!r}: {e.strerror or e}") from e
    except Exception as e:  # the mcap package's own errors: a damaged or foreign file
        raise ValueError(f"{name!r} is not a readable MCAP log: {type(e).__name__}: {e}") from e
    topics = {
        t: {k: np.array(v, dtype=np.uint64 if k == "log_time" else None) for k, v in cols.items()}
        for t, cols in columns.items()
    }
    return McapLog(topics, metadata)


#: A log for ``identify``: a path (CSV ``t,u1,u2,psi,phi`` or MCAP), a ``McapLog``, or a dict of
#: 1-D float64 arrays ``t, u1, u2, psi, phi`` (s, MU, MU, rad, rad) with an optional ``name``.
LogLike = Union[str, "os.PathLike[str]", McapLog, Dict[str, Any]]


def _log(log: LogLike) -> Union[str, Dict[str, Any]]:
    """A path as a string, a McapLog as its commands and measured angles, a dict as it is."""
    if isinstance(log, McapLog):
        a = log.arrays
        missing = [
            k for k in ("t", "u1", "u2", "elevation_measured", "azimuth_measured") if k not in a
        ]
        if missing:
            raise ValueError(
                f"McapLog has no {', '.join(missing)} (record /command and /measurement)"
            )
        return {
            "t": a["t"],
            "u1": a["u1"].astype(np.float64),
            "u2": a["u2"].astype(np.float64),
            "psi": a["elevation_measured"].astype(np.float64),
            "phi": a["azimuth_measured"].astype(np.float64),
            "name": "McapLog",
        }
    if isinstance(log, (str, os.PathLike)):
        return os.fspath(log)
    if isinstance(log, dict):
        return log
    raise TypeError(
        f"log: expected a path, a McapLog or a dict of arrays, got {type(log).__name__}"
    )


@dataclass
class IdentificationResult:
    """What ``identify`` found: the fitted ``params``, per free parameter its ``stderr``,
    95 % ``interval`` and whether the data ``determined`` it, the ``correlation`` matrix (rows
    and columns in the order of ``free``), the NRMSE ``fit`` (elevation, azimuth) % per fitting
    log and per ``validation`` log, and the ``warnings``. The numbers are the CLI's."""

    native: _native.Identification
    logs: List[Union[str, Dict[str, Any]]]
    validation: Dict[str, Tuple[float, float]] = field(default_factory=dict)

    @property
    def params(self) -> _native.Params:
        return self.native.params

    @property
    def free(self) -> List[str]:
        return self.native.free

    @property
    def stderr(self) -> Dict[str, float]:
        return dict(self.native.stderr)

    @property
    def interval(self) -> Dict[str, Tuple[float, float]]:
        return dict(self.native.interval)

    @property
    def determined(self) -> Dict[str, bool]:
        return dict(self.native.determined)

    @property
    def correlation(self) -> np.ndarray:
        return self.native.correlation

    @property
    def fit(self) -> Dict[str, Tuple[float, float]]:
        return dict(self.native.fit)

    @property
    def warnings(self) -> List[str]:
        return self.native.warnings

    def simulate(self, log: Optional[LogLike] = None) -> Dict[str, Any]:
        """The fitted model on ``log`` (default: the first fitting log): ``fit`` (elevation,
        azimuth) %, and ``t``, the measured and the simulated ``elevation``/``azimuth`` arrays
        (simulated NaN in the warm-up), each segment started from its fitted state."""
        raw = self.logs[0] if log is None else _log(log)
        fit, elevation, azimuth = self.native.simulate(raw)
        measured = _measured(raw)
        return {"fit": fit, "elevation": elevation, "azimuth": azimuth, **measured}

    def report(self) -> str:
        """The report ``ce150-sim identify`` prints."""
        return self.native.report(list(self.validation.items()))

    def to_toml(self) -> str:
        """The parameter file ``ce150-sim identify --out`` writes."""
        names = [x if isinstance(x, str) else str(x.get("name", "arrays")) for x in self.logs]
        return self.native.to_toml(names)


def _measured(raw: Union[str, Dict[str, Any]]) -> Dict[str, np.ndarray]:
    """``t`` and the measured angles of a log, for plotting against the simulation."""
    if isinstance(raw, dict):
        return {
            "t": np.asarray(raw["t"]),
            "elevation_measured": np.asarray(raw["psi"]),
            "azimuth_measured": np.asarray(raw["phi"]),
        }
    with open(raw, "rb") as f:
        is_mcap = f.read(8).startswith(b"\x89MCAP")
    if is_mcap:
        a = read_mcap(raw).arrays
        return {
            "t": a["t"],
            "elevation_measured": a["elevation_measured"],
            "azimuth_measured": a["azimuth_measured"],
        }
    data = np.genfromtxt(raw, delimiter=",", names=True)
    return {"t": data["t"], "elevation_measured": data["psi"], "azimuth_measured": data["phi"]}


def identify(
    logs: Sequence[LogLike],
    *,
    fix: Union[Sequence[str], Dict[str, Optional[float]], None] = None,
    free: Optional[Sequence[str]] = None,
    validate: Optional[Sequence[LogLike]] = None,
    segment: float = 1.0,
    warmup: float = 5.0,
    threads: int = 0,
) -> IdentificationResult:
    """Fits the plant's parameters to ``logs`` as ``ce150-sim identify`` does (see
    docs/identification.md): ``fix`` names parameters to hold (a dict also gives values),
    ``free`` adds parameters to fit, ``validate`` logs are scored with the fitted model. Bad
    input raises ``ValueError`` with the CLI's message."""
    if isinstance(logs, (str, os.PathLike, dict, McapLog)):
        logs = [logs]
    raw = [_log(x) for x in logs]
    if isinstance(fix, dict):
        fixes = [(k, None if v is None else float(v)) for k, v in fix.items()]
    else:
        fixes = [(k, None) for k in (fix or [])]
    native = _native.identify(raw, fixes, list(free or []), segment, warmup, threads)
    result = IdentificationResult(native, raw)
    for i, v in enumerate(validate or []):
        rv = _log(v)
        fit, _, _ = native.simulate(rv)
        name = rv if isinstance(rv, str) else str(rv.get("name", f"validation {i}"))
        result.validation[name] = fit
    return result
