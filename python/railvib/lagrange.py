"""Lagrange interpolation weights on any nodes (shared helper).

The interpolant through the values f_a at the nodes x_a (a = 0 .. p-1, distinct) is
sum_a w_a f_a with w_a = prod_{b != a} (x - x_b) / (x_a - x_b). The spectra interpolate their
factors between observation frequencies with it, and the observation forces the inverses of
the coupling matrix between grid frequencies; the engine's own rule (the rail table, the k_G
table) is cpp/include/railvib/detail/lagrange_interpolation.hpp.
"""

from __future__ import annotations

import numpy as np


def lagrange_weights(x: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Weights (n, p) at the points x (n,) of the Lagrange polynomials through each row of
    ``nodes`` (n, p), distinct within a row."""
    n, p = nodes.shape
    weights = np.ones((n, p))
    for a in range(p):
        for b in range(p):
            if b != a:
                weights[:, a] *= (x - nodes[:, b]) / (nodes[:, a] - nodes[:, b])
    return weights
