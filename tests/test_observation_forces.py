"""The observation forces from interpolated inverses of the coupling matrix.

C(Omega)^-T is interpolated (cubic in ln f within each interval of the rail-receptance
table) from its inverses on SUBDIVISIONS points per interval, instead of solving C at every
node (railvib.vehicle.observation_forces). Checked here against the exact solves of the same
C: exact at the grid's own points, converging at fourth order between them, with the
table's breaks, the engine's node-by-node rule against the matrix products of long trains,
and in the band levels.
"""

import warnings

import numpy as np
import pytest

import railvib as rv
from railvib import _core
from railvib.prediction.undamped_crossings import bracketed_rows
from railvib.vehicle import observation_forces

WINKLER = rv.WinklerFoundation(stiffness=1.0e8, damping=2.0e5)
SPEED = 40.0


def long_train(coaches=7, ground=WINKLER):
    return rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")] * coaches),
                         rv.TrackGround(rv.presets.track("sheng2004_heavier"), ground))


@pytest.fixture(scope="module")
def table():
    """A 7-coach train (28 axles) and its rail table at 40 rows per decade, 2-200 Hz, as the
    prediction makes it."""
    model = long_train()
    assert model.axle_positions.size > observation_forces.ENGINE_AXLES
    frequency = np.geomspace(2.0, 200.0, 81)
    return model, frequency, model.rail_receptance_table(frequency, SPEED)


def exact(model, omega, beta_star, frequency, values, breaks=()):
    """Q~ = -conj(e*) o C^-T e* with C assembled by the engine at each node and solved densely."""
    arguments = model._coupling_arguments(omega, SPEED, frequency, values, breaks)
    coupling, _ = _core.coupling_matrices(**arguments)
    e = np.exp(-1j * beta_star[:, None] * model.axle_positions[None, :])
    return -np.conj(e) * np.linalg.solve(np.swapaxes(coupling, 1, 2), e[..., None])[..., 0]


def nodes(frequency_range, count, seed=1):
    rng = np.random.default_rng(seed)
    f = np.exp(rng.uniform(*np.log(frequency_range), count))
    omega = 2 * np.pi * f * rng.choice([-1.0, 1.0], count)
    return omega, rng.uniform(-3.0, 3.0, count)


def relative_error(model, omega, beta_star, frequency, values, breaks=()):
    rule = model.observation_force_rule(SPEED, frequency, values, breaks)
    reference = exact(model, omega, beta_star, frequency, values, breaks)
    return np.abs(rule.at(omega, beta_star)[0] - reference).max() / np.abs(reference).max()


def test_exact_at_the_grid_points(table):
    # at the grid's own frequencies (both signs) the interpolated inverse is the inverse:
    # rounding only (the inverse against a solve, 28 x 28: 1e-11 measured ~1e-13)
    model, frequency, values = table
    grid = np.exp(observation_forces._inverse_grid(frequency, np.array([]))[0])
    omega = 2 * np.pi * np.concatenate([grid[::7], -grid[3::11]])
    beta_star = np.linspace(-2.0, 2.0, omega.size)
    assert relative_error(model, omega, beta_star, frequency, values) < 1e-11


def test_fourth_order_between_the_grid_points(table, monkeypatch):
    # between them the error falls as h^4: 2x the points, >= 8x less error (16x ideally, 17.5x
    # measured: 9.5e-5 and 5.4e-6 of max |Q~|; the margin for the spread over random nodes).
    # 3e-4 of max |Q~| moves a level by at most 0.003 dB.
    model, frequency, values = table
    omega, beta_star = nodes((2.0, 200.0), 400)
    errors = {}
    for subdivisions in (4, 8):
        monkeypatch.setattr(observation_forces, "SUBDIVISIONS", subdivisions)
        errors[subdivisions] = relative_error(model, omega, beta_star, frequency, values)
    assert errors[4] < 3e-4
    assert errors[8] < errors[4] / 8


def test_each_stencil_keeps_to_its_piece_between_breaks(table):
    # with a break in the table (w_R may jump there: the prediction's table has a row either
    # side of it, undamped_crossings.bracketed_rows), the nodes either side read only their own
    # piece, as the engine reads the rail table; nodes in the narrow gap between a piece's end
    # row and the break are extrapolated from the end interval. Same bound as without a break
    # (measured 1.0e-4: the intervals next to a break are up to 1.4x the others, their rows
    # within half a spacing of it dropped).
    model, grid, _ = table
    frequency, breaks = bracketed_rows(grid, [(41.3, 1e-3)])
    values = model.rail_receptance_table(frequency, SPEED)
    omega, beta_star = nodes((35.0, 50.0), 300, seed=2)
    omega = np.append(omega, 2 * np.pi * breaks[0] * np.array([1 - 1e-4, 1 + 1e-4, -1 + 1e-4]))   # in the gaps
    beta_star = np.append(beta_star, [0.5, -0.5, 1.0])
    assert relative_error(model, omega, beta_star, frequency, values, breaks) < 3e-4
    # the pieces do matter: a jump of w_R above the break leaves the forces below unchanged
    rule = model.observation_force_rule(SPEED, frequency, values, breaks)
    jumped = values.copy()
    jumped[frequency > breaks[0]] *= 1.1
    other = model.observation_force_rule(SPEED, frequency, jumped, breaks)
    below = np.abs(omega) / (2 * np.pi) < breaks[0]
    assert 0 < below.sum() < below.size
    np.testing.assert_array_equal(rule.at(omega[below], beta_star[below])[0],
                                  other.at(omega[below], beta_star[below])[0])
    assert not np.allclose(rule.at(omega[~below], beta_star[~below])[0],
                           other.at(omega[~below], beta_star[~below])[0])


@pytest.mark.parametrize("coaches", [1, 4])
def test_the_engine_and_the_matrix_products_agree(coaches, monkeypatch):
    # a few vehicles node by node in the engine, long trains by matrix products (BLAS): the
    # same sums in another order, rounding only (measured ~1e-15 of max |Q~|); one coach (4
    # axles) and four (16, ENGINE_AXLES) both ways, against the exact solves too
    model = long_train(coaches)
    assert model.axle_positions.size <= observation_forces.ENGINE_AXLES
    frequency = np.geomspace(2.0, 200.0, 81)
    values = model.rail_receptance_table(frequency, SPEED)
    omega, beta_star = nodes((2.0, 200.0), 500, seed=3)
    engine = model.observation_force_rule(SPEED, frequency, values).at(omega, beta_star)[0]
    monkeypatch.setattr(observation_forces, "ENGINE_AXLES", 0)
    products = model.observation_force_rule(SPEED, frequency, values).at(omega, beta_star)[0]
    scale = np.abs(engine).max()
    assert np.abs(engine - products).max() < 1e-12 * scale
    reference = exact(model, omega, beta_star, frequency, values)
    assert np.abs(engine - reference).max() < 3e-4 * scale       # as the long train's, above


def test_long_train_levels_converge_with_the_inverse_grid(monkeypatch):
    # The band levels of a 7-coach train at 60 m/s on the Table 2 ground, 4 points per
    # interval against 12: within 0.002 dB (measured <= 8e-4 dB over 1-100 Hz at 25, 60 and
    # 83 m/s at 5-20 m against the exact node-by-node solves, 7 and 10 coaches), far inside
    # the 0.1 dB the defaults are validated to.
    model = long_train(ground=rv.presets.ground("sheng2004"))
    levels = {}
    for subdivisions in (4, 12):
        monkeypatch.setattr(observation_forces, "SUBDIVISIONS", subdivisions)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            levels[subdivisions] = model.predict(speed=60.0, distances=[10.0],
                                                 roughness=rv.roughness.preset("combined_default"),
                                                 bands=(31.5, 63.0)).level_total
    difference = np.abs(levels[4] - levels[12]).max()
    assert 0 < difference < 0.002


def test_a_piece_of_one_row_is_constant_and_its_stencil_stays_in_the_grid():
    # a break between the last two rows leaves a piece of one row: its nodes (beyond the
    # break, and beyond the table's end, clamped) take that row's inverse alone, through a
    # stencil whose other three points (of the piece before) weigh 0
    frequency = np.array([1.0, 2.0, 4.0, 8.0])
    breaks = np.array([6.0])
    log_grid, pieces = observation_forces._inverse_grid(frequency, breaks)
    first, weights = observation_forces._stencils(log_grid, pieces, breaks, np.array([7.0, 20.0, 3.0]))
    last = log_grid.size - 1
    assert np.exp(log_grid[last]) == pytest.approx(8.0)
    for node in (0, 1):
        assert first[node] + 3 <= last
        np.testing.assert_array_equal(weights[node], [0.0, 0.0, 0.0, 1.0])
    # below the break: the 4-point rule of its own piece, weights summing to 1
    assert np.exp(log_grid[first[2] + 3]) <= 4.0 + 1e-12 and weights[2].sum() == pytest.approx(1.0)
