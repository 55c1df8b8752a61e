"""Intent prediction (dissertation ch. 3; SPEC §2)."""

from .dade import ZERO_TOL, angles_from, closed_loop_actions, dade_angles, dade_weights
from .estm import estm, uniform_transitions
from .predictor import Prediction, SubgoalPredictor, combine
from .transitions import TransitionLearner, TransitionUpdate, transition_gain, update_row

__all__ = [
    "Prediction",
    "SubgoalPredictor",
    "TransitionLearner",
    "TransitionUpdate",
    "ZERO_TOL",
    "angles_from",
    "closed_loop_actions",
    "combine",
    "dade_angles",
    "dade_weights",
    "estm",
    "transition_gain",
    "uniform_transitions",
    "update_row",
]
