"""Passby time histories against the spectral prediction of the same case: time, side by side.

Usage: python bench/bench_passby.py [--speed 60] [--realisations 20]

Case: one Mk 3 coach on the heavier track over the Table 2 ground, receivers at 5, 10 and
20 m, bands 1-100 Hz. Measured in one run, after an untimed predict that builds the k_G
table's nodes (a fresh cache folder), so that every timed call finds the same table in
memory: predict, passby with one realisation, passby with ``--realisations``, and the three
again (the machine's load drifts: each figure is the faster of its two runs). ``uptime`` is
printed first and last: the figures are only comparable at a similar load.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
import time

import numpy as np

import railvib as rv
from railvib.cores import available_cores


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "(uptime unavailable)"


def _show(label, wall, timing):
    parts = ", ".join(f"{k} {v:.2f}" for k, v in timing.items()
                      if isinstance(v, float) and k != "total" and v >= 0.005)
    print(f"  {label:30s} {wall:6.2f} s   ({parts})")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--speed", type=float, default=60.0)
    parser.add_argument("--realisations", type=int, default=20)
    args = parser.parse_args()
    cache = tempfile.mkdtemp(prefix="railvib-bench-cache-")
    os.environ["RAILVIB_CACHE_DIR"] = cache
    print("uptime:", _uptime())
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    rough = rv.roughness.preset("combined_default")
    bands = rv.ThirdOctaveBands(1.0, 100.0)
    distances = [5.0, 10.0, 20.0]
    c = args.speed
    print(f"Mk 3 on the heavier track, Table 2 ground, {c:g} m/s, 5/10/20 m, 1-100 Hz; "
          f"{available_cores()} cores")
    model.predict(c, distances, rough, bands=bands)       # untimed: the k_G table's nodes
    walls = {}

    def timed_predict(label):
        start = time.perf_counter()
        _, timing = model.predict(c, distances, rough, bands=bands, return_timing=True)
        walls[label] = time.perf_counter() - start
        _show(label, walls[label], timing)

    def timed_passby(label, realisations):
        start = time.perf_counter()
        p, timing = model.passby(c, distances, rough, realisations=realisations, seed=1, bands=bands,
                                 return_timing=True)
        walls[label] = time.perf_counter() - start
        _show(label, walls[label], timing)
        return p

    many = f"passby, {args.realisations} realisations"
    best = {}
    for round_ in (1, 2):   # interleaved, twice: each figure is the faster of its two runs
        timed_predict("predict")
        p = timed_passby("passby, 1 realisation", 1)
        timed_passby(many, args.realisations)
        for label, wall in walls.items():
            best[label] = min(best.get(label, np.inf), wall)
    reference = best["predict"]
    print(f"  record: {p.time.size} samples at {p.sample_rate:g} Hz ({p.duration:.2f} s, lead-in {p.lead_in:.2f} s); "
          f"{p.settings['coarse_frequencies']} coarse frequencies, {p.settings['harmonics']} roughness harmonics")
    print(f"  passby / predict (the faster runs): 1 realisation {best['passby, 1 realisation'] / reference:.2f}x "
          f"(target <= 2), {args.realisations} realisations {best[many] / reference:.2f}x (target <= 3)")
    print("uptime:", _uptime())
    shutil.rmtree(cache, ignore_errors=True)


if __name__ == "__main__":
    main()
