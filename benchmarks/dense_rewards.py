"""Returns of scripted operators, a random and an idle one under each task's rewards.

The check behind issue #16's "doing the task scores above doing nothing": one seeded
short episode (calibration seed 5001) per operator, reward and env; the UR5 surface task
through the ISNA device and the ABB task through the game controller, as their
benchmarks fly them; the UR5 material handling by its scripted pick-and-place
(:mod:`bsc_gym.envs.ur5_surface.handling_script`, in the skilled column; it has no
novice). ``random``: uniform actions in the (device's) action space, seeded.

Usage: ``python benchmarks/dense_rewards.py``
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

import bsc_gym  # noqa: F401
from bsc_gym.envs.ur5_surface.handling_script import PickAndPlaceScript
from bsc_gym.human_models.camera_operator import make_camera_operator
from bsc_gym.human_models.presets import make_operator
from bsc_gym.human_models.recording import run_operator
from bsc_gym.human_models.surface_operator import make_surface_operator
from bsc_gym.wrappers import GameControllerInterface, HybridForceMotion

OPERATORS = ("skilled", "novice", "random", "idle")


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


class Random(Still):
    """Uniform actions in [-1, 1] (seeded by ``reset``)."""

    operator_id = "random"

    def reset(self, *, seed: Any, plan: Any) -> None:  # noqa: D102
        self.rng = np.random.default_rng(seed)

    def act(self, observation: Any, info: Any) -> np.ndarray:  # noqa: D102
        return self.rng.uniform(-1.0, 1.0, self.m).astype(np.float32)


def joystick(task: str) -> Any:
    return lambda name, env: make_operator(name, task=task, dt=float(env.unwrapped.dt))


def pick_and_place(name: str, env: Any) -> Any:
    return PickAndPlaceScript.for_env(env) if name == "skilled" else None


#: (env id, wrapper, operator factory (None: no such operator), steps, cycles, options)
CASES = (
    ("bsc/QuadrotorAcrobatics-v0", None, joystick("quadrotor"), 1500, 100, {}),
    ("bsc/ExcavatorTrenchLoad-v0", None, joystick("excavator"), 1200, 100, {}),
    ("bsc/ExcavatorTrenchLoad-v1", None, joystick("excavator"), 1200, 100, {}),
    ("bsc/UR5SurfaceTracking-v0", HybridForceMotion,
     lambda name, env: make_surface_operator(name, interface="isna",
                                             dt=float(env.unwrapped.dt)), 1500, 1, {}),
    ("bsc/UR5MaterialHandling-v0", None, pick_and_place, 1500, 1, {}),
    ("bsc/ABBTrophyInspection-v0", GameControllerInterface,
     lambda name, env: make_camera_operator(name, dt=float(env.unwrapped.dt)), 1500, 1,
     {"objects": ("ball", "cube", "can")}),
)


def main() -> None:
    print(f"{'env':<28} {'reward':<8} " + " ".join(f"{n:>8}" for n in OPERATORS)
          + "  (seconds)")
    for env_id, wrapper, factory, steps, cycles, options in CASES:
        for reward in ("default", "dense"):
            out = []
            for name in OPERATORS:
                env = gym.make(env_id, max_episode_steps=steps, task={"reward": reward})
                if wrapper is not None:
                    env = wrapper(env)
                dt = float(env.unwrapped.dt)
                m = env.action_space.shape[0]
                op = {"idle": Still(m), "random": Random(m)}.get(name) or factory(name, env)
                if op is None:
                    out.append("-")
                else:
                    run = run_operator(env, op, cycles=cycles, seed=5001, options=options)
                    out.append(f"{float(np.sum(run.rewards)):.2f}")
                env.close()
            print(f"{env_id:<28} {reward:<8} " + " ".join(f"{v:>8}" for v in out)
                  + f"  ({steps * dt:.0f} s)")


if __name__ == "__main__":
    main()
