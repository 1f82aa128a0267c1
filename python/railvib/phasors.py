"""exp(i x) for real x, fast: the phases along a train.

numpy's complex exp of an imaginary argument takes its general path, ~250 ns an element at the
1e3-1e4 rad of a long train (the array factor's exp(i 2 pi f a_l / c), the roughness phases
exp(-i beta* a_l) at the contacts: 0.6 and 0.19 s of a 30-coach prediction), where its real
cos and sin are vectorised (2-3x faster). The two agree to the rounding of the argument
itself (1e-12 at 8e3 rad).
"""

from __future__ import annotations

import numpy as np


def unit_phasors(argument) -> np.ndarray:
    """exp(i argument) [complex] for a real array ``argument`` [rad], same shape."""
    argument = np.asarray(argument, dtype=float)
    out = np.empty(argument.shape, dtype=complex)
    np.cos(argument, out=out.real)
    np.sin(argument, out=out.imag)
    return out
