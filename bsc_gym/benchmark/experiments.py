"""The dissertation's ch. 6 experiments on synthetic operators (``bsc-gym bench NAME``).

Every experiment writes to its output folder: the run store (``runs/``, resumable), the
learned model and the demonstration it came from, ``summary.csv``, ``report.md`` and
figures. Evaluation operators and seeds start at
:data:`~bsc_gym.human_models.presets.EVALUATION_SEED_BASE`, disjoint from the calibration
seeds; the assistance parameters are the a-priori defaults of :class:`BSCConfig`, and
both are recorded in the report.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import pandas as pd

from .. import __version__
from ..human_models import make_operator, record_demonstration
from ..human_models.presets import EVALUATION_SEED_BASE
from ..shared_control import BSCConfig, Demonstration, SubgoalModel, learn_subgoals
from . import plots
from .protocol import LB_PER_KG, OperatorSpec, RunSpec
from .runner import run_all
from .stats import mean_ci, paired
from .store import ResultStore

ENV_ID = "bsc/ExcavatorTrenchLoad-v0"
#: Task learning parameters, fixed a priori (synthetic-data tests and a calibration-seed
#: demonstration; never the evaluation runs).
LEARNING = {"method": "mcv", "window": 10, "gamma": 0.3, "min_size": 5, "seed": 0}
#: The dissertation's figures (SPEC §6).
DISSERTATION = {
    "seed-6.3": {"manual": {"cycle_time_s": 63.17, "sand_lb_per_min": 1.25},
                 "bsc": {"cycle_time_s": 32.84, "sand_lb_per_min": 3.91}},
    "seed-6.4": {"cycle_time_s": {"manual": 45.53, "bsc": 31.10, "bsc_sa": 31.13},
                 "sand_lb_per_block": {"manual": [3.78], "bsc": [4.25, 2.28, 2.56],
                                       "bsc_sa": [4.55, 3.75, 4.65]}},
}


@dataclass(frozen=True)
class Options:
    """Common experiment options (the CLI's flags)."""

    out: pathlib.Path
    operators: int = 8
    cycles: int = 3
    backend: str = "loky"
    jobs: int | None = None
    address: str | None = None
    counterbalance: bool = False
    practice_cycles: float | None = None
    seed_base: int = EVALUATION_SEED_BASE
    progress: bool = True


# ------------------------------------------------------------------ shared steps


def learned_model(opts: Options, name: str, *, cycles: int = 3,
                  overrides: dict[str, Any] | None = None) -> pathlib.Path:
    """Demonstration stage: a skilled operator demonstrates, MCV + BNPC/TO learn.

    Cached in the output folder (``demo_<name>.parquet``, ``model_<name>.json``), so a
    resumed experiment uses the same model.
    """
    opts.out.mkdir(parents=True, exist_ok=True)
    demo_path = opts.out / f"demo_{name}.parquet"
    model_path = opts.out / f"model_{name}.json"
    env = gym.make(ENV_ID)
    if demo_path.exists():
        demo = Demonstration.from_parquet(demo_path)
    else:
        operator = make_operator("skilled", **(overrides or {}))
        demo = record_demonstration(env, operator, cycles, seed=opts.seed_base + 900)
        demo.to_parquet(demo_path)
    if not model_path.exists():
        model = learn_subgoals(demo, **LEARNING)
        model.save_json(model_path)
    env.close()
    return model_path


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


def fmt(x: float, digits: int = 2) -> str:
    """Number for a report (``-`` for nan)."""
    return "-" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def stats_lines(per_op: pd.DataFrame, a: str, b: str) -> list[str]:
    """Markdown rows comparing ``a`` and ``b`` on cycle time and sand per minute."""
    lines = ["| metric | n | mean " + a + " | mean " + b + " | change % (95 % CI) | "
             "t-test p | Wilcoxon p | Cohen's d_z | rank-biserial | n for 80 % power |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for metric, label in (("cycle_time_s", "cycle time [s]"),
                          ("sand_lb_per_min", "sand [lb/min]"),
                          ("sand_kg_per_cycle", "sand [kg/cycle]")):
        s = paired_stats(per_op, a, b, metric)
        if s is None:
            continue
        lines.append(
            f"| {label} | {int(s['n'])} | {fmt(s['mean_a'])} | {fmt(s['mean_b'])} | "
            f"{fmt(s['pct_change'], 1)} ({fmt(s['pct_ci_low'], 1)} to {fmt(s['pct_ci_high'], 1)})"
            f" | {s['t_p']:.2g} | {s['wilcoxon_p']:.2g} | {fmt(s['cohens_dz'])} | "
            f"{fmt(s['rank_biserial'])} | {fmt(s['n_for_80_power'], 0)} |")
    return lines


def provenance(opts: Options, model_path: pathlib.Path, extra: dict[str, Any] | None = None
               ) -> list[str]:
    """Report lines recording what produced the numbers."""
    model = SubgoalModel.load_json(model_path)
    cfg = dataclasses.asdict(BSCConfig())
    lines = [
        "## Provenance",
        f"- bsc_gym {__version__}; env `{ENV_ID}`; evaluation seeds from {opts.seed_base} "
        "(calibration seeds are below 10,000 and never used here)",
        f"- learned model: {model.n_subgoals} subgoals from a skilled 3-cycle demonstration "
        f"(`{model_path.name}`), learning {json.dumps(LEARNING)}",
        f"- assistance parameters (a priori BSCConfig defaults): `{json.dumps(cfg)}`",
        f"- counterbalanced order: {opts.counterbalance}; practice effect: "
        f"{opts.practice_cycles if opts.practice_cycles else 'off'}",
    ]
    for k, v in (extra or {}).items():
        lines.append(f"- {k}: {v}")
    return lines


def population(opts: Options, index: int, prior_cycles: int = 0,
               **overrides: Any) -> OperatorSpec:
    """Member ``index`` of the evaluation novice population."""
    extra = dict(overrides)
    if opts.practice_cycles:
        extra["practice_cycles"] = opts.practice_cycles
    return OperatorSpec(population_seed=opts.seed_base, index=index,
                        overrides=tuple(sorted(extra.items())),
                        prior_cycles=prior_cycles if opts.practice_cycles else 0)


# ------------------------------------------------------------------ seed-6.3


def seed_6_3(opts: Options) -> pathlib.Path:
    """§6.3: novices manual -> skilled demonstration -> the same novices with BSC."""
    model_path = learned_model(opts, "skilled")
    specs = []
    for i in range(opts.operators):
        assisted_first = opts.counterbalance and i % 2 == 1
        order = ("bsc", "manual") if assisted_first else ("manual", "bsc")
        for position, cond in enumerate(order):
            specs.append(RunSpec(
                experiment="seed-6.3", condition=cond, stage="BSt" if cond == "bsc" else "MSt",
                operator=population(opts, i, prior_cycles=position * opts.cycles),
                seed=opts.seed_base + (300 if cond == "bsc" else 100) + i, cycles=opts.cycles,
                model_path=str(model_path) if cond == "bsc" else None))
    store = ResultStore(opts.out)
    run_all(specs, store, backend=opts.backend, n_jobs=opts.jobs, address=opts.address,
            progress=opts.progress)
    rows = store.load()
    rows = rows[rows["run_id"].isin({s.run_id for s in specs})]
    per_op = per_operator(rows)
    summary = summary_table(per_op)
    summary.to_csv(opts.out / "summary.csv", index=False)
    per_op.to_csv(opts.out / "per_operator.csv", index=False)
    fig = plots.box_by_condition(per_op, [("cycle_time_s", "cycle time [s]"),
                                          ("sand_lb_per_min", "sand moved [lb/min]")],
                                 opts.out / "fig_6_11_boxplots.png",
                                 "novices, manual vs BSC (cf. Fig. 6.11)")
    ref = DISSERTATION["seed-6.3"]
    lines = [
        "# seed-6.3: novices manual vs BSC (dissertation §6.3)", "",
        f"{summary['n_operators'].max()} synthetic novices, {opts.cycles} cycles per "
        "condition; a skilled operator's demonstration between the stages.", "",
        "| condition | n | cycle time [s] (95 % CI) | sand [lb/min] (95 % CI) | "
        "sand [kg/cycle] (95 % CI) | dissertation cycle [s] | dissertation [lb/min] |",
        "|---|---|---|---|---|---|---|",
    ]
    for _, r in summary.iterrows():
        d = ref.get(r["condition"], {})
        lines.append(
            f"| {r['condition']} | {r['n_operators']} | {fmt(r['cycle_time_s_mean'])} "
            f"({fmt(r['cycle_time_s_ci_low'])}-{fmt(r['cycle_time_s_ci_high'])}) | "
            f"{fmt(r['sand_lb_per_min_mean'])} ({fmt(r['sand_lb_per_min_ci_low'])}-"
            f"{fmt(r['sand_lb_per_min_ci_high'])}) | {fmt(r['sand_kg_per_cycle_mean'])} "
            f"({fmt(r['sand_kg_per_cycle_ci_low'])}-{fmt(r['sand_kg_per_cycle_ci_high'])}) | "
            f"{fmt(d.get('cycle_time_s', math.nan))} | {fmt(d.get('sand_lb_per_min', math.nan))} |")
    lines += ["", "Paired, per operator (manual -> BSC):", ""] + stats_lines(per_op, "manual",
                                                                          "bsc")
    lines += ["", "Dissertation: cycle time -52 % (63.17 -> 32.84 s), sand per minute +213 % "
              "(1.25 -> 3.91 lb/min), 8 novices.", ""]
    if opts.counterbalance:
        lines += order_effect(per_op, opts) + [""]
    lines += [f"![box plots]({fig.name})", ""] + provenance(opts, model_path)
    report = opts.out / "report.md"
    report.write_text("\n".join(lines) + "\n")
    return report


def order_effect(per_op: pd.DataFrame, opts: Options) -> list[str]:
    """Improvement for manual-first vs assisted-first operators (counterbalanced runs)."""
    wide = per_op.pivot(index="operator_id", columns="condition", values="cycle_time_s")
    idx = {oid: int(oid.rsplit("-", 1)[1]) for oid in wide.index}
    gain = 100 * (wide["bsc"] - wide["manual"]) / wide["manual"]
    first = gain[[idx[o] % 2 == 0 for o in gain.index]]
    second = gain[[idx[o] % 2 == 1 for o in gain.index]]
    practice = f"on ({opts.practice_cycles} cycles)" if opts.practice_cycles else "off"
    return ["Order effect (cycle-time change, %): manual first "
            f"{fmt(first.mean(), 1)} (n={len(first)}), assisted first "
            f"{fmt(second.mean(), 1)} (n={len(second)}); practice {practice}."]


# ------------------------------------------------------------------ registry

EXPERIMENTS: dict[str, Callable[[Options], pathlib.Path]] = {
    "seed-6.3": seed_6_3,
}


def rows_of(store_dir: pathlib.Path) -> pd.DataFrame:
    """All stored rows of an output folder (for notebooks)."""
    return ResultStore(store_dir).load()


__all__ = ["EXPERIMENTS", "LB_PER_KG", "Options", "per_operator", "rows_of", "summary_table"]
