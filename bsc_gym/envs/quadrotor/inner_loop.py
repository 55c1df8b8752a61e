"""Inner-loop flight controller: velocity commands (v_x, v_z, omega_y) -> rotor thrusts.

Coordinated control, as the dissertation describes for drones: the pilot commands the
vehicle's velocity in the plane and its pitch rate; this controller turns them into the
two rotor thrusts, every control period.

- Velocity mode (``|omega*|`` small): the desired acceleration ``a = k_v (v* - v)`` sets
  the attitude, ``pitch_ref = atan2(a_x, g + a_z)`` (within +-``max_tilt``), taken at the
  multiple of 2 pi nearest the current pitch, so that after a flip the vehicle levels out
  where it is instead of unwinding; the collective thrust ``m (g + a_z) / cos(tilt)``.
- Rate (acro) mode (``|omega*|`` above ``rate_deadband``): the pitch reference integrates
  the commanded rate, with no attitude limit, so a held command flips the vehicle through
  any angle.
- Flip protection: past ``flip_zone_rad`` of tilt and turning faster than
  ``flip_min_rate_rad_s``, the controller ignores the command and carries the turn
  through the rest of the flip at the full rate in the direction it is turning (a slow
  flip is what drops a quadrotor out of the sky); the collective there is
  ``flip_thrust`` of hover (thrust pushes it down while inverted).
- Attitude: ``torque = I (k_p (pitch_ref - pitch) + k_d (omega_ref - omega))``; the
  thrusts ``C / 2 +- torque / (2 L)`` are clipped to ``[0, max_thrust]`` per rotor.

Pitch is unwrapped (it counts whole turns), which is what makes flips subgoals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...validation import FloatArray, check_real

G = 9.81


@dataclass(frozen=True)
class InnerLoopConfig:
    """Gains and limits (units in the names).

    ``flip_protection``: the controller carries any fast turn past ``flip_zone_rad``
    through (see the module docstring). Our addition: real acro firmware (Betaflight,
    the Crazyflie's) follows the rate stick only, so with it off a pilot who lets go
    mid-flip stops inverted; the ``quadrotor`` report shows both.
    """

    max_speed_x_m_s: float = 1.5
    max_speed_z_m_s: float = 1.0
    max_rate_rad_s: float = 6 * math.pi
    k_v_per_s: float = 3.0
    max_tilt_rad: float = math.radians(40.0)
    k_p_per_s2: float = 225.0
    k_d_per_s: float = 30.0
    rate_deadband: float = 0.1
    flip_thrust: float = 0.3
    flip_zone_rad: float = math.radians(60.0)
    flip_min_rate_rad_s: float = 2.0
    flip_protection: bool = True

    def __post_init__(self) -> None:
        if self.max_rate_rad_s <= 2 * math.pi:
            raise ValueError(f"max_rate_rad_s: expected more than 2 pi (a flip in under a "
                             f"second), got {self.max_rate_rad_s}")
        for name in ("max_speed_x_m_s", "max_speed_z_m_s", "max_rate_rad_s", "k_v_per_s",
                     "k_p_per_s2", "k_d_per_s"):
            check_real(name, getattr(self, name), low=0.0, low_open=True)
        check_real("max_tilt_rad", self.max_tilt_rad, low=0.0, high=math.pi / 2, low_open=True)
        check_real("rate_deadband", self.rate_deadband, low=0.0, high=1.0)
        check_real("flip_thrust", self.flip_thrust, low=0.0, high=2.0)
        check_real("flip_zone_rad", self.flip_zone_rad, low=math.radians(45), high=math.pi)
        check_real("flip_min_rate_rad_s", self.flip_min_rate_rad_s, low=0.0)


class InnerLoop:
    """The controller of one vehicle.

    Args:
        config: gains and limits.
        mass_kg: vehicle mass.
        inertia_kg_m2: pitch inertia.
        arm_m: rotor distance from the centre along the body x axis.
        max_thrust_n: per-rotor thrust limit.
        dt: control period [s].
    """

    def __init__(self, config: InnerLoopConfig, mass_kg: float, inertia_kg_m2: float,
                 arm_m: float, max_thrust_n: float, dt: float) -> None:
        self.config = config
        self.mass, self.inertia, self.arm = mass_kg, inertia_kg_m2, arm_m
        self.max_thrust, self.dt = max_thrust_n, dt
        self.scale = np.array([config.max_speed_x_m_s, config.max_speed_z_m_s,
                               config.max_rate_rad_s])
        c = config
        # the per-step constants, read once (the config is frozen): each is the value the
        # expression it replaces gives, e.g. ``flip_thrust * mass * G`` left to right
        self._k = (c.k_v_per_s, c.max_speed_x_m_s, c.max_speed_z_m_s, c.flip_protection,
                   c.flip_zone_rad, c.flip_min_rate_rad_s, c.max_rate_rad_s, c.rate_deadband,
                   c.max_tilt_rad, c.flip_thrust * mass_kg * G, mass_kg, inertia_kg_m2,
                   c.k_p_per_s2, c.k_d_per_s, 2 * arm_m, max_thrust_n, dt)
        self.reset(0.0)

    def reset(self, pitch: float) -> None:
        """Start holding attitude ``pitch``."""
        self.pitch_ref = float(pitch)

    def thrusts(self, command: FloatArray, vel: FloatArray | tuple[float, float], pitch: float,
                rate: float) -> FloatArray:
        """Rotor thrusts ``(left, right)`` [N] for ``command`` in [-1, 1]^3.

        ``vel`` is ``(v_x, v_z)`` [m/s], ``pitch`` the unwrapped pitch [rad], ``rate`` its
        rate [rad/s].
        """
        cx, cz, cw = (command.tolist() if isinstance(command, np.ndarray)
                      else [float(c) for c in command])
        return np.array(self.thrust_pair(cx, cz, cw, float(vel[0]), float(vel[1]),
                                         pitch, rate))

    def thrust_pair(self, cx: float, cz: float, cw: float, vx: float, vz: float,
                    pitch: float, rate: float) -> tuple[float, float]:
        """:meth:`thrusts` on floats: ``(left, right)`` [N] as a tuple (the per-step path).

        Float-scalar code throughout (a few numpy scalars cost more than the physics);
        ``min``/``max`` written as comparisons that return what the builtins return.
        """
        (kv, speed_x, speed_z, protect, zone, min_rate, max_rate, deadband, max_tilt,
         flip_collective, mass, inertia, kp, kd, two_arm, top, dt) = self._k
        cx = -1.0 if cx < -1.0 else (1.0 if cx > 1.0 else cx)
        cz = -1.0 if cz < -1.0 else (1.0 if cz > 1.0 else cz)
        cw = -1.0 if cw < -1.0 else (1.0 if cw > 1.0 else cw)
        ax = kv * (speed_x * cx - vx)
        az = kv * (speed_z * cz - vz)
        turns = round(pitch / _TWO_PI)
        tilt = pitch - _TWO_PI * turns  # wrapped to (-pi, pi]
        abs_tilt = abs(tilt)
        flipping = protect and abs_tilt > zone and abs(rate) > min_rate
        if flipping:  # carry the turn through the inverted half at full rate
            rate_ref = math.copysign(max_rate, rate)
            ref = pitch + rate_ref * dt
        elif abs(cw) > deadband:  # acro: follow the commanded rate
            rate_ref = max_rate * cw
            ref = self.pitch_ref + rate_ref * dt
            # keep the reference within reach (a blocked rotation must not wind up)
            lo, hi = pitch - 1.0, pitch + 1.0
            ref = lo if ref < lo else (hi if ref > hi else ref)
        else:
            rate_ref = 0.0
            level = math.atan2(ax, G + az)
            level = -max_tilt if level < -max_tilt else (max_tilt if level > max_tilt
                                                          else level)
            ref = level + _TWO_PI * turns
        self.pitch_ref = ref
        if flipping or abs_tilt > _STEEP:
            collective = flip_collective
        else:
            cos = math.cos(tilt)
            collective = mass * (G + az) / (0.26 if 0.26 > cos else cos)  # max(cos, 0.26)
        torque = inertia * (kp * (ref - pitch) + kd * (rate_ref - rate))
        half = 0.5 * collective
        diff = torque / two_arm
        left, right = half + diff, half - diff
        return (0.0 if left < 0.0 else (top if left > top else left),
                0.0 if right < 0.0 else (top if right > top else right))


_TWO_PI = 2 * math.pi
#: Tilt beyond which the collective is the flip thrust [rad].
_STEEP = math.radians(75)
