"""``bsc-gym bench copilot-vs-bsc``: learned copilots against BSC on held-out operators.

On the quadrotor's diamond (one of the four uses of the design card: RL operator
surrogates and learned copilots, issue #16): each held-out operator flies unassisted
(``manual``), with BSC over the subgoals learned from the hand-held demonstration (as
``bsc-gym bench quadrotor``), and with each shipped copilot (``copilot-residual``,
``copilot-reddy``; :mod:`bsc_gym.rl.copilot`). The copilots were trained against 8
surrogate novices of population seed
:data:`~bsc_gym.rl.copilot.TRAINING_POPULATION_SEED`; every operator here is held out:

- ``scripted novices``: the scripted novice population of the evaluation seed (a kind of
  operator the copilots never saw);
- ``surrogate novices``: surrogate novices of the evaluation population seed (the
  training type, unseen seeds);
- ``surrogate laggy`` / ``surrogate noisy``: Reddy et al.'s laggy (p = 0.8) and noisy
  (p = 0.3) pilots on the same policy (types the copilots were not trained with).

Every condition of one operator flies from the same env seed (paired). Paired statistics
(manual -> each assistance, and BSC -> each copilot) per group, as the other reports.
Every flight is a stored run (``runs/``: resumable, verified; a copilot run's id hashes
the policy file), summarised in ``per_operator.csv``.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from ...human_models.spec import OperatorSpec
from ..protocol import COPILOT_CONDITIONS, RunSpec
from ..report import fmt, stats_lines, write_report
from ..runs import Options, defaults, run_specs
from .quadrotor import ENV_ID, WHOLE_TURNS, handheld_model, per_operator

TASK = "quadrotor"
CONDITIONS = ("manual", "bsc", *COPILOT_CONDITIONS)
#: Operator groups: (name, spec of member i given the evaluation population seed).
GROUPS: tuple[tuple[str, Any], ...] = (
    ("scripted novices", lambda seed, i: OperatorSpec(population_seed=seed, index=i,
                                                      task=TASK)),
    ("surrogate novices", lambda seed, i: OperatorSpec(population_seed=seed, index=i,
                                                       task=TASK, family="surrogate")),
    ("surrogate laggy", lambda seed, i: OperatorSpec(preset="surrogate-laggy", task=TASK,
                                                     family="surrogate")),
    ("surrogate noisy", lambda seed, i: OperatorSpec(preset="surrogate-noisy", task=TASK,
                                                     family="surrogate")),
)
METRICS = (("laps", "laps flown"), ("crashed", "crashed (0/1)"),
           ("waypoint_error_m", "waypoint error [m]"), ("lap_time_s", "lap time [s]"))
#: Episode limit per requested lap [steps of 10 ms], as ``bench quadrotor``.
STEPS_PER_LAP = 4000


def flight_specs(opts: Options, model_path: Any) -> list[RunSpec]:
    """Every held-out operator of every group under every condition, paired by env seed.

    ``stage`` names the group and the member (``"surrogate laggy|03"``): a preset group's
    members are one operator flown from different env seeds.
    """
    from ...rl.pretrained import copilot_path

    paths = {"manual": None, "bsc": str(model_path),
             **{c: str(copilot_path(TASK, c.removeprefix("copilot-")))
                for c in CONDITIONS[2:]}}
    specs = []
    for g, (group, make_spec) in enumerate(GROUPS):
        for i in range(opts.n_operators):
            for cond in CONDITIONS:
                specs.append(RunSpec(
                    experiment="copilot-vs-bsc", condition=cond, stage=f"{group}|{i:02d}",
                    operator=make_spec(opts.population_seed, i),
                    seed=opts.seed_base + 7000 + 100 * g + i, cycles=opts.n_cycles,
                    env_id=ENV_ID, model_path=paths[cond],
                    controller=(("whole_turns", WHOLE_TURNS),),
                    max_episode_steps=STEPS_PER_LAP * opts.n_cycles))
    return specs


def flights(rows: pd.DataFrame) -> pd.DataFrame:
    """One row per flight: group, operator (group member), condition and its metrics."""
    rows = rows.assign(member=rows["operator_id"], operator_id=rows["stage"])
    per = per_operator(rows)
    first = rows.drop_duplicates(["condition", "operator_id"])[
        ["condition", "operator_id", "member", "seed"]]
    per = per.merge(first, on=["condition", "operator_id"])
    per["group"] = per["operator_id"].str.split("|").str[0]
    per["crashed"] = per["crashed"].astype(float)
    order = {c: k for k, c in enumerate(CONDITIONS)}
    groups = {g: k for k, (g, _) in enumerate(GROUPS)}
    return per.sort_values(["group", "operator_id", "condition"],
                           key=lambda c: c.map(groups) if c.name == "group" else
                           c.map(order) if c.name == "condition" else c).reset_index(drop=True)


def copilot_vs_bsc(opts: Options) -> Any:
    """Manual vs BSC vs learned copilots on the quadrotor, on held-out operators."""
    opts = defaults(opts, 8, 1)
    _, model_path = handheld_model(opts)
    per_op = flights(run_specs(opts, flight_specs(opts, model_path)))
    per_op.to_csv(opts.out / "per_operator.csv", index=False)
    means = per_op.groupby(["group", "condition"], sort=False)[
        ["laps", "crashed", "waypoint_error_m", "lap_time_s"]].mean().reset_index()
    means.to_csv(opts.out / "summary.csv", index=False)
    lines = ["# copilot-vs-bsc: learned copilots and BSC on held-out operators", "",
             f"Quadrotor diamond, {opts.n_cycles} lap(s) per run (episode limit "
             f"{STEPS_PER_LAP * opts.n_cycles / 100:.0f} s), {opts.n_operators} operators "
             f"per group, evaluation population seed {opts.population_seed}, env seeds from "
             f"{opts.seed_base + 7000}. Copilots: the shipped ones "
             "(`bsc_gym/rl/pretrained/MANIFEST.json` gives their training commands), "
             "trained against surrogate novices of population seed 1100 only.", "",
             "| group | condition | laps flown | crashed | waypoint error [m] | lap time [s] |",
             "|---|---|---|---|---|---|"]
    for _, r in means.iterrows():
        lines.append(f"| {r['group']} | {r['condition']} | {fmt(r['laps'])} | "
                     f"{fmt(100 * r['crashed'], 0)} % | {fmt(r['waypoint_error_m'], 3)} | "
                     f"{fmt(r['lap_time_s'])} |")
    verdict = []
    for group, _ in GROUPS:
        sub = per_op[per_op["group"] == group]
        lines += ["", f"## {group}", ""]
        for a, b in [("manual", c) for c in CONDITIONS[1:]] + [("bsc", c)
                                                               for c in CONDITIONS[2:]]:
            lines += [f"{a} -> {b}:", ""]
            lines += stats_lines(sub, a, b, METRICS, record=opts, scope=group) + [""]
        for cond in CONDITIONS[2:]:
            c, bsc = sub[sub["condition"] == cond], sub[sub["condition"] == "bsc"]
            laps_c, laps_b = float(c["laps"].mean()), float(bsc["laps"].mean())
            crash_c, crash_b = float(c["crashed"].mean()), float(bsc["crashed"].mean())
            word = "beats" if laps_c > laps_b and crash_c <= crash_b else \
                "does not beat"
            verdict.append(f"- {group}: {cond} {word} BSC (laps {fmt(laps_c)} vs "
                           f"{fmt(laps_b)}, crashed {fmt(100 * crash_c, 0)} % vs "
                           f"{fmt(100 * crash_b, 0)} %).")
    lines += ["## Where a copilot beats BSC and where it fails", "",
              "By the group means (laps flown higher and crashes no more frequent; the "
              "paired tests above say whether a difference is more than noise):", ""]
    lines += verdict + [""]
    return write_report(opts, lines)
