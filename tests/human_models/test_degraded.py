"""Reddy et al.'s degraded pilots made from any operator (``DegradedOperator``)."""

from __future__ import annotations

import numpy as np
import pytest

from bsc_gym.human_models.degraded import DegradedOperator
from bsc_gym.human_models.motor import Laggy, Noisy
from bsc_gym.human_models.spec import OperatorSpec


class Ramp:
    """An operator whose command is sin(step) on every axis (a new value each step)."""

    operator_id = "ramp"

    def reset(self, *, seed, plan):
        self.k = 0

    def act(self, observation, info):
        self.k += 1
        return np.full(2, np.sin(self.k))

    def traits(self):
        return {"operator_id": self.operator_id, "kind": "ramp"}


def commands(op, seed, n=200):
    op.reset(seed=seed, plan=None)
    return np.array([op.act(np.zeros(3), {}) for _ in range(n)])


def test_laggy_repeats_its_last_command_at_the_rate_reddy_uses():
    u = commands(DegradedOperator(Ramp(), [Laggy(0.8)], "laggy", dt=0.05, dim=2), seed=3,
                 n=2000)
    repeated = np.mean(np.all(u[1:] == u[:-1], axis=1))
    assert 0.75 < repeated < 0.85
    # a repeated command is an earlier one of the inner operator (or the initial 0)
    earlier = np.concatenate([[0.0], np.sin(np.arange(1, 2001))])
    assert np.all(np.min(np.abs(u[:, :1] - earlier[None, :]), axis=1) < 1e-6)


def test_noisy_is_random_at_its_rate_and_the_inner_command_otherwise():
    u = commands(DegradedOperator(Ramp(), [Noisy(0.3)], "noisy", dt=0.05, dim=2), seed=4,
                 n=2000)
    inner = np.sin(np.arange(1, 2001))
    own = np.isclose(u[:, 0], inner, atol=1e-6)
    assert 0.65 < own.mean() < 0.75


def test_seeded_runs_repeat_and_traits_say_the_degradation():
    op = DegradedOperator(Ramp(), [Laggy(0.5)], "laggy", dt=0.05, dim=2)
    assert np.array_equal(commands(op, 1), commands(op, 1))
    assert not np.array_equal(commands(op, 1), commands(op, 2))
    assert op.traits()["laggy_p"] == 0.5 and op.traits()["kind"] == "ramp"
    with pytest.raises(ValueError, match="filters"):
        DegradedOperator(Ramp(), [], "x", dt=0.05, dim=2)


@pytest.mark.parametrize("preset,p", [("laggy", 0.8), ("noisy", 0.3)])
def test_excavator_workspace_presets_are_degraded_skilled_operators(preset, p):
    op = OperatorSpec(preset=preset).build(0.05)
    t = op.traits()
    assert isinstance(op, DegradedOperator) and t["model"] == "workspace"
    assert t[f"{preset}_p"] == p and t["operator_id"] == f"workspace-{preset}"
