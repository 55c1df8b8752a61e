"""Surrogate operators (policy + motor filters) and copilots' plumbing (issue #16)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import bsc_gym  # noqa: F401
from bsc_gym.errors import MissingExtraError
from bsc_gym.human_models.presets import make_operator
from bsc_gym.human_models.recording import run_operator
from bsc_gym.human_models.spec import OperatorSpec
from bsc_gym.rl.copilot import CopilotAssist, PopulationOperator, check_kind
from bsc_gym.rl.surrogate import (
    SURROGATE_PRESETS,
    PolicyOperator,
    SurrogateTraits,
    surrogate_population,
)

QUAD = "bsc/QuadrotorAcrobatics-v0"


def _env(steps: int = 1500) -> gym.Env:
    return gym.make(QUAD, max_episode_steps=steps)


def test_shipped_expert_surrogate_flies_a_lap():
    op = make_operator("surrogate-expert", task="quadrotor", dt=0.01)
    run = run_operator(_env(), op, cycles=1, seed=5003)
    assert run.metrics["laps_completed"] == 1 and run.metrics["crashes"] == 0


def test_presets_are_operators_through_make_operator_and_specs():
    for name in SURROGATE_PRESETS:
        op = make_operator(name, task="quadrotor", dt=0.01)
        assert op.traits()["kind"] == "surrogate" and op.dim == 3
    spec = OperatorSpec(population_seed=20_000, index=2, task="quadrotor", family="surrogate")
    op = spec.build(0.01)
    assert op.operator_id == "surrogate-s20000-02"
    assert op.traits() == surrogate_population(3, 20_000, task="quadrotor",
                                               dt=0.01)[2].traits()
    with pytest.raises(ValueError, match="surrogate-novice"):
        make_operator("surrogate-pro", task="quadrotor")


class _Const:
    """A stand-in policy: always the same action."""

    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1, 1, self.action.shape)

    def predict(self, obs, deterministic=True):
        return self.action, None


def test_motor_filters_act_on_the_policy_and_are_seeded():
    noisy = PolicyOperator(_Const([0.5, 0.5, 0.5]), SurrogateTraits(noisy_p=1.0), "n", dt=0.01)
    seq = []
    for _ in range(2):
        noisy.reset(seed=4, plan=None)
        seq.append([noisy.act(np.zeros(8), {}) for _ in range(5)])
    assert np.allclose(seq[0], seq[1]) and not np.allclose(seq[0][0], 0.5)
    one = PolicyOperator(_Const([0.2, -0.9, 0.5]), SurrogateTraits(max_axes=1), "a", dt=0.01)
    one.reset(seed=0, plan=None)
    assert np.allclose(one.act(np.zeros(8), {}), [0.0, -0.9, 0.0])


def test_zero_residual_copilot_leaves_the_operator_alone():
    """An untrained residual copilot (mean 0) flies exactly as the operator alone."""
    op = make_operator("skilled", task="quadrotor", dt=0.01)
    alone = run_operator(_env(400), op, cycles=1, seed=5004)
    assisted = run_operator(CopilotAssist(_env(400), _Const([0, 0, 0]), "residual"), op,
                            cycles=1, seed=5004)
    assert np.array_equal(alone.q, assisted.q)


def test_population_operator_draws_its_member_from_the_seed():
    members = [PolicyOperator(_Const([v, 0, 0]), SurrogateTraits(), f"m{v}", dt=0.01)
               for v in (0.1, 0.2, 0.3)]
    pop = PopulationOperator(members)
    picks = []
    for seed in (1, 2, 1):
        pop.reset(seed=seed, plan=None)
        picks.append(pop.current.operator_id)
    assert picks[0] == picks[2]
    with pytest.raises(ValueError, match="kind"):
        check_kind("dagger")


def test_missing_rl_extra_is_a_clear_error(monkeypatch):
    import sys

    from bsc_gym.rl.pretrained import expert_path

    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails
    with pytest.raises(MissingExtraError, match=r"bsc_gym\[rl\]"):
        PolicyOperator(expert_path("quadrotor"), SurrogateTraits(), "x", dt=0.01)
