"""The tabulated k_G(beta, omega) for moving loads on a layered ground, and the moving-load
receptances of the paper's tracks on the Table 2 ground (paper Fig. 4 and its text)."""

from __future__ import annotations

import numpy as np
import pytest

import railvib as rv

HALF_WIDTH = 1.35  # the paper's contact width 2.7 m


@pytest.fixture(scope="module")
def table():
    return rv.ground_under_track(rv.presets.ground("sheng2004"), HALF_WIDTH, tabulated=True)


@pytest.fixture(scope="module")
def lighter_on_table2():
    return rv.TrackGround(rv.presets.track("sheng2004_lighter"), rv.presets.ground("sheng2004"))


def test_interpolation_error_between_nodes(table):
    # Probes midway between nodes in both directions (the worst place for cubic Lagrange
    # interpolation), errors of H relative to the largest |H| of each stencil: 4.8e-3 was
    # measured with 400 probes over 1-200 Hz (some on the ridge of the fundamental mode); a
    # scan of every mid-cell point of 60 rows found 1.4e-3 off the ridges and 5.6e-3 on them
    # (the ridge: the next test). Bound 1e-2.
    assert table.interpolation_error(2 * np.pi * 1.0, 2 * np.pi * 200.0, 400) <= 1e-2


def test_interpolation_on_the_rayleigh_ridge_and_what_the_track_sees():
    # At s = beta/omega = 1/c_R (c_R = 77.2 m/s, the layer's Rayleigh wave at high frequency) H
    # has a branch-type peak about eta/2 wide, the sharpest feature of the table: at the
    # mid-cell points around it, 100-250 Hz, the cubic rule errs by up to 0.6 % of the local
    # |H| (measured; 2.2 % with the earlier (beta, omega) grid). What the track sees is K_R:
    # within 2.8e-4 of the exact ground's at worst over the table. Bounds 1.5 % and 2e-3.
    ground = rv.presets.ground("sheng2004")
    exact = rv.ground_under_track(ground, HALF_WIDTH, tolerance=1e-5)
    table = rv.ground_under_track(ground, HALF_WIDTH, tabulated=True)
    engine = rv.TrackGround(rv.presets.track("sheng2004_heavier"), ground)._engine
    slowness = np.array(rv.ground.under_track._slowness_nodes(ground, 1.0 + 0.1 / 6))  # the table's nodes (eta = 0.1)
    assert slowness.size == table.slowness_nodes
    r_w, w_min = 1.0 + 0.1 / 8, rv.ground.under_track.TABLE_RANGE["omega_min"]
    ridge = np.searchsorted(slowness, 1.0 / 77.2)
    middles = np.sqrt(slowness[ridge - 6:ridge + 6] * slowness[ridge - 5:ridge + 7])
    for f in (100.0, 160.0, 250.0):
        omega = w_min * r_w ** (np.floor(np.log(2 * np.pi * f / w_min) / np.log(r_w)) + 0.5)
        beta = middles * omega
        w = np.full(beta.size, omega)
        h_exact = exact.displacement(beta=beta, omega=w, y=0.0)
        h_table = table.displacement(beta=np.append(beta, 1.0), omega=np.append(w, 1.001 * omega), y=0.0)[:-1]
        scale = np.abs(h_exact).max()
        assert np.abs(h_table - h_exact).max() <= 0.015 * scale
        k_exact = engine.condense_on(beta=beta, omega=w, ground_stiffness=1 / h_exact)[0]
        k_table = engine.condense_on(beta=beta, omega=w, ground_stiffness=1 / h_table)[0]
        assert np.abs(k_table / k_exact - 1.0).max() <= 2e-3


def test_table_symmetries_and_fallbacks(table):
    # the table's own exact ground runs at tolerance 1e-5 (railvib.ground.under_track.ground_under_track)
    exact = rv.ground_under_track(rv.presets.ground("sheng2004"), HALF_WIDTH, tolerance=1e-5)
    beta = np.array([0.3, -0.3, 0.3, 1e-9, 2.0, 0.7])
    omega = 2 * np.pi * np.array([12.0, 12.0, -12.0, 8.0, 2000.0, 5e-5])
    k = table.stiffness(beta=beta, omega=omega)
    # even in beta, conjugate in omega: exactly, the same table nodes are read
    assert k[1] == k[0] and k[2] == np.conj(k[0])
    # outside the table's frequencies (f > 1 kHz, f < 1e-4 Hz) the exact ground answers
    assert np.array_equal(k[4:], exact.stiffness(beta=beta[4:], omega=omega[4:]))
    # below its first slowness s_0 = 1e-5 rad/m / 1 kHz the table is read at s_0: H is even in
    # beta, so H(beta) - H(0) ~ (beta / k)^2 <= (s_0 c_P)^2 ~ 1e-11; what is left is the
    # table's interpolation between rows at its low end (1e-3, as for any pair there)
    assert abs(k[3] / exact.stiffness(beta=beta[3:4], omega=omega[3:4])[0] - 1.0) <= 1e-3
    zero = [table.stiffness(beta=np.array([b]), omega=np.array([2 * np.pi * 8.0]))[0] for b in (0.0, 1e-12)]
    assert zero[0] == zero[1] == k[3]
    # a batch of two pairs or more at one frequency (a stationary load) is exact: one
    # kappa-table serves them all
    same = np.full(3, 2 * np.pi * 16.0)
    assert np.array_equal(table.stiffness(beta=beta[:3], omega=same), exact.stiffness(beta=beta[:3], omega=same))
    # a lone pair (the probe every moving-load line makes) is interpolated, exactly as in a
    # batch of several frequencies
    lone = table.stiffness(beta=beta[:1], omega=same[:1])
    mixed = table.stiffness(beta=np.array([beta[0], 1.0]), omega=np.array([same[0], 1.001 * same[0]]))[:1]
    assert np.array_equal(lone, mixed)


def test_tabulated_rail_stiffness_along_a_moving_line_matches_the_exact_ground(lighter_on_table2):
    # K_R at the pairs (beta, Omega - beta c) that a moving-load line at 16 Hz and 30 m/s
    # samples, through the table and exactly. The table's 2e-4 on k_G enters K_R in series
    # with the track's springs, so it can only shrink; 1e-3 bounds it with margin.
    track, ground = rv.presets.track("sheng2004_lighter"), rv.presets.ground("sheng2004")
    exact = rv.TrackGround(track, ground, ground_table=False)
    beta = np.linspace(-12.0, 12.0, 97) + 1e-3
    omega = 2 * np.pi * 16.0 - beta * 30.0
    fast, _ = lighter_on_table2._engine.condense(beta=beta, omega=omega)
    slow, _ = exact._engine.condense(beta=beta, omega=omega)
    assert np.max(np.abs(fast - slow) / np.abs(slow)) <= 1e-3


FREQUENCIES = np.array([8.0, 10.0, 12.0, 14.0, 15.0, 16.0, 17.0, 18.0, 20.0, 25.0])


def test_lighter_track_shows_the_track_modified_cut_on_near_16_hz(lighter_on_table2):
    # Paper section 5.1.1 and Fig. 4: the rail at the contact peaks around the track-modified
    # cut-on of the ground (16 Hz, Ref. [6]) at low speed (the 0 m/s curve). The grid is
    # 1-2 Hz, so the peak is located to the nearest sample: 15-17 Hz.
    w = np.abs(lighter_on_table2.rail_receptance(FREQUENCIES, 0.0, np.array([0.0]), tolerance=1e-4))[:, 0]
    assert 15.0 <= FREQUENCIES[np.argmax(w)] <= 17.0


def test_the_cut_on_peak_is_flattened_at_60_m_per_s(lighter_on_table2):
    # At 60 m/s the 12-25 Hz part of the rail receptance has no peak left (it falls
    # monotonically) and |w(16 Hz)| is less than half its stationary value. What railvib
    # gives besides: the maximum moves down to 8-10 Hz, with a height close to the stationary
    # 16 Hz peak. Regression pin: 8-10 Hz and the 0.7-1.1 height ratio are railvib's own values
    # on 2026-12-16, not the paper's (Fig. 4 shows only that the peak is flattened;
    # docs/validation.md, "Disagreements with the paper").
    moving = np.abs(lighter_on_table2.rail_receptance(FREQUENCIES, 60.0, np.array([0.0]), tolerance=1e-4))[:, 0]
    still = np.abs(lighter_on_table2.rail_receptance(FREQUENCIES, 0.0, np.array([0.0]), tolerance=1e-4))[:, 0]
    band = (FREQUENCIES >= 12.0) & (FREQUENCIES <= 25.0)
    assert np.all(np.diff(moving[band]) < 0)
    assert moving[FREQUENCIES == 16.0][0] < 0.5 * still[FREQUENCIES == 16.0][0]
    assert FREQUENCIES[np.argmax(moving)] in (8.0, 10.0)
    assert 0.7 < moving.max() / still.max() < 1.1


def test_nodes_are_built_in_lazy_blocks_where_read():
    # A table of its own (another half-width: not the shared one). Two nearby pairs (one pair,
    # or pairs sharing one omega, go to the exact ground) read 4 x 4 stencils over 4-5 rows x
    # 1-2 blocks of block_size wavenumbers: at most 10 blocks are built, not whole rows (468
    # wavenumbers each); reading the same pairs again builds nothing, and
    # the values are those of the exact ground at the nodes (interpolation <= 1e-3 as above).
    ground = rv.presets.ground("sheng2004")
    table = rv.ground_under_track(ground, 1.2, tabulated=True)
    assert table.nodes_built == 0
    k = table.stiffness(beta=np.array([0.8, 0.8001]), omega=2 * np.pi * np.array([20.0, 20.01]))
    built = table.nodes_built
    assert 0 < built <= 10 * table.block_size, built
    table.stiffness(beta=np.array([0.8, 0.8001]), omega=2 * np.pi * np.array([20.0, 20.01]))
    assert table.nodes_built == built
    exact = rv.ground_under_track(ground, 1.2, tolerance=1e-5).stiffness(beta=np.array([0.8]), omega=np.array([2 * np.pi * 20.0]))
    assert abs(k[0] / exact[0] - 1.0) < 1e-3


def test_interpolation_at_the_low_ends_of_the_table(table):
    # Every moving-load line samples beside beta = Omega/c, where omega = Omega - beta c is
    # tiny, and fine grids sample beside beta = 0: those pairs are interpolated from the table
    # down to 1e-4 Hz and beta/omega = 1e-5 rad/m / 1 kHz. Against the exact ground there:
    # 1e-3 as in the mid-range test (the ground is nearly static there, and smooth in ln s).
    exact = rv.ground_under_track(rv.presets.ground("sheng2004"), HALF_WIDTH, tolerance=1e-5)
    beta = np.array([0.05, 0.2, 1.3, 2e-5, 3e-4, 4e-3])
    omega = 2 * np.pi * np.array([3e-4, -2e-3, 0.02, 7.0, -30.0, 0.7])
    k, reference = table.stiffness(beta=beta, omega=omega), exact.stiffness(beta=beta, omega=omega)
    assert np.all(np.abs(k / reference - 1.0) < 1e-3), np.abs(k / reference - 1.0)


def test_interpolation_where_k_G_is_nearly_singular():
    # Where the strip's displacement nearly cancels, H passes close to zero and k_G = 1/H has
    # a near-pole (|k_G| 2e10 -> 8e10 N/m^2 between 47.5 and 47.6 Hz at beta = 0.287 rad/m).
    # Interpolating k_G there was 120 % off at the mid-cell point below; interpolating H (the
    # table's way) is within 3e-3 of the local |H| (measured 1.5e-3), and K_R within 2e-3
    # (measured 1.2e-4).
    ground = rv.presets.ground("sheng2004")
    exact = rv.ground_under_track(ground, HALF_WIDTH, tolerance=1e-5)
    table = rv.ground_under_track(ground, HALF_WIDTH, tabulated=True)
    engine = rv.TrackGround(rv.presets.track("sheng2004_heavier"), ground)._engine
    beta = np.array([0.2786391938017763, 0.2786391938017763 * 1.025])
    omega = np.full(2, 2 * np.pi * 47.67577763752953)
    h_exact = exact.displacement(beta=beta, omega=omega, y=0.0)
    h_table = table.displacement(beta=np.append(beta, 1.0), omega=np.append(omega, 1.001 * omega[0]), y=0.0)[:-1]
    assert np.abs(h_table - h_exact).max() <= 3e-3 * np.abs(h_exact).max()
    k_exact = engine.condense_on(beta=beta, omega=omega, ground_stiffness=1 / h_exact)[0]
    k_table = engine.condense_on(beta=beta, omega=omega, ground_stiffness=1 / h_table)[0]
    assert np.abs(k_table / k_exact - 1.0).max() <= 2e-3
