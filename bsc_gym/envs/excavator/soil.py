"""Soil model of the trench container: a heightmap that a bucket cuts, fills and relaxes.

Pure numpy, independent of MuJoCo, so that it can be tested alone. Heights live on the
vertices of MuJoCo's hfield (row 0 at -y, column 0 at -x); each vertex stands for a
cell of ``dx * dy``. Mass is bulk volume times ``density_kg_m3`` everywhere (soil,
bucket, truck, lost), so conservation is exact up to rounding.

Parameters (SoilConfig defaults: dry sand, as in the dissertation's rig):
- bulk density 1600 kg/m³ (dry sand 1500-1700, docs/method.md §7);
- internal friction angle 33°, soil-tool friction 22° (dry sand 30-35° / 20-25°);
- cohesion 0 Pa, adhesion 0 Pa (dry sand; a cohesive soil of 1-5 kPa is a config
  away and is what stalls a 1/12 machine, docs/method.md §7);
- angle of repose 34° (dry sand 30-35°);
- bucket: width 0.095 m, heaped capacity 0.6 L (1/12 of a 1.0-1.2 m³ bucket: 0.58-0.69 L);
- retention: full up to 100° between the bucket's mouth normal and the vertical, empty
  at 150°, pouring at most 1.5 L/s.

Digging resistance is the Fundamental Earthmoving Equation in the Reece/McKyes form,
``F = w (gamma d² N_gamma + c d N_c + q d N_q + c_a d N_a)`` with the N factors of a wide
blade at rake angle ``beta`` and failure-plane angle ``rho`` (McKyes 1985, Soil Cutting
and Tillage, ch. 4), ``rho`` chosen to minimise each factor.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ... import numerics as nx
from ...validation import FloatArray, check_int, check_real
from ..lazy import InterpretedFirst, Kernels
from . import soil_params as layout

G = 9.81  # [m/s²]
#: A cell whose height moved less than this in a relaxation call has settled [m]; the
#: region being relaxed shrinks to the cells that still move.
SETTLED_M = 1e-5
#: Edge of the square tiles [cells] that track where the soil is unsettled.
TILE = 8
#: Margin [m] below the lower end of an edge's move that the soil must stay under for
#: the move to cut nothing without asking the kernel: the edge height the cut
#: interpolates (:func:`~.soil_kernels.cut_swept`) undershoots the lower end by rounding
#: only (~1e-16 m), far less than this.
ABOVE_SOIL_M = 1e-9

#: :mod:`.soil_kernels`: its plain functions, and the same compiled by numba on first use.
KERNELS = Kernels(".soil_kernels", __package__, home=(__name__, "KERNELS"), cache=True)

#: Kernel calls a v0 grid makes interpreted (the kernels' own source, the same floats)
#: before it switches to the compiled kernels, unless the process has them already. A
#: scripted first dig-and-dump cycle makes 246-258 (seeds 0-5; one a step while the soil
#: is touched) and costs ~0.35 s CPU interpreted, against ~3.5 s of compilation on an
#: empty numba cache and ~0.5 s of numba's import and cache loads on a warm one
#: (``benchmarks/cold_start.py``). Interpreted calls cost more as the trench grows (1.4
#: ms a step in the first cycle, 2.4 ms in the second, 0.14 ms compiled), so the budget
#: is about one cycle: the switch comes early in the second.
INTERPRETED_CALLS = 300


def compiled() -> Any:
    """:mod:`.soil_kernels` compiled: numba imported now, each kernel compiled on its first call.

    A grid calls them once it has made :data:`INTERPRETED_CALLS` interpreted calls (or
    once any grid of the process has); a grid whose soil is never touched (the bucket
    above it, nothing poured, nothing unsettled) calls no kernel at all.
    """
    return KERNELS.compiled()


@dataclass(frozen=True)
class SoilConfig:
    """Soil and bucket parameters (units in the names)."""

    density_kg_m3: float = 1600.0
    friction_angle_deg: float = 33.0
    tool_friction_angle_deg: float = 22.0
    cohesion_pa: float = 0.0
    adhesion_pa: float = 0.0
    surcharge_pa: float = 0.0
    repose_angle_deg: float = 34.0
    bucket_width_m: float = 0.095
    bucket_capacity_m3: float = 0.6e-3
    retention_angle_deg: float = 100.0
    empty_angle_deg: float = 150.0
    pour_rate_m3_s: float = 1.5e-3
    relax_passes: int = 2

    def __post_init__(self) -> None:
        check_real("density_kg_m3", self.density_kg_m3, low=0.0, low_open=True)
        check_real("friction_angle_deg", self.friction_angle_deg, low=0.0, high=60.0)
        check_real("tool_friction_angle_deg", self.tool_friction_angle_deg, low=0.0, high=60.0)
        check_real("cohesion_pa", self.cohesion_pa, low=0.0)
        check_real("adhesion_pa", self.adhesion_pa, low=0.0)
        check_real("surcharge_pa", self.surcharge_pa, low=0.0)
        check_real("repose_angle_deg", self.repose_angle_deg, low=5.0, high=80.0)
        check_real("bucket_width_m", self.bucket_width_m, low=0.0, low_open=True)
        check_real("bucket_capacity_m3", self.bucket_capacity_m3, low=0.0, low_open=True)
        check_real("retention_angle_deg", self.retention_angle_deg, low=0.0, high=180.0)
        check_real("empty_angle_deg", self.empty_angle_deg, low=self.retention_angle_deg,
                   high=180.0, low_open=True)
        check_real("pour_rate_m3_s", self.pour_rate_m3_s, low=0.0, low_open=True)
        check_int("relax_passes", self.relax_passes, low=0)

    @property
    def capacity_kg(self) -> float:
        """Heaped bucket capacity [kg]."""
        return self.bucket_capacity_m3 * self.density_kg_m3


def retained_volume_m3(mouth_angle_rad: float, config: SoilConfig) -> float:
    """Volume the bucket holds with its mouth normal at ``mouth_angle_rad`` from vertical.

    Full heaped capacity up to the retention angle, none from the empty angle, linear in
    between.
    """
    a = math.degrees(mouth_angle_rad)
    lo, hi = config.retention_angle_deg, config.empty_angle_deg
    frac = 1.0 if a <= lo else 0.0 if a >= hi else (hi - a) / (hi - lo)
    return frac * config.bucket_capacity_m3


# ------------------------------------------------------------------ earthmoving equation


def mckyes_factors(rake: float, rho: FloatArray, phi: float, delta: float) -> tuple[
    FloatArray, FloatArray, FloatArray, FloatArray
]:
    """N_gamma, N_c, N_q, N_a of a wide blade (McKyes 1985) for failure angles ``rho``.

    Angles in radians; entries where the mechanism is not admissible are ``inf``.
    """
    den = math.cos(rake + delta) + math.sin(rake + delta) / nx.tan(rho + phi)
    cot_b, cot_r = 1.0 / math.tan(rake), 1.0 / nx.tan(rho)
    ok = den > 1e-9
    with np.errstate(divide="ignore", invalid="ignore"):
        n_gamma = np.where(ok, (cot_b + cot_r) / (2.0 * den), np.inf)
        n_c = np.where(ok, (1.0 + cot_r / nx.tan(rho + phi)) / den, np.inf)
        n_q = np.where(ok, (cot_b + cot_r) / den, np.inf)
        n_a = np.where(ok, (1.0 - cot_b / nx.tan(rho + phi)) / den, np.inf)
    return n_gamma, n_c, n_q, n_a


class EarthmovingEquation:
    """Fundamental Earthmoving Equation with factors tabulated over the rake angle.

    The rake angle is clipped to [15°, 100°]; beyond it the wide-blade mechanism does
    not describe a bucket (its factors diverge as the blade turns its back to the soil).
    """

    RAKE_MIN = math.radians(15.0)
    RAKE_MAX = math.radians(100.0)

    def __init__(self, config: SoilConfig) -> None:
        self.config = config
        phi = math.radians(config.friction_angle_deg)
        delta = math.radians(config.tool_friction_angle_deg)
        self.rakes = np.radians(np.arange(15.0, 100.25, 0.5))
        rho = np.radians(np.arange(1.0, 89.5, 0.25))
        table = np.empty((self.rakes.size, 4))
        for i, rake in enumerate(self.rakes):
            factors = mckyes_factors(float(rake), rho, phi, delta)
            positive = [np.where(f > 0, f, np.inf) for f in factors]
            table[i] = [float(np.min(f)) if np.isfinite(np.min(f)) else 0.0 for f in positive]
        table[:, 3] = np.where(np.isfinite(table[:, 3]), table[:, 3], 0.0)
        self.table = table
        self.gamma = config.density_kg_m3 * G  # unit weight [N/m³]
        self._xp = [float(r) for r in self.rakes]
        self._fp = [tuple(float(v) for v in row) for row in table]

    def factors(self, rake: float) -> FloatArray:
        """Interpolated ``(N_gamma, N_c, N_q, N_a)`` at ``rake`` [rad]."""
        return np.array(self._factors(rake))

    def _factors(self, rake: float) -> tuple[float, float, float, float]:
        """:meth:`factors` as floats: ``np.interp``'s arithmetic on scalars.

        The rake is clipped into the table, so it is never outside it; within it,
        ``slope * (r - x_j) + y_j`` with ``slope = (y_{j+1} - y_j) / (x_{j+1} - x_j)``
        over the interval with ``x_j <= r < x_{j+1}``, and the node's value at a node (or
        the last one), as numpy's C loop computes it (bit-identical; tested).
        """
        r = min(max(rake, self.RAKE_MIN), self.RAKE_MAX)
        xp, fp = self._xp, self._fp
        j = bisect.bisect_right(xp, r) - 1
        if j >= len(xp) - 1 or xp[j] == r:
            return fp[j]  # type: ignore[return-value]
        x0, x1 = xp[j], xp[j + 1]
        lo, hi = fp[j], fp[j + 1]
        out = []
        for k in range(4):
            slope = (hi[k] - lo[k]) / (x1 - x0)
            v = slope * (r - x0) + lo[k]
            if v != v:  # nan one way: numpy tries the other end
                v = slope * (r - x1) + hi[k]
                if v != v and lo[k] == hi[k]:
                    v = lo[k]
            out.append(v)
        return out[0], out[1], out[2], out[3]

    def force(self, depth_m: float, rake: float, width_m: float | None = None) -> float:
        """Cutting resistance [N] at cut depth ``depth_m`` and rake angle ``rake`` [rad]."""
        if depth_m <= 0.0:
            return 0.0
        cfg = self.config
        w = cfg.bucket_width_m if width_m is None else width_m
        n_g, n_c, n_q, n_a = self._factors(rake)
        d = depth_m
        return w * (self.gamma * d * d * n_g + cfg.cohesion_pa * d * n_c
                    + cfg.surcharge_pa * d * n_q + cfg.adhesion_pa * d * n_a)


# ------------------------------------------------------------------ the heightmap


@dataclass(frozen=True)
class GridSpec:
    """Geometry of the soil grid.

    Attributes:
        x0_m: x of column 0 (the -x edge).
        y0_m: y of row 0 (the -y edge).
        dx_m: column spacing.
        dy_m: row spacing.
        nx: columns.
        ny: rows.
        floor_z_m: container floor height; soil never goes below it.
        top_z_m: highest height the hfield can draw (``floor + size[2]``).
    """

    x0_m: float
    y0_m: float
    dx_m: float
    dy_m: float
    nx: int
    ny: int
    floor_z_m: float
    top_z_m: float

    @property
    def cell_area_m2(self) -> float:
        """Area that one vertex stands for."""
        return self.dx_m * self.dy_m

    def contains_xy(self, x: float, y: float) -> bool:
        """Whether ``(x, y)`` lies over the grid."""
        return (self.x0_m - 0.5 * self.dx_m <= x <= self.x0_m + (self.nx - 0.5) * self.dx_m
                and self.y0_m - 0.5 * self.dy_m <= y <= self.y0_m + (self.ny - 0.5) * self.dy_m)


class SoilGrid:
    """Heights ``(ny, nx)`` [m] of the soil surface over the trench container.

    Args:
        spec: grid geometry.
        config: soil parameters.
        heights: initial heights; default flat at ``top`` of a full container (z = 0).
    """

    #: The kernel module this grid calls (:attr:`kernels` runs it), and its budget of
    #: interpreted calls.
    _KERNELS = KERNELS
    _INTERPRETED_CALLS = INTERPRETED_CALLS

    def __init__(self, spec: GridSpec, config: SoilConfig,
                 heights: np.ndarray | None = None) -> None:
        self.spec = spec
        self.config = config
        if heights is None:
            heights = np.zeros((spec.ny, spec.nx))
        heights = np.array(heights, dtype=np.float64)
        if heights.shape != (spec.ny, spec.nx):
            raise ValueError(
                f"heights: expected shape ({spec.ny}, {spec.nx}), got {heights.shape}")
        if not np.all(np.isfinite(heights)) or np.any(heights < spec.floor_z_m - 1e-12):
            raise ValueError("heights: expected finite heights at or above the container floor")
        self.h = heights
        self.x = spec.x0_m + spec.dx_m * np.arange(spec.nx)
        self.y = spec.y0_m + spec.dy_m * np.arange(spec.ny)
        self.max_step_x = spec.dx_m * math.tan(math.radians(config.repose_angle_deg))
        self.max_step_y = spec.dy_m * math.tan(math.radians(config.repose_angle_deg))
        ty, tx = -(-spec.ny // TILE), -(-spec.nx // TILE)
        self.tiles = np.zeros((ty, tx), dtype=bool)  # where heights may be unsettled
        self._moved = np.zeros((ty, tx), dtype=bool)  # scratch of the kernels
        self._scratch = np.zeros((spec.ny, spec.nx))
        self.cells_relaxed = 0  # cells the last relax() call visited
        #: The kernels to call (interpreted for the first calls, then compiled).
        self.kernels = InterpretedFirst(self._KERNELS, self._INTERPRETED_CALLS)
        #: Bumped whenever the heights change (and only then): render re-uploads, the
        #: profile and the volume are cached on it. Heights change only through the
        #: methods below.
        self.version = 0
        self._volume_key = -1
        self._volume = 0.0
        self._top_key = -1
        self._top = 0.0
        self._top_seen = self.version  # a fresh grid takes its maximum at once
        g = np.zeros(layout.N_PARAMS)
        cell = max(spec.dx_m, spec.dy_m)
        g[layout.G_X0], g[layout.G_Y0] = spec.x0_m, spec.y0_m
        g[layout.G_DX], g[layout.G_DY] = spec.dx_m, spec.dy_m
        g[layout.G_FLOOR] = spec.floor_z_m
        g[layout.G_HALF_W] = 0.5 * config.bucket_width_m
        g[layout.G_HALF_CELL] = 0.5 * cell
        g[layout.G_AREA] = spec.cell_area_m2
        g[layout.G_PAD_CUT] = 0.5 * config.bucket_width_m + 1 * cell  # _edge_window(.., 1)
        g[layout.G_MAX_X], g[layout.G_MAX_Y] = self.max_step_x, self.max_step_y
        g[layout.G_TOL] = SETTLED_M
        g[layout.G_X_LO] = spec.x0_m - 0.5 * spec.dx_m  # contains_xy's bounds
        g[layout.G_X_HI] = spec.x0_m + (spec.nx - 0.5) * spec.dx_m
        g[layout.G_Y_LO] = spec.y0_m - 0.5 * spec.dy_m
        g[layout.G_Y_HI] = spec.y0_m + (spec.ny - 0.5) * spec.dy_m
        #: Grid and soil constants for the compiled per-step kernels (``soil_params.G_*``).
        self.params = g
        self._profile_key: tuple[int, int, float] | None = None
        self._profile = np.zeros(0)
        self._profile_layout: dict[tuple[int, float], tuple[int, int, Any, Any, bool]] = {}

    # -------------------------------------------------------------- bookkeeping
    def volume_m3(self) -> float:
        """Soil volume above the floor (cached until the heights change)."""
        if self._volume_key != self.version:
            self._volume = float((self.h - self.spec.floor_z_m).sum() * self.spec.cell_area_m2)
            self._volume_key = self.version
        return self._volume

    def mass_kg(self) -> float:
        """Soil mass in the container."""
        return self.volume_m3() * self.config.density_kg_m3

    def top_m(self) -> float:
        """Highest soil height [m] (cached until the heights change)."""
        if self._top_key != self.version:
            self._top = float(self.h.max())
            self._top_key = self.version
        return self._top

    def _known_top(self) -> float:
        """:meth:`top_m` where it is cheap to keep, else ``inf`` (an upper bound too).

        For :meth:`depth_at`, called once a step: the maximum is taken on a fresh grid
        and once the heights have stayed unchanged since the previous call (the bucket
        in the air, the soil settled), not on every step of a dig that changes them
        (where the kernels run anyway).
        """
        if self._top_key == self.version:
            return self._top
        if self._top_seen == self.version:
            return self.top_m()
        self._top_seen = self.version
        return math.inf

    def above_soil(self, z: float) -> bool:
        """Whether a point at height ``z`` is above every cell (``False`` when unsure).

        By :meth:`_known_top`: cheap, once a step; an edge there is buried in nothing.
        """
        return self._known_top() <= z

    def _above_soil(self, z0: float, z1: float) -> bool:
        """Whether an edge moving between heights ``z0`` and ``z1`` stays above all soil.

        Then it buries in nothing and cuts nothing (``h - z > 0`` nowhere), so the
        kernels would return 0; :data:`ABOVE_SOIL_M` covers the rounding of the edge
        height they interpolate. False unless the top of these heights is cached.
        """
        top = self._top if self._top_key == self.version else math.inf
        return top < min(z0, z1) - ABOVE_SOIL_M

    def window(self, x_lo: float, x_hi: float, y_lo: float, y_hi: float,
               margin: int = 1) -> tuple[int, int, int, int]:
        """Row/column bounds ``(r0, r1, c0, c1)`` (exclusive) of the cells over a box.

        ``floor``/``ceil`` of the box's edges in cells, widened by ``margin`` and clipped
        to the grid (the expressions of the compiled :func:`~.soil_kernels.window`).
        """
        s = self.spec
        c0 = int(math.floor((float(x_lo) - s.x0_m) / s.dx_m)) - margin
        c1 = int(math.ceil((float(x_hi) - s.x0_m) / s.dx_m)) + margin + 1
        r0 = int(math.floor((float(y_lo) - s.y0_m) / s.dy_m)) - margin
        r1 = int(math.ceil((float(y_hi) - s.y0_m) / s.dy_m)) + margin + 1
        return max(r0, 0), min(r1, s.ny), max(c0, 0), min(c1, s.nx)

    def _mark(self, r0: int, r1: int, c0: int, c1: int) -> None:
        """Rows ``r0:r1``, columns ``c0:c1`` may be out of equilibrium: unsettle their tiles.

        The caller bumps :attr:`version` if it changed heights.
        """
        s = self.spec
        r0, r1, c0, c1 = max(r0, 0), min(r1, s.ny), max(c0, 0), min(c1, s.nx)
        if r0 >= r1 or c0 >= c1:
            return
        self.tiles[r0 // TILE: (r1 - 1) // TILE + 1, c0 // TILE: (c1 - 1) // TILE + 1] = True

    # -------------------------------------------------------------- cutting
    def _edge_window(self, p0: FloatArray, p1: FloatArray, margin: int) -> tuple[int, int,
                                                                                  int, int]:
        """Window around the edge centres ``p0`` and ``p1`` widened by the half width."""
        pad = 0.5 * self.config.bucket_width_m + margin * max(self.spec.dx_m, self.spec.dy_m)
        x0, x1, y0, y1 = float(p0[0]), float(p1[0]), float(p0[1]), float(p1[1])
        return self.window(min(x0, x1) - pad, max(x0, x1) + pad, min(y0, y1) - pad,
                           max(y0, y1) + pad, margin=0)

    def depth_at(self, center: FloatArray, lateral: FloatArray, reach_cells: int = 2) -> float:
        """Depth [m] of the edge below the soil around it (0 if it is above the surface).

        The largest ``surface - edge`` over the edge's footprint widened by
        ``reach_cells`` on either side: the edge's own slot is already cut down to it, so
        the undisturbed soil next to it is what it is buried in.
        """
        if self.above_soil(center[2]):  # no cell above the edge: h - z > 0 nowhere
            return 0.0
        cell = max(self.spec.dx_m, self.spec.dy_m)
        pad = 0.5 * self.config.bucket_width_m + (reach_cells + 1) * cell  # _edge_window's
        return float(self.kernels().edge_depth(self.h, self.x, self.y, self.params,
                                               np.ascontiguousarray(center, dtype=np.float64),
                                               np.ascontiguousarray(lateral, dtype=np.float64),
                                               pad, (reach_cells + 0.5) * cell))

    def cut(self, center0: FloatArray, center1: FloatArray, lateral: FloatArray,
            room_m3: float) -> float:
        """Lower the cells swept by the edge (``center0 -> center1``) to its height.

        The edge is a segment of ``bucket_width_m`` along the unit ``lateral`` (xy); at
        most ``room_m3`` of soil is removed. Returns the removed volume [m³] (it goes
        into the bucket).
        """
        if room_m3 <= 0.0:
            return 0.0
        p0 = np.ascontiguousarray(center0, dtype=np.float64)
        p1 = np.ascontiguousarray(center1, dtype=np.float64)
        if self._above_soil(p0[2], p1[2]):
            return 0.0
        r0, r1, c0, c1 = self._edge_window(p0, p1, 1)
        if r0 >= r1 or c0 >= c1:
            return 0.0
        s = self.spec
        vol = float(self.kernels().cut_swept(
            self.h, self.x, self.y, r0, r1, c0, c1, p0, p1,
            np.ascontiguousarray(lateral, dtype=np.float64), 0.5 * self.config.bucket_width_m,
            0.5 * max(s.dx_m, s.dy_m), s.floor_z_m, room_m3, s.cell_area_m2, self._scratch))
        if vol > 0.0:
            self._mark(r0, r1, c0, c1)
            self.version += 1
        return vol

    # -------------------------------------------------------------- deposit and relax
    def deposit(self, x: float, y: float, volume_m3: float) -> float:
        """Drop ``volume_m3`` around ``(x, y)`` (3 x 3 cells); returns what landed."""
        if volume_m3 <= 0.0 or not self.spec.contains_xy(x, y):
            return 0.0
        s = self.spec
        c = int(round((x - s.x0_m) / s.dx_m))  # nearest vertex
        r = int(round((y - s.y0_m) / s.dy_m))
        r0, r1 = max(r - 1, 0), min(r + 2, s.ny)
        c0, c1 = max(c - 1, 0), min(c + 2, s.nx)
        block = self.h[r0:r1, c0:c1]
        weights = np.ones(block.shape)
        weights /= weights.sum()
        block += weights * (volume_m3 / s.cell_area_m2)
        self._mark(r0, r1, c0, c1)
        self.version += 1
        return volume_m3

    def relax(self, extra: tuple[int, int, int, int] | None = None) -> None:
        """Angle-of-repose relaxation over the unsettled tiles (plus the ``extra`` window).

        Each pass moves a quarter of every neighbour pair's excess height difference
        (beyond ``cell * tan(repose)``) downhill: mass-conserving and free of overshoot.
        Tiles that still move stay unsettled along with their neighbours, so an avalanche
        spreads over later steps while each call touches only the tiles near recent
        changes, not the whole container.
        """
        if extra is not None:
            self._mark(*extra)
        self.cells_relaxed = 0
        if self.config.relax_passes == 0 or not self.tiles.any():
            return
        visited, changed = self.kernels().relax_tiles(
            self.h, self.tiles, self._moved, TILE, self.max_step_x, self.max_step_y,
            self.config.relax_passes, SETTLED_M)
        self.cells_relaxed = int(visited)
        if changed:
            self.version += 1

    def step(self, center0: FloatArray, center1: FloatArray, lateral: FloatArray,
             cut_ok: bool, room_m3: float, bucket_m3: float, retained_m3: float,
             pour_max_m3: float, truck_box: FloatArray) -> tuple[float, float, float, float,
                                                                 float]:
        """One control period's bookkeeping after the edge moved ``center0 -> center1``.

        What :meth:`cut` (when ``cut_ok``, at most ``room_m3``), a pour of the bucket's
        content beyond ``retained_m3`` (at most ``pour_max_m3``: into the truck over
        ``truck_box`` ``(x0, x1, y0, y1)``, else :meth:`deposit`) and :meth:`relax`
        (with the swept window when soil was cut) do in turn, in one compiled call
        (:func:`~.soil_kernels.soil_step`). All points are contiguous float64 arrays.

        Returns:
            ``(cut, bucket content after, to truck, to trench, lost)`` [m³].
        """
        no_cut = not cut_ok or room_m3 <= 0.0 or self._above_soil(center0[2], center1[2])
        if no_cut and bucket_m3 <= retained_m3 and not self.tiles.any():
            # nothing to cut, pour or relax: what the kernel would return, without it
            self.cells_relaxed = 0
            return 0.0, (0.0 if bucket_m3 < 1e-12 else bucket_m3), 0.0, 0.0, 0.0
        cut, bucket, to_truck, to_trench, to_lost, visited, changed = self.kernels().soil_step(
            self.h, self.x, self.y, self.tiles, TILE, self.config.relax_passes, self.params,
            center0, center1, lateral, cut_ok, room_m3, bucket_m3, retained_m3, pour_max_m3,
            truck_box, self._scratch, self._moved)
        self.cells_relaxed = int(visited)
        if changed:
            self.version += 1
        # Python floats from either form (the interpreted one computes numpy scalars)
        return float(cut), float(bucket), float(to_truck), float(to_trench), float(to_lost)

    def profile(self, n: int, y_half_width_m: float) -> FloatArray:
        """Mean soil height in ``n`` bins along x over the central strip ``|y| <= hw``.

        Cached until the heights change.
        """
        key = (self.version, n, y_half_width_m)
        if self._profile_key == key:
            return self._profile
        bins = self._profile_layout.get((n, y_half_width_m))
        if bins is None:
            rows = np.flatnonzero(np.abs(self.y - float(self.y.mean())) <= y_half_width_m)
            edges = np.linspace(0, self.spec.nx, n + 1).astype(np.int64)
            widths = np.diff(edges).astype(float)
            # the compiled bins take widths 1..PAIRWISE_BLOCK + 1 (else numpy's own)
            fits = bool(1.0 <= widths.min() and widths.max() <= layout.PAIRWISE_BLOCK + 1)
            bins = (int(rows[0]), int(rows[-1]) + 1, np.ascontiguousarray(edges[:-1]),
                    widths, fits)
            self._profile_layout[(n, y_half_width_m)] = bins
        r0, r1, starts, widths, fits = bins
        if fits and KERNELS.built:
            # the strip's mean over rows, then the bins' means, compiled once the soil
            # kernels are (before, numpy's own: bit-identical, tested)
            self._profile = np.empty(n)
            KERNELS.compiled().profile_bins(self.h, r0, r1, starts, widths,
                                            self._scratch[0], self._profile)
        else:  # not compiled yet, empty bins (more bins than columns: numpy's warnings)
            # or very wide ones
            self._profile = np.add.reduceat(self.h[r0:r1].mean(axis=0), starts) / widths
        self._profile_key = key
        return self._profile
