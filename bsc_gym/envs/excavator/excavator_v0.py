"""``bsc/ExcavatorTrenchLoad-v0``: dig sand from a trench and load a truck."""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

from ...shared_control._checks import check_int
from ..core import State, check_action
from .kinematics import ArmGeometry
from .soil import SoilConfig
from .task import OBS_HIGH, OBS_LOW, Plan, TaskConfig, TrenchLoadTask
from .world_mujoco import ExcavatorConfig, ExcavatorWorld


class ExcavatorTrenchLoadEnv(gym.Env):
    """1/12-scale hydraulic excavator trenching and loading a truck (dissertation ch. 6).

    ## Description
    A 4-DOF excavator (swing, boom, stick, bucket) on MuJoCo digs dry sand from a trench
    container in front of it and dumps it into a truck container 90° to its left.
    Hydraulic axes: joystick -> valve (dead band, saturation) -> cylinder velocity with a
    0.15 s lag and a torque limit (digging too deep stalls a joint); the arm holds its
    pose at zero command. The soil is a heightmap cut by the bucket's edge, resisting
    with the Fundamental Earthmoving Equation, retained in the bucket up to its heaped
    capacity, spilled when the bucket opens past its retention angle (into the truck,
    back into the trench, or lost) and relaxed to its angle of repose, so the trench
    deepens cycle by cycle. Productivity is cycle time and delivered mass.

    ## Operator device
    Two joysticks in the ISO excavator pattern (ISO 10968), one action axis each, in
    [-1, 1] (out-of-range values are clipped and counted):

    | index | stick and direction             | joint  | + means                   |
    |-------|---------------------------------|--------|---------------------------|
    | 0     | left stick, left/right          | swing  | swing left, toward truck  |
    | 1     | right stick, back/forward       | boom   | boom up                   |
    | 2     | left stick, forward/back        | stick  | stick out (away)          |
    | 3     | right stick, right/left         | bucket | bucket open (dump)        |

    ## Action Space
    ``Box(-1, 1, (4,), float32)``: the four joystick axes above.

    ## Observation Space
    ``Box((19,), float32)``, what an operator perceives:

    | index | meaning                                                       | range      |
    |-------|---------------------------------------------------------------|------------|
    | 0-3   | joint positions, normalized to [-1, 1] over the joint limits  | [-1.1, 1.1] |
    | 4-7   | joint velocities / largest commanded rate                     | [-3, 3]    |
    | 8     | bucket fill estimate (content / heaped capacity)              | [0, 1.5]   |
    | 9-16  | trench depth below ground along x (8 bins over the container, | [-0.5, 1.5] |
    |       | the bucket-wide strip on its centre line) / container depth   |            |
    | 17    | hazard in the swing path (1) or not (0)                       | {0, 1}     |
    | 18    | its swing angle, normalized like joint 0 (0 when absent)      | [-1.1, 1.1] |

    ## Rewards
    ``10 * kg delivered to the truck + 1 * change of bucket content (kg; potential-based
    shaping) - 10 * kg lost outside both containers - 0.2 * stalled-axis seconds``; each
    term is in ``info`` as ``reward_delivery``, ``reward_fill``, ``reward_loss``,
    ``reward_stall``.

    ## Starting State
    The ready pose above the trench with uniform noise of +-0.02 rad per joint from the
    reset seed; a flat, full trench (or ``options["soil"]``); an empty bucket and truck.

    ## Episode End
    Terminates after ``options["cycles"]`` completed cycles when given; truncated by the
    registry's ``max_episode_steps`` (12,000 steps = 600 s). A cycle ends when a dump into
    the truck (>= 20 g) finishes; its time runs from the previous cycle's end.

    ## Info
    ``q`` (normalized joints, the subgoal space), ``qd`` (normalized rates), ``t`` [s],
    ``command`` (the clipped action applied), ``clipped`` (components clipped this step),
    ``events`` (``dig``, ``dump``, ``cycle_complete``, ``spill``, ``stall``, ``hazard``,
    ``hazard_contact``), ``metrics`` (``truck_load_kg``, ``completed_cycles``,
    ``cycle_times_s``, ``mass_per_cycle_kg``, ``lost_kg``, ``redeposited_kg``,
    ``bucket_kg``, ``clipped_actions``, ``stall_time_s``, ``mass_error_kg``,
    ``hazard_contacts``, ``hazard_contact_s``), the ``reward_*`` terms.

    ## Hazard
    With ``task=TaskConfig(hazard=True)`` an obstacle enters the swing path between
    trench and truck once per episode (time and angle from the reset seed) for 10 s; the
    cutting edge entering its angular band counts a contact. The "unexpected action" an
    operator takes to avoid it is what conflict-aware blending must yield to.

    ## Shared control
    The subgoal space is ``info["q"]``; :meth:`plan` gives the ground-truth subgoals
    (ready, penetrate, drag end, curl and lift, swing to truck, dump, swing back) for
    *human models only* — assistance must learn them from demonstrations.

    ## Arguments
    ``render_mode`` (``"rgb_array"`` or ``"human"``), ``width``/``height`` [px] of frames,
    ``camera`` (MJCF camera name), ``config`` (:class:`ExcavatorConfig`), ``soil``
    (:class:`SoilConfig`, overrides ``config.soil``), ``task`` (:class:`TaskConfig`).

    ## Version History
    - v0: first version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 20}

    def __init__(
        self,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
        camera: str = "overview",
        config: ExcavatorConfig | None = None,
        soil: SoilConfig | None = None,
        task: TaskConfig | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected one of "
                             f"{self.metadata['render_modes']} or None, got {render_mode!r}")
        cfg = config if config is not None else ExcavatorConfig()
        if soil is not None:
            cfg = replace(cfg, soil=soil)
        self.world = ExcavatorWorld(cfg)
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.world.dt))}
        self.render_mode = render_mode
        self.width = check_int("width", width, low=16)
        self.height = check_int("height", height, low=16)
        self.camera = camera
        grid = self.world.grid
        self.task = TrenchLoadTask(self.world.dofs, ArmGeometry.from_model(self.world.model),
                                   container_depth_m=-grid.floor_z_m, config=task,
                                   truck_box=self.world.truck_box)
        self.action_space: gym.spaces.Box = gym.spaces.Box(-1.0, 1.0, (4,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(OBS_LOW.astype(np.float32),
                                                OBS_HIGH.astype(np.float32), dtype=np.float32)
        self._viewer: Any = None
        self._state: State | None = None

    # ------------------------------------------------------------ MujocoEnv-like API
    @property
    def model(self) -> Any:
        """The ``mujoco.MjModel``."""
        return self.world.model

    @property
    def data(self) -> Any:
        """The ``mujoco.MjData``."""
        return self.world.data

    @property
    def frame_skip(self) -> int:
        """Physics steps per control step."""
        return self.world.frame_skip

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return self.world.dt

    # ------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset; ``options``: ``cycles`` (end after k cycles), ``soil`` (saved state)."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"cycles", "soil"})
        if unknown:
            raise ValueError(f"options: unknown key(s) {unknown}; expected 'cycles', 'soil'")
        cycles = options.get("cycles")
        if cycles is not None:
            check_int("options['cycles']", cycles, low=1)
        world_seed = int(self.np_random.integers(2**31))
        state = self.world.reset(seed=world_seed, options={"soil": options.get("soil")})
        self.task.reset_episode(cycles, self.np_random)
        self._state = state
        return self._observe(state), self._info(state, [], {}, 0)

    def step(self, action: Any):
        """Apply the joystick action for one control period (``dt`` = 0.05 s)."""
        if self._state is None:
            raise RuntimeError("ExcavatorTrenchLoadEnv: call reset() before step()")
        command, clipped = check_action(action, self.action_space)
        state = self.world.apply(command)
        self._state = state
        reward, terms, events = self.task.update(state, self.dt)
        self.task.metrics.clipped_actions += clipped
        info = self._info(state, events, terms, clipped)
        if self.render_mode == "human":
            self.render()
        return self._observe(state), reward, bool(self.task.done), False, info

    def _observe(self, state: State) -> np.ndarray:
        assert self.world.soil is not None
        return self.task.observation(state, self.world.soil)

    def _info(self, state: State, events: list[str], terms: dict[str, float],
              clipped: int) -> dict[str, Any]:
        info = {
            "q": self.world.dofs.normalize(state.q),
            "qd": self.world.dofs.normalize_rate(state.qd),
            "t": state.t,
            "command": state.command,
            "clipped": clipped,
            "events": events,
            "metrics": self.task.metrics.as_dict(),
        }
        info.update(terms)
        return info

    def plan(self, cut_depth_m: float | None = None) -> Plan:
        """Ground-truth subgoals for the current soil: for human models only.

        ``cut_depth_m`` is how deep below the surface the operator means to cut
        (default ``TaskConfig.cut_depth_m``).
        """
        if self.world.soil is None:
            raise RuntimeError("ExcavatorTrenchLoadEnv: call reset() before plan()")
        return self.task.plan(self.world.soil, cut_depth_m)

    def soil_state(self) -> dict[str, Any]:
        """Saved soil, for ``reset(options={"soil": ...})`` (resume a session)."""
        return self.world.soil_state()

    def render(self) -> np.ndarray | None:
        """``rgb_array``: a ``(height, width, 3)`` frame; ``human``: a viewer window."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; set render_mode.")
            return None
        if self._state is None:
            raise RuntimeError("ExcavatorTrenchLoadEnv: call reset() before render()")
        if self.render_mode == "rgb_array":
            return self.world.render(self.width, self.height, self.camera)
        if not os.environ.get("DISPLAY") and os.name != "nt":
            raise RuntimeError("render_mode='human' needs a display; use 'rgb_array'")
        import mujoco.viewer

        if self._viewer is None:
            self._viewer = mujoco.viewer.launch_passive(self.model, self.data)
        self._viewer.sync()
        return None

    def close(self) -> None:
        """Close the viewer and the renderer."""
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        self.world.close()

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_viewer"] = None
        return state
