"""Undamped track-ground waves and the moving-load lines: where the rail receptance jumps.

A track-ground wave that crosses the real wavenumber axis at (f_u, +-beta_u) (its decay
changes sign: :mod:`railvib.prediction.track_waves`, docs/model.md, section 11) is a real zero
of K_R. The moving-load line of the excitation frequency Omega samples K_R at omega = Omega - c
beta, so it meets the zero at |Omega*| / 2 pi = |f_u +- c beta_u / 2 pi|, and there the rail
receptance w_R jumps by the pole's wave (docs/model.md, section 7); on either side it is
analytic. The rail-receptance table of a prediction or a passby is cut at those excitation
frequencies: a row just either side of each, and every stencil within its own piece
(:func:`bracketed_rows`; ``table_breaks`` of ``TrainModel.reduced_forces`` and
``observation_forces``).

Which waves cross. Between two frequencies at which the waves were found, a wave whose
counterpart (the nearest at the same slowness) has a decay of the other sign crossed in
between (:func:`crossing_brackets`, :func:`crossings`; its excitation frequencies:
:func:`crossing_excitations`). The prediction finds the waves at its observation
frequencies, the passby at its coarse ones: the bands asked and a little beyond. But a wave
undamped far from them still jumps the table wherever |f_u +- c beta_u / 2 pi| lies in the
table's range of excitation frequencies (F_lo, F_hi) (the |Omega| of the nodes or harmonics;
at 60 m/s, 1-100 Hz asked, 0.5-310 Hz): the slab's wave, undamped from 86.70 Hz on, crosses
back at 118.80 Hz (2.564 rad/m), beyond a 1-100 Hz request, and its lines at 94.3 and
143.3 Hz are inside that table. So the frequencies beyond are searched too
(:func:`searched_waves`).

Where to search. Only where the ground's stiffness under the track can be active. The
ground itself is passive (Im G(kappa, omega) <= 0 at every wavenumber, omega > 0); the
centreline compatibility weights it across the width, Im H(beta, 0) = (1/pi) int Im G(sqrt(
beta^2 + gamma^2)) sinc(gamma b) d gamma, and sinc(gamma b) is negative only beyond gamma = pi
/ b (b the contact half-width). |Im G| peaks at the ground's waves, kappa <= k = omega /
c_slow (c_slow the slowest Rayleigh speed), and falls beyond them; where no peak lies at
gamma = sqrt(kappa^2 - beta^2) > pi / b, the sinc's alternating lobes weight a falling
function after a positive first one and Im H keeps the passive sign: the track on it is then
passive and its waves damped. So an undamped wave has beta below sqrt(k^2 - (pi/b)^2)
(:func:`active_wavenumber`; there is none below f = c_slow / 2b, 28.6 Hz for the paper's
tracks on the Table 2 ground). That is an argument, not a theorem; checked on the Table 2
ground, 5-400 Hz, where the active patches lie at 47-222 Hz and beta <= 0.36 k, well inside
it (tests/test_undamped_crossings.py). With beta that bounded, the crossings can meet the table
only from f = F_lo / (1 + c / c_slow) to F_hi / (1 - c / c_slow) (below the slowest wave
speed) and F_hi + c beta_max / 2 pi (beta_max = WAVENUMBER_MAX, the k_G table's range)
(:func:`search_frequencies`); at each frequency only the wavenumbers whose crossings can
(:func:`search_window`) are sampled. The search costs one evaluation of T_G (one kappa-table
of the ground, ~1 ms) per frequency searched: 21 for the default case on the heavier track at
60 m/s (1-100 Hz), which has no undamped wave and whose levels are those without the search,
bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..conventions import TWO_PI
from ..ground.layered_ground import LayeredGround
from ..ground.under_track import TABLE_RANGE
from . import track_waves

#: A wave's counterpart at another frequency lies within this fraction of its wavenumber (at
#: the same slowness in the crossing search).
MATCH = 0.2
#: Intervals narrower than this (in ln f) are not split: where a wave crosses the real axis
#: its half-width goes to zero and no spacing follows it (track_waves, UndampedWaveWarning);
#: a crossing is bracketed to this width (0.2 % in f: its excitation frequencies to about
#: as much, :func:`crossing_excitations`).
SMALLEST_INTERVAL = 2e-3
#: The frequencies searched beyond those observed (:func:`search_frequencies`) are this
#: ratio apart, two per one-third octave: a wave must be recognised at the next one (its
#: counterpart within MATCH at the same slowness), and the slab's wavenumber moved by 5 % in
#: 2 % of frequency where its waves rearrange (103.5-105.6 Hz).
SEARCH_RATIO = 10.0 ** 0.05
#: The largest wavenumber searched [rad/m]: the k_G table's (railvib.ground.under_track.
#: TABLE_RANGE), within which the moving-load lines are taken to stay (on the paper's tracks
#: they sample |beta| <= ~40 rad/m).
WAVENUMBER_MAX = TABLE_RANGE["wavenumber_max"]


def counterpart(wave, others, scale: float = 1.0):
    """The wave among ``others`` (another frequency's) nearest ``scale`` x the wavenumber of
    ``wave``, if within MATCH of it; else None. With ``scale`` the ratio of the two
    frequencies the waves are compared at the same slowness (phase speed), which a wave keeps
    better than its wavenumber across a wide step: the slab's undamped wave went from 2.09 to
    2.57 rad/m between 105.6 and 118.9 Hz, 23 % in wavenumber and 9 % in slowness."""
    target = scale * wave.wavenumber
    match = min(others, key=lambda o: abs(o.wavenumber - target), default=None)
    if match is None or abs(match.wavenumber - target) > MATCH * target:
        return None
    return match


def crossing_brackets(observations) -> list:
    """(left, right, wave, match): a track-ground ``wave`` at the observation ``left`` whose
    counterpart ``match`` at the next one, ``right`` (at the same slowness), has a decay of
    the other sign (it crossed the real axis in between). ``observations``: increasing in
    frequency, each with ``frequency`` [Hz] and ``waves`` (TrackWaves)."""
    found = []
    for left, right in zip(observations[:-1], observations[1:]):
        for wave in left.waves:
            match = counterpart(wave, right.waves, right.frequency / left.frequency)
            if match is not None and np.sign(match.decay) != np.sign(wave.decay):
                found.append((left, right, wave, match))
    return found


def crossings(observations) -> tuple:
    """(frequency [Hz], wavenumber [rad/m]) where a track-ground wave crosses the real axis
    between consecutive observation frequencies (its decay changes sign; linear in f)."""
    found = []
    for left, right, wave, match in crossing_brackets(observations):
        t = wave.decay / (wave.decay - match.decay)
        found.append((float(left.frequency + t * (right.frequency - left.frequency)),
                      float(wave.wavenumber + t * (match.wavenumber - wave.wavenumber))))
    return tuple(found)


def crossing_excitations(observations, speed: float) -> list:
    """The excitation frequencies Omega*/2 pi [Hz] at which the moving-load lines meet an
    undamped track-ground wave, each with the half-width of its bracket in ln f:
    [(frequency, half-width)].

    A wave that crosses the real axis at (f_u, +-beta_u) is a real zero of K_R(beta, omega)
    (K_R is even in beta, and conj K_R(beta, omega) = K_R(-beta, -omega)): the zeros lie at
    (+-beta_u, +-2 pi f_u). The moving-load line of Omega samples K_R at omega = Omega - c
    beta, so it meets them at Omega* = +-2 pi f_u +- c beta_u, and the table, on |Omega|,
    at |f_u +- c beta_u / 2 pi| (f_u - c beta_u / 2 pi < 0 when the speed exceeds the wave's
    phase speed). The slab at 25 m/s: 86.70 -+ 6.81 Hz = 79.89 and 93.51 Hz. The crossing is
    bracketed by the two observation frequencies between which the decay changes sign, and
    so is Omega*: between the values of f +- c a / 2 pi at the two (a the wave's wavenumber
    at each), taken as the half-width; the estimate is the linear one of :func:`crossings`."""
    found = []
    for left, right, wave, match in crossing_brackets(observations):
        t = wave.decay / (wave.decay - match.decay)
        for sign in (1.0, -1.0):
            # the excitation frequency f + sign c a / 2 pi of the wave (f, a) at either end
            lower = left.frequency + sign * speed * wave.wavenumber / TWO_PI
            upper = right.frequency + sign * speed * match.wavenumber / TWO_PI
            if lower * upper <= 0.0:
                continue  # the bracket holds Omega* = 0: no table row there
            estimate = abs(lower + t * (upper - lower))
            half = max(abs(np.log(abs(lower) / estimate)), abs(np.log(abs(upper) / estimate)))
            found.append((float(estimate), float(half)))
    return sorted(found)


#: The table's rows next to a crossing lie this many times the half-width of its bracket
#: (in ln f) from the estimated crossing, and at least CROSSING_GAP: so both are on their own
#: side of the true one. (The engine converges on either side to within 3e-6 of the slab's
#: crossing in f: tests/test_moving_load.py.) The excitation frequencies between the
#: estimate and the true crossing, a few 1e-4 in ln f, read the other side's extrapolation:
#: the jump, over that width, moves a band's energy by far less than 0.01 dB.
BRACKET_MARGIN = 1.5
CROSSING_GAP = 1e-5


def bracketed_rows(grid: np.ndarray, crossings) -> tuple[np.ndarray, np.ndarray]:
    """The rail-receptance table's frequencies [Hz] and its breaks [Hz] (the crossings inside
    it): the logarithmic ``grid`` with a row either side of each crossing (``crossings``:
    [(frequency, half-width)] from :func:`crossing_excitations`) and the grid's rows within
    half a grid spacing of it dropped, so that the rows of a piece next to a break are at
    least about half a spacing apart (a stencil with two nearly coincident rows amplifies
    the table's errors). A crossing whose bracket overlaps an earlier one's is not cut."""
    x = np.log(grid)
    if x.size < 2 or not crossings:
        return grid, np.zeros(0)
    h = float(np.min(np.diff(x)))
    keep = np.ones(x.size, dtype=bool)
    added, breaks = [], []
    for frequency, half in crossings:
        centre = np.log(frequency)
        gap = min(max(BRACKET_MARGIN * half, CROSSING_GAP), 0.25 * h)
        if not (x[0] < centre - gap and centre + gap < x[-1]):
            continue
        if added and centre - gap <= added[-1]:
            continue
        keep &= np.abs(x - centre) >= 0.5 * h
        added += [centre - gap, centre + gap]
        breaks.append(frequency)
    if not breaks:
        return grid, np.zeros(0)
    return np.exp(np.sort(np.concatenate([x[keep], added]))), np.array(breaks)


def every_other_row(table_frequency: np.ndarray, breaks: np.ndarray) -> np.ndarray:
    """Indices of every other row of each piece of the table between its breaks, the piece's
    first and last rows kept (the coarser table of the error estimate)."""
    piece = np.searchsorted(breaks, table_frequency)
    rows = []
    for k in np.unique(piece):
        members = np.flatnonzero(piece == k)
        rows.append(np.unique(np.append(members[::2], members[-1])))
    return np.concatenate(rows)


@dataclass(frozen=True)
class WaveObservation:
    """The track-ground waves (TrackWaves) found at one frequency [Hz]."""

    frequency: float
    waves: tuple


def active_wavenumber(frequency: float, slow: float, half_width: float) -> float:
    """The largest wavenumber [rad/m] at which the centreline stiffness k_G can be active at
    ``frequency`` [Hz], sqrt(k^2 - (pi/b)^2), k = 2 pi f / slow (``slow`` the ground's slowest
    wave speed [m/s], b the ``half_width`` of the track's contact [m]); 0 where k <= pi/b
    (module docstring: Im H(beta, 0) = (1/pi) int Im G(sqrt(beta^2 + gamma^2)) sinc(gamma b)
    d gamma has the passive sign unless a radiated wave of G lies where the sinc is negative,
    gamma > pi / b)."""
    k = TWO_PI * frequency / slow
    edge = np.pi / half_width
    return float(np.sqrt(k * k - edge * edge)) if k > edge else 0.0


def search_window(frequency: float, speed: float, slow: float, half_width: float,
                  excitation) -> Optional[tuple[float, float]]:
    """The wavenumbers [rad/m] (lower, upper) at ``frequency`` f [Hz] where an undamped wave's
    crossings can lie in the ``excitation`` range (F_lo, F_hi) [Hz], or None: the beta up to
    min(:func:`active_wavenumber`, WAVENUMBER_MAX) with f + c beta / 2 pi, f - c beta / 2 pi
    or c beta / 2 pi - f in it (``speed`` c [m/s])."""
    lower, upper = excitation
    top = min(active_wavenumber(frequency, slow, half_width), WAVENUMBER_MAX)
    scale = TWO_PI / speed
    pieces = [(scale * (lower - frequency), scale * (upper - frequency)),     # f + c beta / 2 pi
              (scale * (frequency - upper), scale * (frequency - lower)),     # f - c beta / 2 pi > 0
              (scale * (frequency + lower), scale * (frequency + upper))]     # c beta / 2 pi - f > 0
    inside = [(max(a, 0.0), min(b, top)) for a, b in pieces if max(a, 0.0) < min(b, top)]
    if not inside:
        return None
    return min(a for a, _ in inside), max(b for _, b in inside)


def search_frequencies(observed, speed: float, slow: float, half_width: float, excitation) -> np.ndarray:
    """The frequencies [Hz] searched outside the ``observed`` range (first, last) [Hz]:
    SEARCH_RATIO apart outwards from its ends, wherever :func:`search_window` is not empty
    for the ``excitation`` range (F_lo, F_hi) [Hz] widened by one SEARCH_RATIO (so that the
    outermost one brackets a crossing just inside it): from f_a = slow / 2b (below it k_G is
    passive) and F_lo / (1 + c / slow) (the + crossing, beta < 2 pi f / slow) up to F_hi + c
    WAVENUMBER_MAX / 2 pi and, below the slowest wave speed, F_hi / (1 - c / slow) (the -
    crossing)."""
    first, last = observed
    lower, upper = excitation[0] / SEARCH_RATIO, excitation[1] * SEARCH_RATIO
    bottom = max(0.5 * slow / half_width, lower / (1.0 + speed / slow))
    top = upper + speed * WAVENUMBER_MAX / TWO_PI
    if speed < slow:
        top = min(top, upper / (1.0 - speed / slow))
    step = np.log(SEARCH_RATIO)
    below = first * np.exp(-step * np.arange(1, max(0, int(np.ceil(np.log(first / bottom) / step))) + 1))
    above = last * np.exp(step * np.arange(1, max(0, int(np.ceil(np.log(top / last) / step))) + 1))
    candidates = np.concatenate([below[::-1], above])
    return np.array([f for f in candidates if search_window(f, speed, slow, half_width, (lower, upper)) is not None])


def searched_waves(track_ground, speed: float, slow: float, observations, excitation, points: int,
                   tolerance: float, run=None) -> list:
    """``observations`` (sorted in frequency, each with ``frequency`` [Hz] and ``waves``) with
    the track-ground waves found beyond them, sorted: at :func:`search_frequencies`, and at
    the midpoints of every interval that brackets a crossing (:func:`crossing_brackets`)
    until it is narrower than SMALLEST_INTERVAL (in ln f).

    ``track_ground``: the :class:`railvib.TrackGround` (on a Winkler bed, passive, nothing is
    searched); ``speed`` c [m/s]; ``slow`` the ground's slowest wave speed [m/s];
    ``excitation`` (F_lo, F_hi) [Hz]: the |Omega| the rail-receptance table serves. At a
    searched frequency f, T_G is evaluated (``ground_transfer`` at ``tolerance``) on nodes
    2 pi f / (slow ``points``) apart (the beta* rule's inner spacing) across
    :func:`search_window`, widened by MATCH and two spacings so that a wave there is
    recognised from either neighbour, and its waves found
    (:func:`railvib.prediction.track_waves.waves_at`). ``run(work, frequencies)`` ->
    [work(f) for f in frequencies] (sequential by default; the caller's threads)."""
    run = run or (lambda work, frequencies: [work(f) for f in frequencies])
    half_width = 0.5 * track_ground.track.as_stack().contact_width
    widened = (excitation[0] / SEARCH_RATIO, excitation[1] * SEARCH_RATIO)

    def observe(frequency):
        window = search_window(frequency, speed, slow, half_width, widened)
        if window is None:
            return WaveObservation(float(frequency), ())
        spacing = TWO_PI * frequency / (slow * points)
        lower = max(window[0] / (1.0 + MATCH) - 2.0 * spacing, 0.5 * spacing)
        count = max(4, int(np.ceil((window[1] * (1.0 + MATCH) + 2.0 * spacing - lower) / spacing)) + 1)
        nodes = lower + spacing * np.arange(count)
        transfer, _ = track_ground.ground_transfer(nodes, np.zeros(0), frequency, tolerance=tolerance)
        return WaveObservation(float(frequency), tuple(track_waves.waves_at(track_ground, frequency, nodes, transfer)))

    merged = list(observations)
    if not merged or not isinstance(track_ground.ground, LayeredGround):
        return merged   # a Winkler bed, k_G = k + i omega c with c >= 0, is passive everywhere
    frequencies = search_frequencies((merged[0].frequency, merged[-1].frequency), speed, slow, half_width, excitation)
    merged = sorted(merged + run(observe, frequencies), key=lambda o: o.frequency)
    while True:
        split = sorted({float(np.sqrt(left.frequency * right.frequency))
                        for left, right, _, _ in crossing_brackets(merged)
                        if np.log(right.frequency / left.frequency) >= SMALLEST_INTERVAL})
        if not split:
            return merged
        merged = sorted(merged + run(observe, np.array(split)), key=lambda o: o.frequency)
