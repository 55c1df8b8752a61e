"""Gymnasium's Hopper-v5, timed as our envs are: the reference next to every speed ratio.

Issue #18 compares each ``env.step`` with its own raw physics (``mujoco.mj_step`` of the
same substeps, timed inside the very same steps) and puts Gymnasium's Hopper-v5 beside
it, measured the same way in the same run: a block of our env, then a block of Hopper,
repeated, the median of each. The Hopper block is ``env_speed``'s (unwrapped, as our
factories' envs are; seeded uniform random actions; reset when it falls).
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from env_speed import hopper_block, hopper_env  # noqa: E402  (the shared Hopper timing)


class Hopper:
    """Hopper-v5's ``env.step`` over its raw ``mj_step``, one block at a time.

    Each block is :func:`env_speed.hopper_block` (CPU clock of the thread, as every
    figure of the speed benchmarks) over the same seeded random actions.

    Args:
        steps: steps per block.
        seed: seed of the actions.
    """

    def __init__(self, steps: int = 1500, seed: int = 0) -> None:
        self.env = hopper_env()
        rng = np.random.default_rng(seed)
        self.actions = rng.uniform(-1, 1, (steps, *self.env.action_space.shape))
        self.ratios: list[float] = []
        self.step_s: list[float] = []

    def block(self) -> float:
        """Time one block; return (and record) env.step / mj_step."""
        total, physics = hopper_block(self.env, self.actions)
        self.ratios.append(total / physics)
        self.step_s.append(total / len(self.actions))
        return self.ratios[-1]

    def median(self) -> float:
        """Median ratio of the blocks so far (the lower middle one for an even count)."""
        return statistics.median_low(self.ratios)

    def text(self) -> str:
        """``Hopper-v5 in the same run 1.40x (its env.step .. us, median of n blocks)``."""
        mid = self.ratios.index(self.median())
        return (f"Hopper-v5 in the same run {self.ratios[mid]:.2f}x "
                f"(its env.step {self.step_s[mid] * 1e6:.0f} us, "
                f"median of {len(self.ratios)} blocks)")
