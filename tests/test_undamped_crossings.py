"""The crossings of undamped track-ground waves with the moving-load lines
(railvib.prediction.undamped_crossings): where k_G can be active, which frequencies the search
beyond the observed ones covers, the slab's wave found where it crosses back at 118.8 Hz, and
the levels of a band set equal to those of a wider request (which they were not while the
waves beyond the observation frequencies went unseen)."""

import numpy as np
import pytest

import railvib as rv
from railvib.ground.under_track import strip_load_response
from railvib.prediction import spectra as sp
from railvib.prediction import track_waves as tw
from railvib.prediction import undamped_crossings as uc
from railvib.track.critical_speed import CriticalSpeedWarning

GROUND = rv.presets.ground("sheng2004")
#: The contact half-width of the paper's tracks [m] (both 2.7 m wide).
HALF_WIDTH = 1.35
ROUGHNESS = rv.roughness.preset("combined_default")


def _model(track):
    return rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                         rv.TrackGround(rv.presets.track(track), GROUND))


def test_the_centreline_stiffness_is_passive_beyond_the_active_wavenumber():
    # The search looks for undamped waves only up to active_wavenumber, sqrt(k^2 - (pi/b)^2)
    # (k = 2 pi f / c_slow): Im H(beta, 0) weights the passive Im G with sinc(gamma b), which
    # is negative only beyond gamma = pi / b, and a radiated wave of G lies there only below
    # that wavenumber. The check on the Table 2 ground, 5-400 Hz: Im H (> 0 where k_G is
    # active) has the passive sign everywhere beyond it, nothing is active below c_slow / 2b
    # = 28.6 Hz, and the active region found (measured: at 47-222 Hz, up to 0.36 k) lies
    # well inside the bound - so the test can fail: it sees activity where there is some.
    slow = sp._slowest_wave_speed(GROUND)
    active = []
    for f in np.geomspace(5.0, 400.0, 40):
        k = 2 * np.pi * f / slow
        beta = np.linspace(0.005, 1.5, 150) * k
        H = strip_load_response(GROUND, beta, np.array([0.0]), f, half_width=HALF_WIDTH, tolerance=1e-5)[:, 0]
        bound = uc.active_wavenumber(f, slow, HALF_WIDTH)
        assert np.all(H.imag[beta > bound] < 0), f
        if np.any(H.imag > 0):
            active.append((f, beta[H.imag > 0].max() / k))
    assert uc.active_wavenumber(0.99 * slow / (2 * HALF_WIDTH), slow, HALF_WIDTH) == 0.0
    assert len(active) >= 3 and min(f for f, _ in active) > slow / (2 * HALF_WIDTH)
    assert max(s for _, s in active) < 0.5


@pytest.mark.parametrize("observed", [(0.84, 115.0), (44.0, 72.0)])
def test_the_search_covers_every_frequency_whose_crossings_can_meet_the_table(observed):
    # Brute force: on a fine (f, beta) grid, every wave that could be undamped (beta up to
    # active_wavenumber and WAVENUMBER_MAX) and whose excitation frequencies |f +- c beta /
    # 2 pi| fall in the table's range lies either in the observed range or within one
    # SEARCH_RATIO of a searched frequency (its crossing is bracketed), at a subcritical
    # speed, near the slowest Rayleigh speed and above it. The table's range (0.54-310 Hz)
    # and the first observed range (0.84-115 Hz) are those of the default heavier-track case
    # at 60 m/s; the second that of a 50-63 Hz request, searched below it too.
    slow = sp._slowest_wave_speed(GROUND)
    excitation = (0.54, 310.0)
    widened = (excitation[0] / uc.SEARCH_RATIO, excitation[1] * uc.SEARCH_RATIO)
    for speed in (25.0, 60.0, 75.0, 150.0):
        searched = uc.search_frequencies(observed, speed, slow, HALF_WIDTH, excitation)
        assert np.all(np.diff(searched) > 0) and not np.any((searched > observed[0]) & (searched < observed[1]))
        # nothing is searched where no crossing can meet the table
        assert all(uc.search_window(g, speed, slow, HALF_WIDTH, widened) is not None for g in searched)
        near = np.concatenate([searched, observed])
        relevant = []
        f = np.geomspace(1.0, 5000.0, 1500)
        for frequency in f[(f < observed[0]) | (f > observed[1])]:
            top = min(uc.active_wavenumber(frequency, slow, HALF_WIDTH), uc.WAVENUMBER_MAX)
            if top == 0.0:
                continue                    # k_G passive at every wavenumber: no undamped wave
            beta = np.linspace(0.0, top, 400)
            crossing = np.abs(frequency + np.multiply.outer([1.0, -1.0], speed * beta / (2 * np.pi)))
            if np.any((crossing >= excitation[0]) & (crossing <= excitation[1])):
                relevant.append(frequency)
                assert np.min(np.abs(np.log(near / frequency))) <= np.log(uc.SEARCH_RATIO) + 1e-12, (speed, frequency)
        assert max(relevant) > 2 * observed[1]
        if observed[0] > 30.0:
            assert min(relevant) < observed[0]


def test_the_slabs_wave_crosses_back_at_118_8_hz_and_the_search_finds_it():
    # The slab's wave, undamped from 86.70 Hz on (test_track_waves.py), is damped again from
    # 118.80 Hz (2.564 rad/m): the decay changes sign between 118.7 and 118.9 Hz on nodes
    # 0.05 rad/m apart, refined (independent of the search's nodes), where k_G is active. A
    # prediction of 1-63 Hz at 60 m/s, which observes nothing above 72 Hz, finds both
    # crossings by its search (their excitation frequencies, 70.4-143.3 Hz, are inside its
    # table): within 0.01 Hz and 2e-3 rad/m of the direct evaluation (the linear estimate in
    # a bracket of 0.2 % in f).
    slab = rv.TrackGround(rv.presets.track("sheng2004_slab"), GROUND)

    def wave(frequency):
        beta = np.linspace(0.05, 4.0, 80)
        transfer, _ = slab.ground_transfer(beta, np.zeros(0), frequency)
        return min(tw.waves_at(slab, frequency, beta, transfer), key=lambda w: abs(w.wavenumber - 2.56))

    below, above = wave(118.7), wave(118.9)
    assert below.decay > 0 > above.decay
    H = strip_load_response(GROUND, np.array([2.564]), np.array([0.0]), 118.8, half_width=HALF_WIDTH)[0, 0]
    assert (1.0 / H).imag < 0                            # active on the centreline
    p = _model("sheng2004_slab").predict(speed=60.0, distances=[10.0], roughness=ROUGHNESS, bands=(1.0, 63.0))
    (f_1, beta_1), (f_2, beta_2) = p.undamped_waves
    assert f_1 == pytest.approx(86.70, abs=0.01) and beta_1 == pytest.approx(1.711, abs=2e-3)
    assert f_2 == pytest.approx(118.80, abs=0.01) and beta_2 == pytest.approx(2.564, abs=2e-3)


@pytest.mark.parametrize("rows", [sp.FORCE_POINTS_PER_DECADE, 43])
def test_a_band_set_gives_the_levels_it_has_in_a_wider_request(monkeypatch, rows):
    # The slab at 60 m/s, 10 m, 1-63 Hz against the same bands of a 1-100 Hz request, at the
    # default 40 and at 43 table rows per decade. The 1-100 Hz run observes the wave undamped
    # at 86.70 Hz; the 1-63 Hz run, observing nothing above 72 Hz, finds it only by its
    # search (and both the crossing back at 118.80 Hz). Measured at 34-46 rows per decade:
    # <= 0.009 dB over all bands, the differences of two discretisations (the end band's
    # stencils, the table's rows elsewhere). Bound 0.05 dB, as for the table's rows
    # (test_rail_receptance_table.py). Without the search the jumps at 70.4 and 103.0 Hz were
    # interpolated across and the 63 Hz band moved with where the rows fell: 0.13 and 0.22 dB
    # off at 40 and 43 rows (0.005-0.25 dB at 34-46): more than 0.1 dB here.
    model = _model("sheng2004_slab")
    kw = dict(speed=60.0, distances=[10.0], roughness=ROUGHNESS, force_points_per_decade=rows)
    with pytest.warns(rv.UndampedWaveWarning):   # the 80 Hz band holds the crossing at 86.70 Hz
        wide = model.predict(bands=(1.0, 100.0), **kw)
    narrow = model.predict(bands=(1.0, 63.0), **kw)
    n = narrow.band_centres.size
    assert np.abs(narrow.level_total - wide.level_total[:, :n]).max() < 0.05
    monkeypatch.setattr(uc, "searched_waves", lambda track_ground, speed, slow, observations, *rest: list(observations))
    unseen = model.predict(bands=(1.0, 63.0), **kw)
    assert unseen.undamped_waves == ()
    assert abs(unseen.level_total[0, -1] - wide.level_total[0, n - 1]) > 0.1


def test_where_the_search_finds_nothing_the_levels_are_unchanged_bit_for_bit(monkeypatch):
    # The heavier track has no undamped wave: the search beyond the observation frequencies
    # (0.84-115 Hz observed here, searched to 1.3 kHz) finds none and the prediction is the
    # one without it, array for array.
    model = _model("sheng2004_heavier")
    kw = dict(speed=60.0, distances=[5.0, 20.0], roughness=ROUGHNESS, bands=(1.0, 100.0))
    with pytest.warns(CriticalSpeedWarning):   # 60 m/s is 0.71 x this track's critical speed
        p, timing = model.predict(return_timing=True, **kw)
        monkeypatch.setattr(uc, "searched_waves",
                            lambda track_ground, speed, slow, observations, *rest: list(observations))
        q = model.predict(**kw)
    assert timing["searched_frequencies"] > 10 and p.undamped_waves == ()
    for name in ("level_total", "level_error", "displacement_total"):
        assert np.array_equal(getattr(p, name), getattr(q, name)), name
