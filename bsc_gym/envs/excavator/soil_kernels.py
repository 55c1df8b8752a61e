"""Compiled inner loops of the soil model (numba), each over the cells near the bucket.

The kernels take the full height array and a window (rows ``r0:r1``, columns ``c0:c1``)
or a mask of active tiles, and touch nothing else: a step's cost follows the number of
cells around the bucket, not the container's cell count. Compiled on first use and
cached on disk (``cache=True``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _relax_pair(h, i0, j0, i1, j1, limit, tol):  # pragma: no cover
    """Move a quarter of the pair's excess height difference downhill; True if > tol."""
    d = h[i1, j1] - h[i0, j0]
    if d > limit:
        e = 0.25 * (d - limit)
    elif d < -limit:
        e = 0.25 * (d + limit)
    else:
        return False
    h[i0, j0] += e
    h[i1, j1] -= e
    return abs(e) > tol


@njit(cache=True)
def relax_tiles(h, tiles, tile, max_x, max_y, passes, tol):  # pragma: no cover
    """Angle-of-repose passes over the active tiles of ``h``; returns the cells visited.

    ``tiles`` (bool, ``ceil(ny / tile) x ceil(nx / tile)``) marks where heights may be
    out of equilibrium. Each active tile relaxes its neighbour pairs, including those
    that cross its left and upper edges: every pair moves a quarter of its excess height
    difference (beyond ``max_x`` along rows, ``max_y`` along columns) downhill, applied
    to both cells at once, so volume is conserved exactly up to rounding. Afterwards the
    active tiles are those that moved more than ``tol`` and their four neighbours; an
    avalanche spreads tile by tile and settled ground drops out.
    """
    ny, nx = h.shape
    ty, tx = tiles.shape
    moved = np.zeros((ty, tx), dtype=np.bool_)
    visited = 0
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
                        if _relax_pair(h, i, j, i, j + 1, max_x, tol):
                            hit = True
                for i in range(max(r0 - 1, 0), min(r1, ny - 1)):
                    for j in range(c0, c1):
                        if _relax_pair(h, i, j, i + 1, j, max_y, tol):
                            hit = True
                if hit:
                    moved[a, b] = True
    tiles[:, :] = False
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
    return visited


@njit(cache=True)
def cut_swept(h, xs, ys, r0, r1, c0, c1, p0, p1, lat, half_w, half_cell, floor, room,
              cell_area):  # pragma: no cover
    """Lower the cells swept by an edge moving ``p0 -> p1`` to its height; returns m³.

    The edge is a segment of half-width ``half_w`` along the unit ``lat`` (xy); a cell
    is swept if its centre lies within the path (padded by ``half_cell`` along the
    motion) and within ``half_w`` of the path's centre line. The edge height is
    interpolated along the motion and floored at ``floor``. At most ``room`` m³ is
    removed, every cell's cut scaled alike.
    """
    nr = r1 - r0
    nc = c1 - c0
    dh = np.zeros((nr, nc))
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


@njit(cache=True)
def buried_depth(h, xs, ys, r0, r1, c0, c1, p, lat, half_w, reach):  # pragma: no cover
    """Largest ``h - p_z`` around the edge centre ``p`` (0 above the soil).

    Over the cells within ``half_w`` along ``lat`` and ``reach`` across it.
    """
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
