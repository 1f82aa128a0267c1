"""Statements of Sheng, Jones & Thompson (2004) that are cheap to check.

Single axle (Table 1) on the lighter track (Table 3) over the Table 2 ground, at c = 0.
Tolerances are set by the frequency grids: each located extremum is pinned to the interval
between its grid neighbours.

The ground-level statements (Section 5.2, c > 0 on the layered ground) are below; they use
the tabulated k_G of the layered ground (built once per run, shared by the tracks). Where
railvib disagrees with the paper the test pins railvib's result and says why.
"""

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
@pytest.fixture(scope="module")
def moving_layered():
    """Moving loads on the layered ground (the tabulated k_G; its first use builds the table)."""
    return rv.presets.ground("sheng2004")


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
    # Paper Fig. 14: quasi-static dominant below 8 Hz at 5 m, 5 Hz at 10 m, 3.2 Hz at 20 m.
    # railvib gives 8 Hz at 5 m, as the paper, but 3.15 Hz at 10 m and 1.6 Hz at 20 m: the
    # dynamic part is relatively stronger further out. The roughness is not the paper's (its
    # Fig. 12 measured profile is given only as a plot; the default here is ORE B176 low above
    # 0.45 m), and the dynamic level scales with it while the quasi-static does not, so the
    # crossover moves with the roughness. Pinned as railvib gives it (one-third-octave bands),
    # with the ordering the paper describes (the limit falls with distance).
    p = mk3_60["sheng2004_heavier"]
    limits = [float(_crossover(p, i)) for i in range(3)]
    assert limits == [8.0, 3.15, 1.6], limits


def test_slab_track_at_10_m_compared_with_the_heavier_track(mk3_60):
    # Paper section 5.2.2: "the slab track produces about 20 dB lower vibration level than
    # either of the ballasted tracks for frequencies up to 25 Hz", through its bending
    # stiffness. railvib does not reproduce that for the total level. What it gives (pinned,
    # 60 m/s, 10 m): the slab's quasi-static level is lower by 10 dB at 10 Hz rising to 28 dB
    # at 25 Hz (its T_G is 0.3 of the heavier track's at beta = 1 rad/m), but the total is
    # dominated by the dynamic part from about 3 Hz, and the dynamic level on the slab is
    # within 3.4 dB of the heavier track's up to 12.5 Hz and 2-6 dB higher at 16-25 Hz.
    # The wheel-rail forces are the same on both tracks to < 1 dB below 40 Hz (the wheels
    # follow the profile); the difference is the force passed to the ground at the small
    # wavenumbers that radiate (|beta*| < 2 pi f / 77 m/s), where EI_slab beta^4 << k_G and
    # T_G is set by the track mass: 1620 kg/m for the slab against 3910 kg/m for the heavier
    # track, whose mass lowers T_G above ~16 Hz (0.45 against 0.73 at 20 Hz, beta = 0.2).
    # The quasi-static gap is at most the slab's T_G ratio at beta = 2 pi f / c, under 1 dB
    # below 5 Hz at 60 m/s, so no roughness makes the total 20 dB lower up to 25 Hz. An open
    # disagreement, reported in the closing note; nothing is tuned.
    slab, heavier = mk3_60["sheng2004_slab"], mk3_60["sheng2004_heavier"]
    bands = slab.band_nominal
    qs_gap = heavier.level_quasistatic[1] - slab.level_quasistatic[1]
    total_gap = heavier.level_total[1] - slab.level_total[1]
    assert np.all(qs_gap[(bands >= 12.5) & (bands <= 25.0)] > 10.0)
    assert np.all(np.abs(total_gap[bands <= 12.5]) < 4.0)
    assert np.all(total_gap[(bands >= 16.0) & (bands <= 25.0)] < 0.0)


def test_rise_16_to_20_hz_at_83_m_s(moving_layered):
    # Paper Fig. 18: a strong rise of the quasi-static level between 16 and 20 Hz at 83 m/s
    # (above the 77 m/s Rayleigh speed of the layer).
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    p = model.predict(speed=83.0, distances=[10.0], roughness=rv.roughness.preset("combined_default"),
                      bands=rv.ThirdOctaveBands(8.0, 31.5))
    qs = dict(zip(p.band_nominal, p.level_quasistatic[0]))
    assert qs[20.0] - qs[12.5] > 3.0, qs


def test_slab_ground_force_at_radiating_wavenumbers_is_set_by_mass_not_bending():
    # The evidence behind the open slab disagreement above: at beta = 0.2 rad/m (a wavelength
    # of 31 m, inside the radiating range |beta| < 2 pi f / 77 m/s at 20 Hz) the slab passes
    # 0.73 of the rail force to the ground against 0.45 for the heavier ballasted track.
    # Giving the slab the heavier track's mass (3790 kg/m beside the rail's 120) brings it to
    # within 0.03 of the ballasted value, while cutting its bending stiffness to the rail's
    # (1.26e7 N m^2) changes it by < 1 %: EI beta^4 = 1.8e5 N/m^2 is negligible beside
    # k_G ~ 7e7 there. Tolerances: 0.03 and 1 % are 3-10x the differences measured.
    from dataclasses import replace
    ground = rv.presets.ground("sheng2004")
    slab = rv.presets.track("sheng2004_slab")

    def transfer(track):
        return abs(rv.TrackGround(track, ground).rail_stiffness(0.2, 20.0)[1])

    t_slab, t_heavier = transfer(slab), transfer(rv.presets.track("sheng2004_heavier"))
    assert 0.70 < t_slab < 0.76 and 0.42 < t_heavier < 0.48
    assert abs(transfer(replace(slab, slab_mass=3790.0)) - t_heavier) < 0.03
    assert abs(transfer(replace(slab, slab_bending_stiffness=1.26e7)) / t_slab - 1.0) < 0.01
