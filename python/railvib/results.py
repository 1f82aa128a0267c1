"""Results of a prediction as files and tables: CSV and JSON (no extra dependency), pandas and
xarray (optional extras, imported only when asked for) and NetCDF.

Everything here takes *prediction-like* objects: anything with

- ``band_centres`` (n_bands,) exact one-third-octave mid-band frequencies [Hz];
- ``level_total``, ``level_quasistatic``, ``level_dynamic`` (n_receivers, n_bands)
  [dB re ``reference_velocity``];
- ``passby_time`` T [s] and ``reference_velocity`` v0 [m/s];
- optionally ``exposure_*`` (the same energies over ``reference_time`` T0 = 1 s; else derived
  from the levels, L_E = L + 10 lg(T / T0)), ``level_error`` (n_receivers, n_bands) [dB], the
  estimated discretisation error of the total level and exposure (inf where the band's energy
  is unbounded in the model), ``roughness_coverage`` (n_bands,), ``distances``
  [m] and ``speed`` [m/s] (else pass them), and spectra: ``frequency`` (n_frequency,) [Hz]
  with any of :data:`SPECTRUM_NAMES` (n_receivers, n_frequency), the two-sided velocity
  energy spectra of the passby [(m/s)^2/Hz^2] (paper Eq. 34).

What is written besides the band levels (docs/scenario.md, 'What railvib run writes'):

- the overall levels ``overall_<level>``: the energy sum over the bands, 10 lg sum_b
  10^(L_b/10), of each level and exposure level (one number per speed and receiver);
- the spectra under names that say what they are (:data:`EXPORTED_SPECTRA`): the one-sided
  velocity PSD over the passby time, ``velocity_psd_one_sided_*`` = 2 (2 pi f)^2 P_w / T
  [(m/s)^2/Hz], whose integral over a band is the band's mean-square velocity (the band level
  is 10 lg(integral / v0^2)), and the two-sided energy spectral density of the passby,
  ``velocity_esd_two_sided_*`` = (2 pi f)^2 P_w [(m/s)^2/Hz^2] (integrated over f > 0 it gives
  half the band energy: 3.01 dB low if read as one-sided).

Several speeds are several predictions, given as a list with their speeds.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Optional

import numpy as np

from .third_octave_bands import band_index, nominal_value, total_level

__all__ = ["EXPORTED_SPECTRA", "LEVEL_NAMES", "SPECTRUM_NAMES", "to_dataframe", "to_netcdf", "to_xarray",
           "write_csv", "write_json", "write_spectra_csv"]

#: The level attributes, in the order they are written.
LEVEL_NAMES = ("level_total", "level_quasistatic", "level_dynamic")
#: The exposure levels (the same band energies over T0 = 1 s), in the order they are written.
EXPOSURE_NAMES = ("exposure_total", "exposure_quasistatic", "exposure_dynamic")
#: The overall levels over the bands, one per level and exposure level.
OVERALL_NAMES = tuple(f"overall_{name}" for name in LEVEL_NAMES + EXPOSURE_NAMES)
#: The spectrum attributes read from a prediction (with ``frequency``): the two-sided velocity
#: energy spectral densities of the passby (2 pi f)^2 P_w [(m/s)^2/Hz^2], paper Eq. 34.
SPECTRUM_NAMES = ("velocity_total", "velocity_quasistatic", "velocity_dynamic")
#: The unit of those spectra.
VELOCITY_SPECTRUM_UNIT = "(m/s)^2/Hz^2"
#: The spectra written, {name: (unit, what it is)}; each exists for _total, _quasistatic and
#: _dynamic. The PSD first: it is what a user integrates.
EXPORTED_SPECTRA = {
    "velocity_psd_one_sided": ("(m/s)^2/Hz", "one-sided power spectral density of the vertical velocity over the "
                               "passby time T, 2 (2 pi f)^2 P_w / T: its integral over a band is the band's mean-square "
                               "velocity, and 10 lg(integral / v0^2) the band level"),
    "velocity_esd_two_sided": (VELOCITY_SPECTRUM_UNIT, "two-sided energy spectral density of the vertical velocity over "
                               "the whole passby, (2 pi f)^2 P_w (paper Eq. 34), even in f: the band energy is twice its "
                               "integral over the band's positive frequencies"),
}
#: The reference time of the exposure level when a prediction does not say [s].
REFERENCE_TIME = 1.0


def _as_list(predictions) -> list:
    return list(predictions) if isinstance(predictions, (list, tuple)) else [predictions]


def _collect(predictions, speeds, distances):
    """(predictions, speeds [m/s], distances [m]) with the lengths checked."""
    predictions = _as_list(predictions)
    if not predictions:
        raise ValueError("predictions must hold at least one prediction")
    if speeds is None:
        speeds = [getattr(p, "speed", None) for p in predictions]
        if any(s is None for s in speeds):
            raise ValueError("speeds [m/s] must be given: the predictions do not carry their speed")
    speeds = [float(s) for s in np.atleast_1d(speeds)]
    if len(speeds) != len(predictions):
        raise ValueError(f"speeds must have one value per prediction ({len(predictions)}), got {len(speeds)}")
    if distances is None:
        distances = getattr(predictions[0], "distances", None)
        if distances is None:
            raise ValueError("distances [m] must be given: the predictions do not carry their receivers")
    distances = [float(d) for d in np.atleast_1d(distances)]
    for p in predictions:
        shape = np.shape(p.level_total)
        if shape != (len(distances), len(p.band_centres)):
            raise ValueError(f"level_total has shape {shape}, expected (n_receivers, n_bands) = "
                             f"({len(distances)}, {len(p.band_centres)})")
    return predictions, speeds, distances


def _same_bands(predictions) -> None:
    """The predictions of one table (JSON, xarray) must share their bands."""
    first = np.asarray(predictions[0].band_centres, float)
    for p in predictions[1:]:
        centres = np.asarray(p.band_centres, float)
        if centres.shape != first.shape or not np.allclose(centres, first, rtol=1e-12):
            raise ValueError("band_centres: the predictions must share their bands to be written together, got "
                             f"{first.size} bands from {first[0]:.4g} Hz and {centres.size} from {centres[0]:.4g} Hz")


def _nominal(centres) -> list:
    return [float(v) for v in np.atleast_1d(nominal_value(band_index(np.asarray(centres, float), "band_centres")))]


def _exposures(prediction) -> dict:
    """{exposure name: (n_receivers, n_bands)}: the prediction's own, or from the levels."""
    shift = 10.0 * math.log10(float(prediction.passby_time) / float(getattr(prediction, "reference_time",
                                                                            REFERENCE_TIME)))
    out = {}
    for level, name in zip(LEVEL_NAMES, EXPOSURE_NAMES):
        value = getattr(prediction, name, None)
        out[name] = np.asarray(getattr(prediction, level), float) + shift if value is None else np.asarray(value, float)
    return out


def _band_values(prediction) -> dict:
    """The per-band levels and exposure levels, {name: (n_receivers, n_bands)}."""
    return {**{name: np.asarray(getattr(prediction, name), float) for name in LEVEL_NAMES}, **_exposures(prediction)}


def _overall(prediction) -> dict:
    """{overall_<name>: (n_receivers,)}: the energy sum over the bands of each level."""
    with np.errstate(divide="ignore"):
        return {f"overall_{name}": total_level(value, axis=-1) for name, value in _band_values(prediction).items()}


def _level_error(prediction) -> Optional[np.ndarray]:
    value = getattr(prediction, "level_error", None)
    return None if value is None else np.asarray(value, float)


def _coverage(prediction) -> Optional[np.ndarray]:
    value = getattr(prediction, "roughness_coverage", None)
    return None if value is None else np.asarray(value, float)


def _spectra(prediction) -> dict:
    """{exported name: (n_receivers, n_frequency)}, or {} without spectra (EXPORTED_SPECTRA)."""
    if getattr(prediction, "frequency", None) is None:
        return {}
    out = {}
    time = float(prediction.passby_time)
    for name in SPECTRUM_NAMES:
        value = getattr(prediction, name, None)
        if value is None:
            continue
        part = name.split("_", 1)[1]
        esd = np.real(np.asarray(value))
        out[f"velocity_psd_one_sided_{part}"] = 2.0 * esd / time
        out[f"velocity_esd_two_sided_{part}"] = esd
    order = [f"{kind}_{name.split('_', 1)[1]}" for kind in EXPORTED_SPECTRA for name in SPECTRUM_NAMES]
    return {name: out[name] for name in order if name in out}


def _spectrum_unit(name: str) -> str:
    return EXPORTED_SPECTRA[name.rsplit("_", 1)[0]][0]


def _spectrum_descriptions(names) -> dict:
    return {name: {"unit": _spectrum_unit(name), "meaning": EXPORTED_SPECTRA[name.rsplit("_", 1)[0]][1]}
            for name in names}


def _level_unit(prediction) -> str:
    return f"dB re {float(prediction.reference_velocity):g} m/s"


# -- CSV and JSON -----------------------------------------------------------------------------


def level_rows(predictions, speeds=None, distances=None) -> list:
    """One dict per (speed, receiver, band): the rows of :func:`write_csv` (keys with units)."""
    predictions, speeds, distances = _collect(predictions, speeds, distances)
    rows = []
    for p, speed in zip(predictions, speeds):
        nominal = _nominal(p.band_centres)
        values = _band_values(p)
        overall = _overall(p)
        coverage = _coverage(p)
        error = _level_error(p)
        for i, distance in enumerate(distances):
            for j, centre in enumerate(p.band_centres):
                rows.append({"speed [m/s]": speed, "distance [m]": distance, "band [Hz]": nominal[j],
                             "band centre [Hz]": float(centre),
                             **{f"{name} [dB]": float(value[i, j]) for name, value in values.items()},
                             # blank where the prediction does not say; inf where unbounded
                             "level_error [dB]": "" if error is None else float(error[i, j]),
                             # blank where the prediction does not say (a prediction-like object)
                             "roughness_coverage [-]": "" if coverage is None else float(coverage[j]),
                             **{f"{name} [dB]": float(value[i]) for name, value in overall.items()},
                             "passby_time [s]": float(p.passby_time),
                             "reference_velocity [m/s]": float(p.reference_velocity)})
    return rows


def write_csv(path, predictions, speeds=None, distances=None) -> Path:
    """One-third-octave levels as CSV, one row per (speed, receiver, band); returns the path.

    Columns: speed [m/s], distance [m] (receiver from the track centreline), band [Hz]
    (nominal label), band centre [Hz] (exact), level_total / level_quasistatic / level_dynamic
    [dB re reference_velocity] over the passby time, exposure_total / _quasistatic / _dynamic
    [dB re reference_velocity] (the same energy over T0 = 1 s), level_error [dB] (the estimated
    discretisation error of level_total and exposure_total; inf where the band's energy is
    unbounded in the model: an undamped track-ground wave), roughness_coverage [-] (the
    fraction of the band's wavelengths c/f the roughness covers: below 1 the dynamic part is
    incomplete), overall_level_* and overall_exposure_* [dB] (the energy sum over the bands,
    the same on every row of a speed and receiver), passby_time [s], reference_velocity [m/s].
    """
    rows = level_rows(predictions, speeds, distances)
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def _unique_frequencies(frequency, *values):
    """The grid with points closer than 1e-12 (relative) to the one before dropped, and the
    values' matching columns: a band edge is written once."""
    f = np.asarray(frequency, dtype=float)
    keep = np.concatenate([[True], np.diff(f) > 1e-12 * np.abs(f[1:])]) if f.size else np.zeros(0, bool)
    return (f[keep], *(v[..., keep] for v in values))


def write_spectra_csv(path, predictions, speeds=None, distances=None) -> Optional[Path]:
    """Narrow-band spectra as CSV, one row per (speed, receiver, frequency); None (no file)
    when the predictions carry no spectra.

    Columns speed [m/s], distance [m], frequency [Hz] (each once) and the
    :data:`EXPORTED_SPECTRA` of each part, named with their unit: velocity_psd_one_sided_*
    [(m/s)^2/Hz] (integrate these over a band for its mean-square velocity) and
    velocity_esd_two_sided_* [(m/s)^2/Hz^2].
    """
    predictions, speeds, distances = _collect(predictions, speeds, distances)
    if not _spectra(predictions[0]):
        return None
    path = Path(path)
    names = list(_spectra(predictions[0]))
    with path.open("w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(["speed [m/s]", "distance [m]", "frequency [Hz]"]
                        + [f"{n} [{_spectrum_unit(n)}]" for n in names])
        for p, speed in zip(predictions, speeds):
            spectra = _spectra(p)
            frequency, *columns = _unique_frequencies(p.frequency, *(spectra[n] for n in names))
            for i, distance in enumerate(distances):
                for j, f in enumerate(frequency):
                    writer.writerow([speed, distance, repr(float(f))] + [repr(float(c[i, j])) for c in columns])
    return path


def _finite_or_none(array) -> list:
    """Nested lists with NaN/inf as None: JSON has no NaN (a level of an empty band is -inf)."""
    out = np.asarray(array, dtype=float).tolist()

    def clean(x):
        if isinstance(x, list):
            return [clean(v) for v in x]
        return x if math.isfinite(x) else None
    return clean(out)


def results_document(predictions, speeds=None, distances=None, metadata: Optional[dict] = None) -> dict:
    """The JSON document of :func:`write_json` as a dict."""
    predictions, speeds, distances = _collect(predictions, speeds, distances)
    _same_bands(predictions)
    first = predictions[0]
    spectra = _spectra(first)
    document = {
        "units": {"speed": "m/s", "distance": "m", "band_centres": "Hz", "passby_time": "s",
                  "reference_velocity": "m/s", "levels": _level_unit(first), "exposure_levels": _level_unit(first),
                  "overall_levels": _level_unit(first), "roughness_coverage": "-", "level_error": "dB",
                  **({"frequency": "Hz", **{name: _spectrum_unit(name) for name in spectra}} if spectra else {})},
        "meaning": {
            "level": "band level over the passby time T: 10 lg(band energy / (T v0^2))",
            "exposure": "band exposure level: the same energy over T0 = 1 s, level + 10 lg(T / 1 s)",
            "overall": "energy sum over the bands, 10 lg sum_b 10^(L_b/10), per receiver",
            "roughness_coverage": "fraction (0 to 1) of each band's wavelength range c/f the roughness spectrum "
                                  "covers; below 1 the band's dynamic part is incomplete, at 0 it is missing",
            "level_error": "estimated discretisation error of level_total and exposure_total [dB]; null where the "
                           "band's energy is unbounded in the model (an undamped track-ground wave, at the "
                           "undamped_waves' frequency [Hz] and wavenumber [rad/m])",
            **{name: text["meaning"] for name, text in _spectrum_descriptions(spectra).items()},
        },
        "reference_velocity": float(first.reference_velocity),
        "distances": distances,
        "band_centres": [float(c) for c in first.band_centres],
        "band_labels": _nominal(first.band_centres),
        "speeds": [],
    }
    if metadata:
        document["metadata"] = metadata
    for p, speed in zip(predictions, speeds):
        entry = {"speed": speed, "passby_time": float(p.passby_time)}
        if getattr(p, "regime", ""):  # the speed against the ground's slowest wave speeds [m/s]
            entry.update(regime=p.regime, slowest_wave_speed=float(p.slowest_wave_speed),
                         slowest_shear_speed=float(p.slowest_shear_speed))
        entry.update({name: _finite_or_none(value) for name, value in _band_values(p).items()})
        coverage = _coverage(p)
        entry["roughness_coverage"] = None if coverage is None else [float(c) for c in coverage]
        error = _level_error(p)
        if error is not None:
            entry["level_error"] = _finite_or_none(error)
            entry["undamped_waves"] = [[float(f), float(b)] for f, b in getattr(p, "undamped_waves", ())]
        entry.update({name: _finite_or_none(value) for name, value in _overall(p).items()})
        spectra = _spectra(p)
        if spectra:
            frequency, *columns = _unique_frequencies(p.frequency, *spectra.values())
            entry["frequency"] = _finite_or_none(frequency)
            entry.update({name: _finite_or_none(value) for name, value in zip(spectra, columns)})
        document["speeds"].append(entry)
    return document


def write_json(path, predictions, speeds=None, distances=None, metadata: Optional[dict] = None) -> Path:
    """Levels (and spectra, where present) as JSON; returns the path.

    Keys: units, meaning (what each kind of value is), reference_velocity [m/s], distances
    [m], band_centres [Hz], band_labels [Hz], and per speed: speed [m/s], passby_time [s],
    regime with slowest_wave_speed and slowest_shear_speed [m/s] (docs/model.md, "Speed
    regimes"), level_* and exposure_* (n_receivers x n_bands) [dB re reference_velocity],
    roughness_coverage (n_bands) [-], level_error (n_receivers x n_bands) [dB] with
    undamped_waves ([frequency Hz, wavenumber rad/m] each) where the predictions have them,
    overall_level_* and overall_exposure_* (n_receivers) [dB], frequency [Hz] and the exported
    spectra where present. Non-finite values (the level of a band with no energy, the
    level_error of a band whose energy is unbounded) are null.
    """
    path = Path(path)
    path.write_text(json.dumps(results_document(predictions, speeds, distances, metadata), indent=1) + "\n",
                    encoding="utf-8")
    return path


# -- pandas, xarray, NetCDF (optional extras) -----------------------------------------------


def _optional(module: str, extra: str):
    import importlib
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"{module} is needed for this; install it with: pip install 'railvib[{extra}]'") from None


def to_dataframe(predictions, speeds=None, distances=None):
    """A pandas DataFrame of the levels, one row per (speed, receiver, band).

    Columns speed [m/s], distance [m], band [Hz] (nominal), band_centre [Hz], level_* and
    exposure_* [dB re reference_velocity], level_error [dB], roughness_coverage [-], overall_level_* and
    overall_exposure_* [dB] (energy sums over the bands), passby_time [s]; the units are in
    ``frame.attrs["units"]``. Needs pandas (``pip install 'railvib[data]'``).
    """
    pandas = _optional("pandas", "data")
    rows = level_rows(predictions, speeds, distances)
    renamed = [{key.split(" [")[0].replace(" ", "_"): (None if value == "" else value) for key, value in row.items()}
               for row in rows]
    frame = pandas.DataFrame(renamed).drop(columns="reference_velocity")
    first = _as_list(predictions)[0]
    frame.attrs["units"] = {"speed": "m/s", "distance": "m", "band": "Hz", "band_centre": "Hz",
                            **{name: _level_unit(first) for name in LEVEL_NAMES + EXPOSURE_NAMES + OVERALL_NAMES},
                            "level_error": "dB", "roughness_coverage": "-", "passby_time": "s"}
    frame.attrs["reference_velocity"] = float(first.reference_velocity)
    return frame


def _padded(arrays, fill=np.nan) -> np.ndarray:
    """Arrays whose last axis differs in length, stacked along a new first axis, padded with ``fill``."""
    length = max(a.shape[-1] for a in arrays)
    out = np.full((len(arrays),) + arrays[0].shape[:-1] + (length,), fill)
    for k, a in enumerate(arrays):
        out[k, ..., :a.shape[-1]] = a
    return out


def to_xarray(predictions, speeds=None, distances=None):
    """An xarray Dataset with labelled dims ``speed`` [m/s], ``receiver`` (distance [m] from
    the track centreline) and ``band`` (centre [Hz]).

    Variables level_*, exposure_* (speed, receiver, band) [dB re v0]; overall_level_*,
    overall_exposure_* (speed, receiver) [dB], the energy sums over the bands;
    roughness_coverage (speed, band) [-] where the predictions have it; passby_time (speed)
    [s]; level_error (speed, receiver, band) [dB] where the predictions have it; v0 in
    ``attrs["reference_velocity"]`` [m/s]. The spectra (:data:`EXPORTED_SPECTRA`,
    each with its unit and meaning in its attrs) are on (speed, receiver, frequency_index)
    with the coordinate ``frequency`` (speed, frequency_index) [Hz]: each speed has its own
    frequency grid (it follows the array factor, c / (16 x axle span) apart), so the grids
    are padded with NaN to the longest. The predictions must share their bands. Needs xarray
    (``pip install 'railvib[data]'``).
    """
    xarray = _optional("xarray", "data")
    predictions, speeds, distances = _collect(predictions, speeds, distances)
    _same_bands(predictions)
    first = predictions[0]
    unit = _level_unit(first)
    band_values = [_band_values(p) for p in predictions]
    data = {name: (("speed", "receiver", "band"), np.stack([values[name] for values in band_values]),
                   {"units": unit, "long_name": name.replace("_", " ")}) for name in band_values[0]}
    overall = [_overall(p) for p in predictions]
    data.update({name: (("speed", "receiver"), np.stack([values[name] for values in overall]),
                        {"units": unit, "long_name": f"{name.replace('_', ' ')}: energy sum over the bands"})
                 for name in overall[0]})
    errors = [_level_error(p) for p in predictions]
    if all(e is not None for e in errors):
        data["level_error"] = (("speed", "receiver", "band"), np.stack(errors),
                               {"units": "dB", "long_name": "estimated discretisation error of level_total "
                                                            "(inf: the band's energy is unbounded in the model)"})
    coverage = [_coverage(p) for p in predictions]
    if all(c is not None for c in coverage):
        data["roughness_coverage"] = (("speed", "band"), np.stack(coverage),
                                      {"units": "1", "long_name": "fraction of the band's wavelengths c/f "
                                                                  "the roughness spectrum covers"})
    data["passby_time"] = (("speed",), np.array([float(p.passby_time) for p in predictions]), {"units": "s"})
    coords = {"speed": ("speed", np.array(speeds), {"units": "m/s"}),
              "receiver": ("receiver", np.array(distances), {"units": "m",
                                                             "long_name": "distance from the track centreline"}),
              "band": ("band", np.asarray(first.band_centres, float), {"units": "Hz",
                                                                     "long_name": "one-third-octave band centre"}),
              "band_label": ("band", np.array(_nominal(first.band_centres)), {"units": "Hz"})}
    spectra = [_spectra(p) for p in predictions]
    if all(spectra):
        unique = [_unique_frequencies(p.frequency, *s.values()) for p, s in zip(predictions, spectra)]
        coords["frequency"] = (("speed", "frequency_index"), _padded([u[0] for u in unique]),
                               {"units": "Hz", "long_name": "frequency (each speed its own grid, NaN-padded)"})
        for k, (name, meaning) in enumerate(_spectrum_descriptions(spectra[0]).items()):
            data[name] = (("speed", "receiver", "frequency_index"), _padded([u[1 + k] for u in unique]),
                          {"units": meaning["unit"], "long_name": meaning["meaning"]})
    return xarray.Dataset(data, coords=coords, attrs={"reference_velocity": float(first.reference_velocity),
                                                      "reference_velocity_units": "m/s",
                                                      "source": "railvib (Sheng, Jones & Thompson 2004 model)"})


def to_netcdf(path, predictions, speeds=None, distances=None) -> Path:
    """:func:`to_xarray` written to NetCDF at ``path`` (xarray picks the engine it has:
    netCDF4, h5netcdf or scipy); returns the path."""
    path = Path(path)
    to_xarray(predictions, speeds, distances).to_netcdf(path)
    return path
