"""Ground vibration spectra at fixed points beside the track (paper Section 4, Eq. 24-35).

For a unit roughness harmonic ``exp(i beta x)`` at ``Omega = c beta`` the axles carry the
forces ``P_l(Omega)`` (paper Eq. 22, :mod:`railvib.vehicle.train_model`). Transforming the moving-frame
response (Eq. 23) in time at the fixed point (x = 0, y) gives (docs/model.md, section 10)

    S(f; Omega) = (1/c) U(beta*, y, 2 pi f) sum_l P_l(Omega) exp(-i beta* a_l),
    beta* = (Omega - 2 pi f) / c,    U = T_G H,

so the ground is needed only at the observation frequency. The passby energy spectrum of
the displacement [m^2/Hz^2] is (Eq. 33)

    P_w(f) = int |S(f; Omega)|^2 P_z(Omega / (2 pi c)) dn  +  |S_qs(f)|^2,

the integral over both signs of Omega (the paper's sum over k >= 1 of the two terms
``Omega_k`` and ``-Omega_k`` times ``P_z(beta_k) Delta beta / 2 pi``), P_z the TWO-sided
roughness PSD per cycle/m (``RoughnessSpectrum.two_sided_psd``, one-sided G_n = 2 P_z); the
quasi-static part S_qs is S with Omega = 0 and P_l = the static axle loads. Velocity and
acceleration multiply by (2 pi f)^2 and (2 pi f)^4 (Eq. 34-35). A band level over the passby
time T is ``10 lg(2 int_band (2 pi f)^2 P_w df / (T v0^2))`` (the factor 2 counts f < 0;
P_w is even in f); the exposure level uses T0 = 1 s instead of T.

How the integral is evaluated (all choices automatic, each checked by refinement in
``tests/test_spectra.py``):

1. Observation forces. With P the wheel-rail forces of the roughness harmonic (paper Eq. 22,
   P = -C^-1 z, z_k = exp(i beta a_k)), ``sum_l P_l exp(-i beta* a_l) = sum_k Q~_k exp(i 2 pi
   f a_k / c)`` with ``Q~ = -conj(e*) o C^-T e*``, e*_l = exp(-i beta* a_l)
   (:meth:`TrainModel.observation_forces`): every phase along the train that turns fast with
   the observation frequency f is in the array factor exp(i 2 pi f a_k / c), applied exactly,
   and Q~ varies with f only through C(Omega) and the ground. (The reduced forces Q = P
   exp(-i beta a) keep, in their coupling terms, exp(i Omega (a_k - a_l) / c), which turns
   once per c / |a_k - a_l| Hz: 1.3 Hz at 25 m/s across a Mk 3. On the slab, whose waves carry
   the coupling 16-19 m, D interpolated from 8 points per band was 0.2 dB off at 50 Hz, 5 m.)
   The rail receptances at the distinct axle distances come from ONE table on a logarithmic
   grid of positive excitation frequencies (``force_points_per_decade``; negative Omega by
   conjugation), interpolated cubic in ln f; that table is the only call on the moving-load
   engine. C(Omega) is inverted on the table's rows cut in four, and C^-T interpolated from
   those inverses at every node (:mod:`railvib.vehicle.observation_forces`; within 8e-4 dB
   of solving C at every node, at a fraction of the cost); the phases e* exact. Where a
   track-ground wave is undamped (it crosses the real wavenumber axis at f_u, +-beta_u: a
   real zero of K_R), the moving-load lines meet it at Omega*/2pi = |f_u +- c beta_u / 2pi|
   and w_R jumps there (by the pole's wave; on either side it is analytic): the table is cut
   at each such crossing, with a row just either side of it, and every stencil takes its rows
   from its own piece (:mod:`railvib.prediction.undamped_crossings`). Interpolated across the
   jump, the slab's 63 Hz band at 60 m/s, 10 m, moved by 0.43 dB with where the
   table's rows fell. The crossings are those of the waves the observation frequencies
   follow and of those found beyond them, wherever their crossings can meet the table's
   range of |Omega| (:func:`railvib.prediction.undamped_crossings.searched_waves`): asked
   for 1-63 Hz, the slab at 60 m/s has its jumps at 70.4 and 103.0 Hz from the wave
   undamped at 86.70 Hz, which no observation frequency sees (unseen, the jumps were
   interpolated across: the 63 Hz band at 10 m was up to 0.25 dB off the same band of a
   1-100 Hz request, 0.13 at the default 40 rows per decade, as the rows fell; now within
   0.01 dB).
2. Quadrature in beta* per observation frequency (dn = d beta* / 2 pi): the two-point
   Gauss-Legendre rule on cells, so that the node spacing is about ``k_s /
   quadrature_points`` for ``|beta*| <= 2 k_s`` (k_s = 2 pi f / c_s, c_s the slowest
   Rayleigh speed of the ground: every propagating wave lies inside, and the damped Rayleigh
   peaks, of relative width ~ eta/2, get >= 3 nodes) and, beyond, about ``min(4 k_s /
   quadrature_points, 0.25 / y)`` out to ``2 k_s + 8 / y_min``, beyond which |U|^2 has
   decayed like exp(-2 |beta*| y) by more than e^-16. In that evanescent region the spacing
   follows the farthest receiver that still counts: at d = |beta*| - 2 k_s the receivers
   with y > 8/d are down by more than e^-16, so y = min(y_max, 8/d). Two Gauss points per
   cell (fourth order) rather than midpoints (second) for the same number of nodes: for a
   Mk 3 at 60 m/s at 5-20 m the levels at 48 points are within 0.06 dB of a 384-point
   reference, where midpoints were 0.21 dB off (40 Hz, 20 m: a guided-wave peak near
   beta* = 0 with ~4 nodes across its half-power width). P_z jumps to 0 at the ends of the
   roughness range: cells end there, and nodes outside are dropped, so Omega = 0 is never a
   node.
   Track-ground waves. A lightly damped track carries waves whose |U|^2 peaks are far
   narrower than that spacing (the slab: 0.005-0.07 rad/m wide at 44-90 Hz, nodes 0.08-0.15
   apart). They are the zeros of 1/T_G, found at every observation frequency from its samples
   at the nodes and refined (:mod:`railvib.prediction.track_waves`); each one narrower than
   NARROW node spacings gets cells graded towards it on which the Gauss points are taken in
   theta, beta* = a + |d| tan(theta), exact for its Lorentzian peak. Where the forces jump
   (Omega = +-Omega*, item 1) cells end too, at beta* = (+-Omega* - omega) / c: the rule is
   fourth order on smooth cells only (the slab at 60 m/s, 63 Hz, 10 m: 0.108 dB off 4 x the
   nodes and frequencies without those edges, 0.076 with them). Where none is narrow
   the rule is the ordinary one, node for node (the ballasted tracks of the paper have only
   marginal ones, 1.8-2 spacings wide, e.g. at 65-90 Hz under the heavier track).
3. Observation frequencies: the smooth ground and force factors
   ``D_lm = (1/2pi) int |U|^2 Q~_l Q~_m^* P_z d beta* / c^2`` and the quasi-static |U|^2 are
   computed at ``frequencies_per_band`` log-spaced points per band (twice as many where the
   ground's waves beat at the farthest receiver, :func:`_observation_frequencies`; one more
   beyond each end, for D only) and
   interpolated, cubic in ln f: D as its coherent part q q^H (q the dominant eigenvector,
   scaled) plus the rest R (:func:`_coherent_part` says why), the quasi-static part as the
   complex U. The contribution of a narrow wave to D goes as 1/|d(f)|: where |d| changes by
   more than WIDTH_CHANGE (in ln) between two observation frequencies, or changes sign, the
   interval is split (:func:`_followed_frequencies`, up to FOLLOW_ROUNDS times, to
   SMALLEST_INTERVAL). Near and above the Rayleigh speed the quasi-static U is also taken at
   the midpoints (its phase turns with f in the Mach cone). The fast array factor
   ``exp(i 2 pi f (a_l - a_m)/c)`` is applied exactly on a fine grid of spacing
   ``c / (16 x axle span)`` before the band integration (trapezoid with the edges inserted).
4. The error estimate per band (``Prediction.level_error``): a third of the change of the
   band level when the factors are interpolated through every other observation frequency
   only, plus a third of its change when the forces read every other row of the
   rail-receptance table (each piece's end rows kept), at least ERROR_FLOOR (the accuracy
   the defaults are validated to, which covers what those differences cannot see); inf
   where a track-ground wave crosses the real axis in the band (its energy is then
   unbounded in the model: UndampedWaveWarning, docs/model.md, section 11).
"""

from __future__ import annotations

import warnings
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Optional, Protocol, Union, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .. import _core, progress
from ..ground import table_cache as ground_table_cache
from ..axle_distances import distinct_axle_distances
from ..lagrange import lagrange_weights
from ..checks import finite_array, finite_number
from ..cores import available_cores, one_blas_thread
from ..memory import without_huge_page_advice
from ..phasors import unit_phasors
from ..conventions import REFERENCE_VELOCITY, TWO_PI
from ..ground.layered_ground import LayeredGround
from ..ground.under_track import MAXIMUM_SPEED
from ..roughness.spectrum import RoughnessSpectrum
from ..third_octave_bands import BandsLike, ThirdOctaveBands, as_bands, decibels, integrate_bands
from ..track.critical_speed import CriticalSpeedWarning, critical_speed_or_none, speed_warning
from . import track_waves, undamped_crossings
from .input_checks import roughness_coverage, warn_incomplete_coverage, warn_receivers_on_track

@runtime_checkable
class CoupledModel(Protocol):
    """What the prediction needs of a coupled train-track-ground model (:class:`railvib.TrainModel`).

    train: the :class:`railvib.Train`; track_ground: the :class:`railvib.TrackGround`;
    axle_positions a_l [m] at t = 0, leading first; rail_receptance_table: w_R at the distinct
    axle distances per positive excitation frequency; reduced_forces: the wheel-rail forces
    with the roughness phase along the train taken out (paper Eq. 22); observation_force_rule:
    the forces as the ground at a fixed point sees them, for evaluating them at many nodes.
    """

    train: object
    track_ground: object

    @property

    def axle_positions(self) -> np.ndarray: ...


    def rail_receptance_table(self, positive_frequency, speed, threads: int = 1) -> np.ndarray: ...


    def reduced_forces(self, omega, speed, table_frequency, table_values, table_breaks=()) -> np.ndarray: ...


    def observation_force_rule(self, speed, table_frequency, table_values, table_breaks=(), coarser_rows=None): ...


#: Band centres the prediction can compute [Hz] (IEC 61260-1 base-10): 1 to 250 Hz.
FREQUENCY_RANGE = (1.0, 250.0)
#: The bands of a prediction when none are given, in the API and in a scenario alike [Hz]:
#: 1-80 Hz, the range of the paper's Figs. 13-18 (ground vibration above 80 Hz is rarely
#: asked for, and the bands above cost the most).
DEFAULT_BANDS = (1.0, 80.0)
#: Reference time of the exposure level [s].
REFERENCE_TIME = 1.0
#: Defaults of the discretisation (module docstring); converged to < 0.1 dB in the tests.
FREQUENCIES_PER_BAND = 4
QUADRATURE_POINTS = 48
FORCE_POINTS_PER_DECADE = 40
GROUND_TOLERANCE = 1e-4
#: exp(-2 |beta*| y) beyond 2 k_s + DECAY / y_min is below e^-16 (1e-7 of its value at 2 k_s).
#: DECAY = 12 (e^-24) moved no band level by more than 0.025 dB (Mk 3, 25 and 60 m/s, 5-20 m),
#: which is the change of the cell layout, the quadrature's own discretisation error.
DECAY = 8.0
#: The nearest receiver distance [m] the beta* cutoff 2 k_s + DECAY / y_min takes. Within the
#: track's footprint, and on the centreline, |U|^2 does not decay like exp(-2 |beta*| y) but
#: algebraically: as |beta*|^-10 beneath the heavier track on the Table 2 ground (the rails'
#: bending, |T_G|^2 ~ beta^-8, times the strip load's |H|^2 ~ beta^-2), down by ~90 dB at
#: 13 rad/m and ~130 dB at 36 rad/m from its value at beta* = 0. 0.25 m puts the cutoff at
#: 2 k_s + 32 rad/m; the y = 0 levels moved by less than 0.01 dB with 0.125 m (64 rad/m).
#: Receivers beyond 0.25 m keep their own cutoff.
MIN_DECAY_DISTANCE = 0.25
#: Points per period of the fastest array-factor phase exp(i 2 pi f span / c).
PHASE_POINTS = 16
#: Fine points per coarse interval at least: the band integrals follow the interpolated
#: factors between coarse points (at 60 m/s, 5 m, the quasi-static |U|^2 falls 30 dB and
#: rises again within the 2 Hz band; with the array-factor points alone, 0.2 Hz apart, that
#: band was 1 dB high).
SUBDIVISIONS = 8
#: Quadrature nodes per call on the forces (observation frequencies in groups of about this
#: many): a long train's forces are one matrix product per stencil of its inverse table over
#: the call's nodes (vehicle.observation_forces), and the more nodes share a stencil the fewer
#: and larger the products (4090 nodes of 10 observation frequencies of a 10-coach train: 146
#: stencils, ~28 nodes a product); ~45k nodes make ~11 groups to share among the threads.
FORCE_NODES = 4096

CONVENTIONS = ("exp(+i omega t); f~(beta) = int f(x) exp(-i beta x) dx; z down; train in +x, axle l at "
               "x = a_l + c t, receivers at x = 0; P_z two-sided roughness PSD per cycle/m (G_n = 2 P_z); "
               "P_w passby energy spectrum [m^2/Hz^2] even in f; band level "
               "10 lg(2 int_band (2 pi f)^2 P_w df / (T v0^2)) dB re v0; exposure level with T0 = 1 s")


@dataclass(frozen=True)
class Prediction:
    """Vertical ground vibration at fixed points beside the track for one passby.

    band_centres [Hz] (exact, 10^(k/10)) and band_nominal [Hz] (n_bands,); level_total,
    level_quasistatic, level_dynamic: velocity levels [dB re reference_velocity] averaged over
    passby_time [s], (n_receivers, n_bands); exposure_total, exposure_quasistatic,
    exposure_dynamic: the same energies over reference_time = 1 s (independent of T).
    frequency [Hz] (n_frequency,) and displacement_total, displacement_quasistatic,
    displacement_dynamic: the passby energy spectra P_w [m^2/Hz^2] (n_receivers, n_frequency)
    (paper Eq. 33; velocity and acceleration spectra as properties, Eq. 34-35).
    speed [m/s], distances [m] (the receivers' offsets y from the track centreline, at x = 0),
    roughness, train, track, ground: the inputs; settings: the discretisation used;
    conventions: how to read the numbers. roughness_coverage (n_bands,): the fraction (0 to 1)
    of each band's wavelength range c/f_upper .. c/f_lower that the roughness spectrum covers
    (below 1 the band's dynamic part is incomplete; at 0 it has none:
    :mod:`railvib.prediction.input_checks`).
    critical_speed: the track's :class:`railvib.CriticalSpeed` (None where undefined;
    docs/model.md, section 12).
    regime: the speed against the ground's slowest wave speeds, "subcritical", "near the
    Rayleigh speed" or "supercritical" (:func:`speed_regime`), with slowest_wave_speed (the
    slowest Rayleigh speed) and slowest_shear_speed [m/s] compared.
    level_error (n_receivers, n_bands): the estimated discretisation error of level_total and
    exposure_total [dB] (from the interpolation between observation frequencies and in the
    rail-receptance table; inf in a band whose energy is unbounded in the model: see
    undamped_waves).
    undamped_waves: (frequency [Hz], wavenumber [rad/m]) of each track-ground wave found to
    cross the real wavenumber axis: in a band (:class:`railvib.UndampedWaveWarning`, its
    level_error inf) or beyond the bands, where the rail-receptance table's excitation
    frequencies meet it (the table is cut there: railvib.prediction.undamped_crossings).
    """

    band_centres: np.ndarray
    band_nominal: np.ndarray
    level_total: np.ndarray
    level_quasistatic: np.ndarray
    level_dynamic: np.ndarray
    exposure_total: np.ndarray
    exposure_quasistatic: np.ndarray
    exposure_dynamic: np.ndarray
    passby_time: float
    reference_velocity: float
    frequency: np.ndarray
    displacement_total: np.ndarray
    displacement_quasistatic: np.ndarray
    displacement_dynamic: np.ndarray
    speed: float
    distances: np.ndarray
    roughness: RoughnessSpectrum = field(repr=False)
    train: object = field(repr=False)
    track: object = field(repr=False)
    ground: object = field(repr=False)
    settings: dict = field(default_factory=dict)
    reference_time: float = REFERENCE_TIME
    conventions: str = CONVENTIONS
    roughness_coverage: Optional[np.ndarray] = None
    critical_speed: object = field(default=None, repr=False)
    regime: str = ""
    slowest_wave_speed: float = float("nan")
    slowest_shear_speed: float = float("nan")
    level_error: Optional[np.ndarray] = None
    undamped_waves: tuple = ()

    @property
    def speed_regime(self) -> SpeedRegime:
        """The regime with the speeds compared (:class:`SpeedRegime`; ``describe()`` says it)."""
        return SpeedRegime(self.regime, self.speed, self.slowest_wave_speed, self.slowest_shear_speed)

    @property
    def velocity_total(self) -> np.ndarray:
        """(2 pi f)^2 P_w [(m/s)^2/Hz^2] (paper Eq. 34): the two-sided energy spectral density of
        the velocity over the whole passby (even in f; a band's energy is twice its integral over
        the band's positive frequencies). velocity_psd_total is the one-sided PSD over T."""
        return (TWO_PI * self.frequency) ** 2 * self.displacement_total

    @property
    def velocity_quasistatic(self) -> np.ndarray:
        return (TWO_PI * self.frequency) ** 2 * self.displacement_quasistatic

    @property
    def velocity_dynamic(self) -> np.ndarray:
        return (TWO_PI * self.frequency) ** 2 * self.displacement_dynamic

    @property
    def velocity_psd_total(self) -> np.ndarray:
        """The one-sided PSD of the velocity over the passby time T, 2 (2 pi f)^2 P_w / T
        [(m/s)^2/Hz]: its integral over a band is the band's mean-square velocity, so
        10 lg(int_band / v0^2) is the band level (velocity_total is two-sided and per passby)."""
        return 2.0 * self.velocity_total / self.passby_time

    @property
    def velocity_psd_quasistatic(self) -> np.ndarray:
        return 2.0 * self.velocity_quasistatic / self.passby_time

    @property
    def velocity_psd_dynamic(self) -> np.ndarray:
        return 2.0 * self.velocity_dynamic / self.passby_time

    @property
    def acceleration_total(self) -> np.ndarray:
        """(2 pi f)^4 P_w [(m/s^2)^2/Hz^2] (paper Eq. 35)."""
        return (TWO_PI * self.frequency) ** 4 * self.displacement_total

    def levels(self, bands: BandsLike, part: str = "total", passby_time: Optional[float] = None) -> np.ndarray:
        """Velocity levels [dB re reference_velocity] in other bands (inside the computed
        frequency range, else ValueError naming ``bands``); part: "total", "quasistatic" or
        "dynamic"; passby_time [s] (this prediction's by default)."""
        spectra = {"total": self.displacement_total, "quasistatic": self.displacement_quasistatic,
                   "dynamic": self.displacement_dynamic}
        if part not in spectra:
            raise ValueError(f"part must be 'total', 'quasistatic' or 'dynamic', got {part!r}")
        time = self.passby_time if passby_time is None else finite_number(
            "passby_time [s]", passby_time, minimum=0.0, minimum_inclusive=False)
        energy = _band_energy(self.frequency, spectra[part], as_bands(bands))
        return decibels(energy / time, self.reference_velocity)


def _band_energy(frequency, displacement, bands) -> np.ndarray:
    """2 int_band (2 pi f)^2 P_w df [m^2/s], (n_receivers, n_bands)."""
    return 2.0 * integrate_bands(frequency, (TWO_PI * frequency) ** 2 * displacement, bands)


def _slowest_wave_speed(ground) -> float:
    speeds = [layer.rayleigh_wave_speed for layer in ground.layers]
    if ground.halfspace is not None:
        speeds.append(ground.halfspace.rayleigh_wave_speed)
    return float(min(speeds))


#: A speed below this fraction of the ground's slowest Rayleigh speed is "subcritical": the
#: moving axle loads hardly excite the ground's surface waves (docs/model.md, section 13).
SUBCRITICAL_FRACTION = 0.8
#: The regimes a Prediction states, slowest first.
REGIMES = ("subcritical", "near the Rayleigh speed", "supercritical")


@dataclass(frozen=True)
class SpeedRegime:
    """A train speed against the ground's slowest wave speeds (docs/model.md, section 13).

    regime: "subcritical" (speed < SUBCRITICAL_FRACTION x rayleigh_speed), "near the
    Rayleigh speed" (up to the slowest shear speed) or "supercritical" (above it: the loads
    outrun the slowest shear and surface waves, which trail them in Mach cones);
    speed, rayleigh_speed (the slowest Rayleigh speed of any layer or the half-space),
    shear_speed (the slowest shear speed) [m/s]."""

    regime: str
    speed: float
    rayleigh_speed: float
    shear_speed: float

    def describe(self) -> str:
        """One sentence: the regime and the speeds compared."""
        compared = (f"speed {self.speed:g} m/s against the ground's slowest Rayleigh speed "
                    f"{self.rayleigh_speed:.1f} m/s and slowest shear speed {self.shear_speed:.1f} m/s")
        if self.regime == "subcritical":
            return f"subcritical: {compared}"
        if self.regime == "near the Rayleigh speed":
            return (f"near the Rayleigh speed ({self.speed / self.rayleigh_speed:.2f} of it): {compared}; the "
                    "moving loads excite the ground's surface waves strongly (the critical speed of the track)")
        return (f"supercritical ({self.speed / self.shear_speed:.2f} x the slowest shear speed): {compared}; the "
                "loads outrun the ground's slowest waves, which trail them in Mach cones")


def speed_regime(ground, speed) -> SpeedRegime:
    """The regime of ``speed`` [m/s] on a :class:`railvib.LayeredGround` (:class:`SpeedRegime`)."""
    if not isinstance(ground, LayeredGround):
        raise ValueError(f"ground must be a railvib.LayeredGround, got {type(ground).__name__}")
    c = finite_number("speed [m/s]", speed, minimum=0.0)
    materials = list(ground.layers) + ([ground.halfspace] if ground.halfspace is not None else [])
    rayleigh = float(min(m.rayleigh_wave_speed for m in materials))
    shear = float(min(m.s_wave_speed for m in materials))
    if c < SUBCRITICAL_FRACTION * rayleigh:
        regime = REGIMES[0]
    elif c <= shear:
        regime = REGIMES[1]
    else:
        regime = REGIMES[2]
    return SpeedRegime(regime=regime, speed=c, rayleigh_speed=rayleigh, shear_speed=shear)


def _cell_edges(lower: float, upper: float, width: float) -> np.ndarray:
    """Edges of equal cells of width <= ``width`` on [lower, upper]."""
    count = max(1, int(np.ceil((upper - lower) / width - 1e-9)))
    return np.linspace(lower, upper, count + 1)


def _observation_frequencies(bands, per: int, y_max: float, ground) -> np.ndarray:
    """The coarse observation frequencies [Hz]: ``per`` log-spaced per band, twice as many in
    the bands where the ground's waves beat at the farthest receiver within a band.

    At y the ground's waves, with phase speeds from the slowest Rayleigh speed c_slow to the
    largest P-wave speed c_fast, drift in phase by 2 pi f y (1/c_slow - 1/c_fast), so |U|^2
    and D oscillate in f with period 1 / (y (1/c_slow - 1/c_fast)): 4.1 Hz at 20 m on the
    Table 2 ground. Where a band is wider than that period (above 18 Hz at 20 m, 71 Hz at
    5 m), 4 per band left up to 0.74 dB (Mk 3, 83 m/s, 40 Hz, 20 m); with twice as many the
    levels at 25, 60 and 83 m/s, 5-20 m, 1-100 Hz are within 0.09 dB of 24 per band. (The
    largest shear speed in place of c_fast doubles fewer bands, 25 % faster, but left 0.15 dB.)
    The cost: a Mk 3 at 60 m/s to 20 m takes 25 % longer."""
    spread = 0.0  # a Winkler bed carries no waves
    if isinstance(ground, LayeredGround):
        materials = list(ground.layers) + ([ground.halfspace] if ground.halfspace is not None else [])
        spread = 1.0 / min(m.rayleigh_wave_speed for m in materials) - 1.0 / max(m.p_wave_speed for m in materials)
    edges = []
    for k, centre in zip(bands.indices, bands.centres):
        width = centre * (10.0 ** 0.05 - 10.0 ** -0.05)
        count = per * (2 if width * y_max * spread > 1.0 else 1)
        edges.append(10.0 ** ((int(k) - 0.5 + np.arange(count) / count) / 10.0))
    edges.append([10.0 ** ((int(bands.indices[-1]) + 0.5) / 10.0)])
    return np.concatenate(edges)


def _graded_edges(lower: float, upper: float, width_at) -> np.ndarray:
    """Edges of consecutive cells on [lower, upper], each as wide as ``width_at(d)`` at its
    start d (distance from lower); the last one ends at upper."""
    edges = [lower]
    while edges[-1] < upper:
        edges.append(edges[-1] + width_at(edges[-1] - lower))
    edges = np.array(edges)
    edges[-1] = upper
    if edges.size > 2 and edges[-1] - edges[-2] < 0.5 * (edges[-2] - edges[-3]):
        edges = np.delete(edges, -2)  # no sliver at the end
    return edges


#: The two-point Gauss-Legendre rule on [-1, 1]: nodes -+1/sqrt(3), weights 1.
GAUSS_2 = 1.0 / np.sqrt(3.0)


def _gauss_2(edges):
    """Nodes and weights of the two-point Gauss rule on each cell between consecutive edges."""
    centres, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
    nodes = np.stack([centres - GAUSS_2 * half, centres + GAUSS_2 * half], axis=1).ravel()
    return nodes, np.repeat(half, 2)


def _edges(omega: float, slow: float, y_min: float, y_max: float, points: int) -> np.ndarray:
    """Cell edges of the ordinary beta* rule on [0, 2 k_s + DECAY / y_min] [rad/m] (docstring 2):
    cells of width 2 k_s / points within 2 k_s, graded beyond."""
    k_s = omega / slow
    inner, outer = 2.0 * k_s, 2.0 * k_s + DECAY / y_min
    spacing = k_s / points
    return np.concatenate([_cell_edges(0.0, inner, 2.0 * spacing), _graded_edges(
        inner, outer, lambda d: 2.0 * min(4.0 * spacing, 0.25 / min(y_max, DECAY / max(d, 1e-300))))[1:]])


def _nodes(omega: float, speed: float, slow: float, y_min: float, y_max: float, points: int, breaks=(),
           waves=()):
    """beta* quadrature nodes and weights [rad/m] for one observation frequency (docstring 2):
    two Gauss points per cell, cells twice the node spacing. ``breaks``: |beta*| [rad/m] where
    the integrand jumps (the ends of the roughness range): cell edges there (and at -|beta*|).
    ``waves``: narrow track-ground waves (:class:`railvib.prediction.track_waves.TrackWave`):
    the ordinary cells within EXTENT cells of each are replaced by cells graded towards it, on
    which the two Gauss points are taken in theta, beta = a + |d| tan(theta) (exact for the
    wave's Lorentzian peak; :mod:`railvib.prediction.track_waves`)."""
    edges = _edges(omega, slow, y_min, y_max, points)
    outer = edges[-1]
    regions = []
    for wave in waves:
        a = wave.wavenumber
        if not 0.0 < a < outer:
            continue
        j = min(int(np.searchsorted(edges, a)) - 1, edges.size - 2)
        cell = edges[j + 1] - edges[j]
        graded = track_waves.graded_edges(wave, cell)
        regions.append((graded[0] - 0.5 * cell, graded[-1] + 0.5 * cell, graded, wave))
    if regions:
        drop = np.zeros(edges.size, dtype=bool)
        for lo, hi, _, _ in regions:
            drop |= (edges > lo) & (edges < hi)
        drop[[0, -1]] = False
        added = np.concatenate([g for _, _, g, _ in regions])
        edges = np.union1d(edges[~drop], added[(added > 0.0) & (added < outer)])
    for b in breaks:
        if 0.0 < b < outer and np.min(np.abs(edges - b)) > 1e-9 * omega / slow / points:
            edges = np.sort(np.append(edges, b))
    half, w_half = _gauss_2(edges)
    if regions:
        # cells inside a graded region take the mapped rule of the nearest wave in it
        lower, upper = edges[:-1], edges[1:]
        middle = 0.5 * (lower + upper)
        centre = np.full(middle.size, np.nan)
        width = np.zeros(middle.size)
        for lo, hi, graded, wave in regions:
            inside = (middle > graded[0]) & (middle < graded[-1])
            nearer = inside & (np.isnan(centre) | (np.abs(middle - wave.wavenumber) < np.abs(middle - centre)))
            centre[nearer] = wave.wavenumber
            width[nearer] = max(wave.width, 1e-12 * wave.wavenumber)
        mapped = np.flatnonzero(~np.isnan(centre))
        nodes, weights = track_waves.mapped_gauss_2(lower[mapped], upper[mapped], centre[mapped], width[mapped])
        half = half.reshape(-1, 2)
        w_half = w_half.reshape(-1, 2)
        half[mapped], w_half[mapped] = nodes, weights
        half, w_half = half.ravel(), w_half.ravel()
    # mirrored exactly: U(beta*) is even in beta* (track and ground are), so the ground is
    # computed once per |beta*|
    return np.concatenate([-half[::-1], half]), np.concatenate([w_half[::-1], w_half])


@dataclass(frozen=True)
class _Settings:
    frequencies_per_band: int
    quadrature_points: int
    force_points_per_decade: int
    ground_tolerance: float
    threads: int = 1


def _spectra(model, speed: float, offsets: np.ndarray, roughness: RoughnessSpectrum, bands: ThirdOctaveBands,
             settings: _Settings, slow: float):
    """The passby energy spectra on a fine frequency grid (module docstring).

    offsets y [m] (y = 0 allowed here, e.g. for a Winkler bed); returns frequency (n_f,),
    dynamic and quasi-static P_w (n_y, n_f) and a timing breakdown [s].
    """
    import time
    timing = {}
    tg = model.track_ground
    positions = model.axle_positions
    loads = np.asarray(model.train.static_axle_loads, dtype=float)
    c = speed
    y = np.atleast_1d(offsets).astype(float)
    positive = y[y > 0]
    # the cutoff in beta* follows the nearest receiver, but no nearer than MIN_DECAY_DISTANCE:
    # on the centreline exp(-2 |beta*| y) bounds nothing (see MIN_DECAY_DISTANCE)
    y_min = max(float(y.min()), MIN_DECAY_DISTANCE)
    y_max = float(positive.max()) if positive.size else 1.0
    n_lo, n_hi = roughness.wavenumber_range

    # coarse observation frequencies: log-spaced, covering every band's edges
    coarse = _observation_frequencies(bands, settings.frequencies_per_band, y_max, tg.ground)
    if coarse.size > 1:
        # one more point beyond each end, at the spacing there: the cubic stencils of the end
        # bands are then as centred as those inside (a band requested alone, or the last of a
        # set, was interpolated one-sidedly: the heavier track's 80 Hz band at 83 m/s, 10 m,
        # 0.109 dB off 16 per band when asked alone, 0.079 as the last of 1-80 Hz; now 0.052)
        coarse = np.concatenate([[coarse[0] ** 2 / coarse[1]], coarse, [coarse[-1] ** 2 / coarse[-2]]])
    ends = TWO_PI * c * np.array([n_lo, n_hi])

    def rule(f, waves=(), jumps=()):
        """The beta* nodes at f restricted to where P_z > 0: (beta*, weight, Omega). ``jumps``:
        excitation frequencies [Hz] > 0 where the forces jump (the crossings of undamped
        track-ground waves, :mod:`railvib.prediction.undamped_crossings`): cell edges there too."""
        omega = TWO_PI * f
        # P_z = 0 outside [n_lo, n_hi]: Omega = omega + c beta* = +-2 pi c n there, cell edges;
        # and the forces jump at Omega = +-2 pi F (the rule is fourth order on smooth cells only)
        ends_and_jumps = np.concatenate([ends, TWO_PI * np.asarray(jumps, dtype=float)])
        breaks = np.abs(np.concatenate([ends_and_jumps - omega, -ends_and_jumps - omega])) / c
        beta_star, weight = _nodes(omega, c, slow, y_min, y_max, settings.quadrature_points, breaks, waves)
        big_omega = omega + c * beta_star
        n = np.abs(big_omega) / (TWO_PI * c)
        keep = (n >= n_lo) & (n <= n_hi) & (big_omega != 0)
        return beta_star[keep], weight[keep], big_omega[keep]

    def observe(f):
        # 1. the ordinary nodes; U there and at the quasi-static beta* = -omega/c (the last row)
        beta_star, weight, big_omega = rule(f)
        U, transfer = _ground_displacement(tg, np.concatenate([beta_star, [TWO_PI * f / c]]), y, f,
                                           settings.ground_tolerance, with_transfer=True)
        u_qs = U[-1] / c                                    # the quasi-static S per axle load
        U, transfer = U[:-1], transfer[:-1]
        # 2. the track-ground waves, from 1/T_G at the nodes; narrow ones get graded cells
        waves = track_waves.waves_at(tg, f, np.abs(beta_star), transfer)
        narrow = [wave for wave in waves if wave.narrow]
        if narrow:
            old = beta_star
            beta_star, weight, big_omega = rule(f, narrow)
            U = reused(f, old, U, beta_star)
        return _Observation(float(f), beta_star, weight, big_omega, U, u_qs, tuple(waves))

    def reused(f, old, U, beta_star):
        """U at the nodes beta_star at f, taken from U at the nodes ``old`` where |beta*| is
        the same, computed where it is new."""
        old, magnitude = np.abs(old), np.abs(beta_star)
        order = np.argsort(old)
        at = np.clip(np.searchsorted(old[order], magnitude), 0, old.size - 1)
        known = old[order][at] == magnitude
        rows = np.empty((magnitude.size, y.size), dtype=complex)
        rows[known] = U[order][at[known]]
        if not np.all(known):
            rows[~known] = _ground_displacement(tg, magnitude[~known], y, f, settings.ground_tolerance)
        return rows

    def with_jumps(o, jumps):
        """The observation ``o`` on a rule with cell edges where the forces jump (``jumps``,
        excitation frequencies [Hz]): only the cells split there get new nodes."""
        beta_star, weight, big_omega = rule(o.frequency, [wave for wave in o.waves if wave.narrow], jumps)
        if np.array_equal(beta_star, o.beta_star):
            return o
        return _Observation(o.frequency, beta_star, weight, big_omega, reused(o.frequency, o.beta_star, o.U, beta_star),
                            o.u_qs, o.waves)

    # 1. per coarse frequency (independent frequencies: threads, the engine releases the GIL):
    # the nodes, the ground at them, the track-ground waves; then more frequencies where a
    # narrow wave changes faster than the coarse points can follow (_followed_frequencies)
    t0 = time.perf_counter()
    with progress.task("observation frequencies", total=int(coarse.size), unit="frequencies") as shown:
        found = _in_threads(lambda i: observe(coarse[i]), coarse.size, settings.threads, shown)
        observations = {o.frequency: o for o in found}
        for _ in range(FOLLOW_ROUNDS):
            added = _followed_frequencies(sorted(observations.values(), key=lambda o: o.frequency))
            if added.size == 0:
                break
            shown.update(shown.done, (shown.total or 0) + int(added.size))
            for o in _in_threads(lambda i: observe(added[i]), added.size, settings.threads, shown):
                observations[o.frequency] = o
        observations = sorted(observations.values(), key=lambda o: o.frequency)
        # the waves beyond the observation frequencies too, wherever their crossings can meet
        # the moving-load lines of the rail-receptance table's excitation frequencies (the
        # |Omega| of the nodes): railvib.prediction.undamped_crossings
        t1 = time.perf_counter()
        excitation = np.abs(np.concatenate([o.big_omega for o in observations])) / TWO_PI
        waves = observations
        if excitation.size:
            def run(work, frequencies):
                shown.update(shown.done, (shown.total or 0) + len(frequencies))
                return _in_threads(lambda i: work(frequencies[i]), len(frequencies), settings.threads, shown)
            waves = undamped_crossings.searched_waves(tg, c, slow, observations, (excitation.min(), excitation.max()),
                                                      settings.quadrature_points, settings.ground_tolerance, run)
        timing["wave_search"] = time.perf_counter() - t1
        timing["searched_frequencies"] = len(waves) - len(observations)
        # where an undamped track-ground wave meets the moving-load lines the forces jump in
        # Omega (the rail receptances do): cell edges at the beta* of each jump, found only
        # now that every frequency has been seen
        crossings = undamped_crossings.crossing_excitations(waves, c)
        jumps = [frequency for frequency, _ in crossings]
        if jumps:
            shown.update(shown.done, (shown.total or 0) + len(observations))
            observations = _in_threads(lambda i: with_jumps(observations[i], jumps), len(observations),
                                       settings.threads, shown)
    base = coarse
    coarse = np.array([o.frequency for o in observations])
    timing["ground"] = time.perf_counter() - t0 - timing["wave_search"]
    timing["observation_frequencies"] = int(coarse.size)
    all_omega = np.concatenate([o.big_omega for o in observations])

    # 2. one table of rail receptances at the distinct axle distances, cut where an undamped
    # track-ground wave meets the moving-load lines (w_R jumps there)
    t0 = time.perf_counter()
    if all_omega.size:
        table_frequency, table, table_breaks = _rail_receptance_table(model, all_omega, c, settings, crossings)
        # every other row of each piece (its end rows kept): the table's error estimate
        coarser = undamped_crossings.every_other_row(table_frequency, table_breaks)
    timing["rail_receptances"] = time.perf_counter() - t0
    timing["rail_receptance_frequencies"] = int(table_frequency.size) if all_omega.size else 0

    # 3. per coarse frequency: forces and D_lm
    n_axles = positions.size
    D = np.zeros((coarse.size, y.size, n_axles, n_axles), dtype=complex)
    u_qs = np.array([o.u_qs for o in observations]).reshape(coarse.size, y.size)
    # the quasi-static U without the two points beyond the ends: where it is evanescent it
    # falls like exp(-2 pi f y / c) (at 60 m/s, 10 m, by 40 dB across the 31.5 Hz band), and a
    # stencil reaching beyond the band spans more of that than the cubic follows (the 31.5 Hz
    # quasi-static level 0.7 dB off with them, 0.03 without)
    qs_frequency, u_qs = coarse[1:-1], u_qs[1:-1]
    # near and above the Rayleigh speed the quasi-static field radiates (the Mach cone): U at
    # beta* = omega / c turns its phase with f at y, and one ground evaluation (one |beta*|)
    # per frequency at the midpoints of the coarse intervals resolves it (mezher2016 at
    # 83 m/s, 20 m: the quasi-static 20 Hz band 0.2 dB off at the coarse points alone)
    if speed >= SUBCRITICAL_FRACTION * slow and qs_frequency.size > 1:
        middle = np.sqrt(qs_frequency[:-1] * qs_frequency[1:])
        with progress.task("quasi-static frequencies", total=int(middle.size), unit="frequencies") as shown:
            extra = _in_threads(lambda i: _ground_displacement(tg, np.array([TWO_PI * middle[i] / c]), y, middle[i],
                                                               settings.ground_tolerance)[0] / c,
                                middle.size, settings.threads, shown)
        merged_frequency = np.empty(qs_frequency.size + middle.size)
        merged_frequency[0::2], merged_frequency[1::2] = qs_frequency, middle
        qs_frequency = merged_frequency
        merged = np.empty((qs_frequency.size, y.size), dtype=complex)
        merged[0::2], merged[1::2] = u_qs, np.array(extra).reshape(middle.size, y.size)
        u_qs = merged
    # D with the forces read from every other row of the table too (its error estimate); the
    # observation frequencies are independent (threads: the engine and BLAS release the GIL),
    # taken in groups of about FORCE_NODES nodes (a long train's forces are matrix products
    # over the nodes that share a stencil of the inverse table: the more nodes a call has,
    # the fewer and larger the products)
    D_coarser = np.zeros_like(D)
    t0 = time.perf_counter()
    if all_omega.size:
        rule = model.observation_force_rule(c, table_frequency, table, table_breaks, coarser_rows=coarser)
    prepared = time.perf_counter() - t0
    groups = _frequency_groups([o.beta_star.size for o in observations], FORCE_NODES)

    def forces_at(g):
        group = [observations[i] for i in groups[g]]
        nodes = np.cumsum([0] + [o.beta_star.size for o in group])
        if nodes[-1] == 0:
            return 0.0, 0.0
        t0 = time.perf_counter()
        Q, Q_coarser = rule.at(np.concatenate([o.big_omega for o in group]),
                               np.concatenate([o.beta_star for o in group]))                  # (n, M) each
        t1 = time.perf_counter()
        for i, o, begin, end in zip(groups[g], group, nodes[:-1], nodes[1:]):
            if end == begin:
                continue
            psd = roughness.two_sided_psd(o.big_omega / (TWO_PI * c))
            w = o.weight * psd / (TWO_PI * c ** 2)                            # dn = d beta*/2pi
            amp = np.abs(o.U) ** 2 * w[:, None]                               # (n_nodes, n_y)
            # D_lm of every receiver in one batched product (BLAS)
            q, q_coarser = Q[begin:end], Q_coarser[begin:end]
            D[i] = np.matmul((q[None] * amp.T[:, :, None]).transpose(0, 2, 1), np.conj(q))
            D_coarser[i] = np.matmul((q_coarser[None] * amp.T[:, :, None]).transpose(0, 2, 1), np.conj(q_coarser))
        return t1 - t0, time.perf_counter() - t1

    with progress.task("wheel-rail forces", total=len(observations), unit="frequencies") as shown:
        spent = _in_threads(forces_at, len(groups), settings.threads, shown, units=[len(g) for g in groups])
    timing.update(forces=prepared + sum(t for t, _ in spent), quadrature=sum(t for _, t in spent))

    # 4. fine frequency grid with the exact array factor
    t0 = time.perf_counter()
    span = float(positions.max() - positions.min())
    # SUBDIVISIONS points in every coarse interval (the interpolated factors can vary sharply
    # there: the quasi-static |U|^2 passes through zero) and PHASE_POINTS per period of the
    # fastest array-factor phase
    fine = np.exp(np.linspace(np.log(base[0]), np.log(base[-1]), (base.size - 1) * SUBDIVISIONS + 1))
    fine = np.union1d(coarse, fine)
    # ... and in the intervals split to follow a wave (the factors vary fastest there)
    split = np.setdiff1d(coarse, base)
    if split.size:
        at = np.searchsorted(coarse, split)
        lower = np.log(coarse[np.concatenate([at - 1, at])])
        upper = np.log(coarse[np.concatenate([at, at + 1])])
        steps = np.linspace(0.0, 1.0, SUBDIVISIONS + 1)[1:-1]
        fine = np.union1d(fine, np.exp(lower[:, None] + (upper - lower)[:, None] * steps[None, :]).ravel())
    if span > 0:
        step = c / (PHASE_POINTS * span)
        fine = np.union1d(fine, np.arange(coarse[0], coarse[-1], step))
    phases = unit_phasors(TWO_PI * fine[:, None] * positions[None, :] / c)   # the exact array factor
    phase_qs = np.abs(phases @ loads) ** 2
    # the quadratic form phi^T R conj(phi) = Re sum_d r_d exp(i 2 pi f d / c), r_d the sum of
    # R_lm over the pairs at axle distance d = a_l - a_m: one term per distinct distance (13
    # for a Mk 3, about 250 for 10 coaches, where the pairs are 16 and 1600)
    distance, pair, representative = distinct_axle_distances(positions)
    order = np.argsort(pair.ravel(), kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(pair.ravel()[order]) != 0])

    def factors(D):
        """The coherent q (n_c, n_y, M) and the rest's sums r_d (n_c, n_y, n_d) of D (one coarse
        frequency at a time: for 30 coaches the whole rest is 80 MB)."""
        coherent = _coherent_part(D)
        sums = np.empty(D.shape[:2] + (starts.size,), dtype=complex)
        for i in range(D.shape[0]):
            rest = D[i] - coherent[i, :, :, None] * np.conj(coherent[i, :, None, :])
            sums[i] = np.add.reduceat(rest.reshape(rest.shape[0], -1)[:, order], starts, axis=-1)
        return coherent, sums

    coherent, rest = factors(D)
    x, xf, x_qs = np.log(coarse), np.log(fine), np.log(qs_frequency)
    dynamic, quasi = _interpolated_spectra(x, xf, phases, representative, phase_qs, coherent, rest, x_qs, u_qs)
    # the same through every other coarse frequency (the ends kept): the interpolation's error
    # estimate (predict: level_error)
    every_other = np.unique(np.append(np.arange(0, coarse.size, 2), coarse.size - 1))
    every_other_qs = np.unique(np.append(np.arange(0, qs_frequency.size, 2), qs_frequency.size - 1))
    if every_other.size >= 2:
        sparse = sum(_interpolated_spectra(x[every_other], xf, phases, representative, phase_qs, coherent[every_other],
                                           rest[every_other], x_qs[every_other_qs], u_qs[every_other_qs]))
    else:
        sparse = dynamic + quasi
    # the dynamic part from the table through every other row (predict: level_error)
    coherent, rest = factors(D_coarser)
    coarser_table = _interpolated_spectra(x, xf, phases, representative, phase_qs, coherent, rest, x_qs, u_qs)[0] + quasi
    timing["array_factor"] = time.perf_counter() - t0
    return _SpectraResult(fine, dynamic, quasi, timing, sparse, undamped_crossings.crossings(waves), coarser_table)


def _interpolated_spectra(x, xf, phases, pairs, phase_qs, coherent, rest, x_qs, u_qs):
    """Dynamic and quasi-static P_w (n_y, n_fine) on the fine grid ln f = xf from the factors at
    the coarse ln f = x (the quasi-static S at ln f = x_qs): cubic (4-point Lagrange) in ln f
    through the coarse points around each fine one, one set of weights per point; the array
    factor ``phases`` (n_fine, M) exact, and its lags exp(i 2 pi f d / c) at the distinct axle
    distances d, over which ``rest`` (n_c, n_y, n_d) is summed, as phi_l conj(phi_m) of the
    pair (l, m) of each d (``pairs``, (n_d, 2)): a product, not an exponential of an argument
    of up to 1e4 rad (170 ns each: 1.4 s of a 10-coach prediction); formed for one stencil's
    fine points at a time (for 30 coaches all of them at once, 20k points x 1061 lags, were
    370 MB and 5-6 s of memory traffic)."""
    first, weights = _lagrange_stencils(x, xf)
    first_qs, weights_qs = _lagrange_stencils(x_qs, xf)
    n_y = u_qs.shape[1]
    p = weights.shape[1]
    quasi = np.empty((n_y, xf.size))
    for iy in range(n_y):
        # U itself, not log |U|^2: U passes through zero where the quasi-static basin at y
        # changes sign (at 60 m/s, 5 m near 2 Hz |U|^2 falls 30 dB and rises again within a
        # band), which a log cannot follow and a smooth complex U can
        u = _interpolated(first_qs, weights_qs, u_qs[:, iy])
        quasi[iy] = np.abs(u) ** 2 * phase_qs
    # P_w = |sum_l q_l phi_l|^2 + phi^T R conj(phi), phi_l = exp(i 2 pi f a_l / c): q and R
    # interpolated, the phases exact. The fine points of one stencil share its p coarse rows:
    # sum_a w_a (sum_l phi_l q_l^(a)) and Re sum_a w_a (sum_d lag_d r_d^(a)) are, for all of
    # them, all receivers and all p rows at once, two matrix products (BLAS) of their phases
    # and lags against the rows' q (p n_y, M) and r (p n_y, n_d)
    coherent_sum = np.empty((xf.size, n_y), dtype=complex)
    forms = np.empty((xf.size, n_y))
    starts = np.flatnonzero(np.r_[True, np.diff(first) != 0])
    for begin, end in zip(starts, np.r_[starts[1:], xf.size]):
        rows = slice(first[begin], first[begin] + p)
        w = weights[begin:end, :, None]                                            # (n_g, p, 1)
        q = phases[begin:end] @ coherent[rows].reshape(p * n_y, -1).T              # (n_g, p n_y)
        lags = phases[begin:end, pairs[:, 0]] * np.conj(phases[begin:end, pairs[:, 1]])
        r = lags @ rest[rows].reshape(p * n_y, -1).T
        coherent_sum[begin:end] = np.sum(w * q.reshape(-1, p, n_y), axis=1)
        forms[begin:end] = np.sum(w * r.real.reshape(-1, p, n_y), axis=1)
    dynamic = (np.abs(coherent_sum) ** 2 + forms).T
    return dynamic.clip(min=0.0), quasi


@dataclass(frozen=True)
class _SpectraResult:
    """What :func:`_spectra` computes: the fine frequency grid [Hz], dynamic and quasi-static
    P_w (n_y, n_f) [m^2/Hz^2], a timing breakdown [s], the total P_w interpolated through
    every other coarse frequency (the error estimate), the undamped crossings (frequency
    [Hz], wavenumber [rad/m]) of track-ground waves and the total P_w with the forces read
    from every other row of the rail-receptance table (the table's error estimate)."""

    frequency: np.ndarray
    dynamic: np.ndarray
    quasi: np.ndarray
    timing: dict
    sparse: np.ndarray
    crossings: tuple
    coarser_table: np.ndarray


def _rail_receptance_frequencies(omega, settings: _Settings) -> np.ndarray:
    """The positive excitation frequencies [Hz] of the rail-receptance table: a logarithmic
    grid (``force_points_per_decade``) covering every |omega| [rad/s]."""
    f_lo = np.abs(omega).min() / TWO_PI
    f_hi = np.abs(omega).max() / TWO_PI
    count = max(2, int(np.ceil(np.log10(f_hi / f_lo) * settings.force_points_per_decade)) + 1)
    return np.geomspace(f_lo, f_hi, count) if f_hi > f_lo else np.array([f_lo, f_lo * 1.0001])


def _rail_receptance_table(model, omega, speed: float, settings: _Settings, crossings=()):
    """The rail receptances w_R at the distinct axle distances for the excitation frequencies
    ``omega`` [rad/s]: (table_frequency [Hz], table (n_table, n_distances), breaks [Hz]), the
    grid of :func:`_rail_receptance_frequencies` cut at the ``crossings`` [(frequency [Hz],
    half-width)] of undamped track-ground waves (:func:`railvib.prediction.undamped_crossings.
    bracketed_rows`), read by ``model.observation_force_rule`` or ``model.reduced_forces`` with
    those breaks. The prediction's and the passby's alike: the only call on the moving-load
    engine."""
    table_frequency, breaks = undamped_crossings.bracketed_rows(_rail_receptance_frequencies(omega, settings),
                                                                crossings)
    with progress.task("rail receptances", total=int(table_frequency.size), unit="frequencies") as shown, \
            _engine_progress(shown):
        table = model.rail_receptance_table(table_frequency, speed, threads=settings.threads)
    return table_frequency, table, breaks


def _ground_displacement(track_ground, beta_star, offsets, frequency: float, tolerance: float,
                         with_transfer: bool = False):
    """U = T_G H (n_beta, n_y) [m^2/N] at one observation frequency [Hz]: the ground surface at
    the offsets per unit rail force, for wavenumbers beta* [rad/m] of either sign. U is even
    in beta* (track and ground are): one evaluation per distinct |beta*|. With
    ``with_transfer``, (U, T_G (n_beta,)): the track-ground waves are found from T_G."""
    magnitude, index = np.unique(np.abs(beta_star), return_inverse=True)
    transfer, H = track_ground.ground_transfer(magnitude, offsets, frequency, tolerance=tolerance)
    U = (transfer[:, None] * H)[index.ravel()]
    return (U, transfer[index.ravel()]) if with_transfer else U


@dataclass(frozen=True)
class _Observation:
    """One coarse observation frequency [Hz]: the beta* nodes [rad/m] where P_z > 0, their
    weights [rad/m] and excitation frequencies Omega [rad/s], U at the nodes (n_nodes, n_y)
    [m^2/N], the quasi-static S per axle load (n_y,) and the track-ground waves found."""

    frequency: float
    beta_star: np.ndarray
    weight: np.ndarray
    big_omega: np.ndarray
    U: np.ndarray
    u_qs: np.ndarray
    waves: tuple


#: Rounds of frequencies added to follow the narrow track-ground waves (each round splits
#: every interval that still needs it; 8 rounds resolve a change 2^8 times finer than the
#: coarse spacing).
FOLLOW_ROUNDS = 8
#: Between consecutive observation frequencies a refined wave's half-width may change by at
#: most this factor (as ln): the peak's contribution to D, ~ 1/|d|, then changes by < 22 %
#: per interval and the cubic interpolation in ln f follows it.
WIDTH_CHANGE = 0.2
#: Intervals narrower than this (in ln f) are not split (where a wave crosses the real axis
#: its half-width goes to zero and no spacing follows it): the crossings' own bracket width.
SMALLEST_INTERVAL = undamped_crossings.SMALLEST_INTERVAL


def _followed_frequencies(observations) -> np.ndarray:
    """Frequencies [Hz] to add, the geometric midpoints of the intervals between consecutive
    observations across which a narrow wave cannot be followed: its half-width changes by
    more than WIDTH_CHANGE (in ln, for the refined ones), or it crosses the real axis (its
    decay changes sign)."""
    added = []
    for left, right in zip(observations[:-1], observations[1:]):
        if np.log(right.frequency / left.frequency) < SMALLEST_INTERVAL:
            continue
        if _wave_changes(left.waves, right.waves) or _wave_changes(right.waves, left.waves):
            added.append(np.sqrt(left.frequency * right.frequency))
    return np.array(added)


def _wave_changes(waves, others) -> bool:
    """True if a wave of ``waves`` crosses the real axis towards its counterpart among
    ``others`` (the decay changes sign), or a refined one's counterpart (narrower than half a
    spacing: its width is exact, where the estimates of the wider ones scatter by ~10 %) has
    a half-width that differs by more than WIDTH_CHANGE in ln. (A wave without a counterpart
    is not followed: it was not found at the other frequency, or it left the range.)"""
    for wave in waves:
        match = undamped_crossings.counterpart(wave, others)
        if match is None:
            continue
        if np.sign(match.decay) != np.sign(wave.decay):
            return True
        if wave.refined and abs(np.log(match.width / wave.width)) > WIDTH_CHANGE:
            return True
    return False


def _interpolated(first, weights, values) -> np.ndarray:
    """sum_a weights[f, a] values[first[f] + a]: the Lagrange rule of :func:`_lagrange_stencils`
    applied to coarse samples ``values`` (n_coarse,)."""
    return np.einsum("fa,fa->f", weights, values[first[:, None] + np.arange(weights.shape[1])])


@contextmanager
def _engine_progress(task):
    """The engine's work counters reported to ``task`` while the block runs (if it is shown)."""
    if not task.shown:
        yield
        return
    previous = _core.progress_callback()
    _core.set_progress_callback(task.engine_update)
    try:
        yield
    finally:
        _core.set_progress_callback(previous)


def _frequency_groups(sizes, nodes: int) -> list:
    """Consecutive indices of ``sizes`` (nodes per observation frequency) in groups of about
    ``nodes`` nodes (each at least one frequency)."""
    groups, current, total = [], [], 0
    for i, size in enumerate(sizes):
        if current and total + size > nodes:
            groups.append(current)
            current, total = [], 0
        current.append(i)
        total += size
    return groups + ([current] if current else [])


def _in_threads(work, count: int, threads: int, shown, units=None) -> list:
    """[work(i) for i in range(count)], on ``threads`` threads (the engine releases the GIL),
    one unit of ``shown`` each (or ``units[i]``).

    Ctrl-C reaches the main thread only, here waiting for the results: the queued items are
    then cancelled and the running ones stopped at their next check in the engine
    (``_core.set_stop_all``) before KeyboardInterrupt goes on, so that the interpreter does
    not wait at exit for the rest of the frequencies."""
    if threads <= 1:
        results = []
        for i in range(count):
            results.append(work(i))
            shown.advance(1 if units is None else units[i])
        return results
    pool = ThreadPoolExecutor(max_workers=threads)
    try:
        results = []
        for i, result in enumerate(pool.map(work, range(count))):
            results.append(result)
            shown.advance(1 if units is None else units[i])
        return results
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        _core.set_stop_all(True)
        try:
            pool.shutdown(wait=True)
        finally:
            _core.set_stop_all(False)
        raise
    finally:
        pool.shutdown(wait=True)


def _lagrange_stencils(x, xf):
    """First node and weights (n_f, p) of the p-point Lagrange rule (p = min(4, len(x))) through
    the nodes x[first .. first + p - 1] around each xf (clamped to the ends)."""
    p = min(4, x.size)
    first = np.clip(np.searchsorted(x, xf, side="right") - p // 2, 0, x.size - p)
    return first, lagrange_weights(xf, x[first[:, None] + np.arange(p)])


def _coherent_part(D):
    """q (n_c, n_y, M) of D_lm (n_c, n_y, M, M) = q_l conj(q_m) + R_lm: q the dominant
    eigenvector of each D scaled by the root of its eigenvalue, its phase carried over from
    one coarse frequency to the next (q_k^H q_k+1 real and positive), so that q varies
    smoothly; R the rest.

    Why. The forces of a vehicle's axles are nearly coherent (|D_lm| / sqrt(D_ll D_mm) ~ 0.99
    for a Mk 3) and the array factor cancels their sum at its nulls (the bogie wheelbase:
    c / (4 x 1.3 m) = 4.8 Hz at 25 m/s) by 20-25 dB, so what is left is sensitive to errors
    of ~1e-3 in D. Interpolating D_lm itself between coarse frequencies errs by ~1e-3 of |D|;
    q errs by ~1e-3 of q, and where the sum cancels that error largely cancels with it.
    Measured at 4.97 Hz (25 m/s, 10 m), between coarse points 4.73 and 5.01 Hz: P_w 6 % high
    from interpolated D, 2.5 % from q and R."""
    n_c, n_y, M, _ = D.shape
    coherent = np.zeros((n_c, n_y, M), dtype=complex)
    for iy in range(n_y):
        values, vectors = _dominant_eigenpairs(D[:, iy])
        q = vectors * np.sqrt(np.maximum(values, 0.0))[:, None]
        for k in range(1, n_c):                                       # continuous phase
            overlap = np.vdot(q[k - 1], q[k])
            if overlap != 0:
                q[k] *= np.conj(overlap) / abs(overlap)
        coherent[:, iy] = q
    return coherent


#: Power iterations at most for a dominant eigenvector (then eigh), and the change of the unit
#: vector between two at which it has converged.
POWER_ITERATIONS = 60
POWER_TOLERANCE = 1e-12


def _dominant_eigenpairs(A) -> tuple:
    """The largest eigenvalue (n,) and its unit eigenvector (n, M) of each Hermitian positive
    semi-definite A (n, M, M), by power iteration from A's column of largest diagonal (for a
    nearly coherent D = q q^H + R that column is already ~q). D's second eigenvalue is at most
    0.075 of its first for the Mk 3 trains (median 0.004-0.006, 1 and 10 coaches, 1-100 Hz):
    converged to POWER_TOLERANCE in ~5-12 products M^2, where eigh's full decomposition costs
    ~M^3 (30 coaches, 120 axles: 1.3 s of the prediction); a matrix not converged (nearly
    equal first eigenvalues) goes to eigh. A zero matrix gives 0 and a zero vector."""
    n, M, _ = A.shape
    column = np.argmax(np.real(np.einsum("nii->ni", A)), axis=1)
    x = A[np.arange(n), :, column]
    norm = np.linalg.norm(x, axis=1)
    live = norm > 0
    x[live] /= norm[live, None]
    converged = ~live
    for _ in range(POWER_ITERATIONS):
        if np.all(converged):
            break
        y = np.einsum("nij,nj->ni", A, x)            # (numpy's stacked matmul: 12x slower here)
        size = np.linalg.norm(y, axis=1)
        y[live] /= size[live, None]
        converged |= live & (np.linalg.norm(y - x, axis=1) <= POWER_TOLERANCE)
        x = y                                          # (a zero matrix keeps x = A x = 0)
    values = np.real(np.einsum("ni,nij,nj->n", np.conj(x), A, x))
    if not np.all(converged):
        rest = ~converged
        w, v = np.linalg.eigh(A[rest])                                   # ascending eigenvalues
        values[rest], x[rest] = w[:, -1], v[:, :, -1]
    return values, x


def _check_bands(bands) -> ThirdOctaveBands:
    if bands is None:
        bands = ThirdOctaveBands(*DEFAULT_BANDS)
    try:
        bands = as_bands(bands)
    except ValueError as error:
        raise ValueError(f"bands: {error}") from None
    lo, hi = ThirdOctaveBands(*FREQUENCY_RANGE).indices[[0, -1]]
    if bands.indices[0] < lo or bands.indices[-1] > hi:
        raise ValueError(f"bands must lie within the computed range {FREQUENCY_RANGE[0]:g}-{FREQUENCY_RANGE[1]:g} Hz "
                         f"(band centres), got {bands.first:g}-{bands.last:g} Hz")
    return bands


def _positive_integer(name, value) -> int:
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def predict(model: CoupledModel, speed: float, distances: ArrayLike, roughness: RoughnessSpectrum, *,
            bands: Optional[BandsLike] = None, passby_time: Optional[float] = None,
            reference_velocity: float = REFERENCE_VELOCITY, frequencies_per_band: int = FREQUENCIES_PER_BAND,
            quadrature_points: int = QUADRATURE_POINTS, force_points_per_decade: int = FORCE_POINTS_PER_DECADE,
            ground_tolerance: float = GROUND_TOLERANCE, threads: Optional[int] = None,
            return_timing: bool = False) -> Union[Prediction, tuple[Prediction, dict]]:
    """Vertical ground vibration at fixed points beside the track for one passby (paper Eq. 24-35).

    model: :class:`railvib.TrainModel` on a :class:`railvib.LayeredGround`. speed c [m/s] in
    (0, 1000] (any regime: :func:`speed_regime`, docs/model.md, section 13).
    distances: offsets y [m] >= 0 of the receivers from the track centreline (number or 1D);
    y = 0 is on the centreline (H(beta, 0, omega) is the track's own k_G), and within the
    track's half-width a ReceiverOnTrackWarning says the result is the ground under the track.
    roughness: :class:`railvib.RoughnessSpectrum` (the combined wheel and rail profile); one
    that misses some band's wavelengths c/f gives a RoughnessCoverageWarning and
    ``roughness_coverage`` < 1 there.
    bands: within 1-250 Hz, a ThirdOctaveBands, (first, last) band centres as in a scenario
    file (two values are always first and last, so two consecutive centres mean those two
    bands either way) or three or more consecutive centres; 1-80 Hz (DEFAULT_BANDS) by default.
    passby_time T [s] > 0: train length / speed by default. reference_velocity v0 [m/s].
    frequencies_per_band, quadrature_points, force_points_per_decade, ground_tolerance: the
    discretisation (module docstring). threads: cores for the rail receptances and the ground
    (independent frequencies; the results do not depend on it), all available by default.
    Returns a :class:`Prediction` (and a dict of timings [s] with ``return_timing=True``).
    """
    c, y, bands, ground = _checked_case(model, speed, distances, roughness, bands)
    if passby_time is None:
        if model.train.length <= 0:
            raise ValueError("passby_time [s] must be given: the train has no length (e.g. the point single-axle "
                             "vehicle)")
        time = model.train.passby_time(c)
    else:
        time = finite_number("passby_time [s]", passby_time, minimum=0.0, minimum_inclusive=False)
    v0 = finite_number("reference_velocity [m/s]", reference_velocity, minimum=0.0, minimum_inclusive=False)
    settings = _Settings(_positive_integer("frequencies_per_band", frequencies_per_band),
                         _positive_integer("quadrature_points", quadrature_points),
                         _positive_integer("force_points_per_decade", force_points_per_decade),
                         finite_number("ground_tolerance", ground_tolerance, minimum=0.0, maximum=0.1,
                                       minimum_inclusive=False),
                         available_cores() if threads is None else _positive_integer("threads", threads))
    # what valid inputs can still get wrong, said before the computation
    coverage = roughness_coverage(roughness, bands, c)
    warn_incomplete_coverage(coverage, bands, c, roughness)
    warn_receivers_on_track(y, 0.5 * model.track_ground.track.as_stack().contact_width)
    regime = speed_regime(ground, c)
    # the threads are ours: numpy's BLAS on one (railvib/cores.py says why); and the large
    # arrays of a long train without numpy's huge-page advice (railvib/memory.py says why)
    with one_blas_thread(), without_huge_page_advice():
        spectra = _spectra(model, c, y, roughness, bands, settings, _slowest_wave_speed(ground))
    frequency, dynamic, quasi, timing = spectra.frequency, spectra.dynamic, spectra.quasi, spectra.timing
    ground_table_cache.save()  # the k_G nodes this prediction added, for the next run
    total = dynamic + quasi
    energies = [_band_energy(frequency, part, bands) for part in (total, quasi, dynamic)]
    levels = [decibels(e / time, v0) for e in energies]
    exposures = [decibels(e / REFERENCE_TIME, v0) for e in energies]
    error = _level_error(spectra, bands, energies[0])
    result = Prediction(band_centres=bands.centres, band_nominal=bands.nominal,
                        level_total=levels[0], level_quasistatic=levels[1], level_dynamic=levels[2],
                        exposure_total=exposures[0], exposure_quasistatic=exposures[1],
                        exposure_dynamic=exposures[2], passby_time=time, reference_velocity=v0,
                        frequency=frequency, displacement_total=total, displacement_quasistatic=quasi,
                        displacement_dynamic=dynamic, speed=c, distances=y, roughness=roughness,
                        train=model.train, track=model.track_ground.track, ground=ground,
                        settings={k: v for k, v in settings.__dict__.items() if k != "threads"},
                        roughness_coverage=coverage,
                        critical_speed=_check_critical_speed(model.track_ground, c),
                        regime=regime.regime, slowest_wave_speed=regime.rayleigh_speed,
                        slowest_shear_speed=regime.shear_speed, level_error=error,
                        undamped_waves=spectra.crossings)
    return (result, timing) if return_timing else result


#: The level_error of a band is at least this [dB]: the accuracy of the default discretisation
#: as validated against refined runs over every track preset, 25-83 m/s, 5-20 m, 1-80 Hz
#: (bench/bench_convergence.py, docs/validation.md: at most 0.08 dB). What it covers, the
#: estimates below cannot see: structure in frequency finer than the observation frequencies
#: (the ground's waves beating at the farther receivers) and the beta* rule's error (< 0.1 %
#: on any peak it resolves). The rail-receptance table's interpolation is estimated (from
#: its coarser half); it is within 0.02 dB at the default 40 rows per decade.
ERROR_FLOOR = 0.1
#: The interpolation in frequency errs ~ h^p (cubic Lagrange: p = 4 where the factors are
#: resolved; measured p ~ 2 where they are barely so): through every other coarse point
#: 2^p times more, so the difference of the two is (2^p - 1) times the finer one's error. A
#: third of the difference holds for any p >= 2.
ERROR_FRACTION = 1.0 / 3.0


def _level_error(spectra: _SpectraResult, bands, energy) -> np.ndarray:
    """The estimated error of each band level [dB] (n_y, n_bands): ERROR_FRACTION of the change
    when the factors are interpolated through every other coarse frequency only, plus
    ERROR_FRACTION of the change when the forces read every other row of the rail-receptance
    table (its cubic errs ~h^4 where w_R is resolved, so the change is ~15 times its error;
    a third holds down to p = 2), at least ERROR_FLOOR; infinite in a band that holds an
    undamped crossing of a track-ground wave (with an UndampedWaveWarning: the band energy is
    unbounded there)."""
    sparse = _band_energy(spectra.frequency, spectra.sparse, bands)
    coarser_table = _band_energy(spectra.frequency, spectra.coarser_table, bands)
    with np.errstate(divide="ignore", invalid="ignore"):
        change = (np.abs(10.0 * np.log10(sparse / energy))
                  + np.abs(10.0 * np.log10(coarser_table / energy)))
    error = np.where(energy > 0, np.maximum(ERROR_FRACTION * change, ERROR_FLOOR), ERROR_FLOOR)
    error = np.where(np.isfinite(error), error, np.inf)
    for f0, beta0 in spectra.crossings:
        inside = np.flatnonzero((bands.lower_edges <= f0) & (f0 < bands.upper_edges))
        if inside.size == 0:
            continue
        j = int(inside[0])
        error[:, j] = np.inf
        warnings.warn(f"a track-ground wave is undamped at {f0:.2f} Hz (wavenumber {beta0:.3f} rad/m): the "
                      f"ground's stiffness under the track, taken on the centreline (docs/model.md, section 11), "
                      f"is active there, so |U|^2 is not integrable and the {bands.nominal[j]:g} Hz band's energy "
                      f"is unbounded in the model (it grows logarithmically as the frequencies around "
                      f"{f0:.2f} Hz are refined); its level_error is inf", track_waves.UndampedWaveWarning,
                      stacklevel=3)
    return error


def _checked_case(model, speed, distances, roughness, bands, *, centreline: bool = True):
    """(c, y, bands, ground) of a prediction or a passby, each input checked: model a
    CoupledModel on a LayeredGround; speed c [m/s] in (0, MAXIMUM_SPEED] (the fastest speed the
    moving-load tables serve, railvib.ground.under_track); distances y [m] >= 0 (> 0 where
    ``centreline`` is False), a number or 1D; roughness a RoughnessSpectrum; bands as
    :func:`railvib.third_octave_bands.as_bands` within FREQUENCY_RANGE."""
    if not isinstance(model, CoupledModel):
        raise ValueError(f"model must be a railvib.TrainModel, got {type(model).__name__}")
    c = finite_number("speed [m/s]", speed, minimum=0.0, minimum_inclusive=False, maximum=MAXIMUM_SPEED)
    y = finite_array("distances [m]", distances, minimum=0.0, minimum_inclusive=centreline)
    if y.ndim > 1 or y.size == 0:
        raise ValueError("distances [m] must be a number or a non-empty 1D array")
    y = np.atleast_1d(y)
    if not isinstance(roughness, RoughnessSpectrum):
        raise ValueError(f"roughness must be a railvib.RoughnessSpectrum, got {type(roughness).__name__}")
    ground = model.track_ground.ground
    if not isinstance(ground, LayeredGround):
        raise ValueError("model.track_ground.ground must be a railvib.LayeredGround: a Winkler bed has no "
                         "response at distances > 0 from the track")
    return c, y, _check_bands(bands), ground


def _check_critical_speed(track_ground, speed: float):
    """The track's critical speed (remembered per track and ground; None where undefined), with a
    CriticalSpeedWarning when ``speed`` is above the warned fraction of it."""
    message = speed_warning(track_ground, speed)
    if message is not None:
        warnings.warn(message, CriticalSpeedWarning, stacklevel=3)
    return critical_speed_or_none(track_ground)
