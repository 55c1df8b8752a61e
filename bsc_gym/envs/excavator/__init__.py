"""Excavator trench-and-load task (dissertation ch. 6): world, soil, task, env."""

from .excavator_v0 import ExcavatorTrenchLoadEnv
from .hydraulics import AxisConfig
from .soil import SoilConfig
from .task import SUBGOALS, Plan, TaskConfig
from .world_mujoco import ExcavatorConfig, ExcavatorWorld

__all__ = [
    "SUBGOALS",
    "AxisConfig",
    "ExcavatorConfig",
    "ExcavatorTrenchLoadEnv",
    "ExcavatorWorld",
    "Plan",
    "SoilConfig",
    "TaskConfig",
]
