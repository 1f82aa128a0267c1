"""Statements of Sheng, Jones & Thompson (2004) that are cheap to check.

Single axle (Table 1) on the lighter track (Table 3) over the Table 2 ground, at c = 0.
Tolerances are set by the frequency grids: each located extremum is pinned to the interval
between its grid neighbours.

The ground-level statements (Section 5.2, c > 0 on the layered ground) are below; they use
the tabulated k_G of the layered ground (built once per run, shared by the tracks). Where
railvib disagrees with the paper the test pins railvib's result and says why.
"""

import contextlib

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
    # sqrt((k_S1 + k'_S1)/M_W)/2pi = 9.0 Hz and the damper sits close to the lower one.
    # Regression pin: railvib's own value on 2026-12-16 (7.0 +- 0.35 Hz, grid ratio 1.05), not
    # the paper's; the paper says 9.2 Hz, which is NOT reproduced from Table 1 (docs/validation.md,
    # "Disagreements with the paper"). What the paper states as a property, a dip between the
    # two undamped limits, is asserted too.
    f = np.geomspace(5.0, 10.0, 15)
    P = force("sheng2004_lighter", f)
    dip = f[np.argmin(P)]
    assert 6.2 < dip < 9.0, dip                 # the property: between the undamped limits
    assert 6.65 < dip < 7.4, dip                # the regression pin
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
    # The property asserted is the paper's (less below the crossing, more above it); the
    # thresholds (0.95, 68/74 Hz, 2x at 100 Hz) are a regression pin: railvib's own values on
    # 2026-12-16 at c = 0, not the paper's (its 67 Hz is at 60 m/s; railvib crosses at 78 Hz
    # there, test_heavier_track_force_and_wheelset_displacement_at_60_m_s).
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
    # Paper Fig. 14 (heavier track, 60 m/s): quasi-static dominant below 8 Hz at 5 m, 5 Hz at
    # 10 m and 3.2 Hz at 20 m; "the further the observer from the track, the more important is
    # the dynamic component". The property asserted: the limit falls with distance, strictly
    # (the quasi-static minus dynamic margins at the limits are >= 1.97 dB: 8 Hz at 5 m).
    # Regression pin: railvib's own values on 2026-12-16, [8.0, 3.15, 1.6] Hz (one-third-octave
    # bands, the last band where the quasi-static level exceeds the dynamic one), not the
    # paper's; the paper says 8, 5 and 3.2 Hz. 5 m agrees; at 10 m and 20 m railvib's dynamic
    # part is relatively stronger. The roughness is not the paper's (its Fig. 12 profile is
    # only plotted; the default here is ORE B176 low above 0.45 m), but a roughness level
    # alone does not explain the difference: the two tests below.
    p = mk3_60["sheng2004_heavier"]
    limits = [float(_crossover(p, i)) for i in range(3)]
    assert limits[0] > limits[1] > limits[2] > 0.0, limits        # the paper's property
    assert limits == [8.0, 3.15, 1.6], limits                      # the regression pin


# Coarse discretisation for the dominance limits (2 observation frequencies per band, 24 beta*
# points, 10 rail-receptance frequencies per decade; defaults 4, 48, 40). It suffices because a
# limit only needs the sign of (quasi-static - dynamic) in each band: against the defaults these
# settings move that difference by <= 0.08 dB in every band where it is within 20 dB of zero
# (Mk 3, heavier track, 1-12.5 Hz, 25, 60, 83 m/s, 5, 10, 20 m, default and 0.1 x roughness;
# measured 2026-12-16; up to 3.2 dB only where the difference is beyond 20 dB), and at the
# limits asserted here the margins are >= 1.97 dB.
COARSE = dict(frequencies_per_band=2, quadrature_points=24, force_points_per_decade=10)


def test_roughness_level_moves_the_dominance_limit_the_way_physics_says(moving_layered):
    # The dynamic part of Eq. 33 is linear in the roughness PSD and the quasi-static part does
    # not depend on it. So 10 dB less roughness (PSD x 0.1) must lower every dynamic band level
    # by 10 dB (to rounding: 1e-6 dB), leave the quasi-static levels unchanged, and move the
    # dominance limit up (never down). Measured: [8.0, 3.15, 1.6] -> [8.0, 4.0, 2.5] Hz at 5,
    # 10, 20 m (margins at the new limits: 2.17 dB at 4 Hz, 10 m; 7.77 dB at 2.5 Hz, 20 m; at
    # 5 m the 10 Hz band stays 7.7 dB below the dynamic level). Coarse settings: see COARSE.
    rough = rv.roughness.preset("combined_default")
    kw = dict(speed=60.0, distances=[5.0, 10.0, 20.0], bands=rv.ThirdOctaveBands(1.6, 12.5), **COARSE)
    base = _mk3().predict(roughness=rough, **kw)
    smoother = _mk3().predict(roughness=rough.scaled(0.1), **kw)
    np.testing.assert_allclose(smoother.level_dynamic, base.level_dynamic - 10.0, rtol=0, atol=1e-6)
    np.testing.assert_allclose(smoother.level_quasistatic, base.level_quasistatic, rtol=0, atol=1e-9)
    before = [float(_crossover(base, i)) for i in range(3)]
    after = [float(_crossover(smoother, i)) for i in range(3)]
    assert all(a >= b for a, b in zip(after, before)), (before, after)
    assert after[1] > before[1] and after[2] > before[2], (before, after)
    assert after == [8.0, 4.0, 2.5], after                         # regression pin, 2026-12-16


def _limit_with_roughness_shift(p, receiver, shift_db):
    """_crossover with the dynamic level moved by shift_db (= the roughness PSD scaled by
    10^(shift_db/10): the dynamic part is linear in it, the test above)."""
    dominant = p.level_quasistatic[receiver] > p.level_dynamic[receiver] + shift_db
    first_not = np.argmax(~dominant) if not dominant.all() else dominant.size
    return float(p.band_nominal[first_not - 1]) if first_not > 0 else 0.0


def test_no_roughness_level_gives_the_papers_three_dominance_limits(mk3_60):
    # Evidence for docs/validation.md ("Fig. 14 dominance limits"): a uniform change of the
    # roughness level (every dynamic level moved by s dB) reaches each of the paper's limits at
    # 5, 10 and 20 m on its own, but never all three at once. Read "below 5 Hz" either as the
    # 5 Hz band being the last dominant one ([8, 5, 3.15]) or as the band below it ([6.3, 4,
    # 2.5]). With [8, 5, 3.15]: 5 m needs s in (-17.8, +1.97) dB, 10 m s in (-41.6, -25.1) dB:
    # 7 dB apart. With [6.3, 4, 2.5]: 5 m needs s in (+1.97, +7.9) dB, 10 m s in (-25.1, -7.8)
    # dB. The step of the scan (0.25 dB) is far finer than those gaps.
    p = mk3_60["sheng2004_heavier"]
    shifts = np.arange(-45.0, 10.0001, 0.25)
    for paper in ([8.0, 5.0, 3.15], [6.3, 4.0, 2.5]):
        reach = [[_limit_with_roughness_shift(p, r, s) == paper[r] for s in shifts] for r in range(3)]
        reach = np.array(reach)
        assert reach.any(axis=1).all(), paper                        # each limit on its own
        assert not reach.all(axis=0).any(), paper                    # never all three together
        assert not (reach[0] & reach[1]).any(), paper                # 5 m and 10 m conflict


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
    # disagreement (docs/validation.md, "Disagreements with the paper"); nothing is tuned.
    # Regression pin: the thresholds (10 dB, 4 dB, < 0) are railvib's own values on 2026-12-16,
    # not the paper's; the paper says "about 20 dB lower" for the total up to 25 Hz.
    slab, heavier = mk3_60["sheng2004_slab"], mk3_60["sheng2004_heavier"]
    bands = slab.band_nominal
    qs_gap = heavier.level_quasistatic[1] - slab.level_quasistatic[1]
    total_gap = heavier.level_total[1] - slab.level_total[1]
    assert np.all(qs_gap[(bands >= 12.5) & (bands <= 25.0)] > 10.0)
    assert np.all(np.abs(total_gap[bands <= 12.5]) < 4.0)
    assert np.all(total_gap[(bands >= 16.0) & (bands <= 25.0)] < 0.0)


def test_rise_16_to_20_hz_at_83_m_s(moving_layered):
    # Paper Fig. 18: a strong rise of the quasi-static level between 16 and 20 Hz at 83 m/s
    # (above the 77 m/s Rayleigh speed of the layer). "Strong" is read as > 10 dB from the
    # 16 Hz band to the 20 Hz band (and > 3 dB from 12.5 Hz); railvib's own values on
    # 2026-12-16: 46.9, 34.9 and 69.2 dB at 12.5, 16 and 20 Hz (+34 dB from 16 to 20 Hz).
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    p = model.predict(speed=83.0, distances=[10.0], roughness=rv.roughness.preset("combined_default"),
                      bands=rv.ThirdOctaveBands(8.0, 31.5))
    qs = dict(zip(p.band_nominal, p.level_quasistatic[0]))
    assert qs[20.0] - qs[16.0] > 10.0, qs
    assert qs[20.0] - qs[12.5] > 3.0, qs


def test_slab_ground_force_at_radiating_wavenumbers_is_set_by_mass_not_bending():
    # The evidence behind the open slab disagreement above: at beta = 0.2 rad/m (a wavelength
    # of 31 m, inside the radiating range |beta| < 2 pi f / 77 m/s at 20 Hz) the slab passes
    # 0.73 of the rail force to the ground against 0.45 for the heavier ballasted track.
    # Giving the slab the heavier track's mass (3790 kg/m beside the rail's 120) brings it to
    # within 0.03 of the ballasted value, while cutting its bending stiffness to the rail's
    # (1.26e7 N m^2) changes it by < 1 %: EI beta^4 = 1.8e5 N/m^2 is negligible beside
    # k_G ~ 7e7 there. Tolerances: 0.03 and 1 % are 3-10x the differences measured.
    # Regression pin: 0.70-0.76 and 0.42-0.48 are railvib's own values on 2026-12-16 (the paper
    # gives no T_G); what is asserted as physics is the mass-not-bending comparison.
    from dataclasses import replace
    ground = rv.presets.ground("sheng2004")
    slab = rv.presets.track("sheng2004_slab")

    def transfer(track):
        return abs(rv.TrackGround(track, ground).rail_stiffness(0.2, 20.0)[1])

    t_slab, t_heavier = transfer(slab), transfer(rv.presets.track("sheng2004_heavier"))
    assert 0.70 < t_slab < 0.76 and 0.42 < t_heavier < 0.48
    assert abs(transfer(replace(slab, slab_mass=3790.0)) - t_heavier) < 0.03
    assert abs(transfer(replace(slab, slab_bending_stiffness=1.26e7)) / t_slab - 1.0) < 0.01


# ---------------------------------------------------------------- figure by figure
# Statements about Figs. 2-4, 8-11 and 13-19 checked one by one against `railvib paper`
# (a comparison of every figure with the text); each tolerance from the numbers measured.
A = 1e-4                                    # 0.1 mm roughness amplitude (Section 5.1)


def _db(x):
    return 20.0 * np.log10(x)


def _mk3(track="sheng2004_heavier"):
    return rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                         rv.TrackGround(rv.presets.track(track), rv.presets.ground("sheng2004")))


# ------------------------------------------------------------- single axle, Figs. 2-4 and 8-11
def test_low_frequency_limits_of_the_contact_displacements():
    # Paper Eqs. 37-39 and Figs. 3-4: as Omega -> 0, z_W -> z~ and z_R -> 0. Measured (c = 0):
    # |z_W|/A - 1 = 2.5e-5 at 0.05 Hz; |z_R|/A = 1.9e-5 at 0.05 Hz, 7.7e-5 at 0.1 Hz, the ratio
    # 4.01 (|z_R| ~ Omega^2, as the force: 0.207 N -> 0.831 N).
    r = single_axle().wheel_rail_response(np.array([0.05, 0.1]), 0.0, A)
    zw, zr = np.abs(r.wheel_displacement[:, 0]) / A, np.abs(r.rail_displacement[:, 0]) / A
    assert abs(zw[0] - 1.0) < 2e-4
    assert zr[0] < 5e-5
    assert 3.8 < zr[1] / zr[0] < 4.2


def test_wheel_minimum_and_rail_peak_at_the_suspended_mass_resonance():
    # Paper: "Figs. 2 and 4 indicate a very small peak at 2 Hz, while Fig. 3 shows a local
    # minimum at this frequency". Measured on this grid (ratio 1.05): |z_R| peaks at 1.91 Hz
    # (16.6 um, 5.1x its 1.4 Hz value); |z_W| has its minimum at 2.01 Hz (0.913 A), just above
    # a small maximum at 1.72 Hz (1.084 A). Full-run grid: z_R peak 1.85 Hz, z_W minimum 2.07 Hz.
    f = np.geomspace(1.4, 2.6, 13)
    r = single_axle().wheel_rail_response(f, 0.0, A)
    zw, zr = np.abs(r.wheel_displacement[:, 0]), np.abs(r.rail_displacement[:, 0])
    assert 1.8 < f[np.argmax(zr)] < 2.0 and zr.max() > 3.0 * zr[0]
    above = f > 1.8
    i = np.argmin(zw[above]) + np.argmax(above)
    assert 1.95 < f[i] < 2.15 and 0 < i < f.size - 1
    assert zw[i] < 0.95 * A and zw[i] < zw[i - 1] and zw[i] < zw[i + 1]


def test_at_the_unsprung_mass_dip_the_wheel_follows_the_profile_and_the_rail_dips():
    # Paper (after Eq. 40): around sqrt(k1/M_W), P -> 0, z_W -> z~, z_R -> 0; with damping "a
    # local minimum in the wheel-rail force and a local minimum in the rail displacement at this
    # frequency" (9.2 Hz in the paper; railvib 7.0 Hz from Table 1, see
    # test_dip_near_the_unsprung_mass_resonance). Measured: force and |z_R| both minimal at
    # 7.07 Hz on this grid; there |z_W|/A = 0.9962.
    f = np.geomspace(5.0, 10.0, 15)
    r = single_axle().wheel_rail_response(f, 0.0, A)
    P, zr = np.abs(r.force[:, 0]), np.abs(r.rail_displacement[:, 0])
    i = np.argmin(P)
    assert np.argmin(zr) == i and 0 < i < f.size - 1
    assert abs(abs(r.wheel_displacement[i, 0]) / A - 1.0) < 0.01


def test_rail_displacement_peak_near_the_track_modified_cut_on_flattens_with_speed():
    # Paper Fig. 4: at low speed |z_R| peaks near 16 Hz (track-modified cut-on) and "this peak
    # is flattened when the vehicle speed increases". Measured (12-24 Hz, ratio 1.07): at 0 m/s
    # an interior peak at 16.97 Hz, 30.6 um (3.3x the 12 Hz and 1.53x the 24 Hz values); at
    # 30 m/s 18.9 um at 16.97 Hz (0.62x); at 60 m/s no interior maximum (rises monotonically,
    # 12.3 um at 16.97 Hz: 0.40x, -7.9 dB). The peak location is the paper's (16 Hz); the
    # factors 2.5, 1.3, 0.75 and 0.5 are margins under railvib's own values of 2026-12-16.
    f = np.geomspace(12.0, 24.0, 11)
    m = single_axle()
    z = {c: np.abs(m.wheel_rail_response(f, c, A).rail_displacement[:, 0]) for c in (0.0, 30.0, 60.0)}
    i = np.argmax(z[0.0])
    assert 15.5 < f[i] < 18.5 and 0 < i < f.size - 1
    assert z[0.0][i] > 2.5 * z[0.0][0] and z[0.0][i] > 1.3 * z[0.0][-1]
    assert z[30.0][i] < 0.75 * z[0.0][i]
    assert z[60.0][i] < 0.5 * z[0.0][i] and np.all(np.diff(z[60.0]) > 0)


def test_speed_has_little_effect_on_the_rail_contact_displacement_away_from_the_cut_on():
    # Paper: "the vehicle speed does not have a significant effect on the displacement of the
    # wheel-rail contact point on the rail" (Fig. 4). Measured, 30 m/s against 0 m/s: +0.14 to
    # +1.68 dB at 1-12 Hz, -0.43 to +1.01 dB at 24-100 Hz (the exception is 13-20 Hz, to
    # -4.4 dB, the flattened cut-on peak above). 60 m/s against 0 m/s: +1.0 to +1.6 dB at
    # 1-5 Hz but +2.7 dB at 7 Hz and +4.7 dB at 9 Hz (the shallower unsprung-mass dip), and
    # -0.1 to +1.4 dB at 24-100 Hz.
    f = np.array([1.0, 2.0, 5.0, 10.0, 12.0, 24.0, 30.0, 40.0, 50.0, 70.0, 100.0])
    m = single_axle()
    z0 = np.abs(m.wheel_rail_response(f, 0.0, A).rail_displacement[:, 0])
    d30 = _db(np.abs(m.wheel_rail_response(f, 30.0, A).rail_displacement[:, 0]) / z0)
    d60 = _db(np.abs(m.wheel_rail_response(f, 60.0, A).rail_displacement[:, 0]) / z0)
    assert np.all(np.abs(d30) < 2.2), d30
    assert np.all(np.abs(d60[f >= 24.0]) < 2.0), d60
    assert np.all(np.abs(d60[f <= 5.0]) < 2.0), d60


def test_speed_has_little_effect_on_the_wheel_rail_force():
    # Paper 5.1.1 / 5.2.3 / conclusions: the effect of vehicle motion on the force is negligible
    # at low frequency and, "for a large range of frequency, the vehicle speed has little effect
    # on the dynamic wheel-rail forces"; the layered ground "is not apparent in the wheel-rail
    # force". Measured against 0 m/s at 1-70 Hz: 30 m/s within 0.66 dB, 60 m/s within 1.13 dB
    # (largest at 16-20 Hz); at 0 m/s the force rises monotonically through 12-24 Hz, where
    # |z_R| has its cut-on peak.
    f = np.array([1.0, 2.0, 5.0, 10.0, 16.0, 20.0, 30.0, 50.0, 70.0])
    m = single_axle()
    p0 = np.abs(m.wheel_rail_response(f, 0.0, A).force[:, 0])
    assert np.all(np.abs(_db(np.abs(m.wheel_rail_response(f, 30.0, A).force[:, 0]) / p0)) < 1.0)
    assert np.all(np.abs(_db(np.abs(m.wheel_rail_response(f, 60.0, A).force[:, 0]) / p0)) < 1.5)
    g = np.geomspace(12.0, 24.0, 11)
    assert np.all(np.diff(np.abs(m.wheel_rail_response(g, 0.0, A).force[:, 0])) > 0)


def test_broad_force_maximum_moves_down_and_decreases_with_speed():
    # Paper Fig. 2: "As the travelling speed increases, this frequency decreases slightly and
    # the maximum wheel-rail force decreases." Measured (60-100 Hz, ratio 1.026): 58.3 kN at
    # 83.6 Hz (0 m/s), 56.3 kN at 81.5 Hz (30 m/s), 53.5 kN at 77.5 Hz (60 m/s).
    f = np.geomspace(60.0, 100.0, 21)
    m = single_axle()
    P = {c: np.abs(m.wheel_rail_response(f, c, A).force[:, 0]) for c in (0.0, 30.0, 60.0)}
    peak = {c: f[np.argmax(p)] for c, p in P.items()}
    top = {c: p.max() for c, p in P.items()}
    assert top[0.0] > 1.02 * top[30.0] and top[30.0] > 1.02 * top[60.0]
    assert peak[60.0] < peak[30.0] <= peak[0.0] and 80.0 < peak[0.0] < 87.0
    assert 75.0 < peak[60.0] < 80.0


def test_heavier_track_force_and_wheelset_displacement_at_60_m_s():
    # Paper Figs. 8-9 (60 m/s): heavier track "slightly less" force below 67 Hz, "much greater"
    # above; the wheelset displacement greater on the heavier track above 67 Hz. railvib at
    # 60 m/s: within +-0.23 dB up to 40 Hz, 0.35-1.39 dB less at 50-76 Hz, crossing at 78 Hz
    # (not 67; 68-74 Hz at 0 m/s), +0.42 dB at 80, +2.08 at 85, +5.4 to +7.4 dB at 90-100 Hz.
    # Regression pin: the crossing between 76 and 80 Hz is railvib's own value on 2026-12-16,
    # not the paper's; the paper says 67 Hz. The ordering on either side is the paper's.
    # The wheelset displacement ratio equals the force ratio (z_W = -sigma_T P, sigma_T of the
    # vehicle alone).
    f = np.array([20.0, 30.0, 40.0, 50.0, 60.0, 67.0, 70.0, 76.0, 80.0, 85.0, 90.0, 100.0])
    rl = single_axle("sheng2004_lighter").wheel_rail_response(f, 60.0, A)
    rh = single_axle("sheng2004_heavier").wheel_rail_response(f, 60.0, A)
    force = _db(np.abs(rh.force[:, 0]) / np.abs(rl.force[:, 0]))
    wheel = _db(np.abs(rh.wheel_displacement[:, 0]) / np.abs(rl.wheel_displacement[:, 0]))
    np.testing.assert_allclose(wheel, force, atol=1e-6)
    assert np.all(np.abs(force[f <= 40.0]) < 0.4)
    assert np.all(force[(f >= 50.0) & (f <= 76.0)] < -0.2)
    assert np.all(force[f >= 80.0] > 0.2) and np.all(force[f >= 90.0] > 4.0)


def test_heavier_track_gives_less_maximum_displacement_up_to_about_85_hz():
    # Paper Figs. 10-11 (60 m/s): "the heavier track produces less vibration for frequencies
    # below 85 Hz". railvib (maximum over |x| <= 60 m, times the coupled force): ground
    # centreline (Fig. 11) heavier lower by 0.6-4.9 dB from 10 to 82 Hz, crossing at 84 Hz
    # (+0.02 dB), higher by 0.9-4.4 dB at 86-100 Hz; rail (Fig. 10) crossing at 89-90 Hz
    # (-0.72 dB at 88, +0.12 at 90) with a +0.4 dB exception near 40 Hz. Below 8 Hz railvib has
    # the heavier track HIGHER (Fig. 11: +0.86, +1.70, +3.95 dB at 2, 4, 6 Hz; its softer
    # ballast), which the paper's "below 85 Hz" does not allow: pinned as an open difference.
    # Regression pin: the crossing at 82-88 Hz (paper: 85 Hz, agreeing) and the heavier track
    # higher below 8 Hz are railvib's own values on 2026-12-16; the paper says "less vibration
    # for frequencies below 85 Hz", with no exception at low frequency.
    f = np.array([2.0, 4.0, 6.0, 10.0, 20.0, 60.0, 80.0, 82.0, 88.0, 90.0, 95.0, 100.0])
    out = {}
    for track in ("sheng2004_lighter", "sheng2004_heavier"):
        m = single_axle(track)
        P = np.abs(m.wheel_rail_response(f, 60.0, A).force[:, 0])
        tg = m.track_ground
        out[track] = (P * tg.maximum_ground_receptance(f, 60.0, 60.0, tolerance=TOLERANCE),
                      P * tg.maximum_rail_receptance(f, 60.0, 60.0, tolerance=TOLERANCE))
    ground = _db(out["sheng2004_heavier"][0] / out["sheng2004_lighter"][0])
    rail = _db(out["sheng2004_heavier"][1] / out["sheng2004_lighter"][1])
    assert np.all(ground[(f >= 10.0) & (f <= 82.0)] < -0.3), ground
    assert np.all(ground[f >= 88.0] > 1.0), ground
    assert np.all(ground[f <= 6.0] > 0.4), ground                     # differs from the paper
    assert np.all(rail[(f >= 10.0) & (f <= 88.0) & (f != 40.0)] < -0.3), rail
    assert np.all(rail[f >= 95.0] > 1.0), rail


# ---------------------------------------------------------------- Mk 3 coach, Figs. 13-19
@pytest.fixture(scope="module")
def rough():
    return rv.roughness.preset("combined_default")


def test_quasistatic_dominance_limit_rises_with_speed_at_10_m(rough):
    # Paper Fig. 19 (heavier track, 10 m): the upper limit of quasi-static dominance "is
    # slightly increased, from 3.2 Hz for 25 m/s to 6 Hz for 83 m/s"; "the lower the vehicle
    # speed ..., the more important is the dynamic component". The property asserted: the
    # limit rises with speed, strictly over 25, 60, 83 m/s. Regression pin: railvib's own
    # values on 2026-12-16, [1.25, 3.15, 4.0] Hz (one-third octaves from 1 Hz), not the
    # paper's; the paper says 3.2 Hz at 25 m/s and 6 Hz at 83 m/s (railvib about two bands
    # lower, as at 60 m/s: test_quasistatic_dominance_limits_at_60_m_s). Margins between QS and
    # dynamic at the limits are >= 4.4 dB (e.g. 83 m/s: +6.5 dB at 4 Hz, -4.6 dB at 5 Hz).
    # Coarse settings: see COARSE.
    limits = []
    for c in (25.0, 60.0, 83.0):
        p = _mk3().predict(speed=c, distances=[10.0], roughness=rough, bands=rv.ThirdOctaveBands(1.0, 8.0),
                           **COARSE)
        limits.append(float(_crossover(p, 0)))
    assert limits[0] < limits[1] < limits[2], limits               # the paper's property
    assert limits == [1.25, 3.15, 4.0], limits                     # the regression pin


def test_speed_affects_the_low_range_more_than_the_middle_range(rough):
    # Paper 5.2.3 / conclusions: the speed "has a greater effect on the response level for this
    # low frequency range"; above it "the total response level is not so sensitive to the
    # speed". Measured, total level at 10 m, heavier track, 83 m/s minus 25 m/s: mean +21.6 dB
    # (min +15.1) in the 1.6-5 Hz bands, mean +6.9 dB (max +11.8) in 6.3-20 Hz.
    p25, p83 = (_mk3().predict(speed=c, distances=[10.0], roughness=rough,
                               bands=rv.ThirdOctaveBands(1.6, 20.0)) for c in (25.0, 83.0))
    b = p25.band_nominal
    d = p83.level_total[0] - p25.level_total[0]
    low, middle = d[b <= 5.0], d[b >= 6.3]
    assert low.mean() > middle.mean() + 10.0
    assert low.min() > 12.0 and middle.mean() < 10.0


def test_attenuation_with_distance_is_smallest_in_the_middle_range(rough):
    # Paper 5.2.1 (Figs. 13-15): the middle range has "smaller attenuation rate than in the low
    # and the upper frequency ranges"; a "strong rise in the total response level is observed
    # around the track-modified cut-on frequency". railvib, heavier track, 60 m/s, total level
    # 5 m minus 20 m, band means: 1.6-5 Hz 19.2 dB, 6.3-20 Hz 12.8 dB, 25-80 Hz 18.3 dB (the
    # paper's "much greater" low-range attenuation is NOT reproduced: low ~ upper, because the
    # dynamic part, stronger with this roughness, fills in the low range at 20 m). Rise of the
    # 10 m total from 6.3 to 16 Hz: +34.5 dB (+26.5 dB at 5 m, +31.9 dB at 20 m).
    # Regression pin: |low - upper| < 3 dB is railvib's own value on 2026-12-16, not the paper's;
    # the paper says the low-range attenuation is "much greater" than the upper range's.
    p = _mk3().predict(speed=60.0, distances=[5.0, 10.0, 20.0], roughness=rough,
                       bands=rv.ThirdOctaveBands(1.6, 80.0))
    b = p.band_nominal
    a = p.level_total[0] - p.level_total[2]
    low, middle, upper = a[b <= 5.0].mean(), a[(b >= 6.3) & (b <= 20.0)].mean(), a[b >= 25.0].mean()
    assert middle < low - 4.0 and middle < upper - 4.0
    assert abs(low - upper) < 3.0                                    # differs from the paper
    for receiver in range(3):
        assert p.level_total[receiver][b == 16.0][0] - p.level_total[receiver][b == 6.3][0] > 20.0


def test_tracks_in_the_upper_range_at_10_m(rough):
    # Paper 5.2.2 (Figs. 16-18): the heavier track "only gives a little reduction in vibration
    # level in the upper frequency range"; "for frequencies higher than 40 Hz, the response
    # levels for the three tracks are close to each other"; the slab "may raise the level due
    # to the increased dynamic wheel-rail forces" at high frequency. railvib, 60 m/s, 10 m,
    # 20-80 Hz: heavier minus lighter -1.1 to -4.4 dB (mean -2.8); at 40-100 Hz the three
    # totals lie within 7.8 dB (63 Hz: slab 109.9, lighter 104.6, heavier 102.1 dB); slab minus
    # heavier +2.9 to +7.7 dB at 40-80 Hz. The orderings are the paper's; the thresholds (5 dB,
    # -3.5 to -1.5 dB, 9 dB, 2 dB) are set from railvib's own values of 2026-12-16 (the paper
    # gives no numbers here; the figures moved by up to 0.5 dB with the track-wave rule, the
    # slab's most).
    # (the slab's wave is undamped at 86.7 Hz, its 80 Hz band unbounded in the model:
    # docs/model.md, section 11; the band's level is that of the default discretisation)
    p = {}
    for t in ("sheng2004_lighter", "sheng2004_heavier", "sheng2004_slab"):
        with (pytest.warns(rv.UndampedWaveWarning, match="86.7") if t == "sheng2004_slab"
              else contextlib.nullcontext()):
            p[t] = _mk3(t).predict(speed=60.0, distances=[10.0], roughness=rough,
                                   bands=rv.ThirdOctaveBands(20.0, 100.0)).level_total[0]
    b = rv.ThirdOctaveBands(20.0, 100.0).nominal
    bounded = b != 80.0   # the comparisons with the slab leave its unbounded band out
    hl = p["sheng2004_heavier"] - p["sheng2004_lighter"]
    upper = b <= 80.0
    assert np.all(hl[upper] < 0.0) and np.all(hl[upper] > -5.0) and -3.5 < hl[upper].mean() < -1.5
    high = (b >= 40.0) & bounded
    spread = np.ptp(np.vstack([v[high] for v in p.values()]), axis=0)
    assert np.all(spread < 9.0), spread
    sh = (p["sheng2004_slab"] - p["sheng2004_heavier"])[(b >= 40.0) & (b <= 80.0) & bounded]
    assert np.all(sh > 2.0), sh
