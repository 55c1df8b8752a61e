"""``bsc/UR5MaterialHandling-v0``: move a block into a cavity that only takes it turned."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from ...shared_control._checks import FloatArray, check_real
from ..core import Plan, State, TaskEnv
from .handling import BLOCK_HALF, HandlingConfig, UR5HandlingWorld, wrap_key
from .world_mujoco import SEED_Q

OBS_DIM = 27
OBS_BOUND = 3.0


@dataclass(frozen=True)
class HandlingTaskConfig:
    """When the block counts as placed (units in the names).

    Attributes:
        place_tol_m: horizontal distance of the block from cavity B's centre.
        seat_tol_m: height of its bottom above cavity B's floor.
        lift_m: the block counts as lifted this far above its seat.
    """

    place_tol_m: float = 0.005
    seat_tol_m: float = 0.003
    lift_m: float = 0.03

    def __post_init__(self) -> None:
        check_real("place_tol_m", self.place_tol_m, low=0.0, low_open=True)
        check_real("seat_tol_m", self.seat_tol_m, low=0.0, low_open=True)
        check_real("lift_m", self.lift_m, low=0.0, low_open=True)


class UR5MaterialHandlingEnv(TaskEnv):
    """A UR5 moves a block from one keyed cavity to another (dissertation §7.2.3.2).

    ## Description
    A 50 x 30 x 30 mm block sits in the cavity of platform A; platform B's cavity is
    turned by 90 deg, and with 2 mm of clearance it only takes the block within a few
    degrees of the right heading. The arm (the surface task's UR5) carries a gripper
    pad; a grip command welds the block to it when the pad rests on its top.

    ## Action Space
    ``Box(-1, 1, (7,), float32)``: six joint velocities as fractions of 180 deg/s and the
    grip (> 0.5 close, < -0.5 open). The joystick wrappers pass the grip through.

    ## Observation Space
    ``Box(-3, 3, (27,), float32)``: joint angles and velocities normalized, force / 20 N,
    the pad position and tool axis in {s}, gripping (0/1), the block's position and the
    sin/cos of its heading.

    ## Rewards
    ``+1 on the grasp, +1 on the lift, +10 when placed``, minus 0.001 per step.

    ## Starting State
    The pad 5 cm above the block (+-1 cm), pointing down, gripper open.

    ## Episode End
    Terminates when the block is placed: released, inside cavity B within 5 mm of its
    centre and seated within 3 mm of its floor (the walls enforce the heading).
    Truncated by the registry's ``max_episode_steps`` (7,500 steps = 60 s).

    ## Info
    ``q, qd, t, command, clipped, events`` (``grasp``, ``release``, ``lift``,
    ``placed`` = ``cycle_complete``), ``force_z`` and ``metrics`` (``placed``,
    ``completion_time_s``, ``grasps``, ``key_error_deg`` (heading error against cavity
    B's key, modulo the block's half-turn symmetry, at the end)).

    ## Arguments
    ``render_mode``, ``width``, ``height``, ``camera``, ``config``
    (:class:`HandlingConfig`), ``task`` (:class:`HandlingTaskConfig`).

    ## Version History
    - v0: first version.
    """

    reset_options = ("cycles",)

    def __init__(self, render_mode: str | None = None, width: int = 480, height: int = 360,
                 camera: str = "side", config: HandlingConfig | None = None,
                 task: HandlingTaskConfig | None = None) -> None:
        self.world = UR5HandlingWorld(config)
        self._init_rendering(render_mode, width, height, camera)
        self.task_config = task if task is not None else HandlingTaskConfig()
        self.action_space = gym.spaces.Box(-1.0, 1.0, (7,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(-OBS_BOUND, OBS_BOUND, (OBS_DIM,),
                                                dtype=np.float32)
        self._reset_task(0.0)

    def _reset_task(self, t0: float) -> None:
        self._t0 = t0
        self._gripping = False
        self._lifted = False
        self.placed = False
        self._grasps = 0
        self._completion: float | None = None
        self._key_error = 90.0
        self._clipped = 0

    def _on_reset(self, state: State, options: dict[str, Any]) -> None:
        cycles = options.get("cycles", 1)
        if cycles != 1:
            raise ValueError(f"options['cycles']: one block per episode; expected 1, "
                             f"got {cycles!r}")
        self._reset_task(state.t)

    def _seat(self) -> tuple[float, float, float]:
        """Distance from cavity B's centre, height above its floor, key error [deg]."""
        cfg = self.world.scene
        pos, yaw = self.world.block_pose()
        horizontal = math.hypot(pos[0] - cfg.platform_b[0], pos[1] - cfg.platform_b[1])
        height = pos[2] - BLOCK_HALF[2] - cfg.floor_z_m
        key = abs(math.degrees(wrap_key(yaw - cfg.cavity_b_yaw_rad)))
        return horizontal, height, key

    def _on_step(self, state: State, clipped: int) -> tuple[float, dict[str, float],
                                                             list[str], bool]:
        cfg = self.task_config
        events: list[str] = []
        terms = {"reward_grasp": 0.0, "reward_lift": 0.0, "reward_placed": 0.0,
                 "reward_time": -0.001}
        self._clipped += clipped
        gripping = bool(state.sensors["gripping"])
        if gripping and not self._gripping:
            events.append("grasp")
            self._grasps += 1
            terms["reward_grasp"] = 1.0 if self._grasps == 1 else 0.0
        if self._gripping and not gripping:
            events.append("release")
        self._gripping = gripping
        seat_a = self.world.scene.floor_z_m + BLOCK_HALF[2]
        if gripping and not self._lifted and state.sensors["block_pos"][2] > seat_a + cfg.lift_m:
            self._lifted = True
            events.append("lift")
            terms["reward_lift"] = 1.0
        horizontal, height, key = self._seat()
        self._key_error = key
        if not gripping and not self.placed and horizontal <= cfg.place_tol_m and \
                height <= cfg.seat_tol_m:
            self.placed = True
            self._completion = state.t - self._t0
            events += ["placed", "cycle_complete"]
            terms["reward_placed"] = 10.0
        return float(sum(terms.values())), terms, events, self.placed

    def _observe(self, state: State) -> np.ndarray:
        s = state.sensors
        w = self.world
        obs = np.concatenate([w.dofs.normalize(state.q), w.dofs.normalize_rate(state.qd),
                              s["force"] / 20.0, s["tip"], s["R"][:, 2],
                              [1.0 if s["gripping"] else 0.0], s["block_pos"],
                              [math.sin(s["block_yaw"]), math.cos(s["block_yaw"])]])
        return np.clip(obs, -OBS_BOUND, OBS_BOUND).astype(np.float32)

    def _metrics(self) -> dict[str, Any]:
        done = self._completion is not None
        return {"placed": int(self.placed), "completed_cycles": int(self.placed),
                "completion_time_s": self._completion,
                "cycle_times_s": [self._completion] if done else [],
                "grasps": self._grasps, "key_error_deg": self._key_error,
                "clipped_actions": self._clipped}

    def _info(self, state: State, events: list[str], terms: dict[str, float],
              clipped: int) -> dict[str, Any]:
        info = super()._info(state, events, terms, clipped)
        info["force_z"] = float(state.sensors["force"][2])
        return info

    def plan(self) -> Plan:
        """Above A, grasp, lift, above B turned, insert (pad poses; human models only)."""
        w = self.world
        cfg = w.scene
        top = cfg.floor_z_m + 2 * BLOCK_HALF[2]
        poses: list[tuple[str, FloatArray]] = []
        for name, (x, y), yaw, z in (
                ("above_a", cfg.platform_a, 0.0, top + 0.05),
                ("grasp", cfg.platform_a, 0.0, top),
                ("lift", cfg.platform_a, 0.0, top + 0.08),
                ("above_b", cfg.platform_b, cfg.cavity_b_yaw_rad, top + 0.08),
                ("insert", cfg.platform_b, cfg.cavity_b_yaw_rad, top + 0.001)):
            T = np.eye(4)
            c, s = math.cos(yaw), math.sin(yaw)
            T[:3, :3] = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])
            T[:3, 3] = [x, y, z]
            poses.append((name, T))
        qs, q = [], np.asarray(SEED_Q)
        for _, T in poses:
            q, _ = w.chain.ik(T, q)
            qs.append(q)
        q_arr = np.array(qs)
        return Plan(tuple(n for n, _ in poses), q_arr, w.dofs.normalize(q_arr),
                    np.array([T[:3, 3] for _, T in poses]))
