"""Inner loops of the soil model, each over the cells near the bucket, as plain Python.

The kernels take the full height array and a window (rows ``r0:r1``, columns ``c0:c1``)
or a mask of active tiles, and touch nothing else: a step's cost follows the number of
cells around the bucket, not the container's cell count. They are written for numba's
nopython mode; a grid runs this source interpreted for its first calls, then compiled
by numba (cached on disk, :class:`bsc_gym.envs.lazy.InterpretedFirst`), so a short run
(e.g. a first dig) pays no numba import or compilation (issue #32, cold start).
"""

from __future__ import annotations

import math

from .soil_params import (
    G_AREA,
    G_DX,
    G_DY,
    G_FLOOR,
    G_HALF_CELL,
    G_HALF_W,
    G_MAX_X,
    G_MAX_Y,
    G_PAD_CUT,
    G_TOL,
    G_X0,
    G_X_HI,
    G_X_LO,
    G_Y0,
    G_Y_HI,
    G_Y_LO,
)

#: The kernels, helpers first (what :func:`bsc_gym.envs.lazy.jit_functions` compiles).
KERNELS = ("_relax_pair", "relax_tiles", "cut_swept", "window", "mark", "edge_depth",
           "soil_step", "profile_bins")

#: Explicit signatures on the helpers the kernels call with literal ints: without them
#: numba compiles a specialization per literal (each costs compile time at a cold start).
JIT_OPTIONS = {
    "_relax_pair": {"signature": "int64(float64[:, ::1], int64, int64, int64, int64, "
                                 "float64, float64)"},
    "window": {"signature": "UniTuple(int64, 4)(float64, float64, float64, float64, int64, "
                            "float64[::1], int64, int64)"},
    "mark": {"signature": "boolean(boolean[:, ::1], int64, int64, int64, int64, int64)"},
}


def _relax_pair(h, i0, j0, i1, j1, limit, tol):  # pragma: no cover
    """Move a quarter of the pair's excess height difference downhill.

    Returns 0 if the pair is within the repose slope (nothing moved), 1 if it moved by
    at most ``tol``, 2 if by more.
    """
    d = h[i1, j1] - h[i0, j0]
    if d > limit:
        e = 0.25 * (d - limit)
    elif d < -limit:
        e = 0.25 * (d + limit)
    else:
        return 0
    h[i0, j0] += e
    h[i1, j1] -= e
    return 2 if abs(e) > tol else 1


def relax_tiles(h, tiles, moved, tile, max_x, max_y, passes, tol):  # pragma: no cover
    """Angle-of-repose passes over the active tiles of ``h``.

    Returns ``(cells visited, whether any height changed)``.

    ``tiles`` (bool, ``ceil(ny / tile) x ceil(nx / tile)``) marks where heights may be
    out of equilibrium. Each active tile relaxes its neighbour pairs, including those
    that cross its left and upper edges: every pair moves a quarter of its excess height
    difference (beyond ``max_x`` along rows, ``max_y`` along columns) downhill, applied
    to both cells at once, so volume is conserved exactly up to rounding. Afterwards the
    active tiles are those that moved more than ``tol`` and their four neighbours; an
    avalanche spreads tile by tile and settled ground drops out. ``moved`` is scratch of
    ``tiles``' shape (no allocation here: it would cost compile time).
    """
    ny, nx = h.shape
    ty, tx = tiles.shape
    for a in range(ty):
        for b in range(tx):
            moved[a, b] = False
    visited = 0
    changed = False
    for _ in range(passes):
        for a in range(ty):
            for b in range(tx):
                if not tiles[a, b]:
                    continue
                r0 = a * tile
                r1 = min(r0 + tile, ny)
                c0 = b * tile
                c1 = min(c0 + tile, nx)
                visited += (r1 - r0) * (c1 - c0)
                hit = False
                for i in range(r0, r1):
                    for j in range(max(c0 - 1, 0), min(c1, nx - 1)):
                        k = _relax_pair(h, i, j, i, j + 1, max_x, tol)
                        if k:
                            changed = True
                            if k == 2:
                                hit = True
                for i in range(max(r0 - 1, 0), min(r1, ny - 1)):
                    for j in range(c0, c1):
                        k = _relax_pair(h, i, j, i + 1, j, max_y, tol)
                        if k:
                            changed = True
                            if k == 2:
                                hit = True
                if hit:
                    moved[a, b] = True
    for a in range(ty):
        for b in range(tx):
            tiles[a, b] = False
    for a in range(ty):
        for b in range(tx):
            if moved[a, b]:
                tiles[a, b] = True
                if a > 0:
                    tiles[a - 1, b] = True
                if a < ty - 1:
                    tiles[a + 1, b] = True
                if b > 0:
                    tiles[a, b - 1] = True
                if b < tx - 1:
                    tiles[a, b + 1] = True
    return visited, changed


def cut_swept(h, xs, ys, r0, r1, c0, c1, p0, p1, lat, half_w, half_cell, floor, room,
              cell_area, dh):  # pragma: no cover
    """Lower the cells swept by an edge moving ``p0 -> p1`` to its height; returns m³.

    The edge is a segment of half-width ``half_w`` along the unit ``lat`` (xy); a cell
    is swept if its centre lies within the path (padded by ``half_cell`` along the
    motion) and within ``half_w`` of the path's centre line. The edge height is
    interpolated along the motion and floored at ``floor``. At most ``room`` m³ is
    removed, every cell's cut scaled alike. ``dh``: scratch of at least the window's
    shape (no allocation here: it would cost compile time).
    """
    nr = r1 - r0
    nc = c1 - c0
    for i in range(nr):
        for j in range(nc):
            dh[i, j] = 0.0
    mx = p1[0] - p0[0]
    my = p1[1] - p0[1]
    length2 = mx * mx + my * my
    lat_move = mx * lat[0] + my * lat[1]
    total = 0.0
    for i in range(nr):
        py = ys[r0 + i] - p0[1]
        for j in range(nc):
            px = xs[c0 + j] - p0[0]
            off = px * lat[0] + py * lat[1]
            if length2 > 1e-12:
                along = (px * mx + py * my) / length2
                pad = half_cell / math.sqrt(length2)
                if along < -pad or along > 1.0 + pad:
                    continue
                f = min(max(along, 0.0), 1.0)
                off -= f * lat_move
            else:
                f = 0.0
                perp = py * lat[0] - px * lat[1]
                if abs(perp) > half_cell:
                    continue
            if abs(off) > half_w:
                continue
            z = max(p0[2] + f * (p1[2] - p0[2]), floor)
            d = h[r0 + i, c0 + j] - z
            if d > 0.0:
                dh[i, j] = d
                total += d
    vol = total * cell_area
    if vol <= 0.0:
        return 0.0
    scale = 1.0
    if vol > room:
        scale = room / vol
        vol = room
    for i in range(nr):
        for j in range(nc):
            if dh[i, j] > 0.0:
                h[r0 + i, c0 + j] -= scale * dh[i, j]
    return vol


# ------------------------------------------------------------------ per-step bookkeeping
#: The float parameter vector ``g`` of :func:`edge_depth` and :func:`soil_step` is laid
#: out as :mod:`.soil_params` says.


def window(x_lo, x_hi, y_lo, y_hi, margin, g, ny, nx):  # pragma: no cover
    """Row/column bounds ``(r0, r1, c0, c1)`` (exclusive) of the cells over a box.

    :meth:`~.soil.SoilGrid.window`, compiled (the same expressions).
    """
    c0 = int(math.floor((x_lo - g[G_X0]) / g[G_DX])) - margin
    c1 = int(math.ceil((x_hi - g[G_X0]) / g[G_DX])) + margin + 1
    r0 = int(math.floor((y_lo - g[G_Y0]) / g[G_DY])) - margin
    r1 = int(math.ceil((y_hi - g[G_Y0]) / g[G_DY])) + margin + 1
    return max(r0, 0), min(r1, ny), max(c0, 0), min(c1, nx)


def mark(tiles, tile, r0, r1, c0, c1):  # pragma: no cover
    """Mark the tiles over rows ``r0:r1``, columns ``c0:c1`` unsettled; False if empty."""
    if r0 >= r1 or c0 >= c1:
        return False
    for a in range(r0 // tile, (r1 - 1) // tile + 1):
        for b in range(c0 // tile, (c1 - 1) // tile + 1):
            tiles[a, b] = True
    return True


def edge_depth(h, xs, ys, g, center, lateral, pad, reach):  # pragma: no cover
    """:meth:`~.soil.SoilGrid.depth_at` compiled: largest ``h - p_z`` around the edge.

    Over the cells of the window ``pad`` [m] around the edge centre ``p = center`` that
    lie within the half width along ``lateral`` and ``reach`` [m] across it (0 above the
    soil).
    """
    ny, nx = h.shape
    p = center
    lat = lateral
    r0, r1, c0, c1 = window(p[0] - pad, p[0] + pad, p[1] - pad, p[1] + pad, 0, g, ny, nx)
    half_w = g[G_HALF_W]
    best = 0.0
    for i in range(r0, r1):
        py = ys[i] - p[1]
        for j in range(c0, c1):
            px = xs[j] - p[0]
            if abs(px * lat[0] + py * lat[1]) > half_w:
                continue
            if abs(py * lat[0] - px * lat[1]) > reach:
                continue
            d = h[i, j] - p[2]
            if d > best:
                best = d
    return best


def soil_step(h, xs, ys, tiles, tile, passes, g, p0, p1, lat, cut_ok, room, bucket,
              retained, pour_max, truck, scratch, moved):  # pragma: no cover
    """One control period of v0's soil bookkeeping after the physics step, fused.

    In order (as :meth:`~.world_mujoco.ExcavatorWorld.apply` describes): the edge moving
    ``p0 -> p1`` cuts (when ``cut_ok``; at most ``room`` m³, :func:`cut_swept`) into the
    bucket holding ``bucket`` m³; what exceeds ``retained`` pours, at most ``pour_max``,
    into the truck when the edge is over the ``truck`` box ``(x0, x1, y0, y1)``, else
    onto the soil (:func:`deposit`) or off it (lost); the swept window (3 cells of
    margin) is marked when soil was cut; the unsettled tiles relax (``passes`` passes,
    :func:`relax_tiles`). ``scratch`` (``h``'s shape) and ``moved`` (``tiles``') are
    their work arrays.

    Returns:
        ``(cut, bucket, to_truck, to_trench, to_lost, cells visited, heights changed)``
        (volumes in m³).
    """
    ny, nx = h.shape
    cut = 0.0
    changed = False
    # Python's min(a, b) is "b if b < a else a", max(a, b) "b if b > a else a"
    x_lo = p1[0] if p1[0] < p0[0] else p0[0]
    x_hi = p1[0] if p1[0] > p0[0] else p0[0]
    y_lo = p1[1] if p1[1] < p0[1] else p0[1]
    y_hi = p1[1] if p1[1] > p0[1] else p0[1]
    if cut_ok and room > 0.0:
        pad = g[G_PAD_CUT]
        r0, r1, c0, c1 = window(x_lo - pad, x_hi + pad, y_lo - pad, y_hi + pad, 0, g, ny, nx)
        if r0 < r1 and c0 < c1:
            cut = cut_swept(h, xs, ys, r0, r1, c0, c1, p0, p1, lat, g[G_HALF_W],
                            g[G_HALF_CELL], g[G_FLOOR], room, g[G_AREA], scratch)
            if cut > 0.0:
                mark(tiles, tile, r0, r1, c0, c1)
                changed = True
    bucket += cut
    excess = bucket - retained
    poured = 0.0 if 0.0 > excess else excess  # min(max(excess, 0.0), pour_max)
    poured = pour_max if pour_max < poured else poured
    to_truck = 0.0
    to_trench = 0.0
    to_lost = 0.0
    if poured > 0.0:
        bucket -= poured
        x = p1[0]
        y = p1[1]
        if truck[0] <= x <= truck[1] and truck[2] <= y <= truck[3]:
            to_truck = poured
        elif g[G_X_LO] <= x <= g[G_X_HI] and g[G_Y_LO] <= y <= g[G_Y_HI]:
            # SoilGrid.deposit: over the 3 x 3 cells at the nearest vertex, whose indices
            # are Python's round() (ties to even) of the cell coordinates
            vc = (x - g[G_X0]) / g[G_DX]
            fc = math.floor(vc)
            if vc - fc > 0.5 or (vc - fc == 0.5 and fc % 2.0 != 0.0):
                fc += 1.0
            vr = (y - g[G_Y0]) / g[G_DY]
            fr = math.floor(vr)
            if vr - fr > 0.5 or (vr - fr == 0.5 and fr % 2.0 != 0.0):
                fr += 1.0
            c, r = int(fc), int(fr)
            d0 = r - 1 if r > 1 else 0
            d1 = r + 2 if r + 2 < ny else ny
            e0 = c - 1 if c > 1 else 0
            e1 = c + 2 if c + 2 < nx else nx
            add = (1.0 / float((d1 - d0) * (e1 - e0))) * (poured / g[G_AREA])
            for i in range(d0, d1):
                for j in range(e0, e1):
                    h[i, j] += add
            mark(tiles, tile, d0, d1, e0, e1)
            to_trench = poured
            changed = True
        else:  # off the grid: lost
            to_lost = poured
    if bucket < 1e-12:
        bucket = 0.0
    if cut > 0.0:
        r0, r1, c0, c1 = window(x_lo, x_hi, y_lo, y_hi, 3, g, ny, nx)
        mark(tiles, tile, r0, r1, c0, c1)
    visited = 0
    active = False
    for a in range(tiles.shape[0]):
        for b in range(tiles.shape[1]):
            active = active or tiles[a, b]
    if passes > 0 and active:
        visited, relaxed = relax_tiles(h, tiles, moved, tile, g[G_MAX_X], g[G_MAX_Y], passes,
                                       g[G_TOL])
        changed = changed or relaxed
    return cut, bucket, to_truck, to_trench, to_lost, visited, changed


# ------------------------------------------------------------------ numpy's sums, compiled


def profile_bins(h, r0, r1, starts, widths, strip, out):  # pragma: no cover
    """Mean height of rows ``r0:r1`` in bins along x, as numpy computes it.

    ``h[r0:r1].mean(axis=0)`` (rows added in order to 0.0, divided by their count) into
    ``strip``, then ``np.add.reduceat(strip, starts) / widths`` into ``out`` (each bin:
    its first value plus the pairwise sum of the rest). Every width must be between 1
    and ``PAIRWISE_BLOCK + 1``.
    """
    nx = h.shape[1]
    k = r1 - r0
    for j in range(nx):
        acc = 0.0
        for i in range(r0, r1):
            acc = acc + h[i, j]
        strip[j] = acc / k
    nb = starts.shape[0]
    for b in range(nb):
        s0 = starts[b]
        e = starts[b + 1] if b + 1 < nb else nx
        n = e - s0 - 1
        if n <= 0:
            out[b] = strip[s0] / widths[b]
            continue
        # numpy's pairwise sum of strip[s0 + 1:e]: below 8 terms one by one from 0.0; up
        # to PAIRWISE_BLOCK in 8 running partial sums, combined as
        # ((r0+r1)+(r2+r3))+((r4+r5)+(r6+r7)), plus the tail
        lo = s0 + 1
        i = 0
        if n < 8:
            res = 0.0
        else:
            r0, r1_, r2, r3 = strip[lo], strip[lo + 1], strip[lo + 2], strip[lo + 3]
            r4, r5, r6, r7 = strip[lo + 4], strip[lo + 5], strip[lo + 6], strip[lo + 7]
            i = 8
            m = n - n % 8
            while i < m:
                q = lo + i
                r0 += strip[q]
                r1_ += strip[q + 1]
                r2 += strip[q + 2]
                r3 += strip[q + 3]
                r4 += strip[q + 4]
                r5 += strip[q + 5]
                r6 += strip[q + 6]
                r7 += strip[q + 7]
                i += 8
            res = ((r0 + r1_) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += strip[lo + i]
            i += 1
        out[b] = (strip[s0] + res) / widths[b]
