import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bsc_gym.shared_control.adjustment import AEHR, SWAI, hstf, normalized_distance


def test_hstf_hand_worked():
    d, mu, kappa, xi = 0.4, 0.3, 5.0, 0.5
    s = xi * d
    want = s + (1 + np.tanh(kappa * (s - mu))) / 2 * (mu - s)
    assert hstf(d, mu=mu, kappa=kappa, xi=xi) == pytest.approx(want)


def test_hstf_limits():
    d = np.array([1e-3, 5e-3, 1e-2])
    # small d: about xi * d (the tanh factor vanishes for a sharp transition)
    np.testing.assert_allclose(hstf(d, mu=0.5, kappa=200.0, xi=0.5), 0.5 * d, rtol=1e-6)
    # large d: saturates at mu
    assert hstf(1.0, mu=0.2, kappa=50.0, xi=0.9) == pytest.approx(0.2, abs=1e-6)


@given(d=st.floats(0, 1), mu=st.floats(0, 1), kappa=st.floats(0.1, 100),
       xi=st.floats(0.01, 0.99))
def test_hstf_lies_between_its_two_branches(d, mu, kappa, xi):
    out = float(hstf(d, mu=mu, kappa=kappa, xi=xi))
    lo, hi = min(xi * d, mu), max(xi * d, mu)
    assert lo - 1e-12 <= out <= hi + 1e-12


def test_normalized_distance_is_over_the_range():
    np.testing.assert_allclose(normalized_distance([-1.0, 0.0], [1.0, 0.5]), [1.0, 0.25])


def test_aehr_box_and_min_edge():
    box = AEHR.around([-0.6, 0.0], [0.2, 0.0], mu=0.5, kappa=100.0, xi=0.5, min_edge=0.1)
    # d = [0.4, 0]: edge 0 = hstf(0.4) * 2 ~= 0.4; edge 1 is floored at 0.1
    np.testing.assert_allclose(box.edges, [0.4, 0.1], atol=1e-6)
    assert box.contains([0.39, 0.04]) and not box.contains([0.41, 0.0])
    assert not box.contains([0.2, 0.06])
    assert box.contains([0.0, 0.05])  # boundary included


def test_swai_integral_and_adjustment():
    swai = SWAI(2, beta=0.5)
    for _ in range(10):
        swai.accumulate([1.0, -0.5], 0.1)
    swai.accumulate([1.0, 1.0], 0.1, active=False)  # outside the AEHR: ignored
    np.testing.assert_allclose(swai.rho, [0.5, -0.25])
    assert swai.time_s == pytest.approx(1.0)
    np.testing.assert_allclose(swai.apply([0.7, 0.0]), [1.0, -0.25])  # clipped to [-1, 1]
    swai.reset()
    np.testing.assert_array_equal(swai.rho, [0.0, 0.0])


def test_adjustment_validates():
    with pytest.raises(ValueError, match=r"xi: expected a value in \(0, 1\), got 1"):
        hstf(0.1, mu=0.2, kappa=1.0, xi=1.0)
    with pytest.raises(ValueError, match="mu"):
        hstf(0.1, mu=1.2, kappa=1.0, xi=0.5)
    with pytest.raises(ValueError, match="d: expected non-negative"):
        hstf(-0.1, mu=0.2, kappa=1.0, xi=0.5)
    with pytest.raises(ValueError, match="beta"):
        SWAI(2, beta=0.0)
    with pytest.raises(ValueError, match="dt"):
        SWAI(2, beta=1.0).accumulate([0.0, 0.0], 0.0)
