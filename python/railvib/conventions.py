"""The conventions of railvib, stated once (mirrors ``cpp/include/railvib/conventions.hpp``).

- SI units everywhere: m, s, kg, N, Pa. The Python API takes frequencies in Hz; the C++
  kernels take angular frequency in rad/s.
- Time dependence ``exp(+i omega t)``.
- Spatial transform ``f~(beta) = int f(x) exp(-i beta x) dx`` and
  ``f(x) = (1/2 pi) int f~(beta) exp(+i beta x) d beta``; the same for ``y <-> gamma``. A
  unit point load transforms to 1, so the surface compliance G is in m^3/N.
- z points down; loads and displacements are positive downward. Wheel-rail forces are
  positive in compression of the contact spring (paper Eq. 1).
- Hysteretic damping: a modulus E becomes ``E (1 + i eta sgn omega)``; real at omega = 0.
- Vertical wavenumbers ``alpha = sqrt(kappa^2 - omega^2/c^2)`` with ``Re alpha >= 0``.
- The train moves in +x at speed c >= 0; ``xi = x - c t`` is the moving coordinate,
  positive ahead of the load.
"""

from __future__ import annotations

import numpy as np

TWO_PI = 2.0 * np.pi


def angular_frequency(frequency):
    """Angular frequency [rad/s] of a frequency [Hz]."""
    return TWO_PI * np.asarray(frequency, dtype=float)
