"""Independent reference solutions for the tests, in arbitrary precision (mpmath).

These use the textbook formulations that railvib's engine deliberately avoids (they lose
precision in double arithmetic), evaluated with 60 significant digits so that their own
cancellation is harmless:

- :func:`lamb_compliance`: the closed form of the vertical surface compliance of a
  homogeneous half-space, G = k_S^2 alpha / (mu (4 kappa^2 alpha nu - (2 kappa^2 - k_S^2)^2)).
- :func:`layered_compliance`: Haskell-style potentials (down- and up-going P and S waves
  in each layer), the 4x4 layer stiffness K = T D^{-1} and the same condensation to the
  surface, all in mpmath.
"""

from __future__ import annotations

import mpmath as mp

DIGITS = 60


def _material(young, poisson, density, loss, omega):
    sgn = 1 if omega > 0 else (-1 if omega < 0 else 0)
    mu = mp.mpf(young) / (2 * (1 + mp.mpf(poisson))) * (1 + 1j * mp.mpf(loss) * sgn)
    q = (1 - 2 * mp.mpf(poisson)) / (2 * (1 - mp.mpf(poisson)))
    ks2 = mp.mpf(density) * mp.mpf(omega) ** 2 / mu
    return mu, q, ks2


def _root(z, omega):
    r = mp.sqrt(z)
    if mp.re(r) < 0:
        r = -r
    if mp.re(r) == 0:
        r = mp.mpc(0, abs(mp.im(r)) * (-1 if omega < 0 else 1))
    return r


def lamb_compliance(kappa, omega, young, poisson, density, loss) -> complex:
    """G(kappa [rad/m], omega [rad/s]) of a homogeneous half-space [m^3/N]."""
    with mp.workdps(DIGITS):
        kappa, omega = mp.mpf(kappa), mp.mpf(omega)
        mu, q, ks2 = _material(young, poisson, density, loss, omega)
        if omega == 0:
            return complex((1 - mp.mpf(poisson)) / (mp.re(mu) * kappa))
        alpha = _root(kappa ** 2 - q * ks2, omega)
        nu = _root(kappa ** 2 - ks2, omega)
        rayleigh = 4 * kappa ** 2 * alpha * nu - (2 * kappa ** 2 - ks2) ** 2
        return complex(ks2 * alpha / (mu * rayleigh))


def _waves(kappa, alpha, nu, mu, zeta):
    """State (U, W, T_x, T_z) of down-going P, S and up-going P, S at their own origin."""
    return (
        [kappa, -alpha, -2 * mu * kappa * alpha, mu * zeta],
        [nu, -kappa, -mu * zeta, 2 * mu * kappa * nu],
        [kappa, alpha, 2 * mu * kappa * alpha, mu * zeta],
        [nu, kappa, mu * zeta, 2 * mu * kappa * nu],
    )


def _layer_stiffness(h, kappa, omega, material):
    mu, q, ks2 = _material(*material, omega)
    alpha, nu = _root(kappa ** 2 - q * ks2, omega), _root(kappa ** 2 - ks2, omega)
    zeta = 2 * kappa ** 2 - ks2
    pd, sd, pu, su = _waves(kappa, alpha, nu, mu, zeta)
    ea, eb = mp.exp(-alpha * h), mp.exp(-nu * h)
    # columns: (value at top, value at bottom)
    columns = [([*pd], [v * ea for v in pd]), ([*sd], [v * eb for v in sd]),
               ([v * ea for v in pu], [*pu]), ([v * eb for v in su], [*su])]
    D = mp.matrix(4, 4)
    T = mp.matrix(4, 4)
    for j, (top, bottom) in enumerate(columns):
        D[0, j], D[1, j], D[2, j], D[3, j] = top[0], top[1], bottom[0], bottom[1]
        T[0, j], T[1, j], T[2, j], T[3, j] = -top[2], -top[3], bottom[2], bottom[3]
    return T * mp.inverse(D)


def _halfspace_stiffness(kappa, omega, material):
    mu, q, ks2 = _material(*material, omega)
    alpha, nu = _root(kappa ** 2 - q * ks2, omega), _root(kappa ** 2 - ks2, omega)
    zeta = 2 * kappa ** 2 - ks2
    pd, sd, _, _ = _waves(kappa, alpha, nu, mu, zeta)
    D = mp.matrix([[pd[0], sd[0]], [pd[1], sd[1]]])
    T = mp.matrix([[pd[2], sd[2]], [pd[3], sd[3]]])
    return -T * mp.inverse(D)


def layered_compliance(kappa, omega, layers, halfspace) -> complex:
    """G of layers [(thickness, E, nu, rho, eta), ...] over halfspace (E, nu, rho, eta) or
    a rigid base (None). Not for omega = 0 (the textbook basis is singular there)."""
    with mp.workdps(DIGITS):
        kappa, omega = mp.mpf(kappa), mp.mpf(omega)
        below = None if halfspace is None else _halfspace_stiffness(kappa, omega, halfspace)
        for h, *material in reversed(layers):
            K = _layer_stiffness(mp.mpf(h), kappa, omega, material)
            K11, K12 = K[0:2, 0:2], K[0:2, 2:4]
            K21, K22 = K[2:4, 0:2], K[2:4, 2:4]
            below = K11 if below is None else K11 - K12 * mp.inverse(K22 + below) * K21
        return complex(mp.inverse(below)[1, 1])


def fryba_moving_constant_load(xi, speed, bending_stiffness, mass, stiffness, damping):
    """Deflection [m/N] of an infinite Euler beam on a viscously damped Winkler bed under a unit
    constant load moving at ``speed``, in the moving frame xi = x - c t (Fryba, "Vibration of
    solids and structures under moving loads", 1972/1999, Ch. 9: the same solution in
    dimensionless form): :func:`moving_harmonic_load_on_winkler_beam` at Omega = 0."""
    return moving_harmonic_load_on_winkler_beam(xi, 0.0, speed, bending_stiffness, mass, stiffness, damping)


def moving_harmonic_load_on_winkler_beam(xi, Omega, speed, bending_stiffness, mass, stiffness, damping):
    """Deflection [m/N] of an infinite Euler beam on a viscously damped Winkler bed under a unit
    load exp(i Omega t) moving at ``speed``, in the moving frame xi = x - c t.

    EI w'''' + m w.. + c_d w. + k w = exp(i Omega t) delta(x - c t). The moving frame's
    wavenumber beta is at omega = Omega - beta c in the fixed frame, so the transform gives
    P(beta) w~ = 1 with P = EI beta^4 - m (Omega - beta c)^2 + i c_d (Omega - beta c) + k, and
    w(xi) = (1/2pi) int exp(i beta xi) / P d beta closes by residues: xi >= 0 over the roots in
    the upper half-plane, i sum exp(i r xi)/P'(r); xi < 0 the lower, -i sum. Roots by numpy
    (companion matrix) in double precision: ~1e-14 relative.
    """
    import numpy as np

    EI, m, k, cd, c, W = bending_stiffness, mass, stiffness, damping, speed, Omega
    # P in powers of beta: EI b^4 - m c^2 b^2 + (2 m W c - i c_d c) b + (k - m W^2 + i c_d W)
    coefficients = [EI, 0.0, -m * c * c, 2 * m * W * c - 1j * cd * c, k - m * W * W + 1j * cd * W]
    roots = np.roots(coefficients)
    dP = 4 * EI * roots**3 - 2 * m * c * c * roots + coefficients[3]
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    out = np.zeros(xi.shape, dtype=complex)
    for r, d in zip(roots, dP):
        upper = r.imag > 0
        term = np.exp(1j * r * xi) / d
        out += np.where(xi >= 0, 1j * term * upper, -1j * term * (not upper))
    return out


def winkler_beam_static_deflection(bending_stiffness, stiffness):
    """Static deflection [m/N] under a unit point load on an infinite beam on a Winkler bed:
    w(0) = lambda / (2 k), lambda = (k / 4 EI)^(1/4) (Hetenyi 1946)."""
    lam = (stiffness / (4.0 * bending_stiffness)) ** 0.25
    return lam / (2.0 * stiffness)
