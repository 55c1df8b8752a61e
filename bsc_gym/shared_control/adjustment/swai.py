"""Skill-weighted action integral, SWAI (eqs. 5.5-5.8)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._checks import FloatArray, as_array, check_int, check_real


class SWAI:
    """Accumulates ``rho = beta int a(t) 1(x in AEHR, x != G) dt``, eq. (5.5).

    Args:
        dim: number of DOF ``m``.
        beta: skill weight ``beta > 0``.
    """

    def __init__(self, dim: int, beta: float) -> None:
        self.dim = check_int("dim", dim, low=1)
        self.beta = check_real("beta", beta, low=0.0, low_open=True)
        self.rho: FloatArray = np.zeros(self.dim)
        self.time_s = 0.0

    def reset(self) -> None:
        """Clear the integral."""
        self.rho = np.zeros(self.dim)
        self.time_s = 0.0

    def accumulate(self, action: ArrayLike, dt: float, active: bool = True) -> FloatArray:
        """Add ``beta a dt`` when ``active`` (the indicator of eq. 5.7); return ``rho``."""
        a = as_array("action", action, shape=(self.dim,))
        step = check_real("dt", dt, low=0.0, low_open=True)
        if active:
            self.rho = self.rho + self.beta * step * a
            self.time_s += step
        return self.rho

    def apply(self, subgoal: ArrayLike, low: float = -1.0, high: float = 1.0) -> FloatArray:
        """Adjusted subgoal ``lambda_k + rho`` (5.8), clipped to the normalized space."""
        lam = as_array("subgoal", subgoal, shape=(self.dim,))
        return np.clip(lam + self.rho, low, high)
