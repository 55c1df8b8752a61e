"""Cost of the shared-control wrapper, as a ratio against the bare env in the same run.

    python benchmarks/wrapper_overhead.py

Replays the same joystick actions (a skilled operator's, recorded once) through
``BlendedSharedControl`` (``manual``, ``bsc``, ``bsc_sa``, with a learned model) over
``bsc/ExcavatorTrenchLoad-v0`` and times, in the very same steps, the wrapped step and
the env step inside it: the ratio is the wrapper's cost on its own workload (assistance
changes the trajectory, so a separate bare replay would not be the same work). Aim:
wrapped step <= 1.2x the env step.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from bsc_gym.human_models import make_operator, record_demonstration
from bsc_gym.shared_control import learn_subgoals
from bsc_gym.wrappers import BlendedSharedControl


class InnerTimer(gym.Wrapper):
    """Accumulates the wall time of the env steps below the wrapper under test."""

    seconds = 0.0

    def step(self, action):  # noqa: D102
        t0 = time.perf_counter()
        out = self.env.step(action)
        self.seconds += time.perf_counter() - t0
        return out


def replay(env: gym.Env, inner: InnerTimer, actions: np.ndarray) -> tuple[float, float]:
    """(wrapped, inner) wall time per step over the recorded actions."""
    env.reset(seed=0)
    inner.seconds = 0.0
    t0 = time.perf_counter()
    for a in actions:
        env.step(a)
    return (time.perf_counter() - t0) / len(actions), inner.seconds / len(actions)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    env_id = "bsc_gym:bsc/ExcavatorTrenchLoad-v0"
    demo = record_demonstration(gym.make(env_id), make_operator("skilled"), 3, seed=7)
    model = learn_subgoals(demo, window=10, gamma=0.3, min_size=5)
    actions = demo.u.astype(np.float32)
    print(f"{len(actions)} steps; model with {model.n_subgoals} subgoals")
    for mode in ("manual", "bsc", "bsc_sa"):
        inner = InnerTimer(gym.make(env_id))
        env = BlendedSharedControl(inner, model, mode=mode)
        wrapped, env_s = min(replay(env, inner, actions) for _ in range(args.repeats))
        print(f"BlendedSharedControl({mode:6s}): {wrapped * 1e6:.0f} us per step, of which "
              f"env.step {env_s * 1e6:.0f} us -> {wrapped / env_s:.2f}x (aim <= 1.2x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
