"""Moving-load receptances at many outputs (the signed axle distances of a long train): the
sums through the non-uniform FFT against the direct sums on the same wavenumber rule."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import railvib as rv
from railvib.axle_distances import distinct_axle_distances

SPEED = 60.0  # m/s
#: The largest grid whose sums may go through the transform (a lattice of 2^18 points:
#: NonuniformFft::largest_lattice); larger ones keep the direct sums.
LARGEST_TRANSFORMED = 131072


def heavier_on_winkler():
    """The heavier track (Table 3) on a damped Winkler bed: the same rule as over the layered
    ground, without the k_G table to build."""
    return rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.WinklerFoundation(1e8, 2e5))


def train_distances(coaches):
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")] * coaches), heavier_on_winkler())
    return distinct_axle_distances(model.axle_positions)[0]


def weighted_l1(tg, frequency, grid):
    """(h/2pi) sum_j |F_j| of the rail integrand F = 1/K_R(beta_j, Omega - beta_j c) on the
    grid's wavenumbers beta_j = o + (j - N/2 + 1/2) h, o = fmod(Omega/c, h): what the errors
    of both ways of summing are relative to."""
    h, n, omega = grid.step, grid.size, 2 * math.pi * frequency
    beta = math.fmod(omega / SPEED, h) + (np.arange(n) - n / 2 + 0.5) * h
    rail_stiffness, _ = tg._engine.condense(beta=beta, omega=omega - beta * SPEED)
    return h / (2 * math.pi) * np.abs(1.0 / rail_stiffness).sum()


def direct(tg, frequency, x, grid):
    """The same rule summed directly: in chunks of 16 outputs (the rule sums fewer than 24
    outputs directly, at any grid; with the grid given the chunks share it)."""
    return np.concatenate([tg.rail_receptance(frequency, SPEED, x[k:k + 16], grid=grid)
                           for k in range(0, x.size, 16)])


@pytest.mark.parametrize("frequency", [30.0, 63.0, 400.0])
def test_thirty_coach_distances_by_fft_equal_the_direct_sums(frequency):
    # The 531 signed distances of a 30-coach Mk 3 train (out to 686 m): the adaptive call sums
    # them through the FFT; on its final grid, the direct sums must agree to 1e-12 of max |w|:
    # the transform's error bound is 4.1e-15 of (h/2pi) sum |F| and the direct sums' own
    # worst-case rounding ~256 eps = 5.7e-14 of it (detail/nonuniform_fft.hpp,
    # moving_load_fft.hpp), together < 1e-12 max |w| while (h/2pi) sum |F| < 16 max |w| (checked:
    # 1.3-2.1 here, a peaked, decaying integrand). Measured: ~4e-15 of max |w|.
    tg = heavier_on_winkler()
    x = train_distances(30)
    assert x.size == 531 and np.abs(x).max() > 680.0
    auto = tg.rail_receptance(frequency, SPEED, x, full_output=True)
    assert auto.converged and auto.grid_size <= LARGEST_TRANSFORMED  # summed through the transform
    grid = rv.WavenumberGrid(float(auto.wavenumber_step), int(auto.grid_size))
    fixed = tg.rail_receptance(frequency, SPEED, x, grid=grid)
    # The adaptive call's values are the rule of its final grid (the same samples, poles and sums).
    assert np.array_equal(fixed, auto.values)
    reference = direct(tg, frequency, x, grid)
    assert weighted_l1(tg, frequency, grid) < 16.0 * np.abs(reference).max()
    assert np.abs(fixed - reference).max() <= 1e-12 * np.abs(reference).max()


def test_random_points_by_fft_equal_the_direct_sums():
    # 400 points at random in |x| < 700 m, on the grid the adaptation chooses for them at 40 Hz
    # and on the one before its last range doubling (half the range: another tail model).
    tg = heavier_on_winkler()
    x = np.random.default_rng(5).uniform(-700.0, 700.0, 400)
    auto = tg.rail_receptance(40.0, SPEED, x, full_output=True)
    assert auto.converged and auto.grid_size <= LARGEST_TRANSFORMED
    for size in (int(auto.grid_size), int(auto.grid_size) // 2):
        grid = rv.WavenumberGrid(float(auto.wavenumber_step), size)
        with warnings.catch_warnings():  # the half range does not meet the tolerance: not what is tested
            warnings.simplefilter("ignore", rv.ConvergenceWarning)
            fixed = tg.rail_receptance(40.0, SPEED, x, grid=grid)
            reference = direct(tg, 40.0, x, grid)
        assert weighted_l1(tg, 40.0, grid) < 16.0 * np.abs(reference).max()
        assert np.abs(fixed - reference).max() <= 1e-12 * np.abs(reference).max()  # as above


def test_ten_coach_distances_by_fft_equal_the_direct_sums():
    # The 171 distances of a 10-coach train at three frequencies in one call (the transform
    # from ~130 outputs on: detail/nonuniform_fft.hpp), against the direct sums on each
    # frequency's grid; tolerance as above.
    tg = heavier_on_winkler()
    x = train_distances(10)
    assert x.size == 171
    frequencies = np.array([20.0, 80.0, 250.0])
    auto = tg.rail_receptance(frequencies, SPEED, x, full_output=True)
    assert auto.converged.all() and np.all(auto.grid_size <= LARGEST_TRANSFORMED)
    for i, f in enumerate(frequencies):
        grid = rv.WavenumberGrid(float(auto.wavenumber_step[i]), int(auto.grid_size[i]))
        reference = direct(tg, f, x, grid)
        assert weighted_l1(tg, f, grid) < 16.0 * np.abs(reference).max()
        assert np.abs(auto.values[i] - reference).max() <= 1e-12 * np.abs(reference).max()
