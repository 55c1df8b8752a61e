"""A hand-scripted excavator operator for physics tests: joint-space P control through
the task's plan (it may read the plan: it is a stand-in for a human model)."""

from __future__ import annotations

import numpy as np


def follow_plan(env, cycles: int, *, gain: float = 4.0, tol: float = 0.04,
                max_steps: int = 4000, on_step=None):
    """Drive ``cycles`` dig-and-dump cycles; return the last info and the step count."""
    base = env.unwrapped
    info = {}
    steps = 0
    for _ in range(cycles):
        plan = base.plan()
        for target in plan.q_norm:
            for _ in range(max_steps):
                q = base.world.dofs.normalize(base.world.data.qpos[:4])
                err = target - q
                if np.max(np.abs(err)) < tol:
                    break
                action = np.clip(gain * err, -1.0, 1.0)
                _, _, term, trunc, info = env.step(action)
                steps += 1
                if on_step is not None:
                    on_step(info)
                if term or trunc:
                    return info, steps
        # let the dump finish and the cycle register
        for _ in range(20):
            _, _, term, trunc, info = env.step(np.zeros(4))
            steps += 1
            if on_step is not None:
                on_step(info)
    return info, steps
