"""Gymnasium wrappers around :mod:`bsc_gym.shared_control` (the logic stays there)."""

from .blended import BlendedSharedControl
from .factory import make_shared_control_env
from .game_controller import GameControllerInterface
from .hybrid_force_motion import HybridConfig, HybridForceMotion, stick_reference
from .operator_in_loop import OperatorInTheLoop
from .vision_shared import VisionSharedControl

__all__ = ["BlendedSharedControl", "GameControllerInterface", "HybridConfig",
           "HybridForceMotion", "OperatorInTheLoop", "make_shared_control_env",
           "stick_reference", "VisionSharedControl"]
