"""Passby time histories (railvib.prediction.passby): the record's conventions, the input
checks, and consistency with the spectral model (predict) in band energy.

How many realisations. The band energy of one passby is a sum over the FFT bins of a band of
|X(f_j)|^2, each bin a sum of many harmonics with independent phases, so |X(f_j)|^2 is close
to exponentially distributed (chi^2 with 2 degrees of freedom, relative spread 1). The bins
are not independent: the vibration lasts an effective time T_e much shorter than the record,
so a band of width B holds n ~ B T_e independent terms and the relative spread of one
realisation's band energy is 1/sqrt(n); the mean of R realisations spreads by 1/sqrt(n R).
Measured (Mk 3, heavier track, Table 2 ground, 25 and 60 m/s, 5-20 m, 2-80 Hz): the
coefficient of variation of one realisation is 0.45-1.0, n = 1-5 - the low bands are short
(B = 0.46 Hz at 2 Hz) and at high frequencies the vibration lasts only while the axles pass.
For the worst band (n = 1) to stay within 0.5 dB (-10.9 % in energy) at three standard
deviations, 1/sqrt(R) <= 0.109 / 3: R >= 760. The full cases use 800 realisations; the quick
one uses bands with n >= 2 and 300 (its spread, 0.75/sqrt(300) = 4.3 %, is 0.19 dB).
"""

import numpy as np
import pytest

import railvib as rv
from railvib.conventions import TWO_PI

ROUGHNESS = rv.roughness.preset("combined_default")


@pytest.fixture(scope="module")
def mk3():
    return rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                         rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))


@pytest.fixture(scope="module")
def small(mk3):
    return mk3.passby(60.0, [8.0, 12.0], ROUGHNESS, realisations=3, seed=11, bands=rv.ThirdOctaveBands(10, 31.5))


def test_record_layout_and_defaults(mk3, small):
    p = small
    n = p.time.size
    assert p.displacement.shape == p.velocity.shape == p.acceleration.shape == (3, 2, n)
    assert p.displacement_quasistatic.shape == (2, n)
    # the upper edge of the 31.5 Hz band is 35.48 Hz: 2.5 x that, rounded up to 10 Hz
    assert p.sample_rate == 90.0
    slowest = 77.0  # the Table 2 layer's Rayleigh speed [m/s]
    assert p.lead_in == pytest.approx(5.0 + 12.0 / slowest, rel=1e-3)
    # t = 0 when the leading axle (a_1 = 0) passes x = 0; the record starts a lead-in before
    assert p.time[0] == pytest.approx(-p.lead_in)
    span = 18.6 / 60.0
    assert p.duration >= 2 * p.lead_in + span
    assert np.allclose(np.diff(p.time), 1.0 / p.sample_rate)
    assert p.frequency_range == pytest.approx((10 ** 0.95, 10 ** 1.55))
    assert p.passby_time == pytest.approx(23.0 / 60.0)


def test_derivatives_parts_and_seed(mk3, small):
    p = small
    # velocity and acceleration are i 2 pi f and -(2 pi f)^2 times the displacement's spectrum
    f = np.fft.rfftfreq(p.time.size, 1.0 / p.sample_rate)
    d, v, a = (np.fft.rfft(x, axis=-1) for x in (p.displacement, p.velocity, p.acceleration))
    scale = np.abs(v).max()
    assert np.abs(v - 1j * TWO_PI * f * d).max() < 1e-9 * scale
    assert np.abs(a - 1j * TWO_PI * f * v).max() < 1e-9 * np.abs(a).max()
    # nothing outside the bands (but the bins whose cells reach into them)
    df = f[1] - f[0]
    outside = (f + df / 2 <= p.frequency_range[0]) | (f - df / 2 >= p.frequency_range[1])
    assert np.abs(d[..., outside]).max() < 1e-12 * np.abs(d).max()
    # realisations differ; the same seed gives the same records
    assert not np.allclose(p.displacement[0], p.displacement[1])
    again = mk3.passby(60.0, [8.0, 12.0], ROUGHNESS, realisations=3, seed=p.seed, bands=rv.ThirdOctaveBands(10, 31.5))
    np.testing.assert_array_equal(again.displacement, p.displacement)
    # the dynamic part is the total less the quasi-static part
    np.testing.assert_allclose(p.displacement_dynamic, p.displacement - p.displacement_quasistatic[None])


def test_the_passby_is_inside_the_record(small):
    # the vibration is concentrated while the train passes: the first second of the lead-in
    # holds a small share of the energy of the velocity, quasi-static and dynamic
    p = small
    early = p.time < p.time[0] + 1.0
    for record in (p.velocity_quasistatic, p.velocity_dynamic):
        energy = record ** 2
        assert np.all(energy[..., early].sum(-1) < 1e-2 * energy.sum(-1))


def test_bad_input(mk3):
    bands = rv.ThirdOctaveBands(10, 31.5)
    with pytest.raises(ValueError, match=r"sample_rate \[Hz\].*70\.9"):
        mk3.passby(60.0, 10.0, ROUGHNESS, bands=bands, sample_rate=60.0)
    with pytest.raises(ValueError, match=r"duration \[s\]"):
        mk3.passby(60.0, 10.0, ROUGHNESS, bands=bands, duration=2.0)
    with pytest.raises(ValueError, match="realisations"):
        mk3.passby(60.0, 10.0, ROUGHNESS, bands=bands, realisations=0)
    with pytest.raises(ValueError, match="bands"):
        mk3.passby(60.0, 10.0, ROUGHNESS, bands=rv.ThirdOctaveBands(0.5, 10))
    with pytest.raises(ValueError, match="speed"):
        mk3.passby(0.0, 10.0, ROUGHNESS, bands=bands)


def _compare(mk3, speed, distances, bands, realisations, seed):
    """(worst |mean band level - predict's level_total| over bands within 40 dB of the
    maximum, worst |quasi-static band level - level_quasistatic| likewise) [dB]."""
    prediction = mk3.predict(speed, distances, ROUGHNESS, bands=bands)
    p = mk3.passby(speed, distances, ROUGHNESS, realisations=realisations, seed=seed, bands=bands)
    # apples to apples: the band energy of each record over the whole record is the energy
    # per passby, divided by the same T (the train length / speed) as the prediction
    assert p.passby_time == prediction.passby_time
    mean = 10 * np.log10(p.band_energy("total").mean(axis=0) / (p.passby_time * p.reference_velocity ** 2))
    counted = prediction.level_total >= prediction.level_total.max(axis=1, keepdims=True) - 40.0
    total = np.abs(mean - prediction.level_total)[counted].max()
    quasi_counted = prediction.level_quasistatic >= prediction.level_quasistatic.max(axis=1, keepdims=True) - 40.0
    quasi = np.abs(p.levels("quasistatic") - prediction.level_quasistatic)[quasi_counted].max()
    return total, quasi


def test_ensemble_matches_the_spectral_model_quick(mk3):
    # bands with n >= 2 terms per realisation and 300 realisations (module docstring); the
    # quasi-static part, deterministic, within 0.05 dB here (the FFT grid against the spectral
    # model's fine grid: test_quasistatic_record_converges_to_the_spectral_model)
    total, quasi = _compare(mk3, 60.0, [10.0], rv.ThirdOctaveBands(31.5, 80), 300, 7)
    assert total < 0.5
    assert quasi < 0.05


def test_a_wave_narrower_than_the_records_nodes_is_said(mk3):
    """The slab's track-ground wave (half-width down to 1e-3 rad/m near 86.7 Hz, where it is
    undamped) falls between the records' ground nodes (0.14 rad/m apart): a ConvergenceWarning
    names the bands. The heavier track's waves there (half-widths of 0.2 rad/m against nodes
    0.12 apart) are followed: no warning (passby.UNRESOLVED says where the line is drawn)."""
    slab = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                         rv.TrackGround(rv.presets.track("sheng2004_slab"), rv.presets.ground("sheng2004")))
    with pytest.warns(rv.ConvergenceWarning, match=r"narrower than the records' ground nodes.* 80, "):
        slab.passby(25.0, [5.0], ROUGHNESS, seed=1, bands=rv.ThirdOctaveBands(63, 100))
    mk3.passby(25.0, [5.0], ROUGHNESS, seed=1, bands=rv.ThirdOctaveBands(63, 100))  # warnings are errors here


@pytest.mark.slow
@pytest.mark.parametrize("speed", [25.0, 60.0])
def test_ensemble_matches_the_spectral_model(mk3, speed):
    # the dynamic part: 800 realisations (module docstring). Measured worst bands: 0.34 dB
    # (25 m/s), 0.32 dB (60 m/s).
    total, _ = _compare(mk3, speed, [5.0, 10.0, 20.0], rv.ThirdOctaveBands(2, 80), 800, 2004)
    assert total < 0.5


@pytest.mark.slow
@pytest.mark.parametrize("speed, default_worst", [(25.0, 1.48), (60.0, 0.19)])
def test_quasistatic_record_converges_to_the_spectral_model(mk3, speed, default_worst):
    # The quasi-static part is deterministic and the same function of f as the spectral
    # model's; the records sum it on the FFT grid (df = 1/duration, 0.09 Hz by default) where
    # the spectral model integrates on its own finer grid. That difference sets the tolerance:
    # it is largest where the spectrum changes by a large factor from one bin to the next - at
    # 25 m/s, 20 m, the evanescent quasi-static field falls like exp(-4 pi f y / c), 36 dB
    # across the 2.5 Hz band (e^0.9 per bin; the band is 36 dB below the 2 Hz band and 70 dB
    # below the total there): 1.48 dB at the default duration, 0.26 dB at twice and 0.07 dB at
    # four times the duration. At 60 m/s: 0.19 dB, then 0.12 and 0.02 dB.
    bands = rv.ThirdOctaveBands(2, 80)
    distances = [5.0, 10.0, 20.0]
    prediction = mk3.predict(speed, distances, ROUGHNESS, bands=bands)
    counted = prediction.level_quasistatic >= prediction.level_quasistatic.max(axis=1, keepdims=True) - 40.0
    worst = []
    for factor in (1, 4):
        default = mk3.passby(speed, distances, ROUGHNESS, seed=1, bands=bands, duration=None)
        p = default if factor == 1 else mk3.passby(speed, distances, ROUGHNESS, seed=1, bands=bands,
                                                   duration=factor * default.duration)
        worst.append(np.abs(p.levels("quasistatic") - prediction.level_quasistatic)[counted].max())
    assert worst[0] < default_worst + 0.05
    assert worst[1] < 0.1


def test_the_slab_records_do_not_depend_on_where_the_table_rows_fall(monkeypatch):
    # The slab at 60 m/s, 50-63 Hz: its wave is undamped at 86.70 Hz and again damped from
    # 118.80 Hz (test_undamped_crossings.py), outside the records' coarse frequencies, and
    # the moving-load lines of the harmonics at 70.4 and 103.0 Hz, 94.3 and 143.3 Hz meet it
    # there: w_R jumps. The passby cuts its rail-receptance table there as predict does. With
    # one seed (the same phases) the mean band energy of 40 realisations at 37 and 43 table
    # rows per decade against 160: measured within 0.016 dB (the table's own convergence; the
    # heavier track, with no crossing, within 0.03 dB for one realisation). Interpolated
    # across the jumps, the 63 Hz band moved with where the rows fell: 0.07 and 0.22 dB off
    # at 37 and 43 rows (5-20 m). Bounds: 0.05 dB after (as predict's,
    # test_rail_receptance_table.py), more than 0.1 dB before, at 43 rows.
    from railvib.prediction import passby as passby_module
    from railvib.prediction import undamped_crossings
    slab = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                         rv.TrackGround(rv.presets.track("sheng2004_slab"), rv.presets.ground("sheng2004")))

    def energy(rows):
        monkeypatch.setattr(passby_module, "FORCE_POINTS_PER_DECADE", rows)
        p = slab.passby(60.0, [5.0, 10.0, 20.0], ROUGHNESS, realisations=40, seed=3, bands=rv.ThirdOctaveBands(50, 63))
        return p.band_energy("total").mean(axis=0)

    with pytest.warns(rv.ConvergenceWarning, match="narrower than the records' ground nodes"):
        reference = energy(160)
        worst = max(np.abs(10 * np.log10(energy(rows) / reference)).max() for rows in (37, 43))
        monkeypatch.setattr(undamped_crossings, "crossing_excitations", lambda observations, speed: [])
        uncut = np.abs(10 * np.log10(energy(43) / reference)).max()
    assert worst < 0.05
    assert uncut > 0.1
