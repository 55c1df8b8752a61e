"""Demonstration -> learned model -> assisted novice, on the kinematic toy."""

import numpy as np

from bsc_gym.shared_control import BSCConfig, BSCController, Demonstration, learn_subgoals
from bsc_gym.toy import ToyOperator, ToyOperatorConfig, run_toy

WAYPOINTS = np.random.default_rng(7).uniform(-0.8, 0.8, (6, 4))
ROUTE = list(range(6)) * 3 + [0]


def record(config, seed=0):
    run = run_toy(ToyOperator(WAYPOINTS, ROUTE, config, seed=seed), WAYPOINTS[0])
    return Demonstration(t=run.t[:-1], q=run.x[:-1], u=run.u_h)


def test_learn_from_a_skilled_demonstration_then_assist_a_novice(tmp_path):
    skilled = ToyOperatorConfig(precision=0.02, dwell_s=0.5, noise=0.05)
    demo = record(skilled)
    path = tmp_path / "demo.parquet"
    demo.to_parquet(path)
    model = learn_subgoals(Demonstration.from_parquet(path), window=10, gamma=0.3, min_size=5)
    assert model.n_subgoals == len(WAYPOINTS)
    assert np.max(np.linalg.norm(model.means - WAYPOINTS, axis=1)) < 0.08

    novice = ToyOperatorConfig(precision=0.08, axes_at_once=1, bang_bang=True, noise=0.1)
    manual = run_toy(ToyOperator(WAYPOINTS, ROUTE, novice, seed=1), WAYPOINTS[0],
                     max_steps=20_000)
    assisted = run_toy(ToyOperator(WAYPOINTS, ROUTE, novice, seed=1), WAYPOINTS[0],
                       controller=BSCController(model, BSCConfig(mode="bsc")),
                       max_steps=20_000)
    assert manual.completed and assisted.completed
    assert len(assisted.u_h) < 0.8 * len(manual.u_h)
