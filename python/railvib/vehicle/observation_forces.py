"""The forces of a train as the ground at a fixed point sees them, at many quadrature nodes.

The spectra (:mod:`railvib.prediction.spectra`) need, at every node (Omega, beta*) of their
beta* integrals (~45k for a prediction 1-100 Hz), the observation forces of a unit roughness
harmonic (:meth:`railvib.TrainModel.observation_forces`)

    Q~ = -conj(e*) o C(Omega)^-T e*,    e*_l = exp(-i beta* a_l),

C = Sigma_T + Sigma_R + diag(1/k_H) the M x M coupling matrix of paper Eq. 22, its rail
receptances Sigma_R interpolated (cubic in ln f) from one table at the distinct axle
distances. C depends on Omega only, and so does its inverse: :class:`ObservationForces`
inverts C on a grid of excitation frequencies (the rail table's rows, each interval cut in
SUBDIVISIONS steps at least; a grid of their own for the coarser rows of the error
estimate) and at a node
interpolates C^-T by the 4-point Lagrange rule in ln f and applies it to e*: 4 M^2 products.
Up to ENGINE_AXLES the engine does that node by node
(``cpp/include/railvib/vehicle/wheel_rail_coupling.hpp``); for longer trains the nodes that
share a stencil are one matrix product (BLAS).

Solving C at every node instead costs a dense factorisation per node and table: for one Mk 3
coach 0.21 s of a 0.73 s prediction (with the vehicles' receptances at every node), now
0.04 s; ~20 us at 40 axles and ~245 us at 120 with LAPACK, with as much again to assemble C:
a 10-coach prediction 3.9 s and a 30-coach one 35-49 s, where with the inverses (and the
rest of the prediction sped up since) they take ~1.1 s and ~5 s (bench/bench_speed.py, one
core, best of three).

Why the inverse can be interpolated. C(Omega) varies with Omega through the vehicles'
receptances (damped modes), the contact springs (constant) and the rail receptances, which
are themselves a cubic in ln f between the table's rows; its inverse is as smooth wherever
C is far from singular, which the damping of the track and the suspensions ensures, and
nothing in C^-1 turns faster than the rail receptances the table already follows (at 40
rows per decade). The fast phases along the train are in e* and in the array factor, both
exact. The stencil keeps to one interval of the rail table: inside it C is analytic (the
rail receptances one cubic in ln f), across a row it has the kink of the piecewise cubic
(see :func:`_stencils`). On SUBDIVISIONS points per interval Q~ is within 1e-4 of max |Q~|
of the exact solves, falling as h^4 (tests/test_observation_forces.py), and the band levels
within 8e-4 dB of them for 1, 7 and 10 Mk 3 coaches (25, 60 and 83 m/s, 5-20 m, 1-100 Hz):
far below the rail table's own error, which ``level_error`` estimates from the forces of
every other row of the table (their inverses on a grid of their own).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from ..lagrange import lagrange_weights
from ..phasors import unit_phasors

#: Up to this many axles the engine applies the interpolated inverses node by node (4 M^2
#: products each); beyond, one matrix product per stencil (BLAS) costs less than the engine's
#: loop: 4096 nodes, 1-6 Mk 3 coaches, engine against BLAS: 0.7/2.8, 2.2/4.8, 7.4/7.7,
#: 16.3/11.0 ms at 4, 8, 16 and 24 axles (40: 39/19 ms).
ENGINE_AXLES = 16

#: Grid steps of the inverse table per interval of the rail-receptance table at least, >= 3
#: (a stencil of 4 in one interval), and POINTS_PER_DECADE at least: where the rail table is
#: coarser than 40 rows per decade its intervals are cut finer. 4: the levels of a
#: 7-coach Mk 3 at 83 m/s within 6e-4 dB of the exact node-by-node solves (3: 1.3e-3, 6:
#: 3e-5 dB); the 112 rows of a 1-100 Hz prediction make 449 inverses, and the coarser rows'
#: 56 intervals of 8 steps as many again: ~1 s of the 30-coach prediction (120 x 120 each).
SUBDIVISIONS = 4
POINTS_PER_DECADE = 160

#: Coupling matrices assembled and inverted at a time (ObservationForces).
INVERSE_CHUNK = 16


class ObservationForces:
    """Q~ of a train at any nodes, for one speed and one rail-receptance table.

    Built by :meth:`railvib.TrainModel.observation_force_rule`; ``at(omega, wavenumber)``
    returns [Q~] or [Q~, Q~ from the coarser rows] (each (n, M)) at excitation frequencies
    omega [rad/s] (any sign, non-zero) and observation wavenumbers beta* [rad/m].
    """

    def __init__(self, arguments_at, positions: np.ndarray, tables: list, breaks: np.ndarray):
        # arguments_at(omega, table_frequency, table): the engine's arguments at omega.
        # Each table its own grid (the coarser rows' forces are those a call on them alone
        # would give, to the bit): (ln f, pieces, C^-1 at the grid's frequencies) per table
        self._positions = positions
        self._breaks = breaks
        self._inverse_tables = []
        M = positions.size
        for frequency, values in tables:
            log_grid, pieces = _inverse_grid(frequency, breaks)
            omega = 2.0 * np.pi * np.exp(log_grid)
            inverses = np.empty((omega.size, M, M), dtype=complex)
            # INVERSE_CHUNK frequencies at a time: all of them at once were a second array
            # of the inverses' size to assemble and invert (for 30 coaches, 100 MB: its pages'
            # first touch cost 0.35 s, the assembly itself 0.02 s)
            for start in range(0, omega.size, INVERSE_CHUNK):
                chunk = slice(start, start + INVERSE_CHUNK)
                coupling, _ = _core.coupling_matrices(**arguments_at(omega[chunk], frequency, values))
                inverses[chunk] = np.linalg.inv(coupling)
            self._inverse_tables.append((log_grid, pieces, inverses))

    def at(self, omega: ArrayLike, wavenumber: ArrayLike) -> list:
        omega = np.ascontiguousarray(omega, dtype=float)
        beta = np.ascontiguousarray(wavenumber, dtype=float)
        if not np.all(np.isfinite(omega) & (omega != 0.0)):
            raise ValueError("excitation frequencies must be finite and non-zero")
        if not np.all(np.isfinite(beta)) or beta.shape != omega.shape:
            raise ValueError("wavenumber must be finite, one per excitation frequency")
        forces = []
        engine = self._positions.size <= ENGINE_AXLES
        e = None if engine else unit_phasors(-beta[:, None] * self._positions[None, :])    # e*, (n, M)
        for log_grid, pieces, inverses in self._inverse_tables:
            first, weights = _stencils(log_grid, pieces, self._breaks, np.abs(omega) / (2.0 * np.pi))
            if engine:
                forces.append(_core.interpolated_observation_forces(inverses=inverses, first=first, weights=weights,
                                                                    omega=omega, wavenumber=beta,
                                                                    positions=self._positions))
            else:
                forces.append(_products(inverses, first, weights, omega < 0, e))
        return forces


def _products(inverses, first, weights, negative, e) -> np.ndarray:
    """What the engine's interpolated_observation_forces computes node by node, for many axles:
    the nodes grouped by their stencil's first row, each group one matrix product (BLAS).
    negative: Omega < 0 (n,); e: e* (n, M)."""
    M = e.shape[1]
    order = np.argsort(first, kind="stable")
    first, e, negative, weights = first[order], e[order], negative[order], weights[order]
    # C(-|Omega|) = conj C(|Omega|): C^-T(Omega) e* = conj(C(|Omega|)^-T conj(e*))
    v = e.copy()
    np.conjugate(v, out=v, where=negative[:, None])
    # (C^-T v)^T = v^T C^-1: the stencil's four rows weighted, [w_0 v, .., w_3 v] against the
    # four inverses stacked, one product for the nodes of each stencil (in the stencils' order).
    # The weighted rows are formed a group at a time, in a buffer that stays in cache (all at
    # once they were 4x the forces' size, and 40 % of the time for 10 coaches), the real
    # weights applied to the real and imaginary parts (a real product, not a complex one)
    out = np.empty_like(e)
    starts = np.flatnonzero(np.r_[True, np.diff(first) != 0])
    ends = np.r_[starts[1:], first.size]
    rows = np.empty(((ends - starts).max(), 4, M), dtype=complex)
    for begin, end in zip(starts, ends):
        row, n = first[begin], end - begin
        np.multiply(weights[begin:end, :, None, None], v[begin:end].view(float).reshape(n, 1, M, 2),
                    out=rows[:n].view(float).reshape(n, 4, M, 2))
        np.matmul(rows[:n].reshape(n, 4 * M), inverses[row:row + 4].reshape(4 * M, M), out=out[begin:end])
    np.conjugate(out, out=out, where=negative[:, None])
    out *= -np.conj(e)
    unsorted = np.empty_like(out)
    unsorted[order] = out
    return unsorted


def _inverse_grid(table_frequency: np.ndarray, breaks: np.ndarray) -> tuple:
    """The inverse table's ln f (increasing) and its pieces, one per piece of the rail table
    between its breaks: (ln f of that piece's rows, index of each of its intervals' first grid
    point, with one more after the last). Each interval of the rail table is cut into
    max(SUBDIVISIONS, width x POINTS_PER_DECADE / ln 10) equal steps in ln f: the inverse
    table's spacing follows C^-1, not the density asked of the rail table (at the default 40
    rows per decade, 4 a row; at 5 rows per decade, 32: cut in 4 there, the intervals spanned
    a factor of 1.6 in f, and the forces of the table's error estimate, at 2.5 rows per
    decade, were so far off that the estimate's 40 Hz band fell to the floor under a 0.24 dB
    error)."""
    piece = np.searchsorted(breaks, table_frequency, side="right")
    grid, pieces, start = [], [], 0
    for k in range(breaks.size + 1):
        rows = np.log(table_frequency[piece == k])
        # the rail table has a row either side of every break: no piece is empty
        # (1e-9: rows at exactly 1/40 decade make 4 steps, not 5 by rounding)
        steps = np.diff(rows) * POINTS_PER_DECADE / np.log(10.0)
        counts = np.maximum(SUBDIVISIONS, np.ceil(steps - 1e-9)).astype(np.int64)
        inner = [rows[i] + (rows[i + 1] - rows[i]) * np.arange(n) / n for i, n in enumerate(counts)]
        grid.append(np.concatenate(inner + [rows[-1:]]))
        pieces.append((rows, start + np.concatenate([[0], np.cumsum(counts)])))
        start += grid[-1].size
    return np.concatenate(grid), pieces


def _stencils(log_grid: np.ndarray, pieces: list, breaks: np.ndarray, frequency: np.ndarray) -> tuple:
    """First grid point and 4 weights (n, 4) of each frequency's Lagrange rule in ln f.

    The frequency's piece and rail interval as the engine reads the rail table
    (``interpolation_weights``: clamped to the table's ends, a break equal to it counting as
    below it, a frequency in the gap between a piece's end row and its break extrapolated
    from the end interval), then the 4 of that interval's grid points around it. Within a
    rail interval C(Omega) is analytic (the rail receptances one cubic in ln f, the vehicles
    exact); a stencil across a row would meet the kink of the piecewise cubic there and
    converge as h^2, not h^4 (measured: 0.0137, 0.0077, 0.0017, 0.0005 dB at 2, 4, 8, 16
    points per interval). A piece of one row is constant (weight 1 on its point, the stencil's
    other three points, of the pieces around, weighted 0): every stencil's four points exist
    (the rail table has two rows at least, the grid five points)."""
    x = np.log(frequency)
    k = np.searchsorted(np.log(breaks), x, side="right") if breaks.size else np.zeros(x.size, dtype=int)
    first = np.empty(x.size, dtype=np.int64)
    weights = np.zeros((x.size, 4))
    for piece in np.unique(k):
        at = np.flatnonzero(k == piece)
        rows, starts = pieces[piece]
        if rows.size == 1:                        # the grid's 4 points from here, weight 1 on it
            first[at] = min(starts[0], log_grid.size - 4)
            weights[at, starts[0] - first[at]] = 1.0
            continue
        u = np.clip(x[at], rows[0], rows[-1])
        interval = np.clip(np.searchsorted(rows, u, side="right") - 1, 0, rows.size - 2)
        low, width = rows[interval], rows[interval + 1] - rows[interval]
        steps = starts[interval + 1] - starts[interval]
        # the interval's grid points low + width m / steps, m = 0 .. steps; 4 around u
        above = np.floor((u - low) / width * steps).astype(np.int64) + 1
        first[at] = starts[interval] + np.clip(above - 2, 0, steps + 1 - 4)
        weights[at] = lagrange_weights(x[at], log_grid[first[at][:, None] + np.arange(4)])
    return first, weights
