"""Benchmark: the moving-load rail receptances at the wheel-rail contacts of a Mk 3 coach.

Usage: python bench/bench_moving_load.py [--pole-only]
       python bench/bench_moving_load.py --many-distances [--before OTHER_PYTHON] [--rounds 2]

Two workloads on the lighter ballasted track (Sheng et al. 2004, Table 3) on a Winkler bed:

1. one moving-load line: w_R at every contact offset a_j - a_k of a 4-axle coach (bogie
   centres 2 x 8 m, wheelbase 2 x 1.3 m, Table 5; 16 pairs, 9 distinct offsets), one load frequency,
   one speed;
2. the same for 400 load frequencies (1-100 Hz).

railvib's C++ engine is set side by side with a plain numpy implementation, written below, of
the same steps: the same first grid, the same offset rule with the cell boundary at
beta = Omega/c, the same fine and coarse rules, jump correction, modelled power-law tail and
its error, the same adaptation, the same reuse of samples and sums. Both land on the same grids, and their results agree to
rounding (printed). The twin has no pole search (the engine's `find_poles`): this workload has
no near-real pole, which the agreement shows. Times are the best of several repeats, on
whatever else this machine is running; absolute figures are printed beside the ratios.

3. A near-real pole: the slab track (Table 6) on the Table 2 ground at 25 m/s, load
   frequencies 79.7-80.1 Hz around f* = 79.8942 Hz, where a zero of K_R crosses the real
   wavenumber axis (docs/model.md, section 7), then 70-90 Hz, and 60 and 83 m/s around their
   crossings: |w_R| at 18.6 m ahead of and behind the load, grid, convergence and time at the
   coupling's tolerance (1e-4), and the error against the adaptive Gauss-Legendre reference of
   tests/reference_quadrature.py (1e-10 of |w_R(0)|), with the wheel-rail forces from both.

4. (--many-distances) Many outputs: a train of 10 and of 30 Mk 3 coaches on the heavier track
   over the Table 2 ground at 60 m/s, whose rail receptance table is w_R at every signed
   axle distance (171 and 531 of them) at 112 load frequencies 0.5-400 Hz (geometric), the
   coupling's tolerance 1e-4: that table, and the whole prediction (receivers at 5, 10 and
   20 m, bands 1-100 Hz, its timing dict). Each case runs in a fresh process pinned to one
   core, after an untimed run that builds the k_G table blocks; with --before the other
   installation's interpreter runs the same cases alternately, and the printout gives the
   ratio of the best times and the largest differences (table: relative to max |w_R|, and
   whether every frequency's wavenumber grid is the same; levels: dB).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import railvib as rv
from railvib.track import track_ground

TRACK = rv.presets.track("sheng2004_lighter")
GROUND = rv.WinklerFoundation(stiffness=1e8, damping=2e5)
SPEED = 40.0  # m/s
FREQUENCY = 40.0  # Hz, workload 1
FREQUENCIES = np.linspace(1.0, 100.0, 400)  # Hz, workload 2
TOLERANCE = track_ground.DEFAULT_TOLERANCE
CONTACTS = np.array([8.0 + 1.3, 8.0 - 1.3, -8.0 + 1.3, -8.0 - 1.3])  # leading axle first [m]
OFFSETS = np.unique(CONTACTS[:, None] - CONTACTS[None, :])
MAX_SIZE = 1 << 22


# ----------------------------------------------------------------------------- plain numpy
class NumpyMovingLoad:
    """The engine's algorithm (moving_load_fft.hpp) in numpy, for the rail on a Winkler bed."""

    def __init__(self, track, ground):
        self.nodes, self.springs = track.as_stack()._engine_layout()
        self.k, self.c = ground.stiffness, ground.damping
        self.rail_ei = self.nodes[0]["beams"][0][0]
        self.top_mass = self.nodes[0]["mass"] + sum(b[1] for b in self.nodes[0]["beams"])
        self.hysteretic = any(b[2] > 0 for n in self.nodes for b in n["beams"]) or any(s[1] > 0 for s in self.springs)
        self.timers = {"integrand": 0.0, "sums": 0.0}

    def rail_stiffness(self, beta, omega):
        sgn = np.sign(omega)
        w2 = omega * omega

        def own(node):
            k = -w2 * node["mass"]
            for ei, m, eta in node["beams"]:
                k = k + ei * (1 + 1j * eta * sgn) * beta**4 - w2 * m
            return k

        D = own(self.nodes[-1]) + (self.k + 1j * omega * self.c)
        for i in range(len(self.springs) - 1, -1, -1):
            k, eta, m = self.springs[i]
            ks = k * (1 + 1j * eta * sgn)
            a, b = ks - w2 * m / 3, -ks - w2 * m / 6
            t = -b / (a + D)
            D = own(self.nodes[i]) + a + b * t
        return D

    def integrand(self, Omega, speed, beta):
        t0 = time.perf_counter()
        F = 1.0 / self.rail_stiffness(beta, Omega - beta * speed)
        self.timers["integrand"] += time.perf_counter() - t0
        return F

    def characteristic_wavenumber(self, Omega, speed):
        probe = 0.0 if Omega != 0 else 1e-3
        kr = abs(self.rail_stiffness(np.array([probe]), np.array([Omega - probe * speed]))[0])
        ei, m = self.rail_ei, self.top_mass
        beta = max((kr / ei) ** 0.25, (m * Omega**2 / ei) ** 0.25, speed * math.sqrt(m / ei))
        return beta if beta > 1e-3 else 1e-3

    class Rule:
        def __init__(self, owner, Omega, speed, step, size, jump, jump_on):
            self.step, self.size = step, size
            self.offset = math.fmod(jump, step)
            if self.offset < 0:
                self.offset += step
            self.samples = owner.integrand(Omega, speed, self.beta(np.arange(size)))
            self.sums = None
            self.pending = [(0, size)]
            self.locate(jump, jump_on)

        def beta(self, j):
            return self.offset + (j - 0.5 * self.size + 0.5) * self.step

        def locate(self, jump, jump_on):
            k = round((jump - self.offset) / self.step) + 0.5 * self.size
            self.jump = int(k) if jump_on and 3 <= k <= self.size - 3 else -1

        def double_range(self, owner, Omega, speed, jump, jump_on):
            n = self.size
            old = self.samples
            self.size = 2 * n
            new = np.empty(2 * n, dtype=complex)
            new[n // 2:n // 2 + n] = old
            new[:n // 2] = owner.integrand(Omega, speed, self.beta(np.arange(n // 2)))
            new[n + n // 2:] = owner.integrand(Omega, speed, self.beta(np.arange(n + n // 2, 2 * n)))
            self.samples = new
            self.pending = [(a + n // 2, b + n // 2) for a, b in self.pending] + [(0, n // 2), (n + n // 2, 2 * n)]
            self.locate(jump, jump_on)

        def values(self, owner, xi):
            t0 = time.perf_counter()
            if self.sums is None:
                self.sums = np.zeros(xi.size, dtype=complex)
                self.pending = [(0, self.size)]
            for a, b in self.pending:
                j = np.arange(a, b)
                self.sums += np.exp(1j * np.outer(xi, self.beta(j))) @ self.samples[a:b]
            self.pending = []
            out = self.step / (2 * math.pi) * self.sums
            if self.jump >= 0:
                k = self.jump
                j = np.arange(k - 3, k + 3)
                f = self.samples[j][None, :] * np.exp(1j * np.outer(xi, self.beta(j)))
                right = -2 * f[:, 3] + 3 * f[:, 4] - f[:, 5]
                left = 2 * f[:, 2] - 3 * f[:, 1] + f[:, 0]
                out = out + self.step / (24 * 2 * math.pi) * (left - right)
            owner.timers["sums"] += time.perf_counter() - t0
            return out

    LAGUERRE = np.polynomial.laguerre.laggauss(24)
    LEGENDRE = np.polynomial.legendre.leggauss(24)

    @classmethod
    def power_tail(cls, p, v):
        """J(p, v) = int_1^inf t^-p exp(i v t) dt for an array v (the engine's four branches)."""
        v = np.asarray(v, dtype=float)
        out = np.empty(v.shape, dtype=complex)
        a = np.abs(v)
        sgn = np.where(v >= 0, 1.0, -1.0)
        zero = v == 0
        out[zero] = 1 / (p - 1)
        big = a >= 40
        if np.any(big):
            vb = v[big]
            term, total = np.ones_like(vb, dtype=complex), np.zeros_like(vb, dtype=complex)
            for k in range(12):
                total += term
                term = term * (p + k) / (1j * vb)
            out[big] = 1j / vb * np.exp(1j * vb) * total
        mid = (a >= 4) & ~big
        x, w = cls.LAGUERRE
        if np.any(mid):
            vm, am, sm = v[mid], a[mid], sgn[mid]
            q = (w[None, :] * (1 + 1j * sm[:, None] * x[None, :] / am[:, None]) ** (-p)).sum(axis=1)
            out[mid] = 1j * sm / am * np.exp(1j * vm) * q
        small = (a < 4) & ~zero
        if np.any(small):
            vs, as_, ss = v[small], a[small], sgn[small]
            T = 4 / as_
            half = 0.5 * np.log(T)
            xg, wg = cls.LEGENDRE
            t = np.exp(half[:, None] * (1 + xg[None, :]))
            near = (wg[None, :] * t ** (1 - p) * np.exp(1j * vs[:, None] * t)).sum(axis=1)
            out[small] = half * near + T ** (1 - p) * cls.power_tail(p, 4 * ss)
        return out

    def tail(self, rule, xi, jump, jump_on):
        """The modelled tail at the points and its error (max over the points)."""
        n = rule.size
        total = np.zeros(xi.size, dtype=complex)
        error = np.zeros(xi.size)
        decaying = True
        for end, half, quarter, direction in ((0, n // 4, 3 * n // 8, -1.0), (n - 1, 3 * n // 4, 5 * n // 8, 1.0)):
            b0, b1, b2 = (abs(rule.beta(j)) for j in (end, half, quarter))
            F0, F1, F2 = rule.samples[end], rule.samples[half], rule.samples[quarter]
            if F0 == 0:
                continue
            p_last = math.log(abs(F1) / abs(F0)) / math.log(b0 / b1)
            p_prev = math.log(abs(F2) / abs(F1)) / math.log(b1 / b2)
            decaying = decaying and p_last > 1.5 and p_prev > 1.5
            mismatch = abs(F1 / (F0 * (b1 / b0) ** (-p_last)) - 1)
            past = jump_on and (jump < rule.beta(0) if direction < 0 else jump > rule.beta(n - 1))
            edge = b0 + 0.5 * rule.step

            def side(p):
                return F0 * (b0 / edge) ** p * edge * self.power_tail(p, direction * edge * xi) / (2 * math.pi)

            last = side(max(p_last, 1.5))
            total += last
            error += 2 * np.abs(last - side(max(p_prev, 1.5))) + np.abs(last) * (mismatch + (1.0 if past else 0.0))
        return total, (error.max() if decaying else math.inf)

    def rail_receptance(self, Omega, speed, xi, tolerance):
        xs = np.concatenate([[0.0], xi])
        jump = Omega / speed if speed > 0 else 0.0
        jump_on = self.hysteretic and speed > 0
        beta_s = self.characteristic_wavenumber(Omega, speed)
        step = math.pi / (2 * (np.abs(xi).max() + 16 * math.pi / beta_s))
        size = 16
        while size < 2 * 8 * beta_s / step:
            size *= 2
        fine = self.Rule(self, Omega, speed, step, size, jump, jump_on)
        coarse = self.Rule(self, Omega, speed, 2 * step, size // 2, jump, jump_on)
        while True:
            tail_f, range_error = self.tail(fine, xs, jump, jump_on)
            tail_c, _ = self.tail(coarse, xs, jump, jump_on)
            wf, wc = fine.values(self, xs) + tail_f, coarse.values(self, xs) + tail_c
            scale = np.abs(wf).max()
            step_error = np.abs(wf - wc).max()
            target = 0.5 * tolerance * scale
            if (range_error <= target and step_error <= target) or 2 * fine.size > MAX_SIZE:
                return wf[1:], fine.size
            if range_error > target:
                fine.double_range(self, Omega, speed, jump, jump_on)
                coarse.double_range(self, Omega, speed, jump, jump_on)
            else:
                coarse = fine
                fine = self.Rule(self, Omega, speed, coarse.step / 2, coarse.size * 2, jump, jump_on)


def best_of(fn, repeats):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def near_real_pole():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from reference_quadrature import rail_receptance_reference

    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_slab"), rv.presets.ground("sheng2004")))
    tg, x = model.track_ground, model._distances
    tolerance = model.tolerance
    ahead, behind, under = np.argmax(x), np.argmin(x), np.argmin(np.abs(x))
    print(f"\n3. slab track on the Table 2 ground, Mk 3 distances (to 18.6 m), tolerance {tolerance:g}")
    tg.rail_receptance(79.9, 25.0, x, tolerance=tolerance)  # the k_G table's blocks, untimed

    def row(f, c, guesses, show=True):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            t0 = time.perf_counter()
            r = tg.rail_receptance([f], c, x, tolerance=tolerance, full_output=True)
            t = time.perf_counter() - t0
            forces = model.wheel_rail_response([f], c, roughness_amplitude=1.0).force[0]
        ref, _, poles, _ = rail_receptance_reference(tg, f, c, x, guesses)
        original = model.rail_receptance_table
        model.rail_receptance_table = lambda frequency, speed, threads=1: ref[None, :]
        ref_forces = model.wheel_rail_response([f], c, roughness_amplitude=1.0).force[0]
        model.rail_receptance_table = original
        w = r.values[0]
        error = np.abs(w - ref).max() / abs(ref[under])
        force = np.abs(forces - ref_forces).max() / np.abs(ref_forces).max()
        if show:
            print(f"   {f:8.4f} {c:4.0f} {poles[0].imag:+9.1e} {abs(w[ahead]):10.3e} {abs(w[behind]):10.3e} "
                  f"{int(r.grid_size[0]):8d} {'yes' if r.converged[0] else 'NO ':>4s} {t * 1e3:8.1f} {error:9.1e} "
                  f"{force:9.1e}{'  ConvergenceWarning' if caught else ''}")
        return int(r.grid_size[0]), t, error, force, bool(r.converged[0])

    print("   f [Hz]    c   Im b_p     |w(+18.6)| |w(-18.6)|        N conv    t [ms] err/|w(0)| dP/max|P|")
    for f in (79.7, 79.8, 79.85, 79.875, 79.89, 79.894, 79.8942, 79.8945, 79.9, 79.925, 79.95, 80.0, 80.1):
        row(f, 25.0, [-1.7108])
    rows = [row(f, 25.0, [-1.7108, 1.7108], show=False) for f in np.arange(70.0, 90.01, 0.5)]
    n, t, e, p, ok = (np.array(v) for v in zip(*rows))
    print(f"   70-90 Hz every 0.5 Hz, 25 m/s: N {n.min()}-{n.max()}, total {t.sum():.2f} s, all converged: {ok.all()}, "
          f"max error {e.max():.1e} of |w(0)|, max force difference {p.max():.1e}")
    for c, f_star, guess in ((60.0, 70.3643, -1.7108), (83.0, 64.1017, -1.7108), (83.0, 109.3009, 1.7108)):
        for f in (f_star - 0.05, f_star - 1e-4, f_star + 1e-4, f_star + 0.05):
            row(f, c, [guess])


# ----------------------------------------------------------------------------- many distances
MANY_CASE = r'''
import json, os, sys, time, warnings
os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
os.environ["OPENBLAS_NUM_THREADS"] = os.environ["OMP_NUM_THREADS"] = "1"
what, coaches, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
import numpy as np
import railvib as rv
warnings.simplefilter("ignore")
m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")] * coaches),
                  rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
out = {"distances": int(m._distances.size)}
if what == "table":
    f = np.geomspace(0.5, 400.0, 112)
    m.rail_receptance_table(f, 60.0)  # builds the k_G table blocks
    start = time.perf_counter()
    values = m.rail_receptance_table(f, 60.0)
    out["seconds"] = time.perf_counter() - start
    np.save(path, values)
    grids = m.track_ground.rail_receptance(f, 60.0, m._distances, tolerance=m.tolerance, full_output=True)
    np.save(path.replace(".npy", "-grids.npy"), np.stack([grids.wavenumber_step, grids.grid_size.astype(float)]))
else:
    def predict(**options):
        return m.predict(speed=60.0, distances=[5.0, 10.0, 20.0], roughness=rv.roughness.preset("combined_default"),
                         bands=rv.ThirdOctaveBands(1.0, 100.0), threads=1, **options)
    predict()
    start = time.perf_counter()
    p, timing = predict(return_timing=True)
    out["seconds"] = time.perf_counter() - start
    out["timing"] = {k: v for k, v in timing.items() if isinstance(v, float)}
    np.save(path, np.stack([p.level_total, p.level_quasistatic, p.level_dynamic]))
print("RESULT " + json.dumps(out))
'''


def many_distances(before: str | None, rounds: int) -> None:
    """Workload 4: the rail receptance table and the prediction of long trains, side by side."""
    pythons = {"before": before, "this": sys.executable} if before else {"this": sys.executable}
    folder = tempfile.mkdtemp(prefix="railvib-many-")
    env = dict(os.environ, RAILVIB_CACHE_DIR=os.path.join(folder, "cache"))
    load = lambda: open("/proc/loadavg").read().split()[0]  # noqa: E731
    print(f"load average (1 min) at start: {load()}")
    best: dict = {}
    cases = [(what, coaches) for coaches in (10, 30) for what in ("table", "predict")]
    for _ in range(rounds):
        for what, coaches in cases:
            for name, python in pythons.items():
                path = os.path.join(folder, f"{name}-{what}-{coaches}.npy")
                done = subprocess.run([python, "-c", MANY_CASE, what, str(coaches), path], capture_output=True,
                                      text=True, env=env)
                if done.returncode != 0:
                    raise RuntimeError(f"{name} ({python}), {what}, {coaches} coaches:\n{done.stderr[-3000:]}")
                result = json.loads([x for x in done.stdout.splitlines() if x.startswith("RESULT ")][-1][7:])
                key = (name, what, coaches)
                if key not in best or result["seconds"] < best[key]["seconds"]:
                    best[key] = result
    print(f"load average (1 min) at end: {load()}\n")
    names = list(pythons)
    for what, coaches in cases:
        times = [best[(n, what, coaches)]["seconds"] for n in names]
        label = f"{coaches} coaches ({best[(names[-1], what, coaches)]['distances']} distances), {what}"
        text = f"{label:46s}" + "".join(f"{n} {t:7.3f} s   " for n, t in zip(names, times))
        if before:
            a, b = (np.load(os.path.join(folder, f"{n}-{what}-{coaches}.npy")) for n in names)
            difference = (f"max |dw| / max |w| {np.abs(a - b).max() / np.abs(a).max():.1e}" if what == "table"
                          else f"max |dL| {np.abs(a - b).max():.1e} dB")
            if what == "table":
                ga, gb = (np.load(os.path.join(folder, f"{n}-{what}-{coaches}-grids.npy")) for n in names)
                difference += f", grids {'identical' if np.array_equal(ga, gb) else 'DIFFERENT'}"
            text += f"ratio {times[0] / times[-1]:5.2f}x   {difference}"
        print(text)
        if what == "predict":
            for n in names:
                timing = best[(n, what, coaches)]["timing"]
                print(f"    {n}: " + ", ".join(f"{k} {v:.3f}" for k, v in timing.items()))



def main():
    if "--many-distances" in sys.argv[1:]:
        args = sys.argv[1:]
        before = args[args.index("--before") + 1] if "--before" in args else None
        rounds = int(args[args.index("--rounds") + 1]) if "--rounds" in args else 2
        many_distances(before, rounds)
        return
    if "--pole-only" in sys.argv[1:]:
        near_real_pole()
        return
    tg = rv.TrackGround(TRACK, GROUND)
    ref = NumpyMovingLoad(TRACK, GROUND)
    omega = 2 * math.pi * FREQUENCY
    print(f"moving-load rail receptances: {TRACK.__class__.__name__} (Table 3) on a Winkler bed "
          f"k = {GROUND.stiffness:g} N/m^2, c = {GROUND.damping:g} N s/m^2; speed {SPEED} m/s; "
          f"Mk 3 contacts {CONTACTS.tolist()} m -> {OFFSETS.size} distinct offsets; tolerance {TOLERANCE:g}")

    # 1. one line
    t_cpp, res = best_of(lambda: tg.rail_receptance(FREQUENCY, SPEED, OFFSETS, full_output=True), 20)
    t_np, (w_np, n_np) = best_of(lambda: ref.rail_receptance(omega, SPEED, OFFSETS, TOLERANCE), 5)
    agree = np.abs(res.values - w_np).max() / np.abs(res.values).max()
    print(f"\n1. one line, f = {FREQUENCY} Hz: grid N = {int(res.grid_size)} (numpy: {n_np}), "
          f"max |w_cpp - w_numpy| / max |w| = {agree:.1e}")
    print(f"   C++ {t_cpp * 1e3:8.2f} ms   numpy {t_np * 1e3:8.2f} ms   ratio {t_np / t_cpp:6.1f}x")

    # Where the time goes, C++: the integrand over the final grid (fine + coarse samples) and
    # one fixed-grid pass (integrand + sums at the final grid, no adaptation).
    N = int(res.grid_size)
    beta = (np.arange(N + N // 2) - 0.75 * N) * float(res.wavenumber_step)
    w = omega - beta * SPEED
    t_int, _ = best_of(lambda: tg._engine.condense(beta=beta, omega=w), 20)
    grid = rv.WavenumberGrid(float(res.wavenumber_step), N)
    t_pass, _ = best_of(lambda: tg.rail_receptance(FREQUENCY, SPEED, OFFSETS, grid=grid), 20)
    print(f"   C++: integrand at the final grid's {N + N // 2} samples {t_int * 1e3:.2f} ms, one fixed-grid pass "
          f"{t_pass * 1e3:.2f} ms (sums {max(t_pass - t_int, 0) * 1e3:.2f} ms), adaptation "
          f"{max(t_cpp - t_pass, 0) * 1e3:.2f} ms")
    ref.timers = {"integrand": 0.0, "sums": 0.0}
    ref.rail_receptance(omega, SPEED, OFFSETS, TOLERANCE)
    print(f"   numpy (one run): integrand {ref.timers['integrand'] * 1e3:.2f} ms, sums {ref.timers['sums'] * 1e3:.2f} ms")

    # 2. 400 frequencies
    t_cpp, res = best_of(lambda: tg.rail_receptance(FREQUENCIES, SPEED, OFFSETS, full_output=True), 3)
    ref.timers = {"integrand": 0.0, "sums": 0.0}

    def numpy_all():
        return np.array([ref.rail_receptance(2 * math.pi * f, SPEED, OFFSETS, TOLERANCE)[0] for f in FREQUENCIES])

    t_np, w_np = best_of(numpy_all, 1)
    agree = np.abs(res.values - w_np).max() / np.abs(res.values).max()
    sizes = res.grid_size
    print(f"\n2. {FREQUENCIES.size} frequencies {FREQUENCIES[0]:g}-{FREQUENCIES[-1]:g} Hz: grid N from "
          f"{int(sizes.min())} to {int(sizes.max())} (median {int(np.median(sizes))}), agreement {agree:.1e}")
    print(f"   C++ {t_cpp:8.3f} s    numpy {t_np:8.3f} s    ratio {t_np / t_cpp:6.1f}x   "
          f"({t_cpp / FREQUENCIES.size * 1e3:.2f} ms and {t_np / FREQUENCIES.size * 1e3:.1f} ms per frequency)")
    print(f"   numpy: integrand {ref.timers['integrand']:.2f} s, sums {ref.timers['sums']:.2f} s")

    near_real_pole()


if __name__ == "__main__":
    main()
