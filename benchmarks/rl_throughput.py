"""RL throughput: env steps per second while SB3 trains, vectorised vs single env.

The quadrotor (dense reward, the training episode of ``bsc_gym.rl.tasks``) and
Gymnasium's Hopper-v5 are trained with the same SB3 settings (the quadrotor expert's PPO
settings) in the same run, interleaved (quadrotor, Hopper, quadrotor, ...) so that the
machine's load hits both alike. Each figure: env steps / wall seconds of ``learn()``
(rollouts *and* gradient updates: what training costs), and the same per CPU second of
this process (other processes on a shared machine do not count). Medians over
``--repeats`` blocks.

``--copilot`` adds the excavator copilot's training env (its dense reward, the scripted
workspace novices in the loop through ``OperatorInTheLoop``: what ``bsc-gym train
copilot --task excavator`` steps) with the excavator copilot's PPO settings, and Hopper-v5
again under those settings.

Usage: ``python benchmarks/rl_throughput.py [--steps 8192] [--repeats 3] [--copilot]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv

from bsc_gym.rl.copilot import copilot_env_factory
from bsc_gym.rl.tasks import rl_task
from bsc_gym.rl.train import task_env_factory


def rate(make_env, n_envs: int, steps: int, hyper: dict) -> tuple[float, float]:
    """``(steps/s wall, steps/s CPU)`` of PPO.learn(steps) over ``n_envs`` envs."""
    venv = make_vec_env(make_env, n_envs=n_envs, seed=0, vec_env_cls=DummyVecEnv)
    model = PPO("MlpPolicy", venv, seed=0, device="cpu", verbose=0, **hyper)
    w0, c0 = time.perf_counter(), time.process_time()
    model.learn(steps)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    venv.close()
    return model.num_timesteps / wall, model.num_timesteps / cpu


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=8192)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--copilot", action="store_true",
                   help="also the excavator copilot's env and settings")
    args = p.parse_args()
    torch.set_num_threads(1)
    task = rl_task("quadrotor")
    hopper = lambda: gym.make("Hopper-v5")  # noqa: E731
    setups = [("PPO (quadrotor expert)", dict(task.hyper),
               {"quadrotor": task_env_factory(task), "Hopper-v5": hopper})]
    if args.copilot:
        exc = rl_task("excavator")
        setups.append(("PPO (excavator copilot)", dict(exc.copilot_hyper or {}),
                       {"excavator copilot": copilot_env_factory("excavator", "residual"),
                        "Hopper-v5": hopper}))
    for label, hyper, envs in setups:
        results: dict[tuple[str, int], list[tuple[float, float]]] = {}
        for _ in range(args.repeats):
            for n in (1, 4):
                for name, make in envs.items():
                    results.setdefault((name, n), []).append(rate(make, n, args.steps, hyper))
        print(f"{label} {hyper}, {args.steps} steps per block, median of {args.repeats}:")
        print(f"{'env':<18} {'n_envs':>6} {'steps/s wall':>13} {'steps/s CPU':>12}")
        for (name, n), vals in results.items():
            print(f"{name:<18} {n:>6} {statistics.median(v[0] for v in vals):>13.0f} "
                  f"{statistics.median(v[1] for v in vals):>12.0f}")


if __name__ == "__main__":
    main()
