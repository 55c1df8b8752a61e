"""The compiled Gibbs sweeps make the assignments of the numpy formulation (eqs. 2.11-2.13).

The oracle below is the sampler as it stood before the compiled kernel (commit faa05bd):
per point, ``crp_log_weights`` (tested against the equations in test_bnpc.py), then the
inverse-CDF draw with ``np.cumsum`` / ``np.searchsorted`` on one ``rng.random()``.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bsc_gym.shared_control.learning import bnpc_to
from bsc_gym.shared_control.learning.bnpc import crp_log_weights, new_cluster_log_weight


def reference_sweeps(x, alpha, sigma, iterations, seed, sample, predictive):
    rng = np.random.default_rng(seed)
    n_pts = x.shape[0]
    s2 = sigma**2
    log_new = new_cluster_log_weight(x, alpha, s2, predictive)
    z = np.arange(n_pts)
    counts = np.ones(n_pts)
    sums = x.copy()
    k = n_pts
    trace = []
    for _ in range(iterations):
        changed = 0
        for i in range(n_pts):
            xi = x[i]
            c = z[i]
            counts[c] -= 1.0
            sums[c] -= xi
            if counts[c] == 0.0:
                k -= 1
                if c != k:
                    counts[c] = counts[k]
                    sums[c] = sums[k]
                    z[z == k] = c
                counts[k] = 0.0
                sums[k] = 0.0
                old = -1
            else:
                old = c
            log_p = crp_log_weights(xi, counts[:k], sums[:k], log_new[i], s2, predictive)
            if sample:
                w = np.exp(log_p - log_p.max())
                cum = np.cumsum(w)
                j = min(int(np.searchsorted(cum, rng.random() * cum[-1], side="right")), k)
            else:
                j = int(np.argmax(log_p))
            opened = j == k
            if opened:
                k += 1
            counts[j] += 1.0
            sums[j] += xi
            z[i] = j
            changed += (old == -1 and not opened) or (old != -1 and j != old)
        trace.append((k, int(changed)))
    return z, trace, rng.random()


def _clustered(rng, n, m, groups, spread):
    centers = rng.uniform(-0.8, 0.8, (groups, m))
    return centers[rng.integers(0, groups, n)] + spread * rng.standard_normal((n, m))


def _same_partition(labels_a, labels_b):
    pairs = set(zip(labels_a.tolist(), labels_b.tolist(), strict=True))
    return len(pairs) == len(set(labels_a.tolist())) == len(set(labels_b.tolist()))


@pytest.mark.parametrize("predictive", ["conjugate", "seed"])
@pytest.mark.parametrize("mode", ["sample", "map"])
def test_kernel_matches_the_numpy_sampler(predictive, mode):
    rng = np.random.default_rng(3)
    x = _clustered(rng, 300, 4, 6, 0.04)
    sigma = 0.05
    z_ref, trace, next_draw = reference_sweeps(x, 1.0, sigma, 8, 11, mode == "sample",
                                               predictive)
    gen = np.random.default_rng(11)
    model = bnpc_to(x, np.arange(300.0), alpha=1.0, iterations=8, sigma=sigma, mode=mode,
                    seed=gen, predictive=predictive)
    assert [(k, c) for k, c in trace] == list(zip(model.meta["n_clusters_per_sweep"],
                                                  model.meta["n_changed_per_sweep"],
                                                  strict=True))
    assert _same_partition(z_ref, model.labels)
    if mode == "sample":  # the generator consumed exactly one draw per point and sweep
        assert gen.random() == next_draw


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(1, 60), m=st.integers(1, 5),
       sigma=st.sampled_from([0.02, 0.05, 0.3, 1.0]), alpha=st.sampled_from([0.1, 1.0, 5.0]))
def test_kernel_matches_the_numpy_sampler_on_random_data(seed, n, m, sigma, alpha):
    rng = np.random.default_rng(seed)
    x = _clustered(rng, n, m, 3, 0.05)
    z_ref, trace, _ = reference_sweeps(x, alpha, sigma, 3, seed, True, "conjugate")
    model = bnpc_to(x, np.arange(float(n)), alpha=alpha, iterations=3, sigma=sigma,
                    seed=seed)
    assert model.meta["n_clusters_per_sweep"] == [k for k, _ in trace]
    assert _same_partition(z_ref, model.labels)
