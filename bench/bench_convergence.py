"""The default discretisation against refined runs, over every track preset and three speeds.

For each track preset (the lighter, heavier and slab tracks of Sheng et al. 2004 on the
Table 2 ground; the mezher2016 track on its own soft soil) at 25, 60 and 83 m/s, a Mk 3 coach,
receivers at 5, 10 and 20 m, the default bands (1-80 Hz), the combined_default roughness:

- the default run (its level_error per band);
- reference A: 4 x the beta* nodes and 4 x the observation frequencies;
- reference B: 8 x the beta* nodes and 6 x the observation frequencies.

Printed per case: the largest |default - A| over every band and receiver (and where), the
largest |A - B| (the references' agreement), and whether level_error bounded |default - A|
everywhere; bands with an undamped track-ground wave (level_error inf, UndampedWaveWarning:
their energy is unbounded in the model) are listed and left out of the maxima.
``--lattice`` reads the rail receptances of every run on one fixed lattice of excitation
frequencies (10^(k/40) Hz), so that the three runs share their forces: with it the
comparison measures the beta* rule and the observation frequencies alone (the moving-load
table's own convergence is not in it). Where a track-ground wave is undamped (the slab),
each run still adds its own rows either side of the crossings it estimates, so there the
forces are shared to the table's accuracy only.

``python bench/bench_convergence.py [--quick] [--lattice] [--tracks NAME ...] [--speeds C ...]``
(``--quick``: reference A only). A markdown table for docs/validation.md is printed at the end.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import time
import warnings

import numpy as np

import railvib as rv
from railvib import spectra as sp

CASES = {
    "sheng2004_lighter": "sheng2004",
    "sheng2004_heavier": "sheng2004",
    "sheng2004_slab": "sheng2004",
    "mezher2016": "mezher2016",
}
SPEEDS = (25.0, 60.0, 83.0)
DISTANCES = (5.0, 10.0, 20.0)
REFERENCE_A = dict(quadrature_points=4 * sp.QUADRATURE_POINTS, frequencies_per_band=4 * sp.FREQUENCIES_PER_BAND)
REFERENCE_B = dict(quadrature_points=8 * sp.QUADRATURE_POINTS, frequencies_per_band=6 * sp.FREQUENCIES_PER_BAND)


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return f"load average {os.getloadavg()}"


def _lattice(omega, settings):
    """The rail-receptance table's frequencies [Hz] on the lattice 10^(k / points per decade)."""
    per = settings.force_points_per_decade
    f_lo, f_hi = np.abs(omega).min() / (2 * np.pi), np.abs(omega).max() / (2 * np.pi)
    k = np.arange(np.floor(np.log10(f_lo) * per) - 1, np.ceil(np.log10(f_hi) * per) + 2)
    return 10.0 ** (k / per)


def _run(model, speed, **options):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        start = time.perf_counter()
        p = model.predict(speed=speed, distances=DISTANCES, roughness=rv.roughness.preset("combined_default"),
                          **options)
        wall = time.perf_counter() - start
    undamped = [str(w.message) for w in caught if issubclass(w.category, rv.UndampedWaveWarning)]
    return p, wall, undamped


def _worst(a, b, mask, bands):
    d = np.where(mask, np.abs(a - b), 0.0)
    i, j = np.unravel_index(int(np.argmax(d)), d.shape)
    return float(d[i, j]), f"{bands[j]:g} Hz, {DISTANCES[i]:g} m"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--lattice", action="store_true")
    parser.add_argument("--tracks", nargs="*", default=list(CASES))
    parser.add_argument("--speeds", nargs="*", type=float, default=list(SPEEDS))
    args = parser.parse_args()
    if args.lattice:
        sp._rail_receptance_frequencies = _lattice
    print(f"{_uptime()}\nMk 3, 5/10/20 m, 1-80 Hz; reference A {REFERENCE_A}"
          + ("" if args.quick else f", reference B {REFERENCE_B}") + ("; forces on one lattice" if args.lattice else ""))
    rows = []
    for track in args.tracks:
        model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                              rv.TrackGround(rv.presets.track(track), rv.presets.ground(CASES[track])))
        for speed in args.speeds:
            default, wall, undamped = _run(model, speed)
            reference, wall_a, _ = _run(model, speed, **REFERENCE_A)
            finite = np.isfinite(default.level_error)
            worst, where = _worst(default.level_total, reference.level_total, finite, default.band_nominal)
            actual = np.abs(default.level_total - reference.level_total)
            bounded = bool(np.all(actual[finite] <= default.level_error[finite]))
            ratio = float(np.max(np.where(finite, actual / default.level_error, 0.0)))
            agree = "-"
            if not args.quick:
                second, _, _ = _run(model, speed, **REFERENCE_B)
                agree = f"{_worst(reference.level_total, second.level_total, finite, default.band_nominal)[0]:.3f}"
            flagged = sorted({f"{default.band_nominal[j]:g} Hz" for j in np.flatnonzero(~finite.all(axis=0))})
            rows.append((track, speed, worst, where, agree, bounded, ratio, flagged, wall, wall_a))
            print(f"{track:18s} {speed:4.0f} m/s  |default - A| max {worst:.3f} dB ({where})  |A - B| max {agree}"
                  f"  level_error bounds it: {bounded} (max actual/estimate {ratio:.2f})"
                  f"  unbounded bands: {', '.join(flagged) or 'none'}  [{wall:.1f} s, A {wall_a:.1f} s]", flush=True)
    print(f"\n{_uptime()}\n")
    print("| track | speed [m/s] | worst \\|default - A\\| [dB] | where | worst \\|A - B\\| [dB] | "
          "level_error bounds it | unbounded bands (excluded) |")
    print("|---|---|---|---|---|---|---|")
    for track, speed, worst, where, agree, bounded, ratio, flagged, *_ in rows:
        print(f"| {track} | {speed:g} | {worst:.3f} | {where} | {agree} | {'yes' if bounded else 'no'} | "
              f"{', '.join(flagged) or '-'} |")


if __name__ == "__main__":
    main()
