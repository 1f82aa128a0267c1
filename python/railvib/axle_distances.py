"""The distinct distances between a train's axles.

The rail receptances of the wheel-rail coupling (Sigma_R(Omega)_lk = w_R(a_l - a_k)) and the
array factor of the spectra (a sum over the pairs of axles at each distance) both need the
distances a_l - a_m once each. Positions built as sums of vehicle lengths and wheelset
spacings carry rounding: for ten Mk 3 coaches ``np.unique`` of the differences finds 321
"distinct" distances where there are 171, the rest pairs that differ by ~1e-14 m; every rail
receptance and every array-factor lag was computed twice. Differences closer than
DISTANCE_RESOLUTION are one distance here, represented by one of its pairs.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

#: Axle distances closer than this [m] are one distance. Rounding separates equal distances by
#: ~1e-13 m for a 700 m train; no axle is placed to better than a millimetre; a wave of 100
#: rad/m changes its phase by 1e-7 rad over 1e-9 m.
DISTANCE_RESOLUTION = 1e-9


def distinct_axle_distances(positions: ArrayLike) -> tuple:
    """(distances (n_d,), index (M, M), pairs (n_d, 2)) for axle positions a (M,) [m]:
    the distinct a_l - a_m ascending, the distance of each pair (index[l, m]), and for each
    distance the pair (l, m) whose difference a_l - a_m it is (the first, ascending)."""
    a = np.asarray(positions, dtype=float)
    difference = (a[:, None] - a[None, :]).ravel()
    order = np.argsort(difference, kind="stable")
    ascending = difference[order]
    new = np.r_[True, np.diff(ascending) > DISTANCE_RESOLUTION]
    index = np.empty(difference.size, dtype=np.int64)
    index[order] = np.cumsum(new) - 1
    first = order[new]
    pairs = np.column_stack(np.unravel_index(first, (a.size, a.size)))
    return difference[first], index.reshape(a.size, a.size), pairs
