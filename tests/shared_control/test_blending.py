import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bsc_gym.shared_control.blending import (
    authority,
    bsc_ca,
    dynamic_sigmoid,
    effective_magnitude,
    oem_gain,
)

vec = st.lists(st.floats(-1, 1), min_size=3, max_size=3)


def test_dsc_matches_the_literal_sigmoid_form():
    e = np.linspace(-2, 2, 41)
    for kappa, xi in [(1.0, 0.5), (0.7, 8.0), (2.0, 30.0)]:
        naive = 2 * kappa / (1 + np.exp(-xi * e)) - kappa
        np.testing.assert_allclose(dynamic_sigmoid(e, kappa, xi), naive, atol=1e-12)


def test_dsc_limits_and_slope():
    assert dynamic_sigmoid([1e6], 0.8, 3.0)[0] == pytest.approx(0.8)
    assert dynamic_sigmoid([-1e6], 0.8, 3.0)[0] == pytest.approx(-0.8)
    h = 1e-6
    slope = (dynamic_sigmoid([h], 0.8, 3.0)[0] - dynamic_sigmoid([-h], 0.8, 3.0)[0]) / (2 * h)
    assert slope == pytest.approx(0.8 * 3.0 / 2)  # kappa * xi / 2 at e = 0
    np.testing.assert_array_equal(dynamic_sigmoid([0.3, -0.2], 1.0, 0.0), [0.0, 0.0])
    with np.errstate(over="raise"):  # the literal form overflows exp() here; tanh does not
        np.testing.assert_allclose(dynamic_sigmoid([-1e3, 1e3], 1.0, 1e3), [-1.0, 1.0])


def test_effective_magnitude_hand_worked():
    assert effective_magnitude([1.0, 0.0], [2.0, 0.0]) == pytest.approx(1.0)
    assert effective_magnitude([1.0, 1.0], [0.0, 3.0]) == pytest.approx(1.0)
    assert effective_magnitude([1.0, 0.0], [-1.0, 1.0]) == pytest.approx(-1 / math.sqrt(2))
    assert effective_magnitude([1.0, 0.0], [0.0, 0.0]) == 0.0
    assert oem_gain(-0.5, 10.0) == 0.0  # pushing away: no gain (4.6)
    assert oem_gain(0.5, 10.0) == pytest.approx(5.0)


def test_bsc_ca_hand_worked_and_conflict_yields_full_authority():
    uh, ue = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    np.testing.assert_allclose(bsc_ca(uh, ue, 0.25, [0.3, 2.0], 1.0), [0.75, 0.25])
    # every angle above theta_d: the human keeps full authority, whatever p*
    np.testing.assert_array_equal(bsc_ca(uh, ue, 0.99, [1.2, 2.0], 1.0), uh)
    assert authority(0.99, np.array([1.2, 2.0]), 1.0) == 0.0
    # theta exactly at the threshold is not above it
    assert authority(0.4, np.array([1.0, 2.0]), 1.0) == 0.4


@given(uh=vec, ue=vec, p=st.floats(0, 1), theta=st.lists(st.floats(0, math.pi), min_size=1,
                                                          max_size=6),
       theta_d=st.floats(0, math.pi))
def test_blend_stays_in_action_bounds(uh, ue, p, theta, theta_d):
    out = bsc_ca(uh, ue, p, theta, theta_d)
    assert np.all(out >= -1 - 1e-12) and np.all(out <= 1 + 1e-12)


def test_blending_validates():
    with pytest.raises(ValueError, match=r"p_star: expected a value in \[0, 1\], got 1.5"):
        bsc_ca([0.0], [0.0], 1.5, [0.0], 1.0)
    with pytest.raises(ValueError, match="theta_d"):
        bsc_ca([0.0], [0.0], 0.5, [0.0], 4.0)
    with pytest.raises(ValueError, match=r"u_e: expected shape \(2,\)"):
        bsc_ca([0.0, 0.0], [0.0], 0.5, [0.0], 1.0)
    with pytest.raises(ValueError, match="kappa"):
        dynamic_sigmoid([0.0], 0.0, 1.0)
    with pytest.raises(ValueError, match="nu"):
        oem_gain(0.5, -1.0)
