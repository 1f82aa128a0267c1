"""The integrals across the track width: H(beta, y, omega) and k_G(beta, omega).

The track bears on the ground over ``|y| <= b`` (``b = half_width``; the paper's "contact
width" is ``2b``) with a traction uniform across the width (Sheng, Jones & Petyt 1999;
docs/model.md, section 5). Per unit line force along the track,

    H(beta, y, omega) = (1/2 pi) int G(kappa, omega) sinc(gamma b) exp(i gamma y) d gamma
                      = (1/pi) int_0^inf G(sqrt(beta^2 + gamma^2), omega) sinc(gamma b) cos(gamma y) d gamma

with ``sinc(u) = sin(u)/u``, is the ground-surface displacement at offset ``y`` in the
``beta`` (along-track wavenumber) domain, in **m^2/N** (G [m^3/N] times d gamma [1/m]: a
transformed displacement [m m] per transformed line force [N/m m]), and
``k_G(beta, omega) = 1 / H(beta, 0, omega)`` is the ground's dynamic stiffness per unit
length of track in **N/m^2**. Both are even in ``beta`` and ``y``; a negative frequency
gives the complex conjugate.

How it is computed (``cpp/include/railvib/ground/strip_load_integrals.hpp``): one table of G
in kappa per frequency (piecewise Chebyshev, dense where the Rayleigh-type peaks and the
branch points lie, its error measured against G itself), reused by every ``beta``; the
gamma integral on panels aligned with the table, each integrated by a Filon-type rule
(Legendre expansion of the smooth amplitude, the oscillation ``cos(gamma y)`` or the sines of
``sinc(gamma b) cos(gamma y)`` integrated exactly), so offsets of 100 m and more cost no more
than y = 0; adaptive refinement until the error bound is below ``tolerance * |H|`` for every
requested offset (floored at ``1e-4 * tolerance`` of the integrand's magnitude, where |H| has
decayed 80 dB below it, and at the table's own error). The bound is returned on request.

Special point: for a ground on a half-space at ``f = 0`` and ``beta = 0``, H is infinite (a
static line load on a half-space has no finite settlement): ``inf`` (H) and ``0`` (k_G) are
returned there, with a :class:`railvib.SingularPointWarning`.

Every ground material needs a loss factor > 0 at ``f != 0``: undamped, the surface-wave poles
lie on the real wavenumber axis and the integral exists only as a limit.
"""

from __future__ import annotations

import functools
import threading
from collections import OrderedDict

import warnings
from typing import Optional, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from ..checks import finite_array, finite_number
from ..conventions import angular_frequency
from .layered_ground import LayeredGround, SingularPointWarning
from .winkler_foundation import WinklerFoundation

DEFAULT_TOLERANCE = 1e-6
"""Default relative accuracy of H: far below what a vibration prediction needs (0.1 dB ~ 1e-2)."""

#: Strip-load integrals kept (each holds a kappa-table of G at its frequency, ~0.4 ms to
#: build): the last ones asked for, per ground, half-width, frequency and tolerance. A
#: prediction's ~140 observation frequencies follow its bands, receivers and ground, not its
#: speed, track or train, so the predictions of a study on one ground share them (0.05 s of
#: a 0.5 s prediction). 256 cover a prediction 1-250 Hz and its searches.
STRIP_INTEGRALS_KEPT = 256
_STRIP_INTEGRALS: "OrderedDict[tuple, object]" = OrderedDict()
_STRIP_INTEGRALS_LOCK = threading.Lock()


def _strip_integrals(ground: LayeredGround, omega: float, half_width: float, tolerance: float):
    """The engine's StripLoadIntegrals of the ground at omega (kept: STRIP_INTEGRALS_KEPT);
    evaluate() is const and thread-safe, so one object serves every caller."""
    key = (ground, omega, half_width, tolerance)
    with _STRIP_INTEGRALS_LOCK:
        integrals = _STRIP_INTEGRALS.get(key)
        if integrals is not None:
            _STRIP_INTEGRALS.move_to_end(key)
            return integrals
    integrals = _core.StripLoadIntegrals(ground=ground._engine, omega=omega, half_width=half_width,
                                         tolerance=tolerance)
    with _STRIP_INTEGRALS_LOCK:
        _STRIP_INTEGRALS[key] = integrals
        while len(_STRIP_INTEGRALS) > STRIP_INTEGRALS_KEPT:
            _STRIP_INTEGRALS.popitem(last=False)
    return integrals


Ground = Union[LayeredGround, WinklerFoundation]


def _check_ground(ground) -> None:
    if not isinstance(ground, (LayeredGround, WinklerFoundation)):
        raise ValueError(f"ground must be a railvib.LayeredGround or a railvib.WinklerFoundation, "
                         f"got {type(ground).__name__}")


def _check_half_width(half_width) -> float:
    if half_width is None:
        raise ValueError("half_width [m] is required for a LayeredGround (the track's contact width is 2 b)")
    return finite_number("half_width [m]", half_width, minimum=0.0, minimum_inclusive=False)


def _check_tolerance(tolerance) -> float:
    return finite_number("tolerance", tolerance, minimum=0.0, maximum=0.1, minimum_inclusive=False)


def _winkler_stiffness(ground: WinklerFoundation, omega):
    return ground.stiffness + 1j * np.asarray(omega, dtype=float) * ground.damping


def _warn_singular(ground, wavenumber, frequency) -> None:
    if isinstance(ground, LayeredGround) and ground.halfspace is not None:
        if np.any((np.asarray(wavenumber) == 0) & (np.asarray(frequency) == 0)):
            warnings.warn("H(beta=0, f=0) over a half-space is infinite (no static settlement under a line load):"
                          " H = inf, k_G = 0 returned there", SingularPointWarning, stacklevel=3)


def strip_load_response(ground: Ground, wavenumber: ArrayLike, offsets: ArrayLike, frequency: ArrayLike,
                        half_width: Optional[float] = None, tolerance: float = DEFAULT_TOLERANCE,
                        return_error: bool = False ) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]:
    """H(beta, y, omega): surface displacement per unit line force along the track [m^2/N].

    ground: a :class:`railvib.LayeredGround` or a :class:`railvib.WinklerFoundation`.
    wavenumber: beta along the track [rad/m], any shape, finite (H is even in beta).
    offsets: y, distances from the track centre line [m], scalar or 1D, finite (even in y).
    frequency: one frequency [Hz], finite, any sign (f < 0 gives the complex conjugate).
    half_width: b [m] > 0, half the contact width of the track on the ground (required for a
    LayeredGround; unused by a WinklerFoundation).
    tolerance: relative accuracy sought for every value, in (0, 0.1].
    return_error: also return a bound on the absolute error [m^2/N], same shape as H.

    Returns H of shape ``wavenumber.shape + offsets.shape``, complex. A WinklerFoundation has
    H = 1 / k_G at y = 0 and no displacement away from the track (ValueError for y != 0).
    """
    _check_ground(ground)
    beta = finite_array("wavenumber [rad/m]", wavenumber)
    y = finite_array("offsets [m]", offsets)
    if y.ndim > 1:
        raise ValueError(f"offsets [m] must be a scalar or 1D, got shape {y.shape}")
    f = finite_number("frequency [Hz]", frequency)
    tol = _check_tolerance(tolerance)
    omega = float(angular_frequency(f))
    if isinstance(ground, WinklerFoundation):
        if np.any(y != 0):
            raise ValueError(f"offsets [m] must be 0 for a WinklerFoundation (it has no displacement away from the"
                             f" track), got {y[y != 0].flat[0]!r}")
        H = np.full(beta.shape + y.shape, 1.0 / _winkler_stiffness(ground, omega), dtype=complex)
        return (H, np.zeros(H.shape)) if return_error else H
    b = _check_half_width(half_width)
    _warn_singular(ground, beta, f)
    integrals = _strip_integrals(ground, omega, b, tol)
    H, error, _, converged = integrals.evaluate(beta=np.ascontiguousarray(beta.ravel()),
                                                offsets=np.ascontiguousarray(np.atleast_1d(y)))
    if not np.all(converged):
        warnings.warn(f"strip_load_response: the refinement stopped at its panel limit for"
                      f" {int(np.sum(~converged))} wavenumber(s); see the returned error bound",
                      RuntimeWarning, stacklevel=2)
    H = H.reshape(beta.shape + y.shape)
    if not return_error:
        return H
    return H, np.broadcast_to(error.reshape(beta.shape + (1,) * y.ndim), H.shape).copy()


def track_ground_stiffness(ground: Ground, wavenumber: ArrayLike, frequency: ArrayLike,
                           half_width: Optional[float] = None,
                           tolerance: float = DEFAULT_TOLERANCE) -> np.ndarray:
    """k_G(beta, omega) = 1 / H(beta, 0, omega): ground stiffness per unit length of track [N/m^2].

    wavenumber [rad/m] and frequency [Hz] broadcast together (any shapes, finite, any signs);
    pairs sharing a frequency share one table of G, so batch them. half_width and tolerance
    as in :func:`strip_load_response`. For a WinklerFoundation k_G = stiffness + i omega damping.
    At beta = 0, f = 0 over a half-space k_G = 0 (with a SingularPointWarning).
    """
    _check_ground(ground)
    beta = finite_array("wavenumber [rad/m]", wavenumber)
    freq = finite_array("frequency [Hz]", frequency)
    tol = _check_tolerance(tolerance)
    beta, freq = np.broadcast_arrays(beta, freq)
    omega = angular_frequency(freq)
    if isinstance(ground, WinklerFoundation):
        return np.asarray(_winkler_stiffness(ground, omega), dtype=complex)
    b = _check_half_width(half_width)
    _warn_singular(ground, beta, freq)
    engine = _core.LayeredGroundUnderTrack(ground=ground._engine, half_width=b, tolerance=tol)
    out = engine.stiffness(beta=np.ascontiguousarray(beta, dtype=float).ravel(),
                           omega=np.ascontiguousarray(omega, dtype=float).ravel())
    return out.reshape(beta.shape)


def ground_under_track(ground: Ground, half_width: Optional[float] = None,
                       tolerance: float = DEFAULT_TOLERANCE, *, tabulated: bool = False,
                       speed: float = 0.0) -> object:
    """The compiled ``GroundUnderTrack`` of a ground, for the track engine (``railvib._core``).

    A WinklerFoundation gives ``_core.WinklerFoundation(stiffness, damping)``; a LayeredGround
    gives ``_core.LayeredGroundUnderTrack(ground, half_width, tolerance)``, or with
    ``tabulated=True`` a ``_core.TabulatedGroundUnderTrack`` around it: H = 1/k_G tabulated
    on slowness (beta/omega) and omega nodes of ratios 1 + eta_min/6 and 1 + eta_min/8
    (eta_min the smallest loss factor of the ground) for moving loads, where every wavenumber has its own
    frequency (``cpp/include/railvib/ground/tabulated_ground_under_track.hpp``), one table
    shared by every caller with the same ground and half-width; ``speed`` [m/s]: the fastest
    moving load it serves, which sets its frequency range (:func:`table_range`). All offer
    ``stiffness(beta, omega)`` [N/m^2] and ``displacement(beta, omega, y)`` [m^2/N] at pairs
    (beta [rad/m], omega [rad/s]).
    """
    _check_ground(ground)
    if isinstance(ground, WinklerFoundation):
        return _core.WinklerFoundation(stiffness=ground.stiffness, damping=ground.damping)
    tolerance, b = _check_tolerance(tolerance), _check_half_width(half_width)
    if not tabulated:
        return _core.LayeredGroundUnderTrack(ground=ground._engine, half_width=b, tolerance=tolerance)
    materials = list(ground.layers) + ([ground.halfspace] if ground.halfspace is not None else [])
    loss = min(m.loss_factor for m in materials)
    # Nodes in slowness s = beta/omega and in omega (tabulated_ground_under_track.hpp): the
    # features of H = 1/k_G sit at fixed slownesses (the modes, the branch points, the Rayleigh
    # ridge s = 1/c_R), and move slowly with omega where the modes disperse: a mode's ridge is a
    # branch-type peak about eta/2 wide in ln s (and down to about eta/2 in ln omega): six
    # nodes per eta in s over the band of the ground's waves (COARSE_RATIO outside it), four
    # per eta/2 in omega. For the Table 2 ground (eta = 0.1), at every point midway between
    # nodes of 60 rows over 0.3-400 Hz: H within 1.4e-3 of the local |H| off the ridge and
    # 5.6e-3 on it (eta/4 in s: 2.2e-2 on the ridge); K_R within 2.8e-4 (heavier track) and
    # 2.3e-4 (slab) of the exact ground's (tests/test_tabulated_ground.py). The (beta, omega)
    # grid before it (the same ratios) gave 7.3e-3 and 7.8e-4 with 1.8x the nodes built for a
    # Mk 3 prediction. The ratios are clamped so that a very light damping cannot make the
    # table explode; the error is then larger, and interpolation_error says so.
    slowness_ratio = 1.0 + min(max(loss / 6.0, 0.005), 0.05)
    omega_ratio = 1.0 + min(max(loss / 8.0, 0.002), 0.02)
    # The table's nodes need not be more accurate than its interpolation (>= 3e-4 between
    # nodes): 1e-5 keeps them well below it and makes the nodes cheaper.
    table_speed = finite_number("speed [m/s]", speed, minimum=0.0)
    return _shared_table(ground, b, max(tolerance, 1e-5), slowness_ratio, omega_ratio,
                         tuple(sorted(table_range(table_speed).items())))


@functools.lru_cache(maxsize=8)
def _shared_table(ground, half_width, tolerance, slowness_ratio, omega_ratio, extent=None):
    """One table per (ground, half-width, grid): k_G depends on nothing else (not on the track,
    the speed or the load frequency), so every TrackGround on the same ground and contact width
    shares the nodes already built. The table is thread-safe; a LayeredGround is frozen and
    hashable by value. Nodes saved by an earlier run are loaded from the disk cache
    (:mod:`railvib.ground.table_cache`)."""
    from . import table_cache as ground_table_cache
    extent = dict(TABLE_RANGE if extent is None else extent)
    exact = _core.LayeredGroundUnderTrack(ground=ground._engine, half_width=half_width, tolerance=tolerance)
    slowness = _slowness_nodes(ground, slowness_ratio, extent)
    table = _core.TabulatedGroundUnderTrack(exact=exact, slowness=slowness, omega_ratio=omega_ratio,
                                            omega_min=extent["omega_min"], omega_max=extent["omega_max"])
    ground_table_cache.attach(table, _table_key(ground, half_width, tolerance, slowness_ratio, omega_ratio, extent))
    return table


def _table_key(ground, half_width, tolerance, slowness_ratio, omega_ratio, extent=None) -> str:
    """The disk-cache key of a table (railvib.ground_table_cache.key of all it depends on)."""
    from . import table_cache as ground_table_cache
    return ground_table_cache.key(ground, half_width, tolerance, slowness_ratio, omega_ratio,
                                  dict(TABLE_RANGE if extent is None else extent, coarse_ratio=COARSE_RATIO))


#: Ratio of the slowness nodes outside the band of the ground's waves (module text below).
COARSE_RATIO = 1.2


def _slowness_nodes(ground, fine_ratio: float, extent=None) -> list:
    """Slowness nodes s = beta / omega [s/m] of the k_G table: ratio ``fine_ratio`` over the
    band of the ground's waves, [0.5 / c_fast, 2 / c_slow] (c_fast the largest P-wave speed,
    c_slow the smallest Rayleigh speed: every guided mode, branch point and the Rayleigh ridge
    lie inside at every frequency), COARSE_RATIO outside it, where H is smooth in ln s (below:
    beta far under every wavenumber of the ground, H ~ H(0) + O(beta^2); above: the quasi-static
    ground, varying on the scales 1/b and 1/h), from TABLE_RANGE's wavenumber_min/omega_max to
    wavenumber_max/omega_min."""
    materials = list(ground.layers) + ([ground.halfspace] if ground.halfspace is not None else [])
    fast = max(m.p_wave_speed for m in materials)
    slow = min(m.rayleigh_wave_speed for m in materials)
    extent = TABLE_RANGE if extent is None else extent
    lowest = extent["wavenumber_min"] / extent["omega_max"]
    highest = extent["wavenumber_max"] / extent["omega_min"]
    band = (0.5 / fast, 2.0 / slow)

    def geometric(start, stop, ratio):
        count = max(1, int(np.ceil(np.log(stop / start) / np.log(ratio))))
        return np.geomspace(start, stop, count + 1)

    nodes = np.concatenate([geometric(lowest, band[0], COARSE_RATIO)[:-1], geometric(*band, fine_ratio)[:-1],
                            geometric(band[1], highest, COARSE_RATIO)])
    return [float(v) for v in nodes]


# The (beta, omega) range of the moving-load table: wavenumbers from 1e-5 rad/m to 100 rad/m
# (moving-load lines of the paper's tracks sample |beta| <= ~40 rad/m; the rail's bending
# dominates far below 100); frequencies from 1e-4 Hz to 1 kHz, which covers omega = Omega -
# beta c for those lines at load frequencies to 500 Hz and speeds to 100 m/s. Pairs outside
# go to the exact ground (one kappa-table each, ~1-2 ms), except slownesses below the first
# node (beta = 0, as in every line's probe), which read it: H is even in beta, and
# (wavenumber_min / omega_max x c_P)^2 ~ 1e-11. The low ends matter: every line has
# samples beside beta = Omega/c (omega = -+ c h/2, -+ 3 c h/2, ...) and, on fine grids, beside
# beta = 0; with the ends at 0.05 Hz and 1e-3 rad/m those fell outside and cost half of a
# warm Mk 3 rail-receptance step (0.96 s -> 0.48 s for 112 lines). The extra rows and blocks
# are built only where such samples read them.
TABLE_RANGE = dict(wavenumber_min=1e-5, wavenumber_max=100.0, omega_min=2 * np.pi * 1e-4, omega_max=2 * np.pi * 1000.0)

#: The fastest load TABLE_RANGE serves [m/s] (its comment above).
TABLE_SPEED = 100.0
#: Above TABLE_SPEED the table reaches frequencies up to FAST_FREQUENCY_PER_SPEED x c [Hz]
#: (per m/s): a line's samples (beta, Omega - beta c) reach |omega| ~ Omega + c |beta|,
#: and at 150-300 m/s with the ends at 1 kHz a third of a line's samples fell beyond the
#: table, each a kappa-table of the exact ground (75 s for the line at 0 Hz and 300 m/s,
#: 3 s with the table; docs/model.md, section 13).
FAST_FREQUENCY_PER_SPEED = 20.0
#: The fastest speed the tables serve [m/s]: up to 20 kHz; beyond, the k_G nodes (kappa-
#: tables at tens of kHz, ground wavenumbers of thousands of rad/m) cost minutes and the
#: model's premises (a rail bending as an Euler beam, a linear ground) no longer hold.
MAXIMUM_SPEED = 1000.0


def table_range(speed: float = 0.0) -> dict:
    """The (beta, omega) range of the k_G table for moving loads up to ``speed`` [m/s]:
    TABLE_RANGE up to TABLE_SPEED; above, frequencies up to FAST_FREQUENCY_PER_SPEED x
    MAXIMUM_SPEED (one table serves every fast speed; its rows are built only where lines read
    them). Two tables, so that the levels at speeds up to TABLE_SPEED are those of the one
    table they were computed and checked with, bit for bit."""
    if speed <= TABLE_SPEED:
        return dict(TABLE_RANGE)
    return dict(TABLE_RANGE, omega_max=2 * np.pi * FAST_FREQUENCY_PER_SPEED * MAXIMUM_SPEED)
