"""Fixed-point ground spectra (paper Eq. 24-35): the transform, the PSD factors, convergence
of the automatic discretisation, the band levels and the input checks."""

import warnings

import numpy as np
import pytest

import railvib as rv
from railvib import spectra as sp
from railvib.prediction.input_checks import roughness_coverage
from railvib.third_octave_bands import integrate_bands
from railvib.track.critical_speed import CriticalSpeedWarning

WINKLER = rv.WinklerFoundation(stiffness=1.0e8, damping=2.0e5)
SLOW = 77.0   # stands in for the slowest ground wave speed on the Winkler bed [m/s]


def winkler_model(count=1):
    return rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")] * count),
                         rv.TrackGround(rv.presets.track("sheng2004_lighter"), WINKLER))


def test_fixed_point_transform_eq24_against_the_moving_frame_line():
    # S(f; Omega) = (1/c) U(beta*, 0, 2 pi f) sum_l P_l exp(-i beta* a_l) against the time
    # transform of Eq. 23 at x = 0 computed from the moving-frame ground line w_G(xi) (one FFT
    # of the engine): W(f) = (1/c) sum_l P_l exp(-i beta* a_l) int w_G(xi) exp(-i beta* xi) dxi.
    m = winkler_model()
    tg, c, f0 = m.track_ground, 30.0, 20.0
    P = m.wheel_rail_response([f0], c, 1.0).force[0]
    line = tg.ground_receptance_line(f0, c, half_length=400.0, y=0.0, spacing=0.05)
    for f in [15.0, 20.0, 31.5]:
        beta_star = (2 * np.pi * (f0 - f)) / c
        array = np.sum(P * np.exp(-1j * beta_star * m.axle_positions))
        direct = np.sum(line.values * np.exp(-1j * beta_star * line.x)) * (line.x[1] - line.x[0]) / c * array
        _, transfer = tg.rail_stiffness(np.array([beta_star]), f)
        H = rv.strip_load_response(WINKLER, np.array([beta_star]), 0.0, f)
        spectral = transfer[0] * H[0] / c * array
        # 1e-5: the line carries the engine's 1e-6 tolerance; the sum over the line is exact
        # for its band-limited samples (observed 3e-6 at most).
        assert abs(direct / spectral - 1) < 1e-5


def test_a_single_harmonic_reproduces_the_deterministic_response():
    # A harmonic A cos(beta0 x + phi), mean square A^2/2, spread over a narrow band (+-1 %) of
    # one-sided G_n with that mean square: Eq. 33 must give the phase-averaged |W(f)|^2 =
    # (A^2/4)(|S(f; Omega0)|^2 + |S(f; -Omega0)|^2), each S a deterministic response (Eq. 22 and
    # Eq. 24 at one Omega). A factor 2 in G_n vs P_z or a missing 1/2pi would be off by >= 2.
    m = winkler_model()
    tg, c = m.track_ground, 30.0
    n0, A, eps = 20.0 / 30.0, 1e-4, 0.01
    G = (A ** 2 / 2) / (2 * eps * n0)
    rough = rv.roughness.from_psd([n0 * (1 - eps), n0 * (1 + eps)], [G, G])
    f = np.array([15.0, 20.0, 25.0])

    def phase_averaged(n):
        out = 0.0
        for sign in (1, -1):
            omega = sign * 2 * np.pi * c * n
            P = m.wheel_rail_response([omega / (2 * np.pi)], c, 1.0).force[0]
            beta_star = (omega - 2 * np.pi * f) / c
            _, T = tg.rail_stiffness(beta_star, f)
            H = np.array([rv.strip_load_response(WINKLER, b, 0.0, fi) for b, fi in zip(beta_star, f)])
            S = T * H / c * (np.exp(-1j * beta_star[:, None] * m.axle_positions[None]) @ P)
            out = out + np.abs(S) ** 2
        return A ** 2 / 4 * out

    ns = n0 * (1 + eps * np.linspace(-1, 1, 21))
    reference = np.trapezoid([phase_averaged(n) for n in ns], ns, axis=0) / (ns[-1] - ns[0])
    settings = sp._Settings(frequencies_per_band=4, quadrature_points=800, force_points_per_decade=80,
                            ground_tolerance=1e-4)
    result = sp._spectra(m, c, np.array([0.0]), rough, rv.ThirdOctaveBands(12.5, 31.5), settings, SLOW)
    freq, dynamic = result.frequency, result.dynamic
    # 4 %: the box edges fall inside quadrature cells (about 1 cell in 60 across the band);
    # observed <= 1.6 %.
    np.testing.assert_allclose(np.interp(f, freq, dynamic[0]), reference, rtol=0.04)


def _levels(m, c, rough, bands, settings):
    result = sp._spectra(m, c, np.array([0.0]), rough, bands, settings, SLOW)
    energy = sp._band_energy(result.frequency, result.dynamic + result.quasi, bands)
    return 10 * np.log10(energy[0])


def test_discretisation_converges_under_refinement():
    # Each of the three discretisation parameters doubled from a coarse start: the change in
    # the band levels must shrink, and the defaults must sit within 0.1 dB of the doubled run.
    m = winkler_model()
    rough = rv.roughness.preset("combined_default")
    bands = rv.ThirdOctaveBands(2.0, 63.0)
    c = 40.0
    base = dict(frequencies_per_band=sp.FREQUENCIES_PER_BAND, quadrature_points=sp.QUADRATURE_POINTS,
                force_points_per_decade=sp.FORCE_POINTS_PER_DECADE, ground_tolerance=1e-4)
    reference = _levels(m, c, rough, bands, sp._Settings(**base))
    for key in ("frequencies_per_band", "quadrature_points", "force_points_per_decade"):
        changes = []
        for factor in (0.25, 0.5, 2.0):
            options = dict(base)
            options[key] = max(1, int(base[key] * factor))
            changes.append(np.abs(_levels(m, c, rough, bands, sp._Settings(**options)) - reference).max())
        coarse, half, double = changes
        print(key, changes)
        assert double < 0.1, (key, changes)          # the defaults are converged to 0.1 dB
        assert half <= max(coarse, 0.02), (key, changes)


def _layered_model_with_winkler_rail(track="sheng2004_lighter"):
    # The layered ground for the fixed-point spectra, but the rail receptances (the only
    # moving-load call) taken from a Winkler bed: fast, and enough to test the plumbing of
    # predict (levels, passby time, shapes). The physics tests are above.
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track(track), rv.presets.ground("sheng2004")))
    stand_in = winkler_model()
    m.rail_receptance_table = stand_in.rail_receptance_table
    return m


def test_prediction_levels_and_their_conventions():
    m = _layered_model_with_winkler_rail()
    rough = rv.roughness.preset("combined_default")
    p = m.predict(speed=30.0, distances=[5.0, 20.0], roughness=rough, bands=rv.ThirdOctaveBands(4.0, 16.0),
                  frequencies_per_band=2, quadrature_points=24, force_points_per_decade=10)
    assert p.level_total.shape == (2, 7) and p.band_centres.shape == (7,)
    assert p.passby_time == pytest.approx(m.train.length / 30.0)
    assert p.reference_velocity == 1e-9
    # energies add: total = quasi-static (+) dynamic, each below the total
    np.testing.assert_allclose(10 ** (p.level_total / 10),
                               10 ** (p.level_quasistatic / 10) + 10 ** (p.level_dynamic / 10), rtol=1e-9)
    # exposure = level + 10 lg(T / 1 s)
    np.testing.assert_allclose(p.exposure_total, p.level_total + 10 * np.log10(p.passby_time), atol=1e-9)
    # the receiver farther away gets less (this ground attenuates between 5 and 20 m)
    assert np.all(p.level_total[1] < p.level_total[0])
    # velocity spectra (Eq. 34) and re-banding within the computed range
    np.testing.assert_allclose(p.velocity_total, (2 * np.pi * p.frequency) ** 2 * p.displacement_total)
    np.testing.assert_allclose(p.levels(rv.ThirdOctaveBands(5.0, 10.0)), p.level_total[:, 1:5], atol=1e-9)
    with pytest.raises(ValueError, match="bands"):
        p.levels(rv.ThirdOctaveBands(20.0, 31.5))
    # a passby time doubles -> levels 3.01 dB lower
    q = m.predict(speed=30.0, distances=[5.0, 20.0], roughness=rough, bands=rv.ThirdOctaveBands(4.0, 16.0),
                  frequencies_per_band=2, quadrature_points=24, force_points_per_decade=10,
                  passby_time=2 * p.passby_time)
    np.testing.assert_allclose(q.level_total, p.level_total - 10 * np.log10(2), atol=1e-9)
    # threads share out independent frequencies: the same numbers, bit for bit
    r = m.predict(speed=30.0, distances=[5.0, 20.0], roughness=rough, bands=rv.ThirdOctaveBands(4.0, 16.0),
                  frequencies_per_band=2, quadrature_points=24, force_points_per_decade=10, threads=2)
    s = m.predict(speed=30.0, distances=[5.0, 20.0], roughness=rough, bands=rv.ThirdOctaveBands(4.0, 16.0),
                  frequencies_per_band=2, quadrature_points=24, force_points_per_decade=10, threads=1)
    assert np.array_equal(r.displacement_total, p.displacement_total)
    assert np.array_equal(s.displacement_total, p.displacement_total)


@pytest.mark.parametrize("kwargs,needle", [
    (dict(speed=0.0), "speed"),
    (dict(speed=-5.0), "speed"),
    (dict(speed=np.nan), "speed"),
    (dict(distances=[[5.0, 10.0]]), "distances"),    # (0 is accepted: the centreline)
    (dict(distances=[-5.0]), "distances"),
    (dict(distances=[np.inf]), "distances"),
    (dict(distances=[]), "distances"),
    (dict(threads=0), "threads"),
    (dict(bands=rv.ThirdOctaveBands(0.5, 10.0)), "bands"),
    (dict(bands=rv.ThirdOctaveBands(100.0, 400.0)), "bands"),
    (dict(bands=[3.0, 7.0]), "bands"),
    (dict(roughness="combined_default"), "roughness"),
    (dict(passby_time=0.0), "passby_time"),
    (dict(reference_velocity=0.0), "reference_velocity"),
    (dict(quadrature_points=0), "quadrature_points"),
])
def test_bad_input(kwargs, needle):
    m = _layered_model_with_winkler_rail()
    args = dict(speed=30.0, distances=[5.0], roughness=rv.roughness.preset("combined_default"))
    args.update(kwargs)
    with pytest.raises(ValueError, match=needle):
        m.predict(**args)


def test_winkler_ground_and_pointlike_train_are_refused():
    rough = rv.roughness.preset("combined_default")
    with pytest.raises(ValueError, match="LayeredGround"):
        winkler_model().predict(speed=30.0, distances=[5.0], roughness=rough)
    single = rv.TrainModel(rv.Train([rv.presets.vehicle("sheng2004_single_axle")]),
                           rv.TrackGround(rv.presets.track("sheng2004_lighter"), rv.presets.ground("sheng2004")))
    with pytest.raises(ValueError, match="passby_time"):
        single.predict(speed=30.0, distances=[5.0], roughness=rough)


def test_beta_star_quadrature_converges_on_the_layered_ground():
    # The band where the default rule was weakest (40 Hz at 20 m: a guided-wave peak near
    # beta* = 0 with ~4 nodes across its half-power width). Two Gauss points per cell: the
    # default 48 points sit within 0.06 dB of 192 (measured 0.058 over 1-100 Hz against a
    # 384-point reference); midpoints were 0.21 dB off. 0.1 dB is the converged-to claim.
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    kw = dict(speed=60.0, distances=[20.0], roughness=rv.roughness.preset("combined_default"),
              bands=rv.ThirdOctaveBands(31.5, 50.0))
    default = m.predict(**kw)
    refined = m.predict(quadrature_points=4 * sp.QUADRATURE_POINTS, **kw)
    assert np.abs(default.level_total - refined.level_total).max() < 0.1


def test_array_factor_null_band_converges_in_frequencies_per_band():
    # 25 m/s, 10 m, the 5 Hz band holds the null of the bogie wheelbase (c / (4 x 1.3 m) =
    # 4.8 Hz), where the axles' nearly coherent forces cancel by 20-25 dB, so the result is
    # what is left of large terms. Between coarse frequencies the wrong interpolation interval
    # once made it 8 dB high (-129.8 against -138.2 dB); now 4 per band is within 0.15 dB of 24
    # (measured 0.12). Bound 0.3 dB.
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    kw = dict(speed=25.0, distances=[10.0], roughness=rv.roughness.preset("combined_default"),
              bands=rv.ThirdOctaveBands(5.0, 5.0))
    default, refined = m.predict(**kw), m.predict(frequencies_per_band=24, **kw)
    assert abs(default.level_dynamic[0, 0] - refined.level_dynamic[0, 0]) < 0.3


@pytest.mark.parametrize("speed,distance,band,part,was", [
    (83.0, 20.0, 40.0, "level_dynamic", 0.74),    # the ground's waves beat at 20 m (4.1 Hz period)
    (60.0, 5.0, 2.0, "level_quasistatic", 1.0),   # the quasi-static |U|^2 passes through zero
])
def test_observation_frequencies_converge_where_the_factors_vary_fast(speed, distance, band, part, was):
    # Against 4x the coarse frequencies. Before the beat rule (twice the points where a band
    # is wider than the beat period) and the fine subdivisions of every coarse interval these
    # bands were off by `was` dB; now within 0.05 dB (measured <= 0.04 over 1-100 Hz at 25, 60
    # and 83 m/s, 5-20 m, against 24 per band). Bound 0.15 dB.
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    kw = dict(speed=speed, distances=[distance], roughness=rv.roughness.preset("combined_default"),
              bands=rv.ThirdOctaveBands(band, band))
    default = getattr(m.predict(**kw), part)[0, 0]
    refined = getattr(m.predict(frequencies_per_band=4 * sp.FREQUENCIES_PER_BAND, **kw), part)[0, 0]
    assert abs(default - refined) < 0.15, (default, refined)


CHEAP = dict(frequencies_per_band=2, quadrature_points=24, force_points_per_decade=10)


def test_roughness_that_misses_a_bands_wavelengths_is_reported():
    # Measured roughness over the 1.0 to 0.1 m bands (0.891 to 0.0891 m at the band edges). At
    # 30 m/s band f needs the wavelengths 30/f across it: 16 and 20 Hz none of them, 25 Hz
    # (1.065 to 1.34 m) the 1.065 to 1.122 m part, 22.9 % of the band in ln(lambda), 31.5 and
    # 40 Hz all. Such a roughness once removed the dynamic part of those bands silently.
    m = _layered_model_with_winkler_rail()
    wavelengths = rv.ThirdOctaveBands(1.0, 10.0).nominal / 10.0
    measured = rv.roughness.from_band_levels(wavelengths, np.zeros(wavelengths.size))
    with pytest.warns(rv.RoughnessCoverageWarning, match=r"16-20 Hz.*25 Hz \(23 %\)") as caught:
        p = m.predict(speed=30.0, distances=[5.0], roughness=measured, bands=(16.0, 40.0), **CHEAP)
    assert "roughness" in str(caught[0].message) and "30 m/s" in str(caught[0].message)
    # 25 Hz: lambda from 30/10^1.45 to 10^0.05 m covered of 30/10^1.45 to 30/10^1.35, in lg
    expected = [0.0, 0.0, (0.05 - (np.log10(30.0) - 1.45)) / 0.1, 1.0, 1.0]
    np.testing.assert_allclose(p.roughness_coverage, expected, rtol=1e-12, atol=1e-12)
    # a roughness that covers every band gives coverage 1 and no warning
    rough = rv.roughness.preset("combined_default")
    np.testing.assert_array_equal(roughness_coverage(rough, rv.ThirdOctaveBands(1.0, 80.0), 25.0),
                                  np.ones(20))


def test_a_receiver_on_the_centreline_is_computed_and_flagged():
    # H(beta, 0, omega) exists (it is the k_G of the track): y = 0 is the ground surface under
    # the track's centre. Its |U|^2 falls algebraically in beta*, not like exp(-2 |beta*| y), so
    # the cutoff takes y >= MIN_DECAY_DISTANCE; halving that (the cutoff 2 k_s + 32 -> 64 rad/m)
    # moved nothing by more than 0.01 dB (measured 0.006 at 25 m/s, 1-80 Hz, on the Table 2
    # ground beneath the heavier track; bound 0.05 dB here).
    m = _layered_model_with_winkler_rail()
    rough = rv.roughness.preset("combined_default")
    kw = dict(speed=30.0, distances=[0.0, 5.0], roughness=rough, bands=(4.0, 16.0), **CHEAP)
    with pytest.warns(rv.ReceiverOnTrackWarning, match=r"distances: the receiver\(s\) at 0 m .*1.35 m"):
        p = m.predict(**kw)
    assert np.all(np.isfinite(p.level_total))
    # under the track the ground moves more than 5 m away
    assert np.all(p.level_total[0] > p.level_total[1])
    with pytest.warns(rv.ReceiverOnTrackWarning):
        old, sp.MIN_DECAY_DISTANCE = sp.MIN_DECAY_DISTANCE, sp.MIN_DECAY_DISTANCE / 4
        try:
            finer = m.predict(**kw)
        finally:
            sp.MIN_DECAY_DISTANCE = old
    assert np.abs(finer.level_total - p.level_total).max() < 0.05


def test_the_one_sided_psd_integrates_to_the_band_level(tmp_path):
    # velocity_total is the two-sided energy spectral density of the passby; integrated over
    # positive frequencies, as anyone would, it gives levels 3.01 dB low. The exported one-sided
    # PSD over T, 2 (2 pi f)^2 P_w / T [(m/s)^2/Hz], integrates to the band's mean square.
    import csv
    from railvib import results
    m = _layered_model_with_winkler_rail()
    p = m.predict(speed=30.0, distances=[5.0], roughness=rv.roughness.preset("combined_default"),
                  bands=(4.0, 16.0), **CHEAP)
    bands = rv.ThirdOctaveBands(4.0, 16.0)
    np.testing.assert_allclose(10 * np.log10(integrate_bands(
        p.frequency, p.velocity_psd_total, bands) / p.reference_velocity ** 2), p.level_total, atol=1e-9)
    # ... and so does the file: the trapezoid rule on the written samples between the band edges
    with results.write_spectra_csv(tmp_path / "s.csv", p).open() as stream:
        rows = list(csv.DictReader(stream))
    f = np.array([float(r["frequency [Hz]"]) for r in rows])
    psd = np.array([float(r["velocity_psd_one_sided_total [(m/s)^2/Hz]"]) for r in rows])
    assert np.all(np.diff(f) > 1e-12 * f[1:])             # each frequency once, band edges too
    for j, (lower, upper) in enumerate(zip(bands.lower_edges, bands.upper_edges)):
        inside = (f >= lower * (1 - 1e-12)) & (f <= upper * (1 + 1e-12))
        assert abs(f[inside][0] / lower - 1) < 1e-12 and abs(f[inside][-1] / upper - 1) < 1e-12
        level = 10 * np.log10(np.trapezoid(psd[inside], f[inside]) / p.reference_velocity ** 2)
        assert level == pytest.approx(p.level_total[0, j], abs=1e-9)


def test_predict_takes_first_and_last_band_and_defaults_to_the_scenarios_bands():
    # bands = (1.0, 80.0) as in a scenario file; the default the same 1-80 Hz as railvib run.
    assert sp._check_bands((1.0, 80.0)) == rv.ThirdOctaveBands(1.0, 80.0)
    assert sp._check_bands(None) == rv.ThirdOctaveBands(1.0, 80.0) == rv.ThirdOctaveBands(*sp.DEFAULT_BANDS)
    from railvib.scenario import default_scenario
    assert default_scenario().outputs.bands == sp.DEFAULT_BANDS
    with pytest.raises(ValueError, match="bands must lie within the computed range 1-250 Hz"):
        sp._check_bands((1.0, 315.0))


def test_a_narrow_wave_gets_graded_cells_wherever_it_lies():
    # The beta* rule at 86 Hz on the Table 2 ground (nodes k_s / 48 = 0.15 rad/m apart) on
    # w / ((|b| - a)^2 + w^2), even in b like |U|^2, with w = 0.005 rad/m (the slab's wave
    # near 86 Hz): the ordinary rule errs by up to tens of per cent depending on where a falls
    # among the nodes (measured > 40 % over these a); with the wave's graded cells the rule is
    # within 1e-5 for every a (exact on the graded cells; what is left, measured 3e-6, is the
    # peak's tail w / d^2 on the ordinary cells beyond them).
    omega, c, slow, w = 2 * np.pi * 86.0, 25.0, 77.2, 0.005
    errors, graded = [], []
    for a in np.linspace(1.60, 1.75, 7):
        wave = rv.prediction.track_waves.TrackWave(a, -w, omega / slow / sp.QUADRATURE_POINTS)
        for waves, out in (((), errors), ((wave,), graded)):
            b, weight = sp._nodes(omega, c, slow, 5.0, 20.0, sp.QUADRATURE_POINTS, (), waves)
            outer = sp._edges(omega, slow, 5.0, 20.0, sp.QUADRATURE_POINTS)[-1]
            exact = 2 * (np.arctan((outer - a) / w) + np.arctan(a / w))
            out.append(abs(np.sum(weight * w / ((np.abs(b) - a) ** 2 + w ** 2)) / exact - 1))
    assert max(errors) > 0.4
    assert max(graded) < 1e-5


def test_the_slab_band_of_its_narrow_wave_converges_and_its_error_is_bounded():
    # The slab at 25 m/s: its track-ground wave is 0.04-0.08 rad/m wide at 44-63 Hz where the
    # nodes are 0.08-0.1 apart (0.5-0.8 spacings), and its forces couple the axles 16-19 m
    # apart. Before the graded cells, the waves followed in frequency and the observation
    # forces, the 50 Hz band at 5 m was 0.20 dB off a run with 4 x the nodes and 4 x the
    # frequencies (106.917 against 106.721 dB, 40-63 Hz asked); now within 0.05 dB (measured
    # 0.040 with 40-50 Hz asked, 0.021 with 40-63 Hz; every band and receiver of 40-63 Hz at
    # 5-20 m within 0.06). Bound 0.1 dB, the converged-to claim; and the level_error of every
    # band bounds its difference.
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track("sheng2004_slab"), rv.presets.ground("sheng2004")))
    kw = dict(speed=25.0, distances=[5.0], roughness=rv.roughness.preset("combined_default"), bands=(40.0, 50.0))
    default = m.predict(**kw)
    refined = m.predict(quadrature_points=4 * sp.QUADRATURE_POINTS, frequencies_per_band=4 * sp.FREQUENCIES_PER_BAND,
                        **kw)
    difference = np.abs(default.level_total - refined.level_total)
    assert difference.max() < 0.1, difference
    assert np.all(difference <= default.level_error), (difference, default.level_error)
    # no wave is undamped in these bands; the two found beyond them (86.70 and 118.80 Hz:
    # test_undamped_crossings.py) only cut the rail-receptance table
    assert [round(f, 1) for f, _ in default.undamped_waves] == [86.7, 118.8]


def test_an_undamped_track_ground_wave_is_reported_and_its_band_unbounded():
    # The slab's wave crosses the real axis at 86.70 Hz, 1.711 rad/m (tests/test_track_waves.py
    # shows why): the 80 Hz band's energy is unbounded in the model. It is said (warning,
    # undamped_waves) and its level_error is inf; the level itself stays finite. The same wave
    # crosses back at 118.80 Hz, beyond the 100 Hz band (upper edge 112.2 Hz): reported, as a
    # crossing the rail-receptance table is cut at, with no warning.
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track("sheng2004_slab"), rv.presets.ground("sheng2004")))
    with pytest.warns(rv.UndampedWaveWarning, match=r"undamped at 86.7\d Hz .*80 Hz band"):
        p = m.predict(speed=25.0, distances=[5.0], roughness=rv.roughness.preset("combined_default"),
                      bands=(63.0, 100.0))
    (frequency, wavenumber), beyond = p.undamped_waves
    assert frequency == pytest.approx(86.70, abs=0.02) and wavenumber == pytest.approx(1.711, abs=2e-3)
    assert beyond[0] > p.band_centres[-1] * 10 ** 0.05
    assert np.isinf(p.level_error[0, 1]) and np.all(np.isfinite(p.level_error[0, [0, 2]]))
    assert np.all(np.isfinite(p.level_total))


def test_the_error_estimate_bounds_an_under_resolved_band():
    # Where the internal estimate exceeds the floor it must still bound the error: the soft
    # soil at 83 m/s (supercritical), the quasi-static field radiating, at 2 observation
    # frequencies per band instead of 4. Against 8 per band (within 0.006 dB of 16 there): the
    # 16 and 20 Hz bands at 20 m are off by (measured) 0.09 and 0.21 dB, their level_error
    # 0.33 and 0.61 dB.
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track("mezher2016"), rv.presets.ground("mezher2016")))
    kw = dict(speed=83.0, distances=[20.0], roughness=rv.roughness.preset("combined_default"), bands=(16.0, 20.0))
    with pytest.warns(CriticalSpeedWarning):
        coarse = m.predict(frequencies_per_band=2, **kw)
        refined = m.predict(frequencies_per_band=8, **kw)
    difference = np.abs(coarse.level_total - refined.level_total)
    assert np.any(coarse.level_error > sp.ERROR_FLOOR)
    assert np.all(difference <= coarse.level_error), (difference, coarse.level_error)


@pytest.mark.parametrize("track,ground,speed,distance,bands", [
    ("sheng2004_lighter", "sheng2004", 60.0, 20.0, (40.0, 40.0)),   # the ground's waves beat at 20 m
    ("sheng2004_heavier", "sheng2004", 83.0, 10.0, (80.0, 80.0)),
    ("mezher2016", "mezher2016", 83.0, 20.0, (20.0, 20.0)),          # supercritical: the Mach cone
])
def test_every_track_preset_converges_where_it_was_worst(track, ground, speed, distance, bands):
    # The light version of bench/bench_convergence.py (every preset, 25/60/83 m/s, 5-20 m,
    # 1-80 Hz): the band and receiver where each track was furthest from 4 x the beta* points
    # and 4 x the observation frequencies (0.074, 0.074 and, before the quasi-static midpoints,
    # 0.196 dB; now 0.014 dB for the soft soil); the slab's worst band is in
    # test_the_slab_band_of_its_narrow_wave_converges_and_its_error_is_bounded. Bound 0.1 dB,
    # the converged-to claim; and the level_error bounds the difference.
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                      rv.TrackGround(rv.presets.track(track), rv.presets.ground(ground)))
    kw = dict(speed=speed, distances=[distance], roughness=rv.roughness.preset("combined_default"), bands=bands)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CriticalSpeedWarning)   # 83 m/s is near or above these critical speeds
        default = m.predict(**kw)
        refined = m.predict(quadrature_points=4 * sp.QUADRATURE_POINTS,
                            frequencies_per_band=4 * sp.FREQUENCIES_PER_BAND, **kw)
    difference = np.abs(default.level_total - refined.level_total)
    assert difference.max() < 0.1 and np.all(difference <= default.level_error), (difference, default.level_error)


def test_the_dominant_eigenpairs_are_those_of_eigh():
    # power iteration from the column of largest diagonal (sp._dominant_eigenpairs) against
    # numpy's eigh: nearly coherent matrices (second eigenvalue ~1e-2 of the first, as the
    # trains' D) converge; an identity (equal eigenvalues: no convergence) goes to eigh; a
    # zero matrix gives 0. Rounding only: 1e-13 (measured ~1e-15).
    rng = np.random.default_rng(4)
    q = rng.standard_normal((30, 40)) + 1j * rng.standard_normal((30, 40))
    r = rng.standard_normal((30, 40, 3)) + 1j * rng.standard_normal((30, 40, 3))
    D = q[:, :, None] * np.conj(q[:, None, :]) + 0.02 * np.matmul(r, np.conj(np.swapaxes(r, 1, 2)))
    D = np.concatenate([D, np.zeros((1, 40, 40)), np.eye(40)[None]])
    values, vectors = sp._dominant_eigenpairs(D.astype(complex))
    w, v = np.linalg.eigh(D)
    np.testing.assert_allclose(values, w[:, -1], rtol=1e-13, atol=0)
    overlap = np.abs(np.einsum("ni,ni->n", np.conj(v[:, :, -1]), vectors))
    np.testing.assert_allclose(overlap[:-2], 1.0, atol=1e-13)
    assert values[-2] == 0 and not np.any(vectors[-2])
    np.testing.assert_allclose(np.linalg.norm(vectors[-1]), 1.0)
