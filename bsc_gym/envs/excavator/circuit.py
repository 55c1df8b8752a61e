"""Hydraulic circuit of the v1 excavator: one load-sensing pump, four valve sections.

The machine is a Caterpillar 320 (2018 generation, 22.5 t operating mass) scaled to
the dissertation's 1/12 rig by Froude similitude (:func:`froude`): lengths x lambda,
areas x lambda², volumes and forces x lambda³, torques x lambda⁴, pressures x lambda,
times x lambda^½, flows x lambda^2.5, power x lambda^3.5 (the oil is the same fluid, so
the orifice equation keeps its form at both scales). Every figure in the configs below
is the *full-size* one, with its source; the circuit scales it on construction.

Circuit (what is modelled, in the order a step evaluates it):

1. **Spools.** The joystick opens its section's spool past a dead band (the spool's
   overlap), linearly to full stroke, with a first-order pilot/spool lag.
2. **Load-sensing, flow-sharing valve (post-compensated, LUDV type).** Every open
   section's compensator holds the same pressure drop ``dp`` across its spool, so a
   section passes the orifice flow ``Q_i = C_d A_i(s_i) sqrt(2 dp / rho)`` (its metering
   area ``A_i`` is proportional to the spool opening ``s_i``). The pump follows the
   highest load pressure: ``p_pump = p_LS + dp`` with ``p_LS = max_i p_load,i`` (capped by
   an LS relief at ``p_relief - dp_margin``). With flow to spare, ``dp`` is the pump's
   margin; when the pump cannot deliver the sum (three functions at full stroke), ``dp``
   falls until the flows fit, and **every section slows by the same factor**: the
   flow-sharing property of LUDV (Bosch Rexroth) and Komatsu's CLSS circuits. A section
   whose load is above ``p_LS`` (near relief) gets only ``p_pump - p_load``: its flow
   falls continuously to zero at the relief pressure, where it stalls.
3. **Pump.** Variable displacement with a power (torque) regulator:
   ``Q_pump <= min(Q_max, P_max / p_pump)``. Above the corner pressure
   ``P_max / Q_max`` (14 MPa at full size) the flow falls as ``1 / p``: a heavy load
   slows every function, the boom with a full bucket included.
   Leakage (pump, spool clearances, piston seals) takes a share of the metered flow
   that grows linearly with the load pressure, ``1 - volumetric_efficiency`` at the
   relief. So a lone function slows with its load through leakage, through the power
   regulator when it draws much of the pump's flow (boom, stick) and, near relief,
   through the LS relief's throttling: load-sensing keeps a light function's speed
   nearly load-independent, as on the real machine.
4. **Actuators.** Double-acting cylinders (bore, rod, stroke, count) whose pins follow
   the linkage (:class:`CylinderSpec`; the bucket's through a four-bar), so that
   joint rate = cylinder speed / moment arm and joint torque = (p_cap A_cap -
   p_rod A_rod) x moment arm, the arm ``dL/dtheta`` read from a table over the joint
   range. The swing is a motor and gear of a displacement per radian of the upper
   structure (torque = dp x displacement). Each function's relief pressure bounds the
   torque it can exert or hold, whatever the pose.

The quasi-static valve model is Merritt's (Hydraulic Control Systems, 1967, ch. 5):
chamber pressures follow the load, the oil's compressibility is lumped into a
first-order pressure lag (``pressure_tau_s``). The load pressure of a section is read
from the torque its actuator delivered over the last control period (the cylinder's
pressure *is* that torque over area and arm). The MuJoCo servo of
:mod:`.world_mujoco` realises the joint rate that the circuit allows, saturating at the
relief torque; meter-out throttling of overrunning loads and boom regeneration are not
modelled (their flow comes from the pump like any other).

Not from a spec sheet (estimates, each marked in its field): the rod diameters, the
pump's power limit, the LS margin, the leakage, the pin positions (chosen so that each
stroke spans the model's joint range; checked on construction), the rig factor, which
slows all flows to the dissertation rig's speed, about a third of Froude similarity
(docs/method.md §7), and the per-section valve sizing, which puts every function's unloaded
rate at the ready pose at v0's (swing 1.0, boom 0.5, stick 0.7, bucket 1.0 rad/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ... import numerics as nx
from ...validation import FloatArray, check_int, check_real
from ..lazy import jit_functions
from . import circuit_kernels as ck

L_PER_MIN = 1e-3 / 60.0  # [m³/s] per L/min
#: Froude exponents of lambda (model / full size) by quantity.
FROUDE_EXPONENTS = {"length": 1.0, "area": 2.0, "volume": 3.0, "mass": 3.0, "force": 3.0,
                    "torque": 4.0, "pressure": 1.0, "time": 0.5, "velocity": 0.5,
                    "angular_rate": -0.5, "flow": 2.5, "power": 3.5,
                    "displacement_per_rad": 3.0}
#: Points of the moment-arm tables over each joint range.
ARM_TABLE_POINTS = 512


def froude(value: float, quantity: str, scale: float) -> float:
    """The model-scale value of a full-size ``value`` under Froude similitude.

    ``scale`` is lambda = model length / full-size length (1/12 for the rig); the
    exponent of lambda per quantity is :data:`FROUDE_EXPONENTS` (length 1, pressure 1,
    time 1/2, force 3, torque 4, flow 5/2, power 7/2).

    Example:
        >>> round(froude(35e6, "pressure", 1 / 12) / 1e6, 3)  # 35 MPa relief
        2.917
        >>> round(froude(429 * L_PER_MIN, "flow", 1 / 12) / L_PER_MIN, 3)  # L/min
        0.86
    """
    try:
        exponent = FROUDE_EXPONENTS[quantity]
    except KeyError:
        raise ValueError(f"quantity: expected one of {sorted(FROUDE_EXPONENTS)}, got "
                         f"{quantity!r}") from None
    return float(value) * float(scale) ** exponent


def _check_point(name: str, point: tuple[float, float]) -> None:
    if len(point) != 2:
        raise ValueError(f"{name}: expected an (x, z) pair [m], got {point}")
    for k, v in enumerate(point):
        check_real(f"{name}[{k}]", v)


@dataclass(frozen=True)
class CylinderSpec:
    """A cylinder function at full size: its cylinder(s), pins and rated valve flows.

    Pins are ``(x, z)`` [m] in the swing plane, relative to the joint the cylinder
    turns: ``base_m`` in the parent link's frame (x along the parent link, z up for a
    positive joint angle), ``rod_end_m`` in the moving link's frame. With
    ``rocker_pivot_m`` set, the cylinder drives a four-bar (the bucket's side link and
    H-link): the rod eye is the joint of a rocker of length ``rocker_m`` about
    ``rocker_pivot_m`` (parent frame) and a link of length ``link_m`` to ``rod_end_m``
    on the moving link; ``branch`` (+1 or -1) picks the assembly of the two circles.

    Attributes:
        bore_m: piston diameter.
        rod_m: rod diameter.
        stroke_m: stroke; the joint range must fit in it (checked).
        count: cylinders acting in parallel (the boom has two).
        base_m: foot pin, parent frame [m].
        rod_end_m: rod eye (direct) or the link's pin on the moving link (four-bar) [m].
        flow_extend_m3_s: the section's rated flow at full stroke, extending [m³/s].
        flow_retract_m3_s: the same, retracting [m³/s].
        rocker_pivot_m: four-bar only: the rocker's pivot, parent frame [m].
        rocker_m: four-bar only: rocker length [m].
        link_m: four-bar only: H-link length [m].
        branch: four-bar only: assembly branch (+1 or -1).
    """

    bore_m: float
    rod_m: float
    stroke_m: float
    count: int
    base_m: tuple[float, float]
    rod_end_m: tuple[float, float]
    flow_extend_m3_s: float
    flow_retract_m3_s: float
    rocker_pivot_m: tuple[float, float] | None = None
    rocker_m: float = 0.0
    link_m: float = 0.0
    branch: int = 1

    def __post_init__(self) -> None:
        check_real("bore_m", self.bore_m, low=0.0, low_open=True)
        check_real("rod_m", self.rod_m, low=0.0, high=self.bore_m, low_open=True,
                   high_open=True)
        check_real("stroke_m", self.stroke_m, low=0.0, low_open=True)
        check_int("count", self.count, low=1)
        _check_point("base_m", self.base_m)
        _check_point("rod_end_m", self.rod_end_m)
        check_real("flow_extend_m3_s", self.flow_extend_m3_s, low=0.0, low_open=True)
        check_real("flow_retract_m3_s", self.flow_retract_m3_s, low=0.0, low_open=True)
        if self.rocker_pivot_m is not None:
            _check_point("rocker_pivot_m", self.rocker_pivot_m)
            check_real("rocker_m", self.rocker_m, low=0.0, low_open=True)
            check_real("link_m", self.link_m, low=0.0, low_open=True)
            if self.branch not in (1, -1):
                raise ValueError(f"branch: expected +1 or -1, got {self.branch}")

    @property
    def cap_area_m2(self) -> float:
        """Piston-side area of all cylinders [m²]."""
        return self.count * math.pi / 4.0 * self.bore_m**2

    @property
    def rod_area_m2(self) -> float:
        """Annulus (rod-side) area of all cylinders [m²]."""
        return self.count * math.pi / 4.0 * (self.bore_m**2 - self.rod_m**2)

    def length(self, theta: FloatArray, scale: float = 1.0) -> FloatArray:
        """Pin-to-pin length [m] at joint angles ``theta`` [rad], lengths x ``scale``.

        Entries where a four-bar cannot be assembled are ``nan``.
        """
        th = np.asarray(theta, dtype=np.float64)
        c, s = np.cos(th), np.sin(th)
        bx, bz = self.base_m[0] * scale, self.base_m[1] * scale
        px, pz = self.rod_end_m[0] * scale, self.rod_end_m[1] * scale
        ex, ez = c * px - s * pz, s * px + c * pz  # the pin on the moving link
        if self.rocker_pivot_m is None:
            return np.hypot(ex - bx, ez - bz)
        rx, rz = self.rocker_pivot_m[0] * scale, self.rocker_pivot_m[1] * scale
        l1, l2 = self.rocker_m * scale, self.link_m * scale
        dx, dz = ex - rx, ez - rz
        dist = np.hypot(dx, dz)
        with np.errstate(invalid="ignore", divide="ignore"):
            a = (l1 * l1 - l2 * l2 + dist * dist) / (2.0 * dist)
            h = np.sqrt(l1 * l1 - a * a)
            tx = rx + a * dx / dist - self.branch * h * dz / dist
            tz = rz + a * dz / dist + self.branch * h * dx / dist
        return np.hypot(tx - bx, tz - bz)


@dataclass(frozen=True)
class SwingMotorSpec:
    """The swing drive at full size: motor and reduction as one displacement per radian.

    Attributes:
        max_torque_nm: swing torque at the swing relief pressure [N m] (Cat 320 spec
            sheet: 74 kN m).
        relief_pa: swing relief pressure [Pa] (Cat 320: 26.8 MPa).
        rated_speed_rad_s: swing speed at the rated flow [rad/s] (Cat 320: 11.3 rpm).
    """

    max_torque_nm: float = 74e3
    relief_pa: float = 26.8e6
    rated_speed_rad_s: float = 11.3 * 2.0 * math.pi / 60.0

    def __post_init__(self) -> None:
        check_real("max_torque_nm", self.max_torque_nm, low=0.0, low_open=True)
        check_real("relief_pa", self.relief_pa, low=0.0, low_open=True)
        check_real("rated_speed_rad_s", self.rated_speed_rad_s, low=0.0, low_open=True)

    @property
    def displacement_m3_rad(self) -> float:
        """Oil volume per radian of the upper structure [m³/rad] (torque / pressure)."""
        return self.max_torque_nm / self.relief_pa

    @property
    def rated_flow_m3_s(self) -> float:
        """Flow that turns the upper structure at its rated speed [m³/s]."""
        return self.displacement_m3_rad * self.rated_speed_rad_s


def _default_boom() -> CylinderSpec:
    # Cat 320 spec sheet: 2 boom cylinders, bore 120 mm, stroke 1260 mm. Rod 85 mm:
    # estimate (rod/bore ~0.7, the PC200-8's 120/85). Pins: estimates, foot pin 0.8 m
    # below the boom foot, rod eye 2.5 m out on the (bent) boom; the stroke spans the
    # joint range. Flows: raising takes both pumps (boom confluence, 429 L/min),
    # lowering one (214.5 L/min).
    return CylinderSpec(bore_m=0.120, rod_m=0.085, stroke_m=1.260, count=2,
                        base_m=(0.142, -0.803), rod_end_m=(2.464, -0.426),
                        flow_extend_m3_s=429 * L_PER_MIN, flow_retract_m3_s=214.5 * L_PER_MIN)


def _default_stick() -> CylinderSpec:
    # Cat 320: stick cylinder bore 140 mm, stroke 1504 mm; rod 100 mm (estimate).
    # Foot pin on top of the boom 2.9 m behind the stick pivot, rod eye on the stick's
    # tail 0.9 m behind it (estimates); extending crowds the stick in. Crowding takes
    # both pumps (stick confluence, 429 L/min), the rod side out one (214.5 L/min).
    return CylinderSpec(bore_m=0.140, rod_m=0.100, stroke_m=1.504, count=1,
                        base_m=(-2.823, 0.600), rod_end_m=(-0.893, 0.114),
                        flow_extend_m3_s=429 * L_PER_MIN, flow_retract_m3_s=214.5 * L_PER_MIN)


def _default_bucket() -> CylinderSpec:
    # Cat 320: bucket cylinder bore 120 mm, stroke 1104 mm; rod 85 mm (estimate). A
    # four-bar (side link 0.58 m, H-link 0.52 m; estimates) fitted so that the stroke
    # turns the bucket over the model's whole 3.9 rad range, extending to curl, with the
    # largest arm (0.26-0.33 m) over the working range -2..1 rad and a transmission
    # angle >= 12 deg. A real bucket turns ~3 rad on this stroke with arms up to
    # ~0.5 m: the model's bucket is faster and weaker than the Cat's. One pump.
    return CylinderSpec(bore_m=0.120, rod_m=0.085, stroke_m=1.104, count=1,
                        base_m=(-2.133, 0.798), rod_end_m=(0.228, 0.127),
                        flow_extend_m3_s=214.5 * L_PER_MIN, flow_retract_m3_s=214.5 * L_PER_MIN,
                        rocker_pivot_m=(-0.174, -0.100), rocker_m=0.584, link_m=0.515,
                        branch=1)


@dataclass(frozen=True)
class CircuitConfig:
    """The hydraulic circuit at FULL SIZE, and how it is scaled to the model.

    Attributes:
        machine: the machine the figures describe (documentation only).
        scale: lambda, model / full-size length (the rig is 1/12).
        rig_flow_factor: all flows x this after Froude scaling (estimate): the rig moves
            at about a third of Froude similarity (docs/method.md §7; v0's rates); 1.0 gives the
            full-size machine's Froude speeds.
        pump_max_flow_m3_s: both main pumps together (Cat 320: 2 x 214.5 L/min).
        pump_power_w: hydraulic power the pump regulator allows (estimate: 85 % of the
            Cat 320's 121 kW net engine power).
        relief_pa: main relief pressure (Cat 320: 35 MPa, normal mode).
        margin_pa: load-sensing margin, the spool pressure drop with flow to spare
            (estimate; LS circuits use 1.5-3 MPa).
        discharge_coefficient: ``C_d`` of the metering orifices (sharp-edged: 0.6-0.7,
            Merritt 1967).
        oil_density_kg_m3: ISO VG 46 mineral oil near 40 °C (not scaled: same fluid).
        pressure_tau_s: lag of the load pressures behind the load (oil compressibility,
            lumped; at full size; estimate: boom hydraulics resonate at a few Hz).
        volumetric_efficiency: flow that reaches an actuator / flow metered to it, at
            the relief pressure (laminar leakage of pump, spool and piston seals, taken
            linear in the load pressure; axial piston pumps: 0.92-0.96 at rated
            pressure; estimate).
        section_flow_factors: the rig's valve sizing per section (swing, boom, stick,
            bucket), x each section's rated flow: chosen so that every function's
            unloaded rate at the ready pose is v0's (the rig's: 1.0 / 0.5 / 0.7 / 1.0
            rad/s), so v1 differs from v0 where loads matter, not in its free speeds;
            (1, 1, 1, 1) gives the Froude-scaled Cat 320 x the rig factor (swing 1.43,
            bucket curl 1.17 rad/s).
        boom: boom cylinders.
        stick: stick cylinder.
        bucket: bucket cylinder and linkage.
        swing: swing motor and reduction.
    """

    machine: str = "Caterpillar 320 (2018), 22.5 t"
    scale: float = 1.0 / 12.0
    rig_flow_factor: float = 0.35
    pump_max_flow_m3_s: float = 429 * L_PER_MIN
    pump_power_w: float = 0.85 * 121e3
    relief_pa: float = 35e6
    margin_pa: float = 2.0e6
    discharge_coefficient: float = 0.65
    oil_density_kg_m3: float = 870.0
    pressure_tau_s: float = 0.15
    volumetric_efficiency: float = 0.95
    section_flow_factors: tuple[float, float, float, float] = (0.70, 0.97, 1.09, 0.85)
    boom: CylinderSpec = field(default_factory=_default_boom)
    stick: CylinderSpec = field(default_factory=_default_stick)
    bucket: CylinderSpec = field(default_factory=_default_bucket)
    swing: SwingMotorSpec = field(default_factory=SwingMotorSpec)

    def __post_init__(self) -> None:
        check_real("scale", self.scale, low=0.0, high=1.0, low_open=True)
        check_real("rig_flow_factor", self.rig_flow_factor, low=0.0, high=2.0, low_open=True)
        check_real("pump_max_flow_m3_s", self.pump_max_flow_m3_s, low=0.0, low_open=True)
        check_real("pump_power_w", self.pump_power_w, low=0.0, low_open=True)
        check_real("relief_pa", self.relief_pa, low=0.0, low_open=True)
        check_real("margin_pa", self.margin_pa, low=0.0, high=0.5 * self.relief_pa,
                   low_open=True)
        check_real("discharge_coefficient", self.discharge_coefficient, low=0.0, high=1.0,
                   low_open=True)
        check_real("oil_density_kg_m3", self.oil_density_kg_m3, low=0.0, low_open=True)
        check_real("pressure_tau_s", self.pressure_tau_s, low=0.0)
        check_real("volumetric_efficiency", self.volumetric_efficiency, low=0.5, high=1.0)
        if len(self.section_flow_factors) != 4:
            raise ValueError(f"section_flow_factors: expected 4 factors (swing, boom, stick, "
                             f"bucket), got {self.section_flow_factors}")
        for k, v in enumerate(self.section_flow_factors):
            check_real(f"section_flow_factors[{k}]", v, low=0.0, high=4.0, low_open=True)
        if self.swing.relief_pa > self.relief_pa:
            raise ValueError(f"swing.relief_pa: expected at most the main relief "
                             f"{self.relief_pa} Pa, got {self.swing.relief_pa}")

    # ---------------------------------------------------------------- model scale
    def model(self, name: str, quantity: str) -> float:
        """A full-size field (``"relief_pa"``) at model scale (see :func:`froude`)."""
        return froude(getattr(self, name), quantity, self.scale)

    @property
    def model_flow_factor(self) -> float:
        """Full-size flow -> model flow: lambda^2.5 x the rig factor."""
        return froude(1.0, "flow", self.scale) * self.rig_flow_factor

    @property
    def corner_pressure_pa(self) -> float:
        """Pump pressure above which the power regulator cuts the flow [Pa, full size]."""
        return self.pump_power_w / self.pump_max_flow_m3_s


@dataclass(frozen=True)
class CircuitKernels:
    """The circuit's per-step kernels, one way of running them."""

    step: Any
    servo_inputs: Any
    after_step: Any
    arm: Any


#: Steps a circuit runs interpreted at most (~115 us a step against ~4 us compiled, so
#: a long stretch in the air, e.g. random exploration, does not stay slow): 20 s at
#: 20 Hz, past any check or smoke test and a scripted first dig-and-dump cycle (~220
#: steps), after which it compiles anyway (at most ~50 ms interpreted).
INTERPRETED_STEPS = 400

#: The kernels as the interpreter runs them (:mod:`.circuit_kernels`' own functions): a
#: circuit runs these until :meth:`Circuit.compile` (the v1 world calls it when the soil
#: switches to its compiled kernels) or for :data:`INTERPRETED_STEPS` steps, so a fresh
#: process that only moves the arm for a while imports and compiles no numba (issues
#: #18 and #32, cold start). ``COMPILED`` (a module attribute made on first use) holds
#: them compiled by numba.
INTERPRETED = CircuitKernels(ck.circuit_step, ck.servo_inputs, ck.after_step, ck._arm)
_COMPILED: CircuitKernels | None = None


def compiled_kernels() -> CircuitKernels:
    """The kernels compiled by numba (imported now; each compiles on its first call)."""
    global _COMPILED
    if _COMPILED is None:
        jit = jit_functions(ck, ck.KERNELS, cache=True)
        _COMPILED = CircuitKernels(jit["circuit_step"], jit["servo_inputs"],
                                   jit["after_step"], jit["_arm"])
    return _COMPILED


def __getattr__(name: str) -> Any:
    if name == "COMPILED":  # PEP 562: numba is imported when this is first read
        return compiled_kernels()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class Circuit:
    """The circuit at model scale, stepped once per control period.

    Args:
        config: full-size figures (:class:`CircuitConfig`).
        joint_ranges: ``(4, 2)`` joint limits [rad] (swing, boom, stick, bucket).
        deadband: joystick dead band per axis (spool overlap).
        spool_tau_s: spool lag per axis [s] (at model scale: the control signal is not
            scaled).
        dt: control period [s].

    Attributes:
        spool: spool openings in [-1, 1].
        rate: joint rate commands [rad/s] of the last step.
        tau_lo: lowest joint torque the actuators can exert [N m] (relief).
        tau_hi: highest joint torque [N m].
        pressure: loaded-chamber pressure of each actuator [Pa] (filtered load).
        flow: flow into each actuator [m³/s] (after leakage).
        pump: ``(pressure [Pa], flow [m³/s])`` of the pump.
        p_load: load pressure of each open section in its direction of motion [Pa]
            (negative: an overrunning load; 0 for closed sections).
        cap_area, rod_area: inlet areas extending / retracting [m²] (swing: m³/rad).
        arms: ``(4, ARM_TABLE_POINTS)`` signed moment arms dL/dtheta [m/rad] (swing: 1).
        max_rate: largest rate each function can reach unloaded [rad/s].
    """

    def __init__(self, config: CircuitConfig, joint_ranges: FloatArray,
                 deadband: FloatArray, spool_tau_s: FloatArray, dt: float) -> None:
        self.config = cfg = config
        lam = cfg.scale
        ranges = np.asarray(joint_ranges, dtype=np.float64)
        if ranges.shape != (4, 2):
            raise ValueError(f"joint_ranges: expected shape (4, 2), got {ranges.shape}")
        n = ARM_TABLE_POINTS
        self.th0 = ranges[:, 0].copy()
        self.inv_step = (n - 1) / (ranges[:, 1] - ranges[:, 0])
        self.arms = np.ones((4, n))
        self.lengths = np.zeros((4, n))
        self.cap_area = np.zeros(4)
        self.rod_area = np.zeros(4)
        flows = np.zeros((4, 2))
        fk = cfg.model_flow_factor
        for i, (name, spec) in enumerate((("boom", cfg.boom), ("stick", cfg.stick),
                                          ("bucket", cfg.bucket)), start=1):
            theta = np.linspace(ranges[i, 0], ranges[i, 1], n)
            length = spec.length(theta, lam)
            if not np.all(np.isfinite(length)):
                bad = theta[~np.isfinite(length)]
                raise ValueError(f"{name}: the linkage cannot be assembled at joint angles "
                                 f"{bad.min():.2f}..{bad.max():.2f} rad of its range")
            arm = np.gradient(length, theta)
            if not (np.all(arm > 1e-6 * lam) or np.all(arm < -1e-6 * lam)):
                raise ValueError(f"{name}: expected the cylinder length to change one way "
                                 "over the joint range (a moment arm of one sign)")
            span, stroke = float(np.ptp(length)), spec.stroke_m * lam
            if span > 1.02 * stroke:
                raise ValueError(f"{name}: the joint range needs {span / lam:.3f} m of "
                                 f"stroke (full size), the cylinder has {spec.stroke_m} m")
            self.arms[i] = arm
            self.lengths[i] = length
            self.cap_area[i] = spec.cap_area_m2 * lam**2
            self.rod_area[i] = spec.rod_area_m2 * lam**2
            flows[i] = (spec.flow_extend_m3_s * fk, spec.flow_retract_m3_s * fk)
        disp = froude(cfg.swing.displacement_m3_rad, "displacement_per_rad", lam)
        self.cap_area[0] = self.rod_area[0] = disp
        flows[0] = cfg.swing.rated_flow_m3_s * fk
        flows *= np.asarray(cfg.section_flow_factors, dtype=np.float64)[:, None]
        self.relief = np.full(4, cfg.model("relief_pa", "pressure"))
        self.relief[0] = froude(cfg.swing.relief_pa, "pressure", lam)
        self.margin = cfg.model("margin_pa", "pressure")
        self.leak = 1.0 - cfg.volumetric_efficiency
        self.q_max = cfg.pump_max_flow_m3_s * fk
        self.p_max_w = froude(cfg.pump_power_w, "power", lam) * cfg.rig_flow_factor
        # rated flow at the margin -> orifice conductance: Q = g * |s| * sqrt(dp)
        self.g_ext = flows[:, 0] / math.sqrt(self.margin)
        self.g_ret = flows[:, 1] / math.sqrt(self.margin)
        #: metering area of each section at full stroke [m²] (Q = C_d A sqrt(2 dp / rho))
        self.spool_area = flows / (cfg.discharge_coefficient *
                                   math.sqrt(2.0 * self.margin / cfg.oil_density_kg_m3))
        self.deadband = np.asarray(deadband, dtype=np.float64).copy()
        tau = np.asarray(spool_tau_s, dtype=np.float64)
        self.alpha = np.where(tau > 0, 1.0 - nx.exp(-dt / np.maximum(tau, 1e-12)), 1.0)
        tau_p = froude(cfg.pressure_tau_s, "time", lam)
        self.pressure_alpha = 1.0 - math.exp(-dt / tau_p) if tau_p > 0 else 1.0
        min_arm = np.abs(self.arms).min(axis=1)
        self.max_rate = np.maximum(flows[:, 0] / self.cap_area,
                                   flows[:, 1] / self.rod_area) / min_arm
        self.spool = np.zeros(4)
        self.torque = np.zeros(4)
        self.rate = np.zeros(4)
        self.tau_lo = np.zeros(4)
        self.tau_hi = np.zeros(4)
        self.pressure = np.zeros(4)
        self.flow = np.zeros(4)
        self.pump = np.zeros(2)
        self.p_load = np.zeros(4)
        self._g = np.zeros(4)
        self._u = np.zeros(4)
        self._q = np.zeros(4)
        self.compiled = False  # INTERPRETED until compile()
        self._interpreted_steps = 0

    @property
    def kernels(self) -> CircuitKernels:
        """The kernels in use: :data:`INTERPRETED` until :meth:`compile`, then :data:`COMPILED`."""
        return compiled_kernels() if self.compiled else INTERPRETED

    def compile(self) -> None:
        """Run the compiled kernels from now on (numba compiles them on their first call)."""
        self.compiled = True

    def _count_interpreted(self) -> None:
        """One more interpreted step; compile after :data:`INTERPRETED_STEPS` of them."""
        self._interpreted_steps += 1
        if self._interpreted_steps >= INTERPRETED_STEPS:
            self.compile()

    def reset(self, torque: FloatArray | None = None) -> None:
        """Spools closed; the load torques start at ``torque`` (default 0)."""
        self.spool[:] = 0.0
        self.torque[:] = 0.0 if torque is None else torque
        self.rate[:] = 0.0
        self.flow[:] = 0.0
        self.pump[:] = 0.0

    def arm(self, i: int, theta: float) -> float:
        """Signed moment arm dL/dtheta [m/rad] of function ``i`` at ``theta``."""
        return float(self.kernels.arm(self.arms[i], self.th0[i], self.inv_step[i],
                                      float(theta)))

    def step(self, u: FloatArray, q: FloatArray) -> FloatArray:
        """Advance the spools and solve the circuit; return the joint rate commands."""
        self._u[:] = u
        self._q[:] = q
        if not self.compiled:
            self._count_interpreted()
        self.kernels.step(self._u, self._q, self.spool, self.alpha, self.deadband,
                          self.torque, self.arms, self.th0, self.inv_step, self.cap_area,
                          self.rod_area, self.g_ext, self.g_ret, self.relief, self.q_max,
                          self.p_max_w, self.relief[1], self.margin, self.leak, self.rate,
                          self.tau_lo, self.tau_hi, self.pressure, self.flow, self.pump,
                          self.p_load, self._g)
        return self.rate

    def observe(self, torque: FloatArray) -> None:
        """The torques the actuators delivered this period: the next step's loads."""
        self.torque += self.pressure_alpha * (torque - self.torque)
