"""Blended shared control with conflict awareness, BSC/CA (eq. 4.3, Algorithm 5)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...validation import FloatArray, as_array, check_real


def authority(p_star: float, theta: FloatArray, theta_d: float) -> float:
    """Automation weight ``p_bar``: ``p*``, or 0 when ``min theta > theta_d`` (Algorithm 5)."""
    return 0.0 if min(theta.tolist()) > theta_d else float(p_star)  # theta.min(), as floats


def bsc_ca(
    u_h: ArrayLike, u_e: ArrayLike, p_star: float, theta: ArrayLike, theta_d: float
) -> FloatArray:
    """Blend ``u_b = (1 - p_bar) u_h + p_bar u_e``, eq. (4.3).

    ``p_bar = p*`` unless every dynamic angle exceeds the deviation threshold angle
    ``theta_d`` — the operator seeks none of the subgoals — then ``p_bar = 0`` and the
    human has full authority.

    Args:
        u_h: ``(m,)`` operator input.
        u_e: ``(m,)`` automatic (subgoal-tracking) input.
        p_star: probability of the predicted subgoal, in [0, 1].
        theta: ``(n,)`` dynamic angle differences.
        theta_d: deviation threshold angle [rad], in [0, pi].

    Returns:
        ``(m,)`` blended input.
    """
    uh = as_array("u_h", u_h, ndim=1)
    ue = as_array("u_e", u_e, shape=uh.shape)
    th = as_array("theta", theta, ndim=1, min_len=1)
    p = check_real("p_star", p_star, low=0.0, high=1.0)
    td = check_real("theta_d", theta_d, low=0.0, high=np.pi)
    w = authority(p, th, td)
    return (1.0 - w) * uh + w * ue
