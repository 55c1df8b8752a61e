import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bsc_gym.shared_control.intent import (
    SubgoalPredictor,
    TransitionLearner,
    dade_angles,
    dade_weights,
    estm,
    transition_gain,
    uniform_transitions,
    update_row,
)

# ---------------------------------------------------------------- ESTM (3.2)


def test_estm_structure_hand_worked():
    t = estm(4, 0.7)
    off = 0.1  # (1 - 0.7) / 3
    want = np.array([
        [off, 0.7, off, off],
        [off, off, 0.7, off],
        [off, off, off, 0.7],
        [0.7, off, off, off],
    ])
    np.testing.assert_allclose(t, want)
    np.testing.assert_allclose(t.sum(axis=1), 1.0)


def test_estm_validates():
    with pytest.raises(ValueError, match=r"q: expected a value in \[0, 1\], got 1.2"):
        estm(3, 1.2)
    with pytest.raises(ValueError, match="n: expected an integer in"):
        estm(1, 0.5)
    np.testing.assert_allclose(uniform_transitions(3), np.full((3, 3), 1 / 3))


# ---------------------------------------------------------------- DADE (3.5-3.6)


def test_dade_hand_worked_and_degenerate_cases():
    subgoals = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, 0.0]])
    theta = dade_angles([1.0, 0.0], [0.0, 0.0], subgoals)
    # subgoal 3 is where the robot is: |a_CL| = 0 -> pi
    np.testing.assert_allclose(theta, [0.0, math.pi / 2, math.pi, math.pi])
    # no input at all: pi everywhere (no evidence of seeking any subgoal)
    np.testing.assert_allclose(dade_angles([0.0, 0.0], [0.0, 0.0], subgoals), math.pi)
    np.testing.assert_allclose(dade_weights(theta), np.exp(-theta))


def test_dade_clips_rounding_before_arccos():
    # parallel vectors whose cosine rounds above 1 must give exactly 0, not NaN
    theta = dade_angles([0.1, 0.3], [0.0, 0.0], [[0.1 * 3, 0.3 * 3]])
    assert theta[0] == pytest.approx(0.0, abs=1e-7) and np.isfinite(theta[0])


def test_dade_validates_shapes():
    with pytest.raises(ValueError, match=r"action: expected shape \(2,\)"):
        dade_angles([1.0, 0.0, 0.0], [0.0, 0.0], np.zeros((3, 2)))
    with pytest.raises(ValueError, match="x: expected finite values"):
        dade_angles([1.0, 0.0], [np.nan, 0.0], np.zeros((3, 2)))


# ---------------------------------------------------------------- prediction (3.7-3.9)


def test_prediction_hand_worked():
    subgoals = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    t = estm(3, 0.6)  # from 0: [0.2, 0.6, 0.2]
    pred = SubgoalPredictor(subgoals, t).predict([0.0, 0.0], [1.0, 1.0], last=0)
    theta = np.array([math.pi / 4, math.pi / 4, 3 * math.pi / 4])
    w = np.array([0.2, 0.6, 0.2]) * np.exp(-theta)
    np.testing.assert_allclose(pred.theta, theta)
    np.testing.assert_allclose(pred.probabilities, w / w.sum())
    assert pred.target == 1 and pred.p_star == pytest.approx(w[1] / w.sum())


def test_zero_input_keeps_the_previous_prediction():
    subgoals = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    p = SubgoalPredictor(subgoals, estm(3, 0.5))
    first = p.predict([0.0, 0.0], [0.0, 0.0], last=0)  # nothing yet: the prior alone
    np.testing.assert_allclose(first.probabilities, estm(3, 0.5)[0])
    np.testing.assert_allclose(first.theta, math.pi)
    moving = p.predict([0.0, 0.0], [-1.0, 0.1], last=0)
    assert moving.target == 2
    held = p.predict([0.3, 0.3], [0.0, 0.0], last=0)
    assert held is moving
    p.reset()  # forgets it: a zero input gives the prior again
    after = p.predict([0.3, 0.3], [0.0, 0.0], last=0)
    np.testing.assert_allclose(after.theta, math.pi)
    np.testing.assert_allclose(after.probabilities, estm(3, 0.5)[0])


def test_uniform_prior_when_nothing_visited():
    subgoals = np.array([[1.0, 0.0], [0.0, 1.0]])
    pred = SubgoalPredictor(subgoals, np.array([[0.0, 1.0], [1.0, 0.0]])).predict(
        [0.0, 0.0], [1.0, 0.0], last=None)
    assert pred.target == 0  # the ESTM would have forced 1 from last=0


@given(
    x=st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    a=st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    seed=st.integers(0, 2**16),
    last=st.integers(0, 5),
)
def test_probabilities_sum_to_one(x, a, seed, last):
    rng = np.random.default_rng(seed)
    subgoals = rng.uniform(-1, 1, (6, 3))
    t = rng.dirichlet(np.ones(6), size=6)
    pred = SubgoalPredictor(subgoals, t).predict(x, a, last)
    assert pred.probabilities.sum() == pytest.approx(1.0)
    assert np.all(pred.probabilities >= 0) and np.all(pred.probabilities <= 1)
    assert pred.p_star == pred.probabilities.max()
    assert np.all((pred.theta >= 0) & (pred.theta <= math.pi))


def test_predictor_validates():
    with pytest.raises(ValueError, match="transition_matrix: expected shape"):
        SubgoalPredictor(np.zeros((3, 2)), estm(4, 0.5))
    p = SubgoalPredictor(np.zeros((3, 2)), estm(3, 0.5))
    with pytest.raises(ValueError, match=r"last: expected an integer in \[0, 2\], got 3"):
        p.predict([0.0, 0.0], [1.0, 0.0], last=3)


# ---------------------------------------------------------------- learning (3.13-3.15)


def test_single_update_hand_worked():
    # n = 3, uniform row, Q = 0.5, theta_first = [pi, 0, pi/2], transition 0 -> 1
    learner = TransitionLearner(3, 0.5)
    theta = np.array([math.pi, 0.0, math.pi / 2])
    w = np.exp(-theta) / 3
    beta = w[1] / w.sum()
    t = learner.update(0, 1, theta)
    delta = beta * (0.5 - 1 / 3)
    np.testing.assert_allclose(t[0], [1 / 3 - delta / 2, 1 / 3 + delta, 1 / 3 - delta / 2])
    np.testing.assert_allclose(t[1:], 1 / 3)  # other rows untouched
    assert transition_gain(theta, np.full(3, 1 / 3), 1) == pytest.approx(beta)


def test_update_matches_literal_equation_3_15_on_non_uniform_row():
    row = np.array([0.1, 0.2, 0.3, 0.4])
    j, beta, q = 2, 0.6, 0.7
    new = update_row(row, j, beta, q)
    rest = row.sum() - row[j]
    for k in range(4):
        want = row[j] + beta * (q - row[j]) if k == j else (
            row[k] - row[k] / rest * beta * (q - row[j]))
        assert new[k] == pytest.approx(want)


def test_update_from_a_certain_row_still_sums_to_one():
    row = np.array([0.0, 1.0, 0.0])  # T_ij = 1 > Q: the decrease is shared equally
    new = update_row(row, 1, 0.5, 0.6)
    np.testing.assert_allclose(new, [0.1, 0.8, 0.1])


@given(
    updates=st.lists(
        st.tuples(st.integers(0, 4), st.integers(0, 4),
                  st.lists(st.floats(0, math.pi), min_size=5, max_size=5)),
        min_size=1, max_size=60),
    q=st.floats(0.21, 0.99),
)
def test_rows_stay_stochastic_under_any_update_sequence(updates, q):
    learner = TransitionLearner(5, q, initial=estm(5, 0.9))
    for i, j, theta in updates:
        t = learner.update(i, j, theta)
        assert np.allclose(t.sum(axis=1), 1.0, atol=1e-12)
        assert np.all(t >= -1e-15) and np.all(t <= 1 + 1e-15)


@given(
    q=st.floats(0.2, 0.95),
    i=st.integers(0, 5),
    j=st.integers(0, 5),
    seed=st.integers(0, 1000),
)
def test_theorem_1_repeated_transition_converges_to_q(q, i, j, seed):
    rng = np.random.default_rng(seed)
    learner = TransitionLearner(6, q)
    for _ in range(400):
        theta = rng.uniform(0, math.pi, 6)
        learner.update(i, j, theta)
    assert learner.matrix[i, j] == pytest.approx(q, abs=1e-6)
    assert learner.matrix[i].sum() - learner.matrix[i, j] == pytest.approx(1 - q, abs=1e-6)


def test_subgoal_visit_memory():
    # i -> k a few times before i -> j dominates: k keeps a larger share than the others.
    learner = TransitionLearner(4, 0.6)
    toward = {1: np.array([math.pi, 0.2, 2.0, 2.0]), 2: np.array([math.pi, 2.0, 0.2, 2.0])}
    for target in [1, 2, 1, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]:
        learner.update(0, target, toward[target])
    row = learner.matrix[0]
    assert row[1] > 0.55 and row[2] > row[3] and row[2] > row[0]


def test_learner_validates():
    with pytest.raises(ValueError, match=r"Q: expected a value in \(0.25, 1\), got 0.2"):
        TransitionLearner(4, 0.2)
    with pytest.raises(ValueError, match="Q: expected a value in"):
        TransitionLearner(4, 1.0)
    with pytest.raises(ValueError, match="initial: expected rows that sum to 1"):
        TransitionLearner(2, 0.6, initial=[[0.5, 0.4], [0.5, 0.5]])
    learner = TransitionLearner(3, 0.5)
    with pytest.raises(ValueError, match=r"theta_first: expected shape \(3,\)"):
        learner.update(0, 1, [0.0, 0.0])
    with pytest.raises(ValueError, match="theta_first: expected angles in"):
        learner.update(0, 1, [0.0, 4.0, 0.0])
    with pytest.raises(ValueError, match=r"j: expected an integer in \[0, 2\]"):
        learner.update(0, 3, [0.0, 0.0, 0.0])


def test_history_replays_every_matrix():
    learner = TransitionLearner(3, 0.6)
    snapshots = [learner.update(i, j, [0.5, 0.2, 1.0]) for i, j in [(0, 1), (1, 2), (0, 1)]]
    assert learner.n_updates == 3
    assert [(u.i, u.j) for u in learner.history] == [(0, 1), (1, 2), (0, 1)]
    for got, want in zip(learner.replay(), snapshots, strict=True):
        np.testing.assert_array_equal(got, want)
    assert 0 < learner.history[0].beta <= 1
