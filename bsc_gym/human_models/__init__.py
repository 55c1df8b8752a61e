"""Synthetic human operators: a planner and a chain of motor filters (DESIGN.md).

Human models may read the task's ground-truth plan; assistance code never does.
"""

from .base import Operator
from .motor import (
    AxisLimit,
    DeadZone,
    Gain,
    IntermittentCorrection,
    Laggy,
    MotorChain,
    MotorNoise,
    Noisy,
    Quantize,
    ReactionDelay,
    WrongDirection,
)
from .operator import NoopOperator, OperatorTraits, ScriptedOperator
from .planner import PlanFollower, PlannerTraits
from .presets import NOVICE, PRESETS, SKILLED, make_operator, novice_population
from .recording import record_demonstration, run_operator

__all__ = [
    "NOVICE",
    "PRESETS",
    "SKILLED",
    "AxisLimit",
    "DeadZone",
    "Gain",
    "IntermittentCorrection",
    "Laggy",
    "MotorChain",
    "MotorNoise",
    "NoopOperator",
    "Noisy",
    "Operator",
    "OperatorTraits",
    "PlanFollower",
    "PlannerTraits",
    "Quantize",
    "ReactionDelay",
    "ScriptedOperator",
    "WrongDirection",
    "make_operator",
    "novice_population",
    "record_demonstration",
    "run_operator",
]
