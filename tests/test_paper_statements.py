"""Statements of Sheng, Jones & Thompson (2004) that are cheap to check.

Single axle (Table 1) on the lighter track (Table 3) over the Table 2 ground, at c = 0 (the
moving-load engine needs ~10 s per excitation frequency on the layered ground at c > 0 until
the tabulated k_G lands; c = 0 takes ~0.1-1 s). Tolerances are set by the frequency grids:
each located extremum is pinned to the interval between its grid neighbours.

The ground-level statements (Section 5.2, c > 0 on the layered ground) are below, marked
``slow_moving_ground``: they run only when one moving-load evaluation on the layered ground
takes < 2 s (the fast path) or when RAILVIB_SLOW_TESTS=1.
"""

import os
import time

import numpy as np
import pytest

import railvib as rv

TOLERANCE = 1e-3   # rail receptances to 1e-3 of the largest: 0.01 dB, far below the features checked


def single_axle(track="sheng2004_lighter"):
    return rv.TrainModel(rv.Train([rv.presets.vehicle("sheng2004_single_axle")]),
                         rv.TrackGround(rv.presets.track(track), rv.presets.ground("sheng2004")),
                         tolerance=TOLERANCE)


def force(track, f, speed=0.0):
    return np.abs(single_axle(track).wheel_rail_response(f, speed, 1e-4).force[:, 0])


def test_small_force_peak_near_the_suspended_mass_resonance():
    # Paper: "a very small peak at 2 Hz", close to (1/2pi) sqrt(k_S1/M_C) = 1.87 Hz.
    f = np.geomspace(1.4, 2.6, 13)
    P = force("sheng2004_lighter", f)
    peak = f[np.argmax(P)]
    assert 1.75 < peak < 1.95
    assert 0 < np.argmax(P) < f.size - 1


def test_dip_near_the_unsprung_mass_resonance():
    # Paper: 9.2 Hz. Table 1 as written (Eq. A.2: k_S1 in parallel with c_S1 in series with
    # k'_S1) puts the coupled dip at 7.0 Hz on this track (7.1 Hz on a rigid rail, found with
    # the vehicle model): the two undamped limits are sqrt(k_S1/M_W)/2pi = 6.2 Hz and
    # sqrt((k_S1 + k'_S1)/M_W)/2pi = 9.0 Hz and the damper sits close to the lower one. Pinned
    # here at 7.0 +- 0.35 Hz (grid ratio 1.05); 9.2 Hz is NOT reproduced from Table 1.
    f = np.geomspace(5.0, 10.0, 15)
    P = force("sheng2004_lighter", f)
    dip = f[np.argmin(P)]
    assert 6.65 < dip < 7.4, dip
    assert P.min() < 0.8 * P[0] and P.min() < 0.5 * P[-1]


def test_broad_maximum_near_80_hz():
    # Paper: "a broad maximum at around 80 Hz" (Fig. 2, to 100 Hz).
    f = np.array([30.0, 40.0, 50.0, 60.0, 70.0, 75.0, 80.0, 85.0, 90.0, 100.0])
    P = force("sheng2004_lighter", f)
    assert 75.0 <= f[np.argmax(P)] <= 85.0
    assert P.max() > 1.5 * P[f == 50.0][0] and P.max() > 1.3 * P[-1]


def test_heavier_and_lighter_track_forces_cross_near_67_hz():
    # Paper (Fig. 8, 60 m/s): heavier slightly less below 67 Hz, much greater above. At c = 0
    # (c > 0 is slow today) the heavier track gives 5-17 % less force from 50 to 68 Hz, the
    # curves cross between 68 and 74 Hz, and the heavier gives up to 2.9x more at 90-110 Hz.
    f = np.array([55.0, 60.0, 65.0, 68.0, 74.0, 80.0, 95.0, 100.0])
    light, heavy = force("sheng2004_lighter", f), force("sheng2004_heavier", f)
    ratio = heavy / light
    assert np.all(ratio[f <= 68.0] < 0.95)
    assert np.all(ratio[f >= 74.0] > 1.0)
    assert ratio[f == 100.0][0] > 2.0


# ---------------------------------------------------------------- c > 0 on the layered ground
def _moving_layered_is_fast() -> bool:
    if os.environ.get("RAILVIB_SLOW_TESTS") == "1":
        return True
    tg = rv.TrackGround(rv.presets.track("sheng2004_lighter"), rv.presets.ground("sheng2004"))
    start = time.perf_counter()
    tg.rail_receptance([40.0], 30.0, [0.0], tolerance=1e-3)
    return time.perf_counter() - start < 2.0


@pytest.fixture(scope="module")
def moving_layered():
    if not _moving_layered_is_fast():
        pytest.skip("slow_moving_ground: moving loads on the layered ground are slow until the tabulated k_G "
                    "lands (set RAILVIB_SLOW_TESTS=1 to force)")


@pytest.fixture(scope="module")
def mk3_60(moving_layered):
    rough = rv.roughness.preset("combined_default")
    out = {}
    for track in ("sheng2004_heavier", "sheng2004_lighter", "sheng2004_slab"):
        model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                              rv.TrackGround(rv.presets.track(track), rv.presets.ground("sheng2004")))
        out[track] = model.predict(speed=60.0, distances=[5.0, 10.0, 20.0], roughness=rough,
                                   bands=rv.ThirdOctaveBands(1.6, 40.0))
    return out


def _crossover(p, receiver):
    """Highest band centre below which the quasi-static level exceeds the dynamic one."""
    dominant = p.level_quasistatic[receiver] > p.level_dynamic[receiver]
    first_not = np.argmax(~dominant) if not dominant.all() else dominant.size
    return p.band_nominal[first_not - 1] if first_not > 0 else 0.0


def test_quasistatic_dominance_limits_at_60_m_s(mk3_60):
    # Paper Fig. 14: quasi-static dominant below 8 Hz at 5 m, 5 Hz at 10 m, 3.2 Hz at 20 m. The
    # roughness is not the paper's (Fig. 12 is not tabulated), so one band either way.
    p = mk3_60["sheng2004_heavier"]
    limits = [_crossover(p, i) for i in range(3)]
    for got, paper in zip(limits, (8.0, 5.0, 3.15)):
        assert paper / 1.6 <= got <= paper * 1.6, limits
    assert limits[0] >= limits[1] >= limits[2]


def test_slab_track_about_20_db_lower_at_10_m_up_to_25_hz(mk3_60):
    slab, heavier = mk3_60["sheng2004_slab"], mk3_60["sheng2004_heavier"]
    below = slab.band_centres <= 25.0
    difference = heavier.level_total[1, below] - slab.level_total[1, below]
    # "about 20 dB": at least 10 dB on average over the bands to 25 Hz
    assert difference.mean() > 10.0, difference


def test_rise_16_to_20_hz_at_83_m_s(moving_layered):
    # Paper Fig. 18: a strong rise of the quasi-static level between 16 and 20 Hz at 83 m/s
    # (above the 77 m/s Rayleigh speed of the layer).
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    p = model.predict(speed=83.0, distances=[10.0], roughness=rv.roughness.preset("combined_default"),
                      bands=rv.ThirdOctaveBands(8.0, 31.5))
    qs = dict(zip(p.band_nominal, p.level_quasistatic[0]))
    assert qs[20.0] - qs[12.5] > 3.0, qs
