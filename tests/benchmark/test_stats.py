import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from bsc_gym.benchmark.stats import (
    cohens_dz,
    mean_ci,
    n_for_power,
    paired,
    paired_t_power,
    rank_biserial,
)

A = np.array([63.0, 55.0, 71.0, 48.0, 66.0, 59.0, 80.0, 52.0])
B = np.array([33.0, 30.0, 41.0, 29.0, 35.0, 31.0, 36.0, 28.0])


def test_paired_matches_scipy_and_hand_computation():
    r = paired(A, B, n_boot=2000)
    d = B - A
    assert r.n == 8 and r.mean_diff == pytest.approx(d.mean())
    assert r.t_p == pytest.approx(stats.ttest_rel(B, A).pvalue)
    assert r.wilcoxon_p == pytest.approx(stats.wilcoxon(B, A).pvalue)
    assert r.cohens_dz == pytest.approx(d.mean() / d.std(ddof=1))
    assert r.pct_change == pytest.approx(100 * (B.mean() - A.mean()) / A.mean())
    assert r.diff_ci[0] < r.mean_diff < r.diff_ci[1]
    assert r.pct_ci[0] < r.pct_change < r.pct_ci[1]
    assert r.rank_biserial == -1.0  # every operator faster


def test_rank_biserial_hand_worked():
    # differences +1, -2, +3: ranks 1, 2, 3 -> (1 + 3 - 2) / 6
    assert rank_biserial([0, 0, 0], [1, -2, 3]) == pytest.approx(2 / 6)
    assert rank_biserial([1, 2], [1, 2]) == 0.0


def test_power_against_the_noncentral_t():
    n = n_for_power(0.8)
    crit = stats.t.ppf(0.975, n - 1)
    power = stats.nct.sf(crit, n - 1, 0.8 * math.sqrt(n))
    assert power >= 0.8
    crit = stats.t.ppf(0.975, n - 2)
    assert stats.nct.sf(crit, n - 2, 0.8 * math.sqrt(n - 1)) < 0.8
    assert n_for_power(0.0) == math.inf
    assert 10 <= n_for_power(1.0) <= 12  # textbook: 10 pairs (two-sided, 80 %) ~ 10-11


def _power_one_n(dz: float, n: int, alpha: float = 0.05) -> float:
    """The paired t-test's power at one ``n``, scalar scipy calls (the scan's reference)."""
    crit = stats.t.ppf(1 - alpha / 2, n - 1)
    nc = abs(dz) * math.sqrt(n)
    return stats.nct.sf(crit, n - 1, nc) + stats.nct.cdf(-crit, n - 1, nc)


def _n_one_at_a_time(dz: float, power: float = 0.8) -> float:
    for n in range(2, 100_000):
        if _power_one_n(dz, n) >= power:
            return float(n)
    return math.inf


@pytest.mark.parametrize("dz", [0.05, 0.13, -0.4, 0.8, 1.9, 6.0, 30.0])
def test_block_scan_finds_the_n_of_the_one_at_a_time_scan(dz):
    # issue #18: one scipy call per block of n; the same first n as one n at a time
    assert n_for_power(dz) == _n_one_at_a_time(dz)


def test_power_of_a_block_is_the_power_of_each_n():
    ns = np.arange(2, 300)
    for dz in (0.07, 0.9, 3.0):
        want = np.array([_power_one_n(dz, n) for n in ns.tolist()])
        assert np.array_equal(paired_t_power(dz, ns), want, equal_nan=True)


def test_mean_ci_is_the_t_interval():
    m, lo, hi = mean_ci(A)
    want = stats.t.interval(0.95, len(A) - 1, loc=A.mean(), scale=stats.sem(A))
    assert m == pytest.approx(A.mean()) and (lo, hi) == pytest.approx(want)
    assert all(math.isnan(v) for v in mean_ci([])) and math.isnan(mean_ci([1.0])[1])
    assert cohens_dz([1, 2, 3], [1, 2, 3]) == 0.0


def test_paired_validates():
    with pytest.raises(ValueError, match="at least 2 pairs"):
        paired([1.0], [2.0])
    with pytest.raises(ValueError, match="equal length"):
        paired([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="finite"):
        paired([1.0, np.nan], [1.0, 2.0])


def test_mcnemar_exact_hand_worked():
    from bsc_gym.benchmark.stats import mcnemar_exact

    a = [True, True, True, False, False, True, False, False]  # baseline crashed
    b = [False, False, True, False, False, False, False, True]  # treatment crashed
    r = mcnemar_exact(a, b)
    assert (r.n, r.a_only, r.b_only, r.both) == (8, 3, 1, 1)
    # discordant 4, b_only 1: two-sided binomial = 2 * P(X <= 1 | 4, 1/2) = 2 * 5/16
    assert r.p == pytest.approx(10 / 16)
    assert mcnemar_exact([False] * 3, [False] * 3).p == 1.0
    assert mcnemar_exact([True] * 6, [False] * 6).p == pytest.approx(2 / 64)
    with pytest.raises(ValueError, match="equal length"):
        mcnemar_exact([True], [True, False])


def test_holm_matches_the_step_down_by_hand():
    from bsc_gym.benchmark.stats import holm

    # sorted 0.01, 0.02, 0.03, 0.04 -> 4*0.01, 3*0.02, 2*0.03, 1*0.04, then the running max
    got = holm([0.03, 0.01, 0.04, 0.02])
    assert got == pytest.approx([0.06, 0.04, 0.06, 0.06])
    # a large first p-value caps at 1 and carries up; nan is not counted in m
    got = holm([0.5, math.nan, 0.001])
    assert got[0] == pytest.approx(0.5) and math.isnan(got[1]) and got[2] == pytest.approx(0.002)
    assert holm([]).size == 0


@given(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=12))
def test_holm_is_monotone_bounded_and_never_below_the_raw_p(ps):
    from bsc_gym.benchmark.stats import holm

    p = np.array(ps)
    adj = holm(p)
    assert np.all(adj >= p - 1e-15) and np.all(adj <= 1.0)
    order = np.argsort(p, kind="stable")
    assert np.all(np.diff(adj[order]) >= 0.0)  # the order of the raw p-values is kept
    assert adj.min() == pytest.approx(min(1.0, p.size * p.min()))


def test_holm_refuses_what_is_not_a_p_value():
    from bsc_gym.benchmark.stats import holm

    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        holm([0.2, 1.5])
    with pytest.raises(ValueError, match="1-D"):
        holm([[0.1]])
