import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import bsc_gym
from bsc_gym.registration import (
    ENV_TABLE,
    EnvEntry,
    kind_of,
    register_envs,
    registered_ids,
)


class TinyEnv(gym.Env):
    """A one-step env used to exercise the registration mechanism."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)

    def __init__(self, scale: float = 1.0):
        self.scale = scale

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(2, dtype=np.float32), {}

    def step(self, action):
        return np.zeros(2, dtype=np.float32), 0.0, True, False, {}


ENTRY = f"{__name__}:TinyEnv"


@pytest.fixture
def clean_registry():
    ids = ("bsc/RegTest-v0", "bsc/RegTest-ROS-v0")
    yield ids
    for i in ids:
        gym.registry.pop(i, None)


def test_entry_validates_id_forms():
    EnvEntry("bsc/Excavator-v0", ENTRY)
    EnvEntry("bsc/Excavator-ROS-v0", ENTRY, kind="hardware")
    with pytest.raises(ValueError, match="bsc/<Task>-v<N>"):
        EnvEntry("Excavator-v0", ENTRY)
    with pytest.raises(ValueError, match="bsc/<Task>-<Backend>-v<N>"):
        EnvEntry("bsc/Excavator-v0", ENTRY, kind="hardware")
    with pytest.raises(ValueError, match="entry_point"):
        EnvEntry("bsc/Excavator-v0", "no_colon")
    with pytest.raises(ValueError, match="kind"):
        EnvEntry("bsc/Excavator-v0", ENTRY, kind="cloud")  # type: ignore[arg-type]


def test_register_make_and_idempotence(clean_registry):
    sim, hw = clean_registry
    table = (
        EnvEntry(sim, ENTRY, kwargs={"scale": 2.0}, max_episode_steps=5),
        EnvEntry(hw, ENTRY, kind="hardware"),
    )
    assert register_envs(table) == [sim, hw]
    assert register_envs(table) == [sim, hw]  # second call is a no-op
    env = gym.make(sim)
    assert env.unwrapped.scale == 2.0
    assert env.spec.max_episode_steps == 5
    env.close()
    assert sim in registered_ids("sim") and sim not in registered_ids("hardware")
    assert hw in registered_ids("hardware") and hw not in registered_ids("sim")


def test_conflicting_entry_point_is_refused(clean_registry):
    sim, _ = clean_registry
    register_envs([EnvEntry(sim, ENTRY)])
    with pytest.raises(ValueError, match="already registered"):
        register_envs([EnvEntry(sim, "elsewhere:Other")])


def test_kind_of():
    assert kind_of("bsc/Quadrotor-v1") == "sim"
    assert kind_of("bsc/Quadrotor-ROS-v1") == "hardware"
    with pytest.raises(ValueError, match="env_id"):
        kind_of("bsc/quad")


def test_package_table_registered_on_import():
    for entry in ENV_TABLE:
        assert entry.id in gym.registry
    assert bsc_gym.registered_ids() == sorted(e.id for e in ENV_TABLE)


def test_module_prefix_imports_the_package():
    # gymnasium imports "bsc_gym" for an id of the form "bsc_gym:bsc/...", which is what
    # registers our ids in a fresh interpreter.
    code = (
        "import sys, gymnasium as gym\n"
        "assert 'bsc_gym' not in sys.modules\n"
        "try:\n"
        "    gym.make('bsc_gym:bsc/NoSuchTask-v0')\n"
        "except gym.error.Error:\n"
        "    pass\n"
        "assert 'bsc_gym' in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
