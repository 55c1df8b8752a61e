"""Cost of the shared-control wrapper, as ratios against references in the same run.

    python benchmarks/wrapper_overhead.py

Replays the same joystick actions (a skilled operator's, recorded once) through
``BlendedSharedControl`` (``manual``, ``bsc``, ``bsc_sa``, with a learned model) over
``bsc/ExcavatorTrenchLoad-v0`` and times, in the very same steps, the wrapped step and
the env step inside it: the ratio is the wrapper's cost on its own workload (assistance
changes the trajectory, so a separate bare replay would not be the same work). Aim
(issue #18): wrapped step <= 1.15x the env step in every mode. Manual mode computes its
logged prediction only when ``info``'s prediction entries are read; a further line reads
``info["target"]`` on every step (as the benchmark runner's intent log does).

Printed next to each figure, measured the same way in the same run: Gymnasium's own
``ClipAction`` and ``RescaleAction`` wrappers over the same env (the cost of a trivial
action wrapper), ``SyncVectorEnv`` over two copies (its step over the two env steps
inside it; it merges the rich ``info``), the same ``SyncVectorEnv`` over Hopper-v5, and
Hopper-v5's own ``env.step`` over its ``mj_step``. CPU clock of the thread (as
``env_speed``: other processes on the loaded machine do not count). Interleaved rounds
(each measurement once per round), medians of ``--repeats`` (>= 3) rounds; the load
average is printed.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

from bsc_gym.human_models import make_operator, record_demonstration
from bsc_gym.shared_control import learn_subgoals
from bsc_gym.wrappers import BlendedSharedControl

sys.path.insert(0, str(Path(__file__).resolve().parent))
from env_speed import CLOCK  # noqa: E402  (CPU clock of the thread, as env_speed)
from hopper_reference import Hopper  # noqa: E402

ENV_ID = "bsc_gym:bsc/ExcavatorTrenchLoad-v0"


class InnerTimer(gym.Wrapper):
    """Accumulates the wall time of the env steps below the wrapper under test."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.seconds = 0.0

    def step(self, action):  # noqa: D102
        t0 = CLOCK()
        out = self.env.step(action)
        self.seconds += CLOCK() - t0
        return out


def replay(env: gym.Env, inners: list[InnerTimer], actions: np.ndarray,
           read: str | None = None) -> tuple[float, float]:
    """(wrapped, inner) wall time per step over the recorded actions.

    ``read``: an ``info`` entry read after every step (timed with the step).
    """
    env.reset(seed=0)
    for inner in inners:
        inner.seconds = 0.0
    t0 = CLOCK()
    if read is None:
        for a in actions:
            env.step(a)
    else:
        for a in actions:
            env.step(a)[4][read]
    wrapped = CLOCK() - t0
    return wrapped / len(actions), sum(i.seconds for i in inners) / len(actions)


def timed(make: Callable[[list[InnerTimer]], gym.Env], actions: np.ndarray,
          read: str | None = None) -> Callable[[], tuple[float, float]]:
    """A block: build once, then each call replays ``actions`` -> (wrapped, inner) s/step."""
    inners: list[InnerTimer] = []
    env = make(inners)
    return lambda: replay(env, inners, actions, read)


def inner(env_id: str, inners: list[InnerTimer]) -> InnerTimer:
    """``gym.make(env_id)`` under an :class:`InnerTimer` (recorded in ``inners``)."""
    timer = InnerTimer(gym.make(env_id))
    inners.append(timer)
    return timer


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    demo = record_demonstration(gym.make(ENV_ID), make_operator("skilled"), 3, seed=7)
    model = learn_subgoals(demo, window=10, gamma=0.3, min_size=5)
    actions = demo.u.astype(np.float32)
    rng = np.random.default_rng(0)
    hopper_actions = rng.uniform(-1, 1, (len(actions), 2, 3))
    blocks: dict[str, Callable[[], tuple[float, float]]] = {
        mode: timed(lambda i, m=mode: BlendedSharedControl(inner(ENV_ID, i), model, mode=m),
                    actions)
        for mode in ("manual", "bsc", "bsc_sa")}
    blocks["manual, target read"] = timed(
        lambda i: BlendedSharedControl(inner(ENV_ID, i), model, mode="manual"), actions,
        read="target")
    blocks["ClipAction"] = timed(lambda i: gym.wrappers.ClipAction(inner(ENV_ID, i)), actions)
    blocks["RescaleAction"] = timed(
        lambda i: gym.wrappers.RescaleAction(inner(ENV_ID, i), -1.0, 1.0), actions)
    blocks["SyncVectorEnv x2"] = timed(
        lambda i: gym.vector.SyncVectorEnv([lambda: inner(ENV_ID, i)] * 2),
        np.repeat(actions[:, None, :], 2, axis=1))
    blocks["SyncVectorEnv x2 Hopper"] = timed(
        lambda i: gym.vector.SyncVectorEnv([lambda: inner("Hopper-v5", i)] * 2),
        hopper_actions)
    hopper = Hopper()
    runs: dict[str, list[tuple[float, float]]] = {name: [] for name in blocks}
    for _ in range(max(args.repeats, 3)):
        for name, block in blocks.items():
            runs[name].append(block())
        hopper.block()

    def figures(name: str) -> tuple[float, float, float]:
        """(wrapped, inner) s/step and their ratio, of the round with the median ratio."""
        wrapped, env_s = sorted(runs[name], key=lambda r: r[0] / r[1])[(len(runs[name]) - 1) // 2]
        return wrapped, env_s, wrapped / env_s

    clip, rescale = figures("ClipAction")[2], figures("RescaleAction")[2]
    print(f"{len(actions)} steps; model with {model.n_subgoals} subgoals; load average "
          f"{os.getloadavg()[0]:.1f}; medians of {len(hopper.ratios)} interleaved rounds")
    for mode in ("manual", "bsc", "bsc_sa"):
        wrapped, env_s, ratio = figures(mode)
        print(f"BlendedSharedControl({mode:6s}): {wrapped * 1e6:.0f} us per step, of which "
              f"env.step {env_s * 1e6:.0f} us -> {ratio:.2f}x (aim <= 1.15x; same env "
              f"under Gymnasium's ClipAction {clip:.2f}x, RescaleAction {rescale:.2f}x)")
    wrapped, env_s, ratio = figures("manual, target read")
    print(f"BlendedSharedControl(manual) with info['target'] read on every step: "
          f"{wrapped * 1e6:.0f} us per step, of which env.step {env_s * 1e6:.0f} us -> "
          f"{ratio:.2f}x")
    wrapped, env_s, ratio = figures("SyncVectorEnv x2")
    ref = figures("SyncVectorEnv x2 Hopper")[2]
    print(f"SyncVectorEnv of 2 excavators: {wrapped * 1e6:.0f} us per step, of which the 2 "
          f"env.steps {env_s * 1e6:.0f} us -> {ratio:.2f}x (SyncVectorEnv of 2 Hopper-v5 in "
          f"the same run: {ref:.2f}x)")
    print(f"reference: {hopper.text()} (env.step over its mj_step)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
