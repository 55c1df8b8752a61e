"""Sand per minute is reported in pounds: every sand figure in the excavator reports."""

import math

import pandas as pd
import pytest

from bsc_gym.benchmark import OperatorSpec, RunSpec, execute
from bsc_gym.benchmark.protocol import LB_PER_KG

try:  # the lead is moving the report helpers out of experiments.py
    from bsc_gym.benchmark.report import per_operator
except ImportError:  # pragma: no cover - before the move
    from bsc_gym.benchmark.experiments import per_operator

KG_PER_LB = 0.45359237  # exact, by definition of the avoirdupois pound


def frame():
    """Two operators, hand-made cycles (kg, s); one run with no completed cycle."""
    cycles = [("manual", "a", 1, 0.50, 60.0), ("manual", "a", 2, 0.70, 30.0),
              ("manual", "b", 1, 0.96, 45.0),
              ("manual", "c", 0, math.nan, math.nan)]  # no cycle: a NaN row
    return pd.DataFrame([{"condition": c, "operator_id": o, "cycle": k, "cycle_kg": kg,
                          "cycle_lb": kg * LB_PER_KG, "cycle_time_s": t,
                          "mean_authority": 0.0, "hazard_contacts": 0}
                         for c, o, k, kg, t in cycles])


def test_the_pound_is_the_pound():
    assert LB_PER_KG == pytest.approx(1.0 / KG_PER_LB, rel=1e-9)


def test_sand_per_minute_sums_pounds_over_minutes():
    out = per_operator(frame()).set_index("operator_id")
    # operator a: 1.2 kg in 90 s = 0.8 kg/min = 1.7637 lb/min
    assert out.loc["a", "sand_lb_per_min"] == pytest.approx((0.5 + 0.7) / KG_PER_LB / 1.5)
    assert out.loc["b", "sand_lb_per_min"] == pytest.approx(0.96 / KG_PER_LB / 0.75)
    assert out.loc["a", "sand_kg_per_cycle"] == pytest.approx(0.6)
    assert out.loc["a", "cycle_time_s"] == pytest.approx(45.0)
    assert out.loc["a", "cycles"] == 2
    assert "c" not in out.index  # a run without a completed cycle has no rate


def test_execute_labels_each_cycle_in_kg_and_lb():
    rows = execute(RunSpec(experiment="t", condition="manual",
                           operator=OperatorSpec(preset="skilled"), seed=7, cycles=1))
    kg, lb = rows["cycle_kg"].iloc[0], rows["cycle_lb"].iloc[0]
    assert kg > 0.1
    assert lb == pytest.approx(kg / KG_PER_LB)


def test_runs_that_did_not_finish_their_cycles_are_said_under_the_table():
    from bsc_gym.benchmark.report import unfinished_lines

    rows = frame().assign(run_id=lambda d: d["operator_id"],
                          completed_cycles=lambda d: d["operator_id"].map({"a": 2, "b": 1,
                                                                           "c": 0}),
                          cycles_requested=2)
    (blank, text), = [unfinished_lines(rows, "stop: ")]
    assert blank == "" and text.startswith("stop: 2 of 3 runs did not finish")
    assert "finished none, so left out of their condition's n and means: manual 1" in text
    assert "averaged over the cycles they finished: manual 1." in text
    # c has no cycle time, so the table's n leaves it out: the note is what says so
    assert "c" not in set(per_operator(rows)["operator_id"])
    assert unfinished_lines(rows[rows["operator_id"] == "a"]) == []
