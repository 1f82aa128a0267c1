"""The band levels of the Mk 3 cases against the levels stored before the speed-ups.

tests/data/mk3_reference_levels.npz was written by tests/data/mk3_reference_levels.py with
the code before the ground, force and k_G-table steps were made faster (its "made_with"
entry names the commit): a Mk 3 coach on the heavier track over the Table 2 ground, the
combined default roughness, 5, 10 and 20 m, bands 1-100 Hz, the default discretisation, at
25, 60 and 83 m/s. A faster evaluation of the same model must give the same levels: every
band within 0.05 dB (total, quasi-static and dynamic parts).

Why 0.05 dB: the discretisation itself is converged to about that (the quadrature in beta*
to 0.06 dB of a 384-point reference, the rail-receptance table to 0.015 dB, the k_G table's
interpolation ~0.01 dB: railvib.prediction.spectra), so a change of the evaluation that
stays well inside it cannot be told from the model's own numerical error; what the
speed-ups change (the order of sums, the Bessel recurrences' start, the interpolation of the
rail line's one-pair probe) moves the levels by ~1e-5 dB, four orders of magnitude less.
"""

from __future__ import annotations

import importlib.util
import warnings
from pathlib import Path

import numpy as np
import pytest

from railvib.track.critical_speed import CriticalSpeedWarning

DATA = Path(__file__).parent / "data"


def _generator():
    spec = importlib.util.spec_from_file_location("mk3_reference_levels", DATA / "mk3_reference_levels.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("speed", [25.0, 60.0, 83.0])
def test_band_levels_are_those_stored_before_the_speed_ups(speed):
    reference = np.load(DATA / "mk3_reference_levels.npz")
    generator = _generator()
    assert tuple(reference["speeds"]) == generator.SPEEDS and tuple(reference["distances"]) == generator.DISTANCES
    k = generator.SPEEDS.index(speed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CriticalSpeedWarning)
        nominal, total, quasi, dynamic = generator.levels(speed)
    assert np.array_equal(nominal, reference["band_nominal"])
    for name, level in (("level_total", total), ("level_quasistatic", quasi), ("level_dynamic", dynamic)):
        assert np.all(np.isfinite(level))
        assert np.abs(level - reference[name][k]).max() <= 0.05, name
