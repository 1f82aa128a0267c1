"""The track-ground waves at one frequency: near-real poles of the track's transfer to the ground.

Why they matter. At an observation frequency the fixed-point spectrum integrates |U|^2 over
beta* (docs/model.md, section 10), U = T_G H with T_G the force on the ground per unit rail
force. T_G has a pole wherever the track on its ground carries a free wave. With the ground
written as the compliance H_0 = H(beta, 0, omega) (docs/model.md, section 12),

    1 / T_G = (H_0 det M_track + det M_minor) / prod(off),

the track's tridiagonal matrix M_track, its minor without the bottom level and the product of
its off-diagonal coupling terms: analytic in beta wherever H_0 is, and zero at the wave's
complex wavenumber beta_p = a + i d. Near it

    |U|^2 ~ |R|^2 / ((beta - a)^2 + d^2),

a Lorentzian of half-power half-width |d|. A lightly damped track (the slab: loss factor 0.03)
makes |d| a few hundredths of a rad/m where the beta* rule's nodes are ~0.15 rad/m apart; the
Gauss-2 rule is then off by tens of per cent, by an amount that depends on where the nodes
happen to fall (a composite two-point Gauss rule errs by 2.4 % on a Lorentzian as wide as
its node spacing, 16 % at half of it, and by < 0.1 % from twice the spacing on).

How they are found. 1/T_G is smooth on the real axis even where |U|^2 has a peak far
narrower than the node spacing, so its samples at the nodes of the ordinary rule give the
zero: a quadratic through three consecutive nodes, solved for the root nearest its middle
node, taken where two consecutive triples agree on it (:func:`candidates`); those narrower
than REFINED spacings then refined by fitting quadratics through new real points around the
estimate (a, a +- |d|), evaluated exactly (:func:`refine`). Zeros whose half-width is below
NARROW node spacings are narrow: the prediction puts graded cells across them
(:func:`graded_edges`) and integrates each cell with the substitution beta = a + |d|
tan(theta) (:func:`mapped_gauss_2`), under which the Lorentzian is constant, so the rule is
exact for it and only the slowly varying residue is sampled. (These are the damped system's
complex roots wherever they lie; the undamped dispersion curves of
:mod:`railvib.track.critical_speed` hold only the trapped waves, beta > k_0, and the slab's
wave at 86 Hz, 1.7 rad/m, 320 m/s, radiates.)

A damped, passive track on a passive ground has |d| > 0 at every real frequency. The
centreline compatibility of the model (docs/model.md, section 11) is not passive everywhere:
Im k_G = Im (1 / H(beta, 0, omega)) < 0 at some (beta, omega), and a lightly damped track
wave can then cross the real axis (d changes sign) at a frequency f_0, where |U|^2 ~
1/(beta - a)^2 is not integrable and the band energy diverges like the integral of
1/|f - f_0|. The prediction reports such a crossing (:class:`UndampedWaveWarning`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

#: A zero of 1/T_G whose half-width |d| is below NARROW node spacings gets graded cells: the
#: two-point Gauss rule errs by < 0.1 % on a Lorentzian twice as wide as its node spacing,
#: by 2.4 % at one spacing (tests/test_track_waves.py).
NARROW = 2.0
#: Two consecutive triples of nodes must agree on a zero within this many node spacings.
CONSISTENT = 0.5
#: Zeros are sought (and followed in frequency) up to this many node spacings wide, or this
#: fraction of their wavenumber if that is more: with many nodes (a refined run) a wave is
#: wide in spacings long before it is a weak one, and it must still be followed to see where
#: it crosses the real axis (the slab's wave is 1-4 % of its wavenumber wide at 70-90 Hz; at
#: the default 48 points, 4 spacings are ~8 % of k_s).
FOLLOWED = 4.0
FOLLOWED_FRACTION = 0.05
#: Zeros estimated narrower than this many node spacings are refined; the others are taken as
#: estimated from the nodes: from half a spacing on, the mean of two triples' roots is within
#: a few per cent of the half-width (the slab at 59 Hz, 0.67 spacings: 0.7 % in a, 2.4 % in
#: the width), where the mapped cells need ~10 %; at 0.16 spacings it was 12 % off in a.
REFINED = 0.5
#: Refinement stops when the zero moves by less than this fraction of its half-width: the
#: mapped rule then puts the Lorentzian's centre within 1 % of its width (one or two steps: the
#: quadratic through the nodes is already within a few per cent of the width).
ROOT_TOLERANCE = 1e-2
#: At most this many refinement steps (each one batched evaluation of 1/T_G).
MAX_STEPS = 4
#: The smallest refinement step and half-width resolved, in node spacings (and at least
#: FLOOR_FRACTION of the wavenumber): below it the zero's position is limited by the accuracy
#: of 1/T_G (evaluated at REFINE_TOLERANCE, ~1e-7 of the wavenumber).
FLOOR = 1e-3
FLOOR_FRACTION = 1e-5
#: Relative accuracy of the strip integrals behind 1/T_G in the refinement steps.
REFINE_TOLERANCE = 1e-7
#: The graded cells extend this many ordinary cell widths either side of the wave.
EXTENT = 2.0


class UndampedWaveWarning(RuntimeWarning):
    """A track-ground wave crosses the real wavenumber axis within a band: there |U|^2 is not
    integrable in beta* and the band energy is unbounded in the model (module docstring)."""


@dataclass(frozen=True)
class TrackWave:
    """A zero of 1/T_G at one frequency: beta_p = wavenumber + i decay [rad/m], wavenumber > 0.

    spacing [rad/m]: the ordinary rule's node spacing there. width = |decay| is the half-power
    half-width of the |U|^2 peak; narrow: width below NARROW spacings (graded cells); refined:
    below REFINED spacings (its width followed in frequency)."""

    wavenumber: float
    decay: float
    spacing: float

    @property
    def width(self) -> float:
        return abs(self.decay)

    @property
    def narrow(self) -> bool:
        return self.width < NARROW * self.spacing

    @property
    def refined(self) -> bool:
        """Narrower than REFINED spacings: refined by exact evaluations (the others are the
        estimate from the nodes, a few per cent of a spacing off)."""
        return self.width < REFINED * self.spacing


def _nearest_root(x0, x1, x2, g0, g1, g2):
    """Root nearest x1 of the quadratic through (x_k, g_k) (complex values, real x; arrays)."""
    f01 = (g1 - g0) / (x1 - x0)
    f12 = (g2 - g1) / (x2 - x1)
    A = (f12 - f01) / (x2 - x0)
    B = f12 - A * (x2 - x1)          # p(x1 + t) = A t^2 + B t + g1
    C = g1
    root = np.sqrt(B * B - 4.0 * A * C)
    # the stable form of the smaller root: t = 2C / (-B -+ root), the sign maximising |denominator|
    denominator = np.where(np.abs(-B - root) >= np.abs(-B + root), -B - root, -B + root)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(denominator != 0, 2.0 * C / denominator, np.inf)
    return x1 + t


def _followed(wavenumber, spacing):
    """The widest zero sought at ``wavenumber`` with nodes ``spacing`` apart [rad/m]."""
    return np.maximum(FOLLOWED * spacing, FOLLOWED_FRACTION * np.abs(wavenumber))


def candidates(beta: np.ndarray, inverse_transfer: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Estimated zeros of 1/T_G from its samples at increasing wavenumbers beta [rad/m] (> 0):
    (roots (complex), local node spacing). Each triple of consecutive nodes gives the root of
    its quadratic nearest its middle node; a zero is taken where two consecutive triples agree
    on it within CONSISTENT spacings, its real part within their four nodes and its imaginary
    part below FOLLOWED spacings (or FOLLOWED_FRACTION of its real part): near an isolated zero 1/T_G is nearly linear and every
    triple sees the same root, where a weak dip of |1/T_G| (no resonance: |1/T_G| falls by
    a fraction only, over a few spacings) gives roots that scatter. One per zero (the pair
    whose middle nodes are nearest)."""
    if beta.size < 4:
        return np.zeros(0, dtype=complex), np.zeros(0)
    x0, x1, x2 = beta[:-2], beta[1:-1], beta[2:]
    r = _nearest_root(x0, x1, x2, inverse_transfer[:-2], inverse_transfer[1:-1], inverse_transfer[2:])
    spacing = 0.5 * (x2 - x0)
    a, b = r[:-1], r[1:]                          # the triples (j, j+1, j+2) and (j+1, j+2, j+3)
    h = 0.5 * (spacing[:-1] + spacing[1:])
    with np.errstate(invalid="ignore"):
        keep = (np.isfinite(a) & np.isfinite(b) & (np.abs(a - b) < CONSISTENT * h)
                & (a.real >= x0[:-1]) & (a.real <= x2[1:]) & (np.abs(a.imag) < _followed(a.real, h)))
    roots, h, middle = (0.5 * (a + b))[keep], h[keep], (0.5 * (x1[:-1] + x1[1:]))[keep]
    if roots.size == 0:
        return roots, h
    # the same zero seen from several pairs: keep the one whose middle nodes are nearest
    order = np.argsort(roots.real)
    roots, h, middle = roots[order], h[order], middle[order]
    chosen = [0]
    for k in range(1, roots.size):
        last = chosen[-1]
        if abs(roots[k] - roots[last]) < 0.5 * max(h[k], h[last]):
            if abs(roots[k].real - middle[k]) < abs(roots[last].real - middle[last]):
                chosen[-1] = k
        else:
            chosen.append(k)
    return roots[chosen], h[chosen]


def refine(roots: np.ndarray, spacing: np.ndarray,
           evaluate: Callable[[np.ndarray], np.ndarray]) -> list[TrackWave]:
    """The zeros of 1/T_G (estimated by :func:`candidates`) as TrackWaves: those narrower than
    REFINED spacings refined (the others as estimated), each step a quadratic through a and
    a +- step, the step the current half-width (at least FLOOR, at most one spacing), all
    zeros in one batched ``evaluate(beta) -> 1/T_G``; kept if their last step moved them by less than
    ROOT_TOLERANCE of max(half-width, FLOOR), as near the real axis as :func:`candidates`
    seeks them and within two spacings of where they were first seen."""
    roots = np.asarray(roots, dtype=complex).copy()
    start = roots.copy()
    active = np.ones(roots.size, dtype=bool)
    # the wider ones as estimated (see REFINED)
    done = np.abs(roots.imag) >= REFINED * spacing
    for _ in range(MAX_STEPS):
        live = np.flatnonzero(active & ~done)
        if live.size == 0:
            break
        a = roots[live].real
        floor = np.maximum(FLOOR * spacing[live], FLOOR_FRACTION * np.abs(a))
        step = np.clip(np.abs(roots[live].imag), floor, spacing[live])
        points = np.stack([a - step, a, a + step], axis=1)
        values = evaluate(points.ravel()).reshape(points.shape)
        new = _nearest_root(points[:, 0], points[:, 1], points[:, 2], values[:, 0], values[:, 1], values[:, 2])
        moved = np.abs(new - roots[live])
        roots[live] = new
        lost = (~np.isfinite(new) | (new.real <= 0) | (np.abs(new - start[live]) > 2.0 * spacing[live])
                | (np.abs(new.imag) > _followed(new.real, spacing[live])))
        active[live[lost]] = False
        settled = ~lost & (moved <= ROOT_TOLERANCE * np.maximum(np.abs(new.imag), floor))
        done[live[settled]] = True
    found = [TrackWave(float(r.real), float(r.imag), float(h)) for r, h, ok in zip(roots, spacing, active & done) if ok]
    # two candidates that refined to the same zero
    unique: list[TrackWave] = []
    for wave in sorted(found, key=lambda w: w.wavenumber):
        if unique and abs(wave.wavenumber - unique[-1].wavenumber) < max(FLOOR * wave.spacing,
                                                                          0.1 * min(wave.width, unique[-1].width)):
            continue
        unique.append(wave)
    return unique


def waves_at(track_ground, frequency: float, magnitude, transfer) -> list[TrackWave]:
    """The track-ground waves at ``frequency`` [Hz] from T_G (``transfer``) at the wavenumbers
    |beta| ``magnitude`` [rad/m] (nodes of either sign, repeated or not): estimated from the
    samples of 1/T_G (:func:`candidates`), refined (:func:`refine`) by exact evaluations of
    T_G (``track_ground.ground_transfer``, strip integrals at REFINE_TOLERANCE)."""
    magnitude, first = np.unique(magnitude, return_index=True)
    transfer = transfer[first]
    usable = (magnitude > 0) & np.isfinite(transfer) & (transfer != 0)
    roots, spacing = candidates(magnitude[usable], 1.0 / transfer[usable])
    if roots.size == 0:
        return []

    def inverse_transfer(beta):
        transfer, _ = track_ground.ground_transfer(np.abs(beta), np.zeros(0), frequency,
                                                   tolerance=REFINE_TOLERANCE)
        return 1.0 / transfer
    return refine(roots, spacing, inverse_transfer)


def graded_edges(wave: TrackWave, cell: float) -> np.ndarray:
    """Cell edges across a narrow wave: a, a +- |d| 2^k (k = 0, 1, ...) below the extent
    EXTENT x ``cell`` (the ordinary cell width there [rad/m]), and a +- that extent."""
    a, w = wave.wavenumber, max(wave.width, 1e-12 * wave.wavenumber)
    extent = EXTENT * cell
    count = max(int(np.floor(np.log2(extent / w) - 1e-9)) + 1, 1)
    offsets = np.concatenate([[0.0], w * 2.0 ** np.arange(count), [extent]])
    offsets = np.unique(offsets[offsets <= extent])
    return np.concatenate([a - offsets[::-1], a + offsets[1:]])


#: The two-point Gauss-Legendre rule on [-1, 1]: nodes -+1/sqrt(3), weights 1.
GAUSS_2 = 1.0 / np.sqrt(3.0)


def mapped_gauss_2(lower: np.ndarray, upper: np.ndarray, centre: np.ndarray,
                   width: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two-point Gauss nodes and weights on cells [lower, upper] under beta = centre + width
    tan(theta): the Lorentzian width / ((beta - centre)^2 + width^2) becomes 1 in theta, so the
    rule integrates it exactly on every cell. Returns (nodes (n, 2), weights (n, 2))."""
    t_lo = np.arctan((lower - centre) / width)
    t_hi = np.arctan((upper - centre) / width)
    mid, half = 0.5 * (t_lo + t_hi), 0.5 * (t_hi - t_lo)
    theta = np.stack([mid - GAUSS_2 * half, mid + GAUSS_2 * half], axis=1)
    nodes = centre[:, None] + width[:, None] * np.tan(theta)
    weights = half[:, None] * width[:, None] / np.cos(theta) ** 2
    return nodes, weights
