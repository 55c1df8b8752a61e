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
Runs are executed in-process (not through the result store) and written to
``per_operator.csv``.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

from ...human_models.recording import run_operator
from ...human_models.spec import OperatorSpec
from ...shared_control import BSCConfig, SubgoalModel
from ...wrappers import BlendedSharedControl
from ..report import fmt, stats_lines, write_report
from ..runs import Options, defaults
from .quadrotor import ENV_ID, WHOLE_TURNS, handheld_model

TASK = "quadrotor"
CONDITIONS = ("manual", "bsc", "copilot-residual", "copilot-reddy")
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


def _env(condition: str, model: SubgoalModel, cycles: int) -> gym.Env:
    env = gym.make(ENV_ID, max_episode_steps=STEPS_PER_LAP * cycles)
    if condition == "manual":
        return env
    if condition == "bsc":
        return BlendedSharedControl(env, model, config=BSCConfig(whole_turns=WHOLE_TURNS))
    from ...rl.copilot import CopilotAssist
    from ...rl.pretrained import copilot_path

    kind = condition.removeprefix("copilot-")
    return CopilotAssist(env, copilot_path(TASK, kind), kind)


def fly(group: str, spec: OperatorSpec, index: int, condition: str, seed: int,
        model: SubgoalModel, cycles: int) -> dict[str, Any]:
    """One paired run: the operator of ``spec`` under ``condition`` from env ``seed``."""
    env = _env(condition, model, cycles)
    dt = float(env.unwrapped.dt)  # type: ignore[attr-defined]
    op = spec.build(dt)
    run = run_operator(env, op, cycles=cycles, seed=seed)
    env.close()
    m = run.metrics
    errors = m["waypoint_errors_m"]
    return {"group": group, "operator_id": f"{group.split()[1]}-{index:02d}",
            "member": op.operator_id, "condition": condition, "seed": seed,
            "laps": int(m["laps_completed"]),
            "lap_time_s": float(np.mean(m["lap_times_s"])) if m["lap_times_s"] else math.nan,
            "waypoint_error_m": float(np.mean(errors)) if errors else math.nan,
            "crashed": float(m["crashes"] > 0), "flips": int(m["flips_completed"]),
            "episode_time_s": run.steps * dt}


def copilot_vs_bsc(opts: Options) -> Any:
    """Manual vs BSC vs learned copilots on the quadrotor, on held-out operators."""
    opts = defaults(opts, 8, 1)
    _, model_path = handheld_model(opts)
    model = SubgoalModel.load_json(model_path)
    rows = []
    for g, (group, make_spec) in enumerate(GROUPS):
        for i in range(opts.n_operators):
            seed = opts.seed_base + 7000 + 100 * g + i
            spec = make_spec(opts.population_seed, i)
            for cond in CONDITIONS:
                rows.append(fly(group, spec, i, cond, seed, model, opts.n_cycles))
    per_op = pd.DataFrame(rows)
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
