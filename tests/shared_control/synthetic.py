"""Synthetic demonstrations with known subgoals, built for the tests."""

from __future__ import annotations

import numpy as np

from bsc_gym.shared_control.learning import Demonstration

WAYPOINTS = np.array(
    [
        [-0.6, -0.5, 0.4, 0.0],
        [-0.6, 0.3, -0.2, 0.5],
        [0.5, 0.3, -0.2, -0.4],
        [0.5, -0.4, 0.6, 0.3],
        [0.0, -0.7, 0.0, -0.6],
    ]
)


def piecewise_demo(
    waypoints: np.ndarray = WAYPOINTS,
    *,
    cycles: int = 2,
    dt: float = 0.05,
    rate: float = 0.6,
    dwell_s: float = 0.6,
    noise: float = 0.05,
    seed: int = 0,
) -> Demonstration:
    """Straight legs between waypoints at ``rate`` [1/s] with pauses at each waypoint.

    The operator's recorded input is the unit-infinity-norm direction of the leg (zero
    while dwelling) plus white noise of standard deviation ``noise``; the robot follows
    the noise-free command.
    """
    rng = np.random.default_rng(seed)
    m = waypoints.shape[1]
    route = [waypoints[i % len(waypoints)] for i in range(cycles * len(waypoints) + 1)]
    q = [route[0].copy()]
    u = [np.zeros(m)]
    for start, goal in zip(route[:-1], route[1:], strict=True):
        for _ in range(int(round(dwell_s / dt))):
            q.append(q[-1].copy())
            u.append(np.zeros(m))
        delta = goal - start
        cmd = delta / np.max(np.abs(delta))
        steps = int(np.ceil(np.max(np.abs(delta)) / (rate * dt)))
        for s in range(1, steps + 1):
            q.append(start + delta * s / steps)
            u.append(cmd)
    q_arr = np.array(q)
    u_arr = np.array(u) + noise * rng.standard_normal((len(u), m))
    t = dt * np.arange(len(q_arr))
    return Demonstration(t=t, q=q_arr, u=np.clip(u_arr, -1, 1))
