"""Passby time histories at fixed points beside the track, from the coupled model of
:mod:`railvib.prediction.spectra` (paper Eq. 22-33; docs/model.md, section 10).

The record. Receivers at (x = 0, y), the train in +x, axle l at x = a_l + c t, so the leading
axle (the largest a) passes x = 0 at t = -a_1 / c and the last at t = -a_M / c. A record of
N samples at rate f_s runs from t_0 = -a_1/c - lead_in for T_r = N / f_s. Its spectrum is
built on the FFT grid f_j = j df, df = 1 / T_r, and inverse-transformed: with the time
transform X(f) = int x(t) exp(-i 2 pi f t) dt of docs/conventions.md,

    x(t_0 + n dt) = sum_j X(f_j) exp(i 2 pi f_j t_0) exp(i 2 pi j n / N) df
                  = f_s irfft(X(f_j) exp(i 2 pi f_j t_0))[n]                          (1)

(df N = f_s; the negative frequencies are the conjugates, x is real). Velocity and
acceleration are i 2 pi f X and -(2 pi f)^2 X on the same grid. X is kept only on the bins
whose cells [f_j - df/2, f_j + df/2] reach into the band range [lower edge of the first band,
upper edge of the last]: the records are the vibration in those bands (below them the
quasi-static displacement of a half-space grows without bound, see docs/model.md, section
11), and the record's energy in a band, each bin counted with the share of its cell inside
the band (:meth:`Passby.band_energy`), is the spectral model's band energy on the FFT grid.

Quasi-static part. Static axle loads F_l at Omega = 0 (paper Section 4.2):
X_qs(f) = S(f; 0) = (1/c) U(-2 pi f / c, y, 2 pi f) sum_l F_l exp(i 2 pi f a_l / c), the same
function of f as the spectral model's (the same coarse frequencies, the same cubic rule in
ln f for U, the exact array factor), evaluated on the FFT grid instead of the spectral
model's fine grid.

Dynamic part: one roughness realisation. With the roughness period equal to the distance the
train runs in the record, c T_r, the harmonics are beta_k = k d_beta, d_beta = 2 pi df / c,
k = 1, 2, ...:

    z(x) = sum_k A_k cos(beta_k x + phi_k),   phi_k uniform on [0, 2 pi), independent.

Its mean square is sum_k A_k^2 / 2, which must be int_{-inf}^{inf} P_z dn = sum_k 2 P_z(n_k) dn
(P_z the TWO-sided PSD per cycle/m, n_k = beta_k / 2 pi, dn = d_beta / 2 pi = df / c), so

    A_k^2 = 4 P_z(n_k) dn = 2 G_n(n_k) dn   (G_n = 2 P_z the one-sided PSD; docs/conventions.md).

In complex form z = sum_k [b_k exp(i beta_k x) + b_-k exp(-i beta_k x)] with
b_k = (A_k / 2) exp(i phi_k) = sqrt(P_z(n_k) dn) exp(i phi_k) and b_-k = conj(b_k): harmonic
m (of either sign) excites every contact at Omega_m = c beta_m = 2 pi m df - the excitation
frequencies lie on the FFT grid too - and gives at the receiver (docs/model.md, section 10)

    S(f; Omega_m) = (1/c) U(beta*, y, 2 pi f) sum_l P_l(Omega_m) exp(-i beta* a_l),
    beta* = (Omega_m - 2 pi f) / c = (m - j) d_beta at f = f_j,

so that, with the reduced forces P_l = Q_l exp(i beta_m a_l) (paper Eq. 22,
``model.reduced_forces``),

    X_dyn(f_j) = sum_m b_m S(f_j; Omega_m)
               = (1/c) sum_l exp(i 2 pi f_j a_l / c) sum_i U(i d_beta, y, f_j) b_(i+j) Q_l(Omega_(i+j)).   (2)

The inner sum runs over i = m - j, a window |beta*| <= sqrt(k_s^2 + (DECAY / y_min)^2),
k_s = 2 pi f / c_slow (c_slow the slowest Rayleigh speed of the ground): beyond the
wavenumber k_s of the slowest wave U decays across the track like exp(-sqrt(beta*^2 -
k_s^2) y), so there |U|^2 is below e^-16 at the nearest receiver (measured on the Table 2
ground, 1-80 Hz, 5-20 m: the share of sum |U|^2 beyond is below 5e-8). Its expectation over the phases (E b_m conj(b_m') = P_z(n_m) dn if m = m', else 0) is

    E |X_dyn(f_j)|^2 = sum_m P_z(n_m) dn |S(f_j; Omega_m)|^2,

the paper's Eq. 33 with its sum over k >= 1 of both signs of Omega_k: P_w(f) as the spectral
model computes it, with the integral over beta* taken as the sum at spacing d_beta. That sum
is the trapezoid rule on the whole line, whose error is the alias of the integrand's transform
at the roughness period c T_r (Poisson's formula): the share of the vibration from the train
more than c T_r away, which the lead-in makes small; where it is not small (the narrow
Rayleigh peak at the lowest frequencies) the aliases' phase, exp(i k_R c T_r), turns many
times across a band and averages out of the band energy.

Realisations: the forces Q at the harmonics and U at the FFT grid are computed once; each
realisation is a new set of phases phi_k, and (2) is one matrix product per FFT bin for all
realisations together.

The forces. Q(Omega_m) from the rail receptances of one table, as the spectral model's
(``_rail_receptance_table``), cut where an undamped track-ground wave meets the moving-load
lines (w_R jumps there, :mod:`railvib.prediction.undamped_crossings`): the waves are those
found at the coarse frequencies below and by the same search beyond them, wherever their
crossings can meet the lines of the harmonics. Interpolated across the jumps, the slab's
63 Hz band at 60 m/s (mean of 40 realisations, one seed) moved by up to 0.22 dB with where
the table's rows fell; cut, by 0.016 dB at most (tests/test_passby.py).

The ground U at the FFT grid. U is needed at every pair (f_j, i d_beta) - millions of pairs.
It is computed exactly (one ground evaluation per |beta*|, as in the spectral model) at
coarse frequencies F_c and on nodes in |beta*| at each, and interpolated:

- along beta* at each F_c, by 4-point Lagrange on the nodes, at the same slowness
  s = beta* / (2 pi f) as the fine point (beta* F_c / f_j): the ground's waves, poles and
  branch points sit at fixed slownesses;
- across F_c, by 4-point Lagrange in f. At fixed slowness a propagating wave of slowness s_w
  has the phase 2 pi f y sqrt(s_w^2 - s^2), at most 2 pi f y / c_slow: the coarse frequencies
  are the spectral model's (``_observation_frequencies``) with points inserted so that this
  phase changes by at most PHASE_STEP between neighbours at the farthest receiver, and so
  that there are at least PER_BAND per band: a layered ground's modes change their slowness
  with f (the Table 2 layer's Rayleigh mode from the half-space's speed to its own over
  10-30 Hz), and a damped peak at fixed slowness must not move by more than its width between
  neighbours (with the phase rule alone, 8 per band there, |U|^2 at 20 m, 20.3 Hz came out
  53 % low; with 16 per band, within 1 %).
- Nodes in |beta*| at each F_c: spacing min(k_s / QUADRATURE_POINTS, PHASE_STEP / y_max) for
  |beta*| <= INNER k_s, where the waves propagate (the damped Rayleigh peak, of half-width
  ~ eta k_s / 2, gets >= 2 nodes in it; the phase of a wave across the track, ~ y per unit
  beta* away from grazing, turns by at most PHASE_STEP at the farthest receiver), then, in
  the evanescent range, min(max(4 k_s / QUADRATURE_POINTS, d / 4), PHASE_STEP / y) at the
  distance d beyond INNER k_s, with y the farthest receiver that still counts (y_max, or
  DECAY / d), up to the window's end at the lowest fine frequency the node set serves: the
  tail of the Rayleigh peak falls algebraically in d, resolved by nodes graded geometrically
  (ratio 1.25) until the decay across the track sets the step.

A cubic rule on exp(i theta) with steps of PHASE_STEP = 1.2 rad errs by at most
(9/16) PHASE_STEP^4 / 24 = 5 % (mid-interval). Measured against the exact U on whole windows
(60 m/s, 1.2-98 Hz, 5-20 m): rms error <= 3.1 %, sum |U|^2 within 1.5 % (0.06 dB); with
0.8 rad the same within 0.7 % at 1.8 times the ground evaluations, with 1.6 rad 8 % off.

Timing: the lead-in is long enough for an exponential running rms of time constant 1 s
(the 'slow' time weighting) to settle, five time constants (e^-5 of the energy of the start),
plus the time the waves take at the ground's slowest speed to reach the farthest receiver
(the approaching train is heard that much earlier). The default duration is the lead-in, the
passby of the axles ((a_1 - a_M) / c) and the lead-in again (the decay after). The shortest
accepted duration is the lead-in, the passby of the axles and the waves' travel time to the
farthest receiver. The default sample rate is 2.5 x the upper edge of the last band, rounded
up to 10 Hz; a rate up to 2 x that edge (Nyquist below the bands) is refused.
"""

from __future__ import annotations

import time as clock
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Optional, Union

import numpy as np

from .. import assessment
from ..assessment.criteria import BuildingTransfer
from ..checks import finite_array, finite_number
from ..conventions import REFERENCE_VELOCITY, TWO_PI
from ..cores import available_cores, one_blas_thread
from ..ground import table_cache as ground_table_cache
from ..third_octave_bands import BandsLike, ThirdOctaveBands, as_bands, decibels
from ..track.track_ground import ConvergenceWarning
from .. import progress
from . import track_waves, undamped_crossings
from .spectra import (DECAY, FORCE_POINTS_PER_DECADE, FREQUENCIES_PER_BAND, GROUND_TOLERANCE, QUADRATURE_POINTS,
                      _checked_case, _graded_edges, _ground_displacement, _in_threads, _interpolated,
                      _lagrange_stencils, _observation_frequencies, _positive_integer, _rail_receptance_table,
                      _Settings, _slowest_wave_speed)

#: Node spacings per half-width of a track-ground wave beyond which the records do not follow
#: it: the area under a Lorentzian |U|^2 peak from its 4-point interpolation on nodes h apart
#: errs by 0.4 % at h = its half-width, 3 % (0.13 dB) at 1.5 half-widths, 9 % at 2, 28 % at 3
#: (the worst over the nodes' offsets). The heavier track's 50 Hz wave at 60 m/s (half-width
#: 0.076 rad/m, nodes 0.087 apart) is followed; the slab's near 86.7 Hz (1e-3, nodes 0.14) is not.
UNRESOLVED = 1.5
#: Time constant of the running rms the lead-in lets settle [s] (the 'slow' time weighting).
RUNNING_RMS_TIME_CONSTANT = 1.0
#: Time constants of lead-in: the running rms keeps e^-5 of what came before the record.
SETTLING_TIME_CONSTANTS = 5.0
#: Default sample rate over the upper edge of the last band.
SAMPLE_RATE_FACTOR = 2.5
#: The propagating range, where the waves and the damped Rayleigh peak lie: |beta*| <= INNER k_s.
INNER = 1.25
#: Coarse frequencies per band at least: the layered ground's modes change their slowness with
#: frequency (the Table 2 layer's from the half-space's Rayleigh speed to its own, 10-30 Hz),
#: and at fixed slowness a Rayleigh peak of width ~ eta s / 2 must not move by more than
#: about its width between coarse frequencies.
PER_BAND = 16
#: What ``Passby.building`` says of records on the ground outside any building.
FREE_FIELD = "free field"

#: Largest phase change [rad] of the fastest wave between interpolation nodes of U (docstring).
PHASE_STEP = 1.2


@dataclass(frozen=True)
class Passby:
    """Vertical ground vibration at fixed receivers (x = 0, y) for one passby, in time.

    time [s] (n_samples,), t = 0 when the leading axle passes x = 0; displacement [m],
    velocity [m/s], acceleration [m/s^2]: (realisations, receivers, n_samples), the total
    (quasi-static + dynamic, one roughness realisation each); displacement_quasistatic,
    velocity_quasistatic, acceleration_quasistatic (receivers, n_samples): the moving static
    axle loads alone (deterministic). All carry the content of the bands only (frequency_range).
    sample_rate [Hz]; speed [m/s]; distances [m]; lead_in [s] (from the record's start to the
    leading axle's arrival); duration [s] = n_samples / sample_rate; bands and frequency_range
    [Hz] (lower edge of the first band, upper edge of the last); seed (reproduces the
    phases: ``passby(..., seed=p.seed)``); passby_time [s] (train length / speed, the T of
    the band levels) and reference_velocity [m/s] as in :class:`railvib.Prediction`.
    """

    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    displacement_quasistatic: np.ndarray
    velocity_quasistatic: np.ndarray
    acceleration_quasistatic: np.ndarray
    sample_rate: float
    speed: float
    distances: np.ndarray
    lead_in: float
    duration: float
    bands: ThirdOctaveBands
    frequency_range: tuple
    seed: int
    passby_time: float
    reference_velocity: float = REFERENCE_VELOCITY
    settings: dict = field(default_factory=dict)
    building: str = FREE_FIELD

    @property
    def realisations(self) -> int:
        return int(self.displacement.shape[0])

    def metrics(self) -> "PassbyMetrics":
        """The assessment metrics of each realisation at each receiver (:class:`PassbyMetrics`),
        from the total (quasi-static + dynamic) records: see :data:`METRICS` for what each is."""
        fs = self.sample_rate
        values = {name: np.empty((self.realisations, self.distances.size)) for name in METRICS}
        for r in range(self.realisations):
            for i in range(self.distances.size):
                v = self.velocity[r, i]
                for name, (_, _, compute) in METRICS.items():
                    values[name][r, i] = compute(v, fs)
        return PassbyMetrics(values=values, distances=self.distances.copy(), speed=self.speed,
                             building=self.building)

    def in_building(self, building: Union[None, str, BuildingTransfer, dict]) -> "Passby":
        """The same passby transferred into a building: every record's spectrum multiplied by the
        transfer's per-band gain 10^(dB/20), each FFT bin taking the gain of the band its
        frequency lies in (the outermost bins, whose cells only reach into the band range,
        that of the first or last band).

        building: None or "free field" (this passby as it is); "fta_generic" (the FTA generic
        adjustments, :func:`railvib.assessment.building_transfer`); a
        :class:`railvib.assessment.BuildingTransfer`; or a per-band adjustment {band centre
        [Hz]: dB} covering this passby's bands. The records are periodic on their FFT grid (they
        are built as inverse transforms, module docstring), so the product is exact: there is no
        wrap-around to guard against. ``building`` of the result names the transfer used."""
        transfer = as_building_transfer(building)
        if transfer is None:
            return self
        gain_db = transfer.adjustment(self.bands.centres)
        n = self.time.size
        frequency = np.arange(n // 2 + 1) * self.sample_rate / n
        with np.errstate(divide="ignore"):
            index = np.round(10.0 * np.log10(frequency))
        first = int(self.bands.indices[0])
        which = np.clip(np.nan_to_num(index, neginf=first), first, int(self.bands.indices[-1])).astype(int) - first
        gain = 10.0 ** (gain_db[which] / 20.0)

        def moved(record):
            return np.fft.irfft(np.fft.rfft(record, axis=-1) * gain, n=n, axis=-1)

        from dataclasses import replace
        return replace(self, displacement=moved(self.displacement), velocity=moved(self.velocity),
                       acceleration=moved(self.acceleration),
                       displacement_quasistatic=moved(self.displacement_quasistatic),
                       velocity_quasistatic=moved(self.velocity_quasistatic),
                       acceleration_quasistatic=moved(self.acceleration_quasistatic),
                       building=transfer.describe())

    @property
    def displacement_dynamic(self) -> np.ndarray:
        """The roughness-excited part [m] (realisations, receivers, n_samples)."""
        return self.displacement - self.displacement_quasistatic[None]

    @property
    def velocity_dynamic(self) -> np.ndarray:
        return self.velocity - self.velocity_quasistatic[None]

    def band_energy(self, part: str = "total", bands: Optional[BandsLike] = None) -> np.ndarray:
        """2 int_band |V(f)|^2 df [m^2/s] of each velocity record, V its Fourier transform over
        the whole record (one-sided; the energy of the passby in the band, comparable with
        the spectral model's ``2 int_band (2 pi f)^2 P_w df``): (realisations, receivers,
        bands) for part "total" or "dynamic", (receivers, bands) for "quasistatic". bands:
        this passby's by default, else inside them. On the FFT grid, bin j stands for the
        cell [f_j - df/2, f_j + df/2], counted with the share of it inside the band."""
        records = {"total": self.velocity, "quasistatic": self.velocity_quasistatic,
                   "dynamic": None}
        if part not in records:
            raise ValueError(f"part must be 'total', 'quasistatic' or 'dynamic', got {part!r}")
        band_set = self.bands if bands is None else as_bands(bands)
        if band_set.indices[0] < self.bands.indices[0] or band_set.indices[-1] > self.bands.indices[-1]:
            raise ValueError(f"bands must lie within this passby's bands {self.bands.first:g}-{self.bands.last:g} Hz")
        record = self.velocity_dynamic if part == "dynamic" else records[part]
        dt = 1.0 / self.sample_rate
        spectrum = dt * np.fft.rfft(record, axis=-1)        # |V(f_j)|: the time origin drops out
        df = self.sample_rate / record.shape[-1]
        frequency = np.arange(spectrum.shape[-1]) * df
        share = np.clip((np.minimum(frequency[None, :] + df / 2, band_set.upper_edges[:, None])
                         - np.maximum(frequency[None, :] - df / 2, band_set.lower_edges[:, None])) / df, 0.0, 1.0)
        return 2.0 * df * (np.abs(spectrum) ** 2) @ share.T

    def levels(self, part: str = "total", bands: Optional[BandsLike] = None,
               passby_time: Optional[float] = None) -> np.ndarray:
        """Velocity band levels [dB re reference_velocity] over passby_time [s] (this passby's
        by default): 10 lg(band_energy / (T v0^2)), as :attr:`railvib.Prediction.level_total`."""
        time = self.passby_time if passby_time is None else finite_number(
            "passby_time [s]", passby_time, minimum=0.0, minimum_inclusive=False)
        return decibels(self.band_energy(part, bands) / time, self.reference_velocity)


#: The metrics of :meth:`Passby.metrics`: {name: (unit, meaning, function of (velocity [m/s],
#: sample rate [Hz]))}, each from railvib.assessment.
METRICS = {
    "v_max": ("m/s", "maximum slow (1 s exponential) running rms velocity",
              lambda v, fs: assessment.mtvv(v, fs, "slow")),
    "KB_Fmax": ("-", "DIN 4150-2 KB_Fmax, the maximum KB_F(t) (KB-weighted velocity re 1 mm/s, fast)",
                lambda v, fs: assessment.kb_fmax(v, fs)),
    "VDV": ("m/s^1.75", "vibration dose value of the Wb-weighted acceleration (BS 6472-1), one passby",
            lambda v, fs: assessment.vdv(v, fs, weighting="Wb", quantity="velocity")),
    "MTVV": ("m/s^2", "maximum transient vibration value of the Wb-weighted acceleration (1 s linear)",
             lambda v, fs: assessment.mtvv(v, fs, weighting="Wb", quantity="velocity")),
    "L_v": ("VdB", "FTA velocity level of the maximum 1 s rms velocity, re 1 micro-inch/s",
            lambda v, fs: assessment.fta_level(v, fs)),
    "PPV": ("m/s", "peak particle velocity max |v|",
            lambda v, fs: assessment.ppv(v)),
    "v_w,max": ("m/s", "NS 8176 maximum slow running rms of the Wv-weighted velocity",
                lambda v, fs: assessment.vw_max(v, fs)),
}


@dataclass(frozen=True)
class PassbyMetrics:
    """The assessment metrics of a passby: ``values`` {name: array (realisations, receivers)}
    in the units of ``units`` (:data:`METRICS`); distances [m] of the receivers; speed [m/s];
    building: where the records are ("free field" or the building transfer used).
    """

    values: dict
    distances: np.ndarray
    speed: float
    building: str = FREE_FIELD

    @property
    def units(self) -> dict:
        """{metric name: unit}."""
        return {name: METRICS[name][0] for name in self.values}

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]

    def highest(self) -> dict:
        """{metric name: the largest value over the realisations, per receiver}."""
        return {name: value.max(axis=0) for name, value in self.values.items()}

    def rows(self) -> list:
        """One dict per realisation and receiver (speed [m/s], distance [m], realisation, each
        metric in its unit) for tables, CSV and JSON."""
        out = []
        for r in range(next(iter(self.values.values())).shape[0]):
            for i, distance in enumerate(self.distances):
                row = {"speed": float(self.speed), "distance": float(distance), "realisation": r,
                       "building": self.building}
                row.update({name: float(value[r, i]) for name, value in self.values.items()})
                out.append(row)
        return out

    def table(self) -> str:
        """A text table per receiver: the mean and the largest of each metric over the
        realisations (velocities in mm/s for reading)."""
        scale = {"m/s": (1e3, "mm/s")}
        lines = [f"{'receiver':>10s}{'':>6s}" + "".join(
            f"{name + ' [' + scale.get(unit, (1, unit))[1] + ']':>17s}" for name, unit in self.units.items())]
        for i, distance in enumerate(self.distances):
            for label, reduce in (("mean", np.mean), ("max", np.max)):
                row = f"{format(float(distance), 'g') + ' m':>10s}{label:>6s}"
                for name, unit in self.units.items():
                    row += f"{reduce(self.values[name][:, i]) * scale.get(unit, (1, unit))[0]:17.4g}"
                lines.append(row)
        return "\n".join(lines)


def as_building_transfer(building) -> Optional[BuildingTransfer]:
    """None for the free field (None or "free field"); the transfer for "fta_generic", a
    BuildingTransfer or a per-band adjustment {band centre [Hz]: dB}; ValueError naming
    ``building`` and what is accepted otherwise."""
    if building is None or building == FREE_FIELD:
        return None
    if isinstance(building, BuildingTransfer):
        return building
    if isinstance(building, str):
        if building != "fta_generic":
            raise ValueError(f"building must be {FREE_FIELD!r}, 'fta_generic', a railvib.assessment.BuildingTransfer "
                             f"or a per-band adjustment {{band centre [Hz]: dB}}; got {building!r}")
        return assessment.building_transfer("fta_generic")
    if isinstance(building, dict) and building:
        centres = finite_array("building (band centres [Hz])", list(building.keys()), minimum=0.0,
                               minimum_inclusive=False)
        adjustment = finite_array("building (adjustments [dB])", list(building.values()))
        return BuildingTransfer("user", "user per-band adjustment", 0, adjustment, 0.0, 0.0,
                                "given per band", bands=tuple(float(c) for c in centres))
    raise ValueError(f"building must be {FREE_FIELD!r}, 'fta_generic', a railvib.assessment.BuildingTransfer or a "
                     f"per-band adjustment {{band centre [Hz]: dB}}; got {building!r}")


def _sample_rate(sample_rate, upper_edge: float) -> float:
    if sample_rate is None:
        return float(np.ceil(SAMPLE_RATE_FACTOR * upper_edge / 10.0) * 10.0)
    return finite_number("sample_rate [Hz]", sample_rate, minimum=2.0 * upper_edge, minimum_inclusive=False)


def _fast_length(n: int) -> int:
    """The smallest even 2^a 3^b 5^c >= n (a quick FFT length)."""
    best = None
    p2 = 2
    while True:
        p3 = p2
        while True:
            p5 = p3
            while p5 < n:
                p5 *= 5
            best = p5 if best is None or p5 < best else best
            if p3 >= n:
                break
            p3 *= 3
        if p2 >= n:
            break
        p2 *= 2
    return best


def _coarse_frequencies(observation: np.ndarray, step: float, relative: float) -> np.ndarray:
    """The observation frequencies with points inserted so that neighbours are <= step [Hz]
    and <= relative x the lower one apart."""
    pieces = [observation[:1]]
    for lo, hi in zip(observation[:-1], observation[1:]):
        count = max(1, int(np.ceil((hi - lo) / min(step, relative * lo) - 1e-9)))
        piece = lo + (hi - lo) * np.arange(1, count + 1) / count
        piece[-1] = hi                                   # every observation frequency exactly
        pieces.append(piece)
    return np.concatenate(pieces)


def _wavenumber_nodes(omega: float, slow: float, y_min: float, y_max: float, upper: float) -> np.ndarray:
    """Interpolation nodes in |beta*| [rad/m] on [0, upper] at one coarse frequency (docstring)."""
    k_s = omega / slow
    inner = min(INNER * k_s, upper)
    spacing = min(k_s / QUADRATURE_POINTS, PHASE_STEP / y_max)
    count = max(3, int(np.ceil(inner / spacing)))
    nodes = np.linspace(0.0, inner, count + 1)
    if upper > inner:
        outer = _graded_edges(inner, upper, lambda d: min(max(4.0 * k_s / QUADRATURE_POINTS, d / 4.0),
                                                          PHASE_STEP / min(y_max, DECAY / max(d, 1e-300))))
        nodes = np.concatenate([nodes, outer[1:]])
    return nodes


def _window_ground(coarse, node_sets, grounds, k, frequency, window, d_beta) -> np.ndarray:
    """U (sum_j (window_j + 1), n_y) at |beta*| = 0, d_beta, .. window_j d_beta for the fine
    frequencies between coarse[k] and coarse[k + 1] (concatenated, bin after bin): 4-point
    Lagrange along |beta*| on each coarse frequency's nodes at the fine point's slowness, then
    4-point Lagrange in f across the coarse frequencies around the interval."""
    p = min(4, coarse.size)
    lo = int(np.clip(k - 1, 0, coarse.size - p))
    stencil = np.arange(lo, lo + p)
    owner = np.repeat(np.arange(frequency.size), window + 1)                    # the bin of each query
    beta = (np.arange(owner.size) - np.repeat(np.cumsum(window + 1) - window - 1, window + 1)) * d_beta
    f_of = frequency[owner]
    U = 0.0
    for a, kc in enumerate(stencil):
        weight = np.ones(frequency.size)                                        # Lagrange in f
        for e in stencil:
            if e != kc:
                weight *= (frequency - coarse[e]) / (coarse[kc] - coarse[e])
        nodes = node_sets[kc]
        at = np.minimum(beta * (coarse[kc] / f_of), nodes[-1])                  # the same slowness
        first, weights = _lagrange_stencils(nodes, at)
        values = grounds[kc][:-1]
        gathered = np.einsum("qa,qay->qy", weights, values[first[:, None] + np.arange(weights.shape[1])])
        U = U + weight[owner, None] * gathered
    return U


def _warn_unresolved_waves(found, bands: ThirdOctaveBands) -> None:
    """A ConvergenceWarning naming the bands where a track-ground wave is narrower than the
    passby's ground nodes: its |U|^2 peak falls between them, and the interpolation along
    |beta*| at fixed slowness (which the wave's peak does not keep as f changes) cannot follow
    it. found: (frequency [Hz], TrackWave) pairs. The spectral model (``predict``) follows such
    waves with graded cells; the records do not yet."""
    if not found:
        return
    frequencies = np.array([f for f, _ in found])
    inside = (frequencies >= bands.lower_edges[0]) & (frequencies <= bands.upper_edges[-1])
    if not np.any(inside):
        return
    which = np.unique([int(np.clip(np.searchsorted(bands.upper_edges, f), 0, bands.centres.size - 1))
                       for f in frequencies[inside]])
    narrowest = min((wave for f, wave in found), key=lambda wave: wave.width)
    warnings.warn(f"passby: a track-ground wave is narrower than the records' ground nodes at "
                  f"{frequencies[inside].min():.1f}-{frequencies[inside].max():.1f} Hz (half-width down to "
                  f"{narrowest.width:.2g} rad/m at {narrowest.wavenumber:.3f} rad/m, nodes "
                  f"{narrowest.spacing:.2g} rad/m apart): the records' content in the "
                  f"{', '.join(f'{bands.nominal[i]:g}' for i in which)} Hz band(s) is not converged "
                  f"(predict's band levels follow such waves)", ConvergenceWarning, stacklevel=3)


def passby(model, speed, distances, roughness, *, realisations: int = 1, seed=None, sample_rate=None,
           duration=None, bands=None, reference_velocity: float = REFERENCE_VELOCITY,
           threads: Optional[int] = None, return_timing: bool = False):
    """Time histories of the vertical ground vibration for one passby (module docstring).

    model: a :class:`railvib.TrainModel` (any :class:`CoupledModel`) on a LayeredGround;
    speed c [m/s] in (0, 1000]; distances: offsets y [m] > 0 of the receivers (number or 1D);
    roughness: :class:`railvib.RoughnessSpectrum`. realisations: roughness realisations
    (integer >= 1), each with its own phases; seed: for numpy's SeedSequence (a fresh one if
    None; the one used is returned). sample_rate [Hz] > 2 x the upper edge of the last band
    (2.5 x, rounded up to 10 Hz, by default); duration [s] >= lead-in + passby of the axles +
    the waves' travel time to the farthest receiver (2 lead-ins + the passby by default).
    bands: as in :func:`railvib.prediction.spectra.predict` (1-250 Hz by default): the records
    carry their content. threads: cores for the rail receptances and the ground.
    Returns a :class:`Passby` (and a dict of timings [s] with ``return_timing=True``).
    """
    timing = {}
    start = clock.perf_counter()
    # the record's cutoffs scale with 1/y of the nearest receiver: not on the centreline
    c, y, bands, ground = _checked_case(model, speed, distances, roughness, bands, centreline=False)
    count = _positive_integer("realisations", realisations)
    tg = model.track_ground
    if model.train.length <= 0:
        raise ValueError("the train must have a length (the passby time of the band levels)")
    v0 = finite_number("reference_velocity [m/s]", reference_velocity, minimum=0.0, minimum_inclusive=False)
    threads = available_cores() if threads is None else _positive_integer("threads", threads)
    settings = _Settings(FREQUENCIES_PER_BAND, QUADRATURE_POINTS, FORCE_POINTS_PER_DECADE, GROUND_TOLERANCE, threads)
    sequence = np.random.SeedSequence(seed)

    # --- the record: lead-in, duration, sample rate, FFT grid
    slow = _slowest_wave_speed(ground)
    positions = model.axle_positions
    loads = np.asarray(model.train.static_axle_loads, dtype=float)
    y_min, y_max = float(y.min()), float(y.max())
    travel = y_max / slow
    lead_in = SETTLING_TIME_CONSTANTS * RUNNING_RMS_TIME_CONSTANT + travel
    axles = float(positions.max() - positions.min()) / c
    shortest = lead_in + axles + travel
    if duration is None:
        duration = 2.0 * lead_in + axles
    else:
        duration = finite_number("duration [s]", duration, minimum=shortest)
    f_lo, f_hi = float(bands.lower_edges[0]), float(bands.upper_edges[-1])
    fs = _sample_rate(sample_rate, f_hi)
    n = _fast_length(int(np.ceil(duration * fs)))
    df = fs / n
    t0 = -float(positions.max()) / c - lead_in
    # f_j = j df for every bin whose cell [f_j - df/2, f_j + df/2] reaches into the bands
    bins = np.arange(int(np.floor(f_lo / df + 0.5)), int(np.ceil(f_hi / df - 0.5)) + 1)
    f = bins * df

    # --- coarse frequencies: the spectral model's, refined for the phase across the track
    observation = _observation_frequencies(bands, FREQUENCIES_PER_BAND, y_max, ground)
    coarse = _coarse_frequencies(observation, PHASE_STEP * slow / (TWO_PI * y_max), 10.0 ** (0.1 / PER_BAND) - 1.0)
    reach = lambda freq: np.hypot(TWO_PI * freq / slow, DECAY / y_min)          # |beta*| range at freq
    # coarse point k serves the fine bins in [coarse[k-2], coarse[k+1]]: its nodes reach
    # their |beta*| at the same slowness, beta* coarse[k] / f_j
    low = coarse[np.maximum(np.arange(coarse.size) - 2, 0)]
    uppers = reach(low) * coarse / low
    node_sets = [_wavenumber_nodes(TWO_PI * fc, slow, y_min, y_max, u) for fc, u in zip(coarse, uppers)]

    # --- the ground at the coarse frequencies (nodes, then the quasi-static beta* = 2 pi f / c)
    t1 = clock.perf_counter()

    def evaluate(k):
        nodes = node_sets[k]
        U, transfer = _ground_displacement(tg, np.concatenate([nodes, [TWO_PI * coarse[k] / c]]), y, coarse[k],
                                           GROUND_TOLERANCE, with_transfer=True)
        return U, tuple(track_waves.waves_at(tg, coarse[k], nodes, transfer[:-1]))

    if threads > 1:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            evaluated = list(pool.map(evaluate, range(coarse.size)))
    else:
        evaluated = [evaluate(k) for k in range(coarse.size)]
    grounds = [U for U, _ in evaluated]
    # the track-ground waves narrower than these nodes resolve (the slab's near 84-88 Hz):
    # nodes more than UNRESOLVED half-widths apart
    _warn_unresolved_waves([(coarse[k], wave) for k, (_, waves) in enumerate(evaluated) for wave in waves
                            if wave.spacing > UNRESOLVED * wave.width], bands)
    timing["ground"] = clock.perf_counter() - t1
    timing["ground_evaluations"] = int(sum(s.size + 1 for s in node_sets))

    # --- quasi-static: the spectral model's u_qs (its coarse frequencies, cubic in ln f)
    which = np.searchsorted(coarse, observation)
    u_qs = np.array([grounds[k][-1] for k in which]) / c                       # (n_obs, n_y)
    first, weights = _lagrange_stencils(np.log(observation), np.log(f))
    phases = np.exp(1j * TWO_PI * f[:, None] * positions[None, :] / c)          # phi_l(f_j) (n_f, M)
    static = phases @ loads
    quasi = np.stack([_interpolated(first, weights, u_qs[:, iy]) for iy in range(y.size)]) * static  # (n_y, n_f)

    # --- the harmonics m (Omega_m = 2 pi m df) every bin's window reaches, their forces
    d_beta = TWO_PI * df / c
    window = np.floor(reach(f) / d_beta).astype(int)                            # |i| <= window_j
    m_lo, m_hi = int((bins - window).min()), int((bins + window).max())
    m = np.arange(m_lo, m_hi + 1)
    n_m = np.abs(m) * df / c                                                    # n = |beta| / 2 pi
    n_lo, n_hi = roughness.wavenumber_range
    live = (m != 0) & (n_m >= n_lo) & (n_m <= n_hi)
    amplitude = np.zeros(m.size)
    amplitude[live] = np.sqrt(roughness.two_sided_psd(n_m[live]) * df / c)     # |b_m| = sqrt(P_z dn)
    live &= amplitude > 0
    omega = TWO_PI * m[live] * df
    # where an undamped track-ground wave meets the moving-load lines w_R jumps in Omega: the
    # waves at the coarse frequencies and beyond them, wherever their crossings can meet the
    # lines of these harmonics (railvib.prediction.undamped_crossings), as the prediction does
    t1 = clock.perf_counter()
    with progress.task("undamped waves", unit="frequencies") as shown:
        def run(work, frequencies):
            shown.update(shown.done, (shown.total or 0) + len(frequencies))
            return _in_threads(lambda i: work(frequencies[i]), len(frequencies), threads, shown)
        observed = [undamped_crossings.WaveObservation(float(fc), waves) for fc, (_, waves) in zip(coarse, evaluated)]
        waves = undamped_crossings.searched_waves(tg, c, slow, observed, (np.abs(omega).min() / TWO_PI,
                                                                          np.abs(omega).max() / TWO_PI),
                                                  QUADRATURE_POINTS, GROUND_TOLERANCE, run)
    crossings = undamped_crossings.crossing_excitations(waves, c)
    timing["wave_search"] = clock.perf_counter() - t1
    t1 = clock.perf_counter()
    table_frequency, table, breaks = _rail_receptance_table(model, omega, c, settings, crossings)
    timing["rail_receptances"] = clock.perf_counter() - t1
    t1 = clock.perf_counter()
    forces = np.zeros((m.size, positions.size), dtype=complex)
    with one_blas_thread():   # the wheel-rail solves of a long train go through numpy's LAPACK
        forces[live] = model.reduced_forces(omega, c, table_frequency, table, breaks)  # Q_l(Omega_m)
    timing["forces"] = clock.perf_counter() - t1
    ground_table_cache.save()

    # --- the phases of each realisation: b_m = |b_m| exp(i phi_m), b_-m = conj(b_m)
    rng = np.random.default_rng(sequence)
    top = max(abs(m_lo), abs(m_hi))
    phi = rng.uniform(0.0, TWO_PI, size=(count, top + 1))
    b = amplitude[None, :] * np.exp(1j * np.sign(m)[None, :] * phi[:, np.abs(m)])    # (R, n_m)
    # G[m, l, r] = b_r(m) Q_l(Omega_m), the roughness-force spectra of the axles
    forcing = (forces[:, :, None] * b.T[:, None, :]).reshape(m.size, -1)        # (n_m, M R)

    # --- (2) bin by bin: U on the window interpolated from the coarse ground
    def _synthesise_group(k):
        group = np.flatnonzero(interval == k)
        U = _window_ground(coarse, node_sets, grounds, k, f[group], window[group], d_beta)
        # the bins' windows, i = -window_j .. window_j around m = j, placed in one band matrix
        # over the harmonics they reach together: one product for the group and every realisation
        lo_m, hi_m = int((bins[group] - window[group]).min()), int((bins[group] + window[group]).max())
        band = np.zeros((group.size, y.size, hi_m - lo_m + 1), dtype=complex)
        start_row = 0
        for g, j in enumerate(group):
            half = U[start_row:start_row + window[j] + 1]                       # |i| = 0 .. window_j
            start_row += window[j] + 1
            offset = bins[j] - window[j] - lo_m
            band[g, :, offset:offset + 2 * window[j] + 1] = np.concatenate([half[:0:-1], half]).T
        summed = (band.reshape(-1, band.shape[-1]) @ forcing[lo_m - m_lo:hi_m + 1 - m_lo])
        summed = summed.reshape(group.size, y.size, positions.size, count)
        dynamic[group] = np.einsum("gl,gylr->gyr", phases[group], summed) / c

    t1 = clock.perf_counter()
    dynamic = np.zeros((f.size, y.size, count), dtype=complex)
    interval = np.clip(np.searchsorted(coarse, f, side="right") - 1, 0, coarse.size - 2)
    with one_blas_thread():         # and the groups on the cores (disjoint bins; numpy frees the GIL)
        if threads > 1:
            with ThreadPoolExecutor(max_workers=threads) as pool:
                list(pool.map(_synthesise_group, np.unique(interval)))
        else:
            for k in np.unique(interval):
                _synthesise_group(k)
    timing["synthesis"] = clock.perf_counter() - t1

    # --- (1) to time: displacement, velocity, acceleration
    t1 = clock.perf_counter()
    shift = np.exp(1j * TWO_PI * f * t0)
    total = dynamic.transpose(2, 1, 0) + quasi[None]                            # (R, n_y, n_f)

    def record(spectrum, power):
        full = np.zeros(spectrum.shape[:-1] + (n // 2 + 1,), dtype=complex)
        full[..., bins] = spectrum * (1j * TWO_PI * f) ** power * shift
        return fs * np.fft.irfft(full, n=n, axis=-1)

    records = [record(total, p) for p in range(3)] + [record(quasi, p) for p in range(3)]
    timing["records"] = clock.perf_counter() - t1
    timing["total"] = clock.perf_counter() - start
    result = Passby(time=t0 + np.arange(n) / fs, displacement=records[0], velocity=records[1],
                    acceleration=records[2], displacement_quasistatic=records[3], velocity_quasistatic=records[4],
                    acceleration_quasistatic=records[5], sample_rate=fs, speed=c, distances=y, lead_in=lead_in,
                    duration=n / fs, bands=bands, frequency_range=(f_lo, f_hi), seed=sequence.entropy,
                    passby_time=model.train.passby_time(c), reference_velocity=v0,
                    settings={"phase_step": PHASE_STEP, "coarse_frequencies": int(coarse.size),
                              "harmonics": int(live.sum()), "frequency_step": df})
    return (result, timing) if return_timing else result
