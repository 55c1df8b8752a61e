"""Returns of scripted operators and an idle one under each task's default and dense reward.

The check behind issue #16's "doing the task scores above doing nothing": one seeded
short episode (calibration seed 5001) per preset, reward and env.

Usage: ``python benchmarks/dense_rewards.py``
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import bsc_gym  # noqa: F401
from bsc_gym.human_models.presets import make_operator
from bsc_gym.human_models.recording import run_operator

CASES = (("bsc/QuadrotorAcrobatics-v0", "quadrotor", 1500),
         ("bsc/ExcavatorTrenchLoad-v0", "excavator", 1200),
         ("bsc/ExcavatorTrenchLoad-v1", "excavator", 1200))


def main() -> None:
    print(f"{'env':<28} {'reward':<8} {'skilled':>8} {'novice':>8} {'idle':>8}  (seconds)")
    for env_id, task, steps in CASES:
        for reward in ("default", "dense"):
            env = gym.make(env_id, max_episode_steps=steps, task={"reward": reward})
            dt = float(env.unwrapped.dt)
            out = []
            for preset in ("skilled", "novice", "noop"):
                run = run_operator(env, make_operator(preset, task=task, dt=dt), cycles=100,
                                   seed=5001)
                out.append(float(np.sum(run.rewards)))
            env.close()
            print(f"{env_id:<28} {reward:<8} " + " ".join(f"{v:8.2f}" for v in out)
                  + f"  ({steps * dt:.0f} s)")


if __name__ == "__main__":
    main()
