"""ce150.gym: Gymnasium's own checker, the reward against its documented formula at the trim,
seeding, truncation at the scenario's duration, and bad actions."""

import numpy as np
import pytest

import ce150

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

from ce150 import gym as cgym  # noqa: E402


def short(name="rig", duration=0.2):
    return ce150.Scenario.builtin(name).replace(duration=duration)


def test_passes_gymnasiums_checker_with_and_without_velocities():
    for velocities in (False, True):
        env = cgym.CE150Env(short(), velocities=velocities)
        check_env(env, skip_render_check=True)
        assert env.observation_space.shape == ((6,) if velocities else (4,))


def test_registered_under_its_id():
    env = gymnasium.make(cgym.ENV_ID, scenario=short("nominal"))
    obs, info = env.reset(seed=0)
    assert obs.shape == (4,) and info == {}
    env.close()


def test_trim_commands_hold_the_trim_and_the_reward_is_the_effort_alone():
    # `nominal` starts hovering at (0, 0) with zero references for its first second.
    sc = short("nominal", 0.5)
    env = cgym.CE150Env(sc, effort_weight=0.3)
    obs, _ = env.reset(seed=1)
    _, u = ce150.Plant().operating_point(0.0, 0.0)
    action = np.array(u)
    total = 0.0
    for _ in range(100):
        obs, reward, terminated, truncated, _ = env.step(action)
        total += reward
        assert not terminated and not truncated
    assert np.max(np.abs(obs[:2])) < 1e-9
    # 100 samples of dt = 1 ms, error zero: -Σ dt λ (u1² + u2²).
    want = -100 * 1e-3 * 0.3 * (u[0] ** 2 + u[1] ** 2)
    assert abs(total - want) < 1e-9 * abs(want)


def test_a_seed_gives_the_same_episode_and_another_seed_another():
    env = cgym.CE150Env(short("rig"))  # quantised, noisy sensor
    rng = np.random.default_rng(3)
    actions = rng.uniform(-1.0, 1.0, (50, 2))

    def episode(seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for a in actions:
            out.append(env.step(a)[0])
        return np.array(out)

    a, b, c = episode(5), episode(5), episode(6)
    np.testing.assert_array_equal(a, b)
    assert np.any(a[:, :2] != c[:, :2])


def test_truncated_at_the_duration_then_refuses_until_reset():
    env = cgym.CE150Env(short("nominal", 0.05), frame_skip=7)
    env.reset(seed=0)
    steps = 0
    truncated = False
    while not truncated:
        _, _, _, truncated, _ = env.step(np.zeros(2))
        steps += 1
    assert steps == 8  # 50 samples in periods of 7: 7 full and a last of 1
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))
    env.reset()
    env.step(np.zeros(2))


def test_bad_actions_are_named():
    env = cgym.CE150Env(short())
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: expected shape"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="action: element 1"):
        env.step(np.array([0.5, np.nan]))
    with pytest.raises(ValueError):
        env.step(np.array(["a", "b"]))
    with pytest.raises(ValueError, match="frame_skip"):
        cgym.CE150Env(short(), frame_skip=0)
    with pytest.raises(ValueError, match="effort_weight"):
        cgym.CE150Env(short(), effort_weight=-1.0)
