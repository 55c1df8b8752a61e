import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from bsc_gym.shared_control.learning import mcv, mcv_naive, mcv_segment


def test_mcv_hand_worked_two_dof():
    # Windows of 2 samples: variance of {a, b} is (a-b)^2/4 per DOF.
    o = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    np.testing.assert_allclose(mcv(o, 2), [0.25, 1.0])


def test_mcv_stride_hand_worked():
    # window 2, stride 2: pairs (0, 2), (1, 3) -> variances (x0-x2)^2/4, (x1-x3)^2/4
    o = np.array([[0.0], [5.0], [2.0], [1.0]])
    np.testing.assert_allclose(mcv(o, 2, stride=2), [1.0, 4.0])


@given(
    data=arrays(np.float64, st.tuples(st.integers(16, 60), st.integers(1, 4)),
                elements=st.floats(-1, 1)),
    window=st.integers(2, 6),
    stride=st.integers(1, 3),
    offset=st.floats(-50, 50),
)
def test_mcv_fast_equals_naive(data, window, stride, offset):
    # An offset far from zero checks the running sums do not lose precision.
    o = data + offset
    np.testing.assert_allclose(mcv(o, window, stride), mcv_naive(o, window, stride),
                               atol=1e-9, rtol=1e-7)


def test_mcv_fast_equals_naive_long_random():
    rng = np.random.default_rng(3)
    o = rng.uniform(-1, 1, (5000, 4))
    np.testing.assert_allclose(mcv(o, 50), mcv_naive(o, 50), atol=1e-10)


def test_mcv_output_length():
    assert mcv(np.zeros((20, 2)), 5).shape == (16,)
    assert mcv(np.zeros((20, 2)), 5, stride=3).shape == (20 - 12,)


def test_window_longer_than_data_is_refused():
    with pytest.raises(ValueError, match="window: a window of 6 samples at stride 2 spans 11"):
        mcv(np.zeros((10, 2)), 6, stride=2)
    with pytest.raises(ValueError, match="window: expected an integer in"):
        mcv(np.zeros((10, 2)), 1)


def test_segment_threshold_and_anchor():
    # A single switch at sample 10: windows straddling it have the largest variance.
    o = np.zeros((20, 1))
    o[10:] = 1.0
    x = np.arange(20.0)[:, None]
    m = mcv(o, 4)
    _, start = mcv_segment(o, x, 4, 0.5, anchor="start")
    assert start.tolist() == np.flatnonzero(m > 0.5 * m.max()).tolist()
    _, centre = mcv_segment(o, x, 4, 0.5)
    np.testing.assert_array_equal(centre, start + 1)  # (window - 1) // 2
    # centred points straddle the switch; start-anchored ones precede it
    assert centre.min() < 10 <= centre.max()
    assert start.max() < 10


def test_segment_validates_gamma_and_shapes():
    o = np.zeros((10, 2))
    with pytest.raises(ValueError, match=r"gamma: expected a value in \[0, 1\], got 1.5"):
        mcv_segment(o, o, 3, 1.5)
    with pytest.raises(ValueError, match="positions: expected shape"):
        mcv_segment(o, np.zeros((9, 2)), 3, 0.5)
    with pytest.raises(ValueError, match="anchor"):
        mcv_segment(o, o, 3, 0.5, anchor="end")
