"""A Mk 3 prediction (paper Section 5.2): time, where it goes, and a straightforward twin.

Usage: python bench/bench_prediction.py [--speed 60] [--coaches 1 10] [--stand-in-rail]

Full case: one Mk 3 coach on the heavier track over the Table 2 ground, receivers at 5, 10
and 20 m, bands 1-100 Hz, total and quasi-static, the default (converged) discretisation.
Measured in one run, side by side:

- cold: a fresh k_G cache folder (a first run on a new machine: the table's nodes are built),
  all cores (the table's nodes are always built on all of them);
- from disk: a new process reading the table saved by the cold run, one core;
- in process, the table in memory: one core (threads=1) and all cores;
- growth: 10 coaches against 1, one core, table in memory (the blocks the longer train reads
  built by an untimed run first);
- the twin ("straightforward numpy"): the same force and sum steps without the structure -
  the forces solved node by node (one np.linalg.solve per node, a Python loop), |S|^2
  summed per node and per receiver - on the first coarse frequencies, against railvib's
  time for the same share.

``--stand-in-rail`` takes the rail receptances (the only moving-load call) from a Winkler bed.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

import railvib as rv
from railvib.cores import available_cores
from railvib import spectra as sp


def build(coaches: int, stand_in: bool):
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")] * coaches),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    if stand_in:
        winkler = rv.TrainModel(model.train, rv.TrackGround(rv.presets.track("sheng2004_heavier"),
                                                            rv.WinklerFoundation(1.0e8, 2.0e5)))
        model.rail_receptance_table = winkler.rail_receptance_table
    return model


def twin_steps(model, speed, distances, rough, bands, max_coarse=6):
    """The forces + quadrature + array factor of the first ``max_coarse`` coarse frequencies, naively."""
    c = speed
    y = np.asarray(distances, dtype=float)
    slow = sp._slowest_wave_speed(model.track_ground.ground)
    per = sp.FREQUENCIES_PER_BAND
    k0, k1 = int(bands.indices[0]), int(bands.indices[-1])
    coarse = 10.0 ** ((k0 - 0.5 + np.arange((k1 - k0 + 1) * per + 1) / per) / 10.0)[:max_coarse]
    n_lo, n_hi = rough.wavenumber_range
    tg = model.track_ground
    half = 0.5 * tg.track.as_stack().contact_width
    table_f = np.geomspace(0.05, 400.0, 120)
    table = model.rail_receptance_table(table_f, c)
    a = model.axle_positions
    t_forces = t_sum = 0.0
    for f in coarse:
        omega = 2 * np.pi * f
        beta_star, weight = sp._nodes(omega, c, slow, y[y > 0].min(), y.max(), sp.QUADRATURE_POINTS)
        big = omega + c * beta_star
        n = np.abs(big) / (2 * np.pi * c)
        keep = (n >= n_lo) & (n <= n_hi)
        beta_star, weight, big = beta_star[keep], weight[keep], big[keep]
        _, T = tg.rail_stiffness(beta_star, f)
        H = rv.strip_load_response(tg.ground, beta_star, y, f, half_width=half, tolerance=1e-4)
        U = T[:, None] * H
        start = time.perf_counter()
        P = []
        log_table = np.log(table_f)
        compliance = 1.0 / np.asarray(model.train.contact_stiffness, dtype=float)
        for om in big:       # Eq. 22 node by node in plain numpy: full forces P (no reduced forces)
            fo = om / (2 * np.pi)
            rail = np.array([np.interp(np.log(abs(fo)), log_table, table[:, d].real)
                             + 1j * np.interp(np.log(abs(fo)), log_table, table[:, d].imag)
                             for d in range(table.shape[1])])
            rail = np.conj(rail) if fo < 0 else rail
            C = model.train.receptance(np.array([fo]))[0] + rail[model._distance_index] + np.diag(compliance)
            P.append(np.linalg.solve(C, -np.exp(1j * om / c * a)))
        t_forces += time.perf_counter() - start
        start = time.perf_counter()
        total = np.zeros(y.size)
        for j, (bs, w, om) in enumerate(zip(beta_star, weight, big)):
            psd = rough.two_sided_psd(om / (2 * np.pi * c))
            for iy in range(y.size):
                S = U[j, iy] / c * np.sum(P[j] * np.exp(-1j * bs * a))
                total[iy] += abs(S) ** 2 * psd * w / (2 * np.pi)
        t_sum += time.perf_counter() - start
    return t_forces, t_sum, coarse.size


def _timed(model, speed, distances, rough, bands, threads):
    start = time.perf_counter()
    p, timing = model.predict(speed=speed, distances=distances, roughness=rough, bands=bands, threads=threads,
                              return_timing=True)
    return p, time.perf_counter() - start, timing


def _show(label, wall, timing):
    parts = ", ".join(f"{k} {v:.2f}" for k, v in timing.items() if not k.endswith("frequencies") and v >= 0.005)
    print(f"  {label:34s} {wall:6.2f} s   ({parts})")


FROM_DISK = """
import sys, time, railvib as rv
model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
start = time.perf_counter()
model.predict(speed=float(sys.argv[1]), distances=[5.0, 10.0, 20.0], roughness=rv.roughness.preset("combined_default"),
              bands=rv.ThirdOctaveBands(1.0, 100.0), threads=1)
print(time.perf_counter() - start)
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--speed", type=float, default=60.0)
    parser.add_argument("--coaches", type=int, nargs="*", default=[1, 10])
    parser.add_argument("--stand-in-rail", action="store_true")
    args = parser.parse_args()
    cache = tempfile.mkdtemp(prefix="railvib-bench-cache-")
    os.environ["RAILVIB_CACHE_DIR"] = cache
    rough = rv.roughness.preset("combined_default")
    bands = rv.ThirdOctaveBands(1.0, 100.0)
    distances = [5.0, 10.0, 20.0]
    cores = available_cores()
    print(f"Mk 3 on the heavier track, Table 2 ground, {args.speed:g} m/s, 5/10/20 m, 1-100 Hz"
          f"{' (stand-in rail receptances)' if args.stand_in_rail else ''}; {cores} cores")
    model = build(1, args.stand_in_rail)
    p, wall, timing = _timed(model, args.speed, distances, rough, bands, None)
    _show("cold (fresh k_G cache, all cores)", wall, timing)
    disk = subprocess.run([sys.executable, "-c", FROM_DISK, str(args.speed)], capture_output=True, text=True,
                          env=dict(os.environ), check=True)
    print(f"  {'new process, table from disk, 1 core':34s} {float(disk.stdout.split()[-1]):6.2f} s")
    walls = {}
    for coaches in args.coaches:
        model = build(coaches, args.stand_in_rail)
        if coaches != 1:  # a longer train reads k_G table blocks the coach did not: build them first
            _timed(model, args.speed, distances, rough, bands, None)
        for threads in ((1, None) if coaches == 1 else (1,)):
            p, wall, timing = _timed(model, args.speed, distances, rough, bands, threads)
            walls[(coaches, threads)] = wall
            _show(f"{coaches} coach(es), {'1 core' if threads == 1 else f'{cores} cores'}, in memory", wall, timing)
        if coaches == 1:
            print(f"  fine frequency grid {p.frequency.size} points; level_total at 10 m [dB]:",
                  np.round(p.level_total[1, ::4], 1))
        t_forces, t_sum, count = twin_steps(model, args.speed, distances, rough, bands)
        share = count / (len(bands) * sp.FREQUENCIES_PER_BAND + 1)
        _, _, timing = _timed(model, args.speed, distances, rough, bands, 1)
        ours = (timing["forces"] + timing["quadrature"]) * share
        print(f"    twin on the first {count} coarse frequencies: forces {t_forces:.3f} s + sum {t_sum:.3f} s; "
              f"railvib on the same share {ours:.3f} s -> {(t_forces + t_sum) / max(ours, 1e-9):.0f}x")
    if (1, 1) in walls and (10, 1) in walls:
        print(f"  growth, 10 coaches / 1 coach (1 core, in memory): {walls[(10, 1)] / walls[(1, 1)]:.1f}x")
    shutil.rmtree(cache, ignore_errors=True)


if __name__ == "__main__":
    main()
