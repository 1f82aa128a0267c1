"""The thin-layer method (TLM) against the exact stiffness-matrix method, and its convergence.

The recommended sublayer size is the default: quadratic sublayers, 12 per wavelength (the
local shear wavelength, or 2 pi / max_wavenumber near the surface where that is shorter).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import railvib as rv
from analytical_solutions import lamb_compliance

TWO_PI = 2 * math.pi
SOFT = dict(young_modulus=30e6, poisson_ratio=0.47, density=1550.0, loss_factor=0.1)


def table2():
    return rv.presets.ground("sheng2004")


def rigid_base():
    return rv.LayeredGround([rv.Layer(2.0, **SOFT)], None)


def halfspace():
    return rv.presets.ground("sheng2004_halfspace")


def peak_wavenumber(ground, f, kappa_max):
    """The wavenumber of the largest |G| (the Rayleigh-pole peak) on a fine grid, exact G."""
    kappa = np.linspace(1e-3, kappa_max, 20001)
    return float(kappa[np.argmax(np.abs(ground.surface_compliance(kappa, f)))])


def relative_error(approx, exact):
    return np.abs(approx - exact) / np.abs(exact)


@pytest.mark.parametrize("make", [table2, rigid_base, halfspace], ids=["table2", "rigid_base", "halfspace"])
@pytest.mark.parametrize("f", [2.0, 5.0, 20.0, 40.0, 80.0])
def test_agrees_with_exact_to_one_percent_at_the_recommended_size(make, f):
    # Wavenumbers from 0 to 2.5 times the Rayleigh-pole peak, the peak itself and its
    # flanks; one model per frequency resolving the largest of them (the default). Required
    # 1 % (docs/validation.md); observed at most 0.3 % (at the largest wavenumber, resolved with the
    # fewest sublayers), 0.05 % typically.
    ground = make()
    peak = peak_wavenumber(ground, f, TWO_PI * f / 60.0)
    kappa = peak * np.array([0.0, 0.2, 0.5, 0.9, 0.97, 1.0, 1.03, 1.1, 1.5, 2.5])
    G = rv.thin_layer_compliance(ground, kappa, f)
    assert np.all(relative_error(G, ground.surface_compliance(kappa, f)) <= 1e-2)


@pytest.mark.parametrize("f", [5.0, 40.0])
def test_peak_alone_within_one_percent(f):
    # The hardest case of the rule: a model resolving only up to the peak itself (where G
    # is most sensitive to the modal wavenumbers). Observed 0.2 % (table2), 0.25 %
    # (half-space, whose Rayleigh pole sits at 1.05 k_S).
    for ground in (table2(), halfspace()):
        peak = peak_wavenumber(ground, f, TWO_PI * f / 60.0)
        G = rv.thin_layer_compliance(ground, [peak], f)[0]
        assert relative_error(G, ground.surface_compliance(peak, f)) <= 1e-2


@pytest.mark.parametrize("f", [3.0, 30.0])
def test_halfspace_through_pml_against_lamb(f):
    # A homogeneous half-space is all buffer and PML: against Lamb's closed form (60
    # digits), through the P and S branch points and the Rayleigh pole (1.046 k_S).
    material = halfspace().halfspace
    kS = TWO_PI * f / material.s_wave_speed
    ratios = np.array([0.0, 0.05, 0.14, 0.3, 0.7, 0.98, 1.0, 1.02, 1.046, 1.07, 1.3, 2.0])
    G = rv.thin_layer_compliance(halfspace(), ratios * kS, f)
    for g, r in zip(G, ratios):
        exact = lamb_compliance(r * kS, TWO_PI * f, material.young_modulus, material.poisson_ratio,
                                material.density, material.loss_factor)
        assert relative_error(g, exact) <= 1e-2, r


@pytest.mark.parametrize("f", [3.0, 25.0])
def test_five_layer_profile(f):
    # Five layers of contrasting stiffness (a soft one buried) on a stiff half-space, the
    # profile of test_layered_ground.py. Observed at most 0.2 %.
    layers = [(0.5, 20e6, 0.3, 1700, 0.05), (1.5, 60e6, 0.45, 1800, 0.04), (3.0, 150e6, 0.35, 1900, 0.03),
              (0.2, 30e6, 0.49, 1600, 0.08), (10.0, 400e6, 0.3, 2100, 0.02)]
    ground = rv.LayeredGround([rv.Layer(*p) for p in layers], rv.HalfSpace(1e9, 0.25, 2200, 0.02))
    kappa = np.linspace(0.0, TWO_PI * f / 60.0, 41)
    G = rv.thin_layer_compliance(ground, kappa, f)
    assert np.all(relative_error(G, ground.surface_compliance(kappa, f)) <= 1e-2)


def _errors(ground, f, kappa, element_order, ns):
    exact = ground.surface_compliance(kappa, f)
    h, err = [], []
    for n in ns:
        model = rv.ThinLayerModel(ground, f, n, element_order=element_order, max_wavenumber=kappa.max())
        err.append(relative_error(model.surface_compliance(kappa), exact))
        thickness = model.sublayer_thicknesses.real[~model.in_pml]
        h.append(thickness.max())
    return np.array(h), np.array(err)


# The rate is the slope of log(error) against log(h), h the thickest ordinary sublayer,
# the error the largest relative error over three wavenumbers (one at the Rayleigh-pole
# peak, one at max_wavenumber). Why the bands: the error of a FE eigen-solution with
# elements of order p is c h^(2p) (1 + O((k h)^2)); at these sizes (k h up to 0.5 for
# linear, 1 for quadratic elements at max_wavenumber) the pre-asymptotic term and the
# rounding of sublayer counts to integers move the slope by up to ~0.3 (linear) and
# ~0.6 (quadratic): measured 1.81-1.96 and 3.65-3.85 (1.96 and 4.14 for the Table 2
# ground at 40 Hz, left out for time), local slopes rising towards 2 and 4.
@pytest.mark.parametrize("make,f,kappa", [
    (table2, 20.0, [0.3, 1.05, 2.0]),      # 1.05: the Rayleigh-pole peak
    (rigid_base, 20.0, [0.3, 0.93, 2.0]),  # 0.93: the peak
    (halfspace, 20.0, [0.2, 0.539, 0.8]),  # 0.539: the Rayleigh pole, through the PML
], ids=["table2-20Hz", "rigid-20Hz", "halfspace-20Hz"])
@pytest.mark.parametrize("order,ns,band", [(1, (16, 24, 32, 48), (1.7, 2.3)), (2, (8, 12, 16, 24), (3.4, 4.6))],
                         ids=["linear", "quadratic"])
def test_convergence_rate(make, f, kappa, order, ns, band):
    h, err = _errors(make(), f, np.array(kappa), order, ns)
    worst = err.max(axis=1)
    slope = np.polyfit(np.log(h), np.log(worst), 1)[0]
    assert band[0] <= slope <= band[1], slope
    assert np.all(np.diff(worst) < 0)  # and the error falls at every refinement


def test_modes_of_the_undamped_ground():
    # Surface waves of the undamped Table 2 ground at 40 Hz: three trapped modes (c below
    # the half-space's shear speed), real, each a pole of the exact G within 0.1 % (|G|
    # there exceeds |G| 1 % away tenfold), and the same as the roots of the exact secular
    # function (rv.dispersion_curves, an independent route): 1e-3 relative, the FE
    # discretisation at 12 sublayers per wavelength (measured <= 9.1e-5).
    ground = table2().undamped()
    model = rv.ThinLayerModel(ground, 40.0)
    k = model.propagating_wavenumbers
    c = model.phase_velocities
    assert k.size == 3 and np.all(np.diff(c) > 0)
    assert np.all(np.abs(k.imag) <= 1e-6 * k.real)
    exact = rv.dispersion_curves(ground, 40.0, 4)
    assert exact.mode_count[0] == 3
    np.testing.assert_allclose(c, exact.phase_velocity[0, :3], rtol=1e-3)
    for kr in k.real:
        at = abs(ground.surface_compliance(kr, 40.0))
        aside = np.abs(ground.surface_compliance([0.99 * kr, 1.01 * kr], 40.0)).max()
        assert at > 10 * aside


@pytest.mark.parametrize("f", [5.0, 50.0])
def test_rayleigh_wave_of_the_undamped_halfspace(f):
    ground = halfspace().undamped()
    model = rv.ThinLayerModel(ground, f)
    assert model.phase_velocities == pytest.approx([ground.halfspace.rayleigh_wave_speed], rel=1e-3)


def test_model_reuse_and_residues():
    ground = table2()
    model = rv.ThinLayerModel(ground, 20.0, max_wavenumber=3.0)
    kappa = np.linspace(0.0, 3.0, 31).reshape(1, 31)
    G = model.surface_compliance(kappa)
    assert G.shape == kappa.shape
    by_hand = (model.residues[None, :] / (kappa.ravel()[:, None] ** 2 - model.squared_wavenumbers[None, :])).sum(1)
    assert np.allclose(G.ravel(), by_hand, rtol=1e-12, atol=0)
    assert np.allclose(model.wavenumbers ** 2, model.squared_wavenumbers, rtol=1e-12)
    F = model.surface_flexibility(1.0)
    exact = np.linalg.inv(ground.surface_stiffness(1.0, 20.0))
    assert np.abs(F - exact).max() <= 1e-2 * np.abs(exact).max()
    assert model.in_pml.any() and not model.in_pml[0]
    assert model.nodes == 2 * model.sublayer_thicknesses.size  # quadratic, bottom node fixed


def test_modal_error_is_reported():
    # The modal G is checked against a direct solve of the model's own matrices. Normally
    # round-off (~1e-10); a mesh graded over many decades (max_wavenumber 2e5 times the
    # shear wavenumber) defeats the eigen-solver, and the user is warned. (At 2e4 times the
    # error was 1.2e-2 in a portable build and 1.7e-8 in one with FMA, -march=native: no
    # warning there; at 2e5 times 1.8 and 1.25.)
    model = rv.ThinLayerModel(table2(), 20.0)
    assert model.modal_error < 1e-8
    with pytest.warns(rv.ThinLayerAccuracyWarning, match="max_wavenumber"):
        rv.ThinLayerModel(halfspace(), 20.0, 6, element_order=1, max_wavenumber=1e5)


def test_negative_frequency_is_conjugate():
    ground = table2()
    kappa = np.array([0.0, 0.5, 1.2, 3.0])
    G = rv.thin_layer_compliance(ground, kappa, 12.0)
    assert np.allclose(rv.thin_layer_compliance(ground, kappa, -12.0), np.conj(G), rtol=1e-8, atol=0)


def test_static_rigid_base():
    # f = 0 is allowed over a rigid base (no PML needed): the static TLM against the exact.
    ground = rigid_base()
    kappa = np.array([0.0, 0.3, 1.0, 3.0])
    G = rv.thin_layer_compliance(ground, kappa, 0.0)
    assert np.all(relative_error(G, ground.surface_compliance(kappa, 0.0)) <= 1e-2)


@pytest.mark.parametrize("call,needle", [
    (lambda: rv.thin_layer_compliance(table2(), [1.0], 0.0), "frequency"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], [5.0, 6.0]), "frequency"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], float("nan")), "frequency"),
    (lambda: rv.thin_layer_compliance(table2(), [-1.0], 5.0), "wavenumber"),
    (lambda: rv.thin_layer_compliance(table2(), [float("inf")], 5.0), "wavenumber"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], 5.0, 0.0), "sublayers_per_wavelength"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], 5.0, element_order=3), "element_order"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], 5.0, max_wavenumber=-2.0), "max_wavenumber"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], 5.0, pml_stretch=0.0), "pml_stretch"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], 5.0, max_sublayers=5), "max_sublayers"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], 5.0, max_sublayers=2.5), "max_sublayers"),
    (lambda: rv.thin_layer_compliance(table2(), [1.0], 5.0, pml_growth=1.2), "pml_growth"),
    (lambda: rv.thin_layer_compliance("sheng2004", [1.0], 5.0), "ground"),
    (lambda: rv.ThinLayerModel(table2(), 5.0).surface_compliance(-1.0), "wavenumber"),
    (lambda: rv.ThinLayerModel(table2(), 5.0).propagating(max_attenuation=-1), "max_attenuation"),
])
def test_bad_input_names_the_parameter(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()
