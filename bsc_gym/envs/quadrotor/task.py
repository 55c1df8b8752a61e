"""The diamond-with-flips task: waypoints, flips, crashes, laps, the plan.

:class:`DiamondTask` implements the :class:`~bsc_gym.envs.core.Task` hooks; it reads only
``State.q``, ``State.qd`` and the ``ground_contact`` sensor, so it flies any planar
quadrotor world (the MuJoCo one, a motion-capture rig, the pure-Python fake of the tests).
The module needs no MuJoCo.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from ...validation import FloatArray, check_real
from ..core import DofSet, Plan, State, Step, World, option_count
from .reward import check_reward, reward_terms

#: The diamond (Fig. 6.5): name, x [m], z [m], pitch on arrival [rad]. A flip (+2 pi) on
#: the way from 2 to 3, an inverted flip (-2 pi) from 3 to 4, back to 1.
WAYPOINTS = (("wp1", 0.0, 0.6, 0.0), ("wp2", 0.8, 1.3, 0.0), ("wp3", 0.0, 2.0, 2 * math.pi),
             ("wp4", -0.8, 1.3, 0.0))
#: Bound of the normalized ``q, qd`` in the observation (``sin, cos``: 1).
_Q_BOUND = 1.5
OBS_LOW = np.array([-_Q_BOUND] * 6 + [-1.0, -1.0])
OBS_HIGH = np.array([_Q_BOUND] * 6 + [1.0, 1.0])
#: Named slices of the observation (published as ``env.observation_structure``).
OBSERVATION_STRUCTURE = {"q": slice(0, 3), "qd": slice(3, 6), "pitch_sin_cos": slice(6, 8)}
_N_WAYPOINTS = len(WAYPOINTS)
_TWO_PI = 2 * math.pi
#: Whole pitch turns the diamond asks for on arrival at each waypoint.
_ARRIVAL_TURNS = tuple(round(p / _TWO_PI) for *_, p in WAYPOINTS)
_UPRIGHT = math.radians(30)     #: a flip counts once back within this tilt [rad]
_CRASH_TILT = math.radians(60)  #: touching the ground tilted beyond it is a crash [rad]
_HALF_PI = math.pi / 2


@dataclass(frozen=True)
class QuadTaskConfig:
    """Task parameters (units in the names).

    Attributes:
        capture_radius_m: a waypoint is reached within this distance; reaching the one
            after it instead counts it as missed. Either way its error is the closest
            approach to it on the way.
        crash_speed_m_s: touching the ground faster than this is a crash.
        bounds_m: ``(x_max, z_max)`` beyond which the flight is lost.
        reward_progress_per_m: shaping per metre of progress toward the next waypoint.
        reward_waypoint: per waypoint reached in order.
        reward_flip: per flip completed.
        reward_crash: on a crash (negative).
        reward: ``"default"`` (the terms above) or ``"dense"`` (for learning; see
            :mod:`bsc_gym.envs.quadrotor.reward`).
    """

    capture_radius_m: float = 0.2
    crash_speed_m_s: float = 0.5
    bounds_m: tuple[float, float] = (2.5, 3.5)
    reward_progress_per_m: float = 1.0
    reward_waypoint: float = 1.0
    reward_flip: float = 2.0
    reward_crash: float = -10.0
    reward: str = "default"

    def __post_init__(self) -> None:
        check_reward(self.reward)
        check_real("capture_radius_m", self.capture_radius_m, low=0.0, low_open=True)
        check_real("crash_speed_m_s", self.crash_speed_m_s, low=0.0, low_open=True)


@dataclass
class QuadMetrics:
    """Running totals of an episode (``cycle_*`` names shared with the benchmark)."""

    completed_cycles: int = 0
    cycle_times_s: list[float] = field(default_factory=list)
    waypoint_errors_m: list[float] = field(default_factory=list)
    flips_completed: int = 0
    missed_waypoints: int = 0
    crashes: int = 0
    clipped_actions: int = 0

    def as_dict(self) -> dict[str, Any]:
        """Copy for ``info["metrics"]``."""
        return {"completed_cycles": self.completed_cycles,
                "laps_completed": self.completed_cycles,
                "cycle_times_s": list(self.cycle_times_s),
                "lap_times_s": list(self.cycle_times_s),
                "waypoint_errors_m": list(self.waypoint_errors_m),
                "flips_completed": self.flips_completed,
                "missed_waypoints": self.missed_waypoints, "crashes": self.crashes,
                "clipped_actions": self.clipped_actions}


class DiamondTask:
    """Observation, reward, events and metrics of the diamond.

    The Gymnasium-facing description is the env factory's docstring
    (:func:`~bsc_gym.envs.quadrotor.quadrotor_v0.make_acrobatics_env`).

    Args:
        config: task parameters (a :class:`QuadTaskConfig`).
    """

    reset_options = ("laps", "cycles")
    required_sensors = ("ground_contact",)
    required_capabilities: tuple[str, ...] = ()
    observation_structure = OBSERVATION_STRUCTURE

    def __init__(self, config: QuadTaskConfig | None = None) -> None:
        self.config = config if config is not None else QuadTaskConfig()
        self.points = np.array([[x, z] for _, x, z, _ in WAYPOINTS])
        self._points = self.points.tolist()  # floats for the per-step scalar code
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(OBS_LOW.astype(np.float32),
                                                OBS_HIGH.astype(np.float32), dtype=np.float32)
        self.laps_limit: int | None = None

    def bind(self, world: World) -> None:
        """The world's normalization of ``(x, z, pitch)``."""
        self.dofs: DofSet = world.dofs
        self._affine = self.dofs.affine()
        self._dt = float(world.dt)
        self.reset_episode(None, 0.0)

    def check_options(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """``laps`` (or its synonym ``cycles``): a whole number >= 1."""
        if options.get("laps") is not None and options.get("cycles") is not None:
            from ...errors import ConfigError

            raise ConfigError(f"options: give laps or cycles, not both, got {dict(options)}")
        key = "laps" if options.get("laps") is not None else "cycles"
        return {"laps": option_count(options, key, what="laps")}

    def world_options(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """Nothing: the world always starts hovering at waypoint 1."""
        return {}

    def reset(self, state: State, rng: np.random.Generator, options: Mapping[str, Any]) -> None:
        """Clear the metrics; end after ``options["laps"]`` laps when given."""
        self.reset_episode(options.get("laps"), float(state.q[2]))

    def reset_episode(self, laps: int | None, pitch: float) -> None:
        """Clear the metrics; end after ``laps`` laps if given."""
        self.laps_limit = laps
        self.totals = QuadMetrics()
        self.next = 1  # index of the waypoint sought (the flight starts at wp1)
        self._inside = False
        self._closest = math.inf
        self._lap_start = 0.0
        self._turns = self._turns_of(pitch)
        self._turns0 = self._turns
        self._dist = self._distance(np.array([0.0, 0.6]))
        self.crashed = False
        self._speed = 0.0

    def metrics(self) -> dict[str, Any]:
        """Running totals for ``info["metrics"]``."""
        return self.totals.as_dict()

    def info(self, state: State) -> dict[str, Any]:
        """No entries beyond the common ones."""
        return {}

    @staticmethod
    def _turns_of(pitch: float) -> int:
        """Whole turns of an (unwrapped) pitch, counted when near upright."""
        return int(round(pitch / (2 * math.pi)))

    def _distance(self, pos: FloatArray | list[float], k: int | None = None) -> float:
        px, pz = self._points[self.next if k is None else k]
        return math.hypot(float(pos[0]) - px, float(pos[1]) - pz)

    def observe(self, state: State) -> FloatArray:
        """``[x, z, pitch, v_x, v_z, omega]`` normalized, then ``sin, cos`` of pitch."""
        # float-scalar code, the same IEEE values as normalize/concatenate/clip/astype
        x, z, pitch = state.q.tolist()
        vx, vz, rate = state.qd.tolist()
        (m0, m1, m2), (h0, h1, h2), (r0, r1, r2) = self._affine
        b = _Q_BOUND  # clipped to OBS_LOW / OBS_HIGH
        obs = [-b if v < -b else (b if v > b else v)
               for v in ((x - m0) / h0, (z - m1) / h1, (pitch - m2) / h2, vx / r0, vz / r1,
                         rate / r2)]
        for v in (math.sin(pitch), math.cos(pitch)):
            obs.append(-1.0 if v < -1.0 else (1.0 if v > 1.0 else v))
        return np.array(obs, dtype=np.float32)

    def update(self, state: State, clipped: int) -> Step:
        """Advance events and metrics over one control period.

        Float-scalar code on locals (the same operations, in the same order, as the
        direct reading of the rules; ``min``/``max`` as the comparisons they make).
        """
        cfg, met = self.config, self.totals
        met.clipped_actions += clipped
        events: list[str] = []
        x, z, pitch = state.q.tolist()
        points = self._points
        px, pz = points[self.next]
        dist = math.hypot(x - px, z - pz)
        progress = self._dist - dist
        reached = 0.0
        radius = cfg.capture_radius_m
        after = (self.next + 1) % _N_WAYPOINTS
        if not self._inside and dist > radius:
            px, pz = points[after]
            dist_after = math.hypot(x - px, z - pz)
            if dist_after <= radius:  # at the waypoint after the one sought: that one missed
                met.waypoint_errors_m.append(self._closest)
                met.missed_waypoints += 1
                events.append("waypoint_missed")
                self.next, self._closest = after, math.inf
                dist = dist_after
        closest = self._closest
        self._closest = dist if dist < closest else closest  # min(closest, dist)
        if dist <= radius:
            if not self._inside:
                events.append("waypoint")
                reached = 1.0
                if self.next == 0:  # back at wp1: a lap
                    events.append("cycle_complete")
                    met.completed_cycles += 1
                    met.cycle_times_s.append(state.t - self._lap_start)
                    self._lap_start = state.t
            self._inside = True
        elif self._inside:  # left the waypoint: record the error, seek the next one
            met.waypoint_errors_m.append(self._closest)
            self._inside, self._closest = False, math.inf
            self.next = after
            px, pz = points[after]
            dist = math.hypot(x - px, z - pz)
        self._dist = dist
        turns = round(pitch / _TWO_PI)  # self._turns_of(pitch)
        tilt = pitch - _TWO_PI * turns
        abs_tilt = abs(tilt)
        flipped = abs(turns - self._turns) if abs_tilt < _UPRIGHT else 0
        if flipped:  # back upright, a whole turn further (either way)
            events.extend(["flip_complete"] * flipped)
            met.flips_completed += flipped
            self._turns = turns
        vx, vz, _ = state.qd.tolist()
        speed = math.hypot(vx, vz)
        previous = self._speed
        impact = previous if previous > speed else speed  # max(speed, previous): the
        self._speed = speed                               # contact may have stopped it
        bounds = cfg.bounds_m
        out = abs(x) > bounds[0] or z > bounds[1]
        hard = state.sensors["ground_contact"] and (impact > cfg.crash_speed_m_s or
                                                    abs_tilt > _CRASH_TILT)
        lost_low = z < 0.25 and abs_tilt > _HALF_PI
        crashed = False
        if (hard or lost_low or out) and not self.crashed:
            events.append("crash")
            met.crashes += 1
            self.crashed = crashed = True
        arrived = self.next if reached else None  # after a lap: 0, wp1
        terms = reward_terms(cfg, progress_m=progress, distance_m=dist, dt=self._dt,
                             reached=reached, flipped=flipped, crashed=crashed,
                             arrival_turns_ok=arrived is not None and
                             turns - self._turns0 == _ARRIVAL_TURNS[arrived])
        return Step(float(sum(terms.values())), terms, events, self.done)

    @property
    def done(self) -> bool:
        """A crash, or the requested laps."""
        return self.crashed or (self.laps_limit is not None and
                                self.totals.completed_cycles >= self.laps_limit)

    def plan(self) -> Plan:
        """The diamond's waypoints as subgoals ``(x, z, pitch)`` (human models only)."""
        q = np.array([[x, z, p] for _, x, z, p in WAYPOINTS])
        points = np.array([[x, 0.0, z] for _, x, z, _ in WAYPOINTS])
        return Plan(tuple(n for n, *_ in WAYPOINTS), q, self.dofs.normalize(q), points)
