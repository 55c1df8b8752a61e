"""The collapsed Gibbs sweeps of BNPC/TO as one compiled loop (eqs. 2.11-2.13).

:func:`gibbs_sweeps` is the inner loop of :func:`bsc_gym.shared_control.learning.bnpc_to`
compiled with numba: the same arithmetic in the same order as the numpy formulation
(:func:`~bsc_gym.shared_control.learning.bnpc.crp_log_weights` per point), so it makes
the same assignments. Why compiled: each point's update is a handful of operations on
``k`` clusters of ``m`` coordinates (``k`` ~ 10, ``m`` = 4 after the first sweep), where
numpy's per-call overhead (~30 us for the dozen small calls) dominated: 1.7 s for 1,000
points x 50 sweeps against a few ms of arithmetic (``benchmarks/algorithms_speed.py``).

The uniform draws of the sampler are drawn up front by the caller (one per point and
sweep, in the order the sweeps consume them: the generator's stream and its final state
are those of drawing them one at a time).

numba is imported on first use (:func:`compiled`), not with this module: the algorithm
core stays importable with numpy alone, and :func:`gibbs_sweeps` is plain Python too.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np


@functools.cache
def compiled() -> Callable[..., int]:
    """:func:`gibbs_sweeps` compiled by numba (cached on disk), built once per process."""
    from numba import njit

    return njit(cache=True)(gibbs_sweeps)


def gibbs_sweeps(x: np.ndarray, log_new: np.ndarray, z: np.ndarray, counts: np.ndarray,
                 sums: np.ndarray, k: int, s2: float, conjugate: bool, sample: bool,
                 uniforms: np.ndarray, iterations: int, n_clusters: np.ndarray,
                 n_changed: np.ndarray) -> int:
    """Run ``iterations`` sweeps in place on ``z``, ``counts``, ``sums``; returns ``k``.

    Per point ``i``: remove it from its cluster (a cluster left empty takes the last live
    slot's place), weigh every live cluster ``c`` by ``log n_c + log N(x_i; s_c / (n_c +
    s2), V_c I)`` (``V_c = s2`` seed, ``s2 (1 + 1 / (n_c + s2))`` conjugate, eq. 2.13) and
    a new cluster by ``log_new[i]`` (eq. 2.12), then draw (``sample``: inverse CDF of the
    cumulative weights at ``uniforms[sweep * N + i]``) or take the argmax. Records the
    live clusters and the points that changed cluster per sweep.
    """
    n_pts, m = x.shape
    log_p = np.empty(n_pts + 1)
    w = np.empty(n_pts + 1)
    half_m = 0.5 * m
    seed_const = half_m * math.log(2 * math.pi * s2)
    for sweep in range(iterations):
        changed = 0
        for i in range(n_pts):
            c = z[i]
            counts[c] -= 1.0
            for d in range(m):
                sums[c, d] -= x[i, d]
            if counts[c] == 0.0:
                k -= 1
                if c != k:
                    counts[c] = counts[k]
                    for d in range(m):
                        sums[c, d] = sums[k, d]
                    for p in range(n_pts):
                        if z[p] == k:
                            z[p] = c
                counts[k] = 0.0
                for d in range(m):
                    sums[k, d] = 0.0
                old = -1
            else:
                old = c
            best = -np.inf
            arg = 0
            for j in range(k):
                denom = counts[j] + s2
                d2 = 0.0
                for d in range(m):
                    diff = sums[j, d] / denom - x[i, d]
                    d2 += diff * diff
                if conjugate:
                    var = s2 + s2 / denom
                    lp = (math.log(counts[j]) - 0.5 * d2 / var
                          - half_m * math.log(2 * math.pi * var))
                else:
                    lp = math.log(counts[j]) - (0.5 / s2) * d2 - seed_const
                log_p[j] = lp
                if lp > best:
                    best = lp
                    arg = j
            log_p[k] = log_new[i]
            if log_new[i] > best:
                best = log_new[i]
                arg = k
            if sample:
                total = 0.0
                for j in range(k + 1):
                    total += math.exp(log_p[j] - best)
                    w[j] = total
                target = uniforms[sweep * n_pts + i] * total
                j = k
                for q in range(k + 1):  # searchsorted(cum, target, side="right")
                    if w[q] > target:
                        j = q
                        break
            else:
                j = arg
            opened = j == k
            if opened:
                k += 1
            counts[j] += 1.0
            for d in range(m):
                sums[j, d] += x[i, d]
            z[i] = j
            if (old == -1 and not opened) or (old != -1 and j != old):
                changed += 1
        n_clusters[sweep] = k
        n_changed[sweep] = changed
    return k
