"""Benchmark: surface compliance G(kappa, omega) evaluations per second.

railvib's C++ engine (one core) against a plain vectorised-numpy implementation of the same
stiffness-matrix method, written here as the baseline (textbook travelling-wave basis,
batched 4x4 solves, the same bottom-up condensation), side by side in one run on the same
points. Prints evaluations per second, the ratio, and the baseline's accuracy against
railvib (the baseline loses digits where the textbook basis degenerates).

Run: .venv/bin/python bench/bench_ground.py
"""

from __future__ import annotations

import time

import numpy as np

import railvib as rv


def baseline_compliance(layers, halfspace, kappa, omega):
    """Vectorised numpy stiffness-matrix method; layers [(h, E, nu, rho, eta)], halfspace (E, nu, rho, eta)."""
    kappa = kappa.astype(complex)

    def material(E, nu, rho, eta):
        mu = E / (2 * (1 + nu)) * (1 + 1j * eta * np.sign(omega))
        q = (1 - 2 * nu) / (2 * (1 - nu))
        ks2 = rho * omega ** 2 / mu
        alpha = np.sqrt(kappa ** 2 - q * ks2)
        nu_ = np.sqrt(kappa ** 2 - ks2)
        alpha = np.where(alpha.real < 0, -alpha, alpha)
        nu_ = np.where(nu_.real < 0, -nu_, nu_)
        zeta = 2 * kappa ** 2 - ks2
        pd = np.stack([kappa, -alpha, -2 * mu * kappa * alpha, mu * zeta], -1)
        sd = np.stack([nu_, -kappa, -mu * zeta, 2 * mu * kappa * nu_], -1)
        pu = np.stack([kappa, alpha, 2 * mu * kappa * alpha, mu * zeta], -1)
        su = np.stack([nu_, kappa, mu * zeta, 2 * mu * kappa * nu_], -1)
        return alpha, nu_, pd, sd, pu, su

    E, nu, rho, eta = halfspace
    _, _, pd, sd, _, _ = material(E, nu, rho, eta)
    D = np.stack([pd[:, :2], sd[:, :2]], -1)
    T = np.stack([pd[:, 2:], sd[:, 2:]], -1)
    below = -np.swapaxes(np.linalg.solve(np.swapaxes(D, 1, 2), np.swapaxes(T, 1, 2)), 1, 2)
    for h, E, nu, rho, eta in reversed(layers):
        alpha, nu_, pd, sd, pu, su = material(E, nu, rho, eta)
        ea, eb = np.exp(-alpha * h)[:, None], np.exp(-nu_ * h)[:, None]
        tops = [pd, sd, pu * ea, su * eb]
        bottoms = [pd * ea, sd * eb, pu, su]
        disp = np.stack([np.concatenate([t[:, :2], b[:, :2]], -1) for t, b in zip(tops, bottoms)], -1)
        force = np.stack([np.concatenate([-t[:, 2:], b[:, 2:]], -1) for t, b in zip(tops, bottoms)], -1)
        K = np.swapaxes(np.linalg.solve(np.swapaxes(disp, 1, 2), np.swapaxes(force, 1, 2)), 1, 2)
        K11, K12, K21, K22 = K[:, :2, :2], K[:, :2, 2:], K[:, 2:, :2], K[:, 2:, 2:]
        below = K11 - K12 @ np.linalg.solve(K22 + below, K21)
    return np.linalg.inv(below)[:, 1, 1]


def best_of(fn, repeats=7):
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def profile(name, ground, layers, halfspace, n=200_000, table=False):
    """Random (kappa, f) pairs, or (table=True) kappa-tables of 1000 points at n/1000 frequencies."""
    rng = np.random.default_rng(1)
    kappa = 10 ** rng.uniform(-2, 2, n)         # 0.01 .. 100 rad/m
    if table:
        frequency = np.repeat(rng.uniform(0.5, 200.0, n // 1000), 1000)
        name += " [kappa-tables]"
    else:
        frequency = rng.uniform(0.5, 200.0, n)  # Hz
    omega = 2 * np.pi * frequency
    engine = ground._engine
    t_rv = best_of(lambda: engine.surface_compliance(kappa, omega))
    t_np = best_of(lambda: baseline_compliance(layers, halfspace, kappa, omega), repeats=3)
    G = engine.surface_compliance(kappa, omega)
    Gb = baseline_compliance(layers, halfspace, kappa, omega)
    err = np.abs(Gb - G) / np.abs(G)
    print(f"{name:28s} railvib {n / t_rv / 1e6:7.2f} M eval/s   numpy {n / t_np / 1e6:7.3f} M eval/s"
          f"   ratio {t_np / t_rv:6.1f}x   baseline rel. diff median {np.median(err):.1e} max {err.max():.1e}")


def main():
    print(__doc__.splitlines()[1])
    table2 = rv.presets.ground("sheng2004")
    table2_layers, table2_half = [(2.0, 30e6, 0.47, 1550.0, 0.1)], (360e6, 0.49, 2000.0, 0.1)
    profile("Table 2 (1 layer + half)", table2, table2_layers, table2_half)
    profile("Table 2 (1 layer + half)", table2, table2_layers, table2_half, table=True)
    rng = np.random.default_rng(7)
    ten = [(float(h), float(E), float(nu), 1800.0, 0.05) for h, E, nu in
           zip(rng.uniform(0.5, 3, 10), np.linspace(40e6, 400e6, 10), rng.uniform(0.25, 0.45, 10))]
    ground = rv.LayeredGround([rv.Layer(*p) for p in ten], rv.HalfSpace(1e9, 0.3, 2200.0, 0.03))
    profile("10 layers + half-space", ground, ten, (1e9, 0.3, 2200.0, 0.03), n=50_000)
    profile("10 layers + half-space", ground, ten, (1e9, 0.3, 2200.0, 0.03), n=50_000, table=True)


if __name__ == "__main__":
    main()
