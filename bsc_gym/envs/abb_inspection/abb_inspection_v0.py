"""``bsc/ABBTrophyInspection-v0``: inspect an object through the gripper camera, grasp it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from ...shared_control._checks import FloatArray, check_real
from ..core import Plan, State, TaskEnv
from .detection import as_slots
from .world_mujoco import IMAGE_WH, OBJECTS, REST_Z, TABLE_TOP, ABBConfig, ABBWorld, check_objects

NAMES = tuple(o.name for o in OBJECTS)
STATE_DIM = 12 + 1 + 4 * len(NAMES)


@dataclass(frozen=True)
class InspectionConfig:
    """The inspection task (units in the names).

    Attributes:
        centred_tol: the target counts as centred within this image radius.
        path_m: the marked inspection path from the start camera position: this far along
            the start X_b (right), then along the start Y_b (up).
        reach_m: the path's end counts as reached within this distance.
        lift_m: a grasped object counts as lifted this far above its rest height.
    """

    centred_tol: float = 0.1
    path_m: tuple[float, float] = (0.15, 0.12)
    reach_m: float = 0.03
    lift_m: float = 0.03

    def __post_init__(self) -> None:
        check_real("centred_tol", self.centred_tol, low=0.0, low_open=True, high=1.0)
        check_real("reach_m", self.reach_m, low=0.0, low_open=True)
        check_real("lift_m", self.lift_m, low=0.0, low_open=True)


@dataclass(frozen=True)
class InspectionPlan(Plan):
    """What the operator knows (human models only): the target and the marked path."""

    target: str = "ball"
    path: FloatArray = field(default_factory=lambda: np.zeros((3, 3)))


class ABBTrophyInspectionEnv(TaskEnv):
    """An IRB 4600 with a camera gripper inspects an object and grasps it (§7.3).

    ## Description
    The operator sees only the gripper camera. One to four objects (a tennis ball, a
    trophy, a red cube, a blue can) stand on a table at seeded positions; one is the
    target (``reset(options={"target": ...})``, default the ball). The task: centre the
    target in the image, follow the marked inspection path (15 cm to the camera's right,
    then 12 cm up, from where it started) keeping the target centred, then approach and
    grasp the target and lift it.

    ## Action Space
    ``Box(-1, 1, (7,), float32)``: six joint velocities as fractions of the IRB 4600's
    speed limits and the gripper (> 0.5 close, < -0.5 open). The game controller and the
    vision shared control are wrappers (:class:`~bsc_gym.wrappers.GameControllerInterface`,
    :class:`~bsc_gym.wrappers.VisionSharedControl`).

    ## Observation Space
    ``obs_mode="state"``: ``Box(-3, 3, (29,), float32)``: joint angles and velocities
    normalized, the finger opening (0-1), then ``[visible, x_o, y_o, size]`` for the
    ball, trophy, cube and can from the camera detector. ``obs_mode="image"``: a
    ``Dict`` with that ``state`` and the centre camera's ``image`` (120 x 160 x 3 uint8).

    ## Rewards
    ``+1`` when first centred, ``+1`` at the path's end, ``+10`` for lifting the target
    (``-5`` for lifting another object), ``-0.001`` per step.

    ## Episode End
    Terminates when an object is grasped and lifted 3 cm; truncated by the registry's
    ``max_episode_steps`` (3,000 steps = 60 s).

    ## Info
    ``q, qd, t, command, clipped``, ``detections`` (``{name: (x_o, y_o, size)}``),
    ``camera_pos`` / ``camera_R`` (the camera frame from the joints),
    ``events`` (``centred``, ``inspected``, ``grasped``, ``dropped``,
    ``cycle_complete``) and ``metrics`` (``centring_error_rms`` from the first centring
    (1.0 while the target is out of view), ``path_error_m`` while inspecting,
    ``time_to_grasp_s``, ``grasp_success``, ``correct_target``; ``None`` while
    undefined).

    ## Arguments
    ``render_mode``, ``width``, ``height``, ``camera`` (``"side"``, ``"center"``,
    ``"side_view"``), ``obs_mode``, ``config`` (:class:`ABBConfig`), ``task``
    (:class:`InspectionConfig`).

    ## Version History
    - v0: first version.
    """

    reset_options = ("objects", "target", "cycles")

    def __init__(self, render_mode: str | None = None, width: int = 480, height: int = 360,
                 camera: str = "side", obs_mode: str = "state",
                 config: ABBConfig | None = None, task: InspectionConfig | None = None) -> None:
        if obs_mode not in ("state", "image"):
            raise ValueError(f"obs_mode: expected 'state' or 'image', got {obs_mode!r}")
        self.world = ABBWorld(config)
        self._init_rendering(render_mode, width, height, camera)
        self.task_config = task if task is not None else InspectionConfig()
        self.obs_mode = obs_mode
        self.action_space = gym.spaces.Box(-1.0, 1.0, (7,), dtype=np.float32)
        state = gym.spaces.Box(-3.0, 3.0, (STATE_DIM,), dtype=np.float32)
        if obs_mode == "image":
            w, h = IMAGE_WH
            self.observation_space: gym.spaces.Space = gym.spaces.Dict(
                {"state": state, "image": gym.spaces.Box(0, 255, (h, w, 3), dtype=np.uint8)})
        else:
            self.observation_space = state
        self.target = "ball"
        self._objects: tuple[str, ...] = ("ball",)
        self._reset_task(0.0, np.zeros(3), np.eye(3))

    def _world_options(self, options: dict[str, Any]) -> dict[str, Any]:
        objects = check_objects(options.get("objects", ("ball",)))
        target = options.get("target", objects[0])
        if target not in objects:
            raise ValueError(f"target: expected one of the objects {objects}, got {target!r}")
        self._objects, self.target = objects, str(target)
        return {"objects": objects}

    def _reset_task(self, t0: float, cam: FloatArray, R: FloatArray) -> None:
        cfg = self.task_config
        p1 = cam + cfg.path_m[0] * R[:, 0]
        self.path = np.array([cam, p1, p1 + cfg.path_m[1] * R[:, 1]])
        self._t0 = t0
        self.phase = "centre"  # centre -> inspect -> grasp
        self._sq, self._n = 0.0, 0
        self._path_sum, self._path_n = 0.0, 0
        self._grasped: str | None = None
        self._lifted: str | None = None
        self._time_to_grasp: float | None = None
        self._clipped = 0

    def _on_reset(self, state: State, options: dict[str, Any]) -> None:
        if options.get("cycles", 1) != 1:
            raise ValueError(f"options['cycles']: one grasp per episode; expected 1, got "
                             f"{options.get('cycles')!r}")
        self._reset_task(state.t, state.sensors["tip"], state.sensors["R"])

    def _path_distance(self, p: FloatArray) -> float:
        best = math.inf
        for a, b in zip(self.path[:-1], self.path[1:], strict=True):
            ab = b - a
            t = min(max(float((p - a) @ ab) / float(ab @ ab), 0.0), 1.0)
            best = min(best, float(np.linalg.norm(p - (a + t * ab))))
        return best

    def _on_step(self, state: State, clipped: int) -> tuple[float, dict[str, float],
                                                             list[str], bool]:
        cfg = self.task_config
        self._clipped += clipped
        s = state.sensors
        events: list[str] = []
        terms = {"reward_centred": 0.0, "reward_inspected": 0.0, "reward_lift": 0.0,
                 "reward_time": -0.001}
        det = s["detections"].get(self.target)
        err = math.hypot(det[0], det[1]) if det is not None else 1.0
        if self.phase == "centre" and err <= cfg.centred_tol:
            self.phase = "inspect"
            events.append("centred")
            terms["reward_centred"] = 1.0
        if self.phase != "centre" and self._grasped is None:
            self._sq += err * err
            self._n += 1
        if self.phase == "inspect":
            self._path_sum += self._path_distance(s["tip"])
            self._path_n += 1
            if np.linalg.norm(s["tip"] - self.path[-1]) <= cfg.reach_m:
                self.phase = "grasp"
                events.append("inspected")
                terms["reward_inspected"] = 1.0
        held = [n for n, (left, right) in s["finger_contacts"].items() if left and right]
        if self._grasped is None and held and s["opening"] < 0.95:
            self._grasped = held[0]
            self._time_to_grasp = state.t - self._t0
            events.append("grasped")
        elif self._grasped is not None and self._grasped not in held:
            events.append("dropped")
            self._grasped = None
        done = False
        if self._grasped is not None:
            z = float(s["object_pos"][self._grasped][2])
            rest = TABLE_TOP + REST_Z[self._grasped] + (0.15 if self._grasped == "trophy"
                                                        else 0.0)
            if z > rest + cfg.lift_m:
                self._lifted = self._grasped
                done = True
                events.append("cycle_complete")
                terms["reward_lift"] = 10.0 if self._lifted == self.target else -5.0
        return float(sum(terms.values())), terms, events, done

    def _state_vector(self, state: State) -> np.ndarray:
        w = self.world
        slots = as_slots(state.sensors["detections"], NAMES)
        obs = np.concatenate([w.dofs.normalize(state.q), w.dofs.normalize_rate(state.qd),
                              [state.sensors["opening"]], slots.ravel()])
        return np.clip(obs, -3.0, 3.0).astype(np.float32)

    def _observe(self, state: State) -> Any:
        vec = self._state_vector(state)
        if self.obs_mode == "image":
            return {"state": vec, "image": self.world.camera_image()}
        return vec

    def _metrics(self) -> dict[str, Any]:
        success = self._lifted is not None and self._lifted == self.target
        return {"centring_error_rms": math.sqrt(self._sq / self._n) if self._n else None,
                "path_error_m": self._path_sum / self._path_n if self._path_n else None,
                "time_to_grasp_s": self._time_to_grasp,
                "grasp_success": int(success),
                "correct_target": None if self._lifted is None else int(success),
                "phase": self.phase,
                "completed_cycles": int(success),
                "cycle_times_s": [self._time_to_grasp] if success and self._time_to_grasp
                else [],
                "clipped_actions": self._clipped}

    def _info(self, state: State, events: list[str], terms: dict[str, float],
              clipped: int) -> dict[str, Any]:
        info = super()._info(state, events, terms, clipped)
        info["detections"] = dict(state.sensors["detections"])
        info["camera_pos"] = state.sensors["tip"].copy()  # the robot's own FK of q
        info["camera_R"] = state.sensors["R"].copy()
        return info

    def plan(self) -> InspectionPlan:
        """The target and the marked path (human models only)."""
        pos = self.world.object_pos()[self.target]
        q = self.world.dofs.normalize(self._state.q) if self._state is not None else \
            np.zeros(6)
        return InspectionPlan(("centre", "path_corner", "path_end", "grasp"),
                              np.zeros((4, 6)), np.tile(q, (4, 1)),
                              np.vstack([self.path, pos]), target=self.target,
                              path=self.path.copy())
