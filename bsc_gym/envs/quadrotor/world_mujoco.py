"""The simulated planar quadrotor: MuJoCo body with lagged rotor thrust + inner loop."""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from ...validation import FloatArray, check_real
from ..core import MUJOCO, RENDER, DofSet, DofSpec, SensorSpec, State, consecutive, touching
from ..rendering import RendersOffscreen
from .inner_loop import InnerLoop, InnerLoopConfig

ASSET = pathlib.Path(__file__).parent / "assets" / "quadrotor.xml"
JOINTS = ("x", "z", "pitch")
#: Limits that normalize ``q``: x [m], z [m], unwrapped pitch [rad] (a flip each way).
DOF_LIMITS = ((-1.5, 1.5), (0.0, 2.5), (-math.pi, 3 * math.pi))


@dataclass(frozen=True)
class QuadrotorConfig:
    """Parameters of the simulated quadrotor world.

    Attributes:
        control_hz: control rate (the inner loop runs at it); physics at the model's
            500 Hz in between.
        inner_loop: the flight controller's gains and limits.
        start: start position ``(x, z)`` [m] (hovering at the first waypoint).
        start_noise_m: uniform noise on the start position, from the reset seed.
    """

    control_hz: float = 100.0
    inner_loop: InnerLoopConfig = field(default_factory=InnerLoopConfig)
    start: tuple[float, float] = (0.0, 0.6)
    start_noise_m: float = 0.01

    def __post_init__(self) -> None:
        check_real("control_hz", self.control_hz, low=10.0, high=500.0)
        check_real("start_noise_m", self.start_noise_m, low=0.0, high=0.2)


class QuadrotorWorld(RendersOffscreen):
    """Planar quadrotor on MuJoCo with its velocity inner loop (the World contract).

    ``model``, ``data``, ``frame_skip`` and ``dt`` (the control period [s]) as a MuJoCo
    world has them (:data:`~bsc_gym.envs.core.MUJOCO`).

    Attributes:
        dofs: limits and rates of ``(x, z, pitch)``.
        sensors: ``ground_contact`` and the rotors' ``thrust_n``.
        capabilities: rendering and MuJoCo.
    """

    config_class = QuadrotorConfig

    sensors = {"ground_contact": SensorSpec((), "1", "the hull touches the ground"),
               "thrust_n": SensorSpec((2,), "N", "rotor thrusts (after the motor lag)")}
    capabilities = frozenset({RENDER, MUJOCO})
    default_camera = "side"

    def __init__(self, config: QuadrotorConfig | None = None) -> None:
        self.config = cfg = config if config is not None else QuadrotorConfig()
        self.model = model = mujoco.MjModel.from_xml_path(str(ASSET))
        self.data = mujoco.MjData(model)
        self.frame_skip = max(1, int(round(1.0 / (cfg.control_hz * model.opt.timestep))))
        self.dt = self.frame_skip * model.opt.timestep
        body = model.body("quad")
        self.mass = float(body.mass[0])
        self.inertia = float(body.inertia[1])
        self.arm = float(abs(model.site("rotor_r").pos[0]))
        self.max_thrust = float(model.actuator("thrust_r").ctrlrange[1])
        il = cfg.inner_loop
        rates = (il.max_speed_x_m_s, il.max_speed_z_m_s, il.max_rate_rad_s)
        self.dofs = DofSet([DofSpec(n, lo, hi, r, "rad" if n == "pitch" else "m")
                            for n, (lo, hi), r in zip(JOINTS, DOF_LIMITS, rates, strict=True)])
        self.inner = InnerLoop(il, self.mass, self.inertia, self.arm, self.max_thrust, self.dt)
        self._qadr = [int(model.jnt_qposadr[model.joint(j).id]) for j in JOINTS]
        self._vadr = [int(model.jnt_dofadr[model.joint(j).id]) for j in JOINTS]
        # the joints' addresses as slices when contiguous (a slice copy is the cheap read)
        self._qsel = consecutive(self._qadr)
        self._vsel = consecutive(self._vadr)
        self._hull = model.geom("hull").id
        self._ground = model.geom("ground").id

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> State:
        """Hover at the start position (seeded noise), rotors at hover thrust."""
        cfg = self.config
        rng = np.random.default_rng(seed)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        start = np.asarray(cfg.start) + rng.uniform(-1, 1, 2) * cfg.start_noise_m
        d.qpos[self._qadr[0]], d.qpos[self._qadr[1]] = start
        hover = 0.5 * self.mass * 9.81
        d.act[:] = hover
        d.ctrl[:] = hover
        self.inner.reset(0.0)
        mujoco.mj_forward(m, d)
        return self._state(np.zeros(3))

    def apply(self, command: FloatArray) -> State:
        """Fly ``command`` = ``(v_x, v_z, omega_y)`` in [-1, 1] for one control period."""
        d = self.data
        qvel = d.qvel.tolist()
        va = self._vadr
        command = np.asarray(command, dtype=np.float64)
        cx, cz, cw = command.tolist()
        left, right = self.inner.thrust_pair(cx, cz, cw, qvel[va[0]], qvel[va[1]],
                                             d.qpos.item(self._qadr[2]), qvel[va[2]])
        ctrl = d.ctrl
        ctrl[0] = left
        ctrl[1] = right
        mujoco.mj_step(self.model, d, nstep=self.frame_skip)
        return self._state(command)

    def _state(self, command: FloatArray) -> State:
        d = self.data
        return State(d.time, d.qpos[self._qsel].copy(), d.qvel[self._vsel].copy(), command,
                     {"ground_contact": touching(d, self._hull, self._ground),
                      "thrust_n": d.act.copy()})

    def render(self, width: int, height: int, camera: str = "side",
               depth: bool = False) -> np.ndarray:
        """RGB (or depth) frame of the scene."""
        renderer, _ = self.offscreen(width, height)
        return renderer.render(self.data, camera, depth=depth)

