"""Free waves of the undamped track on its ground, the critical speed and the dynamic amplification.

The method is in docs/model.md, section 12. In short:

- **Free waves.** With every loss factor set to zero (track and ground), a free wave of the
  coupled system is a real pair (beta, omega) at which the rail dynamic stiffness K_R vanishes.
  For phase velocities omega/beta below the ground's slowest mode at that frequency
  (c_0(omega), the fundamental mode of :func:`railvib.dispersion_curves`), every kappa >= beta
  lies beyond the ground's poles, G(kappa, omega) is real and so are H(beta, 0, omega) and K_R;
  above it the track wave radiates into the ground (K_R is complex) and the branch ends there.
- **Pole-free secular function.** K_R has poles (the track's own resonances with the rail held)
  and k_G = 1/H has near-poles. The determinant of the symmetric tridiagonal matrix of the
  track with the ground written as a compliance, ``[[M_track, e], [e^T, -H]]``, has neither:
  F = -det = H det(M_full) vanishes exactly where K_R does.
- **Count.** That matrix decreases with omega^2 (the masses; and dH/d(omega^2) > 0 for a
  lossless ground without radiation), so the number of its negative pivots minus one is the
  number of free waves at wavenumber beta with frequency below omega (Wittrick-Williams).
  Branch j is the j-th free wave in frequency at fixed beta; a root found between two
  wavenumbers whose counts differ by one belongs to the branch the count names, and intervals
  whose counts differ by more are subdivided, so no branch is skipped or swapped.
- **Critical speed.** The lowest phase velocity of the lowest branch's first trapped segment
  (the ground's fundamental mode slowed by the track, from 0 Hz up to where the branch leaves
  into the radiation zone). If that minimum is at the segment's end (where the free track's
  bending wave crosses the ground's fundamental) it is flagged, not returned silently.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Optional, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import disk_cache
from ..checks import finite_array, finite_number
from ..conventions import angular_frequency
from ..ground.dispersion import dispersion_curves as ground_dispersion_curves
from ..ground.layered_ground import LayeredGround
from ..version import __version__, build_fingerprint

if TYPE_CHECKING:  # annotations only: track_ground imports this module lazily
    from .track_ground import TrackGround

__all__ = ["CRITICAL_SPEED_FRACTION", "CriticalSpeedWarning", "TrackDispersionCurves", "CriticalSpeed",
           "critical_speed_or_none", "speed_warning", "DynamicAmplification", "critical_speed",
           "dynamic_amplification", "track_dispersion_curves", "free_track_dispersion_curves",
           "undamped_strip_compliance"]

# ----------------------------------------------------------------------------------------------
# G(kappa, omega) of the undamped ground for kappa >= k0, on piecewise Chebyshev panels
# ----------------------------------------------------------------------------------------------
_NODES = 16
_CHEB_T = np.cos(np.outer(np.arange(_NODES), np.pi * (np.arange(_NODES) + 0.5) / _NODES))
_CHEB_X = np.cos(np.pi * (np.arange(_NODES) + 0.5) / _NODES)
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_NEAR_POLE = 1e-10   # the table starts at kappa = k0 (1 + 1e-10): closer than any root sought


class _UndampedCompliance:
    """G(kappa, omega) of an undamped ground for kappa > k0 (k0 its largest pole or branch point).

    Tabulates q(kappa) = (kappa - k0) G(kappa), smooth at the pole k0 (its residue) and at
    infinity (G -> C/kappa, q -> C), on panels geometric in kappa - k0 (ratio 2) from 1e-10 k0 to
    kappa_T = max(1e4 k_ref, 1e3/h_min); degree-15 Chebyshev on each panel (error ~ 5.8^-16 for a
    simple pole on a ratio-2 panel). Beyond kappa_T, G = C/kappa (the top layer as a static
    half-space)."""

    def __init__(self, ground: LayeredGround, frequency: float, k0: float):
        self.k0 = k0
        omega = float(angular_frequency(frequency))
        speeds = [m.s_wave_speed for m in list(ground.layers) + ([ground.halfspace] if ground.halfspace else [])]
        k_ref = max(k0, omega / min(speeds), 1e-3 / max(ground.depth, 1.0))
        h_min = min([layer.thickness for layer in ground.layers] or [ground.depth or 1.0])
        k_top = max(1e4 * k_ref, 1e3 / h_min)
        start = _NEAR_POLE * max(k0, 1e-4 * k_ref) * 0.5
        count = max(int(math.ceil(math.log2((k_top - k0) / start))), 1)
        self.edges = k0 + start * 2.0 ** np.arange(count + 1)
        self.edges[0] = k0
        lo, hi = self.edges[:-1], self.edges[1:]
        kappa = 0.5 * (lo + hi)[:, None] + 0.5 * (hi - lo)[:, None] * _CHEB_X[None, :]
        G = ground.surface_compliance(kappa.ravel(), frequency).reshape(kappa.shape).real
        coefficients = (2.0 / _NODES) * ((kappa - k0) * G) @ _CHEB_T.T
        coefficients[:, 0] *= 0.5
        self.coefficients = coefficients
        self.kappa_top = float(self.edges[-1])
        self.far_constant = float(self.kappa_top * ground.surface_compliance(self.kappa_top, frequency).real)
        self.evaluations = kappa.size + 1

    def __call__(self, kappa: np.ndarray) -> np.ndarray:
        kappa = np.asarray(kappa, dtype=float)
        out = self.far_constant / kappa
        inside = kappa < self.kappa_top
        k = kappa[inside]
        j = np.clip(np.searchsorted(self.edges, k, side="right") - 1, 0, self.edges.size - 2)
        a, b = self.edges[j], self.edges[j + 1]
        t = (2.0 * k - a - b) / (b - a)
        c = self.coefficients[j]
        b1 = np.zeros_like(t)
        b2 = np.zeros_like(t)
        for n in range(_NODES - 1, 0, -1):
            b1, b2 = 2.0 * t * b1 - b2 + c[:, n], b1
        out[inside] = (t * b1 - b2 + c[:, 0]) / (k - self.k0)
        return out


def _strip_integral(table: _UndampedCompliance, beta: np.ndarray, half_width: float) -> np.ndarray:
    """H(beta, 0) = (1/pi) int_0^inf G(sqrt(beta^2 + gamma^2)) sinc(gamma b) d gamma, real.

    Gauss-Legendre (8 points) on panels: 8 panels geometric (ratio 2) up to g1 = min(w, 1/b),
    w = sqrt(2 beta (beta - k0)) the width of the near-pole peak of G at gamma = 0; 8 panels
    geometric from g1 to 2/b; then half-periods pi/b of the sinc up to Gamma = max(100/b, 4 beta).
    Beyond Gamma, the amplitude a(gamma) = G/(b gamma) against sin(b gamma) by two terms of its
    asymptotic expansion, a(G) cos(b G)/b - a'(G) sin(b G)/b^2 (relative error ~ (b Gamma)^-2 of
    a tail that is itself ~ (b Gamma)^-2 of H)."""
    b = half_width
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    out = np.empty(beta.shape)
    width = np.sqrt(np.maximum(2.0 * beta * (beta - table.k0), 0.0))
    top = np.maximum(100.0 / b, 4.0 * beta)
    n_far = np.ceil((top - 2.0 / b) / (math.pi / b)).astype(int)
    for n in np.unique(n_far):
        sel = np.flatnonzero(n_far == n)
        be = beta[sel]
        g1 = np.minimum(np.maximum(width[sel], 1e-12 / b), 1.0 / b)
        near = g1[:, None] * 2.0 ** np.arange(-8, 1)[None, :]
        near[:, 0] = 0.0
        mid = np.exp(np.linspace(np.log(g1), np.log(2.0 / b), 9).T)
        gamma_top = 2.0 / b + n * math.pi / b
        far = 2.0 / b + (math.pi / b) * np.arange(n + 1)[None, :].repeat(sel.size, axis=0)
        edges = np.concatenate([near, mid[:, 1:], far[:, 1:]], axis=1)
        lo, hi = edges[:, :-1], edges[:, 1:]
        gamma = 0.5 * (lo + hi)[..., None] + 0.5 * (hi - lo)[..., None] * _GL_X
        weight = 0.5 * (hi - lo)[..., None] * _GL_W
        kappa = np.sqrt(be[:, None, None] ** 2 + gamma ** 2)
        value = np.sum(table(kappa) * np.sinc(gamma * (b / math.pi)) * weight, axis=(1, 2))
        kappa_t = np.sqrt(be ** 2 + gamma_top ** 2)
        amplitude = table(kappa_t) / (b * gamma_top)
        slope = -amplitude * (1.0 / gamma_top + gamma_top / kappa_t ** 2)
        value += amplitude * math.cos(b * gamma_top) / b - slope * math.sin(b * gamma_top) / b ** 2
        out[sel] = value / math.pi
    return out


def undamped_strip_compliance(ground: LayeredGround, wavenumber, frequency: float, half_width: float):
    """H(beta, 0, omega) [m^2/N] of the undamped ground (real), for wavenumbers beyond every pole.

    wavenumber: beta [rad/m] > k0 = 2 pi f / c_0 (c_0 the fundamental mode's phase velocity; over
    a half-space at least its shear wavenumber); frequency f [Hz] >= 0; half_width b [m]. Used by
    the free waves; checked against the damped engine as its loss factors tend to zero.
    """
    undamped = _check_layered(ground)
    f = finite_number("frequency [Hz]", frequency, minimum=0.0)
    b = finite_number("half_width [m]", half_width, minimum=0.0, minimum_inclusive=False)
    k0 = _radiation_wavenumbers(undamped, np.array([f]))[0]
    beta = np.atleast_1d(finite_array("wavenumber [rad/m]", wavenumber))
    if np.any(beta <= k0 * (1 + _NEAR_POLE)) or np.any(beta <= 0):
        raise ValueError(f"wavenumber [rad/m] must exceed the ground's largest pole {k0:.6g} rad/m at {f} Hz")
    return _strip_integral(_UndampedCompliance(undamped, f, k0), beta, b)


def _check_layered(ground) -> LayeredGround:
    if not isinstance(ground, LayeredGround):
        raise ValueError(f"ground must be a railvib.LayeredGround for free waves on a layered ground, "
                         f"got {type(ground).__name__}")
    return ground.undamped()


def _radiation_wavenumbers(undamped: LayeredGround, frequency: np.ndarray) -> np.ndarray:
    """k0(f): the largest wavenumber at which the undamped ground radiates or resonates [rad/m]:
    the fundamental mode's, or over a half-space at least its shear wavenumber; 0 on a rigid base
    below its first cut-on."""
    omega = angular_frequency(frequency)
    velocity = ground_dispersion_curves(undamped, frequency, 1, tolerance=1e-13).phase_velocity[:, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        k0 = np.where(np.isfinite(velocity) & (frequency > 0), omega / velocity, 0.0)
    if undamped.halfspace is not None:
        k0 = np.maximum(k0, omega / undamped.halfspace.s_wave_speed)
    return k0


# ----------------------------------------------------------------------------------------------
# the undamped track stack and the bordered matrix
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Stack:
    """An undamped track stack: per level bending stiffness EI [N m^2] and mass [kg/m]; per spring
    stiffness [N/m^2] and consistent mass [kg/m]."""

    bending: np.ndarray
    mass: np.ndarray
    spring: np.ndarray
    spring_mass: np.ndarray

    @classmethod
    def of(cls, track) -> "_Stack":
        nodes, springs = track.as_stack()._engine_layout()
        return cls(np.array([sum(b[0] for b in n["beams"]) for n in nodes]),
                   np.array([sum(b[1] for b in n["beams"]) + n["mass"] for n in nodes]),
                   np.array([s[0] for s in springs]), np.array([s[2] for s in springs]))

    def pivots(self, beta, omega, compliance=None):
        """Bottom-up pivots of [[M_track, e], [e^T, -H]] (or of M_track alone if compliance is
        None: the free track). Returns (count of negative pivots, sign of -det, log|det|, K_R)."""
        beta = np.asarray(beta, dtype=float)
        w2 = np.asarray(omega, dtype=float) ** 2
        n = self.bending.size
        diag = [self.bending[i] * beta ** 4 - w2 * self.mass[i] for i in range(n)]
        off = []
        for i in range(n - 1):
            a = self.spring[i] - w2 * self.spring_mass[i] / 3.0
            diag[i] = diag[i] + a
            diag[i + 1] = diag[i + 1] + a
            off.append(-self.spring[i] - w2 * self.spring_mass[i] / 6.0)
        if compliance is None:
            negative = np.zeros(np.broadcast(beta, w2).shape, dtype=int)
            sign = np.ones(negative.shape)
            log_abs = np.zeros(negative.shape)
            pivot = diag[n - 1] + 0.0 * negative
        else:
            H = np.asarray(compliance, dtype=float)
            negative = (H > 0).astype(int)
            sign = np.sign(H)   # sign of -(-H)
            log_abs = np.log(np.abs(H))
            pivot = diag[n - 1] + 1.0 / H
        for i in range(n - 1, -1, -1):
            if i < n - 1:
                pivot = diag[i] - off[i] ** 2 / pivot
            pivot = np.where(pivot == 0.0, 1e-300, pivot)
            negative = negative + (pivot < 0)
            sign = sign * np.sign(pivot)
            log_abs = log_abs + np.log(np.abs(pivot))
        return negative, sign, log_abs, pivot


def _brent(fun, a, b, fa, fb, xtol, maxiter=100):
    """Brent's root finder on [a, b] with fa, fb of opposite signs."""
    c, fc = a, fa
    d = e = b - a
    for _ in range(maxiter):
        if fb * fc > 0:
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2e-16 * abs(b) + 0.5 * xtol
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p, q = 2 * m * s, 1 - s
            else:
                q, r = fa / fc, fb / fc
                p = s * (2 * m * q * (q - r) - (b - a) * (r - 1))
                q = (q - 1) * (r - 1) * (s - 1)
            if p > 0:
                q = -q
            p = abs(p)
            if 2 * p < min(3 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b = b + (d if abs(d) > tol else math.copysign(tol, m))
        fb = fun(b)
    return b


# ----------------------------------------------------------------------------------------------
# free waves at one frequency
# ----------------------------------------------------------------------------------------------
class _Frequency:
    """Everything at one frequency: k0, the G table, F(beta) and the count."""

    def __init__(self, model: "_Model", frequency: float, k0: float):
        self.model, self.frequency, self.k0 = model, frequency, k0
        self.omega = float(angular_frequency(frequency))
        self.table = _UndampedCompliance(model.ground, frequency, k0)

    def evaluate(self, beta):
        beta = np.atleast_1d(np.asarray(beta, dtype=float))
        H = _strip_integral(self.table, beta, self.model.half_width)
        return self.model.stack.pivots(beta, self.omega, H)

    def roots(self, beta_min: float, beta_max: float, n_grid: int, branch: Optional[int] = None):
        """Every root in (beta_min, beta_max): list of (beta, branch index from 1), the count at
        both ends (free waves below omega at that beta)."""
        k0 = self.k0
        if k0 > 0:
            lo = max(beta_min, k0 * (1 + 2 * _NEAR_POLE))
            grid = lo + (beta_max - lo) * np.concatenate([[0.0], np.geomspace(1e-9, 1.0, n_grid - 1)])
        else:
            grid = np.geomspace(max(beta_min, 1e-6 * beta_max), beta_max, n_grid)
        count, sign, log_abs, _ = self.evaluate(grid)
        count = count - 1
        found = []
        stack = [(grid[i], grid[i + 1], count[i], count[i + 1], sign[i], sign[i + 1], log_abs[i])
                 for i in range(grid.size - 1) if count[i] != count[i + 1]]
        while stack:
            a, b, ca, cb, sa, sb, la = stack.pop()
            if branch is not None and max(ca, cb) != branch and not (min(ca, cb) < branch < max(ca, cb)):
                continue
            if abs(ca - cb) > 1:
                if b - a < 1e-13 * b:
                    found.append((0.5 * (a + b), max(ca, cb)))   # coincident roots
                    continue
                m = 0.5 * (a + b)
                cm, sm, lm, _ = self.evaluate([m])
                cm, sm, lm = int(cm[0]) - 1, float(sm[0]), float(lm[0])
                stack += [(a, m, ca, cm, sa, sm, la), (m, b, cm, cb, sm, sb, lm)]
                continue

            def fun(x, la=la):
                _, s, l, _ = self.evaluate([x])
                return float(s[0] * math.exp(min(l[0] - la, 700.0)))
            root = _brent(fun, a, b, float(sa), float(sb), xtol=1e-12 * b)
            found.append((root, max(ca, cb)))
        found.sort()
        return found, int(count[0]), int(count[-1])


class _Model:
    def __init__(self, track_ground):
        ground = track_ground.ground
        if not isinstance(ground, LayeredGround):
            raise ValueError(f"track_ground.ground must be a railvib.LayeredGround (free waves on a layered "
                             f"ground), got {type(ground).__name__}")
        self.ground = ground.undamped()
        stack = track_ground.track.as_stack()
        self.stack = _Stack.of(stack)
        self.half_width = 0.5 * stack.contact_width
        speeds = [m.s_wave_speed for m in list(ground.layers) + ([ground.halfspace] if ground.halfspace else [])]
        self.slowest_shear = min(speeds)

    def at(self, frequency: float, k0: Optional[float] = None) -> _Frequency:
        if k0 is None:
            k0 = float(_radiation_wavenumbers(self.ground, np.array([frequency]))[0])
        return _Frequency(self, frequency, k0)


# ----------------------------------------------------------------------------------------------
# dispersion curves
# ----------------------------------------------------------------------------------------------
def _read_only(a):
    a = np.asarray(a)
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class TrackDispersionCurves:
    """Free waves of the undamped track on the undamped ground (arrays read-only).

    frequency: (n_freq,) [Hz]. wavenumber: (n_freq, n_branches) [rad/m], column j the root of
    branch j + 1 (branch j + 1: the (j+1)-th free wave in frequency at fixed wavenumber), NaN
    where the branch has no trapped root in the range; where a branch has several roots at one
    frequency the slowest is given and ``root_count`` says how many. phase_velocity = 2 pi f /
    wavenumber [m/s]. ground_phase_velocity: (n_freq,) c_0, the ground's fundamental mode [m/s]:
    waves faster than it radiate into the ground (complex K_R), so every branch ends on it.
    min_phase_velocity [m/s]: the slowest phase velocity searched; slower_count: (n_freq,) the
    number of branches slower than that at that frequency (not reported).
    """

    frequency: np.ndarray
    wavenumber: np.ndarray
    root_count: np.ndarray
    ground_phase_velocity: np.ndarray
    min_phase_velocity: float
    slower_count: np.ndarray
    coupled: bool = True

    @property
    def phase_velocity(self) -> np.ndarray:
        """(n_freq, n_branches) omega / beta [m/s]; NaN where absent."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return angular_frequency(self.frequency)[:, None] / self.wavenumber

    @property
    def n_branches(self) -> int:
        return self.wavenumber.shape[1]


def _check_frequency(frequency) -> np.ndarray:
    f = np.atleast_1d(finite_array("frequency [Hz]", frequency, minimum=0.0, minimum_inclusive=False))
    if f.ndim != 1:
        raise ValueError("frequency must be a number or a 1D array [Hz]")
    return f


def _check_count(name, value) -> int:
    if isinstance(value, (bool, np.bool_)) or int(value) != value or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def track_dispersion_curves(track_ground, frequency, n_branches: int = 3, *, min_phase_velocity=None,
                            grid_size: int = 96) -> TrackDispersionCurves:
    """Free waves of the undamped track-ground system (see :class:`TrackDispersionCurves`).

    frequency [Hz] > 0 (1D); n_branches >= 1; min_phase_velocity [m/s] > 0, the slowest wave
    sought (default a quarter of the ground's slowest shear speed: slower roots belong to the
    track's own resonances with the rail held, whose branches flatten as beta -> infinity);
    grid_size: wavenumbers per frequency before the roots are bracketed by the count and refined.
    """
    model = _Model(track_ground)
    f = _check_frequency(frequency)
    n_branches = _check_count("n_branches", n_branches)
    grid_size = _check_count("grid_size", grid_size)
    c_min = (0.25 * model.slowest_shear if min_phase_velocity is None else
             finite_number("min_phase_velocity [m/s]", min_phase_velocity, minimum=0.0, minimum_inclusive=False))
    k0 = _radiation_wavenumbers(model.ground, f)
    beta = np.full((f.size, n_branches), np.nan)
    roots_n = np.zeros((f.size, n_branches), dtype=int)
    slower = np.zeros(f.size, dtype=int)
    for i, (fi, ki) in enumerate(zip(f, k0)):
        at = model.at(fi, ki)
        beta_max = at.omega / c_min
        if beta_max <= ki * (1 + 1e-6):
            continue
        found, _, slower[i] = at.roots(ki, beta_max, grid_size)
        for root, branch in found:
            if branch <= n_branches:
                roots_n[i, branch - 1] += 1
                beta[i, branch - 1] = root if np.isnan(beta[i, branch - 1]) else max(root, beta[i, branch - 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        c0 = np.where(k0 > 0, angular_frequency(f) / k0, np.inf)
    return TrackDispersionCurves(frequency=_read_only(f), wavenumber=_read_only(beta), root_count=_read_only(roots_n),
                                 ground_phase_velocity=_read_only(c0), min_phase_velocity=float(c_min),
                                 slower_count=_read_only(slower))


def free_track_dispersion_curves(track, frequency, n_branches: int = 3, *, wavenumber_max: float = 50.0,
                                 grid_size: int = 400) -> TrackDispersionCurves:
    """Free waves of the **free track**: the undamped track stack with nothing under it (a free
    base, k_G = 0), the track alone. Its lowest branch is the bending wave of the whole track,
    omega ~ sqrt(EI / m_total) beta^2 at low frequency. frequency [Hz] > 0; roots for beta up to
    wavenumber_max [rad/m]; ground_phase_velocity is +inf (no ground)."""
    stack = _Stack.of(track)
    f = _check_frequency(frequency)
    n_branches = _check_count("n_branches", n_branches)
    beta_max = finite_number("wavenumber_max [rad/m]", wavenumber_max, minimum=0.0, minimum_inclusive=False)
    grid = np.geomspace(1e-6 * beta_max, beta_max, _check_count("grid_size", grid_size))
    beta = np.full((f.size, n_branches), np.nan)
    roots_n = np.zeros((f.size, n_branches), dtype=int)
    slower = np.zeros(f.size, dtype=int)
    for i, fi in enumerate(f):
        w = float(angular_frequency(fi))
        count, sign, log_abs, _ = stack.pivots(grid, w)
        slower[i] = count[-1]
        for j in np.flatnonzero(np.diff(count)):
            branch = max(count[j], count[j + 1])
            if branch > n_branches or abs(count[j] - count[j + 1]) != 1:
                continue
            la = log_abs[j]

            def fun(x, la=la):
                _, s, l, _ = stack.pivots(np.array([x]), w)
                return float(s[0] * math.exp(min(l[0] - la, 700.0)))
            root = _brent(fun, grid[j], grid[j + 1], float(sign[j]), float(sign[j + 1]), 1e-12 * grid[j + 1])
            roots_n[i, branch - 1] += 1
            beta[i, branch - 1] = root if np.isnan(beta[i, branch - 1]) else max(root, beta[i, branch - 1])
    return TrackDispersionCurves(frequency=_read_only(f), wavenumber=_read_only(beta), root_count=_read_only(roots_n),
                                 ground_phase_velocity=_read_only(np.full(f.size, np.inf)),
                                 min_phase_velocity=float(angular_frequency(f.min()) / beta_max),
                                 slower_count=_read_only(slower), coupled=False)


# ----------------------------------------------------------------------------------------------
# critical speed
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CriticalSpeed:
    """The critical speed of a track on a layered ground.

    speed [m/s]: the lowest phase velocity of the lowest free-wave branch (its first trapped
    segment, from 0 Hz), where the line omega = c beta touches it; frequency [Hz] and wavenumber
    [rad/m] of that point. at_branch_end: True when that lowest phase velocity is at the end of
    the segment (where it meets the ground's fundamental mode and starts to radiate) rather than
    at an interior tangency: the branch then has no minimum of its own, and ``speed`` is the
    phase velocity of the end point. branch_end_frequency [Hz]: where the segment ends.
    uncoupled_speed [m/s]: the phase velocity where the free track's lowest branch (the track
    with nothing under it, :func:`free_track_dispersion_curves`) crosses the ground's fundamental
    mode, the estimate of the simpler intersection methods; uncoupled_frequency [Hz],
    uncoupled_wavenumber [rad/m]. ground_speed [m/s]: the ground's fundamental mode at
    ``frequency``. elapsed [s]: the computing time.
    """

    speed: float
    frequency: float
    wavenumber: float
    at_branch_end: bool
    branch_end_frequency: float
    uncoupled_speed: float
    uncoupled_frequency: float
    uncoupled_wavenumber: float
    ground_speed: float
    elapsed: float = field(default=0.0, compare=False)


def _ground_fundamental(undamped, frequency: float) -> float:
    return float(ground_dispersion_curves(undamped, [frequency], 1, tolerance=1e-13).phase_velocity[0, 0])


def _free_track_lowest(stack: _Stack, beta) -> np.ndarray:
    """omega [rad/s] of the free track's lowest branch at wavenumbers beta (an array): the
    omega where the count of negative pivots of its dynamic stiffness first reaches 1 (by
    Sylvester's law of inertia, the number of its eigenvalues omega^2 below), bisected to
    1e-13 for every wavenumber at once. (An eigensolver is no shortcut: at small beta, where
    EI beta^4 is 1e-7 of the pads' stiffness, its lowest eigenvalue loses most of its digits;
    the count does not.)"""
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    hi = np.ones(beta.shape)
    while True:
        short = stack.pivots(beta, hi)[0] < 1
        if not short.any():
            break
        hi = np.where(short, 2.0 * hi, hi)
    lo = np.zeros(beta.shape)
    active = np.ones(beta.shape, dtype=bool)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        above = stack.pivots(beta, mid)[0] >= 1
        hi = np.where(active & above, mid, hi)
        lo = np.where(active & ~above, mid, lo)
        active &= ~(hi - lo < 1e-13 * hi)
        if not active.any():
            break
    return 0.5 * (lo + hi)


def _uncoupled_crossing(model: _Model, f_max: float):
    """The lowest frequency where the free track's lowest branch crosses the ground's fundamental:
    phi(f) = omega_free(k0(f)) - omega changes sign (negative below: the track is mass-like at the
    ground's wavenumber and the coupled branch is trapped). Returns (f, k0) or None."""
    def phi(f):
        k0 = float(_radiation_wavenumbers(model.ground, np.array([f]))[0])
        return float(_free_track_lowest(model.stack, k0)[0]) - angular_frequency(f), k0
    grid = np.geomspace(f_max / 400.0, f_max, 160)
    values = _free_track_lowest(model.stack, _radiation_wavenumbers(model.ground, grid)) - angular_frequency(grid)
    for j in range(grid.size - 1):
        if values[j] < 0 <= values[j + 1]:
            root = _brent(lambda f: phi(f)[0], grid[j], grid[j + 1], values[j], values[j + 1], 1e-10 * grid[j + 1])
            return root, phi(root)[1]
    return None


def _check_track_ground(track_ground):
    # duck-typed: track_ground.py imports this module (TrackGround.dispersion_curves)
    if not all(hasattr(track_ground, name) for name in ("track", "ground", "rail_receptance_line")):
        raise ValueError(f"track_ground must be a railvib.TrackGround, got {type(track_ground).__name__}")
    if not isinstance(track_ground.ground, LayeredGround):
        raise ValueError("track_ground.ground must be a railvib.LayeredGround: a Winkler bed has no waves "
                         "(its critical speed is Fryba's closed form)")
    if not track_ground.ground.layers:
        raise ValueError("track_ground.ground must have at least one layer over its half-space: on a "
                         "homogeneous half-space the ground's fundamental mode has no dispersion and the "
                         "lowest branch has no trapped segment of its own")
    return track_ground


#: Critical speeds found in this process, by value: (track stack, ground, max_frequency) ->
#: CriticalSpeed, or the ValueError's message where there is none. By value, not per
#: TrackGround object: a study builds a new model for every case, and the search (~0.4 s) was
#: half the time of each case of a sweep over speeds, which share a few tracks and one ground.
#: The stack and the ground are frozen dataclasses: equal parameters, equal keys.
_FOUND: "OrderedDict" = OrderedDict()
#: The most entries kept (the oldest go first): a soil Monte Carlo makes a new ground per sample.
_FOUND_LIMIT = 256


def critical_speed(track_ground: "TrackGround", *, max_frequency: float = 200.0) -> CriticalSpeed:
    """The critical speed of ``track_ground`` (a :class:`railvib.TrackGround` on a layered ground).

    The lowest phase velocity of the lowest free-wave branch of the undamped system (see
    :class:`CriticalSpeed`), searched up to max_frequency [Hz]; remembered by the track's and
    ground's parameters, in the process and in railvib's cache folder (:mod:`railvib.disk_cache`),
    where the next run, or another worker of a study, finds it.
    ValueError if the ground has no layer, or if the lowest branch's trapped segment does not end
    below max_frequency (the frequency range cannot bracket it).
    """
    track_ground = _check_track_ground(track_ground)
    f_max = finite_number("max_frequency [Hz]", max_frequency, minimum=0.0, minimum_inclusive=False)
    key = (track_ground.track.as_stack(), track_ground.ground, f_max)
    if key not in _FOUND:
        stored = _stored(key)
        if stored is not None:
            _remember(key, stored)
    if key in _FOUND:
        _FOUND.move_to_end(key)
        found = _FOUND[key]
        if isinstance(found, str):
            raise ValueError(found)
        return found
    try:
        found = _search(track_ground, f_max)
    except ValueError as problem:   # no critical speed: remembered too (an interrupt is not)
        _remember(key, str(problem))
        _store(key, str(problem))
        raise
    _remember(key, found)
    _store(key, found)
    return found


def _remember(key, found) -> None:
    _FOUND[key] = found
    while len(_FOUND) > _FOUND_LIMIT:
        _FOUND.popitem(last=False)


# ----------------------------------------------------------------------------------------------
# critical speeds kept on disk between runs
# ----------------------------------------------------------------------------------------------
#: What the files ``<cache>/critical-speed-<key>.json`` hold: a CriticalSpeed's fields, or the
#: refusal's message. JSON writes a float as its shortest exact repr, so a stored speed reads
#: back bit for bit.
_FORMAT = "critical-speed-1"


def _file(key) -> Optional[tuple]:
    """(path, name) of the file of ``key`` = (stack, ground, max_frequency), or None (no cache).
    The name hashes the parameters' exact reprs (every float to its last bit), the installed
    code (railvib.version.build_fingerprint: these modules and the engine) and numpy's version,
    all that the search's result depends on."""
    folder = disk_cache.directory()
    if folder is None:
        return None
    stack, ground, f_max = key
    name = disk_cache.key(_FORMAT, repr(stack), repr(ground), repr(float(f_max)), __version__,
                          build_fingerprint(), np.__version__)
    return folder / f"critical-speed-{name}.json", name


def _stored(key):
    """The stored CriticalSpeed or refusal message of ``key``, or None. A file that cannot be read
    or is not this key's is ignored with a warning (and replaced by the search's result)."""
    where = _file(key)
    if where is None or not where[0].is_file():
        return None
    path, name = where
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
        if record.get("key") != name or record.get("format") != _FORMAT:
            raise ValueError("the file's key does not match")
        if "refused" in record:
            if not isinstance(record["refused"], str):
                raise ValueError("the refusal is not a message")
            return record["refused"]
        fields = record["found"]
        kinds = {f.name: (bool if f.name == "at_branch_end" else float) for f in dataclasses.fields(CriticalSpeed)}
        if set(fields) != set(kinds) or any(type(fields[n]) is not kinds[n] for n in kinds):
            raise ValueError("the fields are not a CriticalSpeed's")
        return CriticalSpeed(**fields)
    except Exception as error:  # a corrupt or foreign file must never stop a prediction
        warnings.warn(f"railvib: ignoring the critical-speed cache file {path} ({error}); it will be rewritten",
                      RuntimeWarning, stacklevel=3)
        return None


def _store(key, found) -> None:
    """Save a search's result (a CriticalSpeed or a refusal message). Never raises: a cache that
    cannot be written costs time, not results."""
    where = _file(key)
    if where is None:
        return
    path, name = where
    record = {"key": name, "format": _FORMAT}
    if isinstance(found, str):
        record["refused"] = found
    else:
        record["found"] = dataclasses.asdict(found)
    text = json.dumps(record, indent=1).encode()
    try:
        disk_cache.write_atomically(path, lambda stream: stream.write(text))
    except OSError as error:
        warnings.warn(f"railvib: could not save the critical-speed cache {path} ({error})", RuntimeWarning,
                      stacklevel=3)


def _search(track_ground: "TrackGround", f_max: float) -> CriticalSpeed:
    """critical_speed's search (uncached)."""
    start = time.perf_counter()
    model = _Model(track_ground)
    crossing = _uncoupled_crossing(model, f_max)
    if crossing is None:
        raise ValueError(f"max_frequency [Hz]: the lowest branch's trapped segment does not end below "
                         f"{f_max} Hz; raise max_frequency")
    f_end, k_end = crossing
    omega_end = float(angular_frequency(f_end))

    def branch_speed(f):
        at = model.at(f)
        found, _, _ = at.roots(at.k0, at.omega / (0.5 * model.slowest_shear), 48, branch=1)
        roots = [r for r, branch in found if branch == 1]
        if not roots:
            return math.inf, math.nan
        beta = max(roots)
        return at.omega / beta, beta

    grid = f_end * (1.0 - np.geomspace(0.9, 1e-3, 24))
    speeds = [branch_speed(f)[0] for f in grid]
    j = int(np.argmin(speeds))
    end_speed = omega_end / k_end
    if j == grid.size - 1 and speeds[j] >= end_speed * (1 - 1e-9):
        j = grid.size - 1
    if j < grid.size - 1:
        # golden section between the neighbours of the smallest sample
        a, b = grid[max(j - 1, 0)], grid[j + 1]
        g = 0.5 * (math.sqrt(5.0) - 1.0)
        x1, x2 = b - g * (b - a), a + g * (b - a)
        s1, s2 = branch_speed(x1)[0], branch_speed(x2)[0]
        while b - a > 1e-6 * f_end:
            if s1 < s2:
                b, x2, s2 = x2, x1, s1
                x1 = b - g * (b - a)
                s1 = branch_speed(x1)[0]
            else:
                a, x1, s1 = x1, x2, s2
                x2 = a + g * (b - a)
                s2 = branch_speed(x2)[0]
        f_c = 0.5 * (a + b)
        speed, beta = branch_speed(f_c)
        at_end = speed >= end_speed * (1 - 1e-6) or b >= grid[-1] * (1 - 1e-9)
    else:
        at_end = True
    if at_end:
        f_c, beta, speed = f_end, k_end, end_speed
    result = CriticalSpeed(speed=float(speed), frequency=float(f_c), wavenumber=float(beta),
                           at_branch_end=bool(at_end), branch_end_frequency=float(f_end),
                           uncoupled_speed=float(end_speed), uncoupled_frequency=float(f_end),
                           uncoupled_wavenumber=float(k_end),
                           ground_speed=_ground_fundamental(model.ground, f_c),
                           elapsed=time.perf_counter() - start)
    return result


# ----------------------------------------------------------------------------------------------
# dynamic amplification by brute force
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DynamicAmplification:
    """The maximum rail deflection under a moving constant load against speed (damped system).

    speed (n,) [m/s]; maximum_deflection (n,): max over x of |w_R(x)| per unit load [m/N] (times
    the axle load for the deflection); static_deflection: |w_R(0)| at speed 0 [m/N];
    amplification (n,): maximum over static deflection [-]; converged (n,): the moving-load rule
    met its tolerance; elapsed [s].
    """

    speed: np.ndarray
    maximum_deflection: np.ndarray
    static_deflection: float
    amplification: np.ndarray
    converged: np.ndarray
    elapsed: float = 0.0

    @property
    def peak_speed(self) -> float:
        """The speed of the largest amplification among those computed [m/s]."""
        return float(self.speed[int(np.argmax(self.amplification))])


STATIC_SPEED = 0.5
"""The speed [m/s] standing for c -> 0+ in the static deflection of :func:`dynamic_amplification`."""


def dynamic_amplification(track_ground: "TrackGround", speeds: ArrayLike, *, half_length: float = 40.0,
                          spacing: float = 0.25, tolerance: float = 1e-4) -> DynamicAmplification:
    """Dynamic amplification of the rail deflection under a moving constant load: the maximum over
    the rail of |w_R| at load frequency 0 and speed c, over the same at c -> 0+ (the static
    deflection), for each speed [m/s] > 0, with the ground's and track's damping. half_length [m]
    and spacing [m]: the line along the rail (one FFT per speed); tolerance: of the moving-load rule.
    """
    c = np.atleast_1d(finite_array("speeds [m/s]", speeds, minimum=0.0, minimum_inclusive=False))
    if c.ndim != 1:
        raise ValueError("speeds must be a number or a 1D array [m/s]")
    start = time.perf_counter()
    # The static deflection as the limit c -> 0+ of the same damped moving-load integral: with
    # hysteretic damping that limit keeps the material lag, unlike c = 0 (docs/model.md, section 11).
    static_line = track_ground.rail_receptance_line(0.0, STATIC_SPEED, half_length, spacing, tolerance=tolerance)
    static = float(np.abs(static_line.values).max())
    peaks, converged = [], []
    for speed in c:
        line = track_ground.rail_receptance_line(0.0, float(speed), half_length, spacing, tolerance=tolerance)
        peaks.append(float(np.abs(line.values).max()))
        converged.append(bool(line.converged))
    peaks = np.asarray(peaks)
    return DynamicAmplification(speed=_read_only(c), maximum_deflection=_read_only(peaks), static_deflection=static,
                                amplification=_read_only(peaks / static), converged=_read_only(np.asarray(converged)),
                                elapsed=time.perf_counter() - start)


# ----------------------------------------------------------------------------------------------
# the design check used by predictions and `railvib run`
# ----------------------------------------------------------------------------------------------
CRITICAL_SPEED_FRACTION = 0.7
"""Operating speeds above this fraction of the critical speed are warned about. A project choice
following the rule commonly quoted in track design (operating speed <= 0.7 x critical speed), at
which the dynamic amplification of the rail deflection is still small."""


class CriticalSpeedWarning(UserWarning):
    """The train speed is within the warned fraction of the track's critical speed."""


def critical_speed_or_none(track_ground: "TrackGround") -> Optional[CriticalSpeed]:
    """The (cached) critical speed of a TrackGround, or None where it is not defined (a Winkler bed,
    a homogeneous half-space, a lowest branch that does not end below 200 Hz)."""
    try:
        return critical_speed(track_ground)
    except ValueError:
        return None


def speed_warning(track_ground, speed: float) -> Optional[str]:
    """A message if ``speed`` [m/s] exceeds CRITICAL_SPEED_FRACTION of the critical speed, else None."""
    critical = critical_speed_or_none(track_ground)
    if critical is None or speed <= CRITICAL_SPEED_FRACTION * critical.speed:
        return None
    return (f"train speed {speed:.1f} m/s is {speed / critical.speed:.2f} x the critical speed "
            f"{critical.speed:.1f} m/s of this track and ground (warned above {CRITICAL_SPEED_FRACTION:g} x: "
            f"the rail deflection is dynamically amplified there)")
