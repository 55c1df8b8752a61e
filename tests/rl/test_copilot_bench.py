"""The copilot-vs-BSC benchmark's task-independent parts (``experiments/copilot.py``)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from bsc_gym.benchmark.experiments.copilot import CONDITIONS, CopilotBench, trait_lines
from bsc_gym.benchmark.runs import Options
from bsc_gym.human_models.spec import OperatorSpec


def bench(**kw):
    base = dict(name="x", task="excavator", env_id="bsc/ExcavatorTrenchLoad-v1",
                groups=(("g", lambda seed, i: OperatorSpec(population_seed=seed, index=i)),),
                metrics=(("score", "score"),), table=(("score", "score", 1.0, 2),),
                better="score", worse="bad", bsc_model=lambda o: None,
                per_operator=lambda r: r, run_fields=lambda o: {"cycles": 1},
                setting=lambda o: "", traits=("noise",))
    return CopilotBench(**{**base, **kw})


def per_run(effect_of_noise: float, n: int = 8) -> pd.DataFrame:
    rng = np.random.default_rng(0)
    rows = []
    for i in range(n):
        noise = 0.1 + 0.02 * i
        for cond in CONDITIONS:
            gain = 0.0 if cond == "manual" else effect_of_noise * noise
            rows.append({"group": "g", "operator_id": f"g|{i:02d}", "condition": cond,
                         "score": 1.0 + gain + 1e-3 * rng.standard_normal(), "noise": noise})
    return pd.DataFrame(rows)


def test_trait_lines_report_how_the_effect_follows_a_trait():
    text = "\n".join(trait_lines(bench(), per_run(10.0), "g"))
    assert "noise (range 0.1 to 0.24)" in text
    assert text.count("rho 1.00") == len(CONDITIONS) - 1  # the effect grows with noise
    flat = "\n".join(trait_lines(bench(), per_run(0.0), "g"))
    assert "rho 1.00" not in flat  # no relation: rho is noise, not 1


def test_trait_lines_skip_traits_that_do_not_vary():
    per = per_run(10.0).assign(noise=0.2)
    assert trait_lines(bench(), per, "g") == []


def test_run_list_pairs_conditions_by_env_seed_and_names_the_copilot_files(tmp_path):
    pytest.importorskip("stable_baselines3")
    from bsc_gym.benchmark.experiments.copilot import run_list
    from bsc_gym.benchmark.runs import defaults

    opts = defaults(Options(out=tmp_path, operators=2, cycles=1), 2, 1)
    b = bench(task="quadrotor", env_id="bsc/QuadrotorAcrobatics-v0")
    specs = run_list(b, opts, tmp_path / "model.json")
    assert len(specs) == 2 * len(CONDITIONS)
    for i in range(2):
        mine = [s for s in specs if s.stage == f"g|{i:02d}"]
        assert len({s.seed for s in mine}) == 1 and len(mine) == len(CONDITIONS)
    paths = {s.condition: s.model_path for s in specs}
    assert paths["manual"] is None and paths["bsc"].endswith("model.json")
    assert paths["copilot-residual"].endswith("quadrotor_copilot_residual.zip")
    assert json.dumps([s.to_dict() for s in specs], default=str)  # JSON-safe specs


def test_excavator_copilots_train_against_scripted_workspace_novices():
    from bsc_gym.rl.copilot import TRAINING_POPULATION_SEED, training_population

    ops = training_population("excavator", 0.05, n=2)
    assert [op.traits()["model"] for op in ops] == ["workspace", "workspace"]
    assert ops[1].operator_id == f"workspace-novice-s{TRAINING_POPULATION_SEED}-01"
    assert TRAINING_POPULATION_SEED < Options.__dataclass_fields__["seed_base"].default


def test_rl_task_rejects_an_unknown_copilot_population():
    from bsc_gym.errors import ConfigError
    from bsc_gym.rl.tasks import RLTask

    with pytest.raises(ConfigError, match="copilot_operators.*'people'"):
        RLTask("x", "bsc/QuadrotorAcrobatics-v0", 10, "PPO", copilot_operators="people")


@pytest.mark.slow
def test_excavator_copilot_trains_and_assists_at_a_tiny_budget(tmp_path):
    """``train_copilot`` on the excavator writes its artefacts; ``CopilotAssist`` runs it."""
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym

    from bsc_gym.rl.copilot import CopilotAssist, train_copilot

    score = train_copilot("excavator", "residual", 1024, tmp_path / "c", n_envs=1,
                          population=2)
    assert score["steps"] >= 1024 and (tmp_path / "c" / "model.zip").is_file()
    assert np.isfinite(score["policy"]["mean_return"])
    env = CopilotAssist(gym.make("bsc/ExcavatorTrenchLoad-v1"), tmp_path / "c" / "model.zip",
                        "residual")
    env.reset(seed=0)
    u_h = np.array([0.5, 0.0, -0.5, 0.0], dtype=np.float32)
    _, _, _, _, info = env.step(u_h)
    change = info["command"] - u_h
    assert np.all(np.abs(change) <= 0.3 + 1e-6)  # the residual scale bounds the copilot
    env.close()


def test_random_copilot_control_is_seeded_by_the_reset_and_bounded_by_the_scale():
    import gymnasium as gym

    from bsc_gym.rl.copilot import CopilotAssist, RandomCopilot

    def commands(seed):
        env = CopilotAssist(gym.make("bsc/QuadrotorAcrobatics-v0"), RandomCopilot(3),
                            "residual")
        env.reset(seed=seed)
        out = [env.step(np.zeros(3, dtype=np.float32))[4]["command"] for _ in range(5)]
        env.close()
        return np.array(out)

    a = commands(3)
    assert np.array_equal(a, commands(3)) and not np.array_equal(a, commands(4))
    assert 0 < np.abs(a).max() <= 0.3 + 1e-6


@pytest.mark.parametrize("task,kind", [("excavator", "residual"), ("excavator", "reddy"),
                                       ("quadrotor", "random")])
def test_copilot_assist_passes_gymnasiums_checker(task, kind):
    """``CopilotAssist`` (the copilot between an operator and the env) is a proper env."""
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    from bsc_gym.rl.copilot import CopilotAssist, RandomCopilot
    from bsc_gym.rl.pretrained import copilot_path
    from bsc_gym.rl.tasks import rl_task

    base = gym.make(rl_task(task).env_id, max_episode_steps=50)
    policy = "random" if kind == "random" else copilot_path(task, kind)
    env = CopilotAssist(base, policy, "residual" if kind == "random" else kind)
    assert isinstance(env.policy, RandomCopilot) == (kind == "random")
    check_env(env, skip_render_check=True)
    again = gym.make(env.spec)  # the spec records the copilot: the wrapper is rebuilt
    assert isinstance(again, CopilotAssist) and again.kind == env.kind
    again.close()
    env.close()


def verdict_data(n: int = 10) -> pd.DataFrame:
    """Per-operator scores (higher is better) and a bad count, by condition.

    reddy: 2 higher than every other condition for everyone (no more bad); residual: as
    high, but with more bad; random: manual plus one operator's outlier (a large mean
    gain, no consistent one); bsc: manual with alternating small differences.
    """
    rows = []
    for i in range(n):
        manual = 1.0 + 0.1 * i
        score = {"manual": manual, "bsc": manual + (0.05 if i % 2 else -0.05) * (1 + i),
                 "copilot-random": manual + (50.0 if i == 0 else 0.0),
                 "copilot-reddy": manual + 60.0 + 0.01 * i,
                 "copilot-residual": manual + 60.0 + 0.02 * i}
        for cond, value in score.items():
            bad = 1.0 + 0.1 * i if cond == "copilot-residual" else 0.0
            rows.append({"group": "g", "operator_id": f"g|{i:02d}", "condition": cond,
                         "score": value, "bad": bad})
    return pd.DataFrame(rows)


def test_verdicts_rest_on_the_paired_tests_not_on_the_means():
    from bsc_gym.benchmark.experiments.copilot import verdict_lines

    lines = verdict_lines(bench(), verdict_data())
    text = "\n".join(lines)
    assert len(lines) == 6  # 2 copilots x (bsc, manual, random)
    for ref in ("bsc", "manual", "copilot-random"):
        assert f"- copilot-reddy beats {ref}:" in text
        assert f"- copilot-residual loses to {ref}:" in text  # more bad, whatever the score
    assert "Holm-adjusted" in text and "n 10" in text


def test_a_gain_of_one_operator_is_no_verdict_and_a_loss_is_one():
    from bsc_gym.benchmark.experiments.copilot import verdict_lines

    per = verdict_data()
    # the reddy copilot now equals the random control: its mean over manual is +5 from
    # one operator's outlier; by the paired test that is no gain
    reddy = per["condition"] == "copilot-reddy"
    per.loc[reddy, "score"] = per.loc[per["condition"] == "copilot-random", "score"].to_numpy()
    text = "\n".join(verdict_lines(bench(), per))
    assert "- copilot-reddy cannot be told apart from manual:" in text
    assert "- copilot-reddy cannot be told apart from bsc:" in text
    # lower for everyone: a loss
    per.loc[reddy, "score"] = per.loc[per["condition"] == "manual", "score"].to_numpy() - 3.0 \
        - 0.01 * np.arange(reddy.sum())
    text = "\n".join(verdict_lines(bench(), per))
    assert "- copilot-reddy loses to manual:" in text


def test_an_outcome_of_zero_or_one_is_tested_by_mcnemar():
    from bsc_gym.benchmark.experiments.copilot import verdict_lines

    per = verdict_data()
    per["bad"] = ((per["condition"] == "copilot-residual")
                  & (per["operator_id"] != "g|00")).astype(float)  # 9 of 10 crash
    assert "McNemar" not in "\n".join(verdict_lines(bench(), per))  # a quantity: Wilcoxon
    text = "\n".join(verdict_lines(bench(worse_is_outcome=True), per))
    assert "- copilot-residual loses to manual:" in text
    assert "bad 9 of 10 vs 0 of 10 (McNemar exact p 0.0039)" in text
    assert "- copilot-reddy beats manual:" in text and "bad 0 of 10 vs 0 of 10" in text
