"""Cost of the shared-control wrapper, as ratios against the bare env in the same run.

    python benchmarks/wrapper_overhead.py [--only excavator quadrotor ur5] [--repeats R]

Method (issue #32): ``BlendedSharedControl(gym.make(id))`` is timed against the bare
``gym.make(id)`` over the same work. The wrapped env replays an operator's recorded
inputs ``u_h`` once untimed, recording the commands ``u_b`` it passes down; then each
round times the wrapped env on ``u_h`` and the bare env on those ``u_b`` (both from a
seeded reset), so both step through the very same physics states and the ratio is the
wrapper's whole cost: its own code, the controller and the ``info`` it adds, plus any
cost its ``info`` causes in layers below (timing only the inner steps of the wrapped run
leaves out the call overhead around them, 0.04-0.2x). Workloads:

- ``excavator``: ``bsc/ExcavatorTrenchLoad-v0``, a skilled operator's 3 cycles, the
  model learned from them (window 10, gamma 0.3, min_size 5);
- ``quadrotor``: ``bsc/QuadrotorAcrobatics-v0``, a skilled pilot's 2 laps, the plan's
  4 waypoints as the model, the experiment's ``whole_turns``; also
  ``BSCController.step`` alone (its calls of the wrapped run, replayed on the recorded
  inputs) against one raw ``mj_step(nstep=5)`` of the same run's physics (aim: <= 1x);
- ``ur5``: ``bsc/UR5SurfaceTracking-v0``, a skilled ISNA run's joint commands, the
  plan's subgoals as the model.

``bsc/UR5MaterialHandling-v0`` and ``bsc/ABBTrophyInspection-v0`` take 7 action axes
(6 joints and the gripper or camera) over a 6-DOF ``info["q"]``: the wrapper cannot be
put on them (it blends the action in the space of ``q``), and the script says so.

Modes ``manual``, ``bsc``, ``bsc_sa``; manual mode computes its logged prediction only
when ``info``'s prediction entries are read, and a further line reads
``info["target"]`` on every step (as the benchmark runner's intent log does). Next to
them, measured the same way: Gymnasium's ``ClipAction`` over the same env and actions.
CPU clock of the thread (as ``env_speed``); interleaved rounds, medians of ``--repeats``
(>= 3); the CPU model and load are printed (:mod:`machine`). Aim: <= 1.15x on the
excavator and UR5, <= 1.5x on the quadrotor.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from bsc_gym.envs.excavator import compile_kernels
from bsc_gym.human_models import make_operator, record_demonstration
from bsc_gym.shared_control import BSCConfig, SubgoalModel, learn_subgoals
from bsc_gym.wrappers import BlendedSharedControl

sys.path.insert(0, str(Path(__file__).resolve().parent))
from env_speed import (  # noqa: E402  (the shared workloads and clock)
    CLOCK,
    PhysicsTimer,
    quadrotor_actions,
    ur5_surface_actions,
)
from machine import machine_line  # noqa: E402

MODES = ("manual", "bsc", "bsc_sa")
PARTS = ("excavator", "quadrotor", "ur5")
#: Ids the wrapper does not apply to, and why.
NOT_APPLICABLE = {
    "bsc/UR5MaterialHandling-v0": "7 action axes (6 joints + gripper) over a 6-DOF q",
    "bsc/ABBTrophyInspection-v0": "7 action axes (6 joints + camera) over a 6-DOF q",
}


class Recorder(gym.Wrapper):
    """Records the actions passed to the env below (the wrapper's commands ``u_b``)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.actions: list[np.ndarray] = []

    def step(self, action: Any) -> Any:  # noqa: D102
        self.actions.append(np.array(action, copy=True))
        return self.env.step(action)


def run(env: gym.Env, actions: np.ndarray, read: str | None = None) -> float:
    """CPU seconds per step of ``env.step`` over ``actions`` after ``reset(seed=0)``.

    ``read``: an ``info`` entry read after every step (timed with the step).
    """
    env.reset(seed=0)
    t0 = CLOCK()
    if read is None:
        for a in actions:
            env.step(a)
    else:
        for a in actions:
            env.step(a)[4][read]
    return (CLOCK() - t0) / len(actions)


def commands_of(env_id: str, wrap: Callable[[gym.Env], gym.Env], actions: np.ndarray
                ) -> np.ndarray:
    """The actions ``wrap(gym.make(env_id))`` passes down when it replays ``actions``."""
    recorder = Recorder(gym.make(env_id))
    env = wrap(recorder)
    env.reset(seed=0)
    for a in actions:
        env.step(a)
    return np.array(recorder.actions)


def workload(part: str) -> tuple[str, np.ndarray, SubgoalModel, BSCConfig | None]:
    """``(env id, operator inputs, model, config)`` of a part."""
    if part == "excavator":
        env_id = "bsc/ExcavatorTrenchLoad-v0"
        demo = record_demonstration(gym.make(env_id), make_operator("skilled"), 3, seed=7)
        return (env_id, demo.u.astype(np.float32),
                learn_subgoals(demo, window=10, gamma=0.3, min_size=5), None)
    env_id, actions = (("bsc/QuadrotorAcrobatics-v0", quadrotor_actions()) if part == "quadrotor"
                       else ("bsc/UR5SurfaceTracking-v0", ur5_surface_actions()))
    env = gym.make(env_id)
    env.reset(seed=0)
    model = SubgoalModel.from_means(env.unwrapped.plan().q_norm)
    config = None
    if part == "quadrotor":
        from bsc_gym.benchmark.experiments.quadrotor import WHOLE_TURNS

        config = BSCConfig(whole_turns=WHOLE_TURNS)
    return env_id, actions.astype(np.float32), model, config


def controller_cost(env_id: str, model: SubgoalModel, config: BSCConfig | None,
                    actions: np.ndarray, mode: str, repeats: int) -> tuple[float, float]:
    """``(BSCController.step_validated s/call, mj_step s/step)`` over one wrapped run.

    The controller's inputs ``(x, u_h)`` of the run are recorded, then replayed on the
    controller alone (reset at the run's start); the physics is the ``mj_step`` time of
    the same run (:class:`env_speed.PhysicsTimer`). Medians of ``repeats``.
    """
    from bsc_gym.envs.quadrotor import world_mujoco as quad_world

    env = BlendedSharedControl(gym.make(env_id), model, mode=mode, config=config)
    ctrl = env.controller
    calls: list[tuple[np.ndarray, np.ndarray]] = []
    original = ctrl.step_validated

    def recording(x: np.ndarray, u: np.ndarray, dt: float, **kw: Any) -> Any:
        calls.append((x.copy(), u.copy()))
        return original(x, u, dt, **kw)

    ctrl.step_validated = recording  # type: ignore[method-assign]
    _, info = env.reset(seed=0)
    x0 = np.array(info["q"], dtype=np.float64)
    physics = []
    for _ in range(repeats):
        with PhysicsTimer(quad_world) as timer:
            for a in actions:
                env.step(a)
            env.reset(seed=0)
        physics.append(timer.physics() / len(actions))
    del ctrl.step_validated
    calls = calls[:len(actions)]
    dt, lazy = env.dt, env._lazy
    step = ctrl.step_validated
    costs = []
    for _ in range(repeats):
        ctrl.reset(x0)
        t0 = CLOCK()
        for x, u in calls:
            step(x, u, dt, defer=lazy)
        costs.append((CLOCK() - t0) / len(calls))
    return statistics.median(costs), statistics.median(physics)


def part_figures(part: str, repeats: int) -> None:
    """Print the wrapper's ratios (and ClipAction's) over the bare env for one part."""
    env_id, actions, model, config = workload(part)
    blocks: dict[str, tuple[Callable[[], float], Callable[[], float]]] = {}

    def pair(name: str, wrap: Callable[[gym.Env], gym.Env], read: str | None = None) -> None:
        commands = commands_of(env_id, wrap, actions).astype(np.float32)
        wrapped, bare = wrap(gym.make(env_id)), gym.make(env_id)
        blocks[name] = (lambda: run(wrapped, actions, read), lambda: run(bare, commands))

    for mode in MODES:
        pair(mode, lambda e, m=mode: BlendedSharedControl(e, model, mode=m, config=config))
    pair("manual, target read",
         lambda e: BlendedSharedControl(e, model, mode="manual", config=config), "target")
    pair("ClipAction", gym.wrappers.ClipAction)
    runs: dict[str, list[tuple[float, float]]] = {name: [] for name in blocks}
    for _ in range(max(repeats, 3)):
        for name, (wrapped, bare) in blocks.items():
            runs[name].append((wrapped(), bare()))

    def figures(name: str) -> tuple[float, float, float]:
        """(wrapped, bare) s/step and their ratio, of the round with the median ratio."""
        rows = sorted(runs[name], key=lambda r: r[0] / r[1])
        wrapped, bare = rows[(len(rows) - 1) // 2]
        return wrapped, bare, wrapped / bare

    aim = 1.5 if part == "quadrotor" else 1.15
    clip = figures("ClipAction")[2]
    print(f"{env_id}: {len(actions)} steps; model with {model.n_subgoals} subgoals; medians "
          f"of {len(runs['ClipAction'])} interleaved rounds")
    for name in (*MODES, "manual, target read"):
        wrapped, bare, ratio = figures(name)
        print(f"  BlendedSharedControl({name}): {wrapped * 1e6:.0f} us per step, the bare "
              f"gym.make env over the same commands {bare * 1e6:.0f} us -> {ratio:.2f}x (aim "
              f"<= {aim}x; Gymnasium's ClipAction on the same env {clip:.2f}x)")
    if part == "quadrotor":
        for mode in MODES:
            cost, physics = controller_cost(env_id, model, config, actions, mode, 3)
            print(f"  BSCController.step ({mode}): {cost * 1e6:.1f} us per call; raw "
                  f"mj_step(nstep=5) of the same run {physics * 1e6:.1f} us -> "
                  f"{cost / physics:.2f}x (aim <= 1x)")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--only", nargs="+", choices=PARTS, default=PARTS)
    args = parser.parse_args(argv)
    print(f"at start: {machine_line()}", flush=True)
    compile_kernels((0,))  # v0's compiled soil kernels from the first step
    for part in args.only:
        part_figures(part, args.repeats)
    for env_id, why in NOT_APPLICABLE.items():
        print(f"{env_id}: not measured, the wrapper does not apply ({why})")
    print(f"at end: {machine_line()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
