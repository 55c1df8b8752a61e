"""Soil of the v1 excavator: undisturbed and loosened layers, fast avalanches, full FEE.

Selected by :class:`SoilConfigV1` (the v1 world uses it; v0's :mod:`.soil` is
untouched). What changes against v0:

- **Two layers and swell.** The grid keeps the soil surface ``h`` and, below it, the
  surface ``f`` of the undisturbed (in-situ, bank) soil. Soil that is cut, pushed,
  poured or that avalanches is loose: ``swell_factor`` times the volume of the bank soil
  it came from (dry sand: 1600 kg/m³ bank, ~1420 kg/m³ loose, 12 % swell; Caterpillar
  Performance Handbook, material densities). Mass = bank volume x ``density_kg_m3``
  everywhere (soil, bucket, truck, lost), so conservation stays exact up to rounding.
  The bucket holds its heaped capacity of *loose* soil.
- **Avalanches within the step.** The angle of repose is enforced with an 8-neighbour
  stencil iterated to convergence over the disturbed tiles in the same control step
  (at most ``relax_max_passes`` passes; what is left continues next step), instead of
  v0's two 4-neighbour quarter-passes per step (~5 s to settle a pour). Real dry sand
  avalanches in ~0.1 s.
- **Pours spread over the bucket mouth** (``pour_samples`` points over its footprint
  on the ground), not onto 3 x 3 cells.
- **Cut depth from the undisturbed surface**: ``f`` minus the edge height; loose soil
  over it acts as surcharge, not as depth.
- **Cutting resistance** (:class:`SoilResistance`), the decomposition of Luengo, Singh
  & Cannon (1998, IEEE/RSJ IROS, "Modeling and identification of soil-tool interaction
  in automated excavation": a reformulated FEE with penetration, surcharge from the
  accumulated soil and fill terms) and of Holz et al. (2013, "Real-time simulation of
  mining and earthmoving operations: a level set-based model", whose cutting force is
  the FEE with the surcharge of the soil heaped ahead of the tool): the closed forms
  are this model's (see the class).
- **Bulldozing**: a full bucket still cuts what its edge sweeps and pushes the surplus
  ahead of it as a loose heap (whose surcharge then loads the cut).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...validation import FloatArray, check_int, check_real
from ..lazy import Kernels
from .soil import EarthmovingEquation, G, GridSpec, SoilConfig, SoilGrid

#: :mod:`.soil_kernels_v1`, imported when the soil is first touched (cold start), run
#: as :class:`~.soil.SoilGrid` runs v0's (interpreted for the first calls, then compiled).
KERNELS_V1 = Kernels(".soil_kernels_v1", __package__, home=(__name__, "KERNELS_V1"), cache=True)

#: Interpreted kernel calls of a v1 grid (as :data:`~.soil.INTERPRETED_CALLS`): a
#: scripted first dig-and-dump cycle makes 104-106 (probe, cut, pour, relax; seeds 0-5)
#: at ~1.8 ms a step interpreted against 0.15 ms compiled, more later: the switch comes
#: early in the second cycle.
INTERPRETED_CALLS_V1 = 150

#: Tile edge [cells] of the v1 relaxation's active set (smaller than v0's 8: the
#: iterated stencil's cost follows the active cells).
TILE_V1 = 4


@dataclass(frozen=True)
class SoilConfigV1(SoilConfig):
    """v1 soil: the v0 fields (``density_kg_m3`` is now the bank density) plus these.

    Attributes:
        swell_factor: loose volume / bank volume (dry sand 1.12: Caterpillar
            Performance Handbook).
        relax_max_passes: most avalanche passes per control step.
        relax_tol_m: a pass that moves no cell by more than this has converged [m].
        relax_overrelaxation: each steep pair moves this x half its excess (1: exactly
            to the slope; > 1 over-relaxes, fewer passes).
        edge_thickness_m: frontal thickness of teeth and lip facing the soil, averaged
            over the width (estimate: 24 mm at full size; the teeth's tips and the
            lip's bevel) [m].
        side_plate_length_m: length of the bucket's side plates in the soil (the hull
            is 0.12 m) [m].
        surcharge_reach_m: loose soil this far ahead of the edge loads the failure
            wedge (~ the wedge's surface length at a few cm of cut) [m].
        bulldoze: a full bucket pushes the soil its edge sweeps ahead of it.
        push_ahead_m: the pushed soil lands within this distance ahead of the edge [m].
        pour_samples: points per side over the bucket mouth where a pour lands.
        struck_fraction: struck / heaped capacity of the bucket (ISO 7451 heaps at 1:2;
            ~0.8 for this bucket, estimate); the content above it surcharges the cut.
    """

    swell_factor: float = 1.12
    relax_max_passes: int = 40
    relax_tol_m: float = 2e-5
    relax_overrelaxation: float = 1.7
    edge_thickness_m: float = 0.002
    side_plate_length_m: float = 0.12
    surcharge_reach_m: float = 0.03
    bulldoze: bool = True
    push_ahead_m: float = 0.016
    pour_samples: int = 6
    struck_fraction: float = 0.8

    def __post_init__(self) -> None:
        super().__post_init__()
        check_real("swell_factor", self.swell_factor, low=1.0, high=2.0)
        check_int("relax_max_passes", self.relax_max_passes, low=1)
        check_real("relax_tol_m", self.relax_tol_m, low=0.0, low_open=True)
        check_real("relax_overrelaxation", self.relax_overrelaxation, low=0.5, high=1.9)
        check_real("edge_thickness_m", self.edge_thickness_m, low=0.0)
        check_real("side_plate_length_m", self.side_plate_length_m, low=0.0)
        check_real("surcharge_reach_m", self.surcharge_reach_m, low=0.0)
        check_real("push_ahead_m", self.push_ahead_m, low=0.0, low_open=True)
        check_int("pour_samples", self.pour_samples, low=1)
        check_real("struck_fraction", self.struck_fraction, low=0.0, high=1.0)
        if not isinstance(self.bulldoze, (bool, np.bool_)):
            raise ValueError(f"bulldoze: expected a bool, got {self.bulldoze!r}")

    @property
    def loose_density_kg_m3(self) -> float:
        """Density of loosened soil [kg/m³]."""
        return self.density_kg_m3 / self.swell_factor

    @property
    def capacity_kg(self) -> float:
        """Heaped bucket capacity of loose soil [kg]."""
        return self.bucket_capacity_m3 * self.loose_density_kg_m3


def bearing_factors(phi_rad: float) -> tuple[float, float]:
    """Prandtl-Reissner bearing capacity factors ``(N_q, N_c)`` for friction angle phi.

    ``N_q = exp(pi tan phi) tan²(45° + phi/2)``, ``N_c = (N_q - 1) cot phi`` (``pi + 2``
    at phi = 0). For 33°: N_q = 26.1, N_c = 38.6.
    """
    if phi_rad <= 1e-9:
        return 1.0, math.pi + 2.0
    n_q = math.exp(math.pi * math.tan(phi_rad)) * math.tan(math.pi / 4 + phi_rad / 2) ** 2
    return n_q, (n_q - 1.0) / math.tan(phi_rad)


class SoilResistance:
    """Resistance [N] to the bucket moving through the soil (v1).

    Terms, with ``w`` the bucket width, ``d`` the depth of the edge below the
    undisturbed surface, ``d_l`` the loose soil above the edge (or above the firm
    surface), ``gamma`` / ``gamma_l`` bank / loose unit weight:

    - **cutting** (FEE, McKyes 1985, as v0) on the firm wedge, with the surcharge
      ``q = q_0 + gamma_l h_ahead + gamma_l V_heap / (w L)``: the loose soil ahead of the
      edge (Holz et al. 2013's surcharge of the soil heaped ahead of the tool; Luengo et
      al. 1998's surcharge from the accumulated soil) and the part of the bucket's
      content heaped above its struck capacity, which lies over the lip and has to be
      pushed by the soil that enters; plus the loose layer's own wedge:
      ``w (gamma d² N_gamma + c d N_c + q d N_q + c_a d N_a) + w gamma_l d_l² N_gamma``;
    - **penetration** of the blunt edge (frontal thickness ``t``), a bearing-capacity
      failure under it (Luengo et al.'s penetration term, in Terzaghi's form with the
      Prandtl-Reissner factors and the overburden ``q_o = q_0 + gamma_l h_ahead``):
      ``w t (c N_c' + (gamma d + q_o) N_q')``;
    - **rising**, the edge lifts the soil over the mouth (its weight) instead: the two
      terms above give way to it in proportion to the upward part of the direction of
      travel;
    - **side friction** on the two side plates (length ``L``) buried ``d + d_l`` deep,
      at-rest earth pressure ``K_0 = 1 - sin phi``:
      ``2 L ((gamma (d + d_l)² / 2) K_0 tan delta + c_a (d + d_l))``;
    - the **fill weight** is not a term here: the content's mass rides on the bucket's
      payload body in MuJoCo and loads the arm through gravity.

    Args:
        config: soil parameters.
    """

    def __init__(self, config: SoilConfigV1) -> None:
        self.config = cfg = config
        self.fee = EarthmovingEquation(config)
        self._table = self.fee.table
        self._r0 = float(self.fee.rakes[0])
        self._inv_step = 1.0 / float(self.fee.rakes[1] - self.fee.rakes[0])
        self._n = self._table.shape[0]
        phi = math.radians(cfg.friction_angle_deg)
        self.n_q_bearing, self.n_c_bearing = bearing_factors(phi)
        self.k0_tan_delta = (1.0 - math.sin(phi)) * math.tan(
            math.radians(cfg.tool_friction_angle_deg))
        self.gamma = cfg.density_kg_m3 * G
        self.gamma_loose = cfg.loose_density_kg_m3 * G
        self.mouth_area_m2 = cfg.bucket_width_m * max(cfg.side_plate_length_m, 1e-3)
        self.struck_m3 = cfg.struck_fraction * cfg.bucket_capacity_m3

    def factors(self, rake: float) -> tuple[float, float, float, float]:
        """``(N_gamma, N_c, N_q, N_a)`` at ``rake`` [rad] (clipped to the table)."""
        x = (min(max(rake, self.fee.RAKE_MIN), self.fee.RAKE_MAX) - self._r0) * self._inv_step
        k = min(int(x), self._n - 2)
        t = x - k
        a, b = self._table[k], self._table[k + 1]
        return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]), a[3] + t * (b[3] - a[3]))

    def terms(self, depth_m: float, loose_m: float, ahead_m: float, fill_m3: float,
              rake: float, rise: float = 0.0) -> tuple[float, float, float]:
        """``(cutting, penetration, side)`` [N] for the edge's burial and the bucket.

        Args:
            depth_m: depth below the undisturbed surface.
            loose_m: loose soil above the edge (or above the firm surface).
            ahead_m: mean loose thickness ahead of the edge.
            fill_m3: loose soil in the bucket [m³].
            rake: rake angle [rad] (v0's definition).
            rise: upward component of the edge's unit direction of travel (0 for a
                horizontal or downward cut, 1 straight up): rising, the edge lifts the
                soil above it instead of failing a wedge ahead of it, so the cutting
                and penetration terms give way, in proportion, to the weight of the
                soil over the bucket's mouth.
        """
        cfg = self.config
        d, dl = max(depth_m, 0.0), max(loose_m, 0.0)
        if d <= 0.0 and dl <= 0.0:
            return 0.0, 0.0, 0.0
        w = cfg.bucket_width_m
        n_g, n_c, n_q, n_a = self.factors(rake)
        over = cfg.surcharge_pa + self.gamma_loose * max(ahead_m, 0.0)
        heap = max(fill_m3 - self.struck_m3, 0.0) * self.gamma_loose / self.mouth_area_m2
        q = over + heap
        cut = w * (self.gamma * d * d * n_g + cfg.cohesion_pa * d * n_c + q * d * n_q
                   + cfg.adhesion_pa * d * n_a) + w * self.gamma_loose * dl * dl * n_g
        pen = 0.0
        if d > 0.0:
            pen = w * cfg.edge_thickness_m * (cfg.cohesion_pa * self.n_c_bearing
                                              + (self.gamma * d + over) * self.n_q_bearing)
        up = min(max(rise, 0.0), 1.0)
        if up > 0.0:
            lift = (self.gamma * d + self.gamma_loose * dl + cfg.surcharge_pa) * \
                self.mouth_area_m2
            cut = (1.0 - up) * cut + up * lift
            pen = (1.0 - up) * pen
        buried = d + dl
        side = 2.0 * cfg.side_plate_length_m * (
            0.5 * self.gamma * buried * buried * self.k0_tan_delta + cfg.adhesion_pa * buried)
        return cut, pen, side

    def force(self, depth_m: float, loose_m: float, ahead_m: float, fill_m3: float,
              rake: float, rise: float = 0.0) -> float:
        """Total resistance [N] (the sum of :meth:`terms`)."""
        cut, pen, side = self.terms(depth_m, loose_m, ahead_m, fill_m3, rake, rise)
        return cut + pen + side


class SoilGridV1(SoilGrid):
    """Two-layer heightmap: surface ``h`` over the undisturbed surface ``f`` (v1).

    Args:
        spec: grid geometry.
        config: v1 soil parameters.
        heights: surface heights ``(ny, nx)`` [m].
        firm: undisturbed-surface heights (``<= heights``); default: all undisturbed.

    Volumes it reports (:meth:`volume_m3`, and those its methods return) are *bank*
    volumes: mass / ``density_kg_m3``.
    """

    _KERNELS = KERNELS_V1
    _INTERPRETED_CALLS = INTERPRETED_CALLS_V1

    def __init__(self, spec: GridSpec, config: SoilConfigV1,
                 heights: np.ndarray | None = None, firm: np.ndarray | None = None) -> None:
        super().__init__(spec, config, heights)
        self.config: SoilConfigV1 = config
        if firm is None:
            self.f = self.h.copy()
        else:
            f = np.array(firm, dtype=np.float64)
            if f.shape != self.h.shape:
                raise ValueError(f"firm: expected shape {self.h.shape}, got {f.shape}")
            if not np.all(np.isfinite(f)) or np.any(f < spec.floor_z_m - 1e-12) or \
                    np.any(f > self.h + 1e-12):
                raise ValueError("firm: expected finite heights between the container floor "
                                 "and the surface heights")
            self.f = np.minimum(f, self.h)
        self.swell = float(config.swell_factor)
        self.tile = TILE_V1
        self.tiles = np.zeros((-(-spec.ny // TILE_V1), -(-spec.nx // TILE_V1)), dtype=bool)
        self.tan_repose = math.tan(math.radians(config.repose_angle_deg))
        self.passes = 0  # avalanche passes of the last relax() call
        #: Whether a soil kernel has run, interpreted or compiled.
        self.kernels_used = False
        self._truck = np.zeros(4)
        self._vec = np.zeros((6, 2))

    # -------------------------------------------------------------- bookkeeping
    def volume_m3(self) -> float:
        """Bank volume of the soil above the floor [m³] (mass / bank density).

        Cached until the heights change (:attr:`version`).
        """
        if self._volume_key != self.version:
            s = self.spec
            f_sum, h_sum = float(self.f.sum()), float(self.h.sum())
            self._volume = ((f_sum - s.floor_z_m * self.f.size) + (h_sum - f_sum) /
                            self.swell) * s.cell_area_m2
            self._volume_key = self.version
        return self._volume

    def loose_m3(self) -> float:
        """Geometric volume of the loose layer [m³]."""
        return float((self.h - self.f).sum()) * self.spec.cell_area_m2

    def _mark(self, r0: int, r1: int, c0: int, c1: int) -> None:
        s = self.spec
        r0, r1, c0, c1 = max(r0, 0), min(r1, s.ny), max(c0, 0), min(c1, s.nx)
        if r0 >= r1 or c0 >= c1:
            return
        t = self.tile
        self.tiles[r0 // t: (r1 - 1) // t + 1, c0 // t: (c1 - 1) // t + 1] = True
        self.version += 1

    # -------------------------------------------------------------- the edge
    def probe(self, center: FloatArray, lateral: FloatArray, forward: FloatArray,
              reach_cells: int = 2, ahead_m: float | None = None) -> tuple[float, float, float]:
        """``(firm depth, total depth, loose ahead)`` [m] of the edge at ``center``.

        Firm depth is measured from the undisturbed surface, total depth from the
        surface (both the largest over the edge's footprint widened by ``reach_cells``,
        as v0's ``depth_at``); loose ahead is the mean loose thickness within
        ``ahead_m`` (default ``surcharge_reach_m``) ahead along the unit horizontal
        ``forward`` (zero vector: none).
        """
        ahead = self.config.surcharge_reach_m if ahead_m is None else ahead_m
        cell = max(self.spec.dx_m, self.spec.dy_m)
        extra = max(reach_cells + 1, int(math.ceil(ahead / cell)) + 1)
        r0, r1, c0, c1 = self._edge_window(center, center, extra)
        if r0 >= r1 or c0 >= c1:
            return 0.0, 0.0, 0.0
        reach = (reach_cells + 0.5) * cell
        self.kernels_used = True
        firm, total, loose = self.kernels().probe_edge(
            self.h, self.f, self.x, self.y, r0, r1, c0, c1, center, lateral, forward,
            0.5 * self.config.bucket_width_m, reach, ahead)
        return float(firm), float(total), float(loose)

    def depth_at(self, center: FloatArray, lateral: FloatArray, reach_cells: int = 2) -> float:
        """Depth [m] of the edge below the *undisturbed* surface (v1's cut depth)."""
        return self.probe(center, lateral, np.zeros(2), reach_cells, 0.0)[0]

    def cut_push(self, center0: FloatArray, center1: FloatArray, lateral: FloatArray,
                 room_m3: float, forward: FloatArray) -> tuple[float, float]:
        """Cut the cells the edge swept; returns ``(into the bucket, pushed ahead)``.

        Both in bank m³; at most ``room_m3`` (bank) goes into the bucket. With
        ``bulldoze`` on, the surplus is pushed ahead along the unit horizontal
        ``forward`` (see :func:`~.soil_kernels_v1.cut_v1`).
        """
        if self._above_soil(float(center0[2]), float(center1[2])):
            return 0.0, 0.0  # swept over no soil: what cut_v1 returns, without it
        cfg, s = self.config, self.spec
        cell = max(s.dx_m, s.dy_m)
        margin = 1 + int(math.ceil(cfg.push_ahead_m / cell))
        r0, r1, c0, c1 = self._edge_window(center0, center1, margin)
        if r0 >= r1 or c0 >= c1:
            return 0.0, 0.0
        push = bool(cfg.bulldoze) and float(forward[0] ** 2 + forward[1] ** 2) > 0.25
        self.kernels_used = True
        take, pushed = self.kernels().cut_v1(
            self.h, self.f, self.x, self.y, r0, r1, c0, c1, center0, center1, lateral,
            0.5 * cfg.bucket_width_m, 0.5 * cell, s.floor_z_m, max(room_m3, 0.0),
            s.cell_area_m2, self.swell, forward, cfg.push_ahead_m, push)
        if take > 0.0 or pushed > 0.0:
            self._mark(r0, r1, c0, c1)
        return float(take), float(pushed)

    def cut(self, center0: FloatArray, center1: FloatArray, lateral: FloatArray,
            room_m3: float) -> float:
        """v0's signature: cut without pushing; returns the bank m³ taken."""
        return self.cut_push(center0, center1, lateral, room_m3, np.zeros(2))[0]

    # -------------------------------------------------------------- pour and relax
    def pour(self, center_xy: FloatArray, length_xy: FloatArray, width_xy: FloatArray,
             volume_m3: float, truck_box: tuple[float, float, float, float]
             ) -> tuple[float, float, float]:
        """Drop ``volume_m3`` (bank) over the mouth footprint; ``(truck, trench, lost)``.

        The footprint is the parallelogram ``center + a length + b width`` (``a, b`` in
        (-1/2, 1/2)); each of ``pour_samples²`` points takes an equal share and lands in
        the truck box, on its nearest grid cell (as loose soil) or outside both (lost).
        """
        if volume_m3 <= 0.0:
            return 0.0, 0.0, 0.0
        cfg, s = self.config, self.spec
        n = cfg.pour_samples
        share = volume_m3 / (n * n)
        each = share * self.swell / s.cell_area_m2
        self._truck[:] = truck_box
        self.kernels_used = True
        n_truck, n_grid, r_lo, r_hi, c_lo, c_hi = self.kernels().pour_samples(
            self.h, s.x0_m, s.y0_m, s.dx_m, s.dy_m, np.ascontiguousarray(center_xy[:2]),
            np.ascontiguousarray(length_xy[:2]), np.ascontiguousarray(width_xy[:2]), n,
            each, self._truck)
        if n_grid > 0:
            self._mark(r_lo, r_hi + 1, c_lo, c_hi + 1)
        to_truck = share * n_truck
        to_trench = share * n_grid
        return to_truck, to_trench, volume_m3 - to_truck - to_trench

    def deposit(self, x: float, y: float, volume_m3: float) -> float:
        """v0's signature: pour ``volume_m3`` (bank) over one cell's footprint."""
        s = self.spec
        _, landed, _ = self.pour(np.array([x, y]), np.array([s.dx_m, 0.0]),
                                 np.array([0.0, s.dy_m]), volume_m3, (1.0, -1.0, 1.0, -1.0))
        return landed

    def relax(self, extra: tuple[int, int, int, int] | None = None) -> None:
        """Avalanche the unsettled tiles (plus ``extra``) to the repose angle.

        Iterated to convergence within the call, up to ``relax_max_passes``.
        """
        if extra is not None:
            self._mark(*extra)
        self.cells_relaxed = 0
        self.passes = 0
        if not self.tiles.any():
            return
        s, cfg = self.spec, self.config
        self.kernels_used = True
        passes, visited = self.kernels().relax8(
            self.h, self.f, self.tiles, self.tile, s.dx_m, s.dy_m, self.tan_repose, self.swell,
            s.floor_z_m, cfg.relax_max_passes, cfg.relax_tol_m, cfg.relax_overrelaxation)
        self.passes = int(passes)
        self.cells_relaxed = int(visited)
        self.version += 1

    def max_slope_deg(self, window: tuple[int, int, int, int] | None = None) -> float:
        """Steepest slope [deg] between 8-neighbours (over ``window`` rows/cols, or all)."""
        h = self.h if window is None else self.h[window[0]:window[1], window[2]:window[3]]
        s = self.spec
        diag = math.hypot(s.dx_m, s.dy_m)
        slopes = [np.abs(np.diff(h, axis=1)).max(initial=0.0) / s.dx_m,
                  np.abs(np.diff(h, axis=0)).max(initial=0.0) / s.dy_m,
                  np.abs(h[1:, 1:] - h[:-1, :-1]).max(initial=0.0) / diag,
                  np.abs(h[1:, :-1] - h[:-1, 1:]).max(initial=0.0) / diag]
        return math.degrees(math.atan(max(slopes)))

    def state(self) -> dict[str, Any]:
        """Copies of both layers."""
        return {"heights_m": self.h.copy(), "firm_m": self.f.copy()}
