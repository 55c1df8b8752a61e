"""Paired statistics of assisted vs manual operators (scipy)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats


@dataclass(frozen=True)
class Paired:
    """Comparison of paired measurements ``a`` (baseline) and ``b`` (treatment).

    Attributes:
        n: number of pairs.
        mean_a: baseline mean.
        mean_b: treatment mean.
        mean_diff: mean of ``b - a``.
        diff_ci: 95 % bootstrap CI of the mean difference.
        pct_change: ``100 (mean_b - mean_a) / mean_a``.
        pct_ci: 95 % bootstrap CI of that change.
        t_p: two-sided paired t-test p-value.
        wilcoxon_p: two-sided Wilcoxon signed-rank p-value (nan if all differences are 0).
        cohens_dz: mean difference over the differences' standard deviation.
        rank_biserial: matched-pairs rank-biserial correlation (Wilcoxon effect size).
        n_for_80_power: pairs a paired t-test needs for 80 % power at alpha 0.05 against
            the observed ``dz`` (``inf`` if dz is 0).
        median_a: baseline median.
        median_b: treatment median.
        median_diff: median of the paired differences ``b - a`` (the headline: robust to
            one slow operator, which moves a ratio of means by several points).
        median_diff_ci: distribution-free CI of that median (order statistics of the
            differences, binomial(n, 1/2) ranks; coverage >= 95 %, see
            :func:`median_ci`).
        median_pct_change: median of the per-operator ``100 (b - a) / a``.
    """

    n: int
    mean_a: float
    mean_b: float
    mean_diff: float
    diff_ci: tuple[float, float]
    pct_change: float
    pct_ci: tuple[float, float]
    t_p: float
    wilcoxon_p: float
    cohens_dz: float
    rank_biserial: float
    n_for_80_power: float
    median_a: float = math.nan
    median_b: float = math.nan
    median_diff: float = math.nan
    median_diff_ci: tuple[float, float] = (math.nan, math.nan)
    median_pct_change: float = math.nan

    def as_dict(self) -> dict[str, float]:
        """Flat dict (CI bounds as ``*_low`` / ``*_high``)."""
        d = asdict(self)
        out: dict[str, float] = {}
        for k, v in d.items():
            if isinstance(v, tuple):
                out[f"{k}_low"], out[f"{k}_high"] = float(v[0]), float(v[1])
            else:
                out[k] = float(v)
        return out


def cohens_dz(a: ArrayLike, b: ArrayLike) -> float:
    """Effect size of paired data: ``mean(b - a) / sd(b - a)`` (ddof 1)."""
    d = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    sd = float(d.std(ddof=1))
    return float(d.mean() / sd) if sd > 0 else math.copysign(math.inf, d.mean()) \
        if d.mean() != 0 else 0.0


def rank_biserial(a: ArrayLike, b: ArrayLike) -> float:
    """Matched-pairs rank-biserial correlation ``(W+ - W-) / (W+ + W-)`` over ``b - a``.

    Zero differences are dropped (as Wilcoxon's test does by default).
    """
    d = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    d = d[d != 0]
    if d.size == 0:
        return 0.0
    ranks = stats.rankdata(np.abs(d))
    plus, minus = ranks[d > 0].sum(), ranks[d < 0].sum()
    return float((plus - minus) / (plus + minus))


#: The largest number of pairs :func:`n_for_power` considers (beyond it: ``inf``).
MAX_PAIRS = 100_000


def paired_t_power(dz: float, n: ArrayLike, alpha: float = 0.05) -> np.ndarray:
    """Power of a two-sided paired t-test on ``n`` pairs at effect ``dz`` (elementwise).

    ``P(T > t_crit) + P(T < -t_crit)`` for ``T`` noncentral t with ``n - 1`` degrees of
    freedom and noncentrality ``|dz| sqrt(n)``, ``t_crit`` the ``1 - alpha / 2``
    quantile of the central t. NaN where the noncentral t underflows (far out).
    """
    n = np.asarray(n, dtype=np.float64)
    crit = stats.t.ppf(1 - alpha / 2, n - 1)
    nc = abs(dz) * np.sqrt(n)
    return stats.nct.sf(crit, n - 1, nc) + stats.nct.cdf(-crit, n - 1, nc)


def n_for_power(dz: float, alpha: float = 0.05, power: float = 0.8) -> float:
    """Smallest number of pairs for a two-sided paired t-test to reach ``power`` at ``dz``.

    The first ``n >= 2`` whose :func:`paired_t_power` reaches ``power`` (no assumption
    that power grows with ``n``): scanned in blocks of ``n`` (64, then 4x larger each),
    one scipy call per block instead of one per ``n``; the same values and the same
    answer as taking one ``n`` at a time (tested), at a small fraction of the cost for
    small effects (``dz`` 0.05: 3,142 pairs). ``inf`` beyond :data:`MAX_PAIRS`.
    """
    if dz == 0 or not math.isfinite(dz):
        return math.inf if dz == 0 else 2.0
    start, size = 2, 64
    while start < MAX_PAIRS:
        n = np.arange(start, min(start + size, MAX_PAIRS))
        hit = np.flatnonzero(paired_t_power(dz, n, alpha) >= power)
        if hit.size:
            return float(n[hit[0]])
        start, size = start + size, 4 * size
    return math.inf


def detectable_dz(n: int, alpha: float = 0.05, power: float = 0.8) -> float:
    """Smallest ``|d_z|`` a two-sided paired t-test on ``n`` pairs detects with ``power``.

    The inverse of :func:`n_for_power`: the minimum detectable effect of an experiment
    of that size (bisection on the noncentral t power).
    """
    if n < 2:
        return math.inf

    def achieved(dz: float) -> float:
        value = float(paired_t_power(dz, n, alpha))
        return 1.0 if math.isnan(value) else value  # the noncentral t underflows far out

    lo, hi = 0.0, 1.0
    while achieved(hi) < power:
        lo, hi = hi, 2 * hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if achieved(mid) >= power else (mid, hi)
    return hi


def median_ci(d: ArrayLike, confidence: float = 0.95) -> tuple[float, float]:
    """Distribution-free CI of a median from the order statistics of ``d``.

    With ``n`` values the interval ``[d_(k), d_(n+1-k)]`` covers the median with
    probability ``1 - 2 P(B <= k - 1)``, ``B ~ Binomial(n, 1/2)``; ``k`` is the largest
    rank that keeps the coverage at least ``confidence`` (for n = 8: k = 1, 99.2 %;
    n = 20: k = 6, 95.9 %). ``(nan, nan)`` when no rank reaches it (n < 6 at 95 %).
    """
    v = np.sort(np.asarray(d, dtype=float))
    n = v.size
    k = 0
    for j in range(1, n // 2 + 1):
        if 1 - 2 * stats.binom.cdf(j - 1, n, 0.5) >= confidence:
            k = j
    if k == 0:
        return math.nan, math.nan
    return float(v[k - 1]), float(v[n - k])


def bootstrap_pairs(a: np.ndarray, b: np.ndarray, n_boot: int, seed: int
                    ) -> tuple[tuple[float, float], tuple[float, float]]:
    """95 % percentile CIs of the mean difference and of the % change, resampling pairs."""
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, a.size, (n_boot, a.size))
    ma, mb = a[idx].mean(axis=1), b[idx].mean(axis=1)
    diff = mb - ma
    with np.errstate(divide="ignore", invalid="ignore"):
        pct = 100.0 * diff / ma
    pct = pct[np.isfinite(pct)]
    q = [2.5, 97.5]
    d_lo, d_hi = np.percentile(diff, q)
    p_lo, p_hi = np.percentile(pct, q) if pct.size else (math.nan, math.nan)
    return (float(d_lo), float(d_hi)), (float(p_lo), float(p_hi))


def paired(a: ArrayLike, b: ArrayLike, *, n_boot: int = 10_000, seed: int = 0) -> Paired:
    """Compare paired measurements (one pair per operator).

    Raises:
        ValueError: for fewer than 2 pairs, unequal lengths or non-finite values.
    """
    x = np.asarray(a, dtype=float)
    y = np.asarray(b, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"a, b: expected two 1-D arrays of equal length, got {x.shape} "
                         f"and {y.shape}")
    if x.size < 2:
        raise ValueError(f"a, b: expected at least 2 pairs, got {x.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("a, b: expected finite values")
    d = y - x
    t_p = float(stats.ttest_rel(y, x).pvalue) if d.std() > 0 else (1.0 if d.mean() == 0
                                                                    else 0.0)
    w_p = float(stats.wilcoxon(y, x).pvalue) if np.any(d != 0) else math.nan
    diff_ci, pct_ci = bootstrap_pairs(x, y, n_boot, seed)
    dz = cohens_dz(x, y)
    return Paired(
        n=int(x.size), mean_a=float(x.mean()), mean_b=float(y.mean()),
        mean_diff=float(d.mean()), diff_ci=diff_ci,
        pct_change=float(100 * d.mean() / x.mean()) if x.mean() != 0 else math.nan,
        pct_ci=pct_ci, t_p=t_p, wilcoxon_p=w_p, cohens_dz=dz,
        rank_biserial=rank_biserial(x, y), n_for_80_power=n_for_power(dz),
        median_a=float(np.median(x)), median_b=float(np.median(y)),
        median_diff=float(np.median(d)), median_diff_ci=median_ci(d),
        median_pct_change=float(np.median(100 * d / x)) if np.all(x != 0) else math.nan)


def mean_ci(x: ArrayLike, confidence: float = 0.95) -> tuple[float, float, float]:
    """Mean and its t-interval ``(mean, low, high)`` (nan bounds for one value)."""
    v = np.asarray(x, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan, math.nan
    m = float(v.mean())
    if v.size < 2 or v.std() == 0:
        return m, (math.nan if v.size < 2 else m), (math.nan if v.size < 2 else m)
    lo, hi = stats.t.interval(confidence, v.size - 1, loc=m, scale=stats.sem(v))
    return m, float(lo), float(hi)


@dataclass(frozen=True)
class McNemar:
    """Exact McNemar test of a paired binary outcome (e.g. crashed or not).

    Attributes:
        n: number of pairs.
        a_only: pairs where only the baseline had the outcome.
        b_only: pairs where only the treatment had it.
        both: pairs where both had it.
        p: two-sided exact p-value (binomial test of ``b_only`` among the discordant
            pairs at 1/2; 1 when there are none).
    """

    n: int
    a_only: int
    b_only: int
    both: int
    p: float


def mcnemar_exact(a: ArrayLike, b: ArrayLike) -> McNemar:
    """McNemar's exact test on paired booleans ``a`` (baseline) and ``b`` (treatment)."""
    x = np.asarray(a, dtype=bool)
    y = np.asarray(b, dtype=bool)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"a, b: expected two 1-D arrays of equal length, got {x.shape} "
                         f"and {y.shape}")
    a_only, b_only = int(np.sum(x & ~y)), int(np.sum(~x & y))
    discordant = a_only + b_only
    p = float(stats.binomtest(b_only, discordant, 0.5).pvalue) if discordant else 1.0
    return McNemar(n=int(x.size), a_only=a_only, b_only=b_only, both=int(np.sum(x & y)), p=p)


def holm(p_values: ArrayLike) -> np.ndarray:
    """Holm's (1979) step-down adjusted p-values of a family of tests.

    With the ``m`` p-values sorted ascending, ``p_(i)`` becomes
    ``max_{j <= i} min(1, (m - j + 1) p_(j))`` (1-based ``j``); rejecting where the
    adjusted value is ``<= alpha`` controls the family-wise error rate at ``alpha``
    under any dependence between the tests. ``nan`` (a test that could not be made, e.g.
    Wilcoxon on all-zero differences) stays ``nan`` and is not counted in ``m``.

    Raises:
        ValueError: for a value outside ``[0, 1]`` or an array that is not 1-D.
    """
    p = np.asarray(p_values, dtype=float)
    if p.ndim != 1:
        raise ValueError(f"p_values: expected a 1-D array, got shape {p.shape}")
    known = ~np.isnan(p)
    if np.any((p[known] < 0.0) | (p[known] > 1.0)):
        raise ValueError(f"p_values: expected values in [0, 1] (or nan), got {p}")
    out = np.full(p.shape, math.nan)
    index = np.flatnonzero(known)
    order = index[np.argsort(p[index], kind="stable")]
    m = order.size
    scaled = np.minimum(1.0, (m - np.arange(m)) * p[order])
    out[order] = np.maximum.accumulate(scaled)
    return out
