"""The integrals across the track width against closed forms and brute-force quadrature."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import iti0k0, k0

import railvib as rv

TWO_PI = 2 * math.pi
B = 1.35  # paper's contact width 2.7 m = 2b
HALF = dict(young_modulus=360e6, poisson_ratio=0.49, density=2000.0)
MU = HALF["young_modulus"] / (2 * (1 + HALF["poisson_ratio"]))
BOUSSINESQ = (1 - HALF["poisson_ratio"]) / MU  # kappa G(kappa, 0) of the half-space [m^2/N]


def halfspace(loss=0.1):
    return rv.LayeredGround([], rv.HalfSpace(**HALF, loss_factor=loss))


def static_strip(beta, y, b):
    """Closed form of the static half-space: H = C/pi int_0^inf sinc(gamma b) cos(gamma y) / kappa
    = C/(pi 2b) int_{y-b}^{y+b} K0(beta |s|) ds (the strip average of the line-load solution
    (1 - nu)/(pi mu) K0(beta |y|)); for |y| < b by int_0^x K0 = iti0k0(x)[1], beyond by quad."""
    y = abs(y)
    if y < b:
        s = (iti0k0(beta * (b + y))[1] + iti0k0(beta * (b - y))[1]) / beta
    else:
        s = quad(lambda t: k0(beta * t), y - b, y + b, epsabs=0, epsrel=1e-13, limit=200)[0]
    return BOUSSINESQ / math.pi * s / (2 * b)


# ---------------------------------------------------------------------------------------------
# brute force: the same integral, very finely resolved, by other rules
# ---------------------------------------------------------------------------------------------

X20, W20 = np.polynomial.legendre.leggauss(20)


def brute_force(ground, beta, offsets, frequency, b, near_end, gamma0=40.0):
    """(1/pi) int_0^inf G sinc(gamma b) cos(gamma y) d gamma: composite 20-point Gauss-Legendre on
    panels of 0.001 rad/m up to near_end (the peaks and branch points) and 0.01 rad/m up to gamma0,
    then QUADPACK's QAWF on [gamma0, inf) for G / (2 b gamma) [sin((b + y) gamma) + sin((b - y) gamma)].
    QAWF's absolute tolerance must be set (its default 1.5e-8 is far above these magnitudes)."""
    edges = np.unique(np.concatenate([np.arange(0.0, near_end, 0.001), np.arange(near_end, gamma0, 0.01), [gamma0]]))
    lo, hi = edges[:-1], edges[1:]
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    g = (mid[:, None] + half[:, None] * X20[None, :]).ravel()
    w = (half[:, None] * W20[None, :]).ravel()
    G = ground.surface_compliance(np.sqrt(beta ** 2 + g ** 2), frequency)
    scale = abs(ground.surface_compliance(math.hypot(beta, gamma0), frequency)) * gamma0
    out = []
    for y in offsets:
        body = np.sum(w * G * np.sinc(g * b / np.pi) * np.cos(g * y))
        tail = 0.0
        for lam in (b + y, b - y):
            if lam == 0:
                continue
            for part, unit in ((np.real, 1.0), (np.imag, 1j)):
                f = lambda x: part(ground.surface_compliance(math.hypot(beta, x), frequency)) / scale / (2 * b * x)
                tail += math.copysign(1.0, lam) * unit * scale * quad(
                    f, gamma0, np.inf, weight="sin", wvar=abs(lam), limlst=200, epsabs=1e-16)[0]
        out.append((body + tail) / math.pi)
    return np.array(out)


# ---------------------------------------------------------------------------------------------
# static half-space: closed forms
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("beta", [0.01, 0.1, 0.5])
def test_narrow_strip_on_static_halfspace_is_the_line_load_k0(beta):
    # b -> 0: H(beta, y) = (1 - nu)/(pi mu) K0(beta |y|). With b = 1e-4 m the strip average
    # differs from K0 by (b^2/6) beta^2 K0''/K0 ~ b^2 (beta^2 + 1/y^2)/6 < 2e-9 for y >= 1;
    # 1e-7 covers that and the solver's tolerance 1e-9.
    offsets = np.array([1.0, 5.0, 20.0])
    H = rv.strip_load_response(halfspace(), [beta], offsets, 0.0, half_width=1e-4, tolerance=1e-9)[0]
    ref = BOUSSINESQ / math.pi * k0(beta * offsets)
    np.testing.assert_allclose(H.real, ref, rtol=1e-7)
    assert np.all(H.imag == 0)  # static: real moduli


@pytest.mark.parametrize("beta", [1e-6, 1e-3, 0.05, 0.5, 3.0, 300.0])
def test_static_halfspace_strip_against_closed_form_and_quad(beta):
    offsets = [0.0, 0.5, B, 5.0, 20.0]
    H, bound = rv.strip_load_response(halfspace(), [beta], offsets, 0.0, half_width=B, tolerance=1e-10,
                                      return_error=True)
    ref = np.array([static_strip(beta, y, B) for y in offsets])
    # An independent brute force of the same integral for y = 0: scipy quad on [0, 40] (graded
    # at beta, where 1/kappa peaks) plus QAWF for the sin(b gamma) tail.
    points = [beta * 2.0 ** k for k in range(0, 60) if beta * 2.0 ** k < 40]
    body = quad(lambda g: np.sinc(g * B / np.pi) / math.hypot(beta, g), 0, 40, points=points or None,
                limit=2000, epsabs=0, epsrel=1e-13)[0]
    tail = quad(lambda g: 1 / (B * g * math.hypot(beta, g)), 40, np.inf, weight="sin", wvar=B, epsabs=1e-16)[0]
    assert H[0, 0].real == pytest.approx(BOUSSINESQ / math.pi * (body + tail), rel=1e-10)
    # Where H is more than 1e-4 of H(y = 0) (above the floor of the error control) the
    # requested relative tolerance 1e-10 holds; everywhere the bound holds.
    error = np.abs(H[0] - ref)
    meaningful = np.abs(ref) > 1e-4 * abs(ref[0])
    assert np.all(error[meaningful] <= 1e-10 * np.abs(ref[meaningful]))
    assert np.all(error <= bound[0])


def test_static_stiffness_vanishes_logarithmically_at_small_beta():
    # k_G(beta -> 0, 0) -> 0 like pi mu / ((1 - nu) (ln(2/(beta b)) + 1 - gamma_E)): the
    # closed form at small x is int_0^x K0 = x (ln(2/x) + 1 - gamma_E) + O(x^3 ln x).
    beta = np.array([1e-8, 1e-6, 1e-4])
    kg = rv.track_ground_stiffness(halfspace(), beta, 0.0, half_width=B, tolerance=1e-10)
    ref = 1 / np.array([static_strip(b_, 0.0, B) for b_ in beta])
    np.testing.assert_allclose(kg.real, ref, rtol=1e-9)
    x = beta * B
    np.testing.assert_allclose(kg.real, math.pi * B / (BOUSSINESQ * B * (np.log(2 / x) + 1 - np.euler_gamma)), rtol=1e-6)
    assert np.all(np.diff(kg.real) > 0)


def test_singular_point_is_inf_and_zero_with_a_warning():
    ground = rv.presets.ground("sheng2004")
    with pytest.warns(rv.SingularPointWarning):
        H = rv.strip_load_response(ground, [0.0, 0.1], [0.0, 5.0], 0.0, half_width=B)
    assert np.all(np.isinf(H[0].real)) and np.all(H[0].imag == 0)
    assert np.all(np.isfinite(H[1]))
    with pytest.warns(rv.SingularPointWarning):
        kg = rv.track_ground_stiffness(ground, [0.0, 0.1, 0.0], [0.0, 0.0, 5.0], half_width=B)
    assert kg[0] == 0 and not np.any(np.isnan(kg)) and np.all(kg[1:].real > 0)
    # Not singular: a rigid base has a static stiffness at beta = 0; so has any f != 0.
    rigid = rv.LayeredGround([rv.Layer(2.0, 30e6, 0.47, 1550.0, 0.1)], None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isfinite(rv.track_ground_stiffness(rigid, 0.0, 0.0, half_width=B)).all()
        assert np.isfinite(rv.track_ground_stiffness(ground, 0.0, 1e-3, half_width=B)).all()


# ---------------------------------------------------------------------------------------------
# Table 2 ground: brute force around the cut-on and at high frequency
# ---------------------------------------------------------------------------------------------

OFFSETS = [0.0, 5.0, 20.0, 100.0]


@pytest.mark.parametrize("frequency", [10.0, 13.0, 16.0, 20.0, 80.0])
@pytest.mark.parametrize("beta", [0.05, 0.6, 1.5])
def test_table2_ground_against_brute_force(frequency, beta):
    ground = rv.presets.ground("sheng2004")
    near_end = 2.5 * TWO_PI * frequency / 77.0  # twice the slowest Rayleigh wavenumber (+25 %)
    ref = brute_force(ground, beta, OFFSETS, frequency, B, near_end)
    H, bound = rv.strip_load_response(ground, [beta], OFFSETS, frequency, half_width=B, tolerance=1e-8,
                                      return_error=True)
    error = np.abs(H[0] - ref)
    # The reference is good to ~1e-15 of H(y = 0) (halving its panels changes it by less);
    # that is its absolute noise, added to the bound.
    noise = 1e-14 * abs(ref[0])
    assert np.all(error <= bound[0] + noise)
    # Above the floor of the error control (|H| > 1e-4 of H(y = 0)) the relative tolerance
    # 1e-8 is met (in practice the error is 1e-11 to 1e-13: the bound is conservative).
    meaningful = np.abs(ref) > 1e-4 * abs(ref[0])
    assert meaningful[0]
    assert np.all(error[meaningful] <= 1e-8 * np.abs(ref[meaningful]))


def test_lightly_damped_ground_against_brute_force():
    # eta = 0.01: the Rayleigh-type peaks are ten times narrower (half-width ~ 0.005 kappa).
    layer = rv.Layer(2.0, 30e6, 0.47, 1550.0, 0.01)
    ground = rv.LayeredGround([layer], rv.HalfSpace(**HALF, loss_factor=0.01))
    frequency, beta = 16.0, 0.3
    ref = brute_force(ground, beta, OFFSETS, frequency, B, 2.5 * TWO_PI * frequency / 77.0)
    H, bound = rv.strip_load_response(ground, [beta], OFFSETS, frequency, half_width=B, tolerance=1e-8,
                                      return_error=True)
    error = np.abs(H[0] - ref)
    assert np.all(error <= bound[0] + 1e-14 * abs(ref[0]))
    meaningful = np.abs(ref) > 1e-4 * abs(ref[0])
    assert np.all(error[meaningful] <= 1e-8 * np.abs(ref[meaningful]))


def test_tolerance_is_met_and_bound_shrinks():
    ground = rv.presets.ground("sheng2004")
    beta = np.linspace(0.0, 3.0, 31)
    exact = rv.strip_load_response(ground, beta, OFFSETS[:3], 16.0, half_width=B, tolerance=1e-11)
    for tol in (1e-3, 1e-6):
        H, bound = rv.strip_load_response(ground, beta, OFFSETS[:3], 16.0, half_width=B, tolerance=tol,
                                          return_error=True)
        error = np.abs(H - exact)
        assert np.all(error <= bound + 1e-11 * np.abs(exact))
        meaningful = np.abs(exact) > 1e-4 * np.abs(exact[:, :1])
        assert np.all(error[meaningful] <= tol * np.abs(exact[meaningful]))


# ---------------------------------------------------------------------------------------------
# symmetry, consistency
# ---------------------------------------------------------------------------------------------

def test_symmetries():
    ground = rv.presets.ground("sheng2004")
    beta = np.array([0.0, 0.2, 1.0, 4.0])
    H = rv.strip_load_response(ground, beta, [0.0, 3.0, -3.0], 16.0, half_width=B)
    assert np.array_equal(rv.strip_load_response(ground, -beta, [0.0, 3.0, -3.0], 16.0, half_width=B), H)
    assert np.array_equal(H[:, 1], H[:, 2])  # even in y
    # f < 0: hysteretic moduli conjugate, so H does
    assert np.array_equal(rv.strip_load_response(ground, beta, [0.0, 3.0, -3.0], -16.0, half_width=B), np.conj(H))


def test_stiffness_is_inverse_of_centreline_response_and_pairs_group_by_frequency():
    ground = rv.presets.ground("sheng2004")
    beta = np.array([0.1, 0.7, 0.1, 2.0, 0.7, 0.3])
    freq = np.array([16.0, 16.0, 40.0, -16.0, 40.0, 0.0])
    kg = rv.track_ground_stiffness(ground, beta, freq, half_width=B, tolerance=1e-8)
    for k, bt, f in zip(kg, beta, freq):
        H = rv.strip_load_response(ground, [bt], [0.0], f, half_width=B, tolerance=1e-8)[0, 0]
        assert k == pytest.approx(1 / H, rel=1e-13)
    assert np.all(kg.real[freq == 0] > 0)
    # broadcasting: one frequency for many wavenumbers
    assert rv.track_ground_stiffness(ground, beta[:, None], np.array([16.0, 40.0]), half_width=B).shape == (6, 2)


def test_compiled_ground_under_track_matches():
    ground = rv.presets.ground("sheng2004")
    engine = rv.ground_under_track(ground, half_width=B, tolerance=1e-8)
    beta, omega = np.array([0.2, 0.9, 0.2]), TWO_PI * np.array([16.0, 16.0, -30.0])
    kg = engine.stiffness(beta=beta, omega=omega)
    np.testing.assert_allclose(kg, rv.track_ground_stiffness(ground, beta, omega / TWO_PI, half_width=B,
                                                             tolerance=1e-8), rtol=1e-14)
    H5 = engine.displacement(beta=beta, omega=omega, y=5.0)
    for h, bt, w in zip(H5, beta, omega):
        assert h == pytest.approx(rv.strip_load_response(ground, bt, 5.0, w / TWO_PI, half_width=B,
                                                         tolerance=1e-8), rel=1e-14)


# ---------------------------------------------------------------------------------------------
# Winkler foundation
# ---------------------------------------------------------------------------------------------

def test_winkler_values():
    bed = rv.WinklerFoundation(stiffness=2.5e8, damping=3.0e5)
    beta = np.array([-1.0, 0.0, 2.0])
    f = np.array([0.0, 10.0, -20.0])
    kg = rv.track_ground_stiffness(bed, beta, f)
    np.testing.assert_array_equal(kg, 2.5e8 + 1j * TWO_PI * f * 3.0e5)
    H = rv.strip_load_response(bed, beta, [0.0], 10.0)
    np.testing.assert_allclose(H[:, 0], 1 / (2.5e8 + 1j * TWO_PI * 10.0 * 3.0e5), rtol=1e-15)
    engine = rv.ground_under_track(bed)
    np.testing.assert_array_equal(engine.stiffness(beta=beta, omega=TWO_PI * f), kg)
    np.testing.assert_allclose(engine.displacement(beta=beta, omega=TWO_PI * f, y=0.0), 1 / kg, rtol=1e-15)
    with pytest.raises(ValueError, match="offsets"):
        rv.strip_load_response(bed, beta, [0.0, 1.0], 10.0)
    with pytest.raises(ValueError, match="y"):
        engine.displacement(beta=beta, omega=TWO_PI * f, y=1.0)


@pytest.mark.parametrize("stiffness,damping,name", [(0.0, 1.0, "stiffness"), (-1.0, 1.0, "stiffness"),
                                                    (float("nan"), 1.0, "stiffness"), (1e8, -1.0, "damping"),
                                                    (1e8, float("inf"), "damping")])
def test_winkler_validation(stiffness, damping, name):
    with pytest.raises(ValueError, match=name):
        rv.WinklerFoundation(stiffness, damping)


# ---------------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs,name", [
    (dict(half_width=0.0), "half_width"), (dict(half_width=-1.0), "half_width"),
    (dict(half_width=float("nan")), "half_width"), (dict(half_width=None), "half_width"),
    (dict(wavenumber=[0.1, float("nan")]), "wavenumber"), (dict(offsets=[0.0, float("inf")]), "offsets"),
    (dict(frequency=float("nan")), "frequency"), (dict(tolerance=0.0), "tolerance"),
    (dict(tolerance=float("nan")), "tolerance"), (dict(ground="soil"), "ground"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    args = dict(ground=rv.presets.ground("sheng2004"), wavenumber=[0.1], offsets=[0.0], frequency=16.0,
                half_width=B)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        rv.strip_load_response(**args)


def test_undamped_ground_is_rejected_at_nonzero_frequency():
    ground = halfspace(loss=0.0)
    with pytest.raises(ValueError, match="loss_factor"):
        rv.track_ground_stiffness(ground, 0.5, 10.0, half_width=B)
    assert np.isfinite(rv.track_ground_stiffness(ground, 0.5, 0.0, half_width=B)).all()  # static: no poles
