"""Speed of the algorithm core, as ratios against baselines measured in the same run.

    python benchmarks/algorithms_speed.py

1. MCV with running sums vs the naive per-window covariance loop (K = 100,000 samples,
   m = 4, window 50; aim >= 20x).
2. BNPC/TO on 1,000 4-D points x 50 Gibbs sweeps, against scikit-learn's variational
   DP-GMM (``BayesianGaussianMixture``, Dirichlet-process prior) on the same points with
   one BLAS thread (aim <= 5x its CPU time; both must find the 7 generating groups).
3. One ``BSCController.step`` with 7 subgoals and 4 DOF (aim <= 30 us) in each mode,
   against a bare numpy call on the same vectors (``np.add``) as the floor.
Absolute times on a shared 2-core VM are noisy (+-20-30 %); each figure is the best of
several repeats.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from bsc_gym.shared_control import BSCConfig, BSCController, SubgoalModel
from bsc_gym.shared_control.learning import bnpc_to, mcv, mcv_naive


def best_of(fn: Callable[[], object], repeats: int, number: int = 1) -> float:
    """Best wall time per call [s] over ``repeats`` batches of ``number`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def best_cpu(fn: Callable[[], object], repeats: int) -> float:
    """Best CPU time of this process per call [s] over ``repeats`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def _group_of(points: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Index of the generating group of each point (its nearest center)."""
    return np.argmin(((points[:, None, :] - centers[None]) ** 2).sum(-1), axis=1)


def _same_partition(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two labelings split the points into the same groups."""
    pairs = set(zip(a.tolist(), b.tolist(), strict=True))
    return len(pairs) == len(set(a.tolist())) == len(set(b.tolist()))


def _sklearn_dpgmm(points: np.ndarray, repeats: int) -> tuple[float, np.ndarray, int] | None:
    """CPU time, labels and clusters in use of sklearn's DP-GMM, or None without sklearn."""
    try:
        from sklearn.mixture import BayesianGaussianMixture
        from threadpoolctl import threadpool_limits
    except ImportError:
        return None

    def fit() -> BayesianGaussianMixture:
        return BayesianGaussianMixture(
            n_components=20, weight_concentration_prior_type="dirichlet_process",
            random_state=0, max_iter=500).fit(points)

    with threadpool_limits(1):
        gmm = fit()
        cost = best_cpu(fit, repeats)
    labels = gmm.predict(points)
    return cost, labels, int(np.unique(labels).size)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)

    commands = rng.uniform(-1, 1, (args.samples, 4))
    np.testing.assert_allclose(mcv(commands[:2000], 50), mcv_naive(commands[:2000], 50),
                               atol=1e-10)
    fast = best_of(lambda: mcv(commands, 50), args.repeats, number=5)
    naive = best_of(lambda: mcv_naive(commands, 50), 1)
    print(f"MCV, K={args.samples}, m=4, window 50: running sums {fast * 1e3:.2f} ms, "
          f"naive loop {naive * 1e3:.0f} ms -> {naive / fast:.0f}x faster (aim >= 20x)")

    centers = rng.uniform(-0.8, 0.8, (7, 4))
    points = centers[rng.integers(0, 7, 1000)] + 0.03 * rng.standard_normal((1000, 4))
    times = np.arange(1000.0)
    bnpc_to(points, times, alpha=1.0, iterations=1, seed=0)  # compile (or load the cache)
    model = bnpc_to(points, times, alpha=1.0, iterations=50, seed=0)
    full = best_cpu(lambda: bnpc_to(points, times, alpha=1.0, iterations=50, seed=0),
                    args.repeats)
    truth = _group_of(points, centers)
    print(f"BNPC/TO, 1000 x 4-D points from 7 groups, 50 sweeps: {full * 1e3:.0f} ms CPU, "
          f"{model.n_subgoals} clusters, partition = the groups: "
          f"{_same_partition(model.labels, truth)}")
    dpgmm = _sklearn_dpgmm(points, args.repeats)
    if dpgmm is None:
        print("  (pip install scikit-learn for the reference: sklearn's variational DP-GMM)")
    else:
        ref, labels, n_used = dpgmm
        print(f"  reference, sklearn BayesianGaussianMixture (dirichlet_process, 20 "
              f"components, one BLAS thread) on the same points: {ref * 1e3:.0f} ms CPU, "
              f"{n_used} clusters, partition = the groups: {_same_partition(labels, truth)}"
              f"\n  -> BNPC/TO / DP-GMM = {full / ref:.2f}x (aim <= 5x)")

    subgoals = SubgoalModel.from_means(centers, spread=0.03)
    x = np.zeros(4)
    u = np.array([0.5, -0.2, 0.1, 0.0])
    n_calls = 20_000
    floor = best_of(lambda: np.add(x, u), args.repeats, number=n_calls)
    print(f"bare np.add on two 4-vectors: {floor * 1e6:.2f} us (floor)")
    for mode in ("manual", "bsc", "bsc_sa"):
        ctrl = BSCController(subgoals, BSCConfig(mode=mode))  # type: ignore[arg-type]
        ctrl.reset(x)
        step = best_of(lambda c=ctrl: c.step(x, u, 0.05), args.repeats, number=n_calls)
        print(f"BSCController.step, 7 subgoals, 4 DOF, mode {mode:7s}: {step * 1e6:6.1f} us "
              f"= {step / floor:5.0f}x the floor" + ("  (aim <= 30 us)" if mode == "bsc"
                                                     else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
