"""How effects vary with operators' traits (``report.trait_values/effects_over/trait_lines``)
and the excavator reports' novice-trait section."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from bsc_gym.benchmark.report import effects_over, trait_lines, trait_values


def rows_and_per_op(n=8, effect_of=lambda i: 0.0):
    """Stored-row stand-ins (one per run) and per-operator metrics under two conditions."""
    rows, per = [], []
    for i in range(n):
        traits = {"delay_s": 0.2 + 0.05 * i, "axes": 1 + i % 2, "style": "x", "flag": True,
                  "constant": 0.5}
        for cond in ("manual", "bsc"):
            rows.append({"operator_id": f"op-{i}", "condition": cond,
                         "traits_json": json.dumps(traits), "goal_to_subgoal_m": 0.05 + 0.01 * i
                         if cond == "bsc" else math.nan})
            per.append({"operator_id": f"op-{i}", "condition": cond,
                        "cycle_time_s": 60.0 + (effect_of(i) if cond == "bsc" else 0.0),
                        "sand_lb_per_min": 1.0})
    return pd.DataFrame(rows), pd.DataFrame(per)


def test_trait_values_are_numbers_or_nan():
    rows, _ = rows_and_per_op(3)
    t = trait_values(rows, ("delay_s", "style", "flag", "missing"))
    assert list(t.index) == ["op-0", "op-1", "op-2"]
    assert t["delay_s"].tolist() == pytest.approx([0.2, 0.25, 0.3])
    assert t[["style", "flag", "missing"]].isna().all().all()  # a string, a bool, absent


def test_an_effect_that_follows_a_trait_has_rho_one_and_a_flat_one_none():
    rows, per = rows_and_per_op(effect_of=lambda i: -3.0 * i)  # faster with longer delay
    traits = trait_values(rows, ("delay_s", "axes", "constant"))
    effects = effects_over(per, "cycle_time_s", "manual", ("bsc", "absent"))
    assert list(effects) == ["bsc"]  # a condition not run has no effect
    np.testing.assert_allclose(effects["bsc"].to_numpy(), -3.0 * np.arange(8))
    lines = trait_lines(traits, effects)
    assert lines[0].startswith("- delay_s (range 0.2 to 0.55): bsc rho -1.00 (p ")
    assert len(lines) == 1  # axes has 2 values (< 3), constant 1: left out
    assert any(line.startswith("- axes ") for line in trait_lines(traits, effects, min_values=2))
    assert trait_lines(traits, effects, min_pairs=9) == []  # too few operators


def test_the_seed_6_3_report_relates_the_effect_to_the_novices_traits():
    from bsc_gym.benchmark.experiments.excavator import NOVICE_TRAITS, novice_trait_lines

    rows, per = rows_and_per_op(effect_of=lambda i: 2.0 * i)
    text = "\n".join(novice_trait_lines(rows, per))
    assert "Spearman over 8 novices" in text and "p unadjusted" in text
    # the two traits the stand-ins share with the novices' are absent here: only the
    # measured goal distance relates (its values rise with the effect)
    assert "- goal_to_subgoal_m (range 0.05 to 0.12): bsc cycle time rho 1.00" in text
    assert "1 test," in text and "about 0.1 of them" in text  # sand/min does not vary
    assert "max_axes" in NOVICE_TRAITS and "hesitation_s" in NOVICE_TRAITS


def test_a_trait_section_names_its_conditions_tests_and_chance_and_is_empty_without_traits():
    from bsc_gym.benchmark.report import trait_section

    rows, per = rows_and_per_op(effect_of=lambda i: 1.0 + i * i)
    traits = trait_values(rows, ("delay_s", "constant"))
    lines = trait_section(traits, per, (("cycle_time_s", "cycle"),), "manual", ("bsc",),
                          who="pilots", note="a note")
    assert lines[0].startswith("How the effect (bsc - manual, per operator) varies with the "
                               "pilots' traits (Spearman over 8 pilots; 1 test, p unadjusted")
    assert lines[0].endswith("; a note):")
    assert lines[2].startswith("- delay_s (range 0.2 to 0.55): bsc cycle rho 1.00")
    flat = trait_values(rows, ("constant", "style"))
    assert trait_section(flat, per, (("cycle_time_s", "cycle"),), "manual", ("bsc",),
                         who="pilots") == []
