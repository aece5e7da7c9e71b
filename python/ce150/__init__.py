"""ce150: DOB-SMC attitude control of the Humosoft CE150 helicopter.

The stepper and the simulator are the Rust crates ``ce150-core`` and ``ce150-sim``; this package
drives them from numpy. Angles are in rad, times in s, commands in machine units (MU, ±1).
"""

from ce150._api import (
    CHANNELS,
    Draw,
    IdentificationResult,
    McapLog,
    SimulationResult,
    SweepResult,
    identify,
    read_mcap,
    simulate,
    sweep,
)
from ce150._native import (
    AXES,
    GAIN_NAMES,
    INPUT_NAMES,
    METRIC_NAMES,
    PARAMETER_NAMES,
    PRESETS,
    STATE_NAMES,
    Controller,
    DisturbanceObserver,
    Params,
    Plant,
    Scenario,
    __version__,
)
from ce150.tune import TuneResult, tune

__all__ = [
    "AXES",
    "CHANNELS",
    "GAIN_NAMES",
    "INPUT_NAMES",
    "METRIC_NAMES",
    "PARAMETER_NAMES",
    "PRESETS",
    "STATE_NAMES",
    "Controller",
    "DisturbanceObserver",
    "Draw",
    "IdentificationResult",
    "McapLog",
    "Params",
    "Plant",
    "Scenario",
    "SimulationResult",
    "SweepResult",
    "TuneResult",
    "__version__",
    "identify",
    "read_mcap",
    "simulate",
    "sweep",
    "tune",
]
