"""Inner loops of the v1 soil model (plain Python for numba): two layers, swell, avalanches.

Heights: ``h`` is the soil surface, ``f`` (``<= h``) the surface of the undisturbed
(in-situ, "bank") soil; between them lies loosened soil, ``swell`` times as voluminous
as the bank soil it came from. Mass is bank volume x bank density, with a loose layer
of thickness ``t`` holding the bank volume ``t / swell``. Every kernel moves soil so
that this mass is conserved exactly up to rounding. Each kernel touches only a window
of cells or the active tiles (``tiles``), as the v0 kernels of :mod:`.soil_kernels`,
and runs as they do: interpreted for a grid's first calls, then compiled by numba.
"""

from __future__ import annotations

import math

import numpy as np

#: The kernels, helpers first (what :func:`bsc_gym.envs.lazy.jit_functions` compiles).
KERNELS = ("_move", "_pair", "relax8", "probe_edge", "cut_v1", "pour_samples")

#: ``_pair`` is inlined into :func:`relax8` when compiled.
JIT_OPTIONS = {"_pair": {"inline": "always"}}


def _move(h, f, i0, j0, i1, j1, e, swell, floor):  # pragma: no cover
    """Move ``e`` of height from cell 0 down to cell 1: loose soil first, then firm.

    Firm soil that moves loosens: it arrives ``swell`` times as thick. Returns the
    height cell 0 lost.
    """
    loose = h[i0, j0] - f[i0, j0]
    if loose >= e:
        h[i0, j0] -= e
        h[i1, j1] += e
        return e
    firm = min(e - loose, f[i0, j0] - floor)
    if firm < 0.0:
        firm = 0.0
    f[i0, j0] -= firm
    h[i0, j0] = f[i0, j0]
    h[i1, j1] += loose + swell * firm
    return loose + firm


def _pair(h, f, i0, j0, i1, j1, limit, swell, floor, omega):  # pragma: no cover
    """Bring a pair of cells toward the repose slope; returns the height moved.

    ``omega`` x half the excess height difference moves downhill (1: the pair ends
    exactly at the slope; up to ~1.5 over-relaxes and converges in fewer passes).
    """
    d = h[i0, j0] - h[i1, j1]
    if d > limit:
        return _move(h, f, i0, j0, i1, j1, 0.5 * omega * (d - limit), swell, floor)
    if d < -limit:
        return _move(h, f, i1, j1, i0, j0, 0.5 * omega * (-d - limit), swell, floor)
    return 0.0


def relax8(h, f, tiles, tile, dx, dy, tan_repose, swell, floor, max_passes, tol,
           omega):  # pragma: no cover
    """Avalanche the active tiles to the angle of repose; returns (passes, cells visited).

    Each pass visits every cell of every active tile and its eight neighbours: a pair
    steeper than ``tan_repose`` over its spacing (dx, dy or the diagonal) moves
    ``omega`` x half its excess height difference downhill (a projection onto the
    repose constraint when ``omega`` is 1, applied in place, Gauss-Seidel fashion,
    alternating the sweep direction between passes). Pairs inside a tile are visited
    once (from the cell before), pairs that cross its border from both tiles. The next
    pass visits the tiles where something moved by more than ``tol`` and their eight
    neighbours; passes repeat until nothing moves or ``max_passes`` is reached (the
    rest continues in the next call).
    """
    ny, nx = h.shape
    ty, tx = tiles.shape
    lim_x = dx * tan_repose
    lim_y = dy * tan_repose
    lim_d = math.sqrt(dx * dx + dy * dy) * tan_repose
    moved = np.zeros((ty, tx), dtype=np.bool_)
    passes = 0
    visited = 0
    for p in range(max_passes):
        any_moved = False
        moved[:, :] = False
        rev = p % 2 == 1
        for aa in range(ty):
            a = ty - 1 - aa if rev else aa
            for bb in range(tx):
                b = tx - 1 - bb if rev else bb
                if not tiles[a, b]:
                    continue
                r0 = a * tile
                r1 = min(r0 + tile, ny)
                c0 = b * tile
                c1 = min(c0 + tile, nx)
                visited += (r1 - r0) * (c1 - c0)
                big = 0.0
                for ii in range(r0, r1):
                    i = r1 - 1 - (ii - r0) if rev else ii
                    for jj in range(c0, c1):
                        j = c1 - 1 - (jj - c0) if rev else jj
                        # forward pairs (E, S, SE, SW): always from this cell
                        if j + 1 < nx:
                            big = max(big, _pair(h, f, i, j, i, j + 1, lim_x, swell, floor,
                                                 omega))
                        if i + 1 < ny:
                            big = max(big, _pair(h, f, i, j, i + 1, j, lim_y, swell, floor,
                                                 omega))
                            if j + 1 < nx:
                                big = max(big, _pair(h, f, i, j, i + 1, j + 1, lim_d, swell,
                                                     floor, omega))
                            if j > 0:
                                big = max(big, _pair(h, f, i, j, i + 1, j - 1, lim_d, swell,
                                                     floor, omega))
                        # backward pairs (W, N, NW, NE) only across the tile's border
                        if j == c0 and j > 0:
                            big = max(big, _pair(h, f, i, j, i, j - 1, lim_x, swell, floor,
                                                 omega))
                        if i == r0 and i > 0:
                            big = max(big, _pair(h, f, i, j, i - 1, j, lim_y, swell, floor,
                                                 omega))
                        if i > 0 and j > 0 and (i == r0 or j == c0):
                            big = max(big, _pair(h, f, i, j, i - 1, j - 1, lim_d, swell,
                                                 floor, omega))
                        if i > 0 and j + 1 < nx and (i == r0 or j == c1 - 1):
                            big = max(big, _pair(h, f, i, j, i - 1, j + 1, lim_d, swell,
                                                 floor, omega))
                if big > tol:
                    moved[a, b] = True
                    any_moved = True
        passes += 1
        tiles[:, :] = False
        for a in range(ty):
            for b in range(tx):
                if moved[a, b]:
                    for da in range(-1, 2):
                        for db in range(-1, 2):
                            if 0 <= a + da < ty and 0 <= b + db < tx:
                                tiles[a + da, b + db] = True
        if not any_moved:
            break
    return passes, visited


def probe_edge(h, f, xs, ys, r0, r1, c0, c1, p, lat, fwd, half_w, reach,
               ahead):  # pragma: no cover
    """What the cutting edge at ``p`` is buried in; returns (firm, total, loose ahead).

    ``firm``: largest ``f - p_z`` (depth below the undisturbed surface) and ``total``:
    largest ``h - p_z``, over the cells within ``half_w`` along the edge (``lat``) and
    ``reach`` across it (0 above the soil). ``loose ahead``: mean loose thickness
    ``h - f`` over the cells within ``ahead`` in front of the edge along the unit
    horizontal ``fwd`` (0 when ``fwd`` is zero or no cell is there).
    """
    firm = 0.0
    total = 0.0
    acc = 0.0
    count = 0
    use_fwd = fwd[0] * fwd[0] + fwd[1] * fwd[1] > 0.25
    for i in range(r0, r1):
        py = ys[i] - p[1]
        for j in range(c0, c1):
            px = xs[j] - p[0]
            off = px * lat[0] + py * lat[1]
            if abs(off) > half_w:
                continue
            across = py * lat[0] - px * lat[1]
            if abs(across) <= reach:
                d = f[i, j] - p[2]
                if d > firm:
                    firm = d
                d = h[i, j] - p[2]
                if d > total:
                    total = d
            if use_fwd:
                along = px * fwd[0] + py * fwd[1]
                if 0.0 < along <= ahead:
                    acc += h[i, j] - f[i, j]
                    count += 1
    loose = acc / count if count > 0 else 0.0
    return firm, total, loose


def cut_v1(h, f, xs, ys, r0, r1, c0, c1, p0, p1, lat, half_w, half_cell, floor, room,
           cell_area, swell, fwd, ahead, bulldoze):  # pragma: no cover
    """Cut the cells swept by the edge ``p0 -> p1``; returns (to bucket, pushed) [bank m³].

    Swept cells (as in v0's ``cut_swept``) lose the soil above the edge: loose soil
    counts ``1 / swell`` of its volume in bank m³, firm soil all of it. At most ``room``
    (bank m³) goes into the bucket. If more was swept and ``bulldoze`` is set, the edge
    still cuts every swept cell down to its height and the rest is pushed ahead: spread,
    loose, over the cells within ``ahead`` in front of ``p1`` along the unit horizontal
    ``fwd`` and within ``half_w`` of the edge's centre line (if there are none, nothing
    is pushed and the cut is scaled down to the room, as in v0).
    """
    nr = r1 - r0
    nc = c1 - c0
    dl = np.zeros((nr, nc))
    df = np.zeros((nr, nc))
    mx = p1[0] - p0[0]
    my = p1[1] - p0[1]
    length2 = mx * mx + my * my
    lat_move = mx * lat[0] + my * lat[1]
    inv_swell = 1.0 / swell
    total = 0.0
    n_ahead = 0
    for i in range(nr):
        py = ys[r0 + i] - p0[1]
        for j in range(nc):
            px = xs[c0 + j] - p0[0]
            if bulldoze:
                qx = xs[c0 + j] - p1[0]
                qy = ys[r0 + i] - p1[1]
                along = qx * fwd[0] + qy * fwd[1]
                if 0.0 < along <= ahead and abs(qx * lat[0] + qy * lat[1]) <= half_w:
                    n_ahead += 1
            off = px * lat[0] + py * lat[1]
            if length2 > 1e-12:
                a = (px * mx + py * my) / length2
                pad = half_cell / math.sqrt(length2)
                if a < -pad or a > 1.0 + pad:
                    continue
                t = min(max(a, 0.0), 1.0)
                off -= t * lat_move
            else:
                t = 0.0
                perp = py * lat[0] - px * lat[1]
                if abs(perp) > half_cell:
                    continue
            if abs(off) > half_w:
                continue
            z = max(p0[2] + t * (p1[2] - p0[2]), floor)
            hh = h[r0 + i, c0 + j]
            if hh <= z:
                continue
            ff = f[r0 + i, c0 + j]
            if ff > z:
                dl[i, j] = hh - ff
                df[i, j] = ff - z
            else:
                dl[i, j] = hh - z
            total += dl[i, j] * inv_swell + df[i, j]
    vol = total * cell_area
    if vol <= 0.0:
        return 0.0, 0.0
    take = min(vol, room)
    pushed = 0.0
    scale = 1.0
    if vol > take:
        if bulldoze and n_ahead > 0:
            pushed = vol - take
        else:
            scale = take / vol
    for i in range(nr):
        for j in range(nc):
            if dl[i, j] > 0.0 or df[i, j] > 0.0:
                h[r0 + i, c0 + j] -= scale * (dl[i, j] + df[i, j])
                f[r0 + i, c0 + j] -= scale * df[i, j]
    if pushed > 0.0:
        each = pushed * swell / (n_ahead * cell_area)
        for i in range(nr):
            for j in range(nc):
                qx = xs[c0 + j] - p1[0]
                qy = ys[r0 + i] - p1[1]
                along = qx * fwd[0] + qy * fwd[1]
                if 0.0 < along <= ahead and abs(qx * lat[0] + qy * lat[1]) <= half_w:
                    h[r0 + i, c0 + j] += each
    return take, pushed


def pour_samples(h, x0, y0, dx, dy, c, u, v, n, each, truck):  # pragma: no cover
    """Drop soil from ``n x n`` points over the bucket mouth; returns landing counts.

    The points span the parallelogram ``c + a u + b v`` (``a, b`` in (-1/2, 1/2)), the
    mouth projected on the ground. Each point inside the ``truck`` box
    ``(x0, x1, y0, y1)`` counts for the truck; one over the grid adds ``each`` [m] to
    its nearest cell; the rest is lost. Returns ``(truck, grid, r_lo, r_hi, c_lo,
    c_hi)``: the counts and the rows/columns touched (inclusive; -1 when none).
    """
    ny, nx = h.shape
    n_truck = 0
    n_grid = 0
    r_lo, r_hi, c_lo, c_hi = ny, -1, nx, -1
    for a in range(n):
        fa = (a + 0.5) / n - 0.5
        for b in range(n):
            fb = (b + 0.5) / n - 0.5
            x = c[0] + fa * u[0] + fb * v[0]
            y = c[1] + fa * u[1] + fb * v[1]
            if truck[0] <= x <= truck[1] and truck[2] <= y <= truck[3]:
                n_truck += 1
                continue
            jc = int(math.floor((x - x0) / dx + 0.5))
            ic = int(math.floor((y - y0) / dy + 0.5))
            if 0 <= ic < ny and 0 <= jc < nx:
                h[ic, jc] += each
                n_grid += 1
                r_lo = min(r_lo, ic)
                r_hi = max(r_hi, ic)
                c_lo = min(c_lo, jc)
                c_hi = max(c_hi, jc)
    if n_grid == 0:
        return n_truck, 0, -1, -1, -1, -1
    return n_truck, n_grid, r_lo, r_hi, c_lo, c_hi
