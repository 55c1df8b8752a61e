"""The controller's per-step shortcuts change no result (issue #18, aim 2).

``visit_lower_bounds`` skips the visit quadratic forms where a bound proves that no
candidate's region contains ``x``; the AEHR of a pair of subgoals is kept until either
moves. Each is checked against the controller without the shortcut (the forms on every
step; the box rebuilt on every step) over runs that visit, enter AEHRs and adjust.
"""

import numpy as np
import pytest

from bsc_gym.shared_control import BSCConfig, BSCController, SubgoalModel
from bsc_gym.shared_control.controller import visit_lower_bounds


def _model(rng, n=6, m=4):
    """Subgoals with anisotropic, partly near-degenerate cluster covariances."""
    means = rng.uniform(-0.7, 0.7, (n, m))
    covs = []
    for j in range(n):
        basis, _ = np.linalg.qr(rng.normal(size=(m, m)))
        spread = rng.uniform(0.02, 0.15, m) ** 2
        spread[j % m] *= 1e-6  # one thin axis
        covs.append(basis @ np.diag(spread) @ basis.T)
    covs = np.array([0.5 * (c + c.T) for c in covs])
    return SubgoalModel(means=means, covariances=covs, counts=np.full(n, 10))


def test_the_bound_holds_for_the_computed_forms():
    rng = np.random.default_rng(0)
    ctrl = BSCController(_model(rng))
    shapes = ctrl._visit_shape
    lower = visit_lower_bounds(shapes)
    assert np.all(lower > 0)
    d = rng.normal(size=(20000, shapes.shape[1])) * rng.uniform(1e-3, 2.0, (20000, 1))
    for j in range(shapes.shape[0]):
        form = np.einsum("ni,ij,nj->n", d, shapes[j], d)
        assert np.all(form >= lower[j] * np.einsum("ni,ni->n", d, d))


def _drive(ctrl, rng, steps=1500):
    """A pilot seeking each subgoal in turn (noise, pauses); every output recorded."""
    x = np.zeros(ctrl.dim)
    ctrl.reset(x)
    out = []
    means = ctrl.model.means
    for t in range(steps):
        goal = means[(t // 50) % len(means)]
        u = np.clip(4.0 * (goal - x) + rng.normal(0, 0.3, ctrl.dim), -1, 1)
        if t % 37 < 3:
            u = np.zeros(ctrl.dim)
        u_b, diag = ctrl.step_validated(x.copy(), u, 0.05)
        out.append((u_b, diag))
        x = np.clip(x + 0.05 * u_b, -1, 1)
    return out


def _assert_same(runs_a, runs_b):
    for (ua, da), (ub, db) in zip(runs_a, runs_b, strict=True):
        np.testing.assert_array_equal(ua, ub)
        assert da.keys() == db.keys()
        for key in da:
            if isinstance(da[key], np.ndarray):
                np.testing.assert_array_equal(da[key], db[key])
            else:
                assert da[key] == db[key], key


@pytest.mark.parametrize("mode", ["manual", "bsc", "bsc_sa"])
@pytest.mark.parametrize("shape", ["anisotropic", "round"])
def test_skipping_the_visit_forms_changes_nothing(mode, shape):
    # round regions: the bound is tight there (a visit's first step is near it)
    model = _model(np.random.default_rng(1)) if shape == "anisotropic" else \
        SubgoalModel.from_means(np.random.default_rng(1).uniform(-0.7, 0.7, (6, 4)), 0.1)
    fast, exact = (BSCController(model, BSCConfig(mode=mode)) for _ in range(2))
    exact._visit_lower = None  # the forms on every step
    evaluated = []
    forms = fast._visit_scores
    fast._visit_scores = lambda a_cl: evaluated.append(1) or forms(a_cl)
    a, b = _drive(fast, np.random.default_rng(2)), _drive(exact, np.random.default_rng(2))
    _assert_same(a, b)
    visits = sum(d["visited"] is not None for _, d in a)
    assert visits >= 10, visits  # the run visits ...
    assert len(evaluated) < len(a) // 2  # ... and the bound skips most steps' forms


def test_keeping_the_aehr_until_a_subgoal_moves_changes_nothing():
    model = _model(np.random.default_rng(3))
    config = BSCConfig(mode="bsc_sa", swai_beta=0.4)
    kept, rebuilt = (BSCController(model, config) for _ in range(2))
    build = rebuilt._aehr_of

    def fresh(last, k):
        rebuilt._aehr_cache.clear()
        return build(last, k)

    rebuilt._aehr_of = fresh
    a, b = _drive(kept, np.random.default_rng(4)), _drive(rebuilt, np.random.default_rng(4))
    _assert_same(a, b)
    assert sum(d["in_aehr"] for _, d in a) >= 20  # AEHRs entered ...
    assert kept._n_adjustments >= 3, kept._n_adjustments  # ... and subgoals moved
