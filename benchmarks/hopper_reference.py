"""Gymnasium's Hopper-v5, timed as our envs are: the reference next to every speed ratio.

Issue #18 compares each ``env.step`` with its own raw physics (``mujoco.mj_step`` of the
same substeps, timed inside the very same steps) and puts Gymnasium's Hopper-v5 beside
it, measured the same way in the same run: a block of our env, then a block of Hopper,
repeated, the median of each. Hopper is stepped unwrapped (as our factories' envs are,
without ``gym.make``'s checker wrappers) with seeded uniform random actions, reset when
it falls.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from env_speed import PhysicsTimer  # noqa: E402  (the benchmarks' shared mj_step timer)


class Hopper:
    """Hopper-v5's ``env.step`` over its raw ``mj_step``, one block at a time.

    Args:
        steps: steps per block.
        seed: seed of the actions and of the first reset.
    """

    def __init__(self, steps: int = 1000, seed: int = 0) -> None:
        from gymnasium.envs.mujoco import mujoco_env

        self.module = mujoco_env
        self.env = gym.make("Hopper-v5").unwrapped
        rng = np.random.default_rng(seed)
        self.actions = rng.uniform(-1, 1, (steps, *self.env.action_space.shape))
        self.seed = seed
        self.ratios: list[float] = []
        self.step_s: list[float] = []

    def block(self) -> float:
        """Time one block; return (and record) env.step / mj_step."""
        env = self.env
        env.reset(seed=self.seed)
        with PhysicsTimer(self.module) as physics:
            t0 = time.perf_counter()
            for a in self.actions:
                _, _, term, trunc, _ = env.step(a)
                if term or trunc:
                    env.reset()
            total = time.perf_counter() - t0
        self.ratios.append(total / physics.seconds)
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


