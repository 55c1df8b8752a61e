"""OperatorInTheLoop for RL (issue #16): residual scale, replace, deviation cost, errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bsc_gym  # noqa: F401
from bsc_gym.human_models.presets import make_operator
from bsc_gym.wrappers import OperatorInTheLoop
from bsc_gym.wrappers.operator_in_loop import combine

QUAD = "bsc/QuadrotorAcrobatics-v0"


def _wrapped(**kwargs):
    env = gym.make(QUAD, max_episode_steps=200)
    return OperatorInTheLoop(env, {"preset": "skilled", "task": "quadrotor"}, **kwargs)


def test_combine_modes():
    u_h, a = np.array([0.5, -0.5, 0.0]), np.array([1.0, 1.0, -1.0])
    assert np.allclose(combine("additive", u_h, a, 0.3), [0.8, -0.2, -0.3])
    assert np.allclose(combine("additive", u_h, a), [1.0, 0.5, -1.0])
    assert np.allclose(combine("replace", u_h, a), a)
    with pytest.raises(ValueError, match="assist"):
        combine("mix", u_h, a)


def test_residual_scale_bounds_what_a_random_copilot_changes():
    env = _wrapped(residual_scale=0.1)
    obs, info = env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(50):
        u_h = obs[-3:].astype(np.float64)
        obs, _, term, trunc, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        applied = info["command"] if "command" in info else None
        if applied is not None:
            assert np.all(np.abs(np.asarray(applied) - u_h) <= 0.1 + 1e-6)
        if term or trunc:
            break


def test_deviation_penalty_is_a_reward_term():
    plain, cost = _wrapped(assist="replace"), _wrapped(assist="replace", deviation_penalty=2.0)
    plain.reset(seed=2)
    cost.reset(seed=2)
    a = np.ones(3, dtype=np.float32)
    _, r0, *_ = plain.step(a)
    _, r1, *_, info = cost.step(a)
    assert info["reward_deviation"] < 0
    assert r1 == pytest.approx(r0 + info["reward_deviation"])


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="residual_scale"):
        _wrapped(residual_scale=0.0)
    with pytest.raises(ValueError, match="deviation_penalty"):
        _wrapped(deviation_penalty=-1.0)


class _Blind:
    """An operator that declares no dimension and reads a 23-wide observation."""

    operator_id = "blind"

    def reset(self, *, seed, plan):
        pass

    def act(self, observation, info):
        return np.asarray(observation)[[0, 22]] * np.ones((3, 2))[:, 0]

    def traits(self):
        return {}


def test_operator_that_cannot_read_the_observation_gets_a_named_error():
    env = gym.make(QUAD)
    with pytest.raises(ValueError, match="dimension mismatch.*observation of shape"):
        OperatorInTheLoop(env, _Blind()).reset(seed=0)


def test_excavator_operator_on_ur5_is_a_named_dimension_mismatch():
    env = gym.make("bsc/UR5SurfaceTracking-v0")
    with pytest.raises(ValueError, match="dimension mismatch"):
        OperatorInTheLoop(env, make_operator("novice"))


@pytest.mark.parametrize("kwargs", [{"residual_scale": 0.3},
                                    {"assist": "replace", "deviation_penalty": 0.5}])
def test_gymnasium_and_sb3_checkers_pass(kwargs):
    from stable_baselines3.common.env_checker import check_env as sb3_check

    check_env(_wrapped(**kwargs), skip_render_check=True)
    sb3_check(_wrapped(**kwargs), warn=True)
