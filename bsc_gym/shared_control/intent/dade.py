"""Dynamic angle difference exponential, DADE (eqs. 3.5-3.6)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ...validation import FloatArray, as_array, clip

#: Vectors shorter than this (normalized units) have no direction.
ZERO_TOL = 1e-9


def closed_loop_actions(x: ArrayLike, subgoals: ArrayLike) -> FloatArray:
    """Directions of a P controller toward each subgoal, ``a_CL_j = lambda_j - x``."""
    lam = as_array("subgoals", subgoals, ndim=2)
    pos = as_array("x", x, shape=(lam.shape[1],))
    return lam - pos


def angles_from(action: FloatArray, a_cl: FloatArray, zero_tol: float = ZERO_TOL,
                norm_a: float | None = None) -> FloatArray:
    """Angles between ``action (m,)`` and each row of ``a_cl (n, m)`` (no validation).

    Degenerate pairs (either vector shorter than ``zero_tol``) get ``pi``: already being
    at a subgoal, or giving no input, is no evidence of seeking it. ``norm_a``: the
    caller's ``sqrt(action @ action)`` when it has it (the same float).
    """
    if norm_a is None:
        norm_a = math.sqrt(float(action @ action))
    if norm_a < zero_tol:
        return np.full(a_cl.shape[0], np.pi)
    norm_cl = np.sqrt((a_cl * a_cl).sum(axis=1))
    cos = (a_cl @ action) / (np.maximum(norm_cl, zero_tol) * norm_a)
    theta = np.arccos(clip(cos, -1.0, 1.0))
    if norm_cl.min() < zero_tol:
        theta[norm_cl < zero_tol] = np.pi
    return theta


def dade_angles(action: ArrayLike, x: ArrayLike, subgoals: ArrayLike) -> FloatArray:
    """Dynamic angle differences ``theta_j``, eq. (3.6).

    ``theta_j = arccos(clip(a . a_CL_j / (|a| |a_CL_j|), -1, 1))`` with
    ``a_CL_j = lambda_j - x``; ``theta_j = pi`` when ``|a_CL_j| ~ 0`` or ``|a| ~ 0``.

    Args:
        action: ``(m,)`` operator action.
        x: ``(m,)`` current position.
        subgoals: ``(n, m)`` subgoal positions.

    Returns:
        ``(n,)`` angles in [0, pi].
    """
    a_cl = closed_loop_actions(x, subgoals)
    a = as_array("action", action, shape=(a_cl.shape[1],))
    return angles_from(a, a_cl)


def dade_weights(theta: ArrayLike) -> FloatArray:
    """DADE weights ``exp(-theta_j)``, eq. (3.5)."""
    return np.exp(-as_array("theta", theta, ndim=1))
