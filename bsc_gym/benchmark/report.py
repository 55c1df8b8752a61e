"""Report helpers shared by the experiments: tables, paired statistics, provenance."""

from __future__ import annotations

import json
import math
import pathlib
from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from .. import __version__
from ..shared_control import BSCConfig, SubgoalModel
from . import plots
from .runs import Options
from .stats import mean_ci, paired


def write_report(opts: Options, lines: list[str]) -> pathlib.Path:
    """Write ``report.md`` to the output folder."""
    from .atomic import atomic_write_text

    report = opts.out / "report.md"
    atomic_write_text(report, "\n".join(lines) + "\n")
    return report


def runs_with_metrics(rows: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    """One row per run: ``columns`` of its stored rows and its scalar metrics."""
    import json

    runs = rows.drop_duplicates("run_id").copy()
    metrics = pd.DataFrame([json.loads(m) for m in runs["metrics_json"]], index=runs.index)
    return pd.concat([runs[columns], metrics], axis=1)


def per_operator(rows: pd.DataFrame) -> pd.DataFrame:
    """One row per (condition, operator): mean cycle time, kg per cycle, lb per minute."""
    done = rows[rows["cycle"] > 0]
    g = done.groupby(["condition", "operator_id"])
    out = g.agg(cycle_time_s=("cycle_time_s", "mean"), sand_kg_per_cycle=("cycle_kg", "mean"),
                total_lb=("cycle_lb", "sum"), total_s=("cycle_time_s", "sum"),
                cycles=("cycle", "count"), mean_authority=("mean_authority", "first"),
                hazard_contacts=("hazard_contacts", "first")).reset_index()
    out["sand_lb_per_min"] = out["total_lb"] / (out["total_s"] / 60.0)
    return out


def unfinished_lines(rows: pd.DataFrame, label: str = "") -> list[str]:
    """A note on the runs that did not finish their cycles (empty when every run did).

    :func:`per_operator` averages the cycles a run finished, so a run that finished none
    has no cycle time and leaves its condition's ``n`` and means, and one that finished
    some is averaged over those (a stall in its last cycle is not counted): said under
    the table rather than left to the reader to find in the ``n`` column.
    """
    runs = rows.drop_duplicates("run_id")
    short = runs[runs["completed_cycles"] < runs["cycles_requested"]]
    if short.empty:
        return []
    none = short[short["completed_cycles"] == 0]
    some = short[short["completed_cycles"] > 0]

    def count(part: pd.DataFrame) -> str:
        return ", ".join(f"{c} {n}" for c, n in part.groupby("condition").size().items())

    text = f"{label}{len(short)} of {len(runs)} runs did not finish their cycles within the " \
        "episode"
    if len(none):
        text += f"; finished none, so left out of their condition's n and means: " \
            f"{count(none)}"
    if len(some):
        text += f"; averaged over the cycles they finished: {count(some)}"
    return ["", text + "."]


def summary_table(per_op: pd.DataFrame) -> pd.DataFrame:
    """``summary.csv``: one row per condition with means and 95 % t-intervals."""
    rows = []
    order = [c for c in plots.CONDITION_LABELS if c in set(per_op["condition"])]
    for cond in order:
        sub = per_op[per_op["condition"] == cond]
        row: dict[str, Any] = {"condition": cond, "n_operators": int(sub["operator_id"].nunique())}
        for col in ("cycle_time_s", "sand_lb_per_min", "sand_kg_per_cycle"):
            m, lo, hi = mean_ci(sub[col])
            row[f"{col}_mean"], row[f"{col}_ci_low"], row[f"{col}_ci_high"] = m, lo, hi
        rows.append(row)
    return pd.DataFrame(rows)


def paired_stats(per_op: pd.DataFrame, a: str, b: str, metric: str) -> dict[str, float] | None:
    """Paired comparison of ``metric`` between conditions ``a`` and ``b``."""
    wide = per_op.pivot(index="operator_id", columns="condition", values=metric)
    if a not in wide or b not in wide:
        return None
    both = wide[[a, b]].dropna()
    if len(both) < 2:
        return None
    return paired(both[a].to_numpy(), both[b].to_numpy()).as_dict()


def trait_values(rows: pd.DataFrame, names: Sequence[str]) -> pd.DataFrame:
    """Per ``operator_id`` of ``rows``: its traits ``names`` (from ``traits_json``).

    A trait that is missing or not a number (a string, a bool, ``None``) is ``nan``.
    """
    first = rows.drop_duplicates("operator_id").set_index("operator_id")["traits_json"]
    table = {name: [_number(json.loads(t).get(name)) for t in first] for name in names}
    return pd.DataFrame(table, index=first.index)


def _number(value: Any) -> float:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) \
        else math.nan


def trait_lines(traits: pd.DataFrame, effects: Mapping[str, pd.Series],
                min_pairs: int = 4, min_values: int = 3) -> list[str]:
    """How per-operator effects vary with traits: Spearman's rho and its p (scipy).

    Args:
        traits: one row per operator (index: ``operator_id``), one column per trait.
        effects: label -> per-operator effect (e.g. assisted - manual), same index.
        min_pairs: fewer operators with an effect than this: no rho for that label.
        min_values: a trait with fewer distinct values than this is left out (2 admits
            a two-valued trait such as the number of axes moved at once).

    One line per trait known for every operator and taking at least ``min_values`` values:
    ``- trait (range lo to hi): label rho r (p p); ...`` (range to 3 significant digits,
    p unadjusted).
    """
    from scipy.stats import spearmanr

    lines = []
    for trait in traits.columns:
        cells = []
        for label, effect in effects.items():
            x = traits[trait].reindex(effect.index)
            if x.isna().any() or x.nunique() < min_values:
                continue
            ok = effect.notna()
            if ok.sum() < min_pairs or effect[ok].nunique() < 2:
                continue  # too few operators, or no variation to relate
            rho, p = spearmanr(x[ok], effect[ok])
            cells.append(f"{label} rho {fmt(float(rho))} (p {float(p):.2g})")
        if cells:  # the range over the operators related (not every row of ``traits``)
            related = pd.Index([]).union([i for e in effects.values() for i in e.index])
            x = traits[trait].reindex(related)
            lines.append(f"- {trait} (range {float(x.min()):.3g} to {float(x.max()):.3g}): "
                         + "; ".join(cells))
    return lines


def trait_section(traits: pd.DataFrame, per_op: pd.DataFrame,
                  metrics: Sequence[tuple[str, str]], baseline: str, conditions: Sequence[str],
                  *, who: str, note: str = "", min_values: int = 2) -> list[str]:
    """A report's paragraph: how each condition's effect varies with the operators' traits.

    :func:`trait_lines` of every ``(metric, label)`` effect (condition - ``baseline``,
    per operator), with the number of tests and the count chance alone would put under
    p 0.05.

    ``traits``: one row per operator of ``per_op`` (index: its ``operator_id``);
    ``who``: what the operators are called (``"novices"``); ``note``: a last remark for
    the header (e.g. which columns are measured, not drawn). Empty when no trait varies.
    """
    effects = {f"{cond} {label}": effect for metric, label in metrics
               for cond, effect in effects_over(per_op, metric, baseline, conditions).items()}
    lines = trait_lines(traits, effects, min_values=min_values)
    tests = sum(line.count(" rho ") for line in lines)
    if not tests:
        return []
    n = int(per_op["operator_id"].nunique())
    return [f"How the effect ({' / '.join(conditions)} - {baseline}, per operator) varies "
            f"with the {who}' traits (Spearman over {n} {who}; {tests} "
            f"test{'s' if tests != 1 else ''}, p unadjusted: chance alone puts about "
            f"{fmt(0.05 * tests, 1)} of them under 0.05{'; ' + note if note else ''}):", ""
            ] + lines + [""]


def effects_over(per_op: pd.DataFrame, metric: str, baseline: str,
                 conditions: Sequence[str]) -> dict[str, pd.Series]:
    """Per condition: each operator's ``metric`` under it minus under ``baseline``."""
    wide = per_op.pivot(index="operator_id", columns="condition", values=metric)
    if baseline not in wide:
        return {}
    return {c: wide[c] - wide[baseline] for c in conditions if c in wide}


def fmt(x: float, digits: int = 2) -> str:
    """Number for a report (``-`` for nan)."""
    return "-" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def stats_lines(per_op: pd.DataFrame, a: str, b: str, metrics: tuple[tuple[str, str], ...],
                *, record: Options | None = None, scope: str = "all") -> list[str]:
    """Markdown rows comparing conditions ``a`` and ``b`` on ``metrics``, per operator.

    The median paired difference (distribution-free 95 % CI) and the Wilcoxon test lead:
    with 6-20 operators one slow novice moves a ratio of means by several points. The
    means, their %% change (bootstrap CI), the t-test and d_z follow. With ``record``,
    the rows are also kept in that experiment's ``effects.csv`` (what ``--replicate``
    compares across replications), labelled ``scope`` (e.g. the operator group).
    """
    lines = [f"| metric | n | median {a} | median {b} | median paired difference (95 % CI) | "
             f"Wilcoxon p | rank-biserial | mean {a} | mean {b} | mean change % (95 % CI) | "
             "t-test p | Cohen's d_z |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    kept = []
    for metric, label in metrics:
        s = paired_stats(per_op, a, b, metric)
        if s is None:
            continue
        kept.append({"scope": scope, "a": a, "b": b, "metric": metric, "label": label, **s})
        lines.append(
            f"| {label} | {int(s['n'])} | {fmt(s['median_a'])} | {fmt(s['median_b'])} | "
            f"{fmt(s['median_diff'])} ({fmt(s['median_diff_ci_low'])} to "
            f"{fmt(s['median_diff_ci_high'])}) | {s['wilcoxon_p']:.2g} | "
            f"{fmt(s['rank_biserial'])} | {fmt(s['mean_a'])} | {fmt(s['mean_b'])} | "
            f"{fmt(s['pct_change'], 1)} ({fmt(s['pct_ci_low'], 1)} to {fmt(s['pct_ci_high'], 1)})"
            f" | {s['t_p']:.2g} | {fmt(s['cohens_dz'])} |")
    if record is not None and kept:
        record_effects(record, pd.DataFrame(kept))
    return lines


def record_effects(opts: Options, rows: pd.DataFrame) -> None:
    """Merge paired-effect rows into ``effects.csv`` (one row per comparison and metric).

    The file holds the rows of the experiment run now (:class:`~.registry.Experiment`
    removes an earlier one); a comparison made twice keeps its last rows.
    """
    from .atomic import atomic_write_text

    path = opts.out / "effects.csv"
    if path.exists():
        old = pd.read_csv(path, dtype={"scope": str})
        key = ["scope", "a", "b", "metric"]
        keep = ~old.set_index(key).index.isin(rows.set_index(key).index)
        rows = pd.concat([old[keep], rows], ignore_index=True)
    atomic_write_text(path, rows.to_csv(index=False))


def size_rationale(n: int, why: str) -> str:
    """The report line that says why an experiment has ``n`` operators, with its power."""
    from .stats import detectable_dz

    return (f"- sample size: {n} operators ({why}); a two-sided paired t-test at this n "
            f"detects d_z >= {detectable_dz(n):.2f} with 80 % power (alpha 0.05)")


#: BSCConfig fields by the part of the controller that reads them.
_TRANSITION = {"estm": ("q",), "learned": ("Q", "learn_from")}
_VISIT = {"ellipsoid": ("visit_min_radius", "cap_visit_floor"), "tolerance": ("reach_tol",)}
_BLEND = ("theta_d", "kappa", "nu", "zero_input_tol")
_ADJUST = ("p_in", "hstf_mu", "hstf_kappa", "hstf_xi", "aehr_min_edge", "sa_reach_tol",
           "swai_beta", "swai_cap")


def parameters_in_effect(config: BSCConfig) -> dict[str, Any]:
    """The controller parameters that act in ``config``'s mode (what a report prints).

    ``manual`` only logs; ``bsc`` predicts (transitions, visit rule) and blends;
    ``bsc_sa`` also adjusts subgoals. ``reach_tol`` only acts with the ``tolerance``
    visit rule, ``whole_turns`` only when set.
    """
    if config.mode == "manual":
        return {"mode": "manual"}
    names = ["mode", "transitions", *_TRANSITION[config.transitions], "visit_rule",
             *_VISIT[config.visit_rule], *_BLEND]
    if config.mode == "bsc_sa":
        names += _ADJUST
    if config.whole_turns is not None:
        names.append("whole_turns")
    return {n: getattr(config, n) for n in names}


def numerics_line() -> str:
    """The report line naming the kernels this process ran (docs/numerics.md)."""
    import bsc_gym

    from ..kernels import kernel_report

    k = kernel_report(bsc_gym.KERNEL_PIN)
    blas = ", ".join(k["openblas"]) or k["OPENBLAS_CORETYPE"] or "its own choice"
    if k["pinned"]:
        return (f"- numerics (docs/numerics.md): numpy {k['numpy']} with its AVX-512 targets "
                f"off, OpenBLAS {blas}, per-step code on fixed kernels: the same numbers on "
                "any x86-64 CPU with AVX2 or AVX-512")
    return (f"- numerics (docs/numerics.md): kernels NOT pinned ({bsc_gym.KERNEL_PIN['reason']}"
            f"); numpy {k['numpy']}, OpenBLAS {blas}: the per-step code is CPU-independent, "
            "the statistics may differ in their last bits on another CPU class")


def provenance(opts: Options, model_path: pathlib.Path, extra: dict[str, Any] | None = None,
               *, env_id: str, learning: dict[str, Any],
               demonstration: str = "a skilled 3-cycle demonstration",
               config: BSCConfig | None = None) -> list[str]:
    """Report lines recording what produced the numbers."""
    model = SubgoalModel.load_json(model_path)
    cfg = parameters_in_effect(config if config is not None else BSCConfig())
    lines = [
        "## Provenance",
        f"- bsc_gym {__version__}; env `{env_id}`; evaluation env seeds from {opts.seed_base}, "
        f"novice population seed {opts.population_seed} (calibration seeds are below "
        "10,000 and never used here; `--seed-base` / `--replicate` draw fresh ones)",
        f"- learned model: {model.n_subgoals} subgoals from {demonstration} "
        f"(`{model_path.name}`), learning {json.dumps(learning)}",
        f"- assistance parameters in effect (chosen a priori or on calibration seeds, never "
        f"tuned on evaluation runs): `{json.dumps(cfg, default=str)}`",
        f"- counterbalanced order: {opts.counterbalance}; practice effect: "
        f"{opts.practice_cycles if opts.practice_cycles else 'off'}",
    ]
    for k, v in (extra or {}).items():
        lines.append(f"- {k}: {v}")
    lines.append(numerics_line())
    return lines
