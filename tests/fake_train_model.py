"""A stand-in for ``railvib.TrainModel`` while the prediction is built on another branch.

It has the interface the command line codes against (DESIGN.md 4): ``TrainModel(train,
track_ground).predict(speed, distances, roughness, ...)`` returning an object with
band_centres [Hz], level_total / level_quasistatic / level_dynamic (n_receivers, n_bands)
[dB re reference_velocity], passby_time [s], reference_velocity [m/s], and spectra. Its
numbers are not physics, but they depend on every input the command line passes (axle loads,
rail bending stiffness, the ground's first layer or Winkler stiffness, the roughness band
levels, speed, distances, bands, v0, T), so a test that a scenario re-run gives identical
results can fail when an input is lost.

Run as a script it installs itself as ``railvib.TrainModel`` and runs the command line:
``python tests/fake_train_model.py run ...`` (the end-to-end tests' way to run ``railvib``
without the prediction). Remove when TrainModel lands.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FakePrediction:
    band_centres: np.ndarray
    level_total: np.ndarray
    level_quasistatic: np.ndarray
    level_dynamic: np.ndarray
    passby_time: float
    reference_velocity: float
    speed: float
    distances: np.ndarray
    frequency: np.ndarray
    spectrum_total: np.ndarray
    spectrum_unit: str = "m^2/s^2/Hz^2"


class FakeTrainModel:
    def __init__(self, train, track_ground):
        self.train, self.track_ground = train, track_ground

    def predict(self, speed, distances, roughness, *, bands=None, reference_velocity=1e-9, passby_time=None):
        from railvib import ThirdOctaveBands, WinklerFoundation
        bands = bands or ThirdOctaveBands(1.0, 80.0)
        centres = bands.centres
        distances = np.asarray(distances, dtype=float)
        T = self.train.passby_time(speed) if passby_time is None else passby_time
        ground = self.track_ground.ground
        stiffness = (ground.stiffness if isinstance(ground, WinklerFoundation)
                     else (ground.layers[0] if ground.layers else ground.halfspace).young_modulus)
        load = np.sum(self.train.static_axle_loads ** 2)
        rail = self.track_ground.track.rail_bending_stiffness
        # Roughness at the wavelength speed / f (inside the spectrum's range, else its mean square).
        lo, hi = roughness.wavenumber_range
        n = np.clip(centres / speed, lo, hi)
        rough = 10 * np.log10(roughness.one_sided_psd(n) + 1e-30)
        base = (10 * np.log10(load) - 5 * np.log10(rail * stiffness) + 2 * np.log10(speed)
                - 10 * np.log10(T) - 20 * np.log10(reference_velocity / 1e-9))
        quasistatic = base + 75.0 - 30 * np.log10(1 + distances[:, None]) - 20 * np.log10(centres)[None, :]
        dynamic = base + rough[None, :] - 10 * np.log10(1 + distances[:, None]) + 110.0
        total = 10 * np.log10(10 ** (quasistatic / 10) + 10 ** (dynamic / 10))
        frequency = np.linspace(1.0, 80.0, 8)
        return FakePrediction(centres, total, quasistatic, dynamic, float(T), float(reference_velocity),
                              float(speed), distances, frequency,
                              np.outer(1.0 / (1 + distances), 1.0 / frequency) * 1e-12)


if __name__ == "__main__":
    import railvib
    import railvib.cli
    railvib.TrainModel = FakeTrainModel
    sys.exit(railvib.cli.main())
