"""Returns of scripted operators and an idle one under each task's default and dense reward.

The check behind issue #16's "doing the task scores above doing nothing": one seeded
short episode (calibration seed 5001) per operator, reward and env; the UR5 surface task
through the ISNA device and the ABB task through the game controller, as their
benchmarks fly them.

Usage: ``python benchmarks/dense_rewards.py``
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

import bsc_gym  # noqa: F401
from bsc_gym.human_models.camera_operator import make_camera_operator
from bsc_gym.human_models.presets import make_operator
from bsc_gym.human_models.recording import run_operator
from bsc_gym.human_models.surface_operator import make_surface_operator
from bsc_gym.wrappers import GameControllerInterface, HybridForceMotion


class Still:
    """The device held at rest."""

    operator_id = "idle"

    def __init__(self, m: int) -> None:
        self.m = m

    def reset(self, *, seed: Any, plan: Any) -> None:  # noqa: D102
        pass

    def act(self, observation: Any, info: Any) -> np.ndarray:  # noqa: D102
        return np.zeros(self.m)

    def traits(self) -> dict[str, Any]:  # noqa: D102
        return {}


def joystick(task: str) -> Any:
    return lambda name, dt: make_operator(name, task=task, dt=dt)


#: (env id, wrapper, operator factory, steps, reset options)
CASES = (
    ("bsc/QuadrotorAcrobatics-v0", None, joystick("quadrotor"), 1500, {}),
    ("bsc/ExcavatorTrenchLoad-v0", None, joystick("excavator"), 1200, {}),
    ("bsc/ExcavatorTrenchLoad-v1", None, joystick("excavator"), 1200, {}),
    ("bsc/UR5SurfaceTracking-v0", HybridForceMotion,
     lambda name, dt: make_surface_operator(name, interface="isna", dt=dt), 1500, {}),
    ("bsc/ABBTrophyInspection-v0", GameControllerInterface,
     lambda name, dt: make_camera_operator(name, dt=dt), 1500,
     {"objects": ("ball", "cube", "can")}),
)


def main() -> None:
    print(f"{'env':<28} {'reward':<8} {'skilled':>8} {'novice':>8} {'idle':>8}  (seconds)")
    for env_id, wrapper, factory, steps, options in CASES:
        for reward in ("default", "dense"):
            out = []
            for name in ("skilled", "novice", "idle"):
                env = gym.make(env_id, max_episode_steps=steps, task={"reward": reward})
                if wrapper is not None:
                    env = wrapper(env)
                dt = float(env.unwrapped.dt)
                op = Still(env.action_space.shape[0]) if name == "idle" else factory(name, dt)
                run = run_operator(env, op, cycles=1 if wrapper else 100, seed=5001,
                                   options=options)
                out.append(float(np.sum(run.rewards)))
                env.close()
            print(f"{env_id:<28} {reward:<8} " + " ".join(f"{v:8.2f}" for v in out)
                  + f"  ({steps * dt:.0f} s)")


if __name__ == "__main__":
    main()
