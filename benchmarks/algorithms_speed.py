"""Speed of the algorithm core, as ratios against baselines measured in the same run.

    python benchmarks/algorithms_speed.py

1. MCV with running sums vs the naive per-window covariance loop (K = 100,000 samples,
   m = 4, window 50; aim >= 20x).
2. BNPC/TO on 1,000 4-D points x 50 Gibbs sweeps (aim < 2 s on one core), against one
   sweep of the same sampler (the floor).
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
    full = best_of(lambda: bnpc_to(points, times, alpha=1.0, iterations=50, seed=0),
                   args.repeats)
    one = best_of(lambda: bnpc_to(points, times, alpha=1.0, iterations=1, seed=0),
                  args.repeats)
    model = bnpc_to(points, times, alpha=1.0, iterations=50, seed=0)
    print(f"BNPC/TO, 1000 x 4-D points, 50 sweeps: {full:.2f} s (aim < 2 s); first sweep "
          f"alone {one:.2f} s (all-singleton start, the costliest); "
          f"{model.n_subgoals} clusters found for 7 groups")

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
