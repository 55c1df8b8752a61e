"""The UR5 tasks' selectable rewards (``SurfaceTaskConfig.reward``, ``HandlingTaskConfig.reward``).

Both tasks select ``"default"`` (the registered reward, unchanged: stored results and
rollout digests depend on it) or ``"dense"`` (for learning: progress toward the task, as
Gymnasium's MuJoCo rewards do, a sum of named terms, each in ``info``). The dense
rewards' approach terms are potential-based, ``w (Phi_t - Phi_{t-1})`` (Ng, Harada &
Russell 1999): over an episode they sum to ``w (Phi_T - Phi_0)``, so they guide without
changing which behaviour is best.

Surface (drawing the L), :class:`SurfaceReward`:

``"default"``: ``10 per metre of L drawn inside the band + 0.01 per step within
F_d +- 1 N - 0.01 per step drawing outside the band``.

``"dense"`` (weights :data:`DENSE_WEIGHTS`):

- ``reward_progress`` = 10 per metre of L drawn inside the band (as the default);
- ``reward_approach`` = ``10 (Phi_t - Phi_{t-1})`` with ``Phi = -|h|``, ``h`` the tip's
  height above the surface, until the first contact: centimetres toward the surface;
- ``reward_force`` = ``-0.1 min((F - F_d)^2 / band^2, 25) dt`` after the first contact,
  until the L is done: the force error, graded instead of the default's in-band bonus;
- ``reward_outside`` = -0.5 per second drawing outside the band.

An idle arm scores 0 (it never touches); a skilled ISNA run scores above it.

Material handling (the block into the keyed cavity B), :class:`HandlingReward`:

``"default"``: ``+1 on the first grasp, +1 on the lift, +10 when placed, -0.001 per
step`` (terms ``reward_grasp``, ``reward_lift``, ``reward_placed``, ``reward_time``).

``"dense"`` (weights :data:`HANDLING_DENSE_WEIGHTS`), the default's events plus shaping:

- ``reward_approach`` = ``10 (Phi_t - Phi_{t-1})`` with
  ``Phi = -(|p_pad - p_top| + |p_block - p_seat| + 0.05 m/rad * e_key)``: ``p_top`` the
  centre of the block's top face, ``p_seat`` the block's centre seated in cavity B,
  ``e_key`` the heading error against B's key modulo the block's half-turn [rad]. Before
  the grasp only the first distance changes (toward the block); while gripped the pad
  rests on the top, so only the second and the heading change (toward the drop zone);
  knocking the block away from B costs what it moved it away;
- ``reward_grasp`` = +1 on the first grasp, ``reward_lift`` = +1 on the lift (as the
  default);
- ``reward_placed`` = +10 when the block is placed (as the default);
- ``reward_loose`` = -5 per metre the block moves while not held (knocked, or falling
  after a release): the penalty for dropping or knocking it;
- ``reward_time`` = -0.1 per second.

Doing the task gains about ``10 (0.05 + 0.40 + 0.08) + 12`` (the pad's 5 cm to the block,
the block's 40 cm from A to B, its quarter turn, the three events) less the time; an idle
arm scores ``-0.1 per second`` and the block's settling at the start (-0.0007 in 12 s);
a random arm loses approach (it wanders off the block). ``benchmarks/dense_rewards.py``
prints the three: one seeded 12 s episode, scripted pick-and-place (placed after 9.8 s)
16.29, random -4.88, idle -1.20 (``tests/rl/test_rewards.py`` checks scripted > idle,
idle <= 0, and that a dropped block costs).
"""

from __future__ import annotations

from typing import Any

from ...validation import check_choice

#: Names of the rewards a ``SurfaceTaskConfig`` or ``HandlingTaskConfig`` can select.
REWARDS = ("default", "dense")
DENSE_WEIGHTS = {"progress_per_m": 10.0, "approach_per_m": 10.0, "force": 0.1,
                 "force_cap": 25.0, "outside_per_s": 0.5}
#: Weights of the material-handling task's dense reward (see the module docstring).
HANDLING_DENSE_WEIGHTS = {"approach_per_m": 10.0, "key_m_per_rad": 0.05, "grasp": 1.0,
                          "lift": 1.0, "placed": 10.0, "loose_per_m": 5.0,
                          "time_per_s": 0.1}


def check_reward(name: str) -> str:
    """``name`` if it is one of :data:`REWARDS` (a clear error otherwise)."""
    return check_choice("reward", name, REWARDS)


class Potential:
    """``Phi_t - Phi_{t-1}`` of successive potentials (0 for the first one)."""

    def __init__(self) -> None:
        self._phi: float | None = None

    def change(self, phi: float) -> float:
        """The change since the last potential; remembers ``phi``."""
        delta = 0.0 if self._phi is None else phi - self._phi
        self._phi = phi
        return delta


class SurfaceReward:
    """The reward terms of one control period, under the config's ``reward``."""

    def __init__(self, config: Any) -> None:
        self.config = config
        self._potential = Potential()

    def reset(self) -> None:
        """Forget the last potential."""
        self._potential = Potential()

    def terms(self, *, progress_m: float, band: float, outside: bool, height_m: float,
              touched: bool, force_error_n: float | None, dt: float) -> dict[str, float]:
        """The named terms (their sum is the step's reward).

        ``force_error_n`` is ``None`` before the first contact and after the L is done.
        """
        if self.config.reward == "default":
            return {"reward_progress": 10.0 * progress_m, "reward_force_band": 0.01 * band,
                    "reward_outside": -0.01 if outside else 0.0}
        w = DENSE_WEIGHTS
        approach = 0.0 if touched else self._potential.change(-abs(height_m))
        force = 0.0
        if force_error_n is not None:
            ratio = (force_error_n / self.config.band_n) ** 2
            force = -w["force"] * min(ratio, w["force_cap"]) * dt
        return {"reward_progress": w["progress_per_m"] * progress_m,
                "reward_approach": w["approach_per_m"] * approach,
                "reward_force": force,
                "reward_outside": -w["outside_per_s"] * dt if outside else 0.0}


class HandlingReward:
    """The material-handling task's reward terms of one control period.

    Args:
        config: the task's config (its ``reward``).
    """

    def __init__(self, config: Any) -> None:
        self.config = config
        self.dense = config.reward == "dense"
        self._potential = Potential()

    def terms(self, *, grasped: bool, lifted: bool, placed: bool, dt: float,
              to_block_m: float = 0.0, to_seat_m: float = 0.0, key_error_rad: float = 0.0,
              loose_m: float = 0.0) -> dict[str, float]:
        """The named terms (their sum is the step's reward).

        ``grasped``, ``lifted``, ``placed``: the first grasp, the lift and the placement
        happened this period. The dense reward's inputs (ignored by the default):
        ``to_block_m`` = ``|p_pad - p_top|``, ``to_seat_m`` = ``|p_block - p_seat|``,
        ``key_error_rad`` = ``e_key`` and ``loose_m``, how far the block moved this period
        while not held.
        """
        if not self.dense:
            return {"reward_grasp": 1.0 if grasped else 0.0,
                    "reward_lift": 1.0 if lifted else 0.0,
                    "reward_placed": 10.0 if placed else 0.0, "reward_time": -0.001}
        w = HANDLING_DENSE_WEIGHTS
        phi = -(to_block_m + to_seat_m + w["key_m_per_rad"] * key_error_rad)
        return {"reward_approach": w["approach_per_m"] * self._potential.change(phi),
                "reward_grasp": w["grasp"] if grasped else 0.0,
                "reward_lift": w["lift"] if lifted else 0.0,
                "reward_placed": w["placed"] if placed else 0.0,
                "reward_loose": -w["loose_per_m"] * loose_m,
                "reward_time": -w["time_per_s"] * dt}
