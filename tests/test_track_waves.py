"""The track-ground waves (railvib.prediction.track_waves): the Gauss-2 rule on a Lorentzian
(why NARROW), the mapped rule (exact on it), the zeros of 1/T_G from samples, and the
slab's wave: found where |T_G| peaks, and undamped at 86.7 Hz because the centreline ground
stiffness is active there."""

import numpy as np
import pytest

import railvib as rv
from railvib.ground.under_track import strip_load_response
from railvib.prediction import track_waves as tw


def _gauss_2_on_lorentzian(width, offset, spacing=1.0, cells=4000):
    """Relative error of the composite two-point Gauss rule (node spacing ``spacing``, cells of
    twice it) on width / (beta^2 + width^2) with the cells shifted by ``offset`` cells."""
    edges = (np.arange(-cells // 2, cells // 2 + 1) + offset) * 2.0 * spacing
    centre, half = 0.5 * (edges[1:] + edges[:-1]), spacing
    nodes = np.concatenate([centre - tw.GAUSS_2 * half, centre + tw.GAUSS_2 * half])
    value = np.sum(half * width / (nodes ** 2 + width ** 2))
    exact = np.arctan(edges[-1] / width) - np.arctan(edges[0] / width)
    return abs(value / exact - 1.0)


def test_gauss_2_resolves_a_lorentzian_from_narrow_spacings_on():
    # The worst over where the peak falls among the nodes: < 0.1 % from NARROW (2) spacings
    # wide on (0.09 %), 2.4 % at one spacing, 16 % at half of one: the narrower peaks need the
    # graded cells (bounds: the measured values with ~10 % margin).
    worst = lambda width: max(_gauss_2_on_lorentzian(width, s) for s in np.linspace(0, 1, 17)[:-1])
    assert worst(tw.NARROW) < 1e-3
    assert 0.02 < worst(1.0) < 0.027
    assert worst(0.5) > 0.15


@pytest.mark.parametrize("width", [1e-4, 1e-2, 0.3])
def test_the_mapped_rule_is_exact_for_the_lorentzian_times_a_slow_residue(width):
    # graded cells across a wave at a = 1.7 rad/m in an ordinary cell of 0.3 rad/m: the mapped
    # Gauss-2 rule integrates width / ((b - a)^2 + width^2) (1 + 0.3 (b - a)) over the graded
    # region to rounding (the linear part of the residue is odd about a, the Lorentzian is
    # exact in theta); the plain rule on the same cells is far off for the narrow ones.
    wave = tw.TrackWave(wavenumber=1.7, decay=-width, spacing=0.15)
    edges = tw.graded_edges(wave, 0.3)
    assert edges[0] == pytest.approx(1.7 - tw.EXTENT * 0.3) and edges[-1] == pytest.approx(1.7 + tw.EXTENT * 0.3)
    lo, hi = edges[:-1], edges[1:]
    nodes, weights = tw.mapped_gauss_2(lo, hi, np.full(lo.size, 1.7), np.full(lo.size, width))
    f = lambda b: width / ((b - 1.7) ** 2 + width ** 2) * (1 + 0.3 * (b - 1.7))
    exact = 2 * np.arctan(tw.EXTENT * 0.3 / width)
    assert np.sum(weights * f(nodes)) == pytest.approx(exact, rel=1e-12)
    # graded towards the wave: the innermost cells are as wide as the peak
    assert np.min(np.diff(edges)) == pytest.approx(min(width, tw.EXTENT * 0.3), rel=1e-9)


def test_zeros_of_a_smooth_function_are_found_from_samples_and_refined():
    # g(b) = (b - b_p)(1 + 0.2 b + 0.05 i b^2): a zero 1e-3 rad/m off the axis between nodes
    # 0.1 apart, its |1/g|^2 peak 200 times narrower than the spacing; and a wide one (4.02,
    # 0.25: 2.5 spacings) taken as estimated.
    poles = [1.2345 - 1e-3j, 4.02 + 0.25j]

    def g(b):
        b = np.asarray(b, dtype=float)
        return np.prod([b - p for p in poles], axis=0) * (1 + 0.2 * b + 0.05j * b ** 2)

    beta = np.arange(0.05, 6.0, 0.1)
    roots, spacing = tw.candidates(beta, g(beta))
    waves = tw.refine(roots, spacing, g)
    assert len(waves) == 2
    narrow, wide = waves
    # refined to ROOT_TOLERANCE of its half-width (the step before last moved it less)
    assert abs(narrow.wavenumber - 1.2345) < tw.ROOT_TOLERANCE * 1e-3 and narrow.narrow
    assert narrow.decay == pytest.approx(-1e-3, rel=tw.ROOT_TOLERANCE)
    # the quadratic through the nodes, within a few per cent of a spacing
    assert not wide.narrow and abs(complex(wide.wavenumber, wide.decay) - poles[1]) < 0.05 * 0.1


@pytest.fixture(scope="module")
def slab():
    return rv.TrackGround(rv.presets.track("sheng2004_slab"), rv.presets.ground("sheng2004"))


def _waves(track_ground, frequency):
    beta = np.linspace(0.05, 4.0, 80)               # 0.05 rad/m apart: the wave is narrower
    transfer, _ = track_ground.ground_transfer(beta, np.zeros(0), frequency)
    inverse = lambda b: 1.0 / track_ground.ground_transfer(np.asarray(b), np.zeros(0), frequency,
                                                           tolerance=tw.REFINE_TOLERANCE)[0]
    roots, spacing = tw.candidates(beta, 1.0 / transfer)
    return tw.refine(roots, spacing, inverse)


def test_the_slabs_wave_is_where_the_transfer_peaks(slab):
    # 84 Hz: the zero of 1/T_G against the maximum of |T_G| on a 1e-5 rad/m grid, and its
    # half-width against the half-power width of |T_G|^2 there. Not a pure Lorentzian: the
    # residue's slope moves the maximum by 6 % of the half-width (measured 1.5e-3 rad/m; bound
    # 10 %) and changes the half-power width by (measured) 2 % (bound 5 %).
    wave = min(_waves(slab, 84.0), key=lambda w: abs(w.wavenumber - 1.68))
    fine = np.arange(1.60, 1.76, 1e-5)
    power = np.abs(slab.ground_transfer(fine, np.zeros(0), 84.0, tolerance=1e-7)[0]) ** 2
    peak = fine[np.argmax(power)]
    above = fine[power > 0.5 * power.max()]
    assert wave.wavenumber == pytest.approx(peak, abs=0.1 * wave.width)
    assert wave.width == pytest.approx(0.5 * (above[-1] - above[0]), rel=0.05)
    assert wave.narrow                                   # 0.024 rad/m against 0.05 apart


def test_the_slabs_wave_is_undamped_at_86_7_hz_where_the_centreline_stiffness_is_active(slab):
    # The decay changes sign between 86.6 and 86.8 Hz (a real zero of 1/T_G between: |U|^2 is
    # not integrable there). The cause: k_G = 1 / H(beta, 0) has Im k_G < 0 at the wave
    # (centreline compatibility weights the passive G, Im G <= 0, with sinc(gamma b), which
    # changes sign), while the displacement averaged across the width (weight sinc^2) is
    # passive: Im < 0.
    below = min(_waves(slab, 86.6), key=lambda w: abs(w.wavenumber - 1.71))
    above = min(_waves(slab, 86.8), key=lambda w: abs(w.wavenumber - 1.71))
    assert below.decay < 0 < above.decay
    assert max(below.width, above.width) < 2e-3
    ground, b, beta = rv.presets.ground("sheng2004"), 1.35, 1.711
    y = np.linspace(0.0, b, 101)
    H = strip_load_response(ground, np.array([beta]), y, 86.7, half_width=b, tolerance=1e-6)[0]
    assert (1.0 / H[0]).imag < 0                         # active on the centreline
    assert np.trapezoid(H, y).imag < 0                   # passive across the width
