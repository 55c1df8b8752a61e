"""The quadrotor's selectable rewards (``QuadTaskConfig.reward``).

``"default"`` is the registered v0 reward (unchanged: stored results and rollout
digests depend on it). ``"dense"`` is a reward for learning (issue #16), shaped like
Gymnasium's MuJoCo rewards: a sum of named terms, each reported in ``info``:

- ``reward_progress`` = ``w_p (d_{t-1} - d_t)``: metres of progress toward the next
  waypoint (``d`` its distance), ``w_p`` = 2 per metre;
- ``reward_distance`` = ``-w_d d_t dt``: a cost per second of distance still to go
  (``w_d`` = 0.5 per metre-second), so hovering in place scores below flying the diamond;
- ``reward_waypoint`` = +2 per waypoint reached in order;
- ``reward_flip`` = +2 per waypoint reached with the pitch turns the diamond asks for
  there (one turn at waypoint 3, none elsewhere): flips count only where the task needs
  them (a per-flip bonus invites flipping in place: an early residual copilot trained
  with one flipped 4 times in 15 s without finishing a lap);
- ``reward_crash`` = -10 on a crash (the episode then ends).

Hovering at waypoint 1 costs ``0.5 * 0.99 m`` per second; a skilled pilot's 10 s lap earns
about ``2 * 4 * 0.99`` (progress) + 8 (waypoints) + 8 (pitch right on arrival) less its
distance cost
(checked by ``tests/rl/test_rewards.py``).
"""

from __future__ import annotations

from typing import Any

from ...validation import check_choice

#: Names of the rewards a ``QuadTaskConfig`` can select.
REWARDS = ("default", "dense")
#: Weights of the dense reward (see the module docstring).
DENSE_WEIGHTS = {"progress_per_m": 2.0, "distance_per_m_s": 0.5, "waypoint": 2.0,
                 "flip": 2.0, "crash": -10.0}


def check_reward(name: str) -> str:
    """``name`` if it is one of :data:`REWARDS` (a clear error otherwise)."""
    return check_choice("reward", name, REWARDS)


def reward_terms(config: Any, *, progress_m: float, distance_m: float, dt: float,
                 reached: float, flipped: int, crashed: bool,
                 arrival_turns_ok: bool = False) -> dict[str, float]:
    """The reward terms of one control period under ``config.reward``.

    Args:
        config: the :class:`~bsc_gym.envs.quadrotor.task.QuadTaskConfig`.
        progress_m: metres of progress toward the waypoint sought.
        distance_m: its distance after the step [m].
        dt: the control period [s].
        reached: 1.0 when a waypoint was reached this step.
        flipped: flips completed this step.
        crashed: whether the flight crashed this step.
        arrival_turns_ok: a waypoint was reached with the plan's pitch turns (dense).
    """
    if config.reward == "default":
        return {"reward_progress": config.reward_progress_per_m * progress_m,
                "reward_waypoint": config.reward_waypoint * reached,
                "reward_flip": config.reward_flip * flipped,
                "reward_crash": config.reward_crash if crashed else 0.0}
    w = DENSE_WEIGHTS
    return {"reward_progress": w["progress_per_m"] * progress_m,
            "reward_distance": -w["distance_per_m_s"] * distance_m * dt,
            "reward_waypoint": w["waypoint"] * reached,
            "reward_flip": w["flip"] * float(arrival_turns_ok),
            "reward_crash": w["crash"] if crashed else 0.0}
