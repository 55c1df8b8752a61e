"""A hand-scripted excavator driver: joint-space P control through the task's plan.

Not a human model (see :mod:`bsc_gym.human_models`): an ideal, noise-free operator that
tests and benchmarks use to exercise the physics. It reads the plan, as operators may.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np


def drive_to(env: gym.Env, target: np.ndarray, *, gain: float = 4.0, tol: float = 0.04,
             max_steps: int = 4000, on_step: Callable[[dict[str, Any]], None] | None = None
             ) -> tuple[dict[str, Any], int, bool]:
    """Drive the joints to ``target`` (normalized); return (last info, steps, episode over)."""
    base: Any = env.unwrapped
    info: dict[str, Any] = {}
    for k in range(max_steps):
        q = base.world.dofs.normalize(base.world.data.qpos[:4])
        err = target - q
        if np.max(np.abs(err)) < tol:
            return info, k, False
        _, _, term, trunc, info = env.step(np.clip(gain * err, -1.0, 1.0))
        if on_step is not None:
            on_step(info)
        if term or trunc:
            return info, k + 1, True
    return info, max_steps, False


def follow_plan(env: gym.Env, cycles: int, *, gain: float = 4.0, tol: float = 0.04,
                max_steps: int = 4000,
                on_step: Callable[[dict[str, Any]], None] | None = None
                ) -> tuple[dict[str, Any], int]:
    """Drive ``cycles`` dig-and-dump cycles through the plan; return (last info, steps)."""
    base: Any = env.unwrapped
    info: dict[str, Any] = {}
    steps = 0
    for _ in range(cycles):
        for target in base.plan().q_norm:
            info, k, over = drive_to(env, target, gain=gain, tol=tol, max_steps=max_steps,
                                     on_step=on_step)
            steps += k
            if over:
                return info, steps
        for _ in range(20):  # let the dump finish and the cycle register
            _, _, term, trunc, info = env.step(np.zeros(4))
            steps += 1
            if on_step is not None:
                on_step(info)
            if term or trunc:
                return info, steps
    return info, steps
