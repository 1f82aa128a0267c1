"""Independent references for the moving-load wavenumber integrals (docs/model.md, section 7).

The engine integrates w(xi) = (1/2pi) int exp(i beta xi) F(beta) d beta on a uniform grid with
corrections (cpp/include/railvib/moving_load/moving_load_fft.hpp). The references here share
nothing with it but the integrand:

- ``adaptive_integral``: global adaptive Gauss-Legendre on panels (20 against 10 nodes per
  panel, the worst tenth of the panels halved each round), with panel edges where the
  integrand is not smooth (beta = Omega/c, where sgn(omega) switches the hysteretic damping)
  and panels graded geometrically towards a near-real pole, so that no step needs to be
  chosen in advance;
- ``locate_zero``: a zero of K(beta) (the integrand's denominator, K_R along the load's line)
  from a Chebyshev interpolant of K on a small real window, continued to the complex zero
  (numpy's chebfit and chebroots), with the residue 1/K'(beta_p).
"""

from __future__ import annotations

import numpy as np

_X20, _W20 = np.polynomial.legendre.leggauss(20)
_X10, _W10 = np.polynomial.legendre.leggauss(10)


def adaptive_integral(F, xi, edges, target, max_panels=100000):
    """(1/2pi) int exp(i beta xi) F(beta) d beta over [edges[0], edges[-1]] for every xi.

    F: vectorised integrand of beta [rad/m]; edges: initial panel edges (sorted); target:
    absolute error wanted, the sum over panels of max_xi |I_20 - I_10| (the 10-node value's
    error, so the 20-node sum returned is far better). Returns (values, error, panels).
    """
    xi = np.atleast_1d(np.asarray(xi, dtype=float))

    def integrate(a, b):
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        nodes20 = mid[:, None] + half[:, None] * _X20
        nodes10 = mid[:, None] + half[:, None] * _X10
        f = F(np.concatenate([nodes20.ravel(), nodes10.ravel()]))
        f20, f10 = f[:nodes20.size].reshape(nodes20.shape), f[nodes20.size:].reshape(nodes10.shape)
        i20 = np.einsum("pk,pkx->px", half[:, None] * _W20 * f20, np.exp(1j * nodes20[:, :, None] * xi))
        i10 = np.einsum("pk,pkx->px", half[:, None] * _W10 * f10, np.exp(1j * nodes10[:, :, None] * xi))
        return i20 / (2 * np.pi), np.abs(i20 - i10).max(axis=1) / (2 * np.pi)

    edges = np.unique(np.asarray(edges, dtype=float))
    a, b = edges[:-1], edges[1:]
    values, errors = integrate(a, b)
    while errors.sum() > target and a.size < max_panels:
        order = np.argsort(-errors)
        worst, keep = order[:max(1, a.size // 10)], order[max(1, a.size // 10):]
        mid = 0.5 * (a[worst] + b[worst])
        new_a, new_b = np.concatenate([a[worst], mid]), np.concatenate([mid, b[worst]])
        new_values, new_errors = integrate(new_a, new_b)
        a, b = np.concatenate([a[keep], new_a]), np.concatenate([b[keep], new_b])
        values = np.concatenate([values[keep], new_values])
        errors = np.concatenate([errors[keep], new_errors])
    return values.sum(axis=0), float(errors.sum()), a.size


def graded_edges(center, width, reach, ratio=2.0):
    """Panel edges at center +- width * ratio^k up to reach (and center itself)."""
    d = width * ratio ** np.arange(int(np.ceil(np.log(reach / width) / np.log(ratio))) + 1)
    return np.concatenate([center - d[::-1], [center], center + d])


def locate_zero(K, center, half_width=2e-3, points=16, passes=3):
    """(beta_p, 1/K'(beta_p)): the zero of K nearest to the real wavenumber ``center`` [rad/m],
    from Chebyshev interpolants of K on [Re beta_p - half_width, Re beta_p + half_width],
    re-centred ``passes`` times."""
    x = np.cos(np.pi * (np.arange(points) + 0.5) / points)
    for _ in range(passes):
        k = K(center + half_width * x)
        coefficients = (np.polynomial.chebyshev.chebfit(x, k.real, points - 1)
                        + 1j * np.polynomial.chebyshev.chebfit(x, k.imag, points - 1))
        roots = np.polynomial.chebyshev.chebroots(coefficients)
        t = roots[np.argmin(np.abs(roots))]
        slope = np.polynomial.chebyshev.chebval(t, np.polynomial.chebyshev.chebder(coefficients)) / half_width
        zero = center + half_width * t
        center = zero.real
    return zero, 1.0 / slope


#: Beyond this wavenumber [rad/m] the references leave the ground out: for the presets' tracks
#: the ground's share of K_R is below 1e-20 there (a slab's or sleeper's EI beta^4, or the pad
#: decoupling the rail, dwarfs k_G ~ 1e9 N/m^2).
GROUND_REACH = 90.0


def moving_rail_stiffness(track_ground, frequency, speed):
    """K(beta) = K_R(beta, Omega - beta c) [N/m^2] along a load's line (Omega = 2 pi frequency):
    through the TrackGround's own ground (its k_G table, as the engine reads it) for |beta| <=
    GROUND_REACH, the track on nothing beyond."""
    omega_load = 2 * np.pi * frequency

    def K(beta):
        beta = np.asarray(beta, dtype=float)
        omega = omega_load - beta * speed
        out = np.empty(beta.shape, dtype=complex)
        near = np.abs(beta) <= GROUND_REACH
        out[near] = track_ground.rail_stiffness(beta[near], omega[near] / (2 * np.pi))[0]
        if np.any(~near):
            out[~near] = track_ground._engine.condense_on(
                beta=np.ascontiguousarray(beta[~near]), omega=np.ascontiguousarray(omega[~near]),
                ground_stiffness=np.zeros(int(np.sum(~near)), dtype=complex))[0]
        return out
    return K


def rail_receptance_reference(track_ground, frequency, speed, x, pole_guesses=(), relative=1e-10, reach=4000.0):
    """w_R(x) [m/N] by ``adaptive_integral`` over |beta| <= reach [rad/m] (beyond, |F| <
    1/(EI beta^4) of the rail integrates to < 1e-19 m/N), edges at Omega/c, 0 and +-GROUND_REACH,
    octaves towards the ends, and panels graded towards the zeros of K located from
    ``pole_guesses`` [rad/m]. Target: ``relative`` times |w_R(0)|. Returns (values, error
    bound [m/N], poles, residues)."""
    K = moving_rail_stiffness(track_ground, frequency, speed)
    located = [locate_zero(K, guess) for guess in pole_guesses]
    edges = [np.outer([-1.0, 1.0], reach / 2.0 ** np.arange(12)).ravel(),
             [2 * np.pi * frequency / speed if speed > 0 else 0.0, 0.0, -GROUND_REACH, GROUND_REACH]]
    edges += [graded_edges(p.real, max(abs(p.imag), 1e-12) / 4, 0.5) for p, _ in located]
    edges = np.concatenate(edges)
    scale = abs(adaptive_integral(lambda b: 1 / K(b), [0.0], edges, 0.0, max_panels=4 * edges.size)[0][0])
    values, error, _ = adaptive_integral(lambda b: 1 / K(b), x, edges, relative * scale)
    return values, error, [p for p, _ in located], [r for _, r in located]
