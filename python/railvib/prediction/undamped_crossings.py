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

Here: which waves cross between two frequencies at which the waves were found
(:func:`crossing_brackets`, :func:`crossings`), the excitation frequencies of their crossings
(:func:`crossing_excitations`), and the table's rows and breaks (:func:`bracketed_rows`,
:func:`every_other_row`).
"""

from __future__ import annotations

import numpy as np

from ..conventions import TWO_PI


def counterpart(wave, others):
    """The wave among ``others`` (another frequency's) nearest ``wave`` in wavenumber, if within
    a fifth of its wavenumber; else None."""
    match = min(others, key=lambda o: abs(o.wavenumber - wave.wavenumber), default=None)
    if match is None or abs(match.wavenumber - wave.wavenumber) > 0.2 * wave.wavenumber:
        return None
    return match


def crossing_brackets(observations) -> list:
    """(left, right, wave, match): a track-ground ``wave`` at the observation ``left`` whose
    counterpart ``match`` at the next one, ``right``, has a decay of the other sign (it
    crossed the real axis in between)."""
    found = []
    for left, right in zip(observations[:-1], observations[1:]):
        for wave in left.waves:
            match = counterpart(wave, right.waves)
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
