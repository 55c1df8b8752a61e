"""Hydraulic axis model: joystick -> valve -> cylinder velocity with lag and force limit.

Per axis (swing, boom, stick, bucket):
1. valve: a dead band ``|u| < deadband`` gives no flow; beyond it flow rises linearly to
   saturation at full deflection (``u`` is clipped to [-1, 1]);
2. spool and line dynamics: the commanded joint velocity follows the valve with a
   first-order lag ``tau_s`` (exact discretisation over a control period);
3. cylinder: MuJoCo ``intvelocity`` servo on the integrated target (stiff, so gravity
   cannot make the arm sag at zero command) plus a velocity feed-forward (so that its
   damping ``kv`` does not eat the torque budget at speed); the total joint torque is
   limited to ``torque_nm`` (the relief valve), so an overload stalls the joint.

Values for a 1/12 model of a 20 t machine (FACTS.md): Froude-scaled joint rates
(swing 4.1, boom 1.4, stick 2.1, bucket 2.9 rad/s) divided by 2.5-4 for a hobby-scale
hydraulic rig, torque limits from lambda^4 scaling (swing 3.6, boom 20-23, stick 18-21,
bucket 10 N m), servo stiffness that holds the loaded arm within a few mrad, damping
near critical for each link's inertia.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ...validation import FloatArray, as_vector, check_real, clip


@dataclass(frozen=True)
class AxisConfig:
    """One hydraulic axis (units in the names)."""

    max_rate_rad_s: float
    torque_nm: float
    kp_nm_rad: float
    kv_nms_rad: float
    deadband: float = 0.08
    tau_s: float = 0.15

    def __post_init__(self) -> None:
        check_real("max_rate_rad_s", self.max_rate_rad_s, low=0.0, low_open=True)
        check_real("torque_nm", self.torque_nm, low=0.0, low_open=True)
        check_real("kp_nm_rad", self.kp_nm_rad, low=0.0, low_open=True)
        check_real("kv_nms_rad", self.kv_nms_rad, low=0.0)
        check_real("deadband", self.deadband, low=0.0, high=1.0, high_open=True)
        check_real("tau_s", self.tau_s, low=0.0)


#: Swing, boom, stick, bucket.
DEFAULT_AXES: tuple[AxisConfig, ...] = (
    AxisConfig(max_rate_rad_s=1.0, torque_nm=3.6, kp_nm_rad=300.0, kv_nms_rad=20.0),
    AxisConfig(max_rate_rad_s=0.5, torque_nm=22.0, kp_nm_rad=5000.0, kv_nms_rad=60.0),
    AxisConfig(max_rate_rad_s=0.7, torque_nm=20.0, kp_nm_rad=2500.0, kv_nms_rad=25.0),
    AxisConfig(max_rate_rad_s=1.0, torque_nm=10.0, kp_nm_rad=600.0, kv_nms_rad=3.0),
)


def valve(u: FloatArray, deadband: FloatArray) -> FloatArray:
    """Valve opening in [-1, 1] from joystick deflection ``u`` (dead band, saturation)."""
    mag = clip((np.abs(u) - deadband) / (1.0 - deadband), 0.0, 1.0)
    return np.sign(u) * mag


class Hydraulics:
    """Valves and spool lag of all axes; the servo half lives in the MuJoCo model.

    Args:
        axes: one :class:`AxisConfig` per axis.
        dt: control period [s].
    """

    def __init__(self, axes: tuple[AxisConfig, ...], dt: float) -> None:
        self.axes = axes
        self.dt = check_real("dt", dt, low=0.0, low_open=True)
        self.max_rate = np.array([a.max_rate_rad_s for a in axes])
        self.torque = np.array([a.torque_nm for a in axes])
        self.kp = np.array([a.kp_nm_rad for a in axes])
        self.kv = np.array([a.kv_nms_rad for a in axes])
        self.deadband = np.array([a.deadband for a in axes])
        self.alpha = np.array(
            [1.0 - math.exp(-dt / a.tau_s) if a.tau_s > 0 else 1.0 for a in axes])
        # the servo target may run ahead of the joint by at most this (anti-windup) [rad]
        self.windup = 1.5 * self.torque / self.kp
        self.rate = np.zeros(len(axes))

    def reset(self) -> None:
        """Valves closed, spools at rest."""
        self.rate = np.zeros(len(self.axes))

    def command(self, u: FloatArray) -> FloatArray:
        """Advance the spool lag one control period; return joint rate commands [rad/s]."""
        n = len(self.axes)
        u = np.ascontiguousarray(as_vector("u", u, n))
        rate = self.rate.copy()
        # the servo inputs land in scratch arrays (one kernel serves both methods)
        _actuate(u, rate, self.max_rate, self.deadband, self.alpha, self.kv, self.torque,
                 np.zeros(2 * n), 0, n, np.zeros((n, 2)))
        self.rate = rate
        return rate

    def actuate(self, u: FloatArray, ctrl: FloatArray, servo: int, ff: int,
                forcerange: FloatArray) -> bool:
        """:meth:`command` (in place, ``u`` a float64 vector) and the servo's inputs.

        Returns False (and changes nothing) if ``u`` is not finite.

        Writes the rates to ``ctrl[servo:servo + n]``, their velocity feed-forward
        ``kv * rate`` to ``ctrl[ff:ff + n]``, and the torque limits less the feed-forward
        to rows ``servo:servo + n`` of ``forcerange`` (MuJoCo's ``data.ctrl`` and
        ``model.actuator_forcerange``), in one compiled call.
        """
        return _actuate(u, self.rate, self.max_rate, self.deadband, self.alpha, self.kv,
                 self.torque, ctrl, servo, ff, forcerange)

    def after_step(self, act: FloatArray, q: FloatArray, qd: FloatArray,
                   force: FloatArray, servo: int, ff: int, stalled: FloatArray) -> None:
        """After the physics step: anti-windup of the servo targets, the stall test.

        Clips ``act`` (the integrated targets) to ``q +- windup``; ``stalled[i]`` is
        whether axis ``i`` is commanded (> 10 % of its rate) yet slow (< 20 % of the
        commanded rate ``qd``) at its torque limit (``force[servo + i] + force[ff + i]``,
        >= 95 %): the relief valve holds it.
        """
        _after_step(act, q, qd, force, servo, ff, self.windup, self.rate, self.max_rate,
                    self.torque, stalled)


@njit(cache=True)
def _actuate(u, rate, max_rate, deadband, alpha, kv, torque, ctrl, servo, ff,
             forcerange):  # pragma: no cover
    """Valves, spool lag (``rate`` in place), then the servo's rate/feed-forward/limits.

    :func:`valve` of ``u`` clipped to [-1, 1], with the same IEEE operations, element by
    element, as the vectorised form (``np.sign`` of 0 is 0). Returns False, touching
    nothing, if ``u`` is not finite.
    """
    for i in range(rate.size):
        if not math.isfinite(u[i]):
            return False
    for i in range(rate.size):
        ui = min(max(u[i], -1.0), 1.0)
        mag = min(max((abs(ui) - deadband[i]) / (1.0 - deadband[i]), 0.0), 1.0)
        sign = 1.0 if ui > 0.0 else (-1.0 if ui < 0.0 else 0.0)
        rate[i] = rate[i] + alpha[i] * (max_rate[i] * (sign * mag) - rate[i])
        f = kv[i] * rate[i]
        ctrl[servo + i] = rate[i]
        ctrl[ff + i] = f
        forcerange[servo + i, 0] = -torque[i] - f
        forcerange[servo + i, 1] = torque[i] - f
    return True


@njit(cache=True)
def _after_step(act, q, qd, force, servo, ff, windup, rate, max_rate, torque,
                stalled):  # pragma: no cover
    """Anti-windup clip of ``act`` and the stall test (:meth:`Hydraulics.after_step`)."""
    for i in range(rate.size):
        act[i] = min(max(act[i], q[i] - windup[i]), q[i] + windup[i])
        tau = force[servo + i] + force[ff + i]
        r = abs(rate[i])
        stalled[i] = (r > 0.1 * max_rate[i]) and (abs(qd[i]) < 0.2 * r) and (
            abs(tau) >= 0.95 * torque[i])
