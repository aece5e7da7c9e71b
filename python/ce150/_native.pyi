"""Type stubs of the native module (checked against it by mypy's stubtest)."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Params",
    "Plant",
    "DisturbanceObserver",
    "Controller",
    "Scenario",
    "Episode",
    "Identification",
    "identify",
    "simulate",
    "write_mcap",
    "sweep_range",
    "distribution",
    "worst",
    "AXES",
    "CHANNELS",
    "GAINS",
    "GAIN_NAMES",
    "METRICS",
    "PRESETS",
    "PARAMETER_NAMES",
    "METRIC_NAMES",
    "STATE_NAMES",
    "INPUT_NAMES",
    "__version__",
]
AXES: List[str]
#: (name, unit, MCAP topic or None, dtype, description), one per recorded signal.
CHANNELS: List[Tuple[str, str, Optional[str], str, str]]
#: (name, unit, law or None for every law, description).
GAINS: List[Tuple[str, str, Optional[str], str]]
GAIN_NAMES: List[str]
#: (name, SI unit, description).
METRICS: List[Tuple[str, str, str]]
PRESETS: List[str]
PARAMETER_NAMES: List[str]
METRIC_NAMES: List[str]
#: The plant's state components, in ``Plant.state`` order.
STATE_NAMES: List[str]
#: The plant's inputs (u1, u2).
INPUT_NAMES: List[str]
__version__: str

_Metrics = Dict[str, Dict[str, float]]
_Path = Union[str, "os.PathLike[str]"]

@final
class Params:
    """The CE150 model's parameters (SI units; model.md §3)."""

    def __new__(cls, **overrides: float) -> "Params": ...
    def __getattr__(self, name: str) -> float: ...
    def to_dict(self) -> Dict[str, float]: ...
    @staticmethod
    def names() -> List[str]: ...
    def trim(self, elevation: float = 0.0) -> Tuple[float, float]: ...
    @staticmethod
    def _from_items(items: List[Tuple[str, float]]) -> "Params": ...
    def __reduce__(self) -> Tuple[Any, Tuple[List[Tuple[str, float]]]]: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Plant:
    """The CE150 plant (ψ, ψ̇, φ, φ̇, x₁, ω₁, x₂, ω₂, x_r)."""

    def __new__(
        cls, params: Optional[Params] = None, state: Optional[npt.NDArray[np.float64]] = None
    ) -> "Plant": ...
    @property
    def state(self) -> npt.NDArray[np.float64]: ...
    @state.setter
    def state(self, value: npt.NDArray[np.float64]) -> None: ...
    @property
    def params(self) -> Params: ...
    def trim(
        self, elevation: float = 0.0, azimuth: float = 0.0
    ) -> Tuple[npt.NDArray[np.float64], Tuple[float, float]]: ...
    def run(
        self,
        u: npt.NDArray[np.float64],
        dt: float,
        *,
        disturbance: Optional[npt.NDArray[np.float64]] = None,
    ) -> npt.NDArray[np.float64]: ...
    def linearize(
        self,
        elevation: float = 0.0,
        azimuth: float = 0.0,
        *,
        state: Optional[npt.NDArray[np.float64]] = None,
        u: Optional[npt.NDArray[np.float64]] = None,
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def operating_point(
        self, elevation: float = 0.0, azimuth: float = 0.0
    ) -> Tuple[npt.NDArray[np.float64], Tuple[float, float]]: ...
    def step(
        self,
        state: npt.NDArray[np.float64],
        u: npt.NDArray[np.float64],
        dt: float,
        d: Optional[npt.NDArray[np.float64]] = None,
    ) -> npt.NDArray[np.float64]: ...
    def derivatives(
        self,
        state: npt.NDArray[np.float64],
        u: Tuple[float, float],
        d: Optional[Tuple[float, float]] = None,
    ) -> npt.NDArray[np.float64]: ...

@final
class DisturbanceObserver:
    """The disturbance observer (28)–(35) of one axis."""

    def __new__(cls, l1: float, l2: float, dt: float) -> "DisturbanceObserver": ...
    def step(self, q: float, u_acc: float) -> Tuple[float, float]: ...
    def reset(self, q: float = 0.0, disturbance: float = 0.0) -> None: ...

@final
class Controller:
    """The two-axis cascade controller of a preset."""

    def __new__(
        cls,
        preset: str = "paper",
        dt: float = 1e-3,
        params: Optional[Params] = None,
        **gains: float,
    ) -> "Controller": ...
    def reset(
        self, elevation: float = 0.0, azimuth: float = 0.0, u1: float = 0.0, u2: float = 0.0
    ) -> None: ...
    def step(
        self,
        elevation: float,
        azimuth: float,
        elevation_reference: float,
        azimuth_reference: float,
    ) -> Tuple[float, float]: ...
    @property
    def preset(self) -> str: ...
    @property
    def sigma(self) -> Tuple[float, float]: ...
    @property
    def disturbance(self) -> Tuple[float, float]: ...
    @property
    def velocity(self) -> Tuple[float, float]: ...
    @property
    def reference_smoothed(self) -> Tuple[float, float]: ...
    @property
    def saturated(self) -> Tuple[bool, bool]: ...
    @property
    def fault(self) -> bool: ...

@final
class Episode:
    """A scenario's plant stepped by the caller's commands (what ``ce150.gym`` wraps)."""

    def __new__(
        cls,
        scenario: "Scenario",
        *,
        velocities: bool = False,
        effort_weight: float = 0.01,
        frame_skip: int = 1,
    ) -> "Episode": ...
    @property
    def observation_size(self) -> int: ...
    @property
    def periods(self) -> int: ...
    @property
    def period(self) -> float: ...
    @property
    def state(self) -> npt.NDArray[np.float64]: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.float64]: ...
    def step(
        self, action: npt.NDArray[np.float64]
    ) -> Tuple[npt.NDArray[np.float64], float, bool]: ...

@final
class Scenario:
    """A scenario: what ``ce150-sim run`` runs."""

    @staticmethod
    def builtin(name: str) -> "Scenario": ...
    @staticmethod
    def builtins() -> List[str]: ...
    @staticmethod
    def resolve(name: _Path) -> "Scenario": ...
    @staticmethod
    def load(path: _Path) -> "Scenario": ...
    @staticmethod
    def parse(text: str, *, name: str = "scenario") -> "Scenario": ...
    def replace(self, **overrides: Any) -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def substeps(self) -> int: ...
    @property
    def preset(self) -> str: ...
    @property
    def delay(self) -> bool: ...
    @property
    def uncertainty(self) -> float: ...
    def reference_at(self, t: float) -> Tuple[float, float]: ...
    def plant_params(self) -> Params: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> "Scenario": ...
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...
    def __eq__(self, other: object, /) -> bool: ...

def simulate(
    scenario: Scenario,
    *,
    preset: Optional[str] = None,
    every: int = 1,
    channels: Optional[List[str]] = None,
) -> Tuple[Dict[str, npt.NDArray[Any]], _Metrics, str]: ...
def write_mcap(
    scenario: Scenario,
    arrays: Dict[str, npt.NDArray[Any]],
    path: _Path,
    *,
    preset: Optional[str] = None,
    force: bool = False,
) -> str: ...
def sweep_range(
    scenario: Scenario,
    start: int,
    stop: int,
    *,
    uncertainty: float = 0.3,
    seed: int = 0,
    preset: Optional[str] = None,
    threads: int = 0,
) -> List[Dict[str, Any]]: ...
def distribution(values: List[float]) -> Tuple[float, float, float]: ...
def worst(metrics: List[_Metrics]) -> Optional[int]: ...

@final
class Identification:
    """The result of ``identify`` (the sim crate's identification)."""

    @property
    def params(self) -> Params: ...
    @property
    def free(self) -> List[str]: ...
    @property
    def stderr(self) -> List[Tuple[str, float]]: ...
    @property
    def interval(self) -> List[Tuple[str, Tuple[float, float]]]: ...
    @property
    def determined(self) -> List[Tuple[str, bool]]: ...
    @property
    def correlation(self) -> npt.NDArray[np.float64]: ...
    @property
    def fit(self) -> List[Tuple[str, Tuple[float, float]]]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def sigma(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    def report(self, validation: List[Tuple[str, Tuple[float, float]]] = ...) -> str: ...
    def to_toml(self, logs: List[str]) -> str: ...
    def simulate(
        self, log: Union[_Path, Dict[str, Any]]
    ) -> Tuple[Tuple[float, float], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

def identify(
    logs: Sequence[Union[_Path, Dict[str, Any]]],
    fix: List[Tuple[str, Optional[float]]] = ...,
    free: List[str] = ...,
    segment: float = ...,
    warmup: float = ...,
    threads: int = 0,
) -> Identification: ...
