"""How robust the BSC effect is: Morris screening over the novices' trait distributions.

``bsc-gym bench sensitivity`` (issue 12, deliverable 3). The excavator's novice
population (:data:`~bsc_gym.human_models.trench_operator.NOVICE_DISTRIBUTIONS`) is
calibrated to the dissertation's manual cycle time by two scales only, so *why* a
synthetic novice is slow is set a priori; whether blended shared control can help depends
on it (a pause cannot be assisted, one axis at a time can). This experiment moves the
population's trait distributions along :data:`FACTORS` on a Morris design (SALib), and
for every sampled population (a *variant*):

1. **recalibrates** it by one scale, ``pace_scale`` (divides every task-space speed and
   the stick deflections a novice dares; pauses have their own parts, never scaled by
   it; :func:`~bsc_gym.human_models.trench_operator.scaled`), by a
   safeguarded secant / bisection in log space on the *manual* stage of calibration
   novices and calibration env seeds only, until their mean cycle time is within
   ``tolerance`` of :data:`TARGET_CYCLE_S` (63.17 s, the dissertation's manual figure,
   the one the default population is calibrated to). Every round is one batch of runs
   for all the variants still off target;
2. **measures** the variant's novices manual and with BSC on evaluation seeds, over one
   fixed model learned from the workspace skilled demonstrator (computed once,
   :func:`~.excavator.learned_model`); the variant's *effect* is the geometric mean over
   novices of the paired cycle-time ratio, BSC vs manual, as a change in percent
   (:func:`geometric_change_pct`; the median of the per-novice changes is reported too).

Every variant runs the same novices (population seed and index) on the same env seeds:
common random numbers, so two variants' effects share most of their sampling error and
the noise of a Morris elementary effect is that of a paired difference
(:func:`paired_noise_mu_star`).

The report gives the effect's distribution over the variants (median, 5-95 %), the
share of variants in which BSC helps (effect < -:data:`BAND_PCT` %), hurts (> +5 %) or
does nothing, which factors drive it (Morris mu*, sigma), one figure, and every stage's
seeds. The unmodified population (every factor at its default), recalibrated the same
way, is run too and reported next to them.

All runs go through :func:`~bsc_gym.benchmark.runs.run_specs` (loky, Dask or Ray; the
progress bar; the resumable store): a resumed run recomputes the same secant steps from
the stored rows and so asks for the same runs.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ...human_models import trench_operator as tw
from ...human_models.presets import CALIBRATION_POPULATION_SEEDS, CALIBRATION_SEED_BASE
from ...human_models.spec import OperatorSpec
from ..protocol import RunSpec
from ..report import fmt, size_rationale, write_report
from ..runs import Options, env_of, run_specs
from . import excavator as ex

EXPERIMENT = "sensitivity"
#: The manual cycle time every variant is recalibrated to [s] (dissertation §6.3, 8
#: novices, manual stage): the default population's calibration target too. The
#: dissertation's figure rather than the default population's own value on these seeds,
#: so that a variant's level is tied to the data and not to the default's fit error; the
#: default population is recalibrated the same way and reported alongside.
TARGET_CYCLE_S = float(ex.DISSERTATION["seed-6.3"]["manual"]["cycle_time_s"])
#: A variant helps (hurts) when its paired cycle-time change (geometric mean) is below (above)
#: minus (plus) this [%]; in between it does nothing.
BAND_PCT = 5.0
#: Seed of the Morris design (which trajectories are drawn; it draws no person and no
#: env, so it is neither a calibration nor an evaluation seed).
DESIGN_SEED = 12
#: Calibration novices: the first ones of each calibration population, with the env
#: seeds ``benchmarks/calibrate_workspace_operators.py`` gives them (population k's
#: novice i: ``CALIBRATION_SEED_BASE + k * CALIBRATION_PER_POPULATION + i``), i.e. a
#: subset of the people and episodes the default population was calibrated on.
CALIBRATION_PER_POPULATION = 8
#: Env-seed offsets of the evaluation stage (those of seed-6.3: manual, BSC).
EVAL_SEED_OFFSETS = {"manual": 100, "bsc": 300}
#: ``pace_scale`` is searched within these bounds; its first guess is the calibrated
#: default's (:data:`~bsc_gym.human_models.trench_operator.CALIBRATED`).
PACE_BOUNDS = (0.1, 10.0)
#: First-step assumption: cycle time grows as ``pace_scale ** ASSUMED_EXPONENT`` (part of
#: a cycle, reaction delays and intermittent correction, is not paced; measured ~0.45
#: on calibration novices between pace 1 and 3). Later steps use the measured slope.
ASSUMED_EXPONENT = 0.5
#: Largest change of ``pace_scale`` in one round (a factor).
MAX_STEP = 3.0
#: Bootstrap resamples of a variant's novices (its effect's standard error).
BOOTSTRAP = 2000
#: Bootstrap resamples of each Morris step's novices (the paired noise floor; 25 steps
#: by default, so the floor's own error is small at this count).
STEP_BOOTSTRAP = 500


@dataclass(frozen=True)
class Factor:
    """One factor of the design: how a population's trait distributions move.

    Attributes:
        name: the factor's name (the report's and the CSV's column).
        label: what it changes, for the report.
        low: value at the bottom of its range.
        high: value at the top of its range.
        nominal: the unmodified population's value.
        log2: sampled uniformly in log2 (a multiplier) rather than linearly.
        why: why this range (the report's table).
    """

    name: str
    label: str
    low: float
    high: float
    nominal: float
    log2: bool = False
    why: str = ""

    def __post_init__(self) -> None:
        if not self.low < self.high:
            raise ValueError(f"{self.name}: expected low < high, got {self.low}, {self.high}")
        if self.log2 and self.low <= 0:
            raise ValueError(f"{self.name}: a log2 factor needs low > 0, got {self.low}")

    def value(self, u: float) -> float:
        """The factor's value at position ``u`` in [0, 1] of its range."""
        if not 0.0 <= u <= 1.0:
            raise ValueError(f"{self.name}: expected a position in [0, 1], got {u}")
        if self.log2:
            a, b = math.log2(self.low), math.log2(self.high)
            return float(2.0 ** (a + u * (b - a)))
        return float(self.low + u * (self.high - self.low))

    @property
    def range_text(self) -> str:
        """The range as the report prints it."""
        unit = "x" if self.log2 else ""
        return f"{self.low:g}{unit} - {self.high:g}{unit} (default {self.nominal:g}{unit})"


#: The style traits ``style_mismatch`` moves (where a person cuts, lifts and dumps).
STYLE_TRAITS = {"entry_radius_m": (0.2, 0.9), "dig_depth_m": (0.005, 0.1),
                "drag_length_m": (0.03, 0.4), "wall_clearance_m": (0.0, 0.3),
                "dump_radius_m": (0.2, 0.9), "carry_angle_rad": (-math.pi, math.pi)}

#: The factors (8): each moves the location or scale of one or a few trait distributions
#: of the novice population; each range brackets the default (set a priori, docs/method.md §7) by
#: what the literature and the rig leave open. Positions on a 4-level Morris grid.
FACTORS: tuple[Factor, ...] = (
    Factor("style_mismatch", "centre of the style distributions (dig entry, depth, drag "
           "length, wall clearance, dump radius, carry angle), from the demonstrator's own "
           "style (0) through the default novices' (1) and beyond", 0.0, 1.5, 1.0,
           why="0: novices aim where the skilled demonstrator (whose subgoals BSC learns) "
               "aims; 1.5: half as far again as the default novices"),
    Factor("max_axes_mean", "mean number of stick axes moved at once (novices draw 1, 2 or "
           "3 with this mean)", 1.0, 2.5, 1.4,
           why="1: strictly one axis at a time (the operating guide's rule); 2.5: half the "
               "novices move three axes, short of the skilled operator's four"),
    Factor("model_accuracy_low", "lower end of the inverse model's accuracy (drawn "
           "uniformly over a 0.4-wide interval from here)", 0.0, 0.6, 0.0,
           why="0: the guide's one-axis rule for the least accurate novice (default); 0.6: "
               "even the least accurate novice is mostly coordinated"),
    Factor("slip_scale", "rate of inverse-model slips: boom/stick mix-ups and wrong-way "
           "pushes (both distributions scaled)", 0.25, 2.0, 1.0, log2=True,
           why="0.01-0.05 slips/s by default, no published rate for a 1/12 rig: a factor 4 "
               "down to a factor 2 up"),
    Factor("hesitation_scale", "the hesitation part of the pauses between phases (the "
           "share of a cycle spent hesitating rather than moving; the pace scale no longer "
           "multiplies it, issue 29)", 0.25, 2.0, 1.0, log2=True,
           why="after recalibration to the same cycle time, 0.25 makes slow motion and 2 "
               "makes pauses the slow part; pauses cannot be assisted, motion can"),
    Factor("hesitation_p", "the share of phase changes that bring a hesitation (the rest "
           "are the Hick-Hyman decision alone)", tw.HESITATION_P_BOUNDS[0],
           tw.HESITATION_P_BOUNDS[1], tw.HESITATION_P,
           why="no published figure: a quarter of the phase changes to every one "
               "(trench_operator.HESITATION_P_BOUNDS)"),
    Factor("compliance", "how much of a push a novice withdraws when the machine already "
           "moves the bucket toward its goal (1: lets go, 0: pushes against)", 0.0, 1.0,
           tw.WORKSPACE_NOVICE.compliance,
           why="no published figure for excavator operators: the whole range; 0 is an "
               "operator who fights any motion it did not command"),
    Factor("motor_noise_scale", "signal-dependent motor noise (its distribution scaled)",
           0.5, 2.0, 1.0, log2=True,
           why="default 0.1-0.3, inside the 0.05-0.3 of the motor-control literature "
               "(docs/method.md §7); halved to doubled"),
    Factor("reaction_delay_scale", "reaction delay (its distribution scaled)", 0.6, 1.6, 1.0,
           why="default 0.25-0.5 s; 0.15-0.3 s (alert, simple reaction) to 0.4-0.8 s "
               "(choice reaction under load)"),
    Factor("precision_scale", "the precision a novice settles for: its position tolerance "
           "distribution and its bucket-angle tolerance (scaled)", 0.5, 2.0, 1.0, log2=True,
           why="default 25-45 mm and 0.25 rad; half (fine positioning, which BSC's pull "
               "could shorten) to double (coarse, little to assist)"),
)
FACTOR_NAMES = tuple(f.name for f in FACTORS)


@dataclass(frozen=True)
class Size:
    """The sizes of a sensitivity run.

    Attributes:
        trajectories: Morris trajectories ``r`` (``r * (k + 1)`` variants for ``k``
            factors).
        candidates: trajectories drawn before the ``r`` most spread out are kept (SALib's
            optimal trajectories; at most ``r``: all are kept).
        levels: Morris grid levels.
        factors: the factors varied (names from :data:`FACTORS`).
        calibration_operators: calibration novices per variant (split over the two
            calibration populations).
        eval_operators: evaluation novices per variant (each manual and with BSC).
        cycles: cycles per run.
        tolerance: the recalibration's acceptance band (relative error of the mean).
        max_rounds: recalibration rounds at most.
    """

    trajectories: int
    candidates: int
    levels: int
    factors: tuple[str, ...]
    calibration_operators: int
    eval_operators: int
    cycles: int
    tolerance: float
    max_rounds: int

    def __post_init__(self) -> None:
        for name in ("trajectories", "candidates", "calibration_operators", "eval_operators",
                     "cycles", "max_rounds"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}: expected an integer >= 1, got {value!r}")
        if self.levels < 2 or self.levels % 2:
            raise ValueError(f"levels: expected an even number >= 2, got {self.levels}")
        unknown = sorted(set(self.factors) - set(FACTOR_NAMES))
        if unknown or not self.factors:
            raise ValueError(f"factors: expected names from {list(FACTOR_NAMES)}, got "
                             f"{list(self.factors)}")
        if not 0.0 < self.tolerance < 1.0:
            raise ValueError(f"tolerance: expected a fraction in (0, 1), got {self.tolerance}")

    @property
    def n_variants(self) -> int:
        """Morris variants (the unmodified population comes on top)."""
        return self.trajectories * (len(self.factors) + 1)


#: The broad screening over every factor (for ``run(..., size=BROAD)`` from Python; the
#: default until issue 29's second round). Arithmetic, measured on this 2-core machine
#: (shared): a 3-cycle run of a novice recalibrated to ~63 s per cycle simulates ~190 s
#: in 2.2-3.6 s of one core. With 8 factors: 46 variants, 1500 runs in 52.3 min (the run
#: of 2026-12-15, load 4-7); with 10, about 56 variants and 65 min. Its answer then:
#: 6 novices per variant leave an effect a standard error of 23.6 points and noise alone
#: a Morris mu* of about 40, above every factor's mu* less its CI.
BROAD = Size(trajectories=5, candidates=20, levels=4, factors=FACTOR_NAMES,
             calibration_operators=6, eval_operators=6, cycles=3, tolerance=0.05,
             max_rounds=5)
#: The factors of issue 29's question: the parts of a pause (how long a hesitation
#: lasts, how often one comes), the precision a novice settles for (its goal tolerance)
#: and its compliance with the machine's motion.
PAUSE_GOAL_COMPLIANCE = ("hesitation_scale", "hesitation_p", "precision_scale", "compliance")
#: The default sizes: those 4 factors, 5 trajectories (25 variants + the unmodified
#: population), 36 evaluation novices per variant. Why 36 (issue 29, deliverable 6: the
#: noise's mu* below half the largest factor's): the run of 2026-12-24 at 36 (2,000
#: runs, 31.8 min on 2 shared cores) gave, by the median change and a noise floor that
#: took the variants as independent, noise 46 against a largest factor of 51; the same
#: runs by the geometric mean change and the paired floor give noise 34 against 75. At
#: 12 (the default before) the paired noise would be sqrt(3) times that, 58, above the
#: half. The tolerance is the default population's own acceptance band (5 %,
#: ``benchmarks/calibrate_workspace_operators.py``).
DEFAULT = dataclasses.replace(BROAD, factors=PAUSE_GOAL_COMPLIANCE, eval_operators=36)
#: The quick sizes (tests, ``--operators 1`` or ``2``): one trajectory over two factors
#: (3 variants + the unmodified population), 2 calibration novices, 1-cycle runs, a
#: looser band. It checks the machinery, not the question.
QUICK = Size(trajectories=1, candidates=1, levels=4,
             factors=("hesitation_scale", "max_axes_mean"), calibration_operators=2,
             eval_operators=2, cycles=1, tolerance=0.10, max_rounds=3)


def size_of(opts: Options) -> Size:
    """The sizes a run uses.

    :data:`QUICK` when ``opts.operators`` is at most its ``eval_operators``, else
    :data:`DEFAULT`; ``opts.operators`` and ``opts.cycles`` replace the evaluation
    novices and the cycles per run where given.
    """
    base = QUICK if opts.operators is not None and opts.operators <= QUICK.eval_operators \
        else DEFAULT
    return dataclasses.replace(base, eval_operators=opts.operators or base.eval_operators,
                               cycles=opts.cycles or base.cycles)


# ------------------------------------------------------------------ variants


def _round(x: float) -> float:
    """``x`` to 6 significant digits (run ids stay the same across platforms)."""
    return float(f"{x:.6g}")


def _scaled_spec(name: str, spec: tuple[str, Any, Any], k: float,
                 high: float | None = None) -> list[Any]:
    """A distribution scaled by ``k`` (uniform: both ends; lognormal: the mean)."""
    kind, a, b = spec
    if kind == "uniform":
        lo, hi = a * k, b * k
        if high is not None:
            lo, hi = min(lo, high), min(hi, high)
        return ["uniform", _round(lo), _round(hi)]
    if kind == "lognormal":
        return ["lognormal", _round(a * k), b]
    raise ValueError(f"{name}: cannot scale a {kind!r} distribution (expected uniform or "
                     "lognormal)")


def _default(name: str) -> tuple[str, Any, Any]:
    spec = tw.NOVICE_DISTRIBUTIONS.get(name)
    if spec is None:
        raise ValueError(f"{name}: not among the novice population's distributions "
                         f"{sorted(tw.NOVICE_DISTRIBUTIONS)}")
    return spec


def _same(a: Any, b: Any) -> bool:
    """Whether two distribution specs are the same (tuples and lists alike)."""
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    return bool(a == b)


def variant_overrides(values: dict[str, float]) -> dict[str, Any]:
    """The population overrides of a variant (``workspace_novices`` keywords).

    Args:
        values: factor name -> value (factors not given stay at their nominal value).

    Returns:
        ``{"distributions": {...}, "hesitation_scale": h, "angle_tol_rad": a}``, each key
        only where it differs from the unmodified population (so the unmodified
        population's runs are those of the default population). Distributions keep
        their kind, so with the same seed every person keeps its quantile in each.
    """
    by_name = {f.name: f for f in FACTORS}
    unknown = sorted(set(values) - set(by_name))
    if unknown:
        raise ValueError(f"values: unknown factor(s) {unknown}; expected {list(FACTOR_NAMES)}")
    v = {f.name: float(values.get(f.name, f.nominal)) for f in FACTORS}
    dists: dict[str, list[Any]] = {}
    w = v["style_mismatch"]
    for name, (lo, hi) in STYLE_TRAITS.items():
        kind, a, b = _default(name)
        if kind != "uniform":
            raise ValueError(f"{name}: style_mismatch expects a uniform distribution, "
                             f"got {kind!r}")
        shift = (w - 1.0) * (0.5 * (a + b) - getattr(tw.WORKSPACE_SKILLED, name))
        dists[name] = ["uniform", _round(min(max(a + shift, lo), hi)),
                       _round(min(max(b + shift, lo), hi))]
    m = v["max_axes_mean"]
    if m <= 2.0:
        dists["max_axes"] = ["choice", [1, 2], [_round(2.0 - m), _round(m - 1.0)]]
    else:
        dists["max_axes"] = ["choice", [1, 2, 3], [0.0, _round(3.0 - m), _round(m - 2.0)]]
    kind, a, b = _default("model_accuracy")
    width = b - a
    low = v["model_accuracy_low"]
    dists["model_accuracy"] = ["uniform", _round(low), _round(min(low + width, 1.0))]
    for name in ("swap_per_s", "wrong_direction_per_s"):
        dists[name] = _scaled_spec(name, _default(name), v["slip_scale"])
    dists["motor_noise"] = _scaled_spec("motor_noise", _default("motor_noise"),
                                        v["motor_noise_scale"], high=2.0)
    dists["reaction_delay_s"] = _scaled_spec("reaction_delay_s", _default("reaction_delay_s"),
                                             v["reaction_delay_scale"], high=3.0)
    dists["position_tol_m"] = _scaled_spec("position_tol_m", _default("position_tol_m"),
                                           v["precision_scale"], high=0.2)
    changed = {k: d for k, d in dists.items() if not _same(d, _default(k))}
    out: dict[str, Any] = {}
    if changed:
        out["distributions"] = changed
    if not math.isclose(v["hesitation_scale"], 1.0):
        out["hesitation_scale"] = _round(v["hesitation_scale"])
    for name in ("hesitation_p", "compliance"):
        if not math.isclose(v[name], getattr(tw.WORKSPACE_NOVICE, name)):
            out[name] = _round(v[name])
    if not math.isclose(v["precision_scale"], 1.0):
        out["angle_tol_rad"] = _round(min(tw.WORKSPACE_NOVICE.angle_tol_rad *
                                          v["precision_scale"], 1.5))
    return out


def design(size: Size) -> tuple[dict[str, Any], np.ndarray]:
    """The Morris design: SALib's problem (unit ranges) and the positions, one row each."""
    try:
        from SALib.sample import morris as morris_sample
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise ImportError("the sensitivity experiment needs SALib: pip install SALib") from exc
    problem = {"num_vars": len(size.factors), "names": list(size.factors),
               "bounds": [[0.0, 1.0]] * len(size.factors)}
    optimal = size.trajectories if size.candidates > size.trajectories else None
    x = morris_sample.sample(problem, N=max(size.candidates, size.trajectories),
                             num_levels=size.levels, optimal_trajectories=optimal,
                             seed=DESIGN_SEED)
    return problem, np.round(np.asarray(x, dtype=float), 9)


@dataclass(frozen=True)
class Variant:
    """One sampled population.

    Attributes:
        key: ``"default"`` or ``"m<row>"`` (row of the Morris design).
        positions: factor name -> position in [0, 1] of its range (Morris rows only).
        values: factor name -> value (every factor).
        overrides: the population overrides (:func:`variant_overrides`).
    """

    key: str
    positions: dict[str, float]
    values: dict[str, float]
    overrides: dict[str, Any]


def variants(size: Size) -> tuple[dict[str, Any], list[Variant]]:
    """The unmodified population and the Morris design's variants, in design order."""
    problem, x = design(size)
    by_name = {f.name: f for f in FACTORS}
    nominal = {f.name: f.nominal for f in FACTORS}
    out = [Variant("default", {}, nominal, variant_overrides({}))]
    for row, pos in enumerate(x):
        positions = dict(zip(size.factors, (float(p) for p in pos), strict=True))
        values = {**nominal, **{k: _round(by_name[k].value(u)) for k, u in positions.items()}}
        out.append(Variant(f"m{row:02d}", positions, values, variant_overrides(values)))
    return problem, out


# ------------------------------------------------------------------ runs


def _operator(population_seed: int, index: int, overrides: dict[str, Any],
              pace: float, extra: dict[str, Any] | None = None) -> OperatorSpec:
    items = {**overrides, "pace_scale": pace, **(extra or {})}
    return OperatorSpec(population_seed=population_seed, index=index,
                        overrides=tuple(sorted(items.items())))


def calibration_people(size: Size) -> list[tuple[int, int, int]]:
    """``(population seed, index, env seed)`` of the calibration novices."""
    pops = CALIBRATION_POPULATION_SEEDS
    per = math.ceil(size.calibration_operators / len(pops))
    if per > CALIBRATION_PER_POPULATION:
        raise ValueError(f"calibration_operators: at most {CALIBRATION_PER_POPULATION} per "
                         f"calibration population, got {size.calibration_operators}")
    out: list[tuple[int, int, int]] = []
    for i in range(per):
        for k, pop in enumerate(pops):
            if len(out) < size.calibration_operators:
                out.append((pop, i, CALIBRATION_SEED_BASE + k * CALIBRATION_PER_POPULATION + i))
    return sorted(out)


def run_cycle_time(rows: pd.DataFrame) -> pd.Series:
    """Per run id: its mean cycle time [s].

    A run that did not finish its cycles counts as its episode's length over the cycles
    it finished (at least one), a lower bound (as in
    ``benchmarks/calibrate_workspace_operators.py``).
    """
    out = {}
    for rid, g in rows.groupby("run_id"):
        done = int(g["completed_cycles"].iloc[0])
        if done >= int(g["cycles_requested"].iloc[0]):
            out[rid] = float(g["cycle_time_s"].mean())
        else:
            out[rid] = float(g["episode_time_s"].iloc[0]) / max(done, 1)
    return pd.Series(out, dtype=float)


def next_pace(points: list[tuple[float, float]], target: float) -> float:
    """The next ``pace_scale`` to try, from ``(pace, cycle time)`` points so far.

    In log space (``x = ln pace``, ``y = ln(T / target)``): with one point, a power law
    of exponent :data:`ASSUMED_EXPONENT`; with a bracket (a point below and one above
    the target), regula falsi between its tightest ends, or bisection where that falls
    in the outer fifths; otherwise a secant through the two points nearest the target
    (slope clipped to 0.1-1.5, :data:`ASSUMED_EXPONENT` if it is not positive). Steps
    are at most a factor :data:`MAX_STEP`, paces within :data:`PACE_BOUNDS`.
    """
    if not points:
        raise ValueError("points: expected at least one (pace, cycle time) point")
    xs = np.log([p for p, _ in points])
    ys = np.log([t / target for _, t in points])
    below, above = ys < 0, ys > 0
    best = int(np.argmin(np.abs(ys)))
    if below.any() and above.any():
        i = int(np.flatnonzero(below)[np.argmax(xs[below])])  # fastest too fast ...
        j = int(np.flatnonzero(above)[np.argmin(xs[above])])  # ... slowest too slow
        x0, x1, y0, y1 = xs[i], xs[j], ys[i], ys[j]
        if x1 > x0:
            x = x0 - y0 * (x1 - x0) / (y1 - y0)
            frac = (x - x0) / (x1 - x0)
            if not 0.2 <= frac <= 0.8:
                x = 0.5 * (x0 + x1)
        else:  # not monotone here: step from the best point with the assumed slope
            x = xs[best] - ys[best] / ASSUMED_EXPONENT
    elif len(points) == 1:
        x = xs[0] - ys[0] / ASSUMED_EXPONENT
    else:
        order = np.argsort(np.abs(ys))[:2]
        a, b = int(order[0]), int(order[1])
        slope = (ys[a] - ys[b]) / (xs[a] - xs[b]) if xs[a] != xs[b] else math.nan
        slope = ASSUMED_EXPONENT if not slope > 0 else float(np.clip(slope, 0.1, 1.5))
        x = xs[a] - ys[a] / slope
    x = float(np.clip(x, xs[best] - math.log(MAX_STEP), xs[best] + math.log(MAX_STEP)))
    pace = float(np.clip(math.exp(x), *PACE_BOUNDS))
    return float(f"{pace:.4g}")


@dataclass
class Calibration:
    """A variant's recalibration: the points tried and the pace chosen."""

    points: list[tuple[float, float]]
    pace: float
    cycle_time_s: float
    converged: bool

    @property
    def rounds(self) -> int:
        """Rounds of calibration runs."""
        return len(self.points)


def recalibrate(opts: Options, size: Size, vs: list[Variant],
                log: Callable[[str], None]) -> dict[str, Calibration]:
    """Recalibrate every variant's ``pace_scale`` (rounds of batched calibration runs)."""
    people = calibration_people(size)
    env = env_of(opts, ex.ENV_ID)
    start = float(f"{float(tw.CALIBRATED.get('pace_scale', 1.0)):.4g}")
    points: dict[str, list[tuple[float, float]]] = {v.key: [] for v in vs}
    trying = {v.key: start for v in vs}
    done: dict[str, Calibration] = {}
    for rnd in range(size.max_rounds):
        batch: dict[str, list[RunSpec]] = {}
        for v in vs:
            if v.key in done:
                continue
            batch[v.key] = [RunSpec(experiment=EXPERIMENT, condition="manual",
                                    stage="calibration",
                                    operator=_operator(pop, i, v.overrides, trying[v.key]),
                                    seed=seed, cycles=size.cycles, env_id=env,
                                    env_kwargs=opts.env_kwargs)
                            for pop, i, seed in people]
        if not batch:
            break
        log(f"calibration round {rnd + 1}: {len(batch)} variant(s) x {len(people)} runs")
        rows = run_specs(opts, [s for specs in batch.values() for s in specs])
        per_run = run_cycle_time(rows)
        for key, specs in batch.items():
            t = float(np.mean([per_run[s.run_id] for s in specs]))
            points[key].append((trying[key], t))
            if abs(t / TARGET_CYCLE_S - 1.0) <= size.tolerance:
                done[key] = Calibration(points[key], trying[key], t, True)
                continue
            nxt = next_pace(points[key], TARGET_CYCLE_S)
            if any(math.isclose(nxt, p) for p, _ in points[key]):  # no new pace to try
                done[key] = _best(points[key], size.tolerance)
            trying[key] = nxt
    for v in vs:
        if v.key not in done:
            done[v.key] = _best(points[v.key], size.tolerance)
    return done


def _best(points: list[tuple[float, float]], tolerance: float) -> Calibration:
    pace, t = min(points, key=lambda p: abs(math.log(p[1] / TARGET_CYCLE_S)))
    return Calibration(points, pace, t, abs(t / TARGET_CYCLE_S - 1.0) <= tolerance)


def evaluation_specs(opts: Options, size: Size, v: Variant, pace: float,
                     model_path: pathlib.Path) -> list[RunSpec]:
    """The variant's novices, manual then with BSC, on evaluation seeds."""
    specs = []
    env = env_of(opts, ex.ENV_ID)
    for i in range(size.eval_operators):
        assisted_first = opts.counterbalance and i % 2 == 1
        order = ("bsc", "manual") if assisted_first else ("manual", "bsc")
        for position, cond in enumerate(order):
            extra: dict[str, Any] = {}
            prior = 0
            if opts.practice_cycles:
                extra["practice_cycles"] = opts.practice_cycles
                prior = position * size.cycles
            op = _operator(opts.population_seed, i, v.overrides, pace, extra)
            specs.append(RunSpec(
                experiment=EXPERIMENT, condition=cond, stage="evaluation",
                operator=dataclasses.replace(op, prior_cycles=prior),
                seed=opts.seed_base + EVAL_SEED_OFFSETS[cond] + i, cycles=size.cycles,
                model_path=str(model_path) if cond == "bsc" else None, env_id=env,
                env_kwargs=opts.env_kwargs))
    return specs


def geometric_change_pct(log_ratios: Any) -> float:
    """The geometric mean of paired ratios as a change [%]: ``100 (exp(mean ln r) - 1)``.

    Cycle times are positive and skewed, and a few novices whom BSC stalls multiply
    theirs: on the log scale each novice's ratio counts by its size without dominating,
    and the mean of 36 uses every novice (the median of 36 has about two thirds of its
    efficiency on a symmetric spread). NaN when no ratio is finite.
    """
    a = np.asarray(log_ratios, dtype=float)
    a = a[np.isfinite(a)]
    return float(100.0 * math.expm1(float(a.mean()))) if a.size else math.nan


def novice_times(specs: list[RunSpec], rows: pd.DataFrame) -> pd.DataFrame:
    """Per novice of a variant: its manual and BSC cycle times [s] and their log ratio.

    Columns ``novice`` (its index in the population), ``manual_s``, ``bsc_s``,
    ``log_ratio`` (``ln(T_bsc / T_manual)``), ``manual_id``, ``bsc_id``; cycle times
    from :func:`run_cycle_time`; novices without both runs are left out.
    """
    per_run = run_cycle_time(rows)
    by: dict[int, dict[str, str]] = {}
    for s in specs:
        by.setdefault(s.operator.index, {})[s.condition] = s.run_id
    out = []
    for index, ids in sorted(by.items()):
        if set(ids) != {"manual", "bsc"}:
            continue
        tm, tb = float(per_run[ids["manual"]]), float(per_run[ids["bsc"]])
        out.append({"novice": index, "manual_s": tm, "bsc_s": tb,
                    "log_ratio": math.log(tb / tm) if tm > 0 and tb > 0 else math.nan,
                    "manual_id": ids["manual"], "bsc_id": ids["bsc"]})
    return pd.DataFrame(out, columns=["novice", "manual_s", "bsc_s", "log_ratio",
                                      "manual_id", "bsc_id"])


def variant_effect(specs: list[RunSpec], rows: pd.DataFrame) -> dict[str, float]:
    """A variant's paired effect: geometric mean (and median, mean) cycle-time change [%].

    Per novice, the ratio ``T_bsc / T_manual`` with each run's cycle time from
    :func:`run_cycle_time`; the effect is :func:`geometric_change_pct` of the ratios, its
    standard error a bootstrap over novices; ``median_change_pct`` and
    ``mean_change_pct`` are of ``100 (T_bsc - T_manual) / T_manual``.
    """
    runs = rows.drop_duplicates("run_id").set_index("run_id")
    times = novice_times(specs, rows)
    change, sand, match, dist, unfinished = [], [], [], [], 0
    kg = rows[rows["cycle"] > 0].groupby("run_id")["cycle_kg"].mean()
    for p in times.itertuples():
        ids = {"manual": p.manual_id, "bsc": p.bsc_id}
        tm, tb = p.manual_s, p.bsc_s
        change.append(100.0 * (tb - tm) / tm)
        km, kb = kg.get(ids["manual"], math.nan), kg.get(ids["bsc"], math.nan)
        sand.append(100.0 * (kb - km) / km if km > 0 else math.nan)
        r = runs.loc[ids["bsc"]]
        match.append(float(r["intent_match"]))
        dist.append(float(r["goal_to_subgoal_m"]))
        unfinished += sum(int(runs.loc[ids[c], "completed_cycles"]) <
                          int(runs.loc[ids[c], "cycles_requested"]) for c in ids)

    def med(x: list[float]) -> float:
        a = np.asarray(x, dtype=float)
        return float(np.nanmedian(a)) if np.isfinite(a).any() else math.nan

    logs = times["log_ratio"].to_numpy(dtype=float)
    return {"effect_pct": geometric_change_pct(logs),
            "effect_se_pct": bootstrap_se(list(logs), stat=geometric_change_pct),
            "median_change_pct": med(change),
            "mean_change_pct": float(np.mean(change)) if change else math.nan,
            "n_pairs": len(change), "faster_with_bsc": int(np.sum(np.asarray(change) < 0)),
            "eval_manual_cycle_s": float(np.mean(times["manual_s"].to_numpy()))
            if len(times) else math.nan,
            "eval_bsc_cycle_s": float(np.mean(times["bsc_s"].to_numpy()))
            if len(times) else math.nan,
            "sand_change_pct": med(sand), "intent_match": med(match),
            "goal_to_subgoal_m": med(dist), "unfinished_runs": unfinished}


def bootstrap_se(changes: list[float], n_boot: int = BOOTSTRAP,
                 stat: Callable[[Any], float] | None = None) -> float:
    """Bootstrap standard error of ``stat`` (default: the median) of ``changes``.

    Resampling novices: the sampling noise of one variant's effect, taken alone.
    """
    a = np.asarray(changes, dtype=float)
    a = a[np.isfinite(a)]
    if a.size < 2:
        return math.nan
    rng = np.random.default_rng(DESIGN_SEED)
    idx = rng.integers(0, a.size, size=(n_boot, a.size))
    if stat is None:
        return float(np.median(a[idx], axis=1).std(ddof=1))
    return float(np.std([stat(a[i]) for i in idx], ddof=1))


def paired_noise_mu_star(steps: list[tuple[pd.Series, pd.Series]], levels: int,
                         n_boot: int = STEP_BOOTSTRAP) -> float:
    """The mu* that sampling noise alone gives, from the design's own steps [pp per range].

    ``steps``: per Morris step, the two variants' per-novice log ratios, indexed by
    novice. The variants run the same novices on the same seeds, so per step the
    bootstrap resamples novices *jointly* and takes the standard error of the difference
    of the two :func:`geometric_change_pct` effects. With no factor effect an elementary
    effect is that difference over the step ``levels / (2 (levels - 1))`` of the range,
    and its mean absolute value ``sqrt(2 / pi)`` times its sd: averaged over the steps.
    (:func:`noise_mu_star` is the same for independent variants.)
    """
    step = levels / (2.0 * (levels - 1))
    rng = np.random.default_rng(DESIGN_SEED)
    ses = []
    for a, b in steps:
        both = pd.concat([a, b], axis=1, join="inner").dropna().to_numpy(dtype=float)
        if len(both) < 2:
            continue
        idx = rng.integers(0, len(both), size=(n_boot, len(both)))
        d = [geometric_change_pct(both[i, 1]) - geometric_change_pct(both[i, 0]) for i in idx]
        ses.append(float(np.std(d, ddof=1)))
    if not ses:
        return math.nan
    return float(np.mean(ses) / step * math.sqrt(2.0 / math.pi))


def morris_steps(table: pd.DataFrame, changes: pd.DataFrame,
                 k: int) -> list[tuple[pd.Series, pd.Series]]:
    """The design's steps: consecutive Morris variants of each trajectory (``k + 1`` each).

    Each as the two variants' per-novice log ratios (``changes``: :func:`novice_times`
    rows with a ``variant`` column), for :func:`paired_noise_mu_star`.
    """
    by = {v: g.set_index("novice")["log_ratio"] for v, g in changes.groupby("variant")}
    keys = table.loc[table["kind"] == "morris", "variant"].tolist()
    out = []
    for t in range(len(keys) // (k + 1)):
        traj = keys[t * (k + 1):(t + 1) * (k + 1)]
        out += [(by[a], by[b]) for a, b in zip(traj[:-1], traj[1:], strict=True)
                if a in by and b in by]
    return out


def noise_mu_star(se_pct: float, levels: int) -> float:
    """The mu* that sampling noise alone would give, were the variants independent [pp].

    An elementary effect is the difference of two variants' effects (each with standard
    error ``se_pct``) over the Morris step ``levels / (2 (levels - 1))`` of the range;
    with no factor effect it is normal with sd ``sqrt(2) se / step``, and its mean
    absolute value is that sd times ``sqrt(2 / pi)``.
    """
    step = levels / (2.0 * (levels - 1))
    return float(math.sqrt(2.0) * se_pct / step * math.sqrt(2.0 / math.pi))


def verdict(effect_pct: float) -> str:
    """``helps``, ``hurts`` or ``none`` for a paired cycle-time change [%]."""
    if not math.isfinite(effect_pct):
        return "unknown"
    if effect_pct < -BAND_PCT:
        return "helps"
    if effect_pct > BAND_PCT:
        return "hurts"
    return "none"


# ------------------------------------------------------------------ analysis and report


def morris_indices(problem: dict[str, Any], positions: np.ndarray, y: np.ndarray,
                   levels: int) -> pd.DataFrame:
    """Morris mu*, its 95 % bootstrap interval, mu and sigma per factor (SALib).

    Positions are in unit ranges, so each index is in percentage points of the effect
    per full range of the factor. Trajectories with a missing output are left out.
    """
    from SALib.analyze import morris as morris_analyze

    k = problem["num_vars"]
    traj = y.reshape(-1, k + 1)
    keep = np.isfinite(traj).all(axis=1)
    empty = pd.DataFrame({"factor": problem["names"], "mu_star": math.nan,
                          "mu_star_conf": math.nan, "mu": math.nan, "sigma": math.nan})
    if not keep.any():
        return empty
    x = positions.reshape(-1, k + 1, k)[keep].reshape(-1, k)
    with warnings.catch_warnings():  # one trajectory: sigma is undefined (nan), say so
        warnings.simplefilter("ignore", RuntimeWarning)
        res = morris_analyze.analyze(problem, x, traj[keep].ravel(), num_levels=levels,
                                     num_resamples=1000, seed=DESIGN_SEED)
    return pd.DataFrame({"factor": list(res["names"]),
                         "mu_star": np.asarray(res["mu_star"], dtype=float),
                         "mu_star_conf": np.asarray(res["mu_star_conf"], dtype=float),
                         "mu": np.asarray(res["mu"], dtype=float),
                         "sigma": np.asarray(res["sigma"], dtype=float),
                         "trajectories": int(keep.sum())}
                        ).sort_values("mu_star", ascending=False, kind="stable")


def figure(indices: pd.DataFrame, table: pd.DataFrame, path: pathlib.Path,
           noise: float = math.nan) -> pathlib.Path:
    """Morris mu* vs sigma (left, with the mu* of noise alone); effect vs the top factor."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    ok = indices.dropna(subset=["mu_star"])
    a1.scatter(ok["mu_star"], ok["sigma"], color="C0")
    for _, r in ok.iterrows():
        a1.annotate(r["factor"], (r["mu_star"], r["sigma"]), fontsize=8,
                    xytext=(3, 3), textcoords="offset points")
    top = float(max(ok["mu_star"].max(), ok["sigma"].max(), 1.0)) if len(ok) else 1.0
    a1.plot([0, top], [0, top], color="0.7", lw=0.8, ls="--")
    if math.isfinite(noise):
        a1.axvline(noise, color="C3", lw=1.0, ls=":", label="mu* of sampling noise alone")
        a1.legend(loc="lower right", fontsize=8)
    a1.set_xlabel("Morris mu* [pp of cycle-time change per range]")
    a1.set_ylabel("Morris sigma [pp per range]")
    a1.set_title("which traits drive the BSC effect")
    a1.grid(alpha=0.3)
    morris = table[table["kind"] == "morris"]
    name = str(ok.iloc[0]["factor"]) if len(ok) else FACTOR_NAMES[0]
    colors = {"helps": "C2", "hurts": "C3", "none": "0.5", "unknown": "k"}
    a2.scatter(morris[name], morris["effect_pct"],
               c=[colors[c] for c in morris["verdict"]], s=22)
    nominal = table[table["kind"] == "default"]
    if len(nominal):
        a2.scatter(nominal[name], nominal["effect_pct"], marker="*", s=160, color="k",
                   label="unmodified population")
        a2.legend(loc="best", fontsize=8)
    a2.axhspan(-BAND_PCT, BAND_PCT, color="0.9", zorder=0)
    a2.axhline(0.0, color="0.6", lw=0.8)
    a2.set_xlabel(name)
    a2.set_ylabel("paired cycle-time change (geometric mean), BSC vs manual [%]")
    a2.set_title("effect per variant vs the top factor")
    a2.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sensitivity(opts: Options) -> pathlib.Path:
    """How robust the BSC effect is: Morris screening of the novices' trait distributions."""
    t0 = time.perf_counter()
    size = size_of(opts)
    opts = dataclasses.replace(opts, operators=size.eval_operators, cycles=size.cycles)
    messages: list[str] = []

    def log(text: str) -> None:
        messages.append(text)
        if opts.progress:
            print(f"sensitivity: {text}", flush=True)

    problem, vs = variants(size)
    log(f"{len(vs)} variants ({size.trajectories} trajectories x {len(size.factors) + 1} + "
        "the unmodified population)")
    model_path = ex.learned_model(opts, "skilled")
    cal = recalibrate(opts, size, vs, log)
    log(f"evaluation: {len(vs)} variants x {size.eval_operators} novices x 2 conditions")
    specs = {v.key: evaluation_specs(opts, size, v, cal[v.key].pace, model_path) for v in vs}
    rows = run_specs(opts, [s for ss in specs.values() for s in ss])
    by_name = {f.name: f for f in FACTORS}
    records, changes = [], []
    for v in vs:
        c = cal[v.key]
        mine = rows[rows["run_id"].isin({s.run_id for s in specs[v.key]})]
        eff = variant_effect(specs[v.key], mine)
        changes.append(novice_times(specs[v.key], mine).assign(variant=v.key))
        records.append({"variant": v.key, "kind": "default" if v.key == "default" else "morris",
                        **{f: v.values[f] for f in FACTOR_NAMES},
                        **{f"pos_{k}": u for k, u in v.positions.items()},
                        "pace_scale": c.pace, "calibration_cycle_s": c.cycle_time_s,
                        "calibration_rounds": c.rounds, "within_tolerance": c.converged,
                        "calibration_points": json.dumps(c.points), **eff,
                        "verdict": verdict(eff["effect_pct"]),
                        "overrides": json.dumps(v.overrides, sort_keys=True)})
    table = pd.DataFrame(records)
    table.to_csv(opts.out / "variants.csv", index=False)
    per_novice = pd.concat(changes, ignore_index=True)
    per_novice.to_csv(opts.out / "novices.csv", index=False)
    noise = paired_noise_mu_star(morris_steps(table, per_novice, len(size.factors)),
                                 size.levels)
    morris = table[table["kind"] == "morris"]
    y = morris["effect_pct"].to_numpy(dtype=float)
    positions = morris[[f"pos_{k}" for k in size.factors]].to_numpy(dtype=float)
    indices = morris_indices(problem, positions, y, size.levels)
    indices.to_csv(opts.out / "morris.csv", index=False)
    fig = figure(indices, table, opts.out / "fig_sensitivity.png", noise=noise)
    lines = report_lines(opts, size, table, indices, fig, model_path, by_name,
                         time.perf_counter() - t0, noise)
    return write_report(opts, lines)


def _pct(x: np.ndarray, q: float) -> float:
    x = x[np.isfinite(x)]
    return float(np.percentile(x, q)) if x.size else math.nan


def _distribution(morris: pd.DataFrame, prefix: str = "") -> dict[str, Any]:
    y = morris["effect_pct"].to_numpy(dtype=float)
    n = int(np.isfinite(y).sum())
    shares = {k: float((morris["verdict"] == k).sum()) / n if n else math.nan
              for k in ("helps", "hurts", "none")}
    return {f"{prefix}n_variants": n, f"{prefix}median_pct": _pct(y, 50),
            f"{prefix}p5_pct": _pct(y, 5), f"{prefix}p95_pct": _pct(y, 95),
            **{f"{prefix}share_{k}": v for k, v in shares.items()}}


def summary(table: pd.DataFrame, levels: int = 4,
            paired_noise: float = math.nan) -> dict[str, Any]:
    """The effect's distribution over the Morris variants and the verdict shares.

    Also over the variants whose recalibration landed within tolerance (``landed_``),
    and the sampling noise: the median bootstrap SE of a variant's effect, the mu* that
    noise would give were the variants independent (:func:`noise_mu_star`) and the one
    the design's paired steps give (``paired_noise``, :func:`paired_noise_mu_star`).
    """
    morris = table[table["kind"] == "morris"]
    default = table[table["kind"] == "default"]
    se = float(np.nanmedian(table["effect_se_pct"])) if \
        np.isfinite(table["effect_se_pct"]).any() else math.nan
    return {**_distribution(morris),
            **_distribution(morris[morris["within_tolerance"].astype(bool)], "landed_"),
            "default_effect_pct": float(default["effect_pct"].iloc[0]) if len(default)
            else math.nan,
            "within_tolerance": int(table["within_tolerance"].sum()),
            "n_all": len(table), "median_effect_se_pct": se,
            "independent_noise_mu_star": noise_mu_star(se, levels) if math.isfinite(se)
            else math.nan, "noise_mu_star": paired_noise}


def report_lines(opts: Options, size: Size, table: pd.DataFrame, indices: pd.DataFrame,
                 fig: pathlib.Path, model_path: pathlib.Path, by_name: dict[str, Factor],
                 wall_s: float, noise: float = math.nan) -> list[str]:
    """The report's lines (``noise``: :func:`paired_noise_mu_star` of the design)."""
    s = summary(table, size.levels, noise)
    pd.DataFrame([s]).to_csv(opts.out / "summary.csv", index=False)
    quick = " (quick sizes: a check of the machinery, not an answer)" \
        if size.trajectories < DEFAULT.trajectories or size.cycles < DEFAULT.cycles else ""
    lines = [f"# sensitivity: how robust the BSC effect is{quick}", "",
             f"A Morris screening (SALib; {size.trajectories} trajectories over "
             f"{len(size.factors)} factors, {size.levels} levels: {size.n_variants} variants) "
             "of the workspace novice population's trait distributions. Each variant is "
             "recalibrated by `pace_scale` alone to the manual cycle time "
             f"{TARGET_CYCLE_S:.2f} s on calibration novices and seeds, then "
             f"{size.eval_operators} of its novices run {size.cycles} cycles manual and "
             "with BSC on evaluation seeds, over one model learned from the workspace skilled "
             "demonstrator. A variant's effect is the geometric mean over its novices of the "
             "paired cycle-time ratio, BSC vs manual, as a change in %; it helps below "
             f"-{BAND_PCT:g} %, hurts above +{BAND_PCT:g} %, does nothing in between.", "",
             "## The BSC effect over the variants", "",
             f"- median {fmt(s['median_pct'], 1)} %, 5-95 % of variants "
             f"{fmt(s['p5_pct'], 1)} % to {fmt(s['p95_pct'], 1)} % ({s['n_variants']} "
             "variants)",
             f"- BSC helps in {fmt(100 * s['share_helps'], 0)} % of the variants, hurts in "
             f"{fmt(100 * s['share_hurts'], 0)} %, does nothing in "
             f"{fmt(100 * s['share_none'], 0)} %",
             f"- over the {s['landed_n_variants']} variants whose recalibration landed "
             f"within tolerance: median {fmt(s['landed_median_pct'], 1)} %, 5-95 % "
             f"{fmt(s['landed_p5_pct'], 1)} % to {fmt(s['landed_p95_pct'], 1)} %; helps in "
             f"{fmt(100 * s['landed_share_helps'], 0)} %, hurts in "
             f"{fmt(100 * s['landed_share_hurts'], 0)} %, nothing in "
             f"{fmt(100 * s['landed_share_none'], 0)} %",
             f"- the unmodified population (every factor at its default, recalibrated the "
             f"same way): {fmt(s['default_effect_pct'], 1)} % "
             f"({verdict(s['default_effect_pct'])})",
             f"- sampling noise: a variant's effect ({size.eval_operators} novices) has a "
             f"bootstrap standard error of {fmt(s['median_effect_se_pct'], 1)} percentage "
             "points (median over variants)", ""]
    ok = table[table["kind"] == "morris"]
    lines += [f"Median over variants: manual cycle time on the evaluation seeds "
              f"{fmt(float(ok['eval_manual_cycle_s'].median()), 1)} s, BSC "
              f"{fmt(float(ok['eval_bsc_cycle_s'].median()), 1)} s; the median novice's "
              f"change {fmt(float(ok['median_change_pct'].median()), 1)} %; sand per cycle "
              "change "
              f"{fmt(float(ok['sand_change_pct'].median()), 1)} %; BSC predicted the "
              "learned subgoal nearest the novice's own goal in "
              f"{fmt(100 * float(ok['intent_match'].median()), 0)} % of the steps; "
              f"{int(table['unfinished_runs'].sum())} evaluation runs did not finish their "
              "cycles (counted at their episode's length over the cycles finished).", "",
              "## Which traits drive it (Morris)", "",
              "mu*: mean absolute change of the effect, in percentage points, per full range "
              "of the factor; sigma: the spread of those changes (interactions or "
              "non-linearity, and the variants' sampling noise); mu: signed mean.", "",
              "| factor | mu* (95 % CI) | mu | sigma | range |", "|---|---|---|---|---|"]
    for _, r in indices.iterrows():
        f = by_name[r["factor"]]
        lines.append(f"| {r['factor']} | {fmt(r['mu_star'], 1)} (+/- "
                     f"{fmt(r['mu_star_conf'], 1)}) | {fmt(r['mu'], 1)} | "
                     f"{fmt(r['sigma'], 1)} | {f.range_text} |")
    resolved = indices[(indices["mu_star"] - indices["mu_star_conf"]) > noise]
    top_mu = float(indices["mu_star"].max()) if indices["mu_star"].notna().any() else math.nan
    aim = "below" if noise < 0.5 * top_mu else "not below"
    lines += ["", f"Noise alone gives mu* ~ {fmt(noise, 1)}: per Morris step, the bootstrap "
              "standard error of the difference of two variants' effects, their novices "
              "resampled together (every variant runs the same novices on the same seeds), "
              f"over the step ({fmt(s['independent_noise_mu_star'], 1)} were the variants "
              f"independent). That is {aim} half the largest factor's mu* "
              f"({fmt(top_mu, 1)}). "
              + (f"{len(resolved)} factor(s) stand out from it at this size "
                 f"(mu* minus its CI above it): {', '.join(resolved['factor'])}."
                 if len(resolved) else "no factor's mu* stands out from it at this size "
                 "(mu* minus its CI below it for every factor); the signs of mu are the "
                 "screening's hint, not a finding.")]
    ranked = indices.dropna(subset=["mu_star"])
    if len(ranked):
        top = str(ranked.iloc[0]["factor"])
        lines += ["", f"The effect by the level of the top factor, {top}:", "",
                  f"| {top} | variants | median effect % | helps | hurts | nothing |",
                  "|---|---|---|---|---|---|"]
        for level, g in ok.groupby(top):
            verdicts = g["verdict"].value_counts()
            lines.append(f"| {level:g} | {len(g)} | {fmt(float(g['effect_pct'].median()), 1)} "
                         f"| {int(verdicts.get('helps', 0))} | {int(verdicts.get('hurts', 0))} "
                         f"| {int(verdicts.get('none', 0))} |")
    lines += ["", f"![Morris and effect]({fig.name})", "",
              "## Factors", "",
              "| factor | what it changes | range | why |", "|---|---|---|---|"]
    for name in size.factors:
        f = by_name[name]
        lines.append(f"| {name} | {f.label} | {f.range_text} | {f.why} |")
    cal = table
    paces = cal["pace_scale"].to_numpy(dtype=float)
    default = table[table["kind"] == "default"].iloc[0]
    first = json.loads(default["calibration_points"])[0]
    lines += ["", "## Recalibration (calibration seeds only)", "",
              f"Target {TARGET_CYCLE_S:.2f} s per cycle (the dissertation's manual figure, "
              "which the default population is calibrated to), within "
              f"{100 * size.tolerance:g} %, by a safeguarded secant / bisection on "
              f"`pace_scale` in log space, at most {size.max_rounds} rounds (each round one "
              f"batch of runs): {s['within_tolerance']} of {s['n_all']} populations landed "
              f"within it, in {fmt(float(cal['calibration_rounds'].mean()), 1)} rounds on "
              f"average; `pace_scale` {fmt(float(np.min(paces)), 2)}-"
              f"{fmt(float(np.max(paces)), 2)}. The default population as calibrated "
              f"(`pace_scale` {first[0]:g}) runs {fmt(first[1], 1)} s per cycle on these "
              "calibration novices.", "",
              "Every variant: `variants.csv` (factor values, pace, calibration points, "
              "effect, verdict); Morris indices: `morris.csv`.", ""]
    people = calibration_people(size)
    lines += ex.provenance(opts, model_path, {
        "stage seeds: demonstration": f"the workspace skilled operator, env seed "
                                      f"{opts.seed_base + 900} (cached model)",
        "stage seeds: calibration": f"populations {list(CALIBRATION_POPULATION_SEEDS)}, "
                                    "novices (population, index, env seed) "
                                    f"{people} (calibration seeds; never evaluation ones)",
        "stage seeds: evaluation": f"population {opts.population_seed}, novices 0-"
                                   f"{size.eval_operators - 1}, env seeds manual "
                                   f"{opts.seed_base + EVAL_SEED_OFFSETS['manual']}+, BSC "
                                   f"{opts.seed_base + EVAL_SEED_OFFSETS['bsc']}+",
        "Morris design": f"SALib, seed {DESIGN_SEED} (draws positions only), "
                         f"{size.candidates} candidate trajectories -> {size.trajectories}",
        "sizes": json.dumps(dataclasses.asdict(size)),
        "wall time of this invocation": f"{wall_s / 60:.1f} min ({opts.backend}"
                                        + ("" if opts.backend == "sequential" else
                                           f", {opts.jobs or 2} jobs") + ")"})
    lines.append(size_rationale(size.eval_operators, "per variant; default 36 over 4 factors: "
                                "paired noise below half the largest factor's mu*, see "
                                "DEFAULT in sensitivity.py"))
    return lines
