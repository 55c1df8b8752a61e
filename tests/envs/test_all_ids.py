"""Every registered id passes Gymnasium's and SB3's checkers, seeds, pickles, renders."""

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bsc_gym
from bsc_gym.registration import registered_ids

SIM_IDS = registered_ids("sim")
HARDWARE_IDS = registered_ids("hardware")


def test_there_is_at_least_one_sim_id():
    assert SIM_IDS, "no simulation id is registered"


@pytest.mark.parametrize("env_id", SIM_IDS)
def test_gymnasium_check_env(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any checker warning fails the test
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", SIM_IDS)
def test_sb3_check_env(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env, warn=True)
    env.close()


@pytest.mark.parametrize("env_id", SIM_IDS)
def test_make_with_module_prefix(env_id):
    env = gym.make(f"bsc_gym:{env_id}")
    assert env.spec.id == env_id
    env.close()


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    infos = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        infos.append((r, info["t"], info["q"].copy()))
    return np.array(out), infos


@pytest.mark.parametrize("env_id", SIM_IDS)
def test_seeded_determinism(env_id):
    actions = np.random.default_rng(0).uniform(-1, 1, (150,) + gym.make(env_id).action_space.shape)
    a_obs, a_inf = rollout(gym.make(env_id), 3, actions)
    b_obs, b_inf = rollout(gym.make(env_id), 3, actions)
    np.testing.assert_array_equal(a_obs, b_obs)
    for x, y in zip(a_inf, b_inf, strict=True):
        assert x[0] == y[0] and x[1] == y[1]
        np.testing.assert_array_equal(x[2], y[2])
    c_obs, _ = rollout(gym.make(env_id), 4, actions)
    assert not np.array_equal(a_obs[0], c_obs[0])


@pytest.mark.parametrize("env_id", SIM_IDS)
def test_pickle_round_trip_continues_identically(env_id):
    env = gym.make(env_id)
    env.reset(seed=1)
    actions = np.random.default_rng(1).uniform(-1, 1, (40,) + env.action_space.shape)
    for a in actions[:20]:
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    for a in actions[20:]:
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2


@pytest.mark.parametrize("env_id", SIM_IDS)
def test_rgb_array_frames_have_the_declared_size(env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image
    env.close()


@pytest.mark.parametrize("env_id", SIM_IDS)
def test_mujoco_conventions(env_id):
    env = gym.make(env_id).unwrapped
    assert env.model is not None and env.data is not None
    assert env.dt == pytest.approx(env.frame_skip * env.model.opt.timestep)
    assert env.metadata["render_fps"] == round(1 / env.dt)


@pytest.mark.parametrize("env_id", SIM_IDS)
def test_bad_actions_raise(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    shape = env.action_space.shape
    with pytest.raises(ValueError, match="action: expected finite"):
        env.step(np.full(shape, np.nan))
    with pytest.raises(ValueError, match=r"action: expected shape"):
        env.step(np.zeros((shape[0] + 1,)))


def test_listed_ids_are_the_package_table():
    assert sorted(SIM_IDS + HARDWARE_IDS) == sorted(e.id for e in bsc_gym.ENV_TABLE)
