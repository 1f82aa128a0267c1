"""The layered-ground engine against closed forms and an independent 60-digit reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

import railvib as rv
from analytical_solutions import lamb_compliance, layered_compliance

HALF = dict(young_modulus=360e6, poisson_ratio=0.49, density=2000.0)
SOFT = dict(young_modulus=30e6, poisson_ratio=0.47, density=1550.0)
TWO_PI = 2 * math.pi


def halfspace(loss=0.1, **overrides):
    return rv.LayeredGround([], rv.HalfSpace(**{**HALF, **overrides}, loss_factor=loss))


# (kappa [rad/m], f [Hz]) from kappa h << 1 to kappa h = 2e4, through the Rayleigh pole
# region, at low and high frequency.
POINTS = [(0.0, 1.0), (1e-3, 10.0), (0.1, 1.0), (0.5, 13.0), (1.0, 40.0), (3.0, 16.0),
          (5.0, 1.0), (30.0, 100.0), (100.0, 1.0), (1e3, 250.0), (1e4, 1.0), (1e4, 500.0)]


@pytest.mark.parametrize("loss", [0.0, 0.1])
@pytest.mark.parametrize("kappa,f", POINTS)
def test_halfspace_against_lamb(kappa, f, loss):
    # The engine never forms the Rayleigh function, whose two terms cancel to (k/kappa)^2
    # in double precision; the 60-digit closed form is the exact reference. 1e-8 is required
    # (docs/validation.md); the engine gives ~1e-14 (rounding of a 2x2 solve).
    G = halfspace(loss).surface_compliance(kappa, f)
    ref = lamb_compliance(kappa, TWO_PI * f, loss=loss, young=HALF["young_modulus"],
                          poisson=HALF["poisson_ratio"], density=HALF["density"])
    assert abs(G - ref) <= 1e-8 * abs(ref)


@pytest.mark.parametrize("kappa", [1e-6, 0.01, 1.0, 100.0, 1e4])
@pytest.mark.parametrize("poisson", [-0.9, 0.0, 0.25, 0.49, 0.499])
def test_static_halfspace_is_boussinesq(kappa, poisson):
    # Boussinesq in the wavenumber domain: G = (1 - nu) / (mu kappa). 1e-12: rounding only.
    ground = halfspace(0.1, poisson_ratio=poisson)
    mu = HALF["young_modulus"] / (2 * (1 + poisson))
    assert ground.surface_compliance(kappa, 0.0) == pytest.approx((1 - poisson) / (mu * kappa), rel=1e-12)


TABLE2_LAYERS = [(2.0, 30e6, 0.47, 1550.0, 0.1)]
TABLE2_HALF = (360e6, 0.49, 2000.0, 0.1)


@pytest.mark.parametrize("kappa,f", [(0.0, 5.0), (1e-6, 1.0), (0.05, 2.0), (0.3, 13.0), (0.8, 16.0),
                                     (2.0, 20.0), (3.0, 80.0), (7.0, 100.0), (20.0, 500.0), (40.0, 500.0),
                                     (100.0, 1.0), (1e3, 50.0), (1e4, 1.0), (1e4, 500.0)])
def test_table2_ground_against_independent_reference(kappa, f):
    # Reference: textbook P/S potentials in 60-digit arithmetic (tests/analytical_solutions.py),
    # a different basis and a different arithmetic. 1e-10 covers the engine's rounding
    # amplified by the conditioning of the assembled stiffness near the Rayleigh pole.
    G = rv.presets.ground("sheng2004").surface_compliance(kappa, f)
    ref = layered_compliance(kappa, TWO_PI * f, TABLE2_LAYERS, TABLE2_HALF)
    assert abs(G - ref) <= 1e-10 * abs(ref)


def test_five_layer_profile_against_independent_reference():
    layers = [(0.5, 20e6, 0.3, 1700, 0.05), (1.5, 60e6, 0.45, 1800, 0.04), (3.0, 150e6, 0.35, 1900, 0.03),
              (0.2, 30e6, 0.49, 1600, 0.08), (10.0, 400e6, 0.3, 2100, 0.02)]
    ground = rv.LayeredGround([rv.Layer(*p) for p in layers], rv.HalfSpace(1e9, 0.25, 2200, 0.02))
    for kappa, f in [(0.01, 3.0), (0.7, 25.0), (4.0, 60.0), (50.0, 200.0), (1e3, 10.0)]:
        ref = layered_compliance(kappa, TWO_PI * f, layers, (1e9, 0.25, 2200, 0.02))
        # 1e-10 as above
        assert abs(ground.surface_compliance(kappa, f) - ref) <= 1e-10 * abs(ref)


@pytest.mark.parametrize("kappa,f", [(0.0, 3.0), (0.01, 0.0), (0.2, 7.0), (2.0, 30.0), (60.0, 400.0), (5e3, 2.0)])
def test_stack_of_the_halfspace_material_is_the_halfspace(kappa, f):
    # Interfaces between identical materials must be invisible; the thicknesses straddle
    # the basis switches (Re(alpha h) = 0.5 and 2). 1e-11: rounding through five
    # condensations of well-conditioned 2x2 blocks.
    material = dict(**HALF, loss_factor=0.1)
    stack = rv.LayeredGround([rv.Layer(h, **material) for h in (0.05, 0.3, 1.0, 2.5, 8.0)], rv.HalfSpace(**material))
    assert stack.surface_compliance(kappa, f) == pytest.approx(halfspace(0.1).surface_compliance(kappa, f), rel=1e-11)


@pytest.mark.parametrize("f", [0.0, 2.0, 15.0, 60.0])
def test_layer_on_rigid_base_tends_to_soil_column(f):
    # At kappa -> 0 the vertical motion is the 1D column: u = A sin(k_P (h - z)), so
    # G = tan(k_P h) / (M k_P), M = lambda + 2 mu (complex). kappa = 1e-7 rad/m differs
    # from the limit by O((kappa h)^2) ~ 1e-13; 1e-9 leaves room for rounding.
    h, eta = 2.0, 0.1
    layer = rv.Layer(h, **SOFT, loss_factor=eta)
    ground = rv.LayeredGround([layer], None)
    nu = SOFT["poisson_ratio"]
    M = SOFT["young_modulus"] * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) * (1 + 1j * eta * np.sign(f))
    if f == 0:
        expected = h / M
    else:
        kp = TWO_PI * f * np.sqrt(SOFT["density"] / M)
        expected = np.tan(kp * h) / (M * kp)
    for kappa in (0.0, 1e-7):
        assert ground.surface_compliance(kappa, f) == pytest.approx(expected, rel=1e-9)


def test_negative_frequency_is_complex_conjugate():
    ground = rv.presets.ground("sheng2004")
    kappa = np.array([0.1, 1.0, 3.0, 30.0])
    G = ground.surface_compliance(kappa, 12.0)
    # sgn(omega) damping: every modulus and root conjugates exactly.
    assert np.allclose(ground.surface_compliance(kappa, -12.0), np.conj(G), rtol=1e-14, atol=0)


def test_no_nan_or_inf_on_the_railway_grid():
    kappa = np.concatenate([[0.0], np.logspace(-4, 4, 161)])
    f = np.concatenate([[0.0], np.logspace(-2, np.log10(500), 80)])
    for name in ("sheng2004", "sheng2004_halfspace"):
        ground = rv.presets.ground(name)
        with pytest.warns(rv.SingularPointWarning):
            G = ground.surface_compliance(kappa[:, None], f[None, :])
        finite = np.isfinite(G)
        assert not finite[0, 0] and G[0, 0].real == math.inf
        finite[0, 0] = True
        assert finite.all(), name


def test_a_run_of_one_frequency_equals_the_points_one_at_a_time():
    # A run of one frequency is evaluated in lanes of four (batched_compliance.hpp); a single
    # point by the scalar kernel. Table 2 ground, kappa over [0, 50] rad/m with the branch
    # points omega/c of both materials.
    ground = rv.presets.ground("sheng2004")
    for f in (0.5, 16.0, 80.0, 400.0):
        w = TWO_PI * f
        branch = [w / c for c in (ground.layers[0].p_wave_speed, ground.layers[0].s_wave_speed,
                                  ground.halfspace.p_wave_speed, ground.halfspace.s_wave_speed)]
        kappa = np.concatenate([np.linspace(0.0, 50.0, 201), branch])
        run = ground.surface_compliance(kappa, f)
        single = np.array([ground.surface_compliance(k, f) for k in kappa])
        # 1e-14: the batch's exp, sin and cos differ from libm's by an ulp or two, which the
        # condensation amplifies to at most ~6e-15 on this ground (tests/cpp measures it).
        assert np.max(np.abs(run - single) / np.abs(single)) <= 1e-14


def test_rigid_base_has_no_singular_point():
    ground = rv.LayeredGround([rv.Layer(3.0, **SOFT, loss_factor=0.05)], None)
    assert np.isfinite(ground.surface_compliance(0.0, 0.0))


def test_shape_and_broadcasting():
    ground = rv.presets.ground("sheng2004")
    G = ground.surface_compliance(np.linspace(0.1, 5, 7)[:, None], np.array([1.0, 10.0, 100.0]))
    assert G.shape == (7, 3) and G.dtype == complex


@pytest.mark.parametrize("make,needle", [
    (lambda: rv.Layer(2.0, 30e6, 0.5, 1550), "poisson_ratio"),
    (lambda: rv.Layer(2.0, 30e6, 0.6, 1550), "poisson_ratio"),
    (lambda: rv.Layer(2.0, 30e6, -1.0, 1550), "poisson_ratio"),
    (lambda: rv.Layer(0.0, 30e6, 0.3, 1550), "thickness"),
    (lambda: rv.Layer(-1.0, 30e6, 0.3, 1550), "thickness"),
    (lambda: rv.Layer(2.0, 30e6, 0.3, 0.0), "density"),
    (lambda: rv.Layer(2.0, -5.0, 0.3, 1550), "young_modulus"),
    (lambda: rv.Layer(2.0, 30e6, 0.3, 1550, -0.1), "loss_factor"),
    (lambda: rv.Layer(2.0, float("nan"), 0.3, 1550), "young_modulus"),
    (lambda: rv.HalfSpace(360e6, 0.49, float("inf")), "density"),
    (lambda: rv.LayeredGround([], None), "layers"),
    (lambda: rv.Layer.from_wave_speeds(2.0, 100.0, 90.0, 1500), "p_wave_speed"),
])
def test_bad_input_names_the_parameter(make, needle):
    with pytest.raises(ValueError, match=needle):
        make()


def test_bad_wavenumber_or_frequency():
    ground = rv.presets.ground("sheng2004")
    with pytest.raises(ValueError, match="wavenumber"):
        ground.surface_compliance(-1.0, 10.0)
    with pytest.raises(ValueError, match="frequency"):
        ground.surface_compliance(1.0, float("nan"))


def test_wave_speed_constructor_round_trip():
    layer = rv.Layer.from_wave_speeds(2.0, 340.0, 81.1, 1550, 0.1)
    assert layer.p_wave_speed == pytest.approx(340.0, rel=1e-13)
    assert layer.s_wave_speed == pytest.approx(81.1, rel=1e-13)


def test_table2_wave_speeds_match_the_paper():
    # Paper Table 2 rounds: c_P 340/1755, c_S 81.1/245, c_R 77/233 m/s. 0.7 % covers the
    # rounding (the half-space c_R from nu = 0.49 is 234.5 m/s).
    ground = rv.presets.ground("sheng2004")
    layer, half = ground.layers[0], ground.halfspace
    assert layer.s_wave_speed == pytest.approx(81.1, rel=3e-3)
    assert layer.rayleigh_wave_speed == pytest.approx(77.0, rel=7e-3)
    assert half.s_wave_speed == pytest.approx(245.0, rel=7e-3)
    assert half.rayleigh_wave_speed == pytest.approx(233.0, rel=7e-3)
