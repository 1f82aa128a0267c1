"""Scenario files: one TOML file describing a whole prediction, validated and resolved.

A scenario names the ground, the track, the train, the speeds, the receivers, the roughness
and the outputs (``docs/scenario.md`` lists every key with its unit and default). Reading one
(:func:`read_scenario`) checks every key and collects every problem before giving up, so a
user fixes a file in one pass: :class:`ScenarioError` carries one message per problem, each
naming the file, the key and what is accepted (unknown keys get a "did you mean" hint).

The result is a :class:`Scenario` with every default made explicit and every preset expanded
into its parameters; :meth:`Scenario.to_toml` writes it back (with the unit of each value as a
comment), and reading that file gives the same scenario, so a run can be repeated exactly.
Only the roughness presets stay names: the closed-form spectra (FRA, ORE B176) are formulas,
not tables.

Units are SI throughout: m, s, kg, N, Pa; speeds in m/s, frequencies in Hz.
"""

from __future__ import annotations

import difflib
import math
import sys
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Optional, Union

from . import presets
from ._toml_writer import dumps
from .hertz_contact import HertzContact
from .layered_ground import HalfSpace, Layer, LayeredGround
from .suspensions import HystereticSpring, ParallelSpringDamper, SpringWithSeriesDamper
from .track_ground import TrackGround
from .track_models import BallastedTrack, SlabTrack
from .train import Train
from .vehicle_models import BogieVehicle, FreightBogieVehicle, SingleAxleVehicle, TwoAxleWagon
from .winkler import WinklerFoundation

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["Scenario", "ScenarioError", "default_scenario", "parse_scenario", "read_scenario"]

#: Where ``railvib run`` writes when neither the scenario nor the command line says.
DEFAULT_FOLDER = "railvib-output"
#: The default scenario (the issue's default case; paper Section 5.2, Fig. 13).
DEFAULT_GROUND, DEFAULT_TRACK, DEFAULT_VEHICLE = "sheng2004", "sheng2004_heavier", "mk3"
DEFAULT_SPEEDS, DEFAULT_DISTANCES = (25.0,), (5.0, 10.0, 20.0)
DEFAULT_ROUGHNESS = "combined_default"
#: First and last one-third-octave band [Hz]: the range of the paper's Figs. 13-18.
DEFAULT_BANDS = (1.0, 80.0)
#: ISO 1683:2015 reference velocity [m/s] (railvib.conventions.REFERENCE_VELOCITY).
DEFAULT_REFERENCE_VELOCITY = 1e-9


# -- parameters: unit and accepted range, stated once ----------------------------------------


@dataclass(frozen=True)
class _Range:
    unit: str
    low: Optional[float] = 0.0
    low_inclusive: bool = False
    high: Optional[float] = None
    high_inclusive: bool = False
    allow_inf: bool = False

    def accepts(self, x: float) -> bool:
        if math.isnan(x) or (math.isinf(x) and not self.allow_inf):
            return False
        low_ok = self.low is None or (x >= self.low if self.low_inclusive else x > self.low)
        high_ok = self.high is None or (x <= self.high if self.high_inclusive else x < self.high)
        return low_ok and high_ok

    def describe(self) -> str:
        if self.low is not None and self.high is not None:
            text = (f"in {'[' if self.low_inclusive else '('}{self.low:g}, "
                    f"{self.high:g}{']' if self.high_inclusive else ')'}")
        elif self.low is not None:
            text = f"{'>=' if self.low_inclusive else '>'} {self.low:g}"
        elif self.high is not None:
            text = f"{'<=' if self.high_inclusive else '<'} {self.high:g}"
        else:
            text = "finite"
        if self.allow_inf:
            text += " (inf allowed)"
        return f"a number {text}" + (f" [{self.unit}]" if self.unit else "")


_LOSS = _Range("-", 0.0, True)
#: Every numeric parameter of a scenario file: unit and accepted range.
PARAMETERS = {
    # ground (layers, half-space) and the Winkler bed
    "thickness": _Range("m"), "young_modulus": _Range("Pa"), "density": _Range("kg/m^3"),
    "poisson_ratio": _Range("-", -1.0, False, 0.5, False), "loss_factor": _LOSS,
    "winkler.stiffness": _Range("N/m^2"), "winkler.damping": _Range("N s/m^2", 0.0, True),
    # tracks (per unit length, both rails together)
    "rail_bending_stiffness": _Range("N m^2"), "rail_mass": _Range("kg/m"), "rail_loss_factor": _LOSS,
    "pad_stiffness": _Range("N/m^2"), "pad_loss_factor": _LOSS, "sleeper_mass": _Range("kg/m"),
    "ballast_stiffness": _Range("N/m^2"), "ballast_loss_factor": _LOSS, "ballast_mass": _Range("kg/m"),
    "slab_bending_stiffness": _Range("N m^2"), "slab_mass": _Range("kg/m"), "slab_loss_factor": _LOSS,
    "contact_width": _Range("m"),
    # vehicles
    "suspended_mass": _Range("kg"), "unsprung_mass": _Range("kg"), "body_mass": _Range("kg"),
    "body_pitch_inertia": _Range("kg m^2"), "bogie_mass": _Range("kg"), "bogie_pitch_inertia": _Range("kg m^2"),
    "wheelset_mass": _Range("kg"), "bogie_centre_distance": _Range("m"), "bogie_wheelbase": _Range("m"),
    "wheelbase": _Range("m"), "length": _Range("m", 0.0, True),
    # suspensions (tables under *suspension) and the contact (a number or a Hertz table)
    "stiffness": _Range("N/m", 0.0, True), "damping": _Range("N s/m", 0.0, True),
    "series_stiffness": _Range("N/m"), "contact": _Range("N/m", allow_inf=True),
    "wheel_radius": _Range("m"), "rail_head_radius": _Range("m"), "wheel_profile_radius": _Range("m", allow_inf=True),
    "contact.young_modulus": _Range("Pa"), "contact.poisson_ratio": _Range("-", -1.0, False, 0.5, False),
    # train, speeds, receivers, outputs
    "gap": _Range("m", 0.0, True), "leading_axle_position": _Range("m", None),
    "speeds": _Range("m/s"), "distances": _Range("m", 0.0, True),
    "reference_velocity": _Range("m/s"), "passby_time": _Range("s"), "bands": _Range("Hz"),
    "wavelengths": _Range("m"), "levels": _Range("dB re 1 um", None), "wavenumbers": _Range("cycle/m or rad/m"),
    "psd": _Range("m^2/(cycle/m) or m^2/(rad/m)"), "wavelength_range": _Range("m"),
}

_LAYER_KEYS = ("thickness", "young_modulus", "poisson_ratio", "density", "loss_factor")
_HALFSPACE_KEYS = _LAYER_KEYS[1:]
_WINKLER_KEYS = ("stiffness", "damping")
TRACK_TYPES = {"ballasted": BallastedTrack, "slab": SlabTrack}
VEHICLE_TYPES = {"single_axle": SingleAxleVehicle, "bogie": BogieVehicle, "freight_bogie": FreightBogieVehicle,
                 "two_axle": TwoAxleWagon}
_SUSPENSION_FIELDS = ("suspension", "primary_suspension", "secondary_suspension")
_HERTZ_KEYS = tuple(f.name for f in fields(HertzContact))
_ROUGHNESS_SOURCES = ("preset", "file", "wavelengths", "wavenumbers")


def _range(table: str, key: str) -> Optional[_Range]:
    """The range of ``key`` in a table at path ``table`` (a few keys mean different things)."""
    leaf = table.rsplit(".", 1)[-1].split("[")[0]
    return PARAMETERS.get(f"{leaf}.{key}") or PARAMETERS.get(key)


def _fields(cls) -> tuple:
    return tuple(f.name for f in fields(cls) if f.init)


def _required_fields(cls) -> tuple:
    from dataclasses import MISSING
    return tuple(f.name for f in fields(cls) if f.init and (f.default is MISSING or f.default is None)
                 and f.default_factory is MISSING)


# -- errors -----------------------------------------------------------------------------------


class ScenarioError(ValueError):
    """Problems in a scenario: ``errors`` holds one message per problem (file, key, what is accepted)."""

    def __init__(self, errors):
        self.errors = list(errors)
        super().__init__("\n".join(self.errors))


class _Checker:
    """Collects problems instead of stopping at the first."""

    def __init__(self, source: str):
        self.source = source
        self.errors: list = []

    def error(self, key: str, problem: str) -> None:
        self.errors.append(f"{self.source}: {key}: {problem}" if key else f"{self.source}: {problem}")

    def table(self, value, key: str) -> Optional[dict]:
        if not isinstance(value, dict):
            self.error(key, f"must be a table, got {_shown(value)}")
            return None
        return value

    def known_keys(self, table: dict, key: str, accepted) -> None:
        accepted = list(accepted)
        for name in table:
            if name in accepted:
                continue
            close = difflib.get_close_matches(name, accepted, n=1, cutoff=0.6)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            where = f"[{key}]" if key else "the top level"
            self.error(_join(key, name), f"unknown key{hint}; accepted keys in {where}: {', '.join(accepted)}")

    def number(self, table: dict, key: str, where: str, default=None, required: bool = True):
        path = _join(where, key)
        if key not in table:
            if default is None and required:
                self.error(path, f"missing; expected {_expectation(where, key)}")
            return default
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.error(path, f"must be {_expectation(where, key)}, got {_shown(value)}")
            return None
        value = float(value)
        bounds = _range(where, key)
        if bounds is not None and not bounds.accepts(value):
            self.error(path, f"must be {bounds.describe()}, got {value!r}")
            return None
        return value

    def numbers(self, table: dict, key: str, where: str, default=None, minimum_count: int = 1):
        path = _join(where, key)
        if key not in table:
            return default
        value = table[key]
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = [value]
        if not isinstance(value, list) or len(value) < minimum_count:
            self.error(path, f"must be a list of at least {minimum_count} numbers, each "
                             f"{_expectation(where, key)}, got {_shown(value)}")
            return None
        out, ok = [], True
        for index, item in enumerate(value):
            got = self.number({key: item}, key, where, required=True)
            if got is None:
                ok = False
                self.errors[-1] = self.errors[-1].replace(f"{path}:", f"{path}[{index}]:", 1)
            out.append(got)
        return tuple(out) if ok else None

    def choice(self, table: dict, key: str, where: str, accepted, default=None):
        path = _join(where, key)
        if key not in table:
            if default is None:
                self.error(path, f"missing; accepted: {', '.join(map(repr, accepted))}")
            return default
        value = table[key]
        if value not in accepted:
            close = difflib.get_close_matches(str(value), list(accepted), n=1, cutoff=0.6)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            self.error(path, f"{value!r} is not accepted{hint}; accepted: {', '.join(map(repr, accepted))}")
            return None
        return value

    def build(self, key: str, make):
        """``make()``, its ValueError recorded against ``key``."""
        try:
            return make()
        except ValueError as problem:
            self.error(key, str(problem))
            return None


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _shown(value) -> str:
    kind = {dict: "a table", list: "a list", str: "a string", bool: "a boolean"}.get(type(value))
    return f"{kind} {value!r}" if kind and not isinstance(value, dict) else (kind or repr(value))


def _expectation(where: str, key: str) -> str:
    bounds = _range(where, key)
    return bounds.describe() if bounds else "a number"


# -- the resolved scenario --------------------------------------------------------------------


@dataclass(frozen=True)
class GroundSpec:
    """A layered ground (layers from the top, a half-space or a rigid base) or a Winkler bed.

    layers: one dict per layer with thickness [m], young_modulus [Pa], poisson_ratio [-],
    density [kg/m^3], loss_factor [-]; halfspace: the same without thickness, or None (rigid
    base); winkler: {stiffness [N/m^2], damping [N s/m^2]} instead of a layered ground.
    origin: where the values came from (for the written file's comment).
    """

    layers: tuple = ()
    halfspace: Optional[dict] = None
    winkler: Optional[dict] = None
    origin: str = "parameters"

    def build(self) -> Union[LayeredGround, WinklerFoundation]:
        if self.winkler is not None:
            return WinklerFoundation(**self.winkler)
        return LayeredGround(layers=[Layer(**layer) for layer in self.layers],
                             halfspace=None if self.halfspace is None else HalfSpace(**self.halfspace))

    def document(self) -> dict:
        if self.winkler is not None:
            return {"winkler": dict(self.winkler)}
        return {"halfspace": "rigid"} if self.halfspace is None else {
            "layers": [dict(layer) for layer in self.layers], "halfspace": dict(self.halfspace)}


@dataclass(frozen=True)
class TrackSpec:
    """A track: ``type`` "ballasted" or "slab" and every field of that track class."""

    type: str
    parameters: dict
    origin: str = "parameters"

    def build(self):
        return TRACK_TYPES[self.type](**self.parameters)

    def document(self) -> dict:
        return {"type": self.type, **self.parameters}


@dataclass(frozen=True)
class VehicleSpec:
    """``count`` identical vehicles of ``type`` with ``parameters`` (suspensions and the
    contact as dicts, see :func:`_suspension`, :func:`_contact`)."""

    type: str
    parameters: dict
    count: int = 1
    origin: str = "parameters"

    def build(self):
        values = dict(self.parameters)
        for name in _SUSPENSION_FIELDS:
            if name in values:
                values[name] = _suspension(values[name])
        values["contact"] = _contact(values["contact"])
        return VEHICLE_TYPES[self.type](**values)

    def document(self) -> dict:
        return {"count": self.count, "type": self.type, **self.parameters}


@dataclass(frozen=True)
class TrainSpec:
    """Vehicles in running order (leading first); gap [m] between consecutive vehicles;
    leading_axle_position a_1 [m]."""

    vehicles: tuple
    gap: float = 0.0
    leading_axle_position: float = 0.0

    def build(self) -> Train:
        vehicles = []
        for spec in self.vehicles:
            vehicle = spec.build()
            vehicles.extend([vehicle] * spec.count)
        return Train(vehicles, gaps=self.gap, leading_axle_position=self.leading_axle_position)

    def document(self) -> dict:
        return {"gap": self.gap, "leading_axle_position": self.leading_axle_position,
                "vehicles": [v.document() for v in self.vehicles]}


@dataclass(frozen=True)
class RoughnessSpec:
    """A roughness preset (with an optional wavelength_range [m]), a band-level table
    (wavelengths [m], levels [dB re 1 um]) or a PSD table (wavenumbers in ``unit``, psd with
    ``sides``)."""

    preset: Optional[str] = None
    wavelength_range: Optional[tuple] = None
    wavelengths: Optional[tuple] = None
    levels: Optional[tuple] = None
    wavenumbers: Optional[tuple] = None
    psd: Optional[tuple] = None
    sides: str = "one"
    unit: str = "cycle/m"
    origin: str = ""

    def build(self):
        from . import roughness
        if self.preset is not None:
            options = {} if self.wavelength_range is None else {"wavelength_range": self.wavelength_range}
            return roughness.preset(self.preset, **options)
        if self.wavelengths is not None:
            return roughness.from_band_levels(self.wavelengths, self.levels, name=self.origin or "band levels")
        return roughness.from_psd(self.wavenumbers, self.psd, sides=self.sides, unit=self.unit,
                                  name=self.origin or "PSD table")

    def document(self) -> dict:
        if self.preset is not None:
            out = {"preset": self.preset}
            if self.wavelength_range is not None:
                out["wavelength_range"] = list(self.wavelength_range)
            return out
        if self.wavelengths is not None:
            return {"wavelengths": list(self.wavelengths), "levels": list(self.levels)}
        return {"wavenumbers": list(self.wavenumbers), "psd": list(self.psd), "sides": self.sides, "unit": self.unit}


@dataclass(frozen=True)
class OutputSpec:
    """reference_velocity v0 [m/s]; bands (first, last) one-third-octave centres [Hz];
    passby_time T [s] or "train" (train length / speed); folder for the files written."""

    reference_velocity: float = DEFAULT_REFERENCE_VELOCITY
    bands: tuple = DEFAULT_BANDS
    passby_time: Union[str, float] = "train"
    folder: str = DEFAULT_FOLDER

    def document(self) -> dict:
        return {"reference_velocity": self.reference_velocity, "bands": list(self.bands),
                "passby_time": self.passby_time, "folder": self.folder}


@dataclass(frozen=True)
class Scenario:
    """A resolved scenario: every value explicit. speeds [m/s] > 0; distances [m] >= 0 of the
    receivers from the track centreline (on the ground surface)."""

    ground: GroundSpec
    track: TrackSpec
    train: TrainSpec
    roughness: RoughnessSpec
    speeds: tuple = DEFAULT_SPEEDS
    distances: tuple = DEFAULT_DISTANCES
    outputs: OutputSpec = field(default_factory=OutputSpec)
    title: str = ""
    source: str = "<default scenario>"

    # building the model's objects
    def build_ground(self):
        return self.ground.build()

    def build_track(self):
        return self.track.build()

    def build_train(self) -> Train:
        return self.train.build()

    def build_roughness(self):
        return self.roughness.build()

    def build_track_ground(self) -> TrackGround:
        return TrackGround(self.build_track(), self.build_ground())

    def passby_time(self, speed: float) -> float:
        """T [s] at ``speed`` [m/s]: the explicit value or the train's length / speed."""
        if self.outputs.passby_time == "train":
            return self.build_train().passby_time(speed)
        return float(self.outputs.passby_time)

    # writing
    def document(self) -> dict:
        out = {"title": self.title} if self.title else {}
        out.update({"speeds": list(self.speeds), "receivers": {"distances": list(self.distances)},
                    "ground": self.ground.document(), "track": self.track.document(),
                    "train": self.train.document(), "roughness": self.roughness.document(),
                    "outputs": self.outputs.document()})
        return out

    def to_toml(self) -> str:
        """The scenario as TOML, every value explicit and its unit in a comment."""
        origins = [f"ground: {self.ground.origin}", f"track: {self.track.origin}"]
        origins += [f"train.vehicles[{i}]: {v.origin}" for i, v in enumerate(self.train.vehicles)]
        if self.roughness.origin:
            origins.append(f"roughness: {self.roughness.origin}")
        header = ("railvib scenario, resolved: every default explicit, presets expanded.\n"
                  f"Read from {self.source}. SI units (each value's unit in its comment).\n"
                  + "\n".join(origins))
        return dumps(self.document(), comment=_unit_comment, header=header, inline=frozenset(_SUSPENSION_FIELDS))

    def with_overrides(self, speeds=None, distances=None, reference_velocity=None, folder=None) -> "Scenario":
        """The scenario with command-line values; ScenarioError (source "command line") if out of range."""
        check = _Checker("command line")
        new = {}
        if speeds is not None:
            new["speeds"] = check.numbers({"speeds": list(speeds)}, "speeds", "")
        if distances is not None:
            new["distances"] = check.numbers({"distances": list(distances)}, "distances", "")
        outputs = {}
        if reference_velocity is not None:
            outputs["reference_velocity"] = check.number({"reference_velocity": reference_velocity},
                                                         "reference_velocity", "")
        if folder is not None:
            outputs["folder"] = str(folder)
        if check.errors:
            raise ScenarioError(check.errors)
        if outputs:
            new["outputs"] = replace(self.outputs, **outputs)
        return replace(self, **new)


def _unit_comment(path: str, key: str, value=None) -> Optional[str]:
    if key in _SUSPENSION_FIELDS and isinstance(value, dict):
        units = {"stiffness": "N/m", "damping": "N s/m", "series_stiffness": "N/m", "loss_factor": "-"}
        return ", ".join(f"{k} [{units.get(k, '?')}]" for k in value)
    if key == "wheel_profile_radius":
        return "[m] (inf: a conical tread)"
    if key == "passby_time":
        return '[s], or "train": train length / speed'
    if key == "bands":
        return "first and last one-third-octave band centre [Hz]"
    if key == "distances":
        return "receivers: distance from the track centreline [m]"
    if key == "count":
        return "identical vehicles in a row"
    if path == "roughness" and key in ("wavenumbers", "psd"):
        return "[cycle/m]" if key == "wavenumbers" else "[m^2/(cycle/m)] (see sides, unit)"
    bounds = _range(path, key)
    return f"[{bounds.unit}]" if bounds else None


# -- presets as scenario values ---------------------------------------------------------------


def _suspension(value: dict):
    if "series_stiffness" in value:
        return SpringWithSeriesDamper(**value)
    if "loss_factor" in value:
        return HystereticSpring(**value)
    return ParallelSpringDamper(**value)


def _contact(value):
    return HertzContact(**value) if isinstance(value, dict) else value


def suspension_values(suspension) -> dict:
    """A suspension object as scenario values."""
    if isinstance(suspension, SpringWithSeriesDamper):
        return {"stiffness": suspension.stiffness, "damping": suspension.damping,
                "series_stiffness": suspension.series_stiffness}
    if isinstance(suspension, HystereticSpring):
        return {"stiffness": suspension.stiffness, "loss_factor": suspension.loss_factor}
    if isinstance(suspension, ParallelSpringDamper):
        return {"stiffness": suspension.stiffness, "damping": suspension.damping}
    raise ValueError(f"a {type(suspension).__name__} suspension cannot be written to a scenario file")


def ground_values(ground) -> dict:
    """A LayeredGround or WinklerFoundation as scenario values (the [ground] table)."""
    if isinstance(ground, WinklerFoundation):
        return {"winkler": {"stiffness": ground.stiffness, "damping": ground.damping}}
    layers = [{k: getattr(layer, k) for k in _LAYER_KEYS} for layer in ground.layers]
    halfspace = None if ground.halfspace is None else {k: getattr(ground.halfspace, k) for k in _HALFSPACE_KEYS}
    return GroundSpec(tuple(layers), halfspace).document()


def track_values(track) -> dict:
    """A BallastedTrack or SlabTrack as scenario values (the [track] table)."""
    kind = next(name for name, cls in TRACK_TYPES.items() if type(track) is cls)
    return {"type": kind, **{k: getattr(track, k) for k in _fields(type(track))}}


def vehicle_values(vehicle) -> dict:
    """A vehicle as scenario values (one [[train.vehicles]] table, without count)."""
    kind = next((name for name, cls in VEHICLE_TYPES.items() if type(vehicle) is cls), None)
    if kind is None:
        raise ValueError(f"a {type(vehicle).__name__} cannot be written to a scenario file")
    out = {"type": kind}
    for name in _fields(type(vehicle)):
        value = getattr(vehicle, name)
        if name in _SUSPENSION_FIELDS:
            value = suspension_values(value)
        elif name == "contact":
            value = {k: getattr(value, k) for k in _HERTZ_KEYS} if isinstance(value, HertzContact) else float(value)
        out[name] = value
    return out


def _preset_source(kind_table: dict, name: str) -> str:
    doc = (kind_table[name].__doc__ or "").strip().splitlines()
    return doc[0].strip() if doc else ""


# -- reading ----------------------------------------------------------------------------------


_TOP_KEYS = ("title", "speeds", "receivers", "ground", "track", "train", "roughness", "outputs")


def default_scenario() -> Scenario:
    """The built-in default: a Mk 3 coach on the heavier ballasted track over the Table 2
    ground at 25 m/s, receivers at 5, 10 and 20 m (the paper's Fig. 13 case)."""
    return parse_scenario({}, source="<default scenario>")


def read_scenario(path) -> Scenario:
    """Read and resolve a scenario file; ScenarioError naming the file and every bad key."""
    path = Path(path)
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError([f"{name}: no such file (a scenario is a TOML file; see docs/scenario.md)"]) from None
    except (OSError, UnicodeDecodeError) as problem:
        raise ScenarioError([f"{name}: cannot be read as UTF-8 text ({problem})"]) from None
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as problem:
        raise ScenarioError([f"{name}: not valid TOML: {problem}"]) from None
    return parse_scenario(document, source=name, folder=path.parent)


def parse_scenario(document: dict, source: str = "<scenario>", folder=None) -> Scenario:
    """Resolve a parsed scenario document (a dict as tomllib returns it).

    source names it in messages; folder [path] is where relative file names are looked up.
    """
    check = _Checker(source)
    check.known_keys(document, "", _TOP_KEYS)
    title = document.get("title", "")
    if not isinstance(title, str):
        check.error("title", f"must be a string, got {_shown(title)}")
        title = ""
    speeds = check.numbers(document, "speeds", "", default=DEFAULT_SPEEDS)
    receivers = check.table(document.get("receivers", {}), "receivers") or {}
    check.known_keys(receivers, "receivers", ("distances",))
    distances = check.numbers(receivers, "distances", "receivers", default=DEFAULT_DISTANCES)
    ground = _read_ground(check, document.get("ground", {"preset": DEFAULT_GROUND}))
    track = _read_track(check, document.get("track", {"preset": DEFAULT_TRACK}))
    train = _read_train(check, document.get("train", {"vehicles": [{"preset": DEFAULT_VEHICLE}]}))
    roughness = _read_roughness(check, document.get("roughness", {"preset": DEFAULT_ROUGHNESS}),
                                Path(folder) if folder is not None else Path.cwd())
    outputs = _read_outputs(check, document.get("outputs", {}))
    if check.errors:
        raise ScenarioError(check.errors)
    scenario = Scenario(ground=ground, track=track, train=train, roughness=roughness, speeds=speeds,
                        distances=distances, outputs=outputs, title=title, source=source)
    # What the parameter ranges cannot see (a bogie wheelbase longer than the bogie spacing, a
    # train without length and no passby time): the objects' own checks, still per section.
    check.build("ground", scenario.build_ground)
    check.build("track", scenario.build_track)
    train_object = check.build("train", scenario.build_train)
    check.build("roughness", scenario.build_roughness)
    if train_object is not None and outputs.passby_time == "train" and train_object.length <= 0:
        check.error("outputs.passby_time", '"train" needs a train of length > 0; give the vehicles a length '
                                           "or passby_time a number [s] > 0")
    if check.errors:
        raise ScenarioError(check.errors)
    return scenario


def _preset_name(check: _Checker, table: dict, where: str, known) -> Optional[str]:
    name = table["preset"]
    if name not in known:
        close = difflib.get_close_matches(str(name), list(known), n=1, cutoff=0.5)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        check.error(f"{where}.preset", f"unknown preset {name!r}{hint}; accepted: {', '.join(sorted(known))}")
        return None
    return name


def _check_values(check: _Checker, values: dict, where: str, keys, required=()) -> dict:
    """Each of ``keys`` present in ``values`` checked against its range; ``required`` must be there."""
    out = {}
    for key in keys:
        if key in values:
            got = check.number(values, key, where)
            if got is not None:
                out[key] = got
        elif key in required:
            check.error(_join(where, key), f"missing; expected {_expectation(where, key)}")
    return out


def _read_ground(check: _Checker, raw) -> Optional[GroundSpec]:
    table = check.table(raw, "ground")
    if table is None:
        return None
    check.known_keys(table, "ground", ("preset", "layers", "halfspace", "winkler"))
    if "winkler" in table:
        others = [k for k in ("preset", "layers", "halfspace") if k in table]
        if others:
            check.error("ground.winkler", f"a Winkler bed replaces the layered ground; remove {', '.join(others)}")
        winkler = check.table(table["winkler"], "ground.winkler")
        if winkler is None:
            return None
        check.known_keys(winkler, "ground.winkler", _WINKLER_KEYS)
        values = _check_values(check, {"damping": 0.0, **winkler}, "ground.winkler", _WINKLER_KEYS, ("stiffness",))
        return GroundSpec(winkler=values, origin="parameters (Winkler bed)")
    base_layers, base_halfspace, origin = [], None, "parameters"
    if "preset" in table:
        name = _preset_name(check, table, "ground", presets.GROUNDS)
        if name is None:
            return None
        base = ground_values(presets.ground(name))
        base_layers = base.get("layers", [])
        base_halfspace = base["halfspace"] if isinstance(base["halfspace"], dict) else None
        origin = f'preset "{name}" ({_preset_source(presets.GROUNDS, name)})'
    layers = []
    raw_layers = table.get("layers", [{} for _ in base_layers] if "preset" in table else None)
    if raw_layers is None:
        check.error("ground.layers", "missing: give a preset, or layers (a list of tables with "
                                     f"{', '.join(_LAYER_KEYS)}) and halfspace")
        raw_layers = []
    if not isinstance(raw_layers, list):
        check.error("ground.layers", f"must be a list of tables ([[ground.layers]]), got {_shown(raw_layers)}")
        raw_layers = []
    if "preset" in table and "layers" in table and len(raw_layers) != len(base_layers):
        check.error("ground.layers", f"with a preset, layers overrides the preset's {len(base_layers)} layer(s) "
                                     f"one for one; got {len(raw_layers)} (leave out preset to give your own layers)")
        raw_layers = raw_layers[:len(base_layers)]
    for index, raw_layer in enumerate(raw_layers):
        where = f"ground.layers[{index}]"
        layer = check.table(raw_layer, where)
        if layer is None:
            continue
        check.known_keys(layer, where, _LAYER_KEYS)
        merged = {"loss_factor": 0.0, **(base_layers[index] if "preset" in table else {}), **layer}
        layers.append(_check_values(check, merged, where, _LAYER_KEYS, _LAYER_KEYS))
    halfspace = base_halfspace
    if "halfspace" in table:
        raw = table["halfspace"]
        if raw == "rigid":
            halfspace = None
        elif isinstance(raw, dict):
            check.known_keys(raw, "ground.halfspace", _HALFSPACE_KEYS)
            merged = {"loss_factor": 0.0, **(base_halfspace or {}), **raw}
            halfspace = _check_values(check, merged, "ground.halfspace", _HALFSPACE_KEYS, _HALFSPACE_KEYS)
        else:
            check.error("ground.halfspace", f'must be a table ({", ".join(_HALFSPACE_KEYS)}) or "rigid" '
                                            f"(a rigid base), got {_shown(raw)}")
    elif "preset" not in table:
        check.error("ground.halfspace", f'missing: a table ({", ".join(_HALFSPACE_KEYS)}) or "rigid" (a rigid base)')
    if not layers and halfspace is None and not check.errors:
        check.error("ground.layers", "a rigid base needs at least one layer on it")
    return GroundSpec(tuple(layers), halfspace, origin=origin)


def _read_parameters(check: _Checker, table: dict, where: str, types: dict, preset_table: dict,
                     preset_values, extra_keys=()) -> Optional[tuple]:
    """(type, parameters, origin) of a track or a vehicle table: a preset with overrides or a type
    with every field."""
    base, origin, kind = {}, "parameters", None
    if "preset" in table:
        name = _preset_name(check, table, where, preset_table)
        if name is None:
            check.known_keys(table, where, ("preset", "type", *extra_keys,
                                            *sorted({f for cls in types.values() for f in _fields(cls)})))
            return None
        base = preset_values(name)
        kind = base.pop("type")
        origin = f'preset "{name}" ({_preset_source(preset_table, name)})'
        if "type" in table and table["type"] != kind:
            check.error(f"{where}.type", f'preset "{name}" is of type {kind!r}, got {_shown(table["type"])}; '
                                         "leave type out with a preset")
    else:
        kind = check.choice(table, "type", where, tuple(types))
    if kind is None:
        check.known_keys(table, where, ("preset", "type", *extra_keys,
                                        *sorted({f for cls in types.values() for f in _fields(cls)})))
        return None
    cls = types[kind]
    accepted = _fields(cls)
    check.known_keys(table, where, ("preset", "type", *extra_keys, *accepted))
    merged = dict(base)
    for key, value in table.items():
        if key not in accepted:
            continue
        # A partial table over a preset's suspension or contact of the same form overrides
        # those entries only ({stiffness = 4e5} keeps the preset's damping).
        old = merged.get(key)
        if isinstance(old, dict) and isinstance(value, dict) and set(value) <= set(old):
            value = {**old, **value}
        merged[key] = value
    # Track classes default every field to None (meaning "required"): only real defaults count.
    defaults = {f.name: f.default for f in fields(cls)
                if f.init and f.name not in _required_fields(cls) and f.default is not None}
    merged = {**defaults, **merged}
    values = {}
    for key in accepted:
        path = _join(where, key)
        if key not in merged:
            check.error(path, f"missing (type {kind!r} needs {', '.join(_required_fields(cls))})")
            continue
        if key in _SUSPENSION_FIELDS:
            got = _read_suspension(check, merged[key], path)
        elif key == "contact":
            got = _read_contact(check, merged[key], path)
        else:
            got = check.number(merged, key, where)
        if got is not None:
            values[key] = got
    return kind, values, origin


def _read_suspension(check: _Checker, raw, path: str) -> Optional[dict]:
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        raw = {"stiffness": raw, "damping": 0.0}
    if not isinstance(raw, dict):
        check.error(path, "must be a stiffness [N/m] or a table: {stiffness, damping} (spring and damper in "
                          "parallel, Eq. A.1), {stiffness, damping, series_stiffness} (Eq. A.2) or "
                          f"{{stiffness, loss_factor}} (hysteretic); got {_shown(raw)}")
        return None
    check.known_keys(raw, path, ("stiffness", "damping", "series_stiffness", "loss_factor"))
    if "loss_factor" in raw and ("damping" in raw or "series_stiffness" in raw):
        check.error(path, "loss_factor (a hysteretic spring) cannot be combined with damping or series_stiffness")
        return None
    keys = (("stiffness", "damping", "series_stiffness") if "series_stiffness" in raw else
            ("stiffness", "loss_factor") if "loss_factor" in raw else ("stiffness", "damping"))
    defaults = {"damping": 0.0} if keys == ("stiffness", "damping") else {}
    before = len(check.errors)
    values = _check_values(check, {**defaults, **raw}, path, keys, keys)
    if "series_stiffness" in raw and values.get("damping") == 0.0:
        check.error(f"{path}.damping", "must be > 0 [N s/m] with a series_stiffness (the Eq. A.2 damper)")
    return values if len(check.errors) == before else None


def _read_contact(check: _Checker, raw, path: str):
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        return check.number({"contact": raw}, "contact", path.rsplit(".", 1)[0])
    if not isinstance(raw, dict):
        check.error(path, f"must be a contact stiffness per wheelset [N/m] or a Hertz table "
                          f"({', '.join(_HERTZ_KEYS)}); got {_shown(raw)}")
        return None
    check.known_keys(raw, path, _HERTZ_KEYS)
    defaults = {f.name: f.default for f in fields(HertzContact) if f.name != "wheel_radius"}
    before = len(check.errors)
    values = _check_values(check, {**defaults, **raw}, path, _HERTZ_KEYS, ("wheel_radius",))
    return values if len(check.errors) == before else None


def _read_track(check: _Checker, raw) -> Optional[TrackSpec]:
    table = check.table(raw, "track")
    if table is None:
        return None
    got = _read_parameters(check, table, "track", TRACK_TYPES, presets.TRACKS,
                           lambda name: track_values(presets.track(name)))
    return None if got is None else TrackSpec(*got)


def _read_train(check: _Checker, raw) -> Optional[TrainSpec]:
    table = check.table(raw, "train")
    if table is None:
        return None
    check.known_keys(table, "train", ("vehicles", "gap", "leading_axle_position"))
    gap = check.number(table, "gap", "train", default=0.0)
    leading = check.number(table, "leading_axle_position", "train", default=0.0)
    raw_vehicles = table.get("vehicles")
    if not isinstance(raw_vehicles, list) or not raw_vehicles:
        check.error("train.vehicles", "must be a list of one or more tables ([[train.vehicles]], each a preset "
                                      f"or a type with its parameters), got {_shown(raw_vehicles)}")
        return None
    vehicles = []
    for index, raw_vehicle in enumerate(raw_vehicles):
        where = f"train.vehicles[{index}]"
        vehicle = check.table(raw_vehicle, where)
        if vehicle is None:
            continue
        count = vehicle.get("count", 1)
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            check.error(f"{where}.count", f"must be an integer >= 1, got {_shown(count)}")
            count = 1
        got = _read_parameters(check, vehicle, where, VEHICLE_TYPES, presets.VEHICLES,
                               lambda name: vehicle_values(presets.vehicle(name)), extra_keys=("count",))
        if got is not None:
            vehicles.append(VehicleSpec(got[0], got[1], count, got[2]))
    return TrainSpec(tuple(vehicles), gap, leading)


def _read_table_file(check: _Checker, path: Path, where: str) -> Optional[tuple]:
    """Two numeric columns (comma, semicolon or blank separated; '#' starts a comment)."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as problem:
        check.error(where, f"cannot read {str(path)!r} ({problem.strerror or problem})")
        return None
    first, second = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].replace(",", " ").replace(";", " ").strip()
        if not line:
            continue
        parts = line.split()
        try:
            a, b = (float(p) for p in parts)
        except ValueError:
            if not first and not any(c.isdigit() for c in parts[0]):
                continue  # a header line
            check.error(where, f"{str(path)!r} line {number}: expected two numbers, got {line!r}")
            return None
        first.append(a)
        second.append(b)
    if not first:
        check.error(where, f"{str(path)!r} holds no rows of two numbers")
        return None
    return tuple(first), tuple(second)


def _read_roughness(check: _Checker, raw, folder: Path) -> Optional[RoughnessSpec]:
    table = check.table(raw, "roughness")
    if table is None:
        return None
    check.known_keys(table, "roughness", ("preset", "wavelength_range", "file", "file_contents", "wavelengths",
                                          "levels", "wavenumbers", "psd", "sides", "unit"))
    given = [k for k in _ROUGHNESS_SOURCES if k in table]
    if len(given) != 1:
        check.error("roughness", f"give exactly one of {', '.join(_ROUGHNESS_SOURCES)}; got "
                                 f"{', '.join(given) if given else 'none'}")
        return None
    sides = check.choice(table, "sides", "roughness", ("one", "two"), default="one")
    unit = check.choice(table, "unit", "roughness", ("cycle/m", "rad/m"), default="cycle/m")
    source = given[0]
    if source == "preset":
        from .presets.roughness_spectra import ROUGHNESS
        name = _preset_name(check, table, "roughness", ROUGHNESS)
        window = check.numbers(table, "wavelength_range", "roughness", minimum_count=2)
        if window is not None and len(window) != 2:
            check.error("roughness.wavelength_range", f"must be [shortest, longest] [m], got {list(window)}")
        return None if name is None else RoughnessSpec(preset=name, wavelength_range=window,
                                                       origin=f'preset "{name}"')
    if source == "file":
        contents = check.choice(table, "file_contents", "roughness", ("band_levels", "psd"), default="band_levels")
        name = table["file"]
        if not isinstance(name, str):
            check.error("roughness.file", f"must be a file name (a string), got {_shown(name)}")
            return None
        path = Path(name) if Path(name).is_absolute() else folder / name
        columns = _read_table_file(check, path, "roughness.file")
        if columns is None or contents is None:
            return None
        if contents == "band_levels":
            return RoughnessSpec(wavelengths=columns[0], levels=columns[1], origin=f"band levels read from {path}")
        return RoughnessSpec(wavenumbers=columns[0], psd=columns[1], sides=sides, unit=unit,
                             origin=f"PSD read from {path}")
    if source == "wavelengths":
        wavelengths = check.numbers(table, "wavelengths", "roughness")
        levels = check.numbers(table, "levels", "roughness")
        if "levels" not in table:
            check.error("roughness.levels", "missing: one level [dB re 1 um] per wavelength")
        return RoughnessSpec(wavelengths=wavelengths, levels=levels, origin="band levels")
    wavenumbers = check.numbers(table, "wavenumbers", "roughness", minimum_count=2)
    psd = check.numbers(table, "psd", "roughness", minimum_count=2)
    if "psd" not in table:
        check.error("roughness.psd", "missing: one PSD value per wavenumber")
    return RoughnessSpec(wavenumbers=wavenumbers, psd=psd, sides=sides, unit=unit, origin="PSD table")


def _read_outputs(check: _Checker, raw) -> OutputSpec:
    table = check.table(raw, "outputs") or {}
    check.known_keys(table, "outputs", ("reference_velocity", "bands", "passby_time", "folder"))
    v0 = check.number(table, "reference_velocity", "outputs", default=DEFAULT_REFERENCE_VELOCITY)
    bands = check.numbers(table, "bands", "outputs", default=DEFAULT_BANDS, minimum_count=2)
    if bands is not None:
        from .third_octave_bands import ThirdOctaveBands
        if len(bands) != 2:
            check.error("outputs.bands", f"must be [first, last] band centres [Hz], got {list(bands)}")
        else:
            check.build("outputs.bands", lambda: ThirdOctaveBands(*bands))
    passby = table.get("passby_time", "train")
    if passby != "train":
        passby = check.number(table, "passby_time", "outputs")
        if passby is None:
            check.errors[-1] += ' (or "train": train length / speed)'
    folder = table.get("folder", DEFAULT_FOLDER)
    if not isinstance(folder, str) or not folder:
        check.error("outputs.folder", f"must be a folder name (a string), got {_shown(folder)}")
        folder = DEFAULT_FOLDER
    return OutputSpec(v0 if v0 is not None else DEFAULT_REFERENCE_VELOCITY,
                      tuple(bands) if bands is not None and len(bands) == 2 else DEFAULT_BANDS,
                      passby if passby is not None else "train", folder)
