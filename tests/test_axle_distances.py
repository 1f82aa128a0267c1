"""The distinct distances between a train's axles (python/railvib/axle_distances.py)."""

import numpy as np

import railvib as rv
from railvib.axle_distances import DISTANCE_RESOLUTION, distinct_axle_distances


def test_rounding_does_not_split_a_distance():
    # ten Mk 3 coaches: every pair (l, m) lies in the group of its own difference, the groups
    # are DISTANCE_RESOLUTION apart and more, and each is represented by one of its pairs; the
    # count is that of the differences rounded to a micrometre (the positions are given to a
    # millimetre), where np.unique of the raw differences sees every rounding as a new distance
    a = rv.Train([rv.presets.vehicle("mk3")] * 10).axle_positions
    distances, index, pairs = distinct_axle_distances(a)
    difference = a[:, None] - a[None, :]
    assert distances.size == np.unique(np.round(difference, 6)).size < np.unique(difference).size
    np.testing.assert_allclose(distances[index], difference, rtol=0, atol=DISTANCE_RESOLUTION)
    assert np.all(np.diff(distances) > DISTANCE_RESOLUTION)
    assert np.array_equal(distances, difference[pairs[:, 0], pairs[:, 1]])
    assert np.array_equal(index[pairs[:, 0], pairs[:, 1]], np.arange(distances.size))


def test_one_axle_and_distinct_positions():
    distances, index, pairs = distinct_axle_distances([0.0])
    assert distances.tolist() == [0.0] and index.tolist() == [[0]] and pairs.tolist() == [[0, 0]]
    # three axles, no repeated distance: the nine differences are seven values (0 three times)
    distances, index, _ = distinct_axle_distances([0.0, -1.0, -3.0])
    assert distances.tolist() == [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]
    assert index.tolist() == [[3, 4, 6], [2, 3, 5], [0, 1, 3]]
