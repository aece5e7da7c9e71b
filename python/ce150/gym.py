"""The CE150 as a Gymnasium environment (extra ``[gym]``), registered as ``ce150/CE150-v0``.

An episode is a scenario (a built-in name, a TOML path or a ``ce150.Scenario``) run open loop:
the agent's action is the commands (u1, u2) in MU, in [-1, 1], held for one control period
(``frame_skip`` samples of the scenario's dt); the plant, its parameter deviations, the
disturbances, the references and the sensor (quantisation, noise) are the scenario's; its sensor
faults, computation delay and controller are not used.

- Observation (float64): measured elevation and azimuth (rad), their references (rad), and with
  ``velocities=True`` the true elevation and azimuth rates (rad/s); the space is a box of
  ±2π rad and ±50 rad/s.
- Reward per period: ``-sum(dt * (e_elevation**2 + e_azimuth**2 + effort_weight * (u1**2 +
  u2**2)))`` over its samples, e = reference - true angle (rad), u the applied (saturated)
  commands: rad²·s, 0 at best.
- The episode is truncated at the scenario's duration (never terminated); ``reset(seed=s)``
  reseeds the sensor noise, so a seed and a sequence of actions give the same episode.

Actions are checked like the rest of the package: shape (2,), every value finite (a
``ValueError`` naming ``action``); values beyond ±1 are saturated by the plant.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from ce150._api import ScenarioLike, _scenario
from ce150._native import Episode

__all__ = ["ENV_ID", "CE150Env"]

#: The id ``gymnasium.make`` knows the environment by.
ENV_ID = "ce150/CE150-v0"

_Obs = npt.NDArray[np.float64]
_ANGLE_BOUND = 2 * np.pi
_RATE_BOUND = 50.0


class CE150Env(gymnasium.Env[_Obs, _Obs]):
    """The CE150 over a scenario; see the module's docs for observation, action and reward."""

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        scenario: ScenarioLike = "nominal",
        *,
        velocities: bool = False,
        effort_weight: float = 0.01,
        frame_skip: int = 1,
    ) -> None:
        self._episode = Episode(
            _scenario(scenario),
            velocities=velocities,
            effort_weight=effort_weight,
            frame_skip=frame_skip,
        )
        # Angles and references within ±2π rad, rates within ±50 rad/s: far beyond the stops
        # and anything the rig does, so only a broken run leaves the box.
        high = np.array([_ANGLE_BOUND] * 4 + [_RATE_BOUND] * 2)[: self._episode.observation_size]
        self.observation_space = spaces.Box(-high, high, dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        #: Seconds per step.
        self.period = self._episode.period

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[_Obs, Dict[str, Any]]:
        super().reset(seed=seed)
        return self._episode.reset(seed), {}

    def step(self, action: _Obs) -> Tuple[_Obs, float, bool, bool, Dict[str, Any]]:
        a = action
        if type(a) is not np.ndarray or a.dtype != np.float64:
            a = np.asarray(action, dtype=np.float64)
        obs, reward, truncated = self._episode.step(a)
        return obs, reward, False, truncated, {}


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="ce150.gym:CE150Env")
