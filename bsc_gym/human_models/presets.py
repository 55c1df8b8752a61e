"""Named operators and novice populations.

Presets (every field can be overridden: ``make_operator("novice", reaction_delay_s=0.5)``
or ``planner__precision=0.1`` for a planner field):
- ``skilled``: all axes at once, proportional, 0.2 s reaction, little noise, short
  pauses, fine precision, cuts 4 cm deep;
- ``novice``: one axis at a time, bang-bang, 0.4 s reaction, intermittent corrections
  every >= 0.35 s, noisy, hesitant, coarse, cautious 2 cm cuts, occasional wrong-way
  pushes and overshoots;
- ``laggy`` / ``noisy``: the shared-autonomy literature's synthetic pilots on top of the
  skilled operator (repeat the last action with p = 0.8; random action with p = 0.3);
- ``noop``: no input;
- ``surrogate-expert``, ``surrogate-novice``, ``surrogate-laggy``, ``surrogate-noisy``:
  a trained policy through the motor filters (:mod:`bsc_gym.rl.surrogate`; the ``rl``
  extra). In an ``OperatorSpec``, ``family="surrogate"`` names them, with
  ``population_seed`` for :func:`~bsc_gym.rl.surrogate.surrogate_population`.

``novice_population(n, seed)`` draws per-operator traits from the distributions in
:data:`NOVICE_DISTRIBUTIONS`, which were calibrated on unassisted runs and on the
calibration seeds of ``benchmarks/calibrate_operators.py`` only.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from .base import Operator, draw_trait
from .motor import REDDY_LAGGY_P, REDDY_NOISY_P
from .operator import NoopOperator, ObservationLayout, OperatorTraits, ScriptedOperator, practised
from .planner import PlannerTraits

#: Population seeds used to calibrate the trait distributions (never for evaluation).
CALIBRATION_POPULATION_SEEDS = (101, 102)
#: Env reset seeds of calibration runs start here (never for evaluation).
CALIBRATION_SEED_BASE = 5000
#: Evaluation populations and env seeds start here (never used to calibrate).
EVALUATION_SEED_BASE = 20_000
#: Every evaluation seed (a replication's too) is at least this; calibration stays below.
MIN_EVALUATION_SEED = 10_000

SKILLED = OperatorTraits(
    planner=PlannerTraits(precision=0.03, target_sd=0.01, state_sd=0.005, gain=5.0,
                          hesitation_s=0.3, overshoot_p=0.0, dig_depth_m=0.04,
                          anticipation_s=0.2, patience_s=10.0),
    reaction_delay_s=0.2, refractory_s=0.0, max_axes=4, quantize_step=0.0,
    dead_zone=0.02, motor_noise=0.05, wrong_direction_per_s=0.0,
)

NOVICE = OperatorTraits(
    planner=PlannerTraits(precision=0.08, target_sd=0.04, state_sd=0.02, gain=3.0,
                          hesitation_s=1.5, hesitation_cv=0.6, overshoot_p=0.3,
                          overshoot=0.06, dig_depth_m=0.02, anticipation_s=0.2,
                          patience_s=10.0),
    reaction_delay_s=0.4, refractory_s=0.35, correction_threshold=0.2, max_axes=1,
    quantize_step=0.5, dead_zone=0.05, motor_noise=0.2, wrong_direction_per_s=0.03,
)

PRESETS: dict[str, OperatorTraits | None] = {
    "skilled": SKILLED,
    "novice": NOVICE,
    "laggy": dataclasses.replace(SKILLED, laggy_p=REDDY_LAGGY_P),
    "noisy": dataclasses.replace(SKILLED, noisy_p=REDDY_NOISY_P),
    "noop": None,
}

#: Per-operator trait distributions of a novice population: (kind, a, b) with kind
#: "uniform" (a..b), "choice" (values a with probabilities b), "lognormal" (mean a, cv b).
NOVICE_DISTRIBUTIONS: dict[str, tuple[str, Any, Any]] = {
    "reaction_delay_s": ("uniform", 0.25, 0.5),
    "refractory_s": ("uniform", 0.3, 0.55),
    "max_axes": ("choice", (1, 2), (0.6, 0.4)),
    "quantize_step": ("choice", (0.5, 1 / 3), (0.6, 0.4)),
    "motor_noise": ("uniform", 0.1, 0.3),
    "wrong_direction_per_s": ("uniform", 0.01, 0.05),
    "planner__precision": ("uniform", 0.06, 0.12),
    "planner__target_sd": ("uniform", 0.02, 0.06),
    "planner__state_sd": ("uniform", 0.01, 0.03),
    "planner__hesitation_s": ("lognormal", 2.2, 0.4),
    "planner__overshoot_p": ("uniform", 0.1, 0.4),
    "planner__dig_depth_m": ("uniform", 0.014, 0.026),
    "planner__anticipation_s": ("uniform", 0.1, 0.3),
}


def with_overrides(base: OperatorTraits, **overrides: Any) -> OperatorTraits:
    """``base`` with fields replaced; ``planner__x`` sets the planner's field ``x``."""
    planner_fields = {k[len("planner__"):]: v for k, v in overrides.items()
                      if k.startswith("planner__")}
    own = {k: v for k, v in overrides.items() if not k.startswith("planner__")}
    known = {f.name for f in dataclasses.fields(OperatorTraits)}
    known_planner = {f.name for f in dataclasses.fields(PlannerTraits)}
    unknown = sorted(set(own) - known) + sorted(
        f"planner__{k}" for k in set(planner_fields) - known_planner)
    if unknown:
        raise ValueError(f"overrides: unknown trait(s) {unknown}")
    planner = dataclasses.replace(base.planner, **planner_fields)
    return dataclasses.replace(base, planner=planner, **own)


def _bundle(task: str) -> Any:
    from ..registration import task_bundle

    return task_bundle(task)


def _layout(task: str) -> ObservationLayout:
    """The observation layout the task's bundle gives its scripted operators."""
    layout = _bundle(task).load("operator_layout")
    if layout is None:
        raise ValueError(f"task: {task!r} has no scripted joystick operators (its bundle "
                         "names no operator_layout); see its own operator module")
    return layout


def make_operator(name: str, seed: int | None = None, *, dt: float = 0.05,
                  operator_id: str | None = None, task: str = "excavator",
                  **overrides: Any) -> Operator:
    """A preset operator: a scripted one or a policy-driven ``surrogate-*``.

    Scripted: ``skilled``, ``novice``, ``laggy``, ``noisy``, ``noop``; the surrogates are
    :data:`bsc_gym.rl.surrogate.SURROGATE_PRESETS`.

    ``task`` (a task bundle's name, e.g. ``"excavator"`` or ``"quadrotor"``) says where
    it reads its machine in the observation and which task-specific traits apply;
    ``seed`` only names it (its randomness comes from ``reset(seed=...)``).
    """
    if name not in PRESETS:
        from ..rl import surrogate

        if name in surrogate.SURROGATE_PRESETS:
            return surrogate.make_surrogate(name, task=task, dt=dt, operator_id=operator_id,
                                            **overrides)
        raise ValueError(f"name: unknown operator preset {name!r}; expected one of "
                         f"{sorted(PRESETS) + sorted(surrogate.SURROGATE_PRESETS)}")
    layout = _layout(task)
    oid = operator_id or (name if seed is None else f"{name}-{seed}")
    base = PRESETS[name]
    if base is None:
        if overrides:
            raise ValueError(f"overrides: the noop operator has no traits, got {overrides}")
        return NoopOperator(oid, dim=layout.dim)
    task_traits = dict(_bundle(task).preset_traits.get(name, {}))
    return ScriptedOperator(with_overrides(base, **{**task_traits, **overrides}), oid, dt=dt,
                            skilled=SKILLED, layout=layout)


def novice_population(n: int, seed: int, *, dt: float = 0.05, task: str = "excavator",
                      **overrides: Any) -> list[ScriptedOperator]:
    """``n`` novices with traits drawn from :data:`NOVICE_DISTRIBUTIONS`.

    Operator ``i`` is ``novice-s<seed>-<i>``; the same ``(n, seed)`` gives the same
    people. ``overrides`` apply to all of them after drawing.
    """
    if n < 1:
        raise ValueError(f"n: expected at least 1 operator, got {n}")
    layout = _layout(task)
    rng = np.random.default_rng(seed)
    people = []
    for i in range(n):
        drawn = {k: draw_trait(rng, spec) for k, spec in NOVICE_DISTRIBUTIONS.items()}
        drawn.update(_bundle(task).preset_traits.get("novice", {}))
        drawn.update(overrides)
        traits = with_overrides(NOVICE, **drawn)
        people.append(ScriptedOperator(traits, f"novice-s{seed}-{i:02d}", dt=dt,
                                       skilled=SKILLED, layout=layout))
    return people


def scripted_from_spec(spec: Any, dt: float, interface: str | None = None) -> Operator:
    """The scripted joystick operator a benchmark ``OperatorSpec`` names.

    A population member (``spec.population_seed``, ``spec.index``) or a preset, with the
    spec's trait overrides, operating ``spec.task``; ``spec.prior_cycles`` of practice
    already done when practice is on. ``spec.family == "surrogate"``: a policy-driven
    surrogate (:func:`bsc_gym.rl.surrogate.surrogate_from_spec`).
    """
    if spec.family == "surrogate":
        from ..rl.surrogate import surrogate_from_spec

        return surrogate_from_spec(spec, dt)
    extra = dict(spec.overrides)
    op: Any
    if spec.population_seed is not None:
        op = novice_population(spec.index + 1, spec.population_seed, dt=dt, task=spec.task,
                               **extra)[spec.index]
    else:
        op = make_operator(spec.preset, dt=dt, task=spec.task, **extra)
    if spec.prior_cycles and isinstance(op, ScriptedOperator) and \
            op.start_traits.practice_cycles is not None:
        op = ScriptedOperator(practised(op.start_traits, SKILLED, spec.prior_cycles),
                              op.operator_id, dt=dt, skilled=SKILLED, layout=op.layout)
    return op
