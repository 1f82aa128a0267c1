"""Benchmark: H(beta, y, omega) and k_G(beta, omega) for 2048 wavenumbers at one frequency.

Table 2 ground of Sheng et al. (2004) (preset "sheng2004"), contact half-width b = 1.35 m,
f = 16 Hz (just above the layer's cut-on), offsets y = 0 (k_G) and y = 0, 5, 20, 100 m (H).
Compared, in the same run, with a plain scipy implementation of the same integral:
scipy.integrate.quad with the cos weight (QUADPACK QAWO) on [0, 40] rad/m and the Fourier
tail on [40, inf) (QAWF), real and imaginary parts separately, G from the same railvib engine,
same relative tolerance. The plain version is timed on a subset of the wavenumbers and its
time scaled to 2048 (it is linear in their number); its values are compared with railvib's.

Run: .venv/bin/python bench/bench_strip_load.py  (or `make bench`).
"""

from __future__ import annotations

import math
import platform
import time

import numpy as np
from scipy.integrate import quad

import railvib as rv
from railvib import _core

N_BETA = 2048
FREQUENCY = 16.0
HALF_WIDTH = 1.35
OFFSETS = [0.0, 5.0, 20.0, 100.0]
TOLERANCE = 1e-8
N_PLAIN = 12  # wavenumbers for the plain scipy version


def plain_scipy(ground, beta, y, frequency, b, tolerance, gamma0=40.0):
    """(1/pi) int_0^inf G(sqrt(beta^2+gamma^2)) sinc(gamma b) cos(gamma y) d gamma by scipy quad."""
    G = lambda g: complex(ground.surface_compliance(math.hypot(beta, g), frequency))
    scale = abs(G(0.0))
    total = 0.0
    for part, unit in ((np.real, 1.0), (np.imag, 1j)):
        body = quad(lambda g: part(G(g)) / scale * np.sinc(g * b / np.pi), 0.0, gamma0, weight="cos", wvar=y,
                    limit=2000, epsabs=0.0, epsrel=tolerance)[0]
        tail = 0.0
        for lam in (b + y, b - y):
            if lam != 0.0:
                tail += math.copysign(1.0, lam) * quad(lambda g: part(G(g)) / scale / (2 * b * g), gamma0, np.inf,
                                                       weight="sin", wvar=abs(lam), limlst=200,
                                                       epsabs=tolerance * 1e-6)[0]
        total += unit * scale * (body + tail)
    return total / math.pi


def best_of(repeats, fn):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def main() -> None:
    ground = rv.presets.ground("sheng2004")
    omega = 2 * math.pi * FREQUENCY
    # wavenumbers of a moving-load FFT line: 0 to 2048 * 0.005 rad/m (beyond the Rayleigh region)
    beta = np.arange(N_BETA) * 0.005

    t_table, integrals = best_of(3, lambda: _core.StripLoadIntegrals(ground=ground._engine, omega=omega,
                                                                      half_width=HALF_WIDTH, tolerance=TOLERANCE))
    t_kg, kg = best_of(3, lambda: rv.track_ground_stiffness(ground, beta, FREQUENCY, half_width=HALF_WIDTH,
                                                            tolerance=TOLERANCE))
    t_h, (H, bound) = best_of(3, lambda: rv.strip_load_response(ground, beta, OFFSETS, FREQUENCY,
                                                                half_width=HALF_WIDTH, tolerance=TOLERANCE,
                                                                return_error=True))
    _, _, panels, _ = integrals.evaluate(beta=beta, offsets=np.array(OFFSETS))

    print(f"railvib strip-load integrals: Table 2 ground, b = {HALF_WIDTH} m, f = {FREQUENCY} Hz, "
          f"{N_BETA} wavenumbers 0..{beta[-1]:.2f} rad/m, tolerance {TOLERANCE:g}")
    print(f"  machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, one thread")
    print(f"  kappa-table of G: {integrals.table_panels} panels, {integrals.table_evaluations} evaluations of G, "
          f"measured relative error {integrals.table_relative_error:.1e}, built in {t_table * 1e3:.1f} ms")
    print(f"  k_G (y = 0) for {N_BETA} wavenumbers:          {t_kg * 1e3:8.1f} ms  "
          f"({t_kg / N_BETA * 1e6:.1f} us per wavenumber, table included)")
    print(f"  H at y = {OFFSETS} m for {N_BETA} wavenumbers: {t_h * 1e3:8.1f} ms  "
          f"({t_h / N_BETA * 1e6:.1f} us per wavenumber); gamma panels per wavenumber: "
          f"mean {panels.mean():.0f}, max {panels.max()}")
    meaningful = np.abs(H) > 1e-3 * np.abs(H[:, :1])
    ratio = bound[meaningful] / np.abs(H[meaningful])
    print(f"  error bound / |H| where |H| > 1e-3 |H(y=0)|: median {np.median(ratio):.1e}, max {ratio.max():.1e}")

    subset = np.linspace(0, N_BETA - 1, N_PLAIN).astype(int)
    start = time.perf_counter()
    plain = np.array([[plain_scipy(ground, beta[i], y, FREQUENCY, HALF_WIDTH, TOLERANCE) for y in OFFSETS]
                      for i in subset])
    t_plain = (time.perf_counter() - start) / N_PLAIN * N_BETA
    t_plain_k = 0.0
    start = time.perf_counter()
    for i in subset[: N_PLAIN // 2]:
        plain_scipy(ground, beta[i], 0.0, FREQUENCY, HALF_WIDTH, TOLERANCE)
    t_plain_k = (time.perf_counter() - start) / (N_PLAIN // 2) * N_BETA
    difference = np.abs(plain - H[subset])
    ok = np.abs(H[subset]) > 1e-4 * np.abs(H[subset, :1])
    print(f"  plain scipy quad (QAWO + QAWF), timed on {N_PLAIN} wavenumbers, scaled to {N_BETA}:")
    print(f"    k_G: {t_plain_k:8.1f} s   -> railvib is {t_plain_k / t_kg:7.0f} x faster")
    print(f"    H at 4 offsets: {t_plain:8.1f} s   -> railvib is {t_plain / t_h:7.0f} x faster")
    print(f"    max |plain - railvib| / |H| where |H| > 1e-4 |H(y=0)|: {np.max(difference[ok] / np.abs(H[subset][ok])):.1e}")


if __name__ == "__main__":
    main()
