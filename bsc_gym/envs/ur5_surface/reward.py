"""The UR5 surface task's selectable rewards (``SurfaceTaskConfig.reward``).

``"default"`` is the registered reward (unchanged: stored results and rollout digests
depend on it): ``10 per metre of L drawn inside the band + 0.01 per step within F_d +- 1 N
- 0.01 per step drawing outside the band``.

``"dense"`` (for learning), a sum of named terms in ``info``:

- ``reward_progress`` = 10 per metre of L drawn inside the band (as the default);
- ``reward_approach`` = ``10 (Phi_t - Phi_{t-1})`` with ``Phi = -|h|``, ``h`` the tip's
  height above the surface, until the first contact: centimetres toward the surface
  (potential-based, Ng, Harada & Russell 1999);
- ``reward_force`` = ``-0.1 min((F - F_d)^2 / band^2, 25) dt`` after the first contact,
  until the L is done: the force error, graded instead of the default's in-band bonus;
- ``reward_outside`` = -0.5 per second drawing outside the band.

An idle arm scores 0 (it never touches); a skilled ISNA run scores above it
(``tests/rl/test_rewards.py``).
"""

from __future__ import annotations

from typing import Any

from ...validation import check_choice

#: Names of the rewards a ``SurfaceTaskConfig`` can select.
REWARDS = ("default", "dense")
DENSE_WEIGHTS = {"progress_per_m": 10.0, "approach_per_m": 10.0, "force": 0.1,
                 "force_cap": 25.0, "outside_per_s": 0.5}


def check_reward(name: str) -> str:
    """``name`` if it is one of :data:`REWARDS` (a clear error otherwise)."""
    return check_choice("reward", name, REWARDS)


class SurfaceReward:
    """The reward terms of one control period, under the config's ``reward``."""

    def __init__(self, config: Any) -> None:
        self.config = config
        self._phi: float | None = None

    def reset(self) -> None:
        """Forget the last potential."""
        self._phi = None

    def terms(self, *, progress_m: float, band: float, outside: bool, height_m: float,
              touched: bool, force_error_n: float | None, dt: float) -> dict[str, float]:
        """The named terms (their sum is the step's reward).

        ``force_error_n`` is ``None`` before the first contact and after the L is done.
        """
        if self.config.reward == "default":
            return {"reward_progress": 10.0 * progress_m, "reward_force_band": 0.01 * band,
                    "reward_outside": -0.01 if outside else 0.0}
        w = DENSE_WEIGHTS
        approach = 0.0
        if not touched:
            phi = -abs(height_m)
            approach = 0.0 if self._phi is None else phi - self._phi
            self._phi = phi
        force = 0.0
        if force_error_n is not None:
            ratio = (force_error_n / self.config.band_n) ** 2
            force = -w["force"] * min(ratio, w["force_cap"]) * dt
        return {"reward_progress": w["progress_per_m"] * progress_m,
                "reward_approach": w["approach_per_m"] * approach,
                "reward_force": force,
                "reward_outside": -w["outside_per_s"] * dt if outside else 0.0}
