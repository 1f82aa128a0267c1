"""Moving harmonic loads on a track on a Winkler bed: Fryba's closed form, the stationary
limit, symmetry, the c -> 0 limits, grid convergence against the stated error estimate, the
receptance matrix at the wheel-rail contacts and input validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

import railvib as rv
import railvib.track.track_ground as track_ground
from analytical_solutions import (fryba_moving_constant_load, moving_harmonic_load_on_winkler_beam,
                                  winkler_beam_static_deflection)
from reference_quadrature import locate_zero, moving_rail_stiffness, rail_receptance_reference

TWO_PI = 2 * math.pi

# Fryba's case: a beam on a Winkler bed, 5% of critical viscous damping.
EI, MASS, K_BED = 6.4e6, 60.0, 1e8
CRITICAL = (4 * K_BED * EI / MASS**2) ** 0.25


def beam_on_bed(zeta=0.05, loss_factor=0.0):
    damping = 2 * zeta * math.sqrt(K_BED * MASS)
    track = rv.TrackStack([rv.Beam(EI, MASS, loss_factor)], contact_width=1.0)
    return rv.TrackGround(track, rv.WinklerFoundation(K_BED, damping)), damping


def lighter_on_winkler(elastic=False):
    """Table 3 track on a Winkler bed (k = 1e8 N/m^2, light viscous damping 2e5 N s/m^2);
    elastic=True sets every loss factor of the track to zero (viscous damping only)."""
    t = rv.presets.track("sheng2004_lighter")
    if elastic:
        from dataclasses import replace
        t = replace(t, rail_loss_factor=0.0, pad_loss_factor=0.0, ballast_loss_factor=0.0)
    return rv.TrackGround(t, rv.WinklerFoundation(1e8, 2e5))


@pytest.mark.parametrize("ratio", [0.5, 0.9, 1.0, 1.5])
def test_fryba_deflection(ratio):
    # 0.5 and 0.9 of the critical speed, at it and above it (waves trail the load). Required:
    # 1e-4 relative (docs/validation.md); the engine at tolerance 1e-6 gives ~1e-8 (2e-7 at
    # 1.5 c_cr, where the estimate is 2e-6). The actual error is inside the returned estimate.
    tg, damping = beam_on_bed()
    c = ratio * CRITICAL
    x = np.array([0.0, 0.5, -0.5, 1.5, -1.5, 4.0, -4.0])
    result = tg.rail_receptance(0.0, c, x, full_output=True)
    ref = fryba_moving_constant_load(x, c, EI, MASS, K_BED, damping)
    scale = abs(ref[0])
    assert np.all(np.abs(result.values - ref) <= 1e-4 * scale)
    assert np.all(np.abs(result.values - ref) <= result.error_estimate)
    assert result.converged


def test_fryba_critical_speed():
    # With 1% damping the deflection under the load peaks at the critical speed
    # (4 k EI / m^2)^(1/4) within the damping shift (closed form: 0.9959 c_cr); the engine finds
    # the same speed on a 0.5% grid, and matches the closed form there to 1e-4.
    tg, damping = beam_on_bed(zeta=0.01)
    speeds = CRITICAL * np.arange(0.97, 1.03 + 1e-9, 0.005)
    w0 = np.array([tg.rail_receptance(0.0, c, 0.0) for c in speeds])
    ref = np.array([fryba_moving_constant_load(0.0, c, EI, MASS, K_BED, damping)[0] for c in speeds])
    assert np.all(np.abs(w0 - ref) <= 1e-4 * np.abs(ref))
    peak = speeds[np.argmax(np.abs(w0))]
    assert abs(peak / CRITICAL - 1) <= 0.005 + 1e-12
    assert np.argmax(np.abs(w0)) == np.argmax(np.abs(ref))


def test_static_deflection_at_zero_frequency_and_low_speed():
    # f = 0 at a low speed (0.01 m/s, beam and bed viscous only): Hetenyi's static deflection.
    # The difference is O(c) from the dashpot, ~1e-6 here; 1e-5 allows for it.
    tg, _ = beam_on_bed()
    w = tg.rail_receptance(0.0, 0.01, 0.0)
    assert w == pytest.approx(winkler_beam_static_deflection(EI, K_BED), rel=1e-5)
    # And at c = 0 exactly, to the integration tolerance (1e-6, estimate conservative).
    assert tg.rail_receptance(0.0, 0.0, 0.0).real == pytest.approx(winkler_beam_static_deflection(EI, K_BED),
                                                                   rel=1e-6)


def _stationary(tg, frequency, x, what):
    """A stationary harmonic load computed directly: (1/pi) int_0^inf cos(beta x) F(beta) d beta
    with F = 1/K_R (rail) or U = T_G / k_G (ground on the Winkler bed), F even in beta at c = 0;
    scipy's QUADPACK (QAWO for x != 0) to 1e-10 on [0, 20] and [20, 2000] rad/m (the track's
    waves lie below 20 rad/m), beyond which |F| < 1/(EI beta^4) leaves < 1e-10 of w."""
    k_bed, damping = tg.ground.stiffness, tg.ground.damping
    omega = TWO_PI * frequency

    def F(beta):
        K_R, T_G = tg.rail_stiffness(beta, frequency)
        return 1 / K_R if what == "rail" else T_G / (k_bed + 1j * omega * damping)

    out = []
    for xi in np.atleast_1d(x):
        parts = []
        for part in (lambda b: F(b).real, lambda b: F(b).imag):
            v = 0.0
            for a, b in ((0.0, 20.0), (20.0, 2000.0)):
                if xi == 0:
                    v += quad(part, a, b, limit=2000, epsabs=0, epsrel=1e-10)[0]
                else:
                    v += quad(part, a, b, weight="cos", wvar=abs(xi), limit=2000, epsabs=0, epsrel=1e-10)[0]
            parts.append(v)
        out.append((parts[0] + 1j * parts[1]) / math.pi)
    return np.array(out)


@pytest.mark.parametrize("frequency", [0.0, 20.0, 63.0])
def test_zero_speed_is_the_stationary_load_and_symmetric(frequency):
    tg = lighter_on_winkler()
    x = np.array([0.0, 1.0, 3.0, 7.0])
    for what, call in (("rail", lambda xs: tg.rail_receptance(frequency, 0.0, xs, full_output=True)),
                       ("ground", lambda xs: tg.ground_receptance(frequency, 0.0, xs, 0.0, full_output=True))):
        ahead, behind = call(x), call(-x)
        # Symmetric in xi: the c = 0 rule is symmetric about beta = 0 and F is even, so equal to
        # rounding (1e-12 of the largest value).
        scale = np.abs(ahead.values).max()
        assert np.all(np.abs(ahead.values - behind.values) <= 1e-12 * scale)
        ref = _stationary(tg, frequency, x, what)
        # 1e-6: the integration tolerance, relative to the response under the load.
        assert np.all(np.abs(ahead.values - ref) <= 1e-6 * scale)
        assert np.all(np.abs(ahead.values - ref) <= ahead.error_estimate + 1e-12 * scale)


def test_moving_load_is_not_symmetric():
    tg = lighter_on_winkler()
    x = np.array([1.0, 3.0])
    for call in (lambda xs: tg.rail_receptance(20.0, 40.0, xs), lambda xs: tg.ground_receptance(20.0, 40.0, xs, 0.0)):
        ahead, behind, under = call(x), call(-x), call(0.0)
        assert np.all(np.abs(ahead - behind) > 1e-2 * abs(under))


@pytest.mark.parametrize("frequency", [0.0, 20.0])
def test_slow_load_tends_to_the_stationary_one_with_viscous_damping(frequency):
    # Track without loss factors on a viscous bed: |w(c) - w(0)| = O(c). The differences at
    # c = 1, 0.1, 0.01 m/s fall by ~10 each (asserted > 5), to < 1e-4 of w(0) at 0.01 m/s.
    tg = lighter_on_winkler(elastic=True)
    x = np.array([0.0, 2.0, -2.0])
    still = tg.rail_receptance(frequency, 0.0, x)
    diffs = [np.abs(tg.rail_receptance(frequency, c, x) - still).max() for c in (1.0, 0.1, 0.01)]
    assert diffs[0] / diffs[1] > 5 and diffs[1] / diffs[2] > 5
    assert diffs[2] < 1e-4 * abs(still[0])


def test_slow_constant_load_with_hysteretic_damping_keeps_its_lag():
    # docs/model.md, section 11 ("Hysteretic damping and c -> 0"): at f = 0 every wavenumber
    # sees omega = -beta c, sgn omega = -sgn beta for any c > 0, so the loss factors act as
    # c -> 0+ but not at c = 0 (real moduli). Two small speeds
    # agree with each other (to 1e-4: the O(c) inertia and dashpot terms), not with c = 0.
    tg = lighter_on_winkler()
    x = np.array([0.0, 1.0, -1.0])
    slow, slower, still = (tg.rail_receptance(0.0, c, x) for c in (0.01, 0.001, 0.0))
    assert np.all(np.abs(slow - slower) <= 1e-4 * abs(slower[0]))
    assert np.abs(slower - still).max() > 1e-2 * abs(still[0])
    # The lag is physical: the load leads, the response behind the load is larger.
    assert abs(slower[2]) > abs(slower[1])


CONVERGENCE_CASES = [(0.0, 0.0), (0.0, 40.0), (5.0, 30.0), (20.0, 0.0), (20.0, 60.0), (80.0, 60.0)]


@pytest.mark.parametrize("frequency,speed", CONVERGENCE_CASES)
def test_grid_convergence_within_the_error_estimate(frequency, speed):
    # Halving the wavenumber step and doubling the range (4x the points) changes the result by
    # less than the returned estimate, at every point, for the rail and the ground.
    tg = lighter_on_winkler()
    x = np.array([0.0, 1.3, -2.6, 8.0, -16.0])
    for call in (lambda **kw: tg.rail_receptance(frequency, speed, x, full_output=True, **kw),
                 lambda **kw: tg.ground_receptance(frequency, speed, x, 0.0, full_output=True, **kw)):
        auto = call()
        assert auto.converged
        finer = call(grid=rv.WavenumberGrid(auto.wavenumber_step / 2, auto.grid_size * 4))
        assert np.all(np.abs(finer.values - auto.values) <= auto.error_estimate)
        # The estimate is meaningful: below the tolerance asked for, relative to w(0).
        assert auto.error_estimate.max() <= 1e-6 * abs(auto.values[0])


MK3_CONTACTS = np.array([8.0 + 1.3, 8.0 - 1.3, -8.0 + 1.3, -8.0 - 1.3])  # Table 5: 2 x 8 m, 2 x 1.3 m


def test_receptance_matrix_at_the_contacts():
    tg = lighter_on_winkler()
    S = tg.rail_receptance_matrix(20.0, 40.0, MK3_CONTACTS)
    assert S.shape == (4, 4)
    # sigma_jk = w_R(a_j - a_k) (Eq. 12-13), one diagonal value w_R(0). The grid adapts to the
    # points asked for, so single-point values agree to the tolerance (1e-6 of w(0)), not bits.
    assert np.all(np.diag(S) == S[0, 0])
    for j in range(4):
        for k in range(4):
            single = tg.rail_receptance(20.0, 40.0, MK3_CONTACTS[j] - MK3_CONTACTS[k])
            assert abs(S[j, k] - single) <= 1e-6 * abs(S[0, 0])
    # Non-symmetric when c > 0 (Eq. 15 remark): the wave field trails the load.
    assert np.abs(S - S.T).max() > 1e-2 * np.abs(S[0, 1])
    # Symmetric at c = 0 to rounding.
    S0 = tg.rail_receptance_matrix(20.0, 0.0, MK3_CONTACTS)
    assert np.abs(S0 - S0.T).max() <= 1e-12 * np.abs(S0).max()
    # Several frequencies at once: a leading axis.
    many = tg.rail_receptance_matrix([5.0, 20.0], 40.0, MK3_CONTACTS)
    assert many.shape == (2, 4, 4) and np.array_equal(many[1], S)


@pytest.mark.parametrize("frequency,speed", [(0.0, 40.0), (20.0, 60.0), (80.0, 60.0)])
def test_many_points_converge_within_the_estimate(frequency, speed):
    # Above 24 points the estimate is formed at 24 probes spread over |x| (x = 0 and the
    # largest included) and the values everywhere: the distances of a 3-coach Mk 3 (46 of
    # them, out to 55 m) must still be within the returned estimate of a 4x finer grid, at
    # every point, and the estimate below the tolerance asked (1e-6 of w(0)).
    tg = lighter_on_winkler()
    a = np.concatenate([MK3_CONTACTS - 23.0 * k for k in range(3)])
    x = np.unique(a[:, None] - a[None, :])
    assert x.size > 24
    auto = tg.rail_receptance(frequency, speed, x, full_output=True)
    assert auto.converged
    finer = tg.rail_receptance(frequency, speed, x, full_output=True,
                               grid=rv.WavenumberGrid(auto.wavenumber_step / 2, auto.grid_size * 4))
    assert np.all(np.abs(finer.values - auto.values) <= auto.error_estimate)
    assert auto.error_estimate.max() <= 1e-6 * abs(auto.values[x == 0.0][0])


def test_line_equals_points_on_the_same_grid():
    # The FFT line and the direct sums are the same rule; 1e-10 of the largest value: FFT rounding.
    tg = lighter_on_winkler()
    line = tg.rail_receptance_line(20.0, 40.0, half_length=10.0)
    assert line.converged and np.abs(line.x).max() <= 10.0 and np.any(line.x == 0.0)
    pick = line.x[::40]
    points = tg.rail_receptance(20.0, 40.0, pick, grid=rv.WavenumberGrid(line.wavenumber_step, line.grid_size))
    assert np.all(np.abs(points - line.values[::40]) <= 1e-10 * np.abs(line.values).max())
    ground = tg.ground_receptance_line(20.0, 40.0, half_length=10.0, y=0.0)
    assert ground.values.shape == ground.x.shape and ground.converged


def test_maximum_along_the_line():
    # The largest |w| along the rail and the ground centreline (paper Figs 10-11 per unit force):
    # at least the value under the load, and the largest of the line. For a static load on a
    # beam on a bed the peak is under the load: Hetenyi's deflection, to the tolerance.
    tg = lighter_on_winkler()
    peaks = tg.maximum_rail_receptance([10.0, 60.0], 40.0, half_length=20.0)
    assert peaks.shape == (2,)
    for f, peak in zip([10.0, 60.0], peaks):
        assert peak >= abs(tg.rail_receptance(f, 40.0, 0.0)) * (1 - 1e-6)
        assert peak == np.abs(tg.rail_receptance_line(f, 40.0, 20.0).values).max()
    assert tg.maximum_ground_receptance(10.0, 40.0, half_length=20.0).shape == ()
    beam, _ = beam_on_bed()
    assert beam.maximum_rail_receptance(0.0, 0.0, 10.0) == pytest.approx(
        winkler_beam_static_deflection(EI, K_BED), rel=1e-6)


def test_shapes_and_frequency_axis():
    tg = lighter_on_winkler()
    x = np.array([[0.0, 1.0], [2.0, 3.0]])
    assert tg.rail_receptance(10.0, 20.0, x).shape == (2, 2)
    assert tg.rail_receptance([10.0, 20.0, 30.0], 20.0, x).shape == (3, 2, 2)
    assert np.ndim(tg.rail_receptance(10.0, 20.0, 0.0)) == 0
    both = tg.ground_receptance([10.0, 20.0], 20.0, [0.0, 1.0], 0.0)
    assert both.shape == (2, 2)
    assert both[1, 1] == tg.ground_receptance(20.0, 20.0, 1.0, 0.0)


def test_threads_give_the_same_result():
    # Frequencies in parallel: each has its own rules and scratch, so the results are identical.
    tg = lighter_on_winkler()
    f = np.linspace(1.0, 100.0, 12)
    assert np.array_equal(tg.rail_receptance_matrix(f, 40.0, MK3_CONTACTS, threads=2),
                          tg.rail_receptance_matrix(f, 40.0, MK3_CONTACTS))
    with pytest.raises(ValueError, match="threads"):
        tg.rail_receptance(5.0, 10.0, 0.0, threads=0)


def test_bad_input_names_the_parameter():
    tg = lighter_on_winkler()
    with pytest.raises(ValueError, match="speed"):
        tg.rail_receptance(10.0, -1.0, 0.0)
    with pytest.raises(ValueError, match="frequency"):
        tg.rail_receptance(-1.0, 10.0, 0.0)
    with pytest.raises(ValueError, match="frequency"):
        tg.rail_receptance([5.0, float("nan")], 10.0, 0.0)
    with pytest.raises(ValueError, match="x"):
        tg.rail_receptance(5.0, 10.0, [0.0, float("inf")])
    with pytest.raises(ValueError, match="speed"):
        tg.ground_receptance(5.0, float("nan"), 0.0, 0.0)
    with pytest.raises(ValueError, match="positions"):
        tg.rail_receptance_matrix(5.0, 10.0, [0.0, float("nan")])
    with pytest.raises(ValueError, match="y"):
        tg.ground_receptance(5.0, 10.0, 0.0, 3.0)  # a Winkler bed has no response off the track
    with pytest.raises(ValueError, match="grid size"):
        tg.rail_receptance(5.0, 10.0, 0.0, grid=rv.WavenumberGrid(0.01, 1000))
    with pytest.raises(ValueError, match="tolerance"):
        tg.rail_receptance(5.0, 10.0, 0.0, tolerance=0.0)
    with pytest.raises(ValueError, match="half_length"):
        tg.rail_receptance_line(5.0, 10.0, half_length=0.0)


def test_stationary_load_on_the_layered_ground_is_symmetric():
    # c = 0: the response is even in xi (the moving-load rule does not know that); 1e-6 of
    # the largest |w| is the requested tolerance.
    tg = rv.TrackGround(rv.presets.track("sheng2004_lighter"), rv.presets.ground("sheng2004"))
    x = np.array([3.0, 9.0, 25.0])
    w = tg.rail_receptance(12.0, 0.0, np.concatenate([x, -x, [0.0]]), tolerance=1e-6)
    assert np.max(np.abs(w[:3] - w[3:6])) <= 1e-6 * np.abs(w[6])


def test_moving_constant_load_on_a_half_space_is_finite_and_converged():
    # f = 0 over a half-space: k_G(beta -> 0, omega = 0) -> 0 logarithmically (docs/model.md,
    # section 11, "The log singularity of k_G");
    # the grid must not sample beta = omega = 0, and the rule's log correction must converge.
    tg = rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004_halfspace"))
    result = tg.rail_receptance(0.0, 20.0, np.array([0.0, 5.0, -5.0]), full_output=True, tolerance=1e-4)
    assert np.all(np.isfinite(result.values)) and bool(np.all(result.converged))
    assert np.all(result.error_estimate <= 1e-4 * np.abs(result.values[0]))


def test_unconverged_grid_warns(monkeypatch):
    monkeypatch.setattr(track_ground, "MAX_GRID_SIZE", 64)
    tg = lighter_on_winkler()
    with pytest.warns(rv.ConvergenceWarning):
        result = tg.rail_receptance(20.0, 40.0, 0.0, full_output=True)
    assert not result.converged


# ----------------------------------------------------------------------------- near-real poles
# Where the load's line omega = Omega - beta c passes close to a zero of K_R with little net
# damping, the integrand has a pole within |Im beta_p| of the real beta axis and a plain rule
# needs a step well below |Im beta_p| (docs/model.md, section 7, "Near-real poles"). The engine
# removes the pole's aliases in closed form instead.


@pytest.mark.parametrize("zeta", [1e-4, 1e-7])
def test_lightly_damped_beam_above_the_critical_speed(zeta):
    # Fryba's beam at 1.5 c_cr with 1e-4 and 1e-7 of critical damping: the roots of its quartic
    # lie within ~zeta |beta| of the axis and the trailing waves hardly decay (the plain rule
    # stopped unconverged at 4194304 points from zeta = 1e-4 down). Required: the tolerance
    # asked (1e-6 of the largest |w|), inside the returned estimate, on a grid of <= 8192 points.
    tg, damping = beam_on_bed(zeta=zeta)
    c = 1.5 * CRITICAL
    x = np.array([0.0, 0.5, -1.5, 4.0, -20.0])
    result = tg.rail_receptance(0.0, c, x, full_output=True)
    ref = fryba_moving_constant_load(x, c, EI, MASS, K_BED, damping)
    assert result.converged and result.grid_size <= 8192
    assert np.all(np.abs(result.values - ref) <= 1e-6 * np.abs(ref).max())
    assert np.all(np.abs(result.values - ref) <= result.error_estimate)


# The slab on the Table 2 ground at 25 m/s: K_R along the load's line has a zero near beta =
# -1.7108 rad/m (omega = 86.70 Hz, a wave running ahead at 318 m/s) that crosses the real axis at
# f* = 79.8942 Hz (Im beta_p = +2.3e-6 rad/m at 79.894 Hz, -2.7e-6 at 79.8945, -5.8e-5 at 79.9):
# there Im k_G < 0, the centreline compatibility's k_G = 1/H(beta, 0, omega) not being passive.
SLAB_SPEED = 25.0
SLAB_FREQUENCIES = (79.894, 79.8945, 79.9)  # Hz, on both sides of f*
SLAB_POLE_GUESS = -1.7108  # rad/m


@pytest.fixture(scope="module")
def slab():
    tg = rv.TrackGround(rv.presets.track("sheng2004_slab"), rv.presets.ground("sheng2004"))
    return rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]), tg)


def _slab_reference(tg, frequency, x):
    """w_R(x) by adaptive Gauss-Legendre (tests/reference_quadrature.py), 1e-10 of |w_R(0)|."""
    values, error, _, _ = rail_receptance_reference(tg, frequency, SLAB_SPEED, x, [SLAB_POLE_GUESS])
    return values, error


def test_slab_pole_converges_and_agrees_with_adaptive_quadrature(slab):
    # At the Mk 3's distinct contact distances (out to 18.6 m), on both sides of f*: the plain
    # rule reached 4194304 points there without converging (2.5 % of |w(0)| off at 79.8945 Hz).
    # Required: converged (a ConvergenceWarning would fail the test: strict warnings), on a grid
    # of <= 16384 points, and within the engine's own estimate of the independent quadrature
    # (whose error bound, 1e-10 of |w(0)|, is added), at the default tolerance 1e-6.
    tg, x = slab.track_ground, slab._distances
    for f in SLAB_FREQUENCIES:
        result = tg.rail_receptance(f, SLAB_SPEED, x, full_output=True)
        ref, ref_error = _slab_reference(tg, f, x)
        assert result.converged and result.grid_size <= 16384
        assert np.all(np.abs(result.values - ref) <= result.error_estimate + ref_error)
        assert np.all(np.abs(result.values - ref) <= 1e-6 * abs(ref[x == 0.0][0]))


def test_slab_receptance_jumps_by_the_pole_wave_across_the_crossing(slab):
    # As Im beta_p changes sign the wave i R exp(i beta_p xi) of the pole moves from ahead of the
    # load (xi > 0) to behind it (-i R exp(i beta_p xi), xi < 0): w_R jumps by -i R exp(i beta_p xi)
    # at every xi, with R and beta_p from the independent Chebyshev location. Between 79.894 and
    # 79.8945 Hz the smooth part and the pole itself move by ~1e-4 of R (phase of beta_p at 18.6 m);
    # 1e-3 of |R| allows for it. This is the model's (a discontinuity in the load frequency),
    # not the integration's.
    tg, x = slab.track_ground, slab._distances
    below, above = tg.rail_receptance([79.894, 79.8945], SLAB_SPEED, x)
    pole, residue = locate_zero(moving_rail_stiffness(tg, 79.89425, SLAB_SPEED), SLAB_POLE_GUESS)
    jump = -1j * residue * np.exp(1j * pole * x)
    assert np.all(np.abs((above - below) - jump) <= 1e-3 * abs(residue))
    assert abs(residue) >= 0.05 * abs(below[x == 0.0][0])  # a jump worth testing: 5 % of w(0)


def test_slab_forces_near_the_pole_agree_with_the_reference(slab, monkeypatch):
    # The wheel-rail forces (Eq. 22) from the engine's rail receptances (the coupling's
    # tolerance, 1e-4 of max |w_R|) and from the independent quadrature's. A relative error e in
    # Sigma_R moves P by ~e (COUPLING_TOLERANCE): 1e-4 of the largest force.
    model = slab
    forces = model.wheel_rail_response(list(SLAB_FREQUENCIES), SLAB_SPEED, roughness_amplitude=1.0).force
    table = np.array([_slab_reference(model.track_ground, f, model._distances)[0] for f in SLAB_FREQUENCIES])
    monkeypatch.setattr(model, "rail_receptance_table", lambda frequency, speed, threads=1: table)
    reference = model.wheel_rail_response(list(SLAB_FREQUENCIES), SLAB_SPEED, roughness_amplitude=1.0).force
    assert np.all(np.abs(forces - reference) <= 1e-4 * np.abs(reference).max(axis=1, keepdims=True))


# --------------------------------------------------------------- the two-level rule (far points)

def _train_distances(coaches):
    """The distinct contact distances of a train of Mk 3-like coaches 23 m apart [m]."""
    a = np.concatenate([MK3_CONTACTS - 23.0 * k for k in range(coaches)])
    return np.unique(a[:, None] - a[None, :])


def _both_rules(tg, frequency, speed, x, tolerance, y=None):
    """(values, errors, report) of the engine's automatic rule and of the plain rule alone:
    the rail receptance, or with ``y`` [m] the ground receptance at that offset."""
    engine = tg._moving(speed)
    args = dict(Omega=np.atleast_1d(TWO_PI * np.asarray(frequency, dtype=float)), speed=speed, xi=x,
                tolerance=tolerance)
    call = engine.rail_receptance
    if y is not None:
        call, args["y"] = engine.ground_receptance, y
    return call(**args), call(**args, two_level=False)


@pytest.mark.parametrize("frequency", [0.0, 30.0, 70.0])
@pytest.mark.parametrize("speed", [20.0, 60.0])
def test_two_level_rule_at_a_trains_distances_against_the_closed_form(frequency, speed):
    # A beam on a soft bed (k = 1e7 N/m^2, 2 % of critical damping: cut-on at 65 Hz, so at
    # 70 Hz its waves still carry 1e-2 of w(0) 100 m out) at the 10-coach train's 171
    # distances, out to 226 m: the points are far enough apart for the two-level rule
    # (outer_size > 0), and every value is within the returned estimate of the closed form
    # (roots of the quartic: ~1e-14), the estimate within the tolerance asked (1e-6 of max |w|).
    damping = 2 * 0.02 * math.sqrt(1e7 * MASS)
    tg = rv.TrackGround(rv.TrackStack([rv.Beam(EI, MASS, 0.0)], contact_width=1.0), rv.WinklerFoundation(1e7, damping))
    x = _train_distances(10)
    (values, errors, report), _ = _both_rules(tg, frequency, speed, x, 1e-6)
    exact = moving_harmonic_load_on_winkler_beam(x, TWO_PI * frequency, speed, EI, MASS, 1e7, damping)
    assert report["outer_size"][0] > 0 and report["converged"][0]
    assert np.all(np.abs(values[0] - exact) <= errors[0])
    assert errors[0].max() <= 1e-6 * np.abs(exact).max()


def test_two_level_rule_declines_where_its_outer_part_reaches_too_far():
    # The same beam and distances at tolerance 1e-8: what the outer part leaves beyond its
    # reach (the cut, read off its FFT line) must be below 2.5e-10 of max |w|, which it is not
    # until the reach passes a quarter of the farthest distance (56 m). The engine then keeps
    # the plain rule, bit for bit (outer_size 0), and converges.
    damping = 2 * 0.02 * math.sqrt(1e7 * MASS)
    tg = rv.TrackGround(rv.TrackStack([rv.Beam(EI, MASS, 0.0)], contact_width=1.0), rv.WinklerFoundation(1e7, damping))
    x = _train_distances(10)
    (values, _, report), (plain, _, _) = _both_rules(tg, [30.0, 150.0], 20.0, x, 1e-8)
    assert np.all(report["outer_size"] == 0) and all(report["converged"]) and np.array_equal(values, plain)


def test_two_level_rule_agrees_with_the_plain_rule_on_the_layered_ground():
    # The heavier track on the Table 2 ground (k_G table), 60 m/s, the 10-coach distances,
    # at the coupling's tolerance (1e-4): the two rules are independent discretisations, so
    # they must agree within the sum of their estimates, at every point (measured over
    # 0.5-200 Hz at 25, 60 and 83 m/s, 10 and 30 coaches, and the other track presets: within
    # 23 % of it). Above ~30 Hz at 60 m/s Omega/c lies too far out for the taper and the
    # plain rule is kept.
    tg = rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004"))
    x = _train_distances(10)
    frequencies = [2.0, 10.0, 20.0, 80.0]
    (values, errors, report), (plain, plain_errors, _) = _both_rules(tg, frequencies, 60.0, x, 1e-4)
    assert list(report["outer_size"] > 0) == [True, True, True, False]
    assert all(report["converged"])
    assert np.all(np.abs(values - plain) <= errors + plain_errors)
    assert np.array_equal(values[3], plain[3])
    # the ground surface on the centreline by the same rules (the k_G table's; off it H is
    # exact, and the 10-coach grids took 30 s), measured within 8 % of the estimates at 2, 10
    # and 20 Hz, within 5 % 5 m out
    (values, errors, report), (plain, plain_errors, _) = _both_rules(tg, [2.0, 10.0], 60.0, x, 1e-4, y=0.0)
    assert np.all(report["outer_size"] > 0) and all(report["converged"])
    assert np.all(np.abs(values - plain) <= errors + plain_errors)


def test_a_coach_keeps_the_plain_rule():
    # One coach's distances (out to 18.6 m) are too close together for the two-level rule:
    # the same numbers as the plain rule, bit for bit.
    tg = lighter_on_winkler()
    (values, _, report), (plain, _, _) = _both_rules(tg, [5.0, 40.0], 40.0, _train_distances(1), 1e-6)
    assert np.all(report["outer_size"] == 0) and np.array_equal(values, plain)
