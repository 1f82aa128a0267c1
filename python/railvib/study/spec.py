"""Study files: a base scenario, the axes to sweep, a soil Monte Carlo and track options.

A study file (TOML, ``docs/study.md`` lists every key) names a base scenario (inline, as the
tables of a scenario file under ``[scenario]``, or ``base = "scenario.toml"``), axes whose
values replace one part of it (``speeds``, ``distances``, ``tracks``, ``vehicles``, ``trains``,
``grounds``, ``roughness``), a Monte Carlo over the soil (``[monte_carlo]``) and a comparison
of track options (``[mitigation]``). Reading one (:func:`read_study`) checks every key, and
every scenario the axes make, before anything is computed: :class:`StudyError` (a
:class:`railvib.scenario.ScenarioError`, so ``railvib study`` exits with code 2) names the file
and the key of each problem.

The study becomes a list of :class:`Case`, one per prediction (``predict`` call): the cross
product of the axes, the options and the samples, one case per speed, all receivers in one
case (as ``railvib run`` does). Each case carries its resolved inputs (a scenario document
with every value explicit, the settings, the railvib version) and their SHA-256, which names
its result on disk: a case whose inputs did not change is never recomputed, and one whose
inputs changed is never mixed with an old result.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from ..scenario import ScenarioError, parse_scenario
from ..scenario.reading import read_toml
from ..scenario.checker import Checker, shown
from ..version import __version__, build_fingerprint
from .sampling import DISTRIBUTIONS, VARIABLES, MonteCarlo, Variable

__all__ = ["AXES", "Case", "Study", "StudyError", "parse_study", "read_study"]

#: The axes a study may sweep: key in [axes] -> the dimension name in the results.
AXES = {"tracks": "track", "vehicles": "vehicle", "trains": "train", "grounds": "ground",
        "roughness": "roughness", "speeds": "speed", "distances": "distance"}
#: The order of the dimensions of the results (those present), the band last.
DIMENSIONS = ("track", "option", "vehicle", "train", "ground", "roughness", "sample", "speed", "distance", "band")
#: predict's discretisation options a study may set (docs/study.md); threads is always 1.
SETTINGS = {"frequencies_per_band": int, "quadrature_points": int, "force_points_per_decade": int,
            "ground_tolerance": float}
DEFAULT_FOLDER = "study-output"
_TOP_KEYS = ("title", "base", "scenario", "axes", "monte_carlo", "mitigation", "settings", "outputs")
_SCENARIO_SECTIONS = ("title", "speeds", "receivers", "ground", "track", "train", "roughness", "outputs")


class StudyError(ScenarioError):
    """Problems in a study file: ``errors`` holds one message per problem (file, key, what is accepted)."""


@dataclass(frozen=True)
class Case:
    """One prediction of a study: ``index`` its position along ``Study.dims`` (without distance
    and band), ``inputs`` its resolved inputs (JSON-able: a scenario document with one speed,
    the settings, the version), ``digest`` their SHA-256, ``group`` the k_G table it reads (a
    digest of the ground and the track's contact width)."""

    index: tuple
    inputs: dict
    digest: str
    group: str


@dataclass(frozen=True)
class Study:
    """A resolved study: ``coords`` maps each dimension (``dims``, band excluded) to its labels;
    ``cases`` in row-major order over ``dims[:-2]``; ``reference`` the reference option of a
    mitigation study (None otherwise)."""

    title: str
    source: str
    dims: tuple
    coords: dict
    cases: tuple
    bands: tuple
    reference_velocity: float
    folder: str
    settings: dict
    monte_carlo: Optional[MonteCarlo] = None
    reference: Optional[str] = None
    samples: dict = field(default_factory=dict)

    @property
    def case_dims(self) -> tuple:
        return tuple(d for d in self.dims if d not in ("distance", "band"))

    @property
    def shape(self) -> tuple:
        return tuple(len(self.coords[d]) for d in self.case_dims)

    @property
    def digest(self) -> str:
        """A digest of every case's inputs: the study's identity."""
        return hashlib.sha256("".join(c.digest for c in self.cases).encode()).hexdigest()[:16]


def read_study(path) -> Study:
    """Read and resolve a study file; StudyError naming the file and every bad key."""
    path = Path(path)
    return parse_study(read_toml(path, "study", StudyError), source=str(path), folder=path.parent)


def parse_study(document: dict, source: str = "<study>", folder=None) -> Study:
    """Resolve a parsed study document (a dict as tomllib returns it); folder: where ``base``
    and roughness files are looked up."""
    folder = Path(folder) if folder is not None else Path.cwd()
    check = Checker(source)
    check.known_keys(document, "", _TOP_KEYS)
    title = document.get("title", "")
    if not isinstance(title, str):
        check.error("title", f"must be a string, got {shown(title)}")
        title = ""
    base, base_folder = _base_document(check, document, folder)
    settings = _read_settings(check, document.get("settings", {}))
    outputs = check.table(document.get("outputs", {}), "outputs") or {}
    check.known_keys(outputs, "outputs", ("folder",))
    out_folder = outputs.get("folder", DEFAULT_FOLDER)
    if not isinstance(out_folder, str) or not out_folder:
        check.error("outputs.folder", f"must be a folder name (a string), got {shown(out_folder)}")
    axes = _read_axes(check, document.get("axes", {}))
    options, reference = _read_mitigation(check, document.get("mitigation"), "tracks" in axes)
    monte_carlo = _read_monte_carlo(check, document.get("monte_carlo"))
    if check.errors:
        raise StudyError(check.errors)

    # The base scenario, resolved once: its speeds and receivers are the default axes.
    scenario = _resolve(check, base, base_folder, "scenario")
    if scenario is None:
        raise StudyError(check.errors)
    speeds = axes.pop("speeds", [(f"{v:g}", v) for v in scenario.speeds])
    distances = axes.pop("distances", [(f"{v:g}", v) for v in scenario.distances])

    # Every combination of the scenario-part axes (and the track options), resolved and checked.
    parts = [(AXES[k], v) for k, v in axes.items()]
    if options is not None:
        parts.insert(0, ("option", options))
    parts.sort(key=lambda item: DIMENSIONS.index(item[0]))
    resolved = {}
    for combination in itertools.product(*[range(len(values)) for _, values in parts]):
        raw = copy.deepcopy(base)
        where = []
        for (dim, values), i in zip(parts, combination):
            label, value = values[i]
            _apply(raw, dim, value)
            where.append(f"{_axis_key(dim)}[{i}] ({label})")
        got = _resolve(check, raw, base_folder, ", ".join(where) or "scenario")
        if got is not None:
            resolved[combination] = got
    if check.errors:
        raise StudyError(check.errors)

    samples = {}
    if monte_carlo is not None:
        for combination, got in resolved.items():
            ground = got.ground  # always layered: scenario files refuse a Winkler bed
            if len(monte_carlo.layers) > len(ground.layers):
                check.error("monte_carlo.layers", f"{len(monte_carlo.layers)} layer(s) given, the ground "
                                                  f"({ground.origin}) has {len(ground.layers)}")
                break
            if monte_carlo.halfspace is not None and ground.halfspace is None:
                check.error("monte_carlo.halfspace", "the ground has a rigid base, not a half-space")
                break
        if check.errors:
            raise StudyError(check.errors)

    dims = [dim for dim, _ in parts] + (["sample"] if monte_carlo is not None else []) + ["speed", "distance",
                                                                                          "band"]
    coords = {dim: [label for label, _ in values] for dim, values in parts}
    if monte_carlo is not None:
        coords["sample"] = list(range(monte_carlo.samples))
    coords["speed"] = [float(v) for _, v in speeds]
    coords["distance"] = [float(v) for _, v in distances]

    cases = []
    sample_grounds = {}
    for combination, got in resolved.items():
        doc = got.document()
        doc.pop("title", None)
        doc["outputs"].pop("folder", None)
        doc["receivers"] = {"distances": coords["distance"]}
        grounds = [doc["ground"]]
        if monte_carlo is not None:
            key = json.dumps(doc["ground"], sort_keys=True)
            if key not in sample_grounds:
                sample_grounds[key] = monte_carlo.ground_samples(doc["ground"])
            grounds = sample_grounds[key]
            samples[combination] = grounds
        contact = doc["track"]["contact_width"]
        for s, ground in enumerate(grounds):
            for v, speed in enumerate(coords["speed"]):
                inputs = {"scenario": {**doc, "ground": ground, "speeds": [speed]}, "settings": settings,
                          "railvib": __version__, "build": build_fingerprint()}
                text = json.dumps(inputs, sort_keys=True)
                group = hashlib.sha256(json.dumps([ground, contact], sort_keys=True).encode()).hexdigest()[:16]
                index = combination + ((s,) if monte_carlo is not None else ()) + (v,)
                cases.append(Case(index, inputs, hashlib.sha256(text.encode()).hexdigest()[:32], group))
    cases.sort(key=lambda c: c.index)
    return Study(title=title or scenario.title, source=source, dims=tuple(dims), coords=coords, cases=tuple(cases),
                 bands=tuple(scenario.outputs.bands), reference_velocity=scenario.outputs.reference_velocity,
                 folder=out_folder, settings=settings, monte_carlo=monte_carlo, reference=reference,
                 samples=samples)


# -- the pieces -----------------------------------------------------------------------------


def _base_document(check: Checker, document: dict, folder: Path):
    """The raw scenario document: ``base`` (a file) with ``[scenario]`` tables replacing its sections."""
    base, base_folder = {}, folder
    if "base" in document:
        name = document["base"]
        if not isinstance(name, str) or not name:
            check.error("base", f"must be a scenario file name (a string), got {shown(name)}")
        else:
            path = Path(name) if Path(name).is_absolute() else folder / name
            try:
                base = tomllib.loads(path.read_text(encoding="utf-8"))
                base_folder = path.parent
            except OSError as problem:
                check.error("base", f"cannot read {str(path)!r} ({problem.strerror or problem})")
            except (tomllib.TOMLDecodeError, UnicodeDecodeError) as problem:
                check.error("base", f"{str(path)!r} is not valid TOML: {problem}")
    inline = document.get("scenario", {})
    if check.table(inline, "scenario") is not None:
        check.known_keys(inline, "scenario", _SCENARIO_SECTIONS)
        base = {**base, **inline}
    return base, base_folder


def _resolve(check: Checker, raw: dict, folder: Path, where: str):
    """A scenario document resolved, its problems recorded with ``where`` in front."""
    try:
        return parse_scenario(raw, source=f"{check.source}: {where}", folder=folder)
    except ScenarioError as problem:
        check.errors.extend(problem.errors)
        return None


def _axis_key(dim: str) -> str:
    return "mitigation.options" if dim == "option" else "axes." + next(k for k, d in AXES.items() if d == dim)


def _apply(raw: dict, dim: str, value) -> None:
    """Put an axis value (a preset name or a table of a scenario section) into a scenario document."""
    if dim in ("track", "option", "ground", "roughness"):
        raw[dim if dim != "option" else "track"] = value
    elif dim == "vehicle":
        train = dict(raw.get("train", {}))
        train["vehicles"] = [value]
        raw["train"] = train
    elif dim == "train":
        raw["train"] = value


def _labelled(check: Checker, key: str, raw) -> Optional[list]:
    """An axis's values as (label, value): a preset name, or a table (``name`` the label)."""
    if not isinstance(raw, list) or not raw:
        check.error(key, f"must be a non-empty list of preset names or tables, got {shown(raw)}")
        return None
    out, labels = [], set()
    for i, value in enumerate(raw):
        if isinstance(value, str):
            label, value = value, {"preset": value}
        elif isinstance(value, dict):
            value = dict(value)
            label = value.pop("name", f"{key.rsplit('.', 1)[-1]}[{i}]")
            if not isinstance(label, str):
                check.error(f"{key}[{i}].name", f"must be a string, got {shown(label)}")
                continue
        else:
            check.error(f"{key}[{i}]", f"must be a preset name (a string) or a table, got {shown(value)}")
            continue
        if label in labels:
            check.error(f"{key}[{i}]", f"the label {label!r} is used twice; give the tables distinct names")
        labels.add(label)
        out.append((label, value))
    return out


def _read_axes(check: Checker, raw) -> dict:
    table = check.table(raw, "axes")
    if table is None:
        return {}
    check.known_keys(table, "axes", tuple(AXES))
    if "vehicles" in table and "trains" in table:
        check.error("axes.trains", "give vehicles or trains, not both (a vehicle is a one-vehicle train)")
    axes = {}
    for key in AXES:
        if key not in table:
            continue
        if key in ("speeds", "distances"):
            values = check.numbers(table, key, "", minimum_count=1) if isinstance(table[key], list) else None
            if not isinstance(table[key], list) or not table[key]:
                check.error(f"axes.{key}", f"must be a non-empty list of numbers [m/s or m], got {shown(table[key])}")
                continue
            if values is not None:
                if any(v <= 0 for v in values):
                    check.error(f"axes.{key}", f"every value must be > 0, got {list(values)}")
                elif len(set(values)) != len(values):
                    check.error(f"axes.{key}", f"a value is given twice: {list(values)}")
                else:
                    axes[key] = [(f"{v:g}", v) for v in values]
            else:
                check.errors[-1] = check.errors[-1].replace(f": {key}", f": axes.{key}", 1)
            continue
        values = _labelled(check, f"axes.{key}", table[key])
        if values is not None:
            if key == "trains":
                for i, (_, value) in enumerate(values):
                    if "preset" in value:
                        check.error(f"axes.trains[{i}]", "a train is a table ([train] of a scenario: vehicles, "
                                                         "gap, ...); a preset name is a vehicle (axes.vehicles)")
            axes[key] = values
    return axes


def _read_mitigation(check: Checker, raw, has_tracks: bool):
    if raw is None:
        return None, None
    table = check.table(raw, "mitigation")
    if table is None:
        return None, None
    check.known_keys(table, "mitigation", ("options", "reference"))
    if has_tracks:
        check.error("mitigation", "axes.tracks and mitigation both set the track; give the tracks as "
                                  "mitigation.options")
    options = table.get("options")
    if not isinstance(options, list) or len(options) < 2:
        check.error("mitigation.options", "must be a list of two or more track options ([[mitigation.options]] "
                                          f"with name and track), got {shown(options)}")
        return None, None
    out = []
    for i, option in enumerate(options):
        where = f"mitigation.options[{i}]"
        if check.table(option, where) is None:
            continue
        check.known_keys(option, where, ("name", "track"))
        name, track = option.get("name"), option.get("track")
        if not isinstance(name, str) or not name:
            check.error(f"{where}.name", f"must be a string, got {shown(name)}")
            continue
        if isinstance(track, str):
            track = {"preset": track}
        if not isinstance(track, dict):
            check.error(f"{where}.track", f"must be a track preset name or a [track] table, got {shown(track)}")
            continue
        out.append((name, track))
    names = [n for n, _ in out]
    if len(set(names)) != len(names):
        check.error("mitigation.options", f"option names must be distinct, got {names}")
    reference = table.get("reference", names[0] if names else None)
    if reference not in names:
        check.error("mitigation.reference", f"{reference!r} is not an option; accepted: {', '.join(map(repr, names))}")
    return out, reference


def _read_variable(check: Checker, raw, where: str, name: str) -> Optional[Variable]:
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        raw = {"cov": raw}
    if not isinstance(raw, dict):
        check.error(where, f"must be a coefficient of variation (a number >= 0) or a table {{distribution, cov, "
                           f"minimum, maximum}}, got {shown(raw)}")
        return None
    check.known_keys(raw, where, ("distribution", "cov", "minimum", "maximum"))
    distribution = check.choice(raw, "distribution", where, DISTRIBUTIONS, default="lognormal")
    before = len(check.errors)
    values = {}
    for key in ("cov", "minimum", "maximum"):
        if key not in raw:
            continue
        value = raw[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            check.error(f"{where}.{key}", f"must be a finite number, got {shown(value)}")
            continue
        values[key] = float(value)
    if "cov" not in raw:
        check.error(f"{where}.cov", "missing; expected the coefficient of variation, a number >= 0")
    elif "cov" in values and values["cov"] < 0:
        check.error(f"{where}.cov", f"must be >= 0 (a coefficient of variation), got {values['cov']!r}")
    low, high = values.get("minimum"), values.get("maximum")
    if low is not None and high is not None and not low < high:
        check.error(f"{where}.minimum", f"must be < maximum, got {low!r} >= {high!r}")
    # A thickness, density or s-wave speed must stay > 0, a loss factor >= 0: a normal
    # distribution reaches any value, so it needs a minimum that keeps it in range.
    floor_ok = (lambda v: v >= 0) if name == "loss_factor" else (lambda v: v > 0)
    if distribution == "normal" and values.get("cov", 0) > 0 and (low is None or not floor_ok(low)):
        bound = ">= 0" if name == "loss_factor" else "> 0"
        check.error(f"{where}.minimum", f"a normal {name} can go {'< 0' if name == 'loss_factor' else '<= 0'}: give "
                                        f"minimum {bound} (samples are truncated by the inverse CDF, not rejected) "
                                        'or distribution = "lognormal"')
    if distribution == "lognormal" and low is not None and low <= 0:
        check.error(f"{where}.minimum", f"must be > 0 for a lognormal, got {low!r} (or leave it out)")
    if len(check.errors) != before or distribution is None:
        return None
    return Variable(distribution, values["cov"], low, high)


def _read_material(check: Checker, raw, where: str, halfspace: bool) -> Optional[dict]:
    table = check.table(raw, where)
    if table is None:
        return None
    accepted = tuple(v for v in VARIABLES if not (halfspace and v == "thickness"))
    check.known_keys(table, where, accepted)
    out = {}
    for name in accepted:
        if name in table:
            got = _read_variable(check, table[name], f"{where}.{name}", name)
            if got is not None:
                out[name] = got
    return out


def _read_monte_carlo(check: Checker, raw) -> Optional[MonteCarlo]:
    if raw is None:
        return None
    table = check.table(raw, "monte_carlo")
    if table is None:
        return None
    check.known_keys(table, "monte_carlo", ("samples", "seed", "layers", "halfspace", "correlation"))
    samples = table.get("samples")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        check.error("monte_carlo.samples", f"must be an integer >= 1, got {shown(samples)}")
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        check.error("monte_carlo.seed", f"must be an integer >= 0, got {shown(seed)}")
    raw_layers = table.get("layers", [])
    if not isinstance(raw_layers, list):
        check.error("monte_carlo.layers", f"must be a list of tables ([[monte_carlo.layers]], one per ground layer "
                                          f"from the surface down), got {shown(raw_layers)}")
        raw_layers = []
    layers = [_read_material(check, layer, f"monte_carlo.layers[{i}]", False) for i, layer in enumerate(raw_layers)]
    halfspace = (_read_material(check, table["halfspace"], "monte_carlo.halfspace", True)
                 if "halfspace" in table else None)
    count = len(layers) + (halfspace is not None)
    correlation = None
    if "correlation" in table:
        correlation = _read_correlation(check, table["correlation"], count)
    if check.errors:
        return None
    if not any(layers) and not halfspace:
        check.error("monte_carlo", "no random variable: give [[monte_carlo.layers]] or [monte_carlo.halfspace] "
                                   f"with one of {', '.join(VARIABLES)}")
        return None
    return MonteCarlo(samples, seed, tuple(layer or {} for layer in layers), halfspace, correlation)


def _read_correlation(check: Checker, raw, count: int) -> Optional[np.ndarray]:
    """A number rho (corr(i, j) = rho^|i - j|: neighbours most alike) or a full matrix."""
    where = "monte_carlo.correlation"
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        if not -1.0 < raw < 1.0:
            check.error(where, f"must be in (-1, 1) (corr(i, j) = rho^|i - j| between layers i, j), got {raw!r}")
            return None
        index = np.arange(count)
        matrix = float(raw) ** np.abs(index[:, None] - index[None, :])
    else:
        try:
            matrix = np.array(raw, dtype=float)
        except (TypeError, ValueError):
            matrix = None
        if matrix is None or matrix.shape != (count, count):
            check.error(where, f"must be a number in (-1, 1) or a {count} x {count} matrix (the random layers, the "
                               f"half-space last), got {shown(raw)}")
            return None
        if not np.allclose(matrix, matrix.T) or not np.allclose(np.diag(matrix), 1.0):
            check.error(where, "must be symmetric with ones on the diagonal")
            return None
    try:
        np.linalg.cholesky(matrix)
    except np.linalg.LinAlgError:
        check.error(where, "is not positive definite (not a correlation matrix)")
        return None
    return matrix


def _read_settings(check: Checker, raw) -> dict:
    table = check.table(raw, "settings") or {}
    check.known_keys(table, "settings", tuple(SETTINGS))
    out = {}
    for key, kind in SETTINGS.items():
        if key not in table:
            continue
        value = table[key]
        if kind is int:
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                check.error(f"settings.{key}", f"must be an integer >= 1, got {shown(value)}")
                continue
        elif isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value <= 0.1:
            check.error(f"settings.{key}", f"must be a number in (0, 0.1], got {shown(value)}")
            continue
        out[key] = kind(value)
    return out
