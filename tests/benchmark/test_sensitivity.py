import json
import math
import pathlib

import numpy as np
import pandas as pd
import pytest

from bsc_gym.benchmark.experiments import EXPERIMENTS
from bsc_gym.benchmark.experiments import sensitivity as sens
from bsc_gym.benchmark.runs import Options
from bsc_gym.cli import main
from bsc_gym.human_models import trench_operator as tw
from bsc_gym.human_models.presets import CALIBRATION_POPULATION_SEEDS, MIN_EVALUATION_SEED


def test_registered_and_sizes():
    assert "sensitivity" in EXPERIMENTS
    assert EXPERIMENTS["sensitivity"].task == "excavator"
    assert sens.DEFAULT.n_variants == 5 * (len(sens.DEFAULT.factors) + 1)
    assert set(sens.DEFAULT.factors) >= {"hesitation_p", "compliance", "precision_scale"}
    assert sens.BROAD.factors == sens.FACTOR_NAMES
    assert sens.DEFAULT.trajectories >= sens.QUICK.trajectories
    out = pathlib.Path("unused")
    assert sens.size_of(Options(out=out)) == sens.DEFAULT
    quick = sens.size_of(Options(out=out, operators=1))
    assert quick.factors == sens.QUICK.factors and quick.eval_operators == 1
    assert sens.size_of(Options(out=out, operators=9, cycles=2)).eval_operators == 9
    with pytest.raises(ValueError, match="factors"):
        sens.Size(1, 1, 4, ("no_such_factor",), 2, 2, 1, 0.1, 3)


def test_the_unmodified_population_is_the_default_one():
    assert sens.variant_overrides({}) == {}
    nominal = {f.name: f.nominal for f in sens.FACTORS}
    assert sens.variant_overrides(nominal) == {}
    with pytest.raises(ValueError, match="unknown factor"):
        sens.variant_overrides({"hesitation": 2.0})


@pytest.mark.parametrize("u", [0.0, 1.0])
def test_corner_variants_build_valid_people_who_keep_their_quantiles(u):
    values = {f.name: f.value(u) for f in sens.FACTORS}
    over = sens.variant_overrides(values)
    json.dumps(over)  # run specs carry them: plain JSON
    people = tw.workspace_novices(4, 101, **over)
    base = tw.workspace_novices(4, 101)
    lo, hi = tw.NOVICE_DISTRIBUTIONS["motor_noise"][1:]
    for p, b in zip(people, base, strict=True):
        t, d = p.start_traits, b.start_traits
        # the same person, moved: her quantile in a scaled uniform is kept
        assert math.isclose((t.motor_noise / values["motor_noise_scale"] - lo) / (hi - lo),
                            (d.motor_noise - lo) / (hi - lo), abs_tol=1e-4)
        assert t.max_axes in ((1,) if u == 0.0 else (2, 3))
        assert math.isclose(t.angle_tol_rad,
                            tw.WORKSPACE_NOVICE.angle_tol_rad * values["precision_scale"])
        centre = 0.5 * sum(tw.NOVICE_DISTRIBUTIONS["dig_depth_m"][1:])
        target = tw.WORKSPACE_SKILLED.dig_depth_m + values["style_mismatch"] * (
            centre - tw.WORKSPACE_SKILLED.dig_depth_m)
        depth = t.dig_depth_m / tw.CALIBRATED.get("depth_scale", 1.0)
        assert abs(depth - target) <= 0.5 * 0.014 + 1e-9  # inside the moved range


def test_next_pace_steps():
    target = 63.17
    # one point: the assumed power law, at most MAX_STEP
    assert sens.next_pace([(1.0, target / 1.2)], target) == pytest.approx(1.44, rel=1e-3)
    assert sens.next_pace([(1.0, 10.0)], target) == pytest.approx(sens.MAX_STEP)
    # a bracket: the next pace lies inside it
    p = sens.next_pace([(1.0, 50.0), (3.0, 90.0)], target)
    assert 1.0 < p < 3.0
    # never outside the bounds
    assert sens.next_pace([(9.0, 20.0), (10.0, 21.0)], target) <= sens.PACE_BOUNDS[1]
    with pytest.raises(ValueError):
        sens.next_pace([], target)


def _fake_runs(response, calls):
    """A run_specs stand-in: manual cycle time = response(pace, overrides)."""
    def run_specs(opts, specs):
        calls.append(len(specs))
        rows = []
        for s in specs:
            over = dict(s.operator.overrides)
            t = response(over["pace_scale"], over, s.seed)
            rows.append({"run_id": s.run_id, "cycle": 1, "cycle_time_s": t,
                         "completed_cycles": s.cycles, "cycles_requested": s.cycles,
                         "episode_time_s": t * s.cycles})
        return pd.DataFrame(rows)
    return run_specs


def test_recalibration_lands_every_variant_on_a_smooth_response(monkeypatch, tmp_path):
    # a saturating response like the operators': T = a(h) * pace ** 0.4 + b, per person
    def response(pace, over, seed):
        h = over.get("hesitation_scale", 1.0)
        return (20.0 + 8.0 * h) * pace ** 0.4 + 6.0 + (seed % 7)

    calls = []
    monkeypatch.setattr(sens, "run_specs", _fake_runs(response, calls))
    size = sens.QUICK
    _, vs = sens.variants(size)
    cal = sens.recalibrate(Options(out=tmp_path), size, vs, lambda _: None)
    assert set(cal) == {v.key for v in vs}
    for c in cal.values():
        assert c.converged and abs(c.cycle_time_s / sens.TARGET_CYCLE_S - 1) <= size.tolerance
        assert c.rounds <= size.max_rounds
    # each round is one batch, of the variants still off target only
    people = len(sens.calibration_people(size))
    assert calls[0] == len(vs) * people and all(n % people == 0 for n in calls)
    assert calls == sorted(calls, reverse=True)


def test_recalibration_that_cannot_land_says_so(monkeypatch, tmp_path):
    # a jump over the whole band: no pace lands; the closest point is kept, flagged
    def response(pace, over, seed):
        return 40.0 if pace < 2.0 else 90.0

    monkeypatch.setattr(sens, "run_specs", _fake_runs(response, []))
    size = sens.QUICK
    _, vs = sens.variants(size)
    cal = sens.recalibrate(Options(out=tmp_path), size, vs[:1], lambda _: None)
    c = cal["default"]
    assert not c.converged and c.cycle_time_s in (40.0, 90.0)
    assert c.pace in [p for p, _ in c.points]


@pytest.mark.slow  # ~20 s: the quick sizes, 4 populations
def test_quick_sensitivity_from_the_cli(tmp_path, capsys):
    args = ["bench", "sensitivity", "--out", str(tmp_path), "--operators", "1",
            "--backend", "sequential", "--quiet"]
    assert main(args) == 0
    report = (tmp_path / "report.md").read_text()
    for heading in ("## The BSC effect over the variants", "## Which traits drive it (Morris)",
                    "## Factors", "## Recalibration (calibration seeds only)",
                    "## Provenance", "stage seeds: calibration", "stage seeds: evaluation",
                    "fig_sensitivity.png", "5-95 %", "helps in"):
        assert heading in report
    assert "(quick sizes: a check of the machinery, not an answer)" in report.splitlines()[0]
    assert (tmp_path / "fig_sensitivity.png").stat().st_size > 10_000
    table = pd.read_csv(tmp_path / "variants.csv")
    size = sens.size_of(Options(out=tmp_path, operators=1))
    assert len(table) == size.n_variants + 1
    assert table["kind"].tolist().count("default") == 1
    assert set(table["verdict"]) <= {"helps", "hurts", "none", "unknown"}
    assert (table["n_pairs"] == 1).all()
    morris = pd.read_csv(tmp_path / "morris.csv")
    assert sorted(morris["factor"]) == sorted(size.factors)
    assert morris["mu_star"].is_monotonic_decreasing
    summary = pd.read_csv(tmp_path / "summary.csv").iloc[0]
    shares = summary[["share_helps", "share_hurts", "share_none"]].sum()
    assert shares == pytest.approx(1.0)

    # every stage on its own seeds; calibration never on evaluation seeds
    runs = pd.concat(pd.read_parquet(f) for f in (tmp_path / "runs").glob("*.parquet"))
    runs = runs.drop_duplicates("run_id")
    specs = [json.loads(s) for s in runs["spec_json"]]
    for row, spec in zip(runs.itertuples(), specs, strict=True):
        if row.stage == "calibration":
            assert row.condition == "manual" and row.seed < MIN_EVALUATION_SEED
            assert spec["operator"]["population_seed"] in CALIBRATION_POPULATION_SEEDS
        else:
            assert row.stage == "evaluation" and row.seed >= MIN_EVALUATION_SEED
            assert spec["operator"]["population_seed"] >= MIN_EVALUATION_SEED

    # the recalibration: what the table says is what the stored calibration runs give
    cal = runs[runs["stage"] == "calibration"]
    cal_specs = [json.loads(s) for s in cal["spec_json"]]
    per_run = sens.run_cycle_time(pd.concat(pd.read_parquet(f) for f in
                                            (tmp_path / "runs").glob("*.parquet")))
    landed = 0
    for _, v in table.iterrows():
        over = json.loads(v["overrides"])
        ids = [rid for rid, s in zip(cal["run_id"], cal_specs, strict=True)
               if dict(s["operator"]["overrides"]) == {**over, "pace_scale": v["pace_scale"]}]
        assert len(ids) == len(sens.calibration_people(size))
        t = float(np.mean([per_run[i] for i in ids]))
        assert t == pytest.approx(v["calibration_cycle_s"])
        within = abs(t / sens.TARGET_CYCLE_S - 1) <= size.tolerance
        assert bool(v["within_tolerance"]) == within
        landed += within
    assert f"{landed} of {len(table)} populations landed within it" in report

    mtimes = sorted(f.stat().st_mtime for f in (tmp_path / "runs").glob("*.parquet"))
    assert main(args) == 0  # resumes: the same secant steps ask for the same runs
    assert sorted(f.stat().st_mtime for f in (tmp_path / "runs").glob("*.parquet")) == mtimes
    assert "## Provenance" in capsys.readouterr().out


def test_noise_floor_matches_a_pure_noise_screening():
    # Morris on outputs that are noise only: mu* comes out at noise_mu_star(se)
    from SALib.analyze import morris as morris_analyze
    from SALib.sample import morris as morris_sample

    problem = {"num_vars": 3, "names": ["a", "b", "c"], "bounds": [[0.0, 1.0]] * 3}
    x = morris_sample.sample(problem, N=400, num_levels=4, seed=1)
    se = 7.0
    y = np.random.default_rng(2).normal(0.0, se, size=len(x))
    mu_star = np.asarray(morris_analyze.analyze(problem, x, y, num_levels=4,
                                                seed=3)["mu_star"], dtype=float)
    assert mu_star.mean() == pytest.approx(sens.noise_mu_star(se, 4), rel=0.08)
    # on average over samples, the bootstrap SE of a median is the median's sampling sd
    rng = np.random.default_rng(4)
    samples = rng.normal(0.0, 10.0, size=(4000, 30))
    true_sd = float(np.median(samples, axis=1).std())
    mean_se = np.mean([sens.bootstrap_se(list(s), n_boot=400) for s in samples[:60]])
    assert mean_se == pytest.approx(true_sd, rel=0.2)
    assert math.isnan(sens.bootstrap_se([1.0]))


def test_pause_share_and_compliance_are_factors():
    """Issue 29, deliverable 6: the new pause part and the response to the machine are
    factors of the design, over their declared bounds; nominal values change nothing."""
    from bsc_gym.human_models import trench_operator as tw

    by = {f.name: f for f in sens.FACTORS}
    assert (by["hesitation_p"].low, by["hesitation_p"].high) == tw.HESITATION_P_BOUNDS
    assert (by["compliance"].low, by["compliance"].high) == (0.0, 1.0)
    assert sens.variant_overrides({"hesitation_p": tw.HESITATION_P,
                                   "compliance": tw.WORKSPACE_NOVICE.compliance}) == {}
    over = sens.variant_overrides({"hesitation_p": 0.25, "compliance": 0.0})
    assert over["hesitation_p"] == 0.25 and over["compliance"] == 0.0
    people = tw.workspace_novices(2, 7, **over)
    assert all(p.start_traits.hesitation_p == 0.25 and p.start_traits.compliance == 0.0
               for p in people)


def test_paired_noise_floor_matches_a_screening_on_common_novices():
    """Issue 29, deliverable 6: variants that run the same novices share their sampling
    error; the paired floor is what Morris gives on noise-only outputs, below the
    independent floor, and equal to it when the novices' ratios are not shared."""
    from SALib.analyze import morris as morris_analyze
    from SALib.sample import morris as morris_sample

    problem = {"num_vars": 3, "names": ["a", "b", "c"], "bounds": [[0.0, 1.0]] * 3}
    x = morris_sample.sample(problem, N=200, num_levels=4, seed=1)
    rng = np.random.default_rng(5)
    novices = 30
    for shared_sd, own_sd in ((0.5, 0.2), (0.0, 0.3)):
        person = rng.normal(0.3, shared_sd, novices)  # a novice's own ratio, every variant
        logs = person + rng.normal(0.0, own_sd, size=(len(x), novices))
        y = np.array([sens.geometric_change_pct(r) for r in logs])
        table = pd.DataFrame({"variant": [f"m{i:03d}" for i in range(len(x))],
                              "kind": "morris"})
        changes = pd.DataFrame([{"variant": f"m{i:03d}", "novice": j, "log_ratio": v}
                                for i, r in enumerate(logs) for j, v in enumerate(r)])
        steps = sens.morris_steps(table, changes, 3)
        assert len(steps) == 200 * 3
        paired = sens.paired_noise_mu_star(steps, 4, n_boot=100)
        mu_star = np.asarray(morris_analyze.analyze(problem, x, y, num_levels=4,
                                                    seed=3)["mu_star"], dtype=float)
        assert mu_star.mean() == pytest.approx(paired, rel=0.15)
        se = np.median([sens.bootstrap_se(list(r), 200, sens.geometric_change_pct)
                        for r in logs[:40]])
        independent = sens.noise_mu_star(float(se), 4)
        if shared_sd:
            assert paired < 0.6 * independent
        else:
            assert paired == pytest.approx(independent, rel=0.15)


def test_geometric_change_is_the_paired_ratio():
    assert sens.geometric_change_pct([math.log(2.0), math.log(0.5)]) == pytest.approx(0.0)
    assert sens.geometric_change_pct([math.log(1.5)] * 3 + [math.nan]) == pytest.approx(50.0)
    assert math.isnan(sens.geometric_change_pct([math.nan]))
