"""Gymnasium wrappers around :mod:`bsc_gym.shared_control` (the logic stays there)."""

from .blended import BlendedSharedControl
from .factory import make_shared_control_env
from .operator_in_loop import OperatorInTheLoop

__all__ = ["BlendedSharedControl", "OperatorInTheLoop", "make_shared_control_env"]
