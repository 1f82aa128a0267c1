"""The prediction's rail-receptance table where the moving-load receptance jumps.

The slab's track-ground wave is undamped at 86.70 Hz, +-1.711 rad/m (tests/test_track_waves.py),
a real zero of K_R: the moving-load receptance w_R jumps at the excitation frequencies
86.70 -+ 1.711 c / 2 pi Hz (tests/test_moving_load.py, at 25 m/s between 79.894 and 79.8945
Hz). The table is cut there (python/railvib/prediction/spectra.py, _bracketed_rows): a row
either side of each crossing, and every stencil within its own piece
(cpp/include/railvib/vehicle/wheel_rail_coupling.hpp)."""

import warnings

import numpy as np
import pytest

import railvib as rv
from railvib import _core
from railvib import spectra as sp
from railvib.track.critical_speed import CriticalSpeedWarning

#: The slab's crossing at 25 m/s lies in this bracket [Hz], located by the moving-load engine
#: and an independent quadrature (tests/test_moving_load.py).
CROSSING_25 = (79.894, 79.8945)


def slab_model():
    return rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                         rv.TrackGround(rv.presets.track("sheng2004_slab"), rv.presets.ground("sheng2004")))


def _one_axle(omega, table_frequency, table, breaks):
    """C of one rigid-contact axle with no vehicle receptance: the interpolated w_R(0)."""
    C, _ = _core.coupling_matrices(omega=np.asarray(omega, dtype=float), speed=30.0, positions=np.zeros(1),
                                   distance_index=np.zeros((1, 1), dtype=np.int64), contact_compliance=np.zeros(1),
                                   blocks=[], table_frequency=np.asarray(table_frequency, dtype=float),
                                   table=np.asarray(table, dtype=complex), table_breaks=np.asarray(breaks, dtype=float))
    return C[:, 0, 0]


def test_the_engine_never_interpolates_across_a_break():
    # w_R = 1 + i below 10 Hz and 3 - 2i above, rows up to 9.99 and from 10.01 Hz: within
    # each piece the cubic through constant rows is that constant (to rounding), in the gaps
    # up to the break too and for negative Omega (conjugated); without the break the stencils
    # around 10 Hz mix the two values. A break outside the table or on a row is refused.
    frequency = np.concatenate([np.geomspace(1.0, 9.99, 12), np.geomspace(10.01, 100.0, 12)])
    table = np.where(frequency < 10.0, 1.0 + 1.0j, 3.0 - 2.0j)[:, None]
    f = np.array([2.0, 9.985, 9.995, 9.9999, 10.0001, 10.005, 10.02, 50.0])
    expected = np.where(f < 10.0, 1.0 + 1.0j, 3.0 - 2.0j)
    values = _one_axle(2 * np.pi * np.concatenate([f, -f]), frequency, table, [10.0])
    np.testing.assert_allclose(values, np.concatenate([expected, np.conj(expected)]), rtol=0, atol=1e-12)
    mixed = _one_axle(2 * np.pi * f, frequency, table, [])
    assert np.abs(mixed - expected).max() > 0.1
    for bad in ([0.5], [200.0], [9.99], [10.0, 10.0], [10.0, 10.005]):
        with pytest.raises(ValueError, match="table_breaks"):
            _one_axle(2 * np.pi * f, frequency, table, bad)


def test_the_slab_table_is_cut_at_both_crossings_with_a_row_on_each_side():
    # At 25 m/s the crossings are 86.70 -+ 1.711 x 25 / 2 pi = 79.89 and 93.51 Hz, from the
    # wave the prediction follows (undamped_waves), and 118.80 -+ 2.564 x 25 / 2 pi = 108.60
    # and 129.00 Hz, where the same wave crosses back, beyond the band (found by the search
    # beyond the observation frequencies: test_undamped_crossings.py). The rows next to the
    # first lie outside the engine's own bracket CROSSING_25, one each side; the grid's rows
    # within half a spacing of a break are dropped (a stencil of nearly coincident rows would
    # amplify the table's errors), so the pieces' rows are at least ~half a spacing apart but
    # for the pair at each break. And the forces read the table with these breaks.
    model = slab_model()
    seen = {}
    table_of = model.rail_receptance_table

    def rail_receptance_table(frequency, speed, threads=1):
        seen["rows"] = np.array(frequency)
        return table_of(frequency, speed, threads=threads)

    rule_of = model.observation_force_rule

    def observation_force_rule(speed, table_frequency, table_values, table_breaks=(), coarser_rows=None):
        seen.setdefault("breaks", []).append(np.array(table_breaks))
        return rule_of(speed, table_frequency, table_values, table_breaks, coarser_rows)

    model.rail_receptance_table = rail_receptance_table
    model.observation_force_rule = observation_force_rule
    with pytest.warns(rv.UndampedWaveWarning):
        p = model.predict(speed=25.0, distances=[10.0], roughness=rv.roughness.preset("combined_default"),
                          bands=(80.0, 80.0))
    breaks = seen["breaks"][0]
    assert all(np.array_equal(b, breaks) for b in seen["breaks"])
    expected = sorted(f_u + sign * beta_u * 25.0 / (2 * np.pi) for f_u, beta_u in p.undamped_waves for sign in (-1, 1))
    # 1e-3 Hz: the linear estimate within its bracket (measured 2.6e-4 Hz off CROSSING_25)
    np.testing.assert_allclose(breaks, expected, rtol=0, atol=1e-3)
    assert breaks.size == 4                              # two crossings, each met by two lines
    assert breaks[0] == pytest.approx(np.mean(CROSSING_25), abs=1e-3)
    rows = seen["rows"]
    below = rows[rows < breaks[0]].max()
    above = rows[rows > breaks[0]].min()
    assert below < CROSSING_25[0] and above > CROSSING_25[1]
    spacing = np.log(10.0) / sp.FORCE_POINTS_PER_DECADE
    gaps = np.diff(np.log(rows))
    at_break = np.array([np.any((rows[i] < breaks) & (breaks < rows[i + 1])) for i in range(rows.size - 1)])
    # the pair at a break is BRACKET_MARGIN x the bracket's half-width from it each side (the
    # bracket: the observation interval of the crossing, split to 0.2 % in f; measured 3.7e-3)
    assert at_break.sum() == 4 and np.all(gaps[at_break] < 0.1 * spacing)
    # the grid's own spacing shrinks a little where it was resampled; half a spacing at least
    assert np.all(gaps[~at_break] > 0.45 * spacing)


def test_the_slab_levels_do_not_depend_on_where_the_table_rows_fall():
    # The slab at 60 m/s, 10 m: the moving-load lines of 70.4-103.0 Hz meet the real pole.
    # Interpolated across the jumps, the 63 Hz band moved with the table's grid: 109.695,
    # 109.929 and 110.130 dB at 37, 40 and 43 table rows per decade (0.43 dB). Cut at the
    # crossings: 109.948, 109.954, 109.956 (the table's own convergence, as 40 against 160
    # per decade: <= 0.013 dB over 40-63 Hz). Bound 0.05 dB: a few times that, and a tenth of
    # the dependence it replaces; the 50 Hz band too. (The 80 Hz band, which holds the
    # undamped wave, is unbounded in the model: not compared.)
    model = slab_model()
    kw = dict(speed=60.0, distances=[10.0], roughness=rv.roughness.preset("combined_default"), bands=(50.0, 80.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rv.UndampedWaveWarning)
        fewer = model.predict(force_points_per_decade=37, **kw)
        more = model.predict(force_points_per_decade=43, **kw)
    assert np.isinf(fewer.level_error[0, 2])
    difference = np.abs(fewer.level_total - more.level_total)[0, :2]
    assert difference.max() < 0.05, difference


def test_the_error_estimate_sees_a_coarse_rail_receptance_table():
    # The heavier track (no crossing) at 60 m/s, 20 m, its forces from 5 table rows per
    # decade instead of 40: the rail receptance between axles far apart turns its phase by
    # ~1 rad/Hz there, so the cubic in ln f is far off. Against 160 per decade (40 is within
    # 0.02 dB of 320: docs/validation.md) the 31.5 and 40 Hz bands are off by (measured) 0.15
    # and 0.25 dB, more than ERROR_FLOOR; the table's term of level_error (a third of the
    # change when the forces read every other row) makes it 0.36 and 0.33 dB, where without it
    # the estimate stayed at the floor.
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    kw = dict(speed=60.0, distances=[20.0], roughness=rv.roughness.preset("combined_default"), bands=(31.5, 40.0))
    with pytest.warns(CriticalSpeedWarning):   # 60 m/s is 0.71 x this track's critical speed
        coarse = model.predict(force_points_per_decade=5, **kw)
        fine = model.predict(force_points_per_decade=160, **kw)
    difference = np.abs(coarse.level_total - fine.level_total)
    assert difference.max() > sp.ERROR_FLOOR
    assert np.all(difference <= coarse.level_error), (difference, coarse.level_error)
