"""The v1 simulated excavator: v0's MuJoCo arm driven by a hydraulic circuit, v1 soil.

:class:`ExcavatorWorldV1` subclasses :class:`~.world_mujoco.ExcavatorWorld` (whose v0
behaviour is untouched) and replaces its ``apply``: the joint rates and torque limits
come from the load-sensing circuit of :mod:`.circuit` (a shared, power-limited pump;
orifice flow per section; cylinders on their linkages; relief pressures), and the soil
is the two-layer model of :mod:`.soil_v1` (swell, avalanches within the step, pours
over the bucket mouth, cut depth from the undisturbed surface, penetration, surcharge
and side friction, bulldozing). It declares v0's sensors plus the circuit's
(``pressure_pa``, ``pump_pressure_pa``, ``pump_flow_m3_s``) and the soil's
(``pushed_kg``, ``loose_depth_m``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from ... import numerics as nx
from ...validation import FloatArray
from ..core import SensorSpec, State
from .circuit import Circuit, CircuitConfig
from .hydraulics import AxisConfig  # noqa: F401  (the inherited `axes` field's annotation)
from .soil import retained_volume_m3
from .soil_v1 import SoilConfigV1, SoilGridV1, SoilResistance
from .world_mujoco import MIN_CUT_STEP_M, PROFILE_BINS, SENSORS, ExcavatorConfig, ExcavatorWorld

#: v0's sensors, v1's meaning of ``cut_depth_m``, and what the circuit and soil add.
SENSORS_V1: dict[str, SensorSpec] = {
    **SENSORS,
    "cut_depth_m": SensorSpec((), "m", "depth of the edge below the undisturbed soil surface"),
    "pressure_pa": SensorSpec((4,), "Pa", "loaded-chamber pressure per function (swing "
                                          "motor, boom, stick, bucket cylinders)"),
    "pump_pressure_pa": SensorSpec((), "Pa", "pump outlet pressure"),
    "pump_flow_m3_s": SensorSpec((), "m³/s", "pump flow into the functions"),
    "pushed_kg": SensorSpec((), "kg", "soil a full bucket pushed ahead of it this period"),
    "loose_depth_m": SensorSpec((), "m", "loose soil over the edge (surcharge, not depth)"),
}
#: Bucket-frame centre of the mouth (the hull's open face) and its length [m] (MJCF).
MOUTH_CENTER_M = (0.061, 0.0, 0.0)
MOUTH_LENGTH_M = 0.122


@dataclass(frozen=True)
class ExcavatorConfigV1(ExcavatorConfig):
    """v0's world parameters plus the hydraulic circuit, with the v1 soil.

    Attributes:
        circuit: the hydraulic circuit (full-size figures, scaled on construction).
        soil: v1 soil and bucket parameters.

    The axes' ``max_rate_rad_s`` still normalize ``qd`` in observations; their
    ``deadband`` and ``tau_s`` are the spools', ``kp``/``kv`` the servo that realises the
    circuit's joint rates; their ``torque_nm`` is unused (relief pressures set the
    limits).
    """

    circuit: CircuitConfig = field(default_factory=CircuitConfig)
    soil: SoilConfigV1 = field(default_factory=SoilConfigV1)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.soil, SoilConfigV1):
            raise ValueError(f"soil: expected a SoilConfigV1, got {type(self.soil).__name__}")


class ExcavatorWorldV1(ExcavatorWorld):
    """MuJoCo excavator with a load-sensing hydraulic circuit and two-layer soil (v1).

    Attributes (beyond :class:`~.world_mujoco.ExcavatorWorld`'s):
        circuit: the :class:`~.circuit.Circuit` (state: spools, load torques).
        resistance: the :class:`~.soil_v1.SoilResistance`.
        soil: a :class:`~.soil_v1.SoilGridV1` (after ``reset``).
    """

    sensors = SENSORS_V1

    def __init__(self, config: ExcavatorConfigV1 | None = None) -> None:
        cfg = config if config is not None else ExcavatorConfigV1()
        if not isinstance(cfg, ExcavatorConfigV1):
            raise ValueError(f"config: expected an ExcavatorConfigV1, got {type(cfg).__name__}")
        super().__init__(cfg)
        self.config: ExcavatorConfigV1 = cfg
        m = self.model
        ranges = np.stack([self.dofs.low, self.dofs.high], axis=1)
        axes = cfg.axes
        self.circuit = Circuit(cfg.circuit, ranges, np.array([a.deadband for a in axes]),
                               np.array([a.tau_s for a in axes]), self.dt)
        c = self.circuit
        # the servo must be able to follow every rate the circuit can ask for
        span = 1.5 * np.maximum(c.max_rate, self.hydraulics.max_rate)
        m.actuator_ctrlrange[self._servo] = np.stack([-span, span], axis=1)
        self._kv = self.hydraulics.kv.copy()
        self._kp = self.hydraulics.kp.copy()
        self._rated = self.dofs.max_rate.copy()
        self.resistance = SoilResistance(cfg.soil)
        self._loose_density = cfg.soil.loose_density_kg_m3
        self._swell = cfg.soil.swell_factor
        self._mouth = np.array(MOUTH_CENTER_M)
        self._zero2 = np.zeros(2)
        self.soil: SoilGridV1 | None = None

    # ------------------------------------------------------------------ state
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> State:
        """v0's reset (pose, soil heights), then the v1 soil layers and a fresh circuit.

        ``options["soil"]`` restores :meth:`soil_state` (a v0 state, heights only, is
        taken as all undisturbed).
        """
        saved = (options or {}).get("soil")
        firm = None
        if saved is not None:
            self.check_soil_state(saved)
            if saved.get("firm_m") is not None:
                firm = np.asarray(saved["firm_m"], dtype=np.float64)
        super().reset(seed=seed, options=options)
        base = self.soil
        assert base is not None
        self.soil = SoilGridV1(self.grid, self.config.soil, base.h, firm)
        self.total_m3 = self.soil.volume_m3()
        self._pushed_m3 = 0.0
        # start with the torques that hold the arm (gravity), so the first step's load
        # pressures are the ones the machine stands with
        mujoco.mj_forward(self.model, self.data)
        self.circuit.reset(self.data.qfrc_bias[self._vadr].copy())
        return self._state(np.zeros(4), {})

    def soil_state(self) -> dict[str, Any]:
        """Copies of both soil layers, restorable with ``reset(options={"soil": ...})``."""
        assert self.soil is not None
        return {**self.soil.state(), "grid_shape": self.config.grid_shape}

    def check_soil_state(self, soil: Any) -> np.ndarray:
        """The heights of a saved soil state, checked (and its ``firm_m`` if present).

        Raises:
            ValueError: naming ``options['soil']`` and what was expected.
        """
        heights = super().check_soil_state(soil)
        firm = soil.get("firm_m")
        if firm is not None:
            try:
                f = np.asarray(firm, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise ValueError("options['soil']['firm_m']: expected a numeric array, got "
                                 f"{type(firm).__name__}") from exc
            if f.shape != heights.shape or not np.isfinite(f).all() or \
                    f.min() < self.grid.floor_z_m - 1e-12 or np.any(f > heights + 1e-12):
                raise ValueError(f"options['soil']['firm_m']: expected finite heights of shape "
                                 f"{heights.shape} between the container floor and "
                                 "'heights_m'")
        return heights

    # ------------------------------------------------------------------ step
    def _mouth_footprint(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Mouth centre, and its length and width vectors projected on the ground."""
        d = self.data
        rot = d.xmat[self._bucket].reshape(3, 3)
        center = d.xpos[self._bucket] + nx.matmul(rot, self._mouth)
        length = rot[:2, 0] * MOUTH_LENGTH_M
        width = rot[:2, 1] * self.config.soil.bucket_width_m
        return center, length, width

    def apply(self, command: FloatArray) -> State:
        """Apply joystick ``command`` (4 axes in [-1, 1]) for one control period."""
        m, d, c = self.model, self.data, self.circuit
        soil = self.soil
        assert soil is not None, "reset() first"
        cfg = self.config
        scfg = cfg.soil
        density = scfg.density_kg_m3
        u = np.minimum(np.maximum(np.asarray(command, dtype=np.float64), -1.0), 1.0)
        q = d.qpos[self._qadr]
        if not c.compiled and soil.kernels.compiled:
            c.compile()  # numba is compiling the soil's kernels anyway
        rates = c.step(u, q)  # (may compile after its interpreted steps)
        k = c.kernels
        k.servo_inputs(rates, self._kv, c.tau_lo, c.tau_hi, d.ctrl, self._servo0, self._ff0,
                       m.actuator_forcerange)

        center0, lateral0, tip_dir0, _ = self._edge
        rake = self._rake(tip_dir0, self._edge_velocity)
        travel = self._travel
        horizontal = math.hypot(travel[0], travel[1])
        forward = travel[:2] / horizontal if horizontal > 0.3 else self._zero2
        if soil.above_soil(float(center0[2])):  # no cell above the edge: nothing to probe
            depth = total = ahead = 0.0  # (the loose soil ahead counts only when buried)
        else:
            depth, total, ahead = soil.probe(center0, lateral0, forward)
        loose = max(total - depth, 0.0)
        force = 0.0
        if total > 0.0:
            target = self.resistance.force(depth, loose, ahead, self.bucket_m3 * self._swell, rake,
                                           float(travel[2]))
            force = self._soil_force + self._force_alpha * (target - self._soil_force)
        self._soil_force = force
        self._set_soil_force(force, travel)
        self._set_payload()

        q_prev = q.copy()
        mujoco.mj_step(m, d, nstep=self.frame_skip)
        k.after_step(d.act, d.qpos[self._qadr], q_prev, self.dt,
                     d.actuator_force[self._servo], d.actuator_force[self._ff], c.tau_lo,
                     c.tau_hi, self._kp, c.torque, c.pressure_alpha, c.spool, self._rated,
                     c.p_load, c.relief, self._stalled)

        self._edge = edge = self._edge_pose()
        center1, lateral1 = edge[0], edge[1]
        self._edge_velocity = self._smoothed_velocity(center1 - center0)
        swell = self._swell
        room = max(scfg.bucket_capacity_m3 - self.bucket_m3 * swell, 0.0) / swell
        move = center1 - center0
        feeding = float(nx.dot(move, edge[3])) > 0.0 or float(nx.dot(move, edge[2])) > 0.0
        cut = pushed = 0.0
        if feeding and float(nx.dot(move, move)) > MIN_CUT_STEP_M**2:
            cut, pushed = soil.cut_push(center0, center1, lateral1, room, forward)
        self.bucket_m3 += cut

        angle = self.mouth_angle()
        excess = self.bucket_m3 * swell - retained_volume_m3(angle, scfg)
        poured = min(max(excess, 0.0), scfg.pour_rate_m3_s * self.dt) / swell
        to_truck = to_trench = to_lost = 0.0
        if poured > 0.0:
            self.bucket_m3 -= poured
            mouth, length, width = self._mouth_footprint()
            to_truck, to_trench, to_lost = soil.pour(mouth, length, width, poured,
                                                      self.truck_box)
            self.truck_m3 += to_truck
            self.lost_m3 += to_lost
        if self.bucket_m3 < 1e-12:
            self.bucket_m3 = 0.0
        window = None
        if cut > 0.0 or pushed > 0.0:
            window = soil.window(min(center0[0], center1[0]), max(center0[0], center1[0]),
                                 min(center0[1], center1[1]), max(center0[1], center1[1]),
                                 margin=4)
        soil.relax(window)

        sensors = {
            "cut_kg": cut * density,
            "to_truck_kg": to_truck * density,
            "to_trench_kg": to_trench * density,
            "to_lost_kg": to_lost * density,
            "soil_force_n": force,
            "cut_depth_m": depth,
            "pushed_kg": pushed * density,
            "loose_depth_m": loose,
        }
        return self._state(u, sensors, angle)

    def _state(self, command: FloatArray, step_sensors: dict[str, Any],
               mouth_angle: float | None = None,
               joints: tuple[FloatArray, FloatArray] | None = None) -> State:
        d = self.data
        cfg = self.config
        density = cfg.soil.density_kg_m3
        soil = self.soil
        assert soil is not None
        swell = getattr(self, "_swell", 1.0)
        c = getattr(self, "circuit", None)
        sensors = {
            "bucket_kg": self.bucket_m3 * density,
            "truck_kg": self.truck_m3 * density,
            "lost_kg": self.lost_m3 * density,
            "soil_kg": soil.mass_kg(),
            "total_kg": self.total_m3 * density,
            "fill": self.bucket_m3 * swell / cfg.soil.bucket_capacity_m3,
            "stalled": self._stalled.copy(),
            "tip_pos": self._edge[0].copy(),
            "mouth_angle_rad": self.mouth_angle() if mouth_angle is None else mouth_angle,
            "cut_kg": 0.0, "to_truck_kg": 0.0, "to_trench_kg": 0.0, "to_lost_kg": 0.0,
            "soil_force_n": 0.0, "cut_depth_m": 0.0, "pushed_kg": 0.0, "loose_depth_m": 0.0,
            "pressure_pa": c.pressure.copy() if c is not None else np.zeros(4),
            "pump_pressure_pa": float(c.pump[0]) if c is not None else 0.0,
            "pump_flow_m3_s": float(c.pump[1]) if c is not None else 0.0,
            "trench_profile_z_m": soil.profile(PROFILE_BINS, self._profile_half_width),
        }
        sensors.update(step_sensors)
        q, qd = (d.qpos[self._qadr], d.qvel[self._vadr]) if joints is None else joints
        return State(t=float(d.time), q=q.copy(), qd=qd.copy(), command=command,
                     sensors=sensors)
