"""Writes tests/data/mk3_reference_levels.npz: the band levels a speed-up must keep.

A Mk 3 coach on the heavier track over the Table 2 ground (the presets "mk3",
"sheng2004_heavier", "sheng2004"), the combined default roughness, receivers at 5, 10 and
20 m, third-octave bands 1-100 Hz, the default discretisation, at 25, 60 and 83 m/s: the
total, quasi-static and dynamic velocity levels [dB re 1e-9 m/s] (3 speeds x 3 receivers x
21 bands each). Made with railvib as it stood before the ground, force and table steps
were made faster (commit named in the file's "made_with" entry), by

    .venv/bin/python tests/data/mk3_reference_levels.py [commit]

tests/test_reference_levels.py compares the current code against it (<= 0.05 dB a band).
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np

import railvib as rv
from railvib.track.critical_speed import CriticalSpeedWarning

SPEEDS = (25.0, 60.0, 83.0)
DISTANCES = (5.0, 10.0, 20.0)
BANDS = (1.0, 100.0)


def levels(speed: float):
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CriticalSpeedWarning)
        p = model.predict(speed=speed, distances=list(DISTANCES), roughness=rv.roughness.preset("combined_default"),
                          bands=rv.ThirdOctaveBands(*BANDS))
    return p.band_nominal, p.level_total, p.level_quasistatic, p.level_dynamic


def main() -> None:
    made_with = sys.argv[1] if len(sys.argv) > 1 else "unknown"
    results = [levels(c) for c in SPEEDS]
    np.savez(Path(__file__).with_suffix(".npz"), speeds=np.array(SPEEDS), distances=np.array(DISTANCES),
             band_nominal=results[0][0], level_total=np.stack([r[1] for r in results]),
             level_quasistatic=np.stack([r[2] for r in results]), level_dynamic=np.stack([r[3] for r in results]),
             made_with=np.array(f"railvib {rv.__version__} at {made_with}"))


if __name__ == "__main__":
    main()
