"""The trench-and-load task: observation, reward, events, cycle metrics, ground-truth plan."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...shared_control._checks import FloatArray, check_real
from ..core import DofSet, State
from .kinematics import ArmGeometry
from .soil import SoilGrid

#: Names of the plan's subgoals, in the order of one cycle.
SUBGOALS = ("ready", "penetrate", "drag_end", "curl_lift", "swing_truck", "dump", "swing_back")
PROFILE_BINS = 8
#: Bounds of the observation (see the env's docstring).
OBS_LOW = np.array([-1.1] * 4 + [-3.0] * 4 + [0.0] + [-0.5] * PROFILE_BINS)
OBS_HIGH = np.array([1.1] * 4 + [3.0] * 4 + [1.5] + [1.5] * PROFILE_BINS)


@dataclass(frozen=True)
class TaskConfig:
    """Task parameters (units in the names).

    Attributes:
        dump_quiet_s: a dump ends after this long without flow into the truck.
        min_cycle_kg: a dump counts as a cycle when it delivered at least this much.
        reward_delivery_per_kg: reward per kg that lands in the truck.
        reward_fill_per_kg: potential-based shaping on the bucket content.
        reward_loss_per_kg: penalty per kg lost outside both containers.
        reward_stall_per_s: penalty per second and stalled axis.
        pen_radius_m: where the plan penetrates (swing-plane radius).
        drag_radius_m: where the plan's drag ends.
        cut_depth_m: how deep below the local surface the plan cuts.
        truck_swing_rad: swing angle of the truck.
    """

    dump_quiet_s: float = 0.5
    min_cycle_kg: float = 0.02
    reward_delivery_per_kg: float = 10.0
    reward_fill_per_kg: float = 1.0
    reward_loss_per_kg: float = 10.0
    reward_stall_per_s: float = 0.2
    pen_radius_m: float = 0.62
    drag_radius_m: float = 0.40
    cut_depth_m: float = 0.04
    truck_swing_rad: float = math.pi / 2

    def __post_init__(self) -> None:
        check_real("dump_quiet_s", self.dump_quiet_s, low=0.0, low_open=True)
        check_real("min_cycle_kg", self.min_cycle_kg, low=0.0)
        for name in ("reward_delivery_per_kg", "reward_fill_per_kg", "reward_loss_per_kg",
                     "reward_stall_per_s"):
            check_real(name, getattr(self, name), low=0.0)
        check_real("cut_depth_m", self.cut_depth_m, low=0.0, high=0.1)


@dataclass(frozen=True)
class Plan:
    """The task's ground-truth subgoal sequence (for human models only).

    Attributes:
        names: subgoal names (:data:`SUBGOALS`).
        q: ``(7, 4)`` joint configurations [rad].
        q_norm: the same, normalized to [-1, 1] (the subgoal space of ``info["q"]``).
        tip: ``(7, 3)`` cutting-edge positions [m].
    """

    names: tuple[str, ...]
    q: FloatArray
    q_norm: FloatArray
    tip: FloatArray


@dataclass
class Metrics:
    """Running totals of an episode."""

    truck_load_kg: float = 0.0
    completed_cycles: int = 0
    cycle_times_s: list[float] = field(default_factory=list)
    mass_per_cycle_kg: list[float] = field(default_factory=list)
    lost_kg: float = 0.0
    redeposited_kg: float = 0.0
    bucket_kg: float = 0.0
    clipped_actions: int = 0
    stall_time_s: float = 0.0
    mass_error_kg: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        """Copy for ``info["metrics"]``."""
        return {
            "truck_load_kg": self.truck_load_kg,
            "completed_cycles": self.completed_cycles,
            "cycle_times_s": list(self.cycle_times_s),
            "mass_per_cycle_kg": list(self.mass_per_cycle_kg),
            "lost_kg": self.lost_kg,
            "redeposited_kg": self.redeposited_kg,
            "bucket_kg": self.bucket_kg,
            "clipped_actions": self.clipped_actions,
            "stall_time_s": self.stall_time_s,
            "mass_error_kg": self.mass_error_kg,
        }


class TrenchLoadTask:
    """Turns world states into observations, rewards, events and metrics.

    Args:
        dofs: the world's DOF normalization.
        geometry: arm geometry (for the plan).
        container_depth_m: trench container depth (normalizes the profile).
        config: task parameters.
    """

    def __init__(self, dofs: DofSet, geometry: ArmGeometry, container_depth_m: float,
                 config: TaskConfig | None = None) -> None:
        self.dofs = dofs
        self.geometry = geometry
        self.depth = container_depth_m
        self.config = config if config is not None else TaskConfig()
        self.cycles_limit: int | None = None
        self.reset_episode(None)

    def reset_episode(self, cycles: int | None) -> None:
        """Clear the metrics; end the episode after ``cycles`` cycles if given."""
        self.cycles_limit = cycles
        self.metrics = Metrics()
        self._last_cycle_end = 0.0
        self._dumping = False
        self._dump_kg = 0.0
        self._quiet = 0.0
        self._last_flow_t = 0.0
        self._cutting = False
        self._spilling = False
        self._stalled = np.zeros(4, dtype=bool)
        self._bucket_kg = 0.0
        self._lost_kg = 0.0

    # -------------------------------------------------------------- observation
    def observation(self, state: State, soil: SoilGrid) -> FloatArray:
        """``[q_norm (4), qd_norm (4), fill (1), trench depth profile (8)]`` (float32)."""
        profile = soil.profile(PROFILE_BINS, 0.5 * soil.config.bucket_width_m)
        obs = np.concatenate([self.dofs.normalize(state.q), self.dofs.normalize_rate(state.qd),
                              (state.sensors["fill"],), profile * (-1.0 / self.depth)])
        return np.clip(obs, OBS_LOW, OBS_HIGH).astype(np.float32)

    # -------------------------------------------------------------- step bookkeeping
    def update(self, state: State, dt: float) -> tuple[float, dict[str, float], list[str]]:
        """Advance events and metrics; return ``(reward, reward terms, events)``."""
        cfg, s, met = self.config, state.sensors, self.metrics
        events: list[str] = []
        cutting = s["cut_kg"] > 0.0
        if cutting and not self._cutting:
            events.append("dig")
        self._cutting = cutting
        spilling = s["to_trench_kg"] + s["to_lost_kg"] > 0.0
        if spilling and not self._spilling:
            events.append("spill")
        self._spilling = spilling
        stalled = np.asarray(s["stalled"], dtype=bool)
        if np.any(stalled & ~self._stalled):
            events.append("stall")
        self._stalled = stalled

        if s["to_truck_kg"] > 0.0:
            if not self._dumping:
                events.append("dump")
                self._dumping, self._dump_kg = True, 0.0
            self._dump_kg += s["to_truck_kg"]
            self._quiet = 0.0
            self._last_flow_t = state.t
        elif self._dumping:
            self._quiet += dt
            if self._quiet >= cfg.dump_quiet_s or s["bucket_kg"] <= 0.0:
                self._dumping = False
                if self._dump_kg >= cfg.min_cycle_kg:
                    events.append("cycle_complete")
                    met.completed_cycles += 1
                    met.cycle_times_s.append(self._last_flow_t - self._last_cycle_end)
                    met.mass_per_cycle_kg.append(self._dump_kg)
                    self._last_cycle_end = self._last_flow_t

        delivered = s["to_truck_kg"]
        lost = s["to_lost_kg"]
        terms = {
            "reward_delivery": cfg.reward_delivery_per_kg * delivered,
            "reward_fill": cfg.reward_fill_per_kg * (s["bucket_kg"] - self._bucket_kg),
            "reward_loss": -cfg.reward_loss_per_kg * lost,
            "reward_stall": -cfg.reward_stall_per_s * dt * float(stalled.sum()),
        }
        self._bucket_kg = s["bucket_kg"]
        met.truck_load_kg = s["truck_kg"]
        met.lost_kg = s["lost_kg"]
        met.redeposited_kg += s["to_trench_kg"]
        met.bucket_kg = s["bucket_kg"]
        met.stall_time_s += dt * float(stalled.any())
        met.mass_error_kg = (s["soil_kg"] + s["bucket_kg"] + s["truck_kg"] + s["lost_kg"]
                             - s["total_kg"])
        return float(sum(terms.values())), terms, events

    @property
    def done(self) -> bool:
        """Whether the requested number of cycles is complete."""
        return self.cycles_limit is not None and \
            self.metrics.completed_cycles >= self.cycles_limit

    # -------------------------------------------------------------- the plan
    def plan(self, soil: SoilGrid) -> Plan:
        """Ground-truth subgoals for the current soil (human models only).

        Penetration and drag-end depths follow the soil surface under the edge, so the
        subgoals deepen as the trench does.
        """
        cfg, geo = self.config, self.geometry
        floor = soil.spec.floor_z_m + 0.012

        def surface(radius: float) -> float:
            cols = np.abs(soil.x - radius) <= 0.02
            rows = np.abs(soil.y) <= 0.5 * soil.config.bucket_width_m
            return float(soil.h[np.ix_(rows, cols)].mean())

        z_pen = max(surface(cfg.pen_radius_m) - cfg.cut_depth_m, floor)
        z_drag = max(surface(cfg.drag_radius_m) - cfg.cut_depth_m, floor)
        ready_z = max(surface(cfg.pen_radius_m), 0.0) + 0.06
        sw = cfg.truck_swing_rad
        poses = [
            (cfg.pen_radius_m, ready_z, -1.1, 0.0),       # ready above the trench
            (cfg.pen_radius_m, z_pen, -1.1, 0.0),         # penetrate
            (cfg.drag_radius_m, z_drag, -2.0, 0.0),       # drag / scoop end
            (0.42, 0.20, -2.9, 0.0),                      # curl and lift
            (0.42, 0.20, -2.9, sw),                       # swing to the truck
            (0.52, 0.24, -0.35, sw),                      # dump
            (0.52, 0.24, -0.35, 0.0),                     # swing back
        ]
        q = np.array([geo.inverse(r, z, phi, s) for r, z, phi, s in poses])
        q = np.clip(q, self.dofs.low, self.dofs.high)
        tips = np.array([geo.tip(qi) for qi in q])
        return Plan(SUBGOALS, q, self.dofs.normalize(q), tips)
