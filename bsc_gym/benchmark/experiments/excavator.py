"""The excavator's experiments, the dissertation's ch. 6 (``bsc-gym bench NAME``).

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
from concurrent.futures import Future
from typing import Any

import numpy as np
import pandas as pd

from ...registration import make_internal
from ...shared_control import BSCConfig, Demonstration, SubgoalModel, learn_subgoals
from .. import plots
from .. import report as _report
from ..pool import completed
from ..protocol import CONTROL_CONDITIONS, OperatorSpec, RunSpec, joint_trace
from ..report import fmt, per_operator, summary_table, unfinished_lines, write_report
from ..runs import (
    Options,
    cached_model,
    defaults,
    demonstrated_model,
    detached,
    env_of,
    population,
    run_specs,
    submit,
)
from ..stats import mean_ci
from ..validity import with_controls
from .copilot import CopilotBench, copilot_bench

ENV_ID = "bsc/ExcavatorTrenchLoad-v0"


def _env(opts: Options) -> str:
    """The excavator id of this run of the experiment (``--env``; default v0)."""
    return env_of(opts, ENV_ID)


def _spec(opts: Options, **fields: Any) -> RunSpec:
    """A run of this experiment on its excavator id."""
    return RunSpec(env_id=_env(opts), env_kwargs=opts.env_kwargs, **fields)
#: Task learning parameters, fixed a priori on calibration demonstrations only (never
#: the evaluation runs): ``benchmarks/select_learning.py`` learns every setting of
#: merge x MCV window (5, 10, 20) x gamma (0.3, 0.5) x min_size (5, 20) from 4
#: demonstrations of the skilled *workspace* operator (the seed-6.3 demonstrator's kind)
#: on calibration seeds 5900-5903 and keeps the one whose models pass the learning gate
#: (:mod:`..validity`: median subgoal within 30 mm of a goal the demonstrator set, in its
#: phase order) most often, ties broken by models in the demonstrator's order, then the
#: smallest median distance. With the workspace operators of version 0.2.0 (pauses from
#: evidence, the truck bed as a goal region, compliance: issue 29) **no setting passes**
#: on any of the 4; the tie-break chooses unmerged, window 10 (0.5 s), gamma 0.3,
#: min_size 5 (12-15 subgoals, median 31-33 mm, the order right on 1 of 4). The earlier
#: choice (window 20, min_size 20) had passed 3 of 4 with the operators before them.
LEARNING: dict[str, Any] = {"method": "mcv", "window": 10, "gamma": 0.3, "min_size": 5,
                            "seed": 0, "merge": False}
#: The former default (chosen on plan-following calibration demonstrations), reported
#: against the chosen one in seed-6.3's "result against a learning choice".
FORMER_LEARNING: dict[str, Any] = {"method": "mcv", "window": 10, "gamma": 0.3,
                                   "min_size": 5, "seed": 0, "merge": True}
#: The dissertation's figures (docs/method.md §6.1).
DISSERTATION: dict[str, Any] = {
    "seed-6.3": {"manual": {"cycle_time_s": 63.17, "sand_lb_per_min": 1.25},
                 "bsc": {"cycle_time_s": 32.84, "sand_lb_per_min": 3.91}},
    "seed-6.4": {"cycle_time_s": {"manual": 45.53, "bsc": 31.10, "bsc_sa": 31.13},
                 "sand_lb_per_block": {"manual": [3.78], "bsc": [4.25, 2.28, 2.56],
                                       "bsc_sa": [4.55, 3.75, 4.65]}},
}


#: The excavator's paired metrics: (column, label).
EXCAVATOR_METRICS = (("cycle_time_s", "cycle time [s]"), ("sand_lb_per_min", "sand [lb/min]"),
                     ("sand_kg_per_cycle", "sand [kg/cycle]"))


def stats_lines(per_op: pd.DataFrame, a: str, b: str, opts: Options, scope: str = "all",
                metrics: tuple[tuple[str, str], ...] = EXCAVATOR_METRICS) -> list[str]:
    """Paired rows of the excavator's metrics, kept in ``effects.csv`` too."""
    return _report.stats_lines(per_op, a, b, metrics, record=opts, scope=scope)


#: Why each experiment has its number of operators (printed with its power).
SIZE_WHY = {"seed-6.3": "default 8: the dissertation's 8 novices of §6.3",
            "seed-6.4": "default 10: the dissertation's 10 novices of §6.4",
            "conflict": "default 8: the population of seed-6.3"}


def provenance(opts: Options, model_path: pathlib.Path, extra: dict[str, Any] | None = None,
               *, experiment: str | None = None, config: Any = None) -> list[str]:
    """The excavator reports' provenance lines (env, learning parameters, assistance)."""
    lines = _report.provenance(opts, model_path, extra, env_id=_env(opts), learning=LEARNING,
                               config=config)
    if experiment in SIZE_WHY:
        lines.append(_report.size_rationale(opts.n_operators, SIZE_WHY[experiment]))
    return lines


def saturation(per_op: pd.DataFrame, rows: pd.DataFrame) -> list[str]:
    """Where sand per cycle saturates: the bucket's heaped capacity hides differences."""
    from ...envs.excavator.soil import SoilConfig

    soil = SoilConfig()
    capacity = soil.bucket_capacity_m3 * soil.density_kg_m3
    done = rows[rows["cycle"] > 0]
    parts = []
    for cond in [c for c in plots.CONDITION_LABELS if c in set(per_op["condition"])]:
        kg = done[done["condition"] == cond]["cycle_kg"]
        if kg.empty:
            continue
        parts.append(f"{cond} median fill {fmt(float((kg / capacity).median()))}, "
                     f"{fmt(100 * float((kg >= 0.95 * capacity).mean()), 0)} % of cycles at "
                     ">= 95 % of it")
    return [f"Sand per cycle saturates at the bucket's heaped capacity ({capacity:.2f} kg): "
            + "; ".join(parts) + ". Differences between full buckets do not show in it; "
            "cycle time and sand per minute do not saturate."]


# ------------------------------------------------------------------ shared steps


def learned_model(opts: Options, name: str, *, cycles: int = 3, family: str = "",
                  overrides: dict[str, Any] | None = None, demo: int = 0) -> pathlib.Path:
    """Demonstration stage: a skilled operator demonstrates, MCV + BNPC/TO learn (cached).

    The demonstrator is the skilled operator of ``family`` (the workspace one by
    default: a person with a style of its own, whose subgoals the novices do not share).
    """
    return demonstrated_model(*_demonstration_args(opts, name, cycles=cycles, family=family,
                                                   overrides=overrides, demo=demo))


def demonstration_seed(opts: Options, demo: int = 0) -> int:
    """The env seed of independent demonstration ``demo`` (0, 1, ...) of a seed set."""
    return opts.seed_base + 900 + 10 * demo


def _demonstration_args(opts: Options, name: str, *, cycles: int = 3, family: str = "",
                        overrides: dict[str, Any] | None = None,
                        demo: int = 0) -> tuple[Any, ...]:
    """The arguments of :func:`~..runs.demonstrated_model` for :func:`learned_model`."""
    spec = OperatorSpec(preset="skilled", family=family,
                        overrides=tuple(sorted((overrides or {}).items())))
    return (detached(opts), name, _env(opts), spec, cycles, demonstration_seed(opts, demo),
            LEARNING)


def start_model(opts: Options, name: str, **kwargs: Any) -> Future:
    """:func:`learned_model` started on the experiment's pool (a future of its path)."""
    if opts.pool is None:
        return completed(learned_model(opts, name, **kwargs))
    return opts.pool.call(demonstrated_model, *_demonstration_args(opts, name, **kwargs))


def fresh_plan(seed: int, env_id: str = ENV_ID) -> Any:
    """The task's plan on a fresh trench (for naming and scoring learned subgoals)."""
    env = make_internal(env_id)
    env.reset(seed=seed)
    plan = env.unwrapped.plan()  # type: ignore[attr-defined]
    env.close()
    return plan


# ------------------------------------------------------------------ seed-6.3

#: The visit rules of the sensitivity table (docs/method.md §2.4: BSC is sensitive to this rule):
#: label -> BSCConfig overrides. The first is the default.
VISIT_RULES: dict[str, dict[str, Any]] = {
    "ellipsoid, floor 0.15 (default)": {},
    "ellipsoid, floor 0.10": {"visit_min_radius": 0.10},
    "ellipsoid, floor 0.20": {"visit_min_radius": 0.20},
    "ellipsoid, floor 0.15 capped at half the neighbour distance": {"cap_visit_floor": True},
    "tolerance 0.05": {"visit_rule": "tolerance", "reach_tol": 0.05},
    "tolerance 0.10": {"visit_rule": "tolerance", "reach_tol": 0.10},
}
#: Calibration novices of the sensitivity table (few: it is a check of the rule, on
#: calibration seeds only, not an evaluation).
SENSITIVITY_OPERATORS = 4


def visit_rule_specs(opts: Options, model_path: pathlib.Path | None) -> list[RunSpec]:
    """The visit-rule check's runs (``model_path=None``: its manual runs only)."""
    from ...human_models.presets import CALIBRATION_POPULATION_SEEDS, CALIBRATION_SEED_BASE

    specs = []
    for i in range(min(SENSITIVITY_OPERATORS, opts.n_operators)):
        op = OperatorSpec(population_seed=CALIBRATION_POPULATION_SEEDS[0], index=i)
        seed = CALIBRATION_SEED_BASE + 630 + i
        specs.append(_spec(opts, experiment="seed-6.3-visit-rules", condition="manual",
                             operator=op, seed=seed, cycles=opts.n_cycles))
        if model_path is None:
            continue
        for label, over in VISIT_RULES.items():
            specs.append(_spec(opts, experiment="seed-6.3-visit-rules", condition="bsc",
                                 stage=label, operator=op, seed=seed, cycles=opts.n_cycles,
                                 model_path=str(model_path),
                                 controller=tuple(sorted(over.items()))))
    return specs


def visit_rule_sensitivity(opts: Options, model_path: pathlib.Path) -> list[str]:
    """BSC's cycle-time effect under other visit rules, on calibration seeds only."""
    from ...human_models.presets import CALIBRATION_POPULATION_SEEDS, CALIBRATION_SEED_BASE

    pop = CALIBRATION_POPULATION_SEEDS[0]
    n = min(SENSITIVITY_OPERATORS, opts.n_operators)
    rows = run_specs(opts, visit_rule_specs(opts, model_path))
    done = rows[rows["cycle"] > 0]
    per = done.groupby(["condition", "stage", "operator_id"])["cycle_time_s"].mean()
    manual = per.loc["manual"].droplevel(0)
    lines = ["## Visit-rule sensitivity (calibration seeds)", "",
             f"{n} calibration novices (population {pop}, env seeds "
             f"{CALIBRATION_SEED_BASE}+; never evaluation seeds), manual and with BSC under "
             "each rule that marks a subgoal visited (docs/method.md §2.4):", "",
             "| visit rule | median cycle-time change % | operators faster with BSC |",
             "|---|---|---|"]
    table = []
    for label in VISIT_RULES:
        bsc = per.loc[("bsc", label)] if ("bsc", label) in per.index.droplevel(2) else None
        if bsc is None:
            continue
        change = 100 * (bsc - manual.reindex(bsc.index)) / manual.reindex(bsc.index)
        table.append({"visit_rule": label, "median_change_pct": float(change.median()),
                      "faster": int((change < 0).sum()), "n": int(change.notna().sum())})
        lines.append(f"| {label} | {fmt(float(change.median()), 1)} | "
                     f"{int((change < 0).sum())} of {int(change.notna().sum())} |")
    pd.DataFrame(table).to_csv(opts.out / "visit_rule_sensitivity.csv", index=False)
    return lines + [""]



#: Practice time constant of the practice-on variant [cycles] (exponential law of
#: practice, Heathcote et al. 2000): after one 3-cycle stage a novice is 45 % of the way
#: to the skilled operator's delays, noise and pauses.
PRACTICE_CYCLES = 5.0


def paired_stage_specs(opts: Options, model_path: pathlib.Path | list[pathlib.Path], *,
                       experiment: str, family: str = "",
                       controls: bool = False) -> list[RunSpec]:
    """Each novice manual and with BSC (counterbalanced when ``opts`` says so).

    ``model_path``: one model, or one per demonstration: novice ``i`` is assisted over
    model ``i % K`` (demonstrations spread over the novices). ``controls``: each novice
    also runs the ``oracle`` and ``random`` controls (:data:`~..protocol.CONTROL_CONDITIONS`)
    in the assisted stage's place (its position, practice and env seed, so a control
    differs from BSC in where the assistance aims only); no assisted run reads them.
    """
    models = model_path if isinstance(model_path, list) else [model_path]
    specs = []
    for i in range(opts.n_operators):
        assisted_first = opts.counterbalance and i % 2 == 1
        order = ("bsc", "manual") if assisted_first else ("manual", "bsc")
        for position, cond in enumerate(order):
            specs.append(_spec(opts,
                experiment=experiment, condition=cond, stage="BSt" if cond == "bsc" else "MSt",
                operator=population(opts, i, prior_cycles=position * opts.n_cycles,
                                    family=family),
                seed=opts.seed_base + (300 if cond == "bsc" else 100) + i, cycles=opts.n_cycles,
                model_path=str(models[i % len(models)]) if cond == "bsc" else None))
    return with_controls(specs) if controls else specs


def condition_table(summary: pd.DataFrame, ref: dict[str, Any]) -> list[str]:
    """The seed-6.3 table: per condition, means with 95 % intervals, the dissertation's."""
    lines = ["| condition | n | cycle time [s] (95 % CI) | sand [lb/min] (95 % CI) | "
             "sand [kg/cycle] (95 % CI) | dissertation cycle [s] | dissertation [lb/min] |",
             "|---|---|---|---|---|---|---|"]
    for _, r in summary.iterrows():
        d = ref.get(r["condition"], {})
        name = f"{r['condition']} (control)" if r["condition"] in CONTROL_CONDITIONS \
            else r["condition"]
        lines.append(
            f"| {name} | {r['n_operators']} | {fmt(r['cycle_time_s_mean'])} "
            f"({fmt(r['cycle_time_s_ci_low'])}-{fmt(r['cycle_time_s_ci_high'])}) | "
            f"{fmt(r['sand_lb_per_min_mean'])} ({fmt(r['sand_lb_per_min_ci_low'])}-"
            f"{fmt(r['sand_lb_per_min_ci_high'])}) | {fmt(r['sand_kg_per_cycle_mean'])} "
            f"({fmt(r['sand_kg_per_cycle_ci_low'])}-{fmt(r['sand_kg_per_cycle_ci_high'])}) | "
            f"{fmt(d.get('cycle_time_s', math.nan))} | {fmt(d.get('sand_lb_per_min', math.nan))} |")
    return lines


#: The workspace novices' traits the reports relate the BSC effect to: those the novice
#: population draws per person along the sensitivity study's factors
#: (:data:`~.sensitivity.FACTORS`: axes at once, inverse-model accuracy, slips, hesitation,
#: motor noise, reaction delay, precision). The style factor is measured instead:
#: ``goal_to_subgoal_m``, how far the novice's own goals lay from the learned subgoals.
NOVICE_TRAITS = ("max_axes", "model_accuracy", "swap_per_s", "wrong_direction_per_s",
                 "hesitation_s", "motor_noise", "reaction_delay_s", "position_tol_m")
#: The per-novice effects (assisted - manual) those traits are related to.
TRAIT_EFFECTS = (("cycle_time_s", "cycle time"), ("sand_lb_per_min", "sand/min"))


def novice_trait_lines(rows: pd.DataFrame, per_op: pd.DataFrame,
                       conditions: tuple[str, ...] = ("bsc",)) -> list[str]:
    """How the effect of each condition over manual varies with the novices' traits.

    :func:`~bsc_gym.benchmark.report.trait_section` over :data:`NOVICE_TRAITS` and
    ``goal_to_subgoal_m`` (measured in the novice's first assisted run, from its private
    goal log), for cycle time and sand per minute.
    """
    traits = _report.trait_values(rows, NOVICE_TRAITS)
    assisted = rows[rows["condition"] == conditions[0]].drop_duplicates("operator_id")
    if "goal_to_subgoal_m" in assisted:
        traits["goal_to_subgoal_m"] = assisted.set_index("operator_id")[
            "goal_to_subgoal_m"].reindex(traits.index)
    return _report.trait_section(
        traits, per_op, TRAIT_EFFECTS, "manual", conditions, who="novices",
        note="goal_to_subgoal_m is measured from the novice's private goal log, not drawn")


def intent_lines(rows: pd.DataFrame) -> list[str]:
    """What the assistance got right: predicted vs the operators' true goals, with input."""
    runs = rows[rows["condition"] == "bsc"].drop_duplicates("run_id")
    match = runs["intent_match"].dropna()
    dist = runs["goal_to_subgoal_m"].dropna()
    if match.empty:
        return []
    majority = runs["intent_majority"].dropna()
    uniform = runs["intent_uniform"].dropna()
    return ["What the assistance got right (from the operators' private goal log, which "
            "the assistance never sees), on the steps with operator input (in a pause BSC "
            "has registered the visit and predicts the next subgoal while the log still "
            "holds the goal just reached): BSC's predicted subgoal was the learned subgoal "
            f"nearest the operator's current goal in {fmt(100 * float(match.median()), 0)} % "
            f"of them (median over novices; range {fmt(100 * float(match.min()), 0)}-"
            f"{fmt(100 * float(match.max()), 0)} %), against "
            f"{fmt(100 * float(uniform.median()), 0)} % for a uniform guess and "
            f"{fmt(100 * float(majority.median()), 0)} % (range "
            f"{fmt(100 * float(majority.min()), 0)}-{fmt(100 * float(majority.max()), 0)} %) "
            "for always guessing the most frequent label; the novices' goals lay a median "
            f"{fmt(1000 * float(dist.median()), 0)} mm (range {fmt(1000 * float(dist.min()), 0)}"
            f"-{fmt(1000 * float(dist.max()), 0)} mm) from the nearest subgoal learned from "
            "the skilled demonstrator.", ""]


def intent_summary(rows: pd.DataFrame) -> tuple[float, float]:
    """``validity.json``'s intent entries: median match with input, median chance.

    The chance level is the stronger of the two baselines per run (the majority label's
    share, never below the uniform guess's).
    """
    runs = rows[rows["condition"] == "bsc"].drop_duplicates("run_id")
    chance = runs[["intent_majority", "intent_uniform"]].max(axis=1).dropna()
    match = runs["intent_match"].dropna()
    return (float(match.median()) if len(match) else math.nan,
            float(chance.median()) if len(chance) else math.nan)


#: Independent demonstrations per seed set (issue 28): K models learned from K
#: demonstrations of the skilled operator (env seeds 900, 910, 920 past the seed base),
#: the novices spread over them (novice i over model i % K), so the headline's mixed
#: model treats the demonstration drawn as the random factor it is (the same novices
#: moved from -39 % to +17 % with three demonstrations of one operator).
DEMONSTRATIONS = 3
#: seed-6.3's default replications beyond the published set (``--replicate``): 5 seed
#: sets in all (issue 28 asks for >= 3). One set's verdict is one draw of a spread that
#: ran from -2.5 % to +70 % in cycle time over three sets (issue 28). Sets 1-4 run the
#: core comparison and its controls only (``Options.core_only``: 32 runs each against
#: set 0's 100; the secondary sections are reported once). Measured: the default (5
#: sets, 3 cycles, 8 novices, K = 3) in 170 s wall on 2 cores shared with other jobs
#: (load average 3.9), and in 527 s at load 6.5-11 (the cores mostly others'); both
#: inside the 15-minute budget for 2 idle cores, the same numbers both times.
SEED_6_3_REPLICATIONS = 4
#: seed-6.3's default cycles per run: the dissertation's 3 (§6.3). 2 were tried first
#: for the 15-minute budget; 3 sets of 2 cycles took 159 s (2 shared cores, load 3-7),
#: which left room for the dissertation's 3 cycles and 5 sets.
SEED_6_3_CYCLES = 3


def stage_order(opts: Options) -> Options:
    """``opts`` with seed-6.3's stage order resolved (``Options.order``).

    Counterbalanced with practice by default (issue 28: with a fixed order, practice
    alone produced a dissertation-sized effect); ``fixed`` is the dissertation's order
    (manual first, no practice) for the reproduction table.
    """
    if (opts.order or "counterbalanced") == "fixed":
        return dataclasses.replace(opts, order="fixed", counterbalance=False,
                                   practice_cycles=None)
    return dataclasses.replace(opts, order="counterbalanced", counterbalance=True,
                               practice_cycles=opts.practice_cycles or PRACTICE_CYCLES)


def model_names(k: int) -> list[str]:
    """The stage names of seed-6.3's ``k`` demonstrations' models."""
    return ["skilled"] + [f"skilled-{j}" for j in range(1, k)]


def demonstration_of(opts: Options, per_op: pd.DataFrame, k: int) -> pd.DataFrame:
    """``per_op`` with each novice's ``demonstration`` (seed of the model it ran over)."""
    seeds = [demonstration_seed(opts, j) for j in range(k)]
    index = per_op["operator_id"].map(lambda o: int(str(o).rsplit("-", 1)[1]))
    return per_op.assign(demonstration=[seeds[i % k] for i in index])


def validity_section(opts: Options, rows: pd.DataFrame, per_op: pd.DataFrame,
                     models: list[tuple[str, pathlib.Path, int]], *,
                     metric: str = "cycle_time_s", label: str = "cycle time [s]",
                     lower_is_better: bool = True, assisted: str = "bsc"
                     ) -> tuple[list[str], list[Any], dict[str, float]]:
    """An assistance experiment's validity (:mod:`..validity`); writes ``validity.json``.

    ``models``: ``(stage name, path, demonstration seed)`` of every learned model the
    assisted runs used (``per_op["demonstration"]`` says which novice used which; one
    model without it). Returns the report's controls paragraph, the learning gates and
    the mixed model of ``assisted`` vs manual on ``metric``.
    """
    from ..runs import goal_log_path
    from ..validity import control_paragraph, mixed_model, model_gate, write_validity

    gates = [model_gate(_env(opts), path, goal_log_path(opts, name), seed, name)
             for name, path, seed in models]  # models may be named otherwise
    controls, entry = control_paragraph(per_op, rows, metric, label, lower_is_better)
    if "demonstration" not in per_op:
        per_op = per_op.assign(demonstration=models[0][2])
    mixed = mixed_model(per_op, metric, "manual", assisted)
    match, chance = intent_summary(rows)
    write_validity(opts.out, controls=entry, gates=gates, demonstrations=len(models),
                   replications=1, mixed=mixed, intent_match=match, intent_chance=chance)
    return controls, gates, mixed


def skilled_paths(opts: Options) -> list[pathlib.Path]:
    """The models of :data:`DEMONSTRATIONS` independent skilled demonstrations (cached).

    Demonstration 0 is ``model_skilled.json``, the one every single-model section uses.
    """
    futures = [start_model(opts, name, demo=j)
               for j, name in enumerate(model_names(DEMONSTRATIONS))]
    return [f.result() for f in futures]


def validity_gates(opts: Options, paths: list[pathlib.Path]) -> list[Any]:
    """The learning gates of the skilled demonstrations' models ``paths``."""
    from ..runs import goal_log_path
    from ..validity import model_gate

    return [model_gate(_env(opts), path, goal_log_path(opts, name), seed, name)
            for name, path, seed in skilled_models(opts, paths)]


def skilled_models(opts: Options, paths: list[pathlib.Path]) -> list[tuple[str, pathlib.Path,
                                                                             int]]:
    """``validity_section``'s ``models`` for the skilled demonstrations' ``paths``."""
    return [(name, path, demonstration_seed(opts, j))
            for j, (name, path) in enumerate(zip(model_names(len(paths)), paths, strict=True))]


def seed_6_3(opts: Options) -> pathlib.Path:
    """§6.3: novices manual -> skilled demonstration -> the same novices with BSC.

    The novices and the demonstrator are workspace operators (own task-space goals),
    K = :data:`DEMONSTRATIONS` independent demonstrations, each novice over one of their
    models; every novice also runs the positive (``oracle``) and negative (``random``)
    controls. Counterbalanced with practice unless ``--order fixed``. Replication 0
    adds the plan-following operators, the fixed/practice variant, the learning choice
    and the visit-rule check.
    """
    from ..validity import gate_lines, headline_lines

    opts = stage_order(defaults(opts, 8, SEED_6_3_CYCLES))
    models, traces_of = _start_seed_6_3(opts)
    rows = run_specs(opts, paired_stage_specs(opts, models, experiment="seed-6.3",
                                              controls=True))
    per_op = demonstration_of(opts, per_operator(rows), len(models))
    summary = summary_table(per_op)
    summary.to_csv(opts.out / "summary.csv", index=False)
    per_op.to_csv(opts.out / "per_operator.csv", index=False)
    controls, gates, mixed = validity_section(opts, rows, per_op, skilled_models(opts, models))
    ref = DISSERTATION["seed-6.3"]
    lines = [
        "# seed-6.3: novices manual vs BSC (dissertation §6.3)", ""] + controls + \
        headline_lines(mixed, "cycle time", " s", gates) + [
        f"{summary['n_operators'].max()} synthetic novices, {opts.n_cycles} cycles per "
        f"condition, stage order {opts.order}"
        + (f" (odd novices assisted first; practice time constant {opts.practice_cycles:g} "
           "cycles)" if opts.counterbalance else " (manual first, as the dissertation)")
        + f"; {len(models)} skilled demonstrations, novice i assisted over model i % "
        f"{len(models)}. Novices and demonstrator are workspace operators: each picks its "
        "own dig, lift and dump points, sees the bucket with errors that grow with distance "
        "and depth, and moves the sticks through an inverse model of its own; none reads "
        "the plan's joint-space subgoals. *oracle* and *random* are controls, not "
        "assistance conditions.", ""] + condition_table(summary, ref) + unfinished_lines(rows)
    lines += ["", "Paired, per operator (manual -> BSC):", ""] + stats_lines(per_op, "manual",
                                                                          "bsc", opts)
    for cond in CONTROL_CONDITIONS:
        lines += ["", f"Paired, per operator (manual -> {cond}, a control):", ""]
        lines += stats_lines(per_op, "manual", cond, opts, scope=f"control {cond}")
    lines += ["", "Paired per demonstration's model (manual -> BSC):", ""]
    for seed, g in per_op.groupby("demonstration"):
        if g["operator_id"].nunique() < 2:
            lines += [f"Model of demonstration {seed}: fewer than 2 novices, no test.", ""]
            continue
        lines += [f"Model of demonstration {seed}:", ""]
        lines += stats_lines(g, "manual", "bsc", opts, scope=f"demonstration {seed}") + [""]
    lines += ["Dissertation: cycle time -52 % (63.17 -> 32.84 s), sand per minute +213 % "
              "(1.25 -> 3.91 lb/min), 8 novices.", ""] + intent_lines(rows)
    lines += gate_lines(gates)
    if opts.counterbalance:
        lines += order_effect(per_op, opts) + [""]
    if not opts.core_only:
        lines += novice_trait_lines(rows, per_op)
        lines += learning_choice(opts, models[0], per_op)
        lines += plan_following(opts)
        lines += practice_variant(opts, models[0])
        fig = plots.box_by_condition(per_op, [("cycle_time_s", "cycle time [s]"),
                                              ("sand_lb_per_min", "sand moved [lb/min]")],
                                     opts.out / "fig_6_11_boxplots.png",
                                     "novices, manual vs BSC (cf. Fig. 6.11)")
        traces = plots.joint_traces({label: f.result() for label, f in traces_of.items()},
                                    opts.out / "fig_6_10_traces.png")
        lines += [f"![box plots]({fig.name})", "",
                  f"Normalized joint states, first 120 s (cf. Fig. 6.10): ![traces]"
                  f"({traces.name})", ""] + saturation(per_op, rows) + [""]
        lines += visit_rule_sensitivity(opts, models[0])
    lines += provenance(opts, models[0], {"demonstrations": len(models)},
                        experiment="seed-6.3")
    return write_report(opts, lines)


seed_6_3.default_replicate = SEED_6_3_REPLICATIONS  # type: ignore[attr-defined]
#: The headline metric (column, lower is better) replications pool (:mod:`..validity`).
seed_6_3.headline = ("cycle_time_s", True)  # type: ignore[attr-defined]


def former_model(opts: Options) -> pathlib.Path:
    """The skilled demonstration learned with :data:`FORMER_LEARNING` (cached)."""
    from ...identity import file_sha256

    demo_path = opts.out / "demo_skilled.parquet"
    return cached_model(opts, "skilled_former", lambda: Demonstration.from_parquet(demo_path),
                        FORMER_LEARNING,
                        {"copy_of": file_sha256(demo_path, "demonstration")})[1]


def former_specs(opts: Options, former: pathlib.Path) -> list[RunSpec]:
    """The novices with BSC over the former model (their manual runs are shared)."""
    return [s for s in paired_stage_specs(opts, former, experiment="seed-6.3")
            if s.condition == "bsc"]


def learning_choice(opts: Options, model_path: pathlib.Path, per_op: pd.DataFrame
                    ) -> list[str]:
    """The result against one learning choice: demonstration 0 with the former settings.

    :data:`FORMER_LEARNING` was chosen on plan-following calibration demonstrations and
    merges overlapping visit regions (the workspace demonstrator's dig became one
    subgoal); :data:`LEARNING` was chosen on workspace ones by the learning gate.
    Reported, not chosen from. All novices run over model 0 here (the default spreads
    them over the demonstrations), so the comparison is with the same model's gate.
    """
    from ..runs import goal_log_path
    from ..validity import model_gate

    former = former_model(opts)
    rows = run_specs(opts, former_specs(opts, former))
    other = per_operator(rows).assign(condition="bsc_former")
    both = pd.concat([per_op[per_op["condition"] == "manual"], other], ignore_index=True)
    gate = model_gate(_env(opts), former, goal_log_path(opts, "skilled"),
                      demonstration_seed(opts), "skilled_former")
    n_default = SubgoalModel.load_json(model_path).n_subgoals
    lines = ["## The result against a learning choice", "",
             f"The former learning settings ({json.dumps(FORMER_LEARNING)}, chosen on "
             f"calibration demonstrations of the plan-following operators) learn "
             f"{gate.n_subgoals} subgoals from demonstration 0 (the default settings: "
             f"{n_default}); their gate: median {fmt(1000 * gate.median_goal_distance_m, 0)} "
             f"mm, max {fmt(1000 * gate.max_goal_distance_m, 0)} mm, order "
             f"{'ok' if gate.order_ok else 'wrong'} ({' > '.join(gate.learned_order)}): "
             f"{'passes' if gate.passes else 'fails'}. The same novices with BSC over it "
             "(manual runs shared):", ""]
    lines += stats_lines(both, "manual", "bsc_former", opts, scope="former learning")
    return lines + [""]


def plan_following(opts: Options) -> list[str]:
    """The same protocol with the earlier plan-following operators (for comparison)."""
    model_path = learned_model(opts, "skilled_plan_following", family="plan-following")
    rows = run_specs(opts, paired_stage_specs(opts, model_path, experiment="seed-6.3-plan",
                                              family="plan-following"))
    per_op = per_operator(rows)
    summary = summary_table(per_op)
    summary.to_csv(opts.out / "summary_plan_following.csv", index=False)
    lines = ["## The same protocol with plan-following operators", "",
             "The earlier human models: they servo toward the plan's joint-space subgoals, "
             "visited in the order the ESTM prior encodes, so BSC's intent estimate matches "
             "them by construction. Their demonstrator's model is learned the same way.", ""]
    lines += condition_table(summary, DISSERTATION["seed-6.3"]) + unfinished_lines(rows)
    lines += ["", "Paired (manual -> BSC), plan-following operators:", ""]
    lines += stats_lines(per_op, "manual", "bsc", opts, scope="plan-following")
    return lines + [""]


def practice_options(opts: Options) -> Options:
    """The other stage order of seed-6.3's variant section (fixed <-> counterbalanced)."""
    if opts.counterbalance:
        return dataclasses.replace(opts, order="fixed", counterbalance=False,
                                   practice_cycles=None)
    return dataclasses.replace(opts, order="counterbalanced", counterbalance=True,
                               practice_cycles=PRACTICE_CYCLES)


def practice_variant(opts: Options, model_path: pathlib.Path) -> list[str]:
    """The workspace novices in the other stage order (fixed vs counterbalanced)."""
    po = practice_options(opts)
    rows = run_specs(po, paired_stage_specs(po, model_path, experiment="seed-6.3-practice"))
    per_op = per_operator(rows)
    what = (f"counterbalanced (odd ones assisted first) and practising (time constant "
            f"{PRACTICE_CYCLES:g} cycles: each stage starts where the previous one left "
            "them)" if po.counterbalance else
            "in the dissertation's fixed order (manual first) without practice")
    lines = ["## Order and practice", "",
             f"The same novices, all over model 0, {what}; the table above is the other "
             "order.", ""]
    lines += stats_lines(per_op, "manual", "bsc", opts, scope=f"order {po.order}")
    return lines + [""] + (order_effect(per_op, po) if po.counterbalance else []) + [""]


def joint_state_traces(opts: Options, model_path: pathlib.Path) -> dict[str, Future]:
    """Novice 0 unassisted, the skilled operator, novice 0 assisted (Fig. 6.10).

    Futures of ``(t, q)``, started on the experiment's pool (or computed here without one).
    """
    cases = [("novice 0, manual", "manual", population(opts, 0), opts.seed_base + 100),
             ("skilled operator", "manual", OperatorSpec(preset="skilled"),
              opts.seed_base + 950),
             ("novice 0 with BSC", "bsc", population(opts, 0), opts.seed_base + 300)]
    out: dict[str, Future] = {}
    folder = str(opts.out / "traces")  # kept: a resumed run redoes none of them
    for label, cond, op, seed in cases:
        spec = _spec(opts, experiment="traces", condition=cond, operator=op, seed=seed,
                       cycles=opts.n_cycles,
                       model_path=str(model_path) if cond != "manual" else None)
        out[label] = opts.pool.call(joint_trace, spec, folder) if opts.pool is not None \
            else completed(joint_trace(spec, folder))
    return out


def _start_seed_6_3(opts: Options) -> tuple[list[pathlib.Path], dict[str, Future]]:
    """Start all of seed-6.3's work in the order it can run; the K models' paths.

    On a pool that overlaps (:mod:`..pool`), the demonstrations and their learning run
    on workers while the novices' manual runs of every section (model-free) and the
    oracle control (model-free) fill the rest; the runs over each model are submitted
    the moment it exists. The report then only waits for what it reads. Without a pool
    this computes the models in turn, and the sections run their stages as before.
    ``opts.core_only``: the core comparison and its controls only.
    """
    names = model_names(DEMONSTRATIONS)
    futures = [start_model(opts, name, demo=j) for j, name in enumerate(names)]
    extra = not opts.core_only
    plan = start_model(opts, "skilled_plan_following", family="plan-following") \
        if extra else None
    variant = practice_options(opts)
    placeholder = [opts.out / f"model_{n}.json" for n in names]  # free specs do not read it
    sections = [(opts, "seed-6.3", "", True)]
    if extra:
        sections += [(opts, "seed-6.3-plan", "plan-following", False),
                     (variant, "seed-6.3-practice", "", False)]
    free = [s for o, experiment, family, controls in sections
            for s in paired_stage_specs(o, placeholder, experiment=experiment, family=family,
                                        controls=controls) if s.model_path is None]
    submit(opts, free + (visit_rule_specs(opts, None) if extra else []))
    models = [f.result() for f in futures]
    traces = joint_state_traces(opts, models[0]) if extra else {}
    submit(opts, paired_stage_specs(opts, models, experiment="seed-6.3", controls=True))
    if extra:
        submit(opts, former_specs(opts, former_model(opts))  # learned here: ~0.1 s
               + paired_stage_specs(variant, models[0], experiment="seed-6.3-practice")
               + visit_rule_specs(opts, models[0]))
        assert plan is not None
        plan_path = plan.result()
        submit(opts, paired_stage_specs(opts, plan_path, experiment="seed-6.3-plan",
                                        family="plan-following"))
    return models, traces


def order_effect(per_op: pd.DataFrame, opts: Options) -> list[str]:
    """Improvement for manual-first vs assisted-first operators (counterbalanced runs)."""
    wide = per_op.pivot(index="operator_id", columns="condition", values="cycle_time_s")
    idx = {oid: int(oid.rsplit("-", 1)[1]) for oid in wide.index}
    gain = 100 * (wide["bsc"] - wide["manual"]) / wide["manual"]
    first = gain[[idx[o] % 2 == 0 for o in gain.index]].dropna()
    second = gain[[idx[o] % 2 == 1 for o in gain.index]].dropna()
    practice = f"on ({opts.practice_cycles} cycles)" if opts.practice_cycles else "off"
    return ["Order effect (cycle-time change, %): manual first "
            f"{fmt(first.mean(), 1)} (n={len(first)}), assisted first "
            f"{fmt(second.mean(), 1)} (n={len(second)}); practice {practice}."]


# ------------------------------------------------------------------ seed-6.4


def assisted_runs(opts: Options, name: str, conditions: tuple[str, ...], cycles: int,
                  model_path: pathlib.Path | list[pathlib.Path], *,
                  task: dict[str, Any] | None = None,
                  max_episode_steps: int | None = None,
                  controls: bool = False) -> tuple[list[RunSpec], pd.DataFrame]:
    """Every novice under every condition; returns the specs and their stored rows.

    ``model_path``: one model, or one per demonstration (novice ``i`` over model
    ``i % K``). ``controls``: each BSC run also has its ``oracle`` and ``random``
    controls (:func:`~..validity.with_controls`).
    """
    models = model_path if isinstance(model_path, list) else [model_path]
    specs = []
    for i in range(opts.n_operators):
        for k, cond in enumerate(conditions):
            specs.append(_spec(opts,
                experiment=name, condition=cond, operator=population(opts, i),
                seed=opts.seed_base + 1000 * (k + 1) + i, cycles=cycles,
                model_path=None if cond == "manual" else str(models[i % len(models)]),
                task=tuple(sorted((task or {}).items())), max_episode_steps=max_episode_steps))
    if controls:
        specs = with_controls(specs)
    return specs, run_specs(opts, specs)


def seed_6_4(opts: Options) -> pathlib.Path:
    """§6.4: 9 cycles in one deepening trench; manual vs BSC vs BSC/SA, per 3-cycle block."""
    opts = defaults(opts, 10, 9)
    cycles = opts.n_cycles
    from ..validity import gate_lines, headline_lines

    models = skilled_paths(opts)
    model_path = models[0]
    conditions = ("manual", "bsc", "bsc_sa")
    _, rows = assisted_runs(opts, "seed-6.4", conditions, cycles, models,
                            max_episode_steps=40 * 20 * cycles * 3, controls=True)
    per_op = demonstration_of(opts, per_operator(rows), len(models))
    controls, gates, mixed = validity_section(opts, rows, per_op,
                                              skilled_models(opts, models))
    controls += headline_lines(mixed, "cycle time", " s", gates)
    summary = summary_table(per_op)
    summary.to_csv(opts.out / "summary.csv", index=False)
    done = rows[rows["cycle"] > 0].copy()
    done["block"] = (done["cycle"] - 1) // 3
    blocks = done.groupby(["condition", "operator_id", "block"]).agg(
        sand_lb=("cycle_lb", "sum"), cycle_time_s=("cycle_time_s", "mean"),
        n=("cycle", "count")).reset_index()
    blocks = blocks[blocks["n"] == 3]
    blocks.to_csv(opts.out / "blocks.csv", index=False)
    ref = DISSERTATION["seed-6.4"]
    fig1 = plots.blocks_by_condition(blocks, "sand_lb", "sand per 3 cycles [lb]",
                                     opts.out / "fig_6_12_blocks.png",
                                     reference=ref["sand_lb_per_block"])
    figs = [fig1]
    sa = rows[(rows["condition"] == "bsc_sa")].drop_duplicates("run_id")
    if len(sa):
        from ...envs.excavator.kinematics import ArmGeometry

        extras = json.loads(sa.iloc[0]["extras_json"])
        env = make_internal(_env(opts))
        env.reset(seed=0)
        base: Any = env.unwrapped
        geo = ArmGeometry.from_model(base.model)
        soil = base.world.soil
        dofs = base.world.dofs
        nominal = dofs.denormalize(SubgoalModel.load_json(model_path).means)
        adjusted = dofs.denormalize(np.asarray(extras["final_subgoals"]))
        prof = extras["final_profile"]
        planar = [q for q in range(len(nominal)) if abs(nominal[q][0]) < 0.3]
        figs.append(plots.subgoals_over_trench(
            {"nominal subgoals": nominal[planar], "adjusted (BSC/SA)": adjusted[planar]}, geo,
            {"initial": (soil.x, soil.h[soil.h.shape[0] // 2]),
             f"after {cycles} BSC/SA cycles": (np.asarray(prof["x"]), np.asarray(prof["z"]))},
            opts.out / "fig_6_14_subgoals.png"))
        env.close()
    lines = ["# seed-6.4: nine cycles in a deepening trench (dissertation §6.4)", "",
             *controls,
             f"{opts.n_operators} synthetic novices, {cycles} cycles per condition in one "
             "continuous trench per run.", "",
             "| condition | n | cycle time [s] (95 % CI) | dissertation [s] | "
             + " | ".join(f"sand cycles {3 * b + 1}-{3 * b + 3} [lb]" for b in range(3))
             + " | dissertation [lb] |", "|---|---|---|---|---|---|---|---|"]
    for cond in conditions:
        sub = summary[summary["condition"] == cond]
        if sub.empty:
            continue
        r = sub.iloc[0]
        per_block = [blocks[(blocks["condition"] == cond) & (blocks["block"] == b)]["sand_lb"]
                     for b in range(3)]
        cells = []
        for b in per_block:
            m, lo, hi = mean_ci(b)
            cells.append(f"{fmt(m)} ({fmt(lo)}-{fmt(hi)})")
        lines.append(f"| {cond} | {r['n_operators']} | {fmt(r['cycle_time_s_mean'])} "
                     f"({fmt(r['cycle_time_s_ci_low'])}-{fmt(r['cycle_time_s_ci_high'])}) | "
                     f"{fmt(ref['cycle_time_s'][cond])} | " + " | ".join(cells) +
                     f" | {', '.join(str(v) for v in ref['sand_lb_per_block'][cond])} |")
    lines += unfinished_lines(rows)
    lines += ["", "Paired, per operator (manual -> BSC; manual -> BSC/SA; BSC -> BSC/SA):", ""]
    for a, b in (("manual", "bsc"), ("manual", "bsc_sa"), ("bsc", "bsc_sa")):
        lines += [f"**{a} -> {b}**", ""] + stats_lines(per_op, a, b, opts) + [""]
    for cond in CONTROL_CONDITIONS:
        lines += [f"**manual -> {cond}** (a control)", ""]
        lines += stats_lines(per_op, "manual", cond, opts, scope=f"control {cond}") + [""]
    lines += novice_trait_lines(rows, per_op, ("bsc", "bsc_sa"))
    lines += gate_lines(gates)
    lines += [f"![blocks]({figs[0].name})", ""]
    if len(figs) > 1:
        lines += [f"![subgoals]({figs[1].name})", ""]
    lines += provenance(opts, model_path, {"cycles per run": cycles}, experiment="seed-6.4",
                        config=BSCConfig(mode="bsc_sa"))
    return write_report(opts, lines)


# ------------------------------------------------------------------ seed-6.5


#: seed-6.5's skilled workspace operator digs a second scoop when its bucket is under
#: this fill after a drag (the dissertation's operator "sometimes scooped twice"; on
#: calibration seed 5650, 0.5 gave 1 second scoop in 6 cycles, 0.8 gave 4).
REFILL_BELOW = 0.6


def seed_6_5(opts: Options) -> pathlib.Path:
    """§6.5: transition learning with an operator who sometimes scoops twice."""
    opts = defaults(opts, 1, 10)
    cycles = opts.n_cycles
    model_path = learned_model(opts, "skilled")
    spec = _spec(opts, experiment="seed-6.5", condition="bsc",
                   operator=OperatorSpec(preset="skilled",
                                         overrides=(("refill_below", REFILL_BELOW),)),
                   seed=opts.seed_base + 650, cycles=cycles, model_path=str(model_path),
                   controller=(("Q", 0.5), ("learn_from", "uniform"),
                               ("transitions", "learned")),
                   record_transitions=True, max_episode_steps=20 * 60 * cycles)
    rows = run_specs(dataclasses.replace(opts, backend="sequential", progress=False), [spec])
    row = rows.iloc[0]
    history = json.loads(row["extras_json"]).get("transitions", [])
    model = SubgoalModel.load_json(model_path)
    plan = fresh_plan(opts.seed_base + 650, _env(opts))
    dist = np.linalg.norm(model.means[:, None, :] - plan.q_norm[None], axis=2)
    names = [f"{k + 1}:{plan.names[int(dist[k].argmin())]}" for k in range(model.n_subgoals)]
    lines = ["# seed-6.5: learning the subgoal transitions (dissertation §6.5)", "",
             "A skilled workspace operator who digs a second scoop when its bucket is under "
             f"{100 * REFILL_BELOW:.0f} % full after a drag, {cycles} "
             f"cycles with BSC and online transition learning (uniform start, Q = 0.5), over "
             f"the {model.n_subgoals} learned subgoals (named by their nearest plan subgoal).",
             ""]
    if history:
        matrices = [np.asarray(h["matrix"]) for h in history]
        final = matrices[-1]
        pd.DataFrame(final, index=names, columns=names).to_csv(opts.out / "final_matrix.csv")
        rows_updated = [int(h["i"]) for h in history]
        counts = pd.Series(rows_updated).value_counts()
        watch = [int(r) for r in counts.index[:2]]
        fig = plots.transition_evolution(matrices, rows_updated, watch,
                                         opts.out / "fig_6_16_18_transitions.png",
                                         labels=[str(k + 1) for k in range(model.n_subgoals)])
        lines += [f"{len(history)} transition cycles observed and predicted. Final matrix "
                  "(rows: from, columns: to):", "", "```",
                  pd.DataFrame(final, index=names, columns=[str(k + 1) for k in
                               range(model.n_subgoals)]).round(3).to_string(), "```", "",
                  "Largest entry of each row: " + ", ".join(
                      f"{names[i]} -> {int(final[i].argmax()) + 1} ({final[i].max():.3f})"
                      for i in range(final.shape[0])), "",
                  "Dissertation (6 subgoals): every row 0.5 to the next subgoal; row 3 "
                  "0.281 back to subgoal 2.", "", f"![transitions]({fig.name})", ""]
    else:
        lines += ["No transition cycle was detected.", ""]
    from ..validity import gate_lines, write_validity

    # one skilled operator, assisted only: no manual baseline, so no controls and no
    # mixed model (null in validity.json); the gate of the model it was assisted over
    gates = validity_gates(opts, [model_path])
    match, chance = intent_summary(rows)
    write_validity(opts.out, controls={}, gates=gates, demonstrations=1, replications=1,
                   mixed={"estimate": math.nan, "ci_low": math.nan, "ci_high": math.nan},
                   intent_match=match, intent_chance=chance)
    lines += gate_lines(gates)
    lines += provenance(opts, model_path)
    return write_report(opts, lines)


# ------------------------------------------------------------------ seed-6.2


def seed_6_2(opts: Options) -> pathlib.Path:
    """§6.2: learning on the skilled demonstration, MCV vs OPbS."""
    opts = defaults(opts, 1, 3)
    model_path = learned_model(opts, "skilled")
    demo = Demonstration.from_parquet(opts.out / "demo_skilled.parquet")
    plan = fresh_plan(opts.seed_base + 900, _env(opts))
    rows = []
    for method in ("mcv", "opbs"):
        for alpha in (0.1, 1.0, 10.0, 100.0):
            params = {k: v for k, v in LEARNING.items() if k != "method"}
            if method == "opbs":
                params = {k: v for k, v in params.items() if k not in ("window", "gamma")}
            model = learn_subgoals(demo, method=method, **{**params, "alpha": alpha})
            sweeps = model.meta["n_clusters_per_sweep"]
            settled = next((k + 1 for k in range(len(sweeps))
                            if all(v == sweeps[-1] for v in sweeps[k:])), len(sweeps))
            spread = float(np.mean([np.sqrt(np.trace(c) / c.shape[0])
                                    for c in model.covariances]))
            d = np.linalg.norm(plan.q_norm[:, None, :] - model.means[None], axis=2).min(axis=1)
            rows.append({"method": method, "alpha": alpha,
                         "points": len(model.meta["extracted_index"]),
                         "subgoals": model.n_subgoals, "within_cluster_sd": spread,
                         "sweeps_to_settle": settled,
                         "plan_distance_mean": float(d.mean()),
                         "plan_distance_max": float(d.max())})
    table = pd.DataFrame(rows)
    table.to_csv(opts.out / "summary.csv", index=False)
    lines = ["# seed-6.2: learning from the skilled demonstration, MCV vs OPbS", "",
             f"Demonstration: {len(demo)} samples of a skilled 3-cycle run; plan distances "
             "are normalized, from each of the task's 7 subgoals to the nearest learned one.",
             "", "```", table.round(3).to_string(index=False), "```", "",
             "Dissertation (Figs. 6.6-6.7): OPbS gives looser clusters than MCV on the same "
             "demonstration.", ""]
    lines += provenance(opts, model_path)
    return write_report(opts, lines)


# ------------------------------------------------------------------ conflict


def conflict(opts: Options) -> pathlib.Path:
    """Hazards on: BSC with vs without conflict awareness vs manual, two responses."""
    opts = defaults(opts, 8, 3)
    models = skilled_paths(opts)
    model_path = models[0]
    conditions = ("manual", "bsc", "bsc_noca")
    task = {"hazard": True, "hazard_start_s": (5.0, 40.0), "hazard_duration_s": 20.0}
    lines = ["# conflict: an obstacle in the swing path", "",
             f"{opts.n_operators} novices, {opts.n_cycles} cycles; an obstacle enters the "
             "swing path once per run (5-40 s, for 20 s). After their reaction delay the "
             "operators either let go of both sticks (*stop*) or swing back from it "
             "(*reverse*). BSC without conflict awareness never yields (theta_d = pi).", "",
             "| response | condition | n | hazard contacts per run | mean authority | "
             "cycle time [s] | sand [lb/min] |", "|---|---|---|---|---|---|---|"]
    tables, every_rows, every_op = [], [], []
    for response in ("stop", "reverse"):
        specs = []
        for i in range(opts.n_operators):
            for k, cond in enumerate(conditions):
                specs.append(_spec(opts,
                    experiment=f"conflict-{response}", condition=cond,
                    operator=population(opts, i, hazard_response=response),
                    seed=opts.seed_base + 5000 + 1000 * k + i, cycles=opts.n_cycles,
                    model_path=None if cond == "manual" else str(models[i % len(models)]),
                    task=tuple(sorted(task.items()))))
        rows = run_specs(opts, with_controls(specs))
        per_op = per_operator(rows)
        # the validity pools both responses, each novice-response pair one operator
        every_rows.append(rows.assign(run_id=response + ":" + rows["run_id"]))
        every_op.append(per_op.assign(operator_id=response + ":" + per_op["operator_id"]))
        summary = summary_table(per_op)
        runs = rows.drop_duplicates("run_id").groupby("condition")
        summary["hazard_contacts_mean"] = summary["condition"].map(runs["hazard_contacts"].mean())
        summary["mean_authority"] = summary["condition"].map(runs["mean_authority"].mean())
        summary.insert(0, "response", response)
        tables.append(summary)
        for _, r in summary.iterrows():
            lines.append(f"| {response} | {r['condition']} | {r['n_operators']} | "
                         f"{fmt(r['hazard_contacts_mean'])} | {fmt(r['mean_authority'])} | "
                         f"{fmt(r['cycle_time_s_mean'])} | {fmt(r['sand_lb_per_min_mean'])} |")
        tables_stats = stats_lines(per_op, "bsc", "bsc_noca", opts, scope=response)
        lines_stats = ["", f"Paired, {response}: BSC/CA -> BSC without CA", ""] + tables_stats
        tables[-1].attrs["stats"] = lines_stats
    for response, r in zip(("stop", "reverse"), every_rows, strict=True):
        lines += unfinished_lines(r, f"{response}: ")
    for t in tables:
        lines += t.attrs["stats"]
    pd.concat(tables).to_csv(opts.out / "summary.csv", index=False)
    from ..validity import gate_lines, headline_lines

    every = demonstration_of(opts, pd.concat(every_op), len(models))
    controls, gates, mixed = validity_section(opts, pd.concat(every_rows), every,
                                              skilled_models(opts, models))
    controls += headline_lines(mixed, "cycle time (both responses)", " s", gates)
    lines[2:2] = controls
    lines += [""] + gate_lines(gates)
    lines += [""] + provenance(opts, model_path, {"hazard": json.dumps(task)},
                               experiment="conflict")
    return write_report(opts, lines)




# ------------------------------------------------------------------ copilot-vs-bsc
#: The copilots' env: the machine that slows under load, on which they were trained
#: (:data:`bsc_gym.rl.tasks.TASKS`); BSC runs on the same id, over subgoals learned from
#: a skilled demonstration on it.
COPILOT_ENV_ID = "bsc/ExcavatorTrenchLoad-v1"
#: Episode limit per requested cycle: a workspace novice's manual cycle on v1 takes
#: about 57 s on the calibration seeds, so a minute per cycle; every condition is
#: measured over the whole episode (sand per minute of it), so a condition that stalls
#: counts instead of dropping out.
COPILOT_S_PER_CYCLE = 60.0


def copilot_bsc_model(opts: Options) -> pathlib.Path:
    """BSC's model for the copilot benchmark: learned from a demonstration on v1."""
    return learned_model(dataclasses.replace(opts, env_id=COPILOT_ENV_ID), "copilot-bsc")


def copilot_per_operator(rows: pd.DataFrame) -> pd.DataFrame:
    """One row per (condition, operator): over the whole episode, not only whole cycles.

    ``sand_lb_per_min``: sand in the truck at the end over the episode's minutes;
    ``cycles``: cycles completed; ``cycle_time_s``: their mean (NaN without one);
    ``lost_kg``: sand lost outside trench and truck, below 1 mg taken as 0 (the soil
    bookkeeping leaves floating-point residues of +-1e-17 kg, which would turn a % change
    from a spill-free baseline into 1e19 %).
    """
    from ..protocol import LB_PER_KG

    g = rows.groupby(["condition", "operator_id"])
    out = g.agg(truck_kg=("truck_load_kg", "first"), episode_time_s=("episode_time_s", "first"),
                cycles=("completed_cycles", "first"), lost_kg=("lost_kg", "first"),
                mean_authority=("mean_authority", "first")).reset_index()
    out["lost_kg"] = out["lost_kg"].where(out["lost_kg"].abs() >= 1e-6, 0.0)
    out["sand_lb_per_min"] = out["truck_kg"] * LB_PER_KG / (out["episode_time_s"] / 60.0)
    done = rows[rows["cycle"] > 0].groupby(["condition", "operator_id"]).agg(
        cycle_time_s=("cycle_time_s", "mean")).reset_index()
    return out.merge(done, on=["condition", "operator_id"], how="left")


def _copilot_fields(opts: Options) -> dict[str, Any]:
    steps = int(round(COPILOT_S_PER_CYCLE * opts.n_cycles / 0.05))
    return {"cycles": opts.n_cycles, "max_episode_steps": steps}


def _copilot_setting(opts: Options) -> str:
    return (f"Excavator trench-and-load on `{COPILOT_ENV_ID}`, {opts.n_cycles} cycle(s) "
            f"requested per run, episode limit {COPILOT_S_PER_CYCLE * opts.n_cycles:.0f} s; "
            "sand per minute over the whole episode. BSC: subgoals learned from the "
            "skilled workspace operator's demonstration on the same id.")


def _copilot_bench() -> CopilotBench:
    def novice(family: str) -> Any:
        return lambda seed, i: OperatorSpec(population_seed=seed, index=i, family=family)

    def pilot(preset: str) -> Any:
        return lambda seed, i: OperatorSpec(preset=preset)

    return CopilotBench(
        name="copilot-vs-bsc", task="excavator", env_id=COPILOT_ENV_ID,
        groups=(("workspace novices", novice("")),
                ("plan-following novices", novice("plan-following")),
                ("laggy skilled", pilot("laggy")), ("noisy skilled", pilot("noisy")),
                ("surrogate novices", novice("surrogate"))),
        metrics=(("sand_lb_per_min", "sand [lb/min]"), ("cycles", "cycles"),
                 ("cycle_time_s", "cycle time [s]"), ("lost_kg", "lost [kg]")),
        table=(("sand_lb_per_min", "sand [lb/min]", 1.0, 2), ("cycles", "cycles", 1.0, 2),
               ("cycle_time_s", "cycle time [s]", 1.0, 1), ("lost_kg", "lost [kg]", 1.0, 3)),
        better="sand_lb_per_min", worse="lost_kg", bsc_model=copilot_bsc_model,
        per_operator=copilot_per_operator, run_fields=_copilot_fields,
        setting=_copilot_setting, size=(8, 3),
        traits=("reaction_delay_s", "refractory_s", "motor_noise", "model_accuracy",
                "hesitation_s", "deflection_scale"), validity=copilot_validity)


def copilot_validity(opts: Options, rows: pd.DataFrame, per: pd.DataFrame,
                     model_path: pathlib.Path) -> list[str]:
    """The copilot bench's controls (:func:`validity_section`), on its first group.

    The workspace novices (the kind the copilots were trained on, unseen people) on sand
    per minute, the bench's ``better`` metric; the other groups' controls are in
    ``per_operator.csv``. The BSC model's gate is of its v1 demonstration.
    """
    group = COPILOT_BENCH.groups[0][0]
    first = per[per["group"] == group]
    members = set(first["operator_id"])
    sub = rows[rows["stage"].isin(members)]
    v1 = dataclasses.replace(opts, env_id=COPILOT_ENV_ID)
    controls, gates, _ = validity_section(
        v1, sub, first, [("copilot-bsc", model_path, demonstration_seed(opts))],
        metric="sand_lb_per_min", label=f"sand per minute ({group})", lower_is_better=False)
    from ..validity import gate_lines

    return controls + gate_lines(gates)


#: The excavator's copilot-vs-BSC benchmark (:mod:`.copilot`): workspace novices of the
#: evaluation seed (the training kind, unseen people), plan-following novices and
#: surrogate novices (the behaviour clone through motor filters; kinds the copilots
#: never saw), and the skilled workspace operator degraded as Reddy et al.'s laggy and
#: noisy pilots (kinds never seen).
COPILOT_BENCH = _copilot_bench()


def copilot_vs_bsc(opts: Options) -> pathlib.Path:
    """``bsc-gym bench copilot-vs-bsc``: :data:`COPILOT_BENCH`, run."""
    return copilot_bench(COPILOT_BENCH, opts)
