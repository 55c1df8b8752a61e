import numpy as np
import pytest

from bsc_gym.shared_control.learning import kmeans_1d, opbs_segment, operator_primitives
from bsc_gym.shared_control.learning.opbs import BACKWARD, FORWARD, NEUTRAL


def test_kmeans_1d_hand_worked():
    # Two obvious groups and one isolated value; one Lloyd step settles the means.
    x = np.array([0.9, 1.0, 1.1, -0.1, 0.0, 0.1, -2.0])
    means, labels = kmeans_1d(x, [1.1, -0.45, -2.0])
    np.testing.assert_allclose(means, [1.0, 0.0, -2.0])
    assert labels.tolist() == [0, 0, 0, 1, 1, 1, 2]


def test_kmeans_empty_cluster_keeps_its_mean():
    means, labels = kmeans_1d([0.0, 0.1], [0.05, 5.0])
    assert means[1] == 5.0 and labels.tolist() == [0, 0]


def test_primitives_use_midpoint_initialisation():
    # Inputs in [0.2, 1]: the midpoint (max+min)/2 = 0.6, not (max-min)/2 = 0.4, so the
    # sample 0.55 starts nearest the middle cluster; with (max-min)/2 it would not.
    u = np.array([[1.0], [1.0], [0.55], [0.6], [0.2], [0.2]])
    labels = operator_primitives(u)[:, 0]
    assert labels.tolist() == [FORWARD, FORWARD, NEUTRAL, NEUTRAL, BACKWARD, BACKWARD]


def test_opbs_takes_positions_at_both_sides_of_each_change():
    u = np.zeros((8, 2))
    u[2:5, 0] = 1.0  # DOF 0 forward at samples 2..4
    u[6:, 1] = -1.0  # DOF 1 backward from sample 6
    x = np.arange(16.0).reshape(8, 2)
    points, index = opbs_segment(u, x)
    # changes between (1,2), (4,5), (5,6)
    assert index.tolist() == [1, 2, 4, 5, 6]
    np.testing.assert_array_equal(points, x[index])


def test_opbs_constant_input_gives_no_points():
    points, index = opbs_segment(np.ones((10, 3)), np.zeros((10, 3)))
    assert points.shape == (0, 3) and index.size == 0


def test_opbs_validates():
    with pytest.raises(ValueError, match="positions: expected shape"):
        opbs_segment(np.zeros((5, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="inputs: expected at least 2 samples"):
        opbs_segment(np.zeros((1, 2)), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="inputs: expected finite"):
        opbs_segment(np.full((3, 1), np.nan), np.zeros((3, 1)))
