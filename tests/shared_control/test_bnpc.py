import math

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from bsc_gym.shared_control.learning import bnpc_to
from bsc_gym.shared_control.learning.bnpc import crp_log_weights, new_cluster_log_weight


def blobs(centers, per, spread, seed=0):
    rng = np.random.default_rng(seed)
    centers = np.asarray(centers, dtype=float)
    labels = np.repeat(np.arange(len(centers)), per)
    pts = centers[labels] + spread * rng.standard_normal((labels.size, centers.shape[1]))
    return pts, labels


def test_seed_predictive_at_sigma_one_is_equation_2_13():
    # Existing cluster: log n + log N(x; n xbar/(n+1), I); new: log alpha + log N(x; 0, I).
    x = np.array([0.3, -0.2])
    members = np.array([[0.1, 0.0], [0.5, -0.4], [0.2, 0.1]])
    n, xbar = len(members), members.mean(axis=0)
    got = crp_log_weights(x, np.array([n]), members.sum(axis=0)[None], math.log(0.7) +
                          multivariate_normal(np.zeros(2), np.eye(2)).logpdf(x), 1.0, "seed")
    want_exist = math.log(n) + multivariate_normal(n * xbar / (n + 1), np.eye(2)).logpdf(x)
    np.testing.assert_allclose(got[0], want_exist)
    np.testing.assert_allclose(
        new_cluster_log_weight(x, 0.7, 1.0, "seed"),
        math.log(0.7) + multivariate_normal(np.zeros(2), np.eye(2)).logpdf(x),
    )


def test_conjugate_predictive_is_the_normal_normal_posterior_predictive():
    s2 = 0.04
    x = np.array([0.3, -0.2, 0.1])
    members = np.array([[0.25, -0.1, 0.0], [0.35, -0.3, 0.2]])
    n = len(members)
    post_var = 1.0 / (n / s2 + 1.0)  # prior N(0, I) on the mean
    post_mean = post_var * members.sum(axis=0) / s2
    want = math.log(n) + multivariate_normal(post_mean, (s2 + post_var) * np.eye(3)).logpdf(x)
    got = crp_log_weights(x, np.array([float(n)]), members.sum(axis=0)[None], 0.0, s2,
                          "conjugate")
    np.testing.assert_allclose(got[0], want)
    want_new = math.log(2.0) + multivariate_normal(np.zeros(3), (1 + s2) * np.eye(3)).logpdf(x)
    np.testing.assert_allclose(new_cluster_log_weight(x, 2.0, s2, "conjugate"), want_new)


def test_relabelling_orders_clusters_by_earliest_member_time():
    pts, labels = blobs([[0.6, 0.6], [-0.6, 0.0], [0.0, -0.6]], per=15, spread=0.02)
    times = np.empty(labels.size)
    # blob 2 is visited first, then blob 0, then blob 1
    first = {2: 0.0, 0: 10.0, 1: 20.0}
    for b in range(3):
        times[labels == b] = first[b] + np.arange(15)
    model = bnpc_to(pts, times, alpha=1.0, iterations=20, seed=0)
    assert model.n_subgoals == 3
    np.testing.assert_allclose(model.means, [[0.0, -0.6], [0.6, 0.6], [-0.6, 0.0]], atol=0.02)
    assert model.counts.tolist() == [15, 15, 15]
    # labels follow the new order
    assert set(model.labels[labels == 2]) == {0}
    assert set(model.labels[labels == 1]) == {2}


def test_covariances_are_member_covariances():
    pts, _ = blobs([[0.5, 0.5]], per=40, spread=0.03)
    model = bnpc_to(pts, np.arange(40.0), alpha=1.0, iterations=10, seed=1)
    assert model.n_subgoals == 1
    np.testing.assert_allclose(model.covariances[0], np.cov(pts, rowvar=False))


@pytest.mark.parametrize("predictive", ["seed", "conjugate"])
def test_map_mode_is_deterministic_and_sample_mode_is_seeded(predictive):
    pts, _ = blobs([[0.5, 0.5], [-0.5, -0.5]], per=20, spread=0.05, seed=2)
    t = np.arange(40.0)
    a = bnpc_to(pts, t, alpha=1.0, iterations=5, mode="map", predictive=predictive)
    b = bnpc_to(pts, t, alpha=1.0, iterations=5, mode="map", predictive=predictive, seed=99)
    np.testing.assert_array_equal(a.labels, b.labels)
    c = bnpc_to(pts, t, alpha=1.0, iterations=5, seed=7, predictive=predictive)
    d = bnpc_to(pts, t, alpha=1.0, iterations=5, seed=7, predictive=predictive)
    np.testing.assert_array_equal(c.labels, d.labels)
    assert c.meta["n_clusters_per_sweep"] == d.meta["n_clusters_per_sweep"]


def group_purity(model, truth):
    """Fraction of points whose cluster's majority group is their own group."""
    hits = 0
    for c in range(model.n_subgoals):
        groups = truth[model.labels == c]
        hits += np.bincount(groups).max()
    return hits / truth.size


def test_sigma_one_is_reachable_but_cannot_resolve_close_groups():
    # The dissertation's literal unit variance is far wider than groups 0.6 apart in
    # [-1, 1]: no seed separates them, while the default scale does on every seed.
    pts, truth = blobs([[0.3, 0.0], [-0.3, 0.0]], per=20, spread=0.05)
    t = np.arange(40.0)
    for seed in range(4):
        fine = bnpc_to(pts, t, alpha=1.0, iterations=20, seed=seed)
        assert fine.n_subgoals == 2 and group_purity(fine, truth) == 1.0
        coarse = bnpc_to(pts, t, alpha=1.0, iterations=20, sigma=1.0, predictive="seed",
                         seed=seed)
        clean = coarse.n_subgoals == 2 and group_purity(coarse, truth) == 1.0
        assert not clean


def test_alpha_controls_cluster_count():
    pts, _ = blobs([[0.0, 0.0]], per=60, spread=0.2, seed=4)
    few = bnpc_to(pts, np.arange(60.0), alpha=0.01, iterations=30, sigma=0.1, seed=0)
    many = bnpc_to(pts, np.arange(60.0), alpha=1e6, iterations=30, sigma=0.1, seed=0)
    assert few.n_subgoals < many.n_subgoals


def test_min_size_drops_noise_clusters():
    pts, _ = blobs([[0.5, 0.5], [-0.5, -0.5]], per=20, spread=0.02)
    pts = np.vstack([pts, [[0.0, 0.9]]])  # a lone outlier
    t = np.arange(41.0)
    keep_all = bnpc_to(pts, t, alpha=1.0, iterations=10, seed=0)
    dropped = bnpc_to(pts, t, alpha=1.0, iterations=10, seed=0, min_size=3)
    assert keep_all.n_subgoals == 3 and dropped.n_subgoals == 2
    assert dropped.labels[-1] == -1 and dropped.meta["n_dropped_points"] == 1
    with pytest.raises(ValueError, match="min_size: every cluster has fewer than 100"):
        bnpc_to(pts, t, alpha=1.0, iterations=2, seed=0, min_size=100)


@pytest.mark.slow
def test_conjugate_predictive_mixes_faster_than_the_plug_in_form():
    # 1000 points in 7 well-separated groups, from all-singleton initialisation.
    rng = np.random.default_rng(0)
    centers = rng.uniform(-0.8, 0.8, (7, 4))
    pts = centers[rng.integers(0, 7, 1000)] + 0.03 * rng.standard_normal((1000, 4))
    t = np.arange(1000.0)
    conj = bnpc_to(pts, t, alpha=1.0, iterations=50, seed=0)
    plug = bnpc_to(pts, t, alpha=1.0, iterations=50, seed=0, predictive="seed")
    assert conj.n_subgoals == 7
    assert plug.n_subgoals >= conj.n_subgoals


def test_bnpc_validates():
    pts = np.zeros((5, 2))
    with pytest.raises(ValueError, match="times: expected shape"):
        bnpc_to(pts, np.arange(4.0), alpha=1.0, iterations=1)
    with pytest.raises(ValueError, match="alpha: expected a value in"):
        bnpc_to(pts, np.arange(5.0), alpha=0.0, iterations=1)
    with pytest.raises(ValueError, match="iterations"):
        bnpc_to(pts, np.arange(5.0), alpha=1.0, iterations=0)
    with pytest.raises(ValueError, match="mode"):
        bnpc_to(pts, np.arange(5.0), alpha=1.0, iterations=1, mode="vi")
    with pytest.raises(ValueError, match="points: expected at least 1 samples, got 0"):
        bnpc_to(np.zeros((0, 2)), np.zeros(0), alpha=1.0, iterations=1)
