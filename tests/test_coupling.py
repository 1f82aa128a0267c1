"""Wheel-rail coupling (paper Eq. 17-22, 36-39): closed forms, compatibility, symmetries, input checks.

Most tests run on a Winkler bed (an exact, fast ground for the track engine); the paper's
own statements on the layered ground are in test_paper_statements.py.
"""

import numpy as np
import pytest

import railvib as rv

WINKLER = rv.WinklerFoundation(stiffness=1.0e8, damping=2.0e5)


def model(vehicle="sheng2004_single_axle", track="sheng2004_lighter", count=1):
    vehicles = [rv.presets.vehicle(vehicle)] * count
    return rv.TrainModel(rv.Train(vehicles), rv.TrackGround(rv.presets.track(track), WINKLER))


@pytest.mark.parametrize("speed", [0.0, 30.0])
def test_single_axle_closed_form_eq36_to_39(speed):
    m = model()
    f = np.array([0.7, 1.87, 5.0, 9.2, 40.0, 120.0])
    A = 1e-4
    r = m.wheel_rail_response(f, speed, A)
    vehicle = m.train.vehicles[0]
    sigma_t = vehicle.closed_form_receptance(f)                           # Eq. 37, not Eq. 9
    sigma_r = m.track_ground.rail_receptance(f, speed, 0.0, tolerance=m.tolerance)   # Eq. 12, l_11 = 0
    k_h = vehicle.contact_stiffness[0]
    z1 = A * (np.exp(1j * 2 * np.pi * f / speed * m.axle_positions[0]) if speed > 0 else 1.0)
    denominator = sigma_t + sigma_r + 1.0 / k_h
    # 1e-9: the two routes differ only by rounding (Eq. 37 vs a 2x2 solve; same w_R).
    np.testing.assert_allclose(r.force[:, 0], -z1 / denominator, rtol=1e-9)                 # Eq. 36
    np.testing.assert_allclose(r.wheel_displacement[:, 0], sigma_t * z1 / denominator, rtol=1e-9)   # Eq. 38
    np.testing.assert_allclose(r.rail_displacement[:, 0], -sigma_r * z1 / denominator, rtol=1e-9)   # Eq. 39


def test_low_frequency_limit_wheel_follows_roughness():
    # Eq. 37-39, Omega -> 0: sigma_T -> inf, z_W -> z~ and z_R -> 0.
    r = model().wheel_rail_response([0.01], 0.0, 1e-4)
    assert abs(r.wheel_displacement[0, 0] / 1e-4 - 1) < 1e-3
    assert abs(r.rail_displacement[0, 0]) < 1e-3 * 1e-4


@pytest.mark.parametrize("speed", [0.0, 25.0])
def test_contact_compatibility_eq19_multi_axle(speed):
    m = model("mk3", count=2)
    f = np.geomspace(0.5, 200, 9)
    r = m.wheel_rail_response(f, speed, 1e-4)
    assert r.force.shape == (f.size, 8)
    lhs = r.wheel_displacement
    rhs = r.rail_displacement + r.roughness_input + r.force / r.contact_stiffness
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-12 * np.abs(lhs).max())


def test_input_phases_eq17_18():
    m = model("mk3")
    f = np.array([3.0, 30.0])
    moving = m.wheel_rail_response(f, 20.0, 2e-4)
    beta = 2 * np.pi * f / 20.0
    np.testing.assert_allclose(moving.roughness_input, 2e-4 * np.exp(1j * beta[:, None] * m.axle_positions[None]))
    still = m.wheel_rail_response(f, 0.0, 2e-4)                          # c = 0: in phase at every wheel
    np.testing.assert_allclose(still.roughness_input, 2e-4)


def test_negative_frequency_is_the_conjugate():
    m = model("mk3")
    f = np.array([2.0, 17.0, 90.0])
    plus = m.wheel_rail_response(f, 40.0, 1e-4)
    minus = m.wheel_rail_response(-f, 40.0, 1e-4)
    np.testing.assert_allclose(minus.force, np.conj(plus.force), rtol=1e-12)


def test_rail_matrix_is_not_symmetric_when_moving():
    m = model("mk3")
    S0 = m.rail_receptance_matrix([20.0], 0.0)[0]
    S1 = m.rail_receptance_matrix([20.0], 40.0)[0]
    np.testing.assert_allclose(S0, S0.T, rtol=0, atol=1e-9 * np.abs(S0).max())
    assert np.abs(S1 - S1.T).max() > 1e-3 * np.abs(S1).max()


def test_reduced_forces_match_the_direct_solution():
    # Q_l = P_l exp(-i beta a_l) (A = 1) at the table frequencies, where no interpolation happens.
    m = model("mk3")
    c = 30.0
    table_f = np.geomspace(1.0, 100.0, 9)
    table = m.rail_receptance_table(table_f, c)
    omega = 2 * np.pi * np.concatenate([table_f, -table_f])
    Q = m.reduced_forces(omega, c, table_f, table)
    P = m.wheel_rail_response(omega / (2 * np.pi), c, 1.0).force
    beta = omega / c
    np.testing.assert_allclose(Q, P * np.exp(-1j * beta[:, None] * m.axle_positions[None]), rtol=1e-9)


def test_reduced_forces_of_a_train_of_two_vehicles():
    # Two vehicle objects (two receptance blocks) and rail coupling between them: the engine's
    # solve against the direct one of wheel_rail_response, at the table frequencies.
    tg = rv.TrackGround(rv.presets.track("sheng2004_lighter"), WINKLER)
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3"), rv.presets.vehicle("sheng2004_single_axle")]), tg)
    c = 45.0
    table_f = np.geomspace(2.0, 80.0, 7)
    table = m.rail_receptance_table(table_f, c)
    omega = 2 * np.pi * np.concatenate([table_f, -table_f[::2]])
    Q = m.reduced_forces(omega, c, table_f, table)
    P = m.wheel_rail_response(omega / (2 * np.pi), c, 1.0).force
    np.testing.assert_allclose(Q, P * np.exp(-1j * (omega / c)[:, None] * m.axle_positions[None]), rtol=1e-9)
    with pytest.raises(ValueError, match="non-zero"):
        m.reduced_forces(np.array([0.0]), c, table_f, table)


@pytest.mark.parametrize("kwargs,needle", [
    (dict(frequency=[0.0, 1.0], speed=10.0), "frequency"),
    (dict(frequency=[np.nan], speed=10.0), "frequency"),
    (dict(frequency=[1.0], speed=-1.0), "speed"),
    (dict(frequency=[1.0], speed=np.inf), "speed"),
    (dict(frequency=[1.0], speed=1.0, roughness_amplitude=np.nan), "roughness_amplitude"),
    (dict(frequency=[[1.0]], speed=1.0), "frequency"),
])
def test_bad_input(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        model().wheel_rail_response(**kwargs)


def test_bad_construction():
    tg = rv.TrackGround(rv.presets.track("sheng2004_lighter"), WINKLER)
    with pytest.raises(ValueError, match="vehicles"):
        rv.TrainModel(rv.Train([]), tg)
    with pytest.raises(ValueError, match="train"):
        rv.TrainModel([rv.presets.vehicle("mk3")], tg)
    with pytest.raises(ValueError, match="track_ground"):
        rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]), WINKLER)


def test_observation_forces_give_the_same_sum_over_the_axles():
    # sum_l P_l exp(-i beta* a_l) = sum_k Q~_k exp(i omega a_k / c), omega = Omega - c beta*,
    # at the table frequencies (no interpolation), for any beta* (exact: rounding, 1e-9).
    m = model("mk3")
    c = 30.0
    table_f = np.geomspace(1.0, 100.0, 9)
    table = m.rail_receptance_table(table_f, c)
    omega = 2 * np.pi * np.concatenate([table_f, -table_f])
    beta_star = np.linspace(-3.0, 3.0, omega.size)
    Q = m.observation_forces(omega, beta_star, c, table_f, table)
    P = m.wheel_rail_response(omega / (2 * np.pi), c, 1.0).force
    a = m.axle_positions
    direct = np.sum(P * np.exp(-1j * beta_star[:, None] * a[None]), axis=1)
    observed = np.sum(Q * np.exp(1j * ((omega - c * beta_star) / c)[:, None] * a[None]), axis=1)
    np.testing.assert_allclose(observed, direct, rtol=1e-9)


@pytest.mark.parametrize("coaches", [1, 7])
def test_observation_forces_of_the_coarser_rows_are_those_of_that_table(coaches):
    # the pair (Q~, Q~ coarser) of one call is the forces of the table and those of its rows
    # alone, each as a call of its own would give them: in the engine (one coach, 4 axles)
    # and from the inverse tables (7 coaches, 28 axles, beyond ENGINE_SOLVE_ORDER: each
    # table its own grid), to the bit
    m = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")] * coaches),
                      rv.TrackGround(rv.presets.track("sheng2004_lighter"), WINKLER))
    c = 30.0
    table_f = np.geomspace(1.0, 100.0, 9)
    table = m.rail_receptance_table(table_f, c)
    rows = np.array([0, 2, 4, 6, 8])
    omega = 2 * np.pi * np.array([1.7, -3.3, 12.0, 55.0, -80.0])
    beta_star = np.array([0.3, -1.2, 2.0, -0.1, 0.7])
    Q, Q_coarser = m.observation_forces(omega, beta_star, c, table_f, table, coarser_rows=rows)
    assert np.array_equal(Q, m.observation_forces(omega, beta_star, c, table_f, table))
    assert np.array_equal(Q_coarser, m.observation_forces(omega, beta_star, c, table_f[rows], table[rows]))
    assert not np.allclose(Q, Q_coarser, rtol=1e-6)   # the interpolants differ: the test sees the rows
