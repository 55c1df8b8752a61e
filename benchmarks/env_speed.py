"""Speed of the task envs, as ratios against raw physics in the same run.

    python benchmarks/env_speed.py [--only excavator quadrotor ur5 abb]

Workload: the actions of scripted dig-and-dump cycles (recorded once, replayed), so the
soil model cuts, pours and relaxes as in real use. Reported:
- env steps/s and the real-time factor (simulated s per wall s, one core);
- ``env.step`` over the raw ``mj_step`` cost of the same substeps, timed inside the very
  same steps (aim <= 1.3x), on the CPU clock of the thread (``time.thread_time``, so
  other processes on a loaded machine do not count), next to Gymnasium's Hopper-v5
  measured the same way in the same run: blocks of v0, v1 and Hopper-v5 interleaved
  ``--repeats`` times, medians printed with the load average;
- the soil model's cost per step at two grid resolutions (48 x 64 and 192 x 256 cells)
  and the cells its relaxation visits: per-step soil work touches only the tiles near
  recent changes, so it follows the disturbed area (in cells), not the container's size;
- for bsc/ExcavatorTrenchLoad-v1 (hydraulic circuit, v1 soil; replaying its own scripted
  cycles): the same figures and its step cost against v0's in the same run;
- for bsc/QuadrotorAcrobatics-v0 (replaying a skilled pilot's laps) and
  bsc/UR5SurfaceTracking-v0 / bsc/UR5MaterialHandling-v0 (replaying a skilled operator's
  ISNA run, and a scripted pick-and-place) and bsc/ABBTrophyInspection-v0 (a skilled
  operator's game-controller run): steps/s, real-time factor and the same ratio to raw
  physics.
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from bsc_gym.envs import arm as arm_world
from bsc_gym.envs.core import ActionCheck
from bsc_gym.envs.excavator import (
    ExcavatorConfig,
    compile_kernels,
    make_trench_load_env,
    world_mujoco,
)
from bsc_gym.envs.excavator.scripted import follow_plan
from bsc_gym.envs.excavator.soil import SoilGrid
from bsc_gym.envs.quadrotor import make_acrobatics_env
from bsc_gym.envs.quadrotor import world_mujoco as quad_world
from bsc_gym.envs.ur5_surface import make_material_handling_env, make_surface_tracking_env
from bsc_gym.human_models import make_operator, run_operator

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402  (CPU model and load, printed with the figures)

SOIL_METHODS = ("depth_at", "cut", "deposit", "relax", "step")
#: The parts of the benchmark (``--only``).
PARTS = ("excavator", "quadrotor", "ur5", "abb")
#: The clock of every figure: CPU time of this thread (a loaded machine's other
#: processes do not count; ``time.perf_counter`` would count their time slices).
CLOCK = time.thread_time


def record_actions(cycles: int, make: Any = None) -> np.ndarray:
    """Actions of ``cycles`` scripted cycles from seed 0 (``make``: the env factory)."""
    env = (make or make_trench_load_env)()
    env.reset(seed=0)
    actions: list[np.ndarray] = []
    original = env.step

    def recording_step(action: Any) -> Any:
        actions.append(np.array(action, dtype=np.float64))
        return original(action)

    env.step = recording_step  # type: ignore[method-assign]
    follow_plan(env, cycles)
    return np.array(actions)


class SoilTimer:
    """Accumulates the wall time spent in the soil model's per-step methods."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._saved: dict[str, Any] = {}

    def __enter__(self) -> SoilTimer:
        for name in SOIL_METHODS:
            fn = getattr(SoilGrid, name)
            self._saved[name] = fn

            def timed(*args: Any, _fn: Any = fn, **kwargs: Any) -> Any:
                t0 = CLOCK()
                try:
                    return _fn(*args, **kwargs)
                finally:
                    self.seconds += CLOCK() - t0

            setattr(SoilGrid, name, timed)
        return self

    def __exit__(self, *exc: Any) -> None:
        for name, fn in self._saved.items():
            setattr(SoilGrid, name, fn)


def replay(env: Any, actions: np.ndarray) -> float:
    """CPU seconds (:data:`CLOCK`) for ``env.step`` over ``actions`` after a seeded reset."""
    env.reset(seed=0)
    t0 = CLOCK()
    for a in actions:
        env.step(a)
    return CLOCK() - t0


class PhysicsTimer:
    """Accumulates the CPU time (:data:`CLOCK`) of the ``mujoco.mj_step`` calls a module makes.

    The timing has a cost of its own: per call, part of it falls inside the timed span
    (counted as physics) and the rest around it (counted in the step that made the
    call). :meth:`physics` and :meth:`step` take both off, as :func:`timer_cost`
    measures them in the same run, so the ratios are those of the untimed code.
    """

    def __init__(self, module: Any = world_mujoco) -> None:
        self.seconds = 0.0
        self.calls = 0
        self.module = module

    def timed(self, fn: Any) -> Any:
        """``fn`` with its calls' CPU time added to :attr:`seconds`."""

        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = CLOCK()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds += CLOCK() - t0
                self.calls += 1

        return timed

    def __enter__(self) -> PhysicsTimer:
        self.module.mujoco = _PatchedMujoco(self.timed(mujoco.mj_step))
        return self

    def __exit__(self, *exc: Any) -> None:
        self.module.mujoco = mujoco

    def physics(self) -> float:
        """The physics' CPU seconds, without the timing's share inside the spans."""
        return self.seconds - self.calls * timer_cost()[0]

    def step(self, total: float) -> float:
        """``total`` (CPU seconds of steps that made the calls) without the timing's cost."""
        return total - self.calls * timer_cost()[1]


@functools.cache
def timer_cost(calls: int = 100_000, repeats: int = 5) -> tuple[float, float]:
    """CPU seconds per call that :meth:`PhysicsTimer.timed` adds: ``(inside, total)``.

    ``inside``: the part within the timed span; ``total``: all of it (the call through
    the wrapper less the bare call). Measured on a function that does nothing, the
    median of ``repeats`` runs of ``calls`` calls; once per process.
    """

    def nothing(*args: Any, **kwargs: Any) -> None:
        return None

    inside, total = [], []
    for _ in range(repeats):
        probe = PhysicsTimer(None)
        timed = probe.timed(nothing)
        t0 = CLOCK()
        for _ in range(calls):
            timed(0, 0, nstep=1)
        t1 = CLOCK()
        for _ in range(calls):
            nothing(0, 0, nstep=1)
        t2 = CLOCK()
        inside.append(probe.seconds / calls)
        total.append(((t1 - t0) - (t2 - t1)) / calls)
    return statistics.median(inside), statistics.median(total)


class FloorEnv(gym.Env):  # type: ignore[type-arg]
    """The least a Gymnasium env over the same physics does per step: the floor.

    A replay of an env's own run at the MuJoCo level: the physics state after its seeded
    reset, then per step the ``ctrl`` its world wrote, one ``mj_step`` of its substeps
    (through ``module``, so :class:`PhysicsTimer` times it), a float32 observation of
    ``qpos`` and ``qvel`` and an empty ``info``; the action is validated
    (:class:`~bsc_gym.envs.core.ActionCheck`), as every env here must. Model parameters a
    world changes on the fly (the excavator's soil friction and payload) stay as they
    were, so its trajectory is not the env's; its ratio is against its own ``mj_step``.

    Args:
        env: a task env (its model and data are used, then restored by its own reset).
        actions: the actions of the run to replay.
        module: the module whose ``mujoco.mj_step`` the world calls.
    """

    def __init__(self, env: Any, actions: np.ndarray, module: Any) -> None:
        world = env.world
        self.model, self.data, self.frame_skip = world.model, world.data, world.frame_skip
        self.module = module
        self.action_space, self.observation_space = env.action_space, env.observation_space
        self._check = ActionCheck(env.action_space)
        m, d = self.model, self.data
        env.reset(seed=0)
        self._spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._start = np.empty(mujoco.mj_stateSize(m, self._spec))
        mujoco.mj_getState(m, d, self._start, self._spec)
        ctrl = []
        for a in actions:
            env.step(a)
            ctrl.append(d.ctrl.copy())
        self._ctrl = np.array(ctrl)
        self._k = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Back to the env's state after its seeded reset."""
        mujoco.mj_setState(self.model, self.data, self._start, self._spec)
        mujoco.mj_forward(self.model, self.data)
        self._k = 0
        return np.zeros(self.observation_space.shape, np.float32), {}

    def step(self, action: Any):
        """Validate, write the run's ``ctrl``, step the physics, observe."""
        self._check(action)
        d = self.data
        d.ctrl[:] = self._ctrl[self._k]
        self._k += 1
        self.module.mujoco.mj_step(self.model, d, nstep=self.frame_skip)
        return (np.array(d.qpos.tolist() + d.qvel.tolist(), dtype=np.float32), 0.0, False,
                False, {})


def breakdown(env: Any, actions: np.ndarray, module: Any, floor: FloorEnv) -> tuple[float,
                                                                                   float]:
    """``(world.apply / its mj_step, floor step / its mj_step)``: one replay of each.

    ``world.apply`` (the machine's models and sensors on top of the physics, without the
    task's observation, reward, events and info) is timed in a replay of its own, so the
    clock calls around it do not weigh on the env.step figure.
    """
    world = env.world
    steps = PhysicsTimer(None)  # times world.apply (its own cost comes off too)
    world.apply = steps.timed(world.apply)
    try:
        with PhysicsTimer(module) as physics:
            replay(env, actions)
    finally:
        del world.apply  # the class's method again
    with PhysicsTimer(module) as floor_physics:
        floor_s = replay(floor, actions)
    apply_s = physics.step(steps.seconds - steps.calls * timer_cost()[0])
    return (apply_s / physics.physics(),
            floor_physics.step(floor_s) / floor_physics.physics())


class _PatchedMujoco:
    """``mujoco`` with ``mj_step`` replaced, as seen from world_mujoco."""

    def __init__(self, mj_step: Any) -> None:
        self.mj_step = mj_step

    def __getattr__(self, name: str) -> Any:
        return getattr(mujoco, name)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--only", nargs="+", choices=PARTS, default=PARTS,
                        help="the parts to run (default: all; each prints its Hopper-v5 "
                             "reference of the same run)")
    args = parser.parse_args(argv)
    print(f"at start: {machine_line()}", flush=True)
    compile_kernels()  # the compiled per-step speed from the first step (no interpreted calls)
    if "excavator" in args.only:
        excavator_part(args.cycles, args.repeats)
    if "quadrotor" in args.only:
        quadrotor(args.repeats)
    if "ur5" in args.only:
        ur5(args.repeats)
    if "abb" in args.only:
        abb(args.repeats)
    print(f"at end: {machine_line()}")
    return 0


def excavator_part(cycles: int, repeats: int) -> None:
    """The excavators against Hopper-v5, then the soil model's cost at two grid sizes."""
    actions = excavators(cycles, repeats)
    steps = len(actions)
    for shape in ((48, 64), (192, 256)):
        grid_env = make_trench_load_env(config=ExcavatorConfig(grid_shape=shape))
        best_soil, best_total = float("inf"), float("inf")
        for _ in range(repeats):
            with SoilTimer() as timer:
                total = replay(grid_env, actions)
            best_soil, best_total = min(best_soil, timer.seconds), min(best_total, total)
        grid_env.reset(seed=0)
        visited = []
        for a in actions:
            grid_env.step(a)
            visited.append(grid_env.world.soil.cells_relaxed)
        cells = shape[0] * shape[1]
        print(f"soil grid {shape[0]:3d} x {shape[1]:3d}: soil model {best_soil / steps * 1e6:5.1f}"
              f" us/step = {best_soil / best_total:4.0%} of env.step "
              f"({best_total / steps * 1e6:.0f} us); relaxation visits "
              f"{np.mean(visited) / 2:.0f} cells per pass = {np.mean(visited) / 2 / cells:.0%} "
              f"of the grid")


def hopper_block(env: Any, actions: np.ndarray) -> tuple[float, float]:
    """CPU seconds of Hopper-v5's ``env.step`` over ``actions`` and of its ``mj_step`` calls.

    Reset (seed 0) whenever it falls; resets are not timed.
    """
    from gymnasium.envs.mujoco import mujoco_env

    total = 0.0
    with PhysicsTimer(mujoco_env) as physics:  # its resets call mj_forward, not mj_step
        env.reset(seed=0)
        for a in actions:
            t0 = CLOCK()
            _, _, term, trunc, _ = env.step(a)
            total += CLOCK() - t0
            if term or trunc:
                env.reset(seed=0)
    # the step spans hold a clock call each, as the physics spans do (timer_cost's inside)
    return physics.step(total - len(actions) * timer_cost()[0]), physics.physics()


def hopper_env() -> Any:
    """Gymnasium's Hopper-v5 (unwrapped: its own step, as ours is timed unwrapped)."""
    import gymnasium as gym

    return gym.make("Hopper-v5").unwrapped


def excavators(cycles: int, repeats: int) -> np.ndarray:
    """v0 and v1 on their scripted cycles, interleaved with Hopper-v5; prints the figures.

    Each repeat times one block of each (v0, v1, Hopper-v5 on 1500 seeded random
    actions), so a change in the machine's load hits all three alike; the medians over
    the repeats are printed, each ratio next to Hopper-v5's from the same run. Returns
    v0's actions (the soil lines replay them).
    """
    from bsc_gym.envs.excavator import world_v1
    from bsc_gym.envs.excavator.excavator_v1 import make_trench_load_env_v1

    actions = record_actions(cycles)
    actions_v1 = record_actions(cycles, make_trench_load_env_v1)
    env, env_v1, hopper = make_trench_load_env(), make_trench_load_env_v1(), hopper_env()
    hopper_actions = np.random.default_rng(0).uniform(-1, 1, (1500, 3))
    blocks: dict[str, list[tuple[float, float]]] = {"v0": [], "v1": [], "hopper": []}
    floors = FloorEnv(env, actions, world_mujoco), FloorEnv(env_v1, actions_v1, world_v1)
    parts: dict[str, list[tuple[float, float]]] = {"v0": [], "v1": []}
    for _ in range(repeats):
        with PhysicsTimer() as physics:
            total = replay(env, actions)
        blocks["v0"].append((physics.step(total), physics.physics()))
        with PhysicsTimer(world_v1) as physics:
            total = replay(env_v1, actions_v1)
        blocks["v1"].append((physics.step(total), physics.physics()))
        blocks["hopper"].append(hopper_block(hopper, hopper_actions))
        parts["v0"].append(breakdown(env, actions, world_mujoco, floors[0]))
        parts["v1"].append(breakdown(env_v1, actions_v1, world_v1, floors[1]))

    def med(name: str, steps: int) -> tuple[float, float, float]:
        """Median step [s], median physics per step [s], median ratio."""
        runs = blocks[name]
        return (statistics.median(t for t, _ in runs) / steps,
                statistics.median(p for _, p in runs) / steps,
                statistics.median(t / p for t, p in runs))

    step0, phys0, ratio0 = med("v0", len(actions))
    step1, phys1, ratio1 = med("v1", len(actions_v1))
    steph, physh, ratioh = med("hopper", len(hopper_actions))
    load = os.getloadavg()
    print(f"CPU clock of this thread, median of {repeats} interleaved blocks; load average "
          f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(f"Hopper-v5 reference ({len(hopper_actions)} random actions, {hopper.frame_skip} "
          f"substeps): env.step {steph * 1e6:.0f} us, mj_step {physh * 1e6:.0f} us -> "
          f"{ratioh:.2f}x its raw physics")
    print(f"v0 workload: {len(actions)} steps of {cycles} scripted dig-and-dump cycles "
          f"({len(actions) * env.dt:.1f} s simulated), control {1 / env.dt:.0f} Hz, "
          f"{env.frame_skip} physics substeps of {env.model.opt.timestep * 1e3:.0f} ms")
    print(f"v0 env.step: {step0 * 1e6:.0f} us -> {1 / step0:.0f} steps/s, real-time factor "
          f"{env.dt / step0:.0f}x (aim >= 100x); mj_step x {env.frame_skip}: "
          f"{phys0 * 1e6:.0f} us -> env.step is {ratio0:.2f}x its raw physics (aim <= 1.3x; "
          f"Hopper-v5 {ratioh:.2f}x)")
    print(f"v1 ({len(actions_v1)} steps of {cycles} scripted cycles): env.step "
          f"{step1 * 1e6:.0f} us -> real-time factor {env_v1.dt / step1:.0f}x (aim >= 200x); "
          f"{ratio1:.2f}x its raw physics (Hopper-v5 {ratioh:.2f}x); {step1 / step0:.2f}x "
          f"v0's step cost")
    print(f"v0 {breakdown_text(parts['v0']).strip()}")
    print(f"v1 {breakdown_text(parts['v1']).strip()}")
    return actions


#: The ABB replay's reset options (three objects on the table).
ABB_OPTIONS = {"objects": ("ball", "cube", "can")}


def abb_actions(steps: int = 1500) -> np.ndarray:
    """The joint commands of a skilled operator's game-controller run (seed 0).

    As the raw env takes them, after a reset with :data:`ABB_OPTIONS`.
    """
    import gymnasium as gym

    from bsc_gym.human_models.camera_operator import make_camera_operator
    from bsc_gym.wrappers import GameControllerInterface

    wrapped = GameControllerInterface(gym.make("bsc/ABBTrophyInspection-v0"))
    op = make_camera_operator("skilled", dt=wrapped.unwrapped.dt)
    obs, info = wrapped.reset(seed=0, options=ABB_OPTIONS)
    op.reset(seed=0, plan=wrapped.unwrapped.plan())
    commands: list[np.ndarray] = []
    for _ in range(steps):
        obs, _, term, trunc, info = wrapped.step(op.act(obs, info))
        commands.append(np.asarray(info["command"], dtype=np.float64))
        if term or trunc:
            break
    return np.array(commands)


def abb(repeats: int) -> None:
    """The ABB inspection env: a skilled operator's joint commands, replayed."""
    from bsc_gym.envs.abb_inspection import make_inspection_env

    commands = abb_actions()
    env = make_inspection_env()
    original = env.reset
    env.reset = lambda **kw: original(seed=kw.get("seed"), options=ABB_OPTIONS)  # type: ignore
    timed_replay("ABB inspection (a skilled game-controller run, 3 objects)", env,
                 commands, arm_world, repeats)


def timed_replay(label: str, env: Any, actions: np.ndarray, module: Any, repeats: int) -> None:
    """Print ``env.step`` against its raw physics over ``actions``, next to Hopper-v5.

    Interleaved blocks: a replay of ``actions``, the :func:`breakdown` replays (the
    world alone, the :class:`FloorEnv`), then a block of Hopper-v5 timed the same way
    (:mod:`hopper_reference`), ``max(repeats, 3)`` rounds; medians.
    """
    from hopper_reference import Hopper

    hopper = Hopper()
    floor = FloorEnv(env, actions, module)
    ratios, per_step, physics_step, parts = [], [], [], []
    for _ in range(max(repeats, 3)):
        with PhysicsTimer(module) as physics:
            total = physics.step(replay(env, actions))
        ratios.append(total / physics.physics())
        per_step.append(total / len(actions))
        physics_step.append(physics.physics() / len(actions))
        parts.append(breakdown(env, actions, module, floor))
        hopper.block()
    mid = int(np.argsort(ratios)[(len(ratios) - 1) // 2])  # the round with the median ratio
    step_s = per_step[mid]
    print(f"{label}: {len(actions)} steps, control {1 / env.dt:.0f} Hz, {env.frame_skip} "
          f"substeps of {env.model.opt.timestep * 1e3:.0f} ms: env.step {step_s * 1e6:.0f} us "
          f"-> {1 / step_s:.0f} steps/s, real-time factor {env.dt / step_s:.0f}x; raw physics "
          f"{physics_step[mid] * 1e6:.0f} us -> env.step is {ratios[mid]:.2f}x its "
          f"raw physics (aim <= 1.3x; {hopper.text()})")
    print(breakdown_text(parts))


def breakdown_text(parts: list[tuple[float, float]]) -> str:
    """The medians of :func:`breakdown`'s ratios, as a line under an env's figure."""
    world = statistics.median(w for w, _ in parts)
    floor = statistics.median(f for _, f in parts)
    return (f"  breakdown: world.apply alone (the machine's models and sensors, no task) "
            f"{world:.2f}x its physics; floor (a minimal Gymnasium env over the same physics: "
            f"validate the action, write ctrl, mj_step, float32 qpos+qvel, empty info) "
            f"{floor:.2f}x its own physics; medians of {len(parts)}")


def ur5_surface_actions(steps: int = 2000) -> np.ndarray:
    """The joint commands of a skilled operator's ISNA run (seed 0), as the raw env takes them."""
    import gymnasium as gym

    from bsc_gym.human_models.surface_operator import make_surface_operator
    from bsc_gym.wrappers import HybridForceMotion

    wrapped = HybridForceMotion(gym.make("bsc/UR5SurfaceTracking-v0"))
    op = make_surface_operator("skilled", interface="isna", dt=wrapped.unwrapped.dt)
    commands: list[np.ndarray] = []
    obs, info = wrapped.reset(seed=0)
    op.reset(seed=0, plan=wrapped.unwrapped.plan())
    for _ in range(steps):
        obs, _, term, trunc, info = wrapped.step(op.act(obs, info))
        commands.append(np.asarray(info["command"], dtype=np.float64))
        if term or trunc:
            break
    return np.array(commands)


def ur5_handling_actions(steps: int = 1500) -> np.ndarray:
    """Small seeded random joint moves with the gripper open (material handling)."""
    rng = np.random.default_rng(0)
    moves = np.concatenate([0.05 * rng.standard_normal((steps, 6)), -np.ones((steps, 1))],
                           axis=1)
    return np.clip(moves, -1, 1)


def ur5(repeats: int) -> None:
    """The UR5 envs: a skilled ISNA run's joint commands; random-ish handling moves."""
    timed_replay("UR5 surface tracking (a skilled ISNA run)", make_surface_tracking_env(),
                 ur5_surface_actions(), arm_world, repeats)
    timed_replay("UR5 material handling (small random joint moves)", make_material_handling_env(),
                 ur5_handling_actions(), arm_world, repeats)


def quadrotor_actions() -> np.ndarray:
    """A skilled pilot's 2 laps (seed 0)."""
    env = make_acrobatics_env()
    pilot = make_operator("skilled", task="quadrotor", dt=env.dt)
    return run_operator(env, pilot, cycles=2, seed=0).u


def quadrotor(repeats: int) -> None:
    """The quadrotor's step cost against its raw physics (a skilled pilot's 2 laps)."""
    timed_replay("quadrotor (a skilled pilot's 2 laps)", make_acrobatics_env(),
                 quadrotor_actions(), quad_world, repeats)


if __name__ == "__main__":
    raise SystemExit(main())
