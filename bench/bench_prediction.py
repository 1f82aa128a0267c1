"""A Mk 3 prediction (paper Section 5.2): time, where it goes, and a straightforward twin.

Usage: python bench/bench_prediction.py [--speed 60] [--coaches 1 10] [--stand-in-rail]

Full case: one Mk 3 coach on the heavier track over the Table 2 ground, receivers at 5, 10
and 20 m, bands 1-100 Hz, total and quasi-static, the default (converged) discretisation.
``--stand-in-rail`` takes the rail receptances (the single moving-load table, the only
c > 0 call on the engine) from a Winkler bed: until the tabulated k_G lands, that table costs
~10 s per excitation frequency on the layered ground, and everything else is measured as it is.

The twin ("straightforward numpy") does the same steps without the structure: the forces
solved node by node (one np.linalg.solve per node and a Python loop), |S|^2 summed per node
and per receiver, and the array factor applied by a loop over fine frequencies.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import railvib as rv
from railvib import spectra as sp


def build(coaches: int, stand_in: bool):
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")] * coaches),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    if stand_in:
        winkler = rv.TrainModel(model.train, rv.TrackGround(rv.presets.track("sheng2004_heavier"),
                                                            rv.WinklerFoundation(1.0e8, 2.0e5)))
        model._unique_rail_receptances = winkler._unique_rail_receptances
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
    table = model._unique_rail_receptances(table_f, c)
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
        for om in big:       # Eq. 22 node by node, full forces P (no reduced forces)
            q = model._reduced_forces(np.array([om]), c, table_f, table)[0]
            P.append(q * np.exp(1j * om / c * a))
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


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--speed", type=float, default=60.0)
    parser.add_argument("--coaches", type=int, nargs="*", default=[1, 10])
    parser.add_argument("--stand-in-rail", action="store_true")
    args = parser.parse_args()
    rough = rv.roughness.preset("combined_default")
    bands = rv.ThirdOctaveBands(1.0, 100.0)
    distances = [5.0, 10.0, 20.0]
    for coaches in args.coaches:
        model = build(coaches, args.stand_in_rail)
        start = time.perf_counter()
        p, timing = model.predict(speed=args.speed, distances=distances, roughness=rough, bands=bands,
                                  return_timing=True)
        wall = time.perf_counter() - start
        print(f"\n{coaches} Mk 3 coach(es), {4 * coaches} axles, {args.speed:g} m/s, 5/10/20 m, 1-100 Hz"
              f"{' (stand-in rail receptances)' if args.stand_in_rail else ''}: {wall:.2f} s")
        for key, value in timing.items():
            print(f"  {key:28s} {value:10.3f}" + ("" if key.endswith("frequencies") else " s"))
        print(f"  fine frequency grid          {p.frequency.size:10d} points")
        print("  level_total at 10 m [dB]:", np.round(p.level_total[1, ::3], 1))
        print("  level_quasistatic at 10 m  :", np.round(p.level_quasistatic[1, ::3], 1))
        t_forces, t_sum, count = twin_steps(model, args.speed, distances, rough, bands)
        share = count / (len(bands) * sp.FREQUENCIES_PER_BAND + 1)
        ours = (timing["forces"] + timing["quadrature"]) * share
        print(f"  twin on the first {count} coarse frequencies: forces {t_forces:.3f} s + sum {t_sum:.3f} s; "
              f"railvib on the same share {ours:.3f} s -> ratio {(t_forces + t_sum) / max(ours, 1e-9):.0f}x")


if __name__ == "__main__":
    main()
