"""A track on a ground and its response to a moving harmonic load (paper Section 2.2).

A unit vertical load ``exp(i 2 pi f t)`` moves along the rail at speed c in +x. In the frame
moving with it (``xi = x - c t``, positive ahead of the load) the response is harmonic at the
load frequency (paper Eq. 11); the receptances are the wavenumber integrals

    w_R(xi)    = (1/2pi) int exp(i beta xi) / K_R(beta, Omega - beta c) d beta,
    w_G(xi, y) = (1/2pi) int exp(i beta xi) T_G H(beta, y, Omega - beta c) d beta,

evaluated in the C++ engine (``cpp/include/railvib/moving_load/moving_load_fft.hpp``) on a
wavenumber grid chosen automatically and returned with an error estimate. A pole of the
integrand close to the real axis (a wave along the track with little net damping) has its
aliases removed in closed form, so the grid need not resolve its width (docs/model.md,
section 7, "Near-real poles").
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Optional, TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from ..checks import finite_array, finite_number
from ..conventions import angular_frequency
from ..ground.layered_ground import LayeredGround
from .track_models import BallastedTrack, SlabTrack, TrackStack
from ..ground.under_track import MAXIMUM_SPEED, TABLE_SPEED, ground_under_track, strip_load_response
from ..ground.winkler_foundation import WinklerFoundation

if TYPE_CHECKING:  # annotations only (critical_speed imports this module's neighbours)
    from .critical_speed import TrackDispersionCurves

DEFAULT_TOLERANCE = 1e-6
MAX_GRID_SIZE = 1 << 22


class ConvergenceWarning(RuntimeWarning):
    """The wavenumber grid reached its largest size before meeting the tolerance."""


@dataclass(frozen=True)
class WavenumberGrid:
    """A user wavenumber grid: cell width ``step`` [rad/m] and ``size`` cells (a power of two
    >= 16), midpoints ``beta_j = o + (j - size/2 + 1/2) step`` over about ``[-range, range]``."""

    step: float
    size: int

    def __post_init__(self):
        object.__setattr__(self, "step", finite_number("grid step [rad/m]", self.step, minimum=0.0,
                                                       minimum_inclusive=False))
        size = int(self.size)
        if size != self.size or size < 16 or size & (size - 1):
            raise ValueError(f"grid size must be a power of two >= 16, got {self.size!r}")
        object.__setattr__(self, "size", size)

    @property
    def range(self) -> float:
        """Half-width of the wavenumber range, ``size * step / 2`` [rad/m]."""
        return 0.5 * self.size * self.step


@dataclass(frozen=True)
class MovingLoadResult:
    """Receptances and how they were obtained.

    values: complex receptance [m/N]; error_estimate: an absolute error bound [m/N], same shape
    and the same at every point of one frequency (the largest ``|w_h - w_2h|`` over the points
    and the load's own, plus the error of the modelled tail beyond the range). Per load
    frequency: the grid of the result (``wavenumber_step`` [rad/m], ``wavenumber_range``
    [rad/m], ``grid_size``) and whether the tolerance was met (``converged``). For points far
    apart (a train's contact distances) the rule may be two-level (docs/model.md, section 7):
    the step and size are then its inner part's, the range its outer part's.
    """

    values: np.ndarray
    error_estimate: np.ndarray
    wavenumber_step: np.ndarray
    wavenumber_range: np.ndarray
    grid_size: np.ndarray
    converged: np.ndarray


@dataclass(frozen=True)
class ResponseLine:
    """A receptance along a whole line on the FFT's own grid (no interpolation).

    x: moving coordinate [m], spacing 2 pi / (grid_size wavenumber_step); values [m/N];
    error_estimate [m/N] (one absolute bound, as in :class:`MovingLoadResult`); the grid and
    convergence as scalars.
    """

    x: np.ndarray
    values: np.ndarray
    error_estimate: np.ndarray
    wavenumber_step: float
    wavenumber_range: float
    grid_size: int
    converged: bool


Ground = Union[WinklerFoundation, LayeredGround]


def _ground_under_track(ground, contact_width: float, tabulated: bool, speed: float = 0.0):
    """The engine's GroundUnderTrack for a ground and the track's contact width 2b [m]; a
    table serves moving loads up to ``speed`` [m/s]."""
    if isinstance(ground, (WinklerFoundation, LayeredGround)):
        return ground_under_track(ground, half_width=0.5 * contact_width, tabulated=tabulated, speed=speed)
    raise ValueError(f"ground must be a railvib.WinklerFoundation or railvib.LayeredGround, "
                     f"got {type(ground).__name__}")


class TrackGround:
    """A track on a ground: ``TrackGround(track, ground)``.

    track: :class:`~railvib.BallastedTrack`, :class:`~railvib.SlabTrack`,
    :class:`~railvib.TrackStack` or any track whose ``as_stack()`` gives a TrackStack.
    ground: :class:`~railvib.WinklerFoundation` or :class:`~railvib.LayeredGround` (through
    the integrals across the contact width, :mod:`railvib.ground.under_track`). ground_table:
    for a LayeredGround, tabulate k_G(beta, omega) for moving loads (built on first use, a few seconds; then a moving-load line costs
    milliseconds instead of seconds; K_R within ~1e-3 of the exact ground for the paper's,
    see :func:`railvib.ground_under_track`); False evaluates every wavenumber exactly.
    """

    def __init__(self, track: Union[TrackStack, BallastedTrack, SlabTrack], ground: Ground, *,
                 ground_table: bool = True):
        stack = track.as_stack() if callable(getattr(track, "as_stack", None)) else None
        if not isinstance(stack, TrackStack):
            raise ValueError(f"track must be a railvib.BallastedTrack, SlabTrack or TrackStack (or have an "
                             f"as_stack() giving a TrackStack), got {type(track).__name__}")
        self.track = track
        self.ground = ground
        nodes, springs = stack._engine_layout()
        self._engine = _core.TrackGround(nodes=nodes, springs=springs,
                                         ground=_ground_under_track(ground, stack.contact_width, ground_table))
        # Moving loads faster than the k_G table's speed run on a table of a wider frequency
        # range (railvib.ground.under_track.table_range), made on first use.
        self._fast_engine = None
        self._fast_layout = (nodes, springs, stack.contact_width, ground_table)

    def _moving(self, speed: float):
        """The engine for moving loads at ``speed`` [m/s]: the k_G table must reach the
        frequencies Omega - beta c of its lines (docs/model.md, section 13)."""
        if not isinstance(self.ground, LayeredGround) or not self._fast_layout[3]:
            return self._engine  # no k_G table: any speed
        # the range the k_G tables serve (railvib.ground.under_track.MAXIMUM_SPEED says why)
        finite_number("speed [m/s]", speed, minimum=0.0, maximum=MAXIMUM_SPEED)
        if speed <= TABLE_SPEED:
            return self._engine
        if self._fast_engine is None:
            nodes, springs, width, _ = self._fast_layout
            self._fast_engine = _core.TrackGround(nodes=nodes, springs=springs,
                                                  ground=_ground_under_track(self.ground, width, True, speed))
        return self._fast_engine

    # ------------------------------------------------------------------ (beta, omega) domain
    def rail_stiffness(self, wavenumber: ArrayLike, frequency: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """``(K_R, T_G)`` at wavenumber beta [rad/m] and frequency f [Hz] (any signs; broadcast).

        K_R: rail force per rail displacement [N/m^2]; T_G: force per length on the ground per
        unit rail force [-]. Stationary harmonic (no load motion): omega = 2 pi f.
        """
        beta, freq = np.broadcast_arrays(finite_array("wavenumber [rad/m]", wavenumber),
                                         finite_array("frequency [Hz]", frequency))
        kr, tg = self._engine.condense(beta=np.ascontiguousarray(beta).ravel(),
                                       omega=np.ascontiguousarray(angular_frequency(freq)).ravel())
        return kr.reshape(beta.shape), tg.reshape(beta.shape)

    def ground_transfer(self, wavenumber: ArrayLike, offsets: ArrayLike, frequency: ArrayLike, *,
                        tolerance: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
        """``(T_G, H)`` at one frequency: U = T_G H is the ground-surface displacement at
        offset y per unit rail force [m^2/N] (a stationary harmonic, omega = 2 pi f).

        wavenumber: beta [rad/m], 1D; offsets: y [m] (1D); frequency f [Hz] (one value).
        Returns T_G (n_beta,) and H (n_beta, n_offsets). On a LayeredGround one strip-load
        evaluation gives H on the centreline and at every offset from the same panels (one
        table of G): k_G = 1 / H(beta, 0) condenses the track, so the ground is integrated
        once, not twice. ``tolerance``: relative accuracy of every H (strip_load_response).
        """
        beta = np.atleast_1d(finite_array("wavenumber [rad/m]", wavenumber))
        y = np.atleast_1d(finite_array("offsets [m]", offsets))
        if beta.ndim != 1 or y.ndim != 1:
            raise ValueError("wavenumber and offsets must be numbers or 1D arrays")
        f = finite_number("frequency [Hz]", frequency)
        if not isinstance(self.ground, LayeredGround):
            H = strip_load_response(self.ground, beta, y, f)
            return self.rail_stiffness(beta, f)[1], H
        half_width = 0.5 * self.track.as_stack().contact_width
        H = strip_load_response(self.ground, beta, np.concatenate([[0.0], y]), f, half_width=half_width,
                                tolerance=tolerance)
        with np.errstate(divide="ignore"):
            k_G = np.where(np.isinf(H[:, 0].real), 0.0, 1.0 / H[:, 0])
        omega = np.full(beta.shape, float(angular_frequency(f)))
        _, transfer = self._engine.condense_on(beta=np.ascontiguousarray(beta, dtype=float), omega=omega,
                                              ground_stiffness=np.ascontiguousarray(k_G, dtype=complex))
        return transfer, H[:, 1:]

    # ------------------------------------------------------------------ free waves
    def dispersion_curves(self, frequency: ArrayLike, n_branches: int = 3, **options) -> "TrackDispersionCurves":
        """Free waves of the undamped track on the undamped ground, branch by branch: a
        :class:`railvib.track.critical_speed.TrackDispersionCurves` with frequency [Hz],
        wavenumber [rad/m] (n_frequency, n_branches; NaN where absent) and phase_velocity [m/s].
        Options as :func:`railvib.track.critical_speed.track_dispersion_curves` (docs/model.md,
        section 12)."""
        from .critical_speed import track_dispersion_curves
        return track_dispersion_curves(self, frequency, n_branches, **options)

    # ------------------------------------------------------------------ moving loads
    @staticmethod
    def _load(frequency, speed):
        freq = finite_array("frequency [Hz]", frequency, minimum=0.0)
        if freq.ndim > 1:
            raise ValueError("frequency must be a number or a 1D array [Hz]")
        speed = finite_number("speed [m/s]", speed, minimum=0.0)
        return freq, speed

    @staticmethod
    def _threads(threads) -> int:
        if isinstance(threads, bool) or int(threads) != threads or threads < 1:
            raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
        return int(threads)

    @staticmethod
    def _grid(tolerance, grid):
        tolerance = finite_number("tolerance", tolerance, minimum=0.0, minimum_inclusive=False)
        if grid is None:
            return dict(tolerance=tolerance, max_size=MAX_GRID_SIZE)
        if not isinstance(grid, WavenumberGrid):
            grid = WavenumberGrid(*grid)
        return dict(tolerance=tolerance, step=grid.step, size=grid.size, max_size=MAX_GRID_SIZE)

    @staticmethod
    def _warn(converged, what, user_grid):
        if not np.all(converged):
            reason = ("the grid given does not meet the tolerance" if user_grid else
                      f"the wavenumber grid reached {MAX_GRID_SIZE} points before meeting the tolerance")
            warnings.warn(f"{what}: {reason}; see error_estimate", ConvergenceWarning, stacklevel=3)

    def _result(self, freq, shape, values, errors, report, full_output, what, user_grid):
        self._warn(report["converged"], what, user_grid)
        out_shape = freq.shape + shape
        result = MovingLoadResult(values=values.reshape(out_shape), error_estimate=errors.reshape(out_shape),
                                  wavenumber_step=report["step"].reshape(freq.shape),
                                  wavenumber_range=report["range"].reshape(freq.shape),
                                  grid_size=report["size"].reshape(freq.shape),
                                  converged=np.asarray(report["converged"], dtype=bool).reshape(freq.shape))
        return result if full_output else result.values

    def rail_receptance(self, frequency: ArrayLike, speed: float, x: ArrayLike, *,
                        tolerance: float = DEFAULT_TOLERANCE, grid: Optional[WavenumberGrid] = None,
                        full_output: bool = False, threads: int = 1) -> np.ndarray:
        """w_R(xi = x): rail displacement per unit moving load [m/N].

        frequency: load frequency f [Hz] >= 0 (0: a moving constant load), a number or a 1D
        array; speed: c [m/s] >= 0; x: moving coordinate [m] (> 0 ahead of the load), any
        shape. Returns a complex array of shape ``frequency.shape + x.shape``, or with
        ``full_output=True`` a :class:`MovingLoadResult` with the error estimate (of the
        wavenumber rule; on a LayeredGround with ``ground_table=True`` it does not include the
        interpolation of the k_G table, which keeps K_R within ~1e-3 for the paper's ground and
        is measured by ``ground_under_track(..., tabulated=True).interpolation_error``). tolerance:
        target error relative to the largest |w| (including the one under the load); grid: a
        :class:`WavenumberGrid` to use instead of the automatic one; threads: load frequencies
        computed in parallel (every ground's engine allows concurrent calls: the Winkler bed,
        the exact layered ground and its table).
        """
        freq, speed = self._load(frequency, speed)
        xi = finite_array("x [m]", x)
        kw = self._grid(tolerance, grid)
        values, errors, report = self._moving(speed).rail_receptance(
            Omega=np.atleast_1d(angular_frequency(freq)), speed=speed, xi=xi.ravel(), threads=self._threads(threads),
            **kw)
        return self._result(freq, xi.shape, values, errors, report, full_output, "rail_receptance",
                            grid is not None)

    def ground_receptance(self, frequency: ArrayLike, speed: float, x: ArrayLike, y: ArrayLike, *,
                          tolerance: float = DEFAULT_TOLERANCE, grid: Optional[WavenumberGrid] = None,
                          full_output: bool = False, threads: int = 1) -> np.ndarray:
        """w_G(xi = x, y): ground-surface displacement per unit moving rail load [m/N].

        As :meth:`rail_receptance`, with y the lateral offset from the track centreline [m];
        x and y broadcast together. A Winkler foundation answers at y = 0 only.
        """
        freq, speed = self._load(frequency, speed)
        xi, yy = np.broadcast_arrays(finite_array("x [m]", x), finite_array("y [m]", y))
        kw = self._grid(tolerance, grid)
        n_freq = max(freq.size, 1)
        values = np.empty((n_freq, xi.size), dtype=complex)
        errors = np.empty((n_freq, xi.size))
        flat_x, flat_y = xi.ravel(), yy.ravel()
        merged = None
        for offset in (np.unique(flat_y) if flat_y.size else np.zeros(1)):
            where = np.flatnonzero(flat_y == offset)
            v, e, report = self._moving(speed).ground_receptance(
                Omega=np.atleast_1d(angular_frequency(freq)), speed=speed,
                xi=np.ascontiguousarray(flat_x[where]), y=float(offset), threads=self._threads(threads), **kw)
            values[:, where], errors[:, where] = v, e
            merged = report if merged is None else _merge_reports(merged, report)
        return self._result(freq, xi.shape, values, errors, merged, full_output, "ground_receptance",
                            grid is not None)

    def rail_receptance_matrix(self, frequency: ArrayLike, speed: float, positions: ArrayLike, *,
                               tolerance: float = DEFAULT_TOLERANCE, grid: Optional[WavenumberGrid] = None,
                               threads: int = 1) -> np.ndarray:
        """The rail receptance matrix at the wheel-rail contacts (paper Eq. 12-15) [m/N].

        positions: a_j [m] of the contacts at t = 0 (the leading one has the largest a).
        sigma_jk = w_R(a_j - a_k), the rail displacement at contact j per unit load at contact
        k; non-symmetric when speed > 0. Shape ``frequency.shape + (M, M)``.
        """
        a = finite_array("positions [m]", positions)
        if a.ndim != 1 or a.size == 0:
            raise ValueError("positions must be a non-empty 1D array [m]")
        distances, index = np.unique(a[:, None] - a[None, :], return_inverse=True)
        values = self.rail_receptance(frequency, speed, distances, tolerance=tolerance, grid=grid, threads=threads)
        return values[..., index.reshape(a.size, a.size)]

    def _line(self, call, frequency, speed, half_length, spacing, tolerance, grid, what):
        freq = finite_number("frequency [Hz]", frequency, minimum=0.0)
        speed = finite_number("speed [m/s]", speed, minimum=0.0)
        half_length = finite_number("half_length [m]", half_length, minimum=0.0, minimum_inclusive=False)
        spacing = half_length / 100.0 if spacing is None else spacing
        spacing = finite_number("spacing [m]", spacing, minimum=0.0, minimum_inclusive=False)
        kw = self._grid(tolerance, grid)
        x, values, errors, report = call(float(angular_frequency(freq)), speed, half_length, spacing, kw)
        self._warn(report["converged"], what, grid is not None)
        return ResponseLine(x=x, values=values, error_estimate=errors, wavenumber_step=float(report["step"][0]),
                            wavenumber_range=float(report["range"][0]), grid_size=int(report["size"][0]),
                            converged=bool(report["converged"][0]))

    def rail_receptance_line(self, frequency: ArrayLike, speed: float, half_length: float,
                             spacing: Optional[float] = None, *, tolerance: float = DEFAULT_TOLERANCE,
                             grid: Optional[WavenumberGrid] = None) -> ResponseLine:
        """w_R along the rail for |x| <= half_length [m], at a spacing <= ``spacing`` [m]
        (default half_length/100), by one FFT: a :class:`ResponseLine`. frequency [Hz] >= 0
        (one value), speed [m/s] >= 0."""
        return self._line(lambda w, c, h, s, kw: self._moving(c).rail_line(Omega=w, speed=c, half_length=h,
                                                                         max_spacing=s, **kw),
                          frequency, speed, half_length, spacing, tolerance, grid, "rail_receptance_line")

    def ground_receptance_line(self, frequency: ArrayLike, speed: float, half_length: float, y: ArrayLike = 0.0,
                               spacing: Optional[float] = None, *, tolerance: float = DEFAULT_TOLERANCE,
                               grid: Optional[WavenumberGrid] = None) -> ResponseLine:
        """w_G along a line at lateral offset y [m] for |x| <= half_length [m]: a
        :class:`ResponseLine` (see :meth:`rail_receptance_line`)."""
        y = finite_number("y [m]", y)
        return self._line(lambda w, c, h, s, kw: self._moving(c).ground_line(Omega=w, speed=c, y=y, half_length=h,
                                                                           max_spacing=s, **kw),
                          frequency, speed, half_length, spacing, tolerance, grid, "ground_receptance_line")

    def maximum_rail_receptance(self, frequency: ArrayLike, speed: float, half_length: float,
                                spacing: Optional[float] = None, *,
                                tolerance: float = DEFAULT_TOLERANCE) -> np.ndarray:
        """max over |x| <= half_length [m] of |w_R(x)| [m/N] for each load frequency [Hz]: the
        largest rail displacement per unit moving load (times the wheel-rail force, paper
        Fig. 10). One FFT line per frequency; shape of ``frequency``."""
        freq, _ = self._load(frequency, speed)
        peaks = [np.abs(self.rail_receptance_line(f, speed, half_length, spacing, tolerance=tolerance).values).max()
                 for f in np.atleast_1d(freq)]
        return np.asarray(peaks).reshape(freq.shape)

    def maximum_ground_receptance(self, frequency: ArrayLike, speed: float, half_length: float, y: ArrayLike = 0.0,
                                  spacing: Optional[float] = None, *,
                                  tolerance: float = DEFAULT_TOLERANCE) -> np.ndarray:
        """max over |x| <= half_length [m] of |w_G(x, y)| [m/N] for each load frequency [Hz]
        (paper Fig. 11 on the centreline, y = 0). Shape of ``frequency``."""
        freq, _ = self._load(frequency, speed)
        peaks = [np.abs(self.ground_receptance_line(f, speed, half_length, y, spacing,
                                                    tolerance=tolerance).values).max()
                 for f in np.atleast_1d(freq)]
        return np.asarray(peaks).reshape(freq.shape)


def _merge_reports(a: dict, b: dict) -> dict:
    """Per-frequency report over several y: the finest grid and the worst convergence."""
    return dict(step=np.minimum(a["step"], b["step"]), range=np.maximum(a["range"], b["range"]),
                size=np.maximum(a["size"], b["size"]), scale=np.maximum(a["scale"], b["scale"]),
                step_error=np.maximum(a["step_error"], b["step_error"]),
                range_error=np.maximum(a["range_error"], b["range_error"]),
                converged=list(np.logical_and(a["converged"], b["converged"])))
