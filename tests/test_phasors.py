"""exp(i x) for real x as cos + i sin (railvib/phasors.py)."""

from __future__ import annotations

import numpy as np

from railvib.phasors import unit_phasors


def test_unit_phasors_are_numpys_exp_to_the_rounding_of_the_argument():
    # Arguments up to 2e4 rad (a 30-coach train's beta* a_l): the argument itself is known to
    # eps |x|, so the two may differ by that much (4 eps |x| allows for both ways of reducing
    # it), and |exp(i x)| = 1 to a few eps. Shape kept, a 0-d argument too.
    x = np.random.default_rng(3).uniform(-2e4, 2e4, size=(300, 7))
    z = unit_phasors(x)
    assert z.shape == x.shape and z.dtype == complex
    assert np.all(np.abs(z - np.exp(1j * x)) <= 4 * np.finfo(float).eps * (np.abs(x) + 1))
    assert np.all(np.abs(np.abs(z) - 1) <= 4 * np.finfo(float).eps)
    assert unit_phasors(0.5).shape == () and unit_phasors(0.5) == np.exp(0.5j)
