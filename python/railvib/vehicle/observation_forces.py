"""The forces of a train as the ground at a fixed point sees them, at many quadrature nodes.

The spectra (:mod:`railvib.prediction.spectra`) need, at every node (Omega, beta*) of their
beta* integrals (~45k for a prediction 1-100 Hz), the observation forces of a unit roughness
harmonic (:meth:`railvib.TrainModel.observation_forces`)

    Q~ = -conj(e*) o C(Omega)^-T e*,    e*_l = exp(-i beta* a_l),

C = Sigma_T + Sigma_R + diag(1/k_H) the M x M coupling matrix of paper Eq. 22, its rail
receptances Sigma_R interpolated (cubic in ln f) from one table at the distinct axle
distances. :class:`ObservationForces` holds what every node shares (the table, the train)
and evaluates Q~ at any set of nodes, in one of two ways:

- up to ENGINE_SOLVE_ORDER axles (a few vehicles), exactly at every node: C assembled and
  solved node by node in the engine (``cpp/include/railvib/vehicle/wheel_rail_coupling.hpp``);
- for longer trains, from a table of the inverses C^-1 on a grid of excitation frequencies
  (the rail table's rows, each interval cut in SUBDIVISIONS): C^-T(Omega) is interpolated
  like Sigma_R, by the 4-point Lagrange rule in ln f within each piece between the table's
  breaks, and applied to e*. The exact solves cost two dense M x M factorisations per node
  (one more for the table's error estimate), ~20 us at 40 axles and ~245 us at 120 with
  LAPACK: 1.8 s and 22 s of a 10- and a 30-coach prediction, with as much again to assemble
  the matrices. Here a node costs the 4 M^2 products of its stencil, done as one matrix
  product (BLAS) for all the nodes that share a stencil, and the inverses ~ 4 x 112 dense
  inversions in all.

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
of 7- and 10-coach Mk 3 trains within 8e-4 dB of them (25, 60 and 83 m/s, 5-20 m, 1-100 Hz):
far below the rail table's own error, which ``level_error`` estimates from the forces of
every other row of the table (their inverses on a grid of their own).
"""

from __future__ import annotations

from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from .vehicle import ENGINE_SOLVE_ORDER

#: Grid points of the inverse table per interval of the rail-receptance table (trains of more
#: than ENGINE_SOLVE_ORDER axles), >= 3 (a stencil of 4 in one interval). 4: the levels of a
#: 7-coach Mk 3 at 83 m/s within 6e-4 dB of the exact node-by-node solves (3: 1.3e-3, 6:
#: 3e-5 dB); the 112 rows of a 1-100 Hz prediction make 445 inverses (and 223 for the
#: coarser rows), 0.5 s of the 30-coach prediction.
SUBDIVISIONS = 4

#: Nodes per matrix product at most (memory: a group's stencil rows times M complex numbers).
GROUP_NODES = 2048


class ObservationForces:
    """Q~ of a train at any nodes, for one speed and one rail-receptance table.

    Built by :meth:`railvib.TrainModel.observation_force_rule`; ``at(omega, wavenumber)``
    returns [Q~] or [Q~, Q~ from the coarser rows] (each (n, M)) at excitation frequencies
    omega [rad/s] (any sign, non-zero) and observation wavenumbers beta* [rad/m].
    """

    def __init__(self, arguments_at, positions: np.ndarray, tables: list, breaks: np.ndarray):
        # arguments_at(omega, table_frequency, table): the engine's arguments at omega
        self._arguments_at = arguments_at
        self._positions = positions
        self._tables = tables
        self._breaks = breaks
        self._exact = positions.size <= ENGINE_SOLVE_ORDER
        if not self._exact:
            # each table its own grid (the coarser rows' forces are those a call on them alone
            # would give, to the bit): (ln f, pieces, inverses) per table
            self._inverse_tables = []
            for frequency, values in tables:
                log_grid, pieces = _inverse_grid(frequency, breaks)
                self._inverse_tables.append((log_grid, pieces, self._inverses_at(log_grid, frequency, values)))

    @property
    def exact(self) -> bool:
        """True if C is solved at every node (short trains), False if its inverse is interpolated."""
        return self._exact

    def _inverses_at(self, log_grid, table_frequency, table) -> np.ndarray:
        """C^-1 at the grid frequencies, (n_grid + 3, M, M): three zero matrices after the last,
        so that every stencil's four rows exist (a short piece weights the missing ones 0)."""
        omega = 2.0 * np.pi * np.exp(log_grid)
        coupling, _ = _core.coupling_matrices(**self._arguments_at(omega, table_frequency, table))
        M = self._positions.size
        inverses = np.zeros((omega.size + 3, M, M), dtype=complex)
        inverses[:omega.size] = np.linalg.inv(coupling)
        return inverses

    def at(self, omega: ArrayLike, wavenumber: ArrayLike) -> list:
        omega = np.ascontiguousarray(omega, dtype=float)
        beta = np.ascontiguousarray(wavenumber, dtype=float)
        if self._exact:
            arguments = self._arguments_at(omega, *self._tables[0])
            if len(self._tables) == 1:
                return [_core.observation_forces(wavenumber=beta, **arguments)]
            return list(_core.observation_forces(wavenumber=beta, coarser_frequency=self._tables[1][0],
                                                 coarser_table=self._tables[1][1], **arguments))
        if not np.all(np.isfinite(omega) & (omega != 0.0)):
            raise ValueError("excitation frequencies must be finite and non-zero")
        e = np.exp(-1j * beta[:, None] * self._positions[None, :])            # e*, (n, M)
        negative = omega < 0
        # C(-|Omega|) = conj C(|Omega|): C^-T(Omega) e* = conj(C(|Omega|)^-T conj(e*))
        v = np.where(negative[:, None], np.conj(e), e)
        forces = []
        M = self._positions.size
        for log_grid, pieces, inverses in self._inverse_tables:
            first, weights = _stencils(log_grid, pieces, self._breaks, np.abs(omega) / (2.0 * np.pi))
            out = np.empty_like(e)
            order = np.argsort(first, kind="stable")
            starts = np.flatnonzero(np.r_[True, np.diff(first[order]) != 0])
            for begin, end in zip(starts, np.r_[starts[1:], order.size]):
                for lower in range(begin, end, GROUP_NODES):
                    nodes = order[lower:min(end, lower + GROUP_NODES)]
                    row = first[nodes[0]]
                    # (C^-T v)^T = v^T C^-1: the stencil's four rows weighted, as one product
                    left = (weights[nodes][:, :, None] * v[nodes][:, None, :]).reshape(nodes.size, 4 * M)
                    out[nodes] = left @ inverses[row:row + 4].reshape(4 * M, M)
            forces.append(out)
        for out in forces:
            np.conjugate(out, out=out, where=negative[:, None])
            out *= -np.conj(e)
        return forces


def _inverse_grid(table_frequency: np.ndarray, breaks: np.ndarray) -> tuple:
    """The inverse table's ln f (increasing) and its pieces, one per piece of the rail table
    between its breaks: (ln f of that piece's rows, index of its first grid point). A piece's
    grid is its rows with SUBDIVISIONS - 1 points between each two, equally spaced in ln f:
    rail interval i of the piece holds grid points first + i SUBDIVISIONS .. + SUBDIVISIONS."""
    piece = np.searchsorted(breaks, table_frequency, side="right")
    grid, pieces, start = [], [], 0
    steps = np.arange(SUBDIVISIONS) / SUBDIVISIONS
    for k in range(breaks.size + 1):
        rows = np.log(table_frequency[piece == k])
        # the rail table has a row either side of every break: no piece is empty
        inner = (rows[:-1, None] + np.diff(rows)[:, None] * steps[None, :]).ravel()
        grid.append(np.append(inner, rows[-1]))
        pieces.append((rows, start))
        start += grid[-1].size
    return np.concatenate(grid), pieces


def _stencils(log_grid: np.ndarray, pieces: list, breaks: np.ndarray, frequency: np.ndarray) -> tuple:
    """First grid point and 4 weights (n, 4) of each frequency's Lagrange rule in ln f.

    The frequency's piece and rail interval as the engine reads the rail table
    (``interpolation_weights``: clamped to the table's ends, a break equal to it counting as
    below it, a frequency in the gap between a piece's end row and its break extrapolated
    from the end interval), then the 4 of that interval's SUBDIVISIONS + 1 grid points around
    it. Within a rail interval C(Omega) is analytic (the rail receptances one cubic in ln f,
    the vehicles exact); a stencil across a row would meet the kink of the piecewise cubic
    there and converge as h^2, not h^4 (measured: 0.0137, 0.0077, 0.0017, 0.0005 dB at 2, 4,
    8, 16 points per interval). A piece of one row is constant (weight 1)."""
    x = np.log(frequency)
    k = np.searchsorted(np.log(breaks), x, side="right") if breaks.size else np.zeros(x.size, dtype=int)
    first = np.empty(x.size, dtype=np.int64)
    weights = np.zeros((x.size, 4))
    for piece in np.unique(k):
        at = np.flatnonzero(k == piece)
        rows, start = pieces[piece]
        if rows.size == 1:
            first[at], weights[at, 0] = start, 1.0
            continue
        u = np.clip(x[at], rows[0], rows[-1])
        interval = np.clip(np.searchsorted(rows, u, side="right") - 1, 0, rows.size - 2)
        low, width = rows[interval], rows[interval + 1] - rows[interval]
        # grid points low + width m / SUBDIVISIONS, m = 0 .. SUBDIVISIONS; 4 around u
        above = np.floor((u - low) / width * SUBDIVISIONS).astype(np.int64) + 1
        offset = np.clip(above - 2, 0, SUBDIVISIONS + 1 - 4)
        first[at] = start + interval * SUBDIVISIONS + offset
        nodes = log_grid[first[at][:, None] + np.arange(4)]                          # (n, 4)
        for a in range(4):
            w = np.ones(at.size)
            for b in range(4):
                if b != a:
                    w *= (x[at] - nodes[:, b]) / (nodes[:, a] - nodes[:, b])
            weights[at, a] = w
    return first, weights
