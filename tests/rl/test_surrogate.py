"""Surrogate operators (policy + motor filters) and copilots' plumbing (issue #16)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import bsc_gym  # noqa: F401
from bsc_gym.errors import ConfigError, MissingExtraError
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


# ---------------------------------------------------------------- excavator surrogates
EXC = "bsc/ExcavatorTrenchLoad-v1"


def test_excavator_presets_build_and_the_expert_digs_a_cycle():
    """The shipped excavator clone (obs ++ last intent) loads cycles into the truck."""
    for name in SURROGATE_PRESETS:
        op = make_operator(name, task="excavator", dt=0.05)
        assert op.dim == 4 and op.traits()["kind"] == "surrogate"
    novice = make_operator("surrogate-novice", task="excavator", dt=0.05).traits()
    assert novice["hesitation_s"] == 2.0 and novice["max_axes"] is None  # its own preset
    op = make_operator("surrogate-expert", task="excavator", dt=0.05)
    assert op.policy.observation_space.shape == (19 + 4,)
    run = run_operator(gym.make(EXC, max_episode_steps=600), op, cycles=1, seed=5000)
    assert run.metrics["completed_cycles"] == 1 and run.metrics["truck_load_kg"] > 0.3
    novice = surrogate_population(2, 101, task="excavator", dt=0.05)[1]
    run = run_operator(gym.make(EXC, max_episode_steps=100), novice, cycles=1, seed=5001)
    assert np.ptp(run.q, axis=0).max() > 0.05  # it moves the machine


class _Echo:
    """A stand-in policy of the ``obs ++ last_intent`` form: last intent + 0.25."""

    def __init__(self, width, dim=2):
        self.observation_space = gym.spaces.Box(-1, 1, (width,))
        self.action_space = gym.spaces.Box(-1, 1, (dim,))
        self.dim = dim

    def predict(self, obs, deterministic=True):
        return obs[-self.dim:] + 0.25, None


def test_policy_operator_feeds_its_last_intent_to_a_policy_that_takes_it():
    op = PolicyOperator(_Echo(5 + 2), SurrogateTraits(), "e", dt=0.05)
    for _ in range(2):
        op.reset(seed=0, plan=None)
        out = [op.act(np.zeros(5), {}) for _ in range(3)]
        assert np.allclose(out, [[0.25] * 2, [0.5] * 2, [0.75] * 2])  # reset: zero again
    wrong = PolicyOperator(_Echo(9), SurrogateTraits(), "w", dt=0.05)
    with pytest.raises(ConfigError, match="9 wide"):
        wrong.act(np.zeros(5), {})


def test_clone_labels_are_the_workspace_operators_intent_before_its_motor_chain():
    """With a pure 0.2 s delay as its motor chain, its command is its intent 4 steps on."""
    from bsc_gym.human_models.trench_operator import make_workspace_operator
    from bsc_gym.rl.bc import intent_of

    op = make_workspace_operator("skilled", motor_noise=0.0, dead_zone=0.0)
    env = gym.make(EXC)
    obs, info = env.reset(seed=5000)
    op.reset(seed=1, plan=None)
    meant, given = [], []
    for _ in range(30):
        u = op.act(obs, info)
        given.append(u)
        meant.append(intent_of(op, u))
        obs, *_, info = env.step(u)
    assert np.abs(meant[0]).max() > 0.1 and np.allclose(given[:4], 0.0)
    assert np.allclose(np.array(given[4:]), np.array(meant[:-4]), atol=1e-6)
    assert np.array_equal(intent_of(object(), given[5]), given[5])  # no intent: the command


def test_excavator_surrogate_without_the_rl_extra_is_a_clear_error(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "stable_baselines3", None)
    with pytest.raises(MissingExtraError, match=r"bsc_gym\[rl\]"):
        make_operator("surrogate-novice", task="excavator", dt=0.05)
    with pytest.raises(ConfigError, match="calibrated for"):
        surrogate_population(2, 101, task="ur5_surface", dt=0.05)


def test_hesitation_pauses_before_a_new_movement_and_timid_pushes_part_way():
    from bsc_gym.rl.surrogate import Hesitation, Timid

    h = Hesitation(mean_s=0.2, cv=0.0)  # a 0.2 s pause: 4 steps of 0.05 s
    h.reset(np.random.default_rng(0), 0.05, 2)
    right, up = np.array([0.5, 0.0]), np.array([0.1, 0.5])
    out = [h(right) for _ in range(6)] + [h(right + [0.0, 0.2])] + [h(up) for _ in range(6)]
    moving = [bool(np.any(o)) for o in out]
    assert moving == [False] * 4 + [True] * 3 + [False] * 4 + [True] * 2
    assert np.allclose(Timid(0.6)(np.array([0.5, -1.0])), [0.3, -0.6])
    with pytest.raises(ValueError, match="scale"):
        Timid(0.0)
