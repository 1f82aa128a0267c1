"""The wheel-rail coupling of a train on a track-ground system (paper Section 3, Eq. 17-22).

A roughness harmonic ``z(x) = A exp(i beta x)`` under a train running at speed c > 0 excites
every wheel-rail contact at ``Omega = c beta`` (Eq. 18); the l-th contact, at ``x = a_l + c t``,
sees ``z~_l = A exp(i beta a_l)``. With the Hertz springs (Eq. 19) and the receptances of
the train (Sigma_T, Eq. 10, wheelset displacement per force, downward) and of the rail in the
moving frame (Sigma_R, Eq. 12-15, ``sigma^R_jk = w_R(a_j - a_k)``), the dynamic wheel-rail
forces solve (Eq. 22)

    (Sigma_T + Sigma_R + diag(1/k_H)) P = -z~,

and the displacements of the wheelsets and of the rail at the contacts are (Eq. 20-21)
``z_W = -Sigma_T P`` and ``z_R = Sigma_R P``; the contact compatibility
``z_W = z_R + z~ + P/k_H`` (Eq. 19) then holds.

Speed 0: there is no moving roughness; the excitation frequency is given directly and the
input is the same displacement ``A`` at every wheel (in phase), so ``z~_l = A``.

Negative excitation frequencies (both signs of Omega enter Eq. 33): every receptance at
``-Omega`` is the complex conjugate of the one at ``+Omega`` (Sigma_W(-f) = conj Sigma_W(f),
and ``w_R^{-Omega}(xi) = conj w_R^{Omega}(xi)`` because K_R(-beta, -omega) = conj K_R(beta,
omega)), and so is the input for a real A: the response at ``-f`` is the conjugate of the one
at ``f``. Frequency 0 is rejected (a free-floating vehicle has an infinite receptance there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from typing import Optional, TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from ..axle_distances import distinct_axle_distances
from ..checks import finite_array, finite_number
from ..conventions import TWO_PI
from ..track.track_ground import TrackGround
from .train import Train
from .observation_forces import ObservationForces
from .vehicle import ENGINE_SOLVE_ORDER, solve_batched

if TYPE_CHECKING:  # annotations only
    from ..prediction.passby import Passby
    from ..prediction.spectra import Prediction
    from ..roughness.spectrum import RoughnessSpectrum

#: Default relative tolerance of the rail receptances used by the coupling: 1e-4 of the
#: largest |w_R| changes a force by ~1e-4 relative (0.001 dB), far below any plotted or banded
#: difference; the engine's 1e-6 costs 4-8x the wavenumber points at low frequency.
COUPLING_TOLERANCE = 1e-4


@dataclass(frozen=True)
class WheelRailResponse:
    """Dynamic wheel-rail forces and contact displacements for a roughness harmonic.

    frequency: excitation frequencies Omega/2pi [Hz] (n_frequency,); speed [m/s];
    roughness_amplitude A [m]; axle_positions a_l [m] (n_axles,), leading first.
    roughness_input: z~_l [m] (n_frequency, n_axles), ``A exp(i Omega a_l / c)`` (c > 0) or
    ``A`` (c = 0). force P_l [N] (positive in compression of the contact spring),
    wheel_displacement z_W,l [m] and rail_displacement z_R,l [m] (positive downward): complex,
    (n_frequency, n_axles), amplitudes of ``exp(i Omega t)``.
    """

    frequency: np.ndarray
    speed: float
    roughness_amplitude: complex
    axle_positions: np.ndarray
    roughness_input: np.ndarray
    force: np.ndarray
    wheel_displacement: np.ndarray
    rail_displacement: np.ndarray
    contact_stiffness: np.ndarray = field(repr=False)


def _check_train(train) -> Train:
    if not isinstance(train, Train):
        raise ValueError(f"train must be a railvib.Train (vehicles in running order), got {type(train).__name__}")
    if train.number_of_axles < 1:
        raise ValueError("train must have at least one axle")
    return train


def _excitation_frequencies(frequency) -> np.ndarray:
    f = finite_array("frequency [Hz]", frequency)
    if f.ndim > 1:
        raise ValueError("frequency must be a number or a 1D array [Hz]")
    f = np.atleast_1d(f)
    if f.size == 0:
        raise ValueError("frequency must not be empty [Hz]")
    if np.any(f == 0):
        raise ValueError("frequency must be non-zero [Hz]: the dynamic wheel-rail forces vanish at 0 Hz "
                         "(a free-floating vehicle has an infinite receptance there)")
    return f


def _solve(coupling: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve a batch of (M, M) systems against (M,) right-hand sides: (n, M, M), (n, M) -> (n, M)."""
    return solve_batched(coupling, rhs[..., None])[..., 0]


class TrainModel:
    """A train on a track-ground system: ``TrainModel(train, track_ground)``.

    train: :class:`railvib.Train` (vehicles in running order, leading first).
    track_ground: :class:`railvib.TrackGround`. tolerance: relative accuracy asked of the rail
    receptances (see :data:`COUPLING_TOLERANCE`).
    """

    def __init__(self, train: Train, track_ground: TrackGround, *, tolerance: float = COUPLING_TOLERANCE):
        self.train = _check_train(train)
        if not isinstance(track_ground, TrackGround):
            raise ValueError(f"track_ground must be a railvib.TrackGround, got {type(track_ground).__name__}")
        self.track_ground = track_ground
        self.tolerance = finite_number("tolerance", tolerance, minimum=0.0, maximum=0.1, minimum_inclusive=False)
        positions = np.asarray(train.axle_positions, dtype=float)
        self._positions = positions
        self._distances, self._distance_index, _ = distinct_axle_distances(positions)
        self._contact = np.asarray(train.contact_stiffness, dtype=float)

    @property
    def axle_positions(self) -> np.ndarray:
        """a_l [m] at t = 0, leading first."""
        return self._positions.copy()

    # ------------------------------------------------------------------ receptances
    def rail_receptance_matrix(self, frequency: ArrayLike, speed: float) -> np.ndarray:
        """Sigma_R(Omega) (paper Eq. 12-15) [m/N] for frequencies [Hz] of either sign (non-zero),
        shape (n_frequency, M, M): one rail-receptance evaluation per |frequency| at the
        distinct axle distances."""
        f = _excitation_frequencies(frequency)
        values = self.rail_receptance_table(np.abs(f), speed)
        values = np.where((f < 0)[:, None], np.conj(values), values)
        return values[:, self._distance_index]

    def rail_receptance_table(self, positive_frequency: ArrayLike, speed: float, threads: int = 1) -> np.ndarray:
        """w_R(f, c, a_j - a_k) at the distinct distances, (n_frequency, n_distances);
        threads: frequencies computed in parallel (the grounds' engines allow it)."""
        values = self.track_ground.rail_receptance(positive_frequency, speed, self._distances,
                                                   tolerance=self.tolerance, threads=threads)
        return np.asarray(values).reshape(positive_frequency.size, self._distances.size)

    def _coupling_matrix(self, frequency, rail_matrix) -> np.ndarray:
        """Sigma_T + Sigma_R + diag(1/k_H) (paper Eq. 22), (n, M, M)."""
        train = self.train.receptance(frequency)
        with np.errstate(divide="ignore"):
            compliance = np.where(np.isinf(self._contact), 0.0, 1.0 / self._contact)
        return train + rail_matrix + np.diag(compliance)[None], train

    # ------------------------------------------------------------------ Eq. 22
    def wheel_rail_response(self, frequency: ArrayLike, speed: float,
                            roughness_amplitude: complex = 1e-4) -> WheelRailResponse:
        """Dynamic wheel-rail forces for the roughness harmonic ``A exp(i beta x)`` (paper Eq. 22).

        frequency: excitation frequencies Omega/2pi [Hz], non-zero, any sign (number or 1D);
        speed c [m/s] >= 0: for c > 0 the harmonic has beta = Omega/c and reaches axle l with
        the phase ``exp(i beta a_l)`` (Eq. 17-18); for c = 0 every wheel gets the same input A
        (in phase). roughness_amplitude: A [m] (complex allowed), 0.1 mm by default (the
        paper's Figs. 2-4 and 8-11). Returns a :class:`WheelRailResponse`.
        """
        f = _excitation_frequencies(frequency)
        c = finite_number("speed [m/s]", speed, minimum=0.0)
        try:
            amplitude = complex(roughness_amplitude)
        except (TypeError, ValueError):
            raise ValueError(f"roughness_amplitude [m] must be a number, got {roughness_amplitude!r}") from None
        if not np.isfinite(amplitude):
            raise ValueError(f"roughness_amplitude [m] must be finite, got {roughness_amplitude!r}")
        rail = self.rail_receptance_matrix(f, c)
        coupling, train = self._coupling_matrix(f, rail)
        if c > 0:
            z = amplitude * np.exp(1j * (TWO_PI * f / c)[:, None] * self._positions[None, :])
        else:
            z = np.full((f.size, self._positions.size), amplitude, dtype=complex)
        force = _solve(coupling, -z)
        wheel = -np.einsum("nij,nj->ni", train, force)
        rail_displacement = np.einsum("nij,nj->ni", rail, force)
        return WheelRailResponse(frequency=f, speed=c, roughness_amplitude=amplitude,
                                 axle_positions=self.axle_positions, roughness_input=z, force=force,
                                 wheel_displacement=wheel, rail_displacement=rail_displacement,
                                 contact_stiffness=self._contact.copy())

    # ------------------------------------------------------------------ for the spectra
    def reduced_forces(self, omega: ArrayLike, speed: float, table_frequency: ArrayLike,
                       table_values: ArrayLike, table_breaks: ArrayLike = ()) -> np.ndarray:
        """Q_l(Omega) = P_l(Omega) exp(-i beta a_l) for a unit harmonic (A = 1), (n, M).

        omega: excitation angular frequencies [rad/s], any sign, non-zero, |omega| inside the
        table; the rail receptances at the distinct distances are interpolated (4-point
        Lagrange in ln f, real and imaginary parts) from ``table_values`` (n_table,
        n_distances) on the positive, increasing ``table_frequency`` [Hz], each stencil within
        its piece of the table between the ``table_breaks`` [Hz] (excitation frequencies where
        w_R jumps: an undamped track-ground wave met by the moving-load line, docs/model.md,
        section 10; strictly inside the table, none on a row); the train receptance
        and the phases are exact at every omega. Substituting P = Q exp(i beta a) in Eq. 22
        gives Q = -e o C^-1 conj(e) with e_l = exp(-i beta a_l): the fast phase of the
        roughness along the train drops out of Q. C assembled and, up to
        ENGINE_SOLVE_ORDER axles, solved node by node in the engine
        (``cpp/include/railvib/vehicle/wheel_rail_coupling.hpp``: no per-matrix overhead, no
        (n, M, M) array); for longer trains the dense solves are batched by LAPACK (faster than
        elimination in the engine for the 40 x 40 of a 10-coach train).

        Cubic in ln f, not linear: the rail receptance between axles far apart turns its phase
        at up to ~1 rad/Hz (waves behind the load, 5-50 Hz at 60 m/s); at 40 points per decade
        the linear rule was 16 % off there (relative to the point receptance), the cubic 7 %;
        the band levels of a Mk 3 (25 and 60 m/s, 5-20 m) came within 0.054 dB (linear) and
        0.015 dB (cubic) of 320 points per decade. The band integrals average what is left.
        """
        arguments = self._coupling_arguments(omega, speed, table_frequency, table_values, table_breaks)
        if self._positions.size <= ENGINE_SOLVE_ORDER:
            return _core.reduced_forces(**arguments)
        coupling, e = _core.coupling_matrices(**arguments)
        return -e * _solve(coupling, np.conj(e))

    def observation_forces(self, omega: ArrayLike, wavenumber: ArrayLike, speed: float, table_frequency: ArrayLike,
                           table_values: ArrayLike, table_breaks: ArrayLike = (),
                           coarser_rows: Optional[ArrayLike] = None) -> Union[np.ndarray, tuple]:
        """The forces of a unit harmonic (A = 1) as the ground at a fixed point sees them, (n, M):
        Q~_k with sum_l P_l(Omega) exp(-i beta* a_l) = sum_k Q~_k exp(i omega a_k / c), for
        excitation frequencies Omega [rad/s] (any sign, non-zero) and the wavenumbers beta*
        [rad/m] at which they are observed, omega = Omega - c beta* (docs/model.md, section 10).

        With P = -C^-1 z, z_k = exp(i beta a_k), beta = Omega / c = beta* + omega / c:
        Q~ = -conj(e*) o C^-T e*, e*_l = exp(-i beta* a_l). Unlike the reduced forces Q (whose
        coupling terms keep exp(i Omega (a_k - a_l) / c), a phase that turns once per c /
        |a_k - a_l| Hz: 1.3 Hz at 25 m/s across a Mk 3), Q~ varies with the observation
        frequency only through C(Omega) and |U|^2: every fast phase along the train is in
        exp(i omega a_k / c), which the spectra apply exactly. Table and interpolation as
        :meth:`reduced_forces`.

        coarser_rows: indices of rows of the table (each piece between the breaks keeping
        rows): also the same forces read from those rows alone, returned as (Q~, Q~ coarser),
        the prediction's estimate of the table's error. C^-T is interpolated from its
        inverses on a grid of excitation frequencies (:mod:`railvib.vehicle.observation_forces`:
        within 1e-4 of the exact solves of the same C, and converging as h^4).
        """
        forces = self.observation_force_rule(speed, table_frequency, table_values, table_breaks,
                                             coarser_rows).at(omega, wavenumber)
        return forces[0] if coarser_rows is None else tuple(forces)

    def observation_force_rule(self, speed: float, table_frequency: ArrayLike, table_values: ArrayLike,
                               table_breaks: ArrayLike = (), coarser_rows: Optional[ArrayLike] = None
                               ) -> ObservationForces:
        """What :meth:`observation_forces` shares between nodes, for evaluating it at many:
        ``rule.at(omega, wavenumber)`` gives [Q~] or [Q~, Q~ coarser], from the inverses of C
        on a grid of excitation frequencies built here once
        (:mod:`railvib.vehicle.observation_forces`)."""
        frequency = np.ascontiguousarray(table_frequency, dtype=float)
        values = np.ascontiguousarray(table_values, dtype=complex)
        tables = [(frequency, values)]
        if coarser_rows is not None:
            rows = np.asarray(coarser_rows)
            tables.append((np.ascontiguousarray(frequency[rows]), np.ascontiguousarray(values[rows])))
        breaks = np.ascontiguousarray(table_breaks, dtype=float).reshape(-1)

        def arguments_at(omega, table_frequency, table):
            return self._coupling_arguments(omega, speed, table_frequency, table, breaks)
        return ObservationForces(arguments_at, self._positions, tables, breaks)

    def _coupling_arguments(self, omega, speed, table_frequency, table_values, table_breaks=()) -> dict:
        """What the engine assembles C from: the vehicles' receptance blocks, the contact
        compliances, the axle positions and the rail receptance table with its breaks."""
        omega = np.ascontiguousarray(omega, dtype=float)
        blocks = self._vehicle_blocks(omega)
        with np.errstate(divide="ignore"):
            compliance = np.where(np.isinf(self._contact), 0.0, 1.0 / self._contact)
        return dict(omega=omega, speed=float(speed), positions=self._positions,
                    distance_index=self._distance_index, contact_compliance=compliance, blocks=blocks,
                    table_frequency=np.ascontiguousarray(table_frequency, dtype=float),
                    table=np.ascontiguousarray(table_values, dtype=complex),
                    table_breaks=np.ascontiguousarray(table_breaks, dtype=float).reshape(-1))

    def _vehicle_blocks(self, omega: np.ndarray) -> list:
        """[(first axle, Sigma_W)] of the vehicles at the excitation frequencies omega [rad/s],
        (n, k, k) each."""
        blocks, start = [], 0
        for vehicle, block in self.train._vehicle_receptances(omega / TWO_PI):
            blocks.append((start, np.ascontiguousarray(block, dtype=complex)))
            start += vehicle.number_of_wheelsets
        return blocks

    def predict(self, speed: float, distances: ArrayLike, roughness: RoughnessSpectrum, **options) -> Prediction:
        """Ground vibration at fixed points beside the track (paper Eq. 24-35):
        see :func:`railvib.prediction.spectra.predict`."""
        from ..prediction.spectra import predict
        return predict(self, speed, distances, roughness, **options)

    def passby(self, speed: float, distances: ArrayLike, roughness: "RoughnessSpectrum", *, realisations: int = 1,
               seed: Optional[int] = None, sample_rate: Optional[float] = None, duration: Optional[float] = None,
               **options) -> "Passby":
        """Time histories of the ground vibration at fixed points for one passby, from the same
        forces and ground as :meth:`predict`: see :func:`railvib.prediction.passby.passby`."""
        from ..prediction.passby import passby
        return passby(self, speed, distances, roughness, realisations=realisations, seed=seed,
                      sample_rate=sample_rate, duration=duration, **options)
