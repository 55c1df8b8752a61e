"""Dense rewards (issue #16): doing the task scores above doing nothing, on short episodes;
the default reward stays the registered one."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import bsc_gym  # noqa: F401
from bsc_gym.errors import ConfigError
from bsc_gym.human_models.presets import make_operator
from bsc_gym.human_models.recording import run_operator

CASES = [("bsc/QuadrotorAcrobatics-v0", "quadrotor", 1000),
         ("bsc/ExcavatorTrenchLoad-v0", "excavator", 600),
         ("bsc/ExcavatorTrenchLoad-v1", "excavator", 600)]


def _return(env_id: str, task: str, steps: int, preset: str, reward: str) -> tuple[float, dict]:
    env = gym.make(env_id, max_episode_steps=steps, task={"reward": reward})
    op = make_operator(preset, task=task, dt=float(env.unwrapped.dt))
    run = run_operator(env, op, cycles=50, seed=5001)
    env.close()
    return float(np.sum(run.rewards)), run.metrics


@pytest.mark.parametrize(("env_id", "task", "steps"), CASES)
def test_skilled_run_scores_above_idle_under_dense_reward(env_id, task, steps):
    skilled, metrics = _return(env_id, task, steps, "skilled", "dense")
    idle, _ = _return(env_id, task, steps, "noop", "dense")
    assert metrics["completed_cycles"] >= 1  # the skilled run did the task
    assert skilled > idle + 1.0


def test_dense_terms_are_in_info_and_sum_to_the_reward():
    env = gym.make("bsc/ExcavatorTrenchLoad-v1", task={"reward": "dense"})
    env.reset(seed=0)
    _, reward, *_, info = env.step(np.array([0.0, -0.5, 0.5, 0.0], dtype=np.float32))
    names = ("reward_delivery", "reward_fill", "reward_approach", "reward_loss",
             "reward_stall")
    assert all(n in info for n in names)
    assert reward == pytest.approx(sum(info[n] for n in names))


@pytest.mark.parametrize(("env_id", "m"), [("bsc/QuadrotorAcrobatics-v0", 3),
                                         ("bsc/UR5MaterialHandling-v0", 7)])
def test_default_reward_unchanged_by_the_selector(env_id, m):
    """``reward="default"`` is what the registered id gives (same seeded rollout)."""
    out = []
    for kwargs in ({}, {"task": {"reward": "default"}}):
        env = gym.make(env_id, **kwargs)
        env.reset(seed=3)
        rng = np.random.default_rng(3)
        out.append([env.step(rng.uniform(-1, 1, m).astype(np.float32))[1] for _ in range(50)])
        env.close()
    assert out[0] == out[1]


@pytest.mark.parametrize("env_id", ["bsc/QuadrotorAcrobatics-v0", "bsc/UR5MaterialHandling-v0"])
def test_unknown_reward_is_a_clear_error(env_id):
    with pytest.raises(ConfigError, match="reward: expected one of .*'dense'.*got 'sparse'"):
        gym.make(env_id, task={"reward": "sparse"})


class _Still:
    """Holds the ISNA device at rest (7 axes)."""

    operator_id = "still"

    def reset(self, *, seed, plan):
        pass

    def act(self, observation, info):
        return np.zeros(7)

    def traits(self):
        return {}


def test_ur5_surface_skilled_isna_run_scores_above_idle_under_dense_reward():
    from bsc_gym.human_models.surface_operator import make_surface_operator
    from bsc_gym.wrappers import HybridForceMotion

    returns = []
    for op in ("skilled", None):
        env = HybridForceMotion(gym.make("bsc/UR5SurfaceTracking-v0", task={"reward": "dense"},
                                         max_episode_steps=1200))
        operator = _Still() if op is None else make_surface_operator(
            op, interface="isna", dt=float(env.unwrapped.dt))
        run = run_operator(env, operator, cycles=1, seed=5001)
        returns.append(float(np.sum(run.rewards)))
        env.close()
    assert returns[0] > returns[1] + 1.0


def test_abb_skilled_game_controller_run_scores_above_idle_under_dense_reward():
    from bsc_gym.human_models.camera_operator import make_camera_operator
    from bsc_gym.wrappers import GameControllerInterface

    returns = []
    for op in ("skilled", None):
        env = GameControllerInterface(gym.make("bsc/ABBTrophyInspection-v0",
                                               task={"reward": "dense"}, max_episode_steps=1300))
        operator = _Stick(env.action_space.shape[0]) if op is None else make_camera_operator(
            op, dt=float(env.unwrapped.dt))
        run = run_operator(env, operator, cycles=1, seed=5001,
                           options={"objects": ("ball", "cube", "can")})
        returns.append(float(np.sum(run.rewards)))
        env.close()
    assert returns[0] > returns[1] + 5.0


class _Stick(_Still):
    """A game controller left at rest (``m`` axes)."""

    def __init__(self, m):
        self.m = m

    def act(self, observation, info):
        return np.zeros(self.m)


HANDLING_TERMS = ("reward_approach", "reward_grasp", "reward_lift", "reward_placed",
                  "reward_loose", "reward_time")


def test_ur5_handling_scripted_pick_and_place_scores_above_idle_under_dense_reward():
    from bsc_gym.envs.ur5_surface.handling_script import PickAndPlaceScript

    returns = []
    for scripted in (True, False):
        env = gym.make("bsc/UR5MaterialHandling-v0", task={"reward": "dense"},
                       max_episode_steps=1500)
        operator = PickAndPlaceScript.for_env(env) if scripted else _Still()
        sums: list[float] = []

        def add_terms(obs, action, info, sums=sums):
            sums.append(sum(info[n] for n in HANDLING_TERMS))

        run = run_operator(env, operator, cycles=1, seed=5001, on_step=add_terms)
        assert sums == pytest.approx(run.rewards.tolist(), rel=1e-12, abs=1e-15)
        returns.append(float(np.sum(run.rewards)))
        if scripted:
            assert run.metrics["placed"] == 1 and run.terminated  # the script did the task
        env.close()
    assert returns[1] <= 0.0  # idle: only the time cost
    assert returns[0] > returns[1] + 10.0


def test_ur5_handling_dense_reward_costs_a_dropped_block():
    from bsc_gym.envs.ur5_surface.handling_script import PickAndPlaceScript

    env = gym.make("bsc/UR5MaterialHandling-v0", task={"reward": "dense"})
    script = PickAndPlaceScript.for_env(env)
    obs, info = env.reset(seed=5001)
    script.reset(seed=0, plan=env.unwrapped.plan)
    while "lift" not in info["events"]:
        obs, _, _, _, info = env.step(script.act(obs, info))
    loose, rewards = 0.0, []
    for _ in range(100):  # open 3 cm above the seat: the block falls back into A
        _, reward, terminated, _, info = env.step(np.array([0] * 6 + [-1], np.float32))
        loose += info["reward_loose"]
        rewards.append(reward)
    assert not terminated and info["metrics"]["placed"] == 0
    assert -0.5 < loose < -0.1  # 5 per metre of the fall (about 3 cm) and its bounce
    assert sum(rewards) < loose  # and the pad, left 3 cm above the block, is farther from it
    env.close()
