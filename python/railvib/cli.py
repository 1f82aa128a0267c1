"""The ``railvib`` command line: ground vibration from trains, from a scenario file.

Commands:

- ``railvib run [SCENARIO.toml]``: the prediction (the built-in default case without a file);
  prints the one-third-octave table and writes CSV, JSON, PNG and the resolved scenario.
- ``railvib assess [SCENARIO.toml]``: passby time histories at the receivers, their metrics
  (v_max, KB_Fmax, VDV, MTVV, L_v, PPV, v_w,max) and the verdict of the scenario's
  ``[assessment]`` criterion per receiver; writes the records (CSV, NetCDF with xarray), the
  metrics (CSV, JSON), a plot per speed and the resolved scenario.
- ``railvib presets [grounds|tracks|vehicles|roughness]``: the presets, their key parameters
  and sources; ``railvib show PRESET``: one of them as TOML to paste into a scenario and edit.
- ``railvib dispersion [SCENARIO.toml]``: the dispersion curves of the scenario's ground.
- ``railvib critical-speed [SCENARIO.toml]``: the critical speed of the scenario's track on its
  ground (coupled and uncoupled), the dispersion plot and the dynamic amplification curve.
- ``railvib ground [--ground PRESET]``: a ground preset's layers, wave speeds, surface
  compliance and modes.
- ``railvib paper [--out DIR]``: the paper's figures.
- ``railvib study STUDY.toml [--scheduler ADDRESS]``: a sweep, soil Monte Carlo or track
  comparison (docs/study.md), its cases run as Dask tasks.

Exit codes: 0 success; 2 bad input (each message names the file, the key and what is
accepted; no traceback); 130 interrupted (Ctrl-C: the engine stops within about a second,
one line and no traceback); 1 anything else (``--traceback`` shows where). On a terminal the
long steps show their progress on stderr (:mod:`railvib.progress`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from . import presets, progress
from .ground.dispersion import dispersion_curves
from .prediction.spectra import ERROR_FLOOR
from .scenario import Scenario, ScenarioError, default_scenario, read_scenario
from .scenario.resolved import ground_values, track_values, vehicle_values

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2
#: 128 + SIGINT, what a shell reports for a program stopped by Ctrl-C.
EXIT_INTERRUPTED = 130


# -- railvib ground -------------------------------------------------------------------------


def _describe_ground(name: str) -> str:
    ground = presets.ground(name)
    lines = [f"ground preset {name!r}"]
    lines.append(f"{'':10s}{'h [m]':>8s}{'E [MPa]':>10s}{'nu':>7s}{'rho':>8s}{'eta':>6s}"
                 f"{'c_P':>9s}{'c_S':>8s}{'c_R':>8s}  [m/s]")
    rows = [(f"layer {i}", layer.thickness, layer) for i, layer in enumerate(ground.layers, start=1)]
    if ground.halfspace is not None:
        rows.append(("halfspace", float("inf"), ground.halfspace))
    for label, thickness, m in rows:
        lines.append(f"{label:10s}{thickness:8.2f}{m.young_modulus / 1e6:10.1f}{m.poisson_ratio:7.3f}"
                     f"{m.density:8.0f}{m.loss_factor:6.2f}{m.p_wave_speed:9.1f}{m.s_wave_speed:8.1f}"
                     f"{m.rayleigh_wave_speed:8.1f}")
    kappa = np.array([0.1, 0.3, 1.0, 3.0, 10.0])
    frequency = np.array([1.0, 5.0, 10.0, 16.0, 25.0, 50.0, 100.0])
    G = ground.surface_compliance(kappa[None, :], frequency[:, None])
    lines.append("")
    lines.append("surface compliance |G(kappa, f)| [m^3/N] (vertical point load, wavenumber domain)")
    lines.append(f"{'f [Hz]':>8s}" + "".join(f"{'k=' + format(k, 'g'):>12s}" for k in kappa))
    for f, row in zip(frequency, np.abs(G)):
        lines.append(f"{f:8.1f}" + "".join(f"{v:12.4e}" for v in row))
    lines.append("")
    lines.extend(_dispersion_table(ground))
    return "\n".join(lines)


def _dispersion_table(ground, n_modes: int = 3,
                      frequency=(2.0, 5.0, 10.0, 13.0, 16.0, 20.0, 30.0, 50.0, 100.0), curves=None) -> list:
    """Phase velocities of the Rayleigh-type modes of the undamped ground, and their cut-ons."""
    frequency = np.asarray(frequency, dtype=float)
    curves = curves if curves is not None else dispersion_curves(ground, frequency, n_modes)
    lines = ["dispersion curves of the undamped ground: phase velocity [m/s] of the Rayleigh-type modes"
             " ('-': not present)"]
    lines.append(f"{'f [Hz]':>8s}" + "".join(f"{'mode ' + str(n):>10s}" for n in range(n_modes))
                 + f"{'modes':>8s}")
    for f, row, count in zip(curves.frequency, curves.phase_velocity, curves.mode_count):
        lines.append(f"{f:8.1f}" + "".join(f"{'-':>10s}" if np.isnan(c) else f"{c:10.2f}" for c in row)
                     + f"{count:8d}")
    top = f"> {float(np.max(curves.frequency)):g} Hz"
    lines.append(f"{'cut-on':>8s}" + "".join(f"{top:>10s}" if np.isnan(fc) else f"{fc:10.2f}"
                                             for fc in curves.cut_on_frequency) + "  [Hz]")
    return lines


def _ground_command(args) -> int:
    try:
        print(_describe_ground(args.ground))
    except ValueError as problem:
        raise ScenarioError([f"--ground: {problem}"]) from None
    return EXIT_OK


# -- railvib presets / show -----------------------------------------------------------------


def _source(factory) -> str:
    import re
    doc = (factory.__doc__ or "").strip().splitlines()
    # First docstring line, Sphinx roles (:func:`fra`) as plain names.
    return re.sub(r":\w+:`([^`]*)`", r"\1", doc[0].strip()) if doc else ""


def _ground_summary(ground) -> str:
    parts = [f"{layer.thickness:g} m c_S {layer.s_wave_speed:.0f} m/s" for layer in ground.layers]
    base = "rigid base" if ground.halfspace is None else f"half-space c_S {ground.halfspace.s_wave_speed:.0f} m/s"
    return " over ".join(parts + [base])


def _track_summary(track) -> str:
    v = track_values(track)
    text = f"{v['type']}: rail EI {v['rail_bending_stiffness']:.3g} N m^2, pad {v['pad_stiffness']:.3g} N/m^2"
    if v["type"] == "ballasted":
        return text + f", ballast {v['ballast_stiffness']:.3g} N/m^2 and {v['ballast_mass']:g} kg/m"
    return text + f", slab EI {v['slab_bending_stiffness']:.3g} N m^2 and {v['slab_mass']:g} kg/m"


def _vehicle_summary(vehicle) -> str:
    v = vehicle_values(vehicle)
    return (f"{v['type']}: {vehicle.number_of_wheelsets} wheelset(s), {vehicle.total_mass / 1e3:.1f} t, "
            f"axle load {vehicle.static_axle_loads[0] / 1e3:.1f} kN, length {vehicle.length:g} m")


def _roughness_summary(name: str) -> str:
    from .roughness import preset
    spectrum = preset(name)
    shortest, longest = spectrum.wavelength_range
    return f"{spectrum.name}: wavelengths {shortest:.3g} to {longest:.4g} m"


def _preset_kinds() -> dict:
    from .presets.grounds import GROUNDS
    from .roughness.standard_spectra import ROUGHNESS
    from .presets.tracks import TRACKS
    from .presets.vehicles import VEHICLES
    return {"grounds": (GROUNDS, lambda n: _ground_summary(presets.ground(n))),
            "tracks": (TRACKS, lambda n: _track_summary(presets.track(n))),
            "vehicles": (VEHICLES, lambda n: _vehicle_summary(presets.vehicle(n))),
            "roughness": (ROUGHNESS, _roughness_summary)}


def _presets_command(args) -> int:
    kinds = _preset_kinds()
    for kind in ([args.kind] if args.kind else list(kinds)):
        table, summary = kinds[kind]
        print(f"{kind}:")
        for name in sorted(table):
            print(f"  {name}")
            print(f"      {summary(name)}")
            source = _source(table[name])
            if source:
                print(f"      source: {source}")
        print()
    print("railvib show NAME prints one as TOML to paste into a scenario file.")
    return EXIT_OK


def _show_text(name: str) -> str:
    from .scenario.toml_writer import dumps
    from .scenario.schema import SUSPENSION_FIELDS, unit_comment
    kinds = _preset_kinds()
    for kind, (table, _) in kinds.items():
        if name in table:
            break
    else:
        import difflib
        known = [n for table, _ in kinds.values() for n in table]
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ScenarioError([f"PRESET: unknown preset {name!r}{hint}; accepted: {', '.join(sorted(known))}"])
    header = [f'{kind[:-1] if kind != "roughness" else kind} preset "{name}": {_source(table[name])}',
              "Paste into a scenario file and edit; SI units (each value's unit in its comment)."]
    if kind == "grounds":
        document = {"ground": ground_values(presets.ground(name))}
    elif kind == "tracks":
        document = {"track": track_values(presets.track(name))}
    elif kind == "vehicles":
        document = {"train": {"vehicles": [{"count": 1, **vehicle_values(presets.vehicle(name))}]}}
    else:
        from .roughness import preset
        spectrum = preset(name)
        wavelengths = spectrum.band_wavelengths()
        header += ['As one-third-octave band levels, which reproduce the preset\'s band levels exactly',
                   f'(`preset = "{name}"` instead of these two keys keeps the exact spectrum).']
        document = {"roughness": {"wavelengths": [float(w) for w in wavelengths],
                                  "levels": [round(float(v), 3) for v in spectrum.band_levels(wavelengths)]}}
    return dumps(document, comment=unit_comment, header="\n".join(header), inline=frozenset(SUSPENSION_FIELDS))


def _show_command(args) -> int:
    print(_show_text(args.preset), end="")
    return EXIT_OK


# -- railvib run ----------------------------------------------------------------------------


def _speed_argument(text: str):
    """A --speeds value: a plain number is in m/s; anything else ("300km/h") is checked with
    the scenario's speeds (a message naming the accepted forms, exit 2)."""
    try:
        return float(text)
    except ValueError:
        return text


def _load(path) -> Scenario:
    return default_scenario() if path is None else read_scenario(path)


def _predict(model, speed: float, distances, roughness, bands, reference_velocity: float, passby_time: float):
    """``model.predict`` with the scenario's bands, v0 and T."""
    from .third_octave_bands import ThirdOctaveBands
    return model.predict(speed=speed, distances=list(distances), roughness=roughness, bands=ThirdOctaveBands(*bands),
                         reference_velocity=reference_velocity, passby_time=passby_time)


def _warn_regime(ground, speeds) -> None:
    """On stderr, for every speed near or above the ground's slowest wave speeds: the regime
    and the speeds compared (docs/model.md, section 13), before the computation starts."""
    from .ground.layered_ground import LayeredGround
    from .prediction.spectra import speed_regime
    if not isinstance(ground, LayeredGround):
        return
    for speed in speeds:
        regime = speed_regime(ground, speed)
        if regime.regime != "subcritical":
            print(f"railvib: warning: {regime.describe()}", file=sys.stderr)


def _energy_sum(levels) -> np.ndarray:
    """10 lg sum_b 10^(L_b/10) over the bands (the last axis) [dB]."""
    from .third_octave_bands import total_level
    with np.errstate(divide="ignore"):
        return total_level(levels, axis=-1)


def _coverage_text(fraction: float) -> str:
    return "none" if fraction <= 0 else f"{100 * fraction:.0f}%"


def _level_table(prediction, speed: float, distances) -> str:
    from .third_octave_bands import band_index, nominal_value
    v0 = float(prediction.reference_velocity)
    lines = [f"speed {speed:g} m/s ({speed * 3.6:.0f} km/h)   passby time T = {float(prediction.passby_time):.4g} s"
             f"   levels in dB re v0 = {v0:g} m/s   (qs: quasi-static, dyn: dynamic)"]
    block = 22
    coverage = getattr(prediction, "roughness_coverage", None)
    coverage = None if coverage is None else np.asarray(coverage, float)
    incomplete = coverage is not None and bool(np.any(coverage < 1.0))
    # the bands whose estimated error exceeds what the default discretisation is validated to
    error = getattr(prediction, "level_error", None)
    error = None if error is None else np.max(np.asarray(error, float), axis=0)
    uncertain = error is not None and bool(np.any(error > ERROR_FLOOR))
    lines.append(f"{'':>10s}" + "".join(f"{f'receiver {d:g} m':^{block}s}" for d in distances))
    lines.append(f"{'band [Hz]':>10s}" + f"{'total':>8s}{'qs':>7s}{'dyn':>7s}" * len(distances)
                 + (f"{'roughness':>11s}" if incomplete else "") + (f"{'error':>11s}" if uncertain else ""))
    labels = np.atleast_1d(nominal_value(band_index(np.asarray(prediction.band_centres, float))))
    total, qs, dyn = (np.asarray(getattr(prediction, n), float)
                      for n in ("level_total", "level_quasistatic", "level_dynamic"))
    for j, label in enumerate(labels):
        row = f"{format(float(label), 'g'):>10s}"
        for i in range(len(distances)):
            row += f"{total[i, j]:8.1f}{qs[i, j]:7.1f}{dyn[i, j]:7.1f}"
        if incomplete:
            row += f"{_coverage_text(coverage[j]) if coverage[j] < 1.0 else '':>11s}"
        if uncertain and error[j] > ERROR_FLOOR:
            row += f"{'unbounded' if np.isinf(error[j]) else f'+-{error[j]:.2f}':>11s}"
        lines.append(row.rstrip())
    # The single numbers: the energy sum over the bands over T, and the same energy over T0 = 1 s.
    shift = 10.0 * np.log10(float(prediction.passby_time) / float(getattr(prediction, "reference_time", 1.0)))
    for label, offset in (("overall", 0.0), ("exposure", shift)):
        row = f"{label:>10s}"
        for i in range(len(distances)):
            row += "".join(f"{value:{width}.1f}" for value, width in
                           zip(_energy_sum(np.stack([total[i], qs[i], dyn[i]])) + offset, (8, 7, 7)))
        lines.append(row)
    lines.append("overall: energy sum over the bands; exposure: the same energy over T0 = 1 s "
                 "(overall + 10 lg(T / 1 s))")
    if incomplete:
        lines.append("roughness: the fraction of the band's wavelengths c/f the roughness spectrum covers, where "
                     "it is not all: the dynamic part of those bands is incomplete ('none': missing)")
    if uncertain:
        lines.append(f"error: the estimated discretisation error of the total level [dB] (largest over the "
                     f"receivers), where it exceeds the {ERROR_FLOOR:g} dB the defaults are validated to; "
                     f"'unbounded': an undamped track-ground wave in the band (see the warning)")
    return "\n".join(lines)


#: The files each command writes, as glob patterns. A run removes those of an earlier run of
#: the same command that it did not write itself (levels_60mps.png after a run without 60 m/s,
#: levels.nc after a run without --netcdf), so the folder never mixes two runs; any other
#: file in the folder is left alone.
RUN_OUTPUTS = ("scenario.toml", "levels.csv", "levels.json", "spectra.csv", "levels.nc", "levels_*mps.png")
DISPERSION_OUTPUTS = ("dispersion.csv", "dispersion.png")
CRITICAL_SPEED_OUTPUTS = ("track_dispersion.csv", "amplification.csv", "track_dispersion.png", "amplification.png")


class _Output:
    """A command's output folder, written whole or not at all.

    The files go to a temporary folder beside the target (same file system, so the moves are
    renames) and are moved in only when every one is written: a failure or a Ctrl-C during the
    computation or the writing leaves the previous output as it was. Checked when made, before
    anything is computed: the target must be a folder (or not exist yet) and writable; else a
    ScenarioError naming ``option`` (``--out`` or the scenario's ``outputs.folder``).
    """

    def __init__(self, target, option: str, patterns):
        import os
        import tempfile
        self.target, self.patterns = Path(target), tuple(patterns)
        problem = None
        if self.target.exists() and not self.target.is_dir():
            problem = "is an existing file, not a folder"
        else:
            try:
                self.target.parent.mkdir(parents=True, exist_ok=True)
                if self.target.exists() and not os.access(self.target, os.W_OK | os.X_OK):
                    raise PermissionError(13, "permission denied")
                self.staging = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.partial-",
                                                     dir=self.target.parent))
                # mkdtemp makes it private (0700); renamed into place it is the output folder,
                # which gets the permissions any new folder gets
                umask = os.umask(0)
                os.umask(umask)
                self.staging.chmod(0o777 & ~umask)
            except OSError as error:
                problem = f"cannot be written ({error.strerror or error})"
        if problem:
            raise ScenarioError([f"{option}: {str(self.target)!r} {problem}; give a folder you may write to "
                                 "(created if it does not exist)"])

    def path(self, name: str) -> Path:
        """Where to write ``name`` now (in the staging folder)."""
        return self.staging / name

    def final(self, path: Path) -> Path:
        """Where ``path`` (in the staging folder) ends up."""
        return self.target / Path(path).name

    def commit(self) -> None:
        """Move the written files into the target; remove the earlier run's files this run did not write."""
        import os
        if not self.target.exists():
            os.replace(self.staging, self.target)   # the whole folder in one rename
            return
        written = {p.name for p in self.staging.iterdir()}
        for name in sorted(written):
            os.replace(self.staging / name, self.target / name)
        for pattern in self.patterns:
            for old in self.target.glob(pattern):
                if old.name not in written and old.is_file():
                    old.unlink()
        self.staging.rmdir()

    def discard(self) -> None:
        import shutil
        shutil.rmtree(self.staging, ignore_errors=True)

    # ``with _output(...) as output:`` writes into the staging folder; the files are moved into
    # place when the block ends normally, and dropped (the previous output untouched) when it
    # raises, Ctrl-C included.
    def __enter__(self) -> "_Output":
        return self

    def __exit__(self, kind, value, trace) -> bool:
        if kind is None:
            try:
                self.commit()
            except BaseException:
                self.discard()
                raise
        else:
            self.discard()
        return False


def _output(scenario: Scenario, from_command_line: bool, patterns) -> _Output:
    option = "--out" if from_command_line else f"{scenario.source}: outputs.folder"
    return _Output(scenario.outputs.folder, option, patterns)


def _show_warnings():
    """A context in which warnings print as one line each, "railvib: warning: ...", once per text."""
    import warnings

    class _Context(warnings.catch_warnings):
        def __enter__(self):
            super().__enter__()
            warnings.simplefilter("default")
            seen = set()

            def show(message, category, filename, lineno, file=None, line=None):
                text = str(message)
                if text not in seen:
                    seen.add(text)
                    print(f"railvib: warning: {text}", file=sys.stderr)
            warnings.showwarning = show
            return self
    return _Context()


def _run_command(args) -> int:
    import railvib
    scenario = _load(args.scenario).with_overrides(speeds=args.speeds, distances=args.distances,
                                                   reference_velocity=args.reference_velocity, folder=args.out)
    with _output(scenario, args.out is not None, RUN_OUTPUTS) as output:
        model = railvib.TrainModel(scenario.build_train(), scenario.build_track_ground())
        _state_critical_speed(model.track_ground, scenario.speeds)
        roughness = scenario.build_roughness()
        _warn_regime(model.track_ground.ground, scenario.speeds)
        predictions = []
        with _show_warnings():
            for speed in progress.track(scenario.speeds, "speeds"):
                predictions.append(_predict(model, speed, scenario.distances, roughness, scenario.outputs.bands,
                                            scenario.outputs.reference_velocity, scenario.passby_time(speed)))
        written = _write_run(scenario, predictions, output, netcdf=args.netcdf)
    print("written: " + ", ".join(str(output.final(p)) for p in written))
    return EXIT_OK


def _state_critical_speed(track_ground, speeds) -> None:
    """Print the critical speed of the case; predict warns (one line each, through
    _show_warnings) for the speeds above the warned fraction of it."""
    from .track.critical_speed import critical_speed_or_none
    critical = critical_speed_or_none(track_ground)
    if critical is not None:
        print(f"critical speed of this track and ground: {critical.speed:.1f} m/s ({critical.speed * 3.6:.0f} km/h)")


def _write_run(scenario: Scenario, predictions, output: _Output, netcdf: bool = False) -> list:
    """Print the tables and write the files of a run into ``output``'s staging folder; returns them."""
    from . import results
    speeds, distances = list(scenario.speeds), list(scenario.distances)
    if scenario.title:
        print(scenario.title)
    for prediction, speed in zip(predictions, speeds):
        print(_level_table(prediction, speed, distances))
        print()
    scenario_file = output.path("scenario.toml")
    scenario_file.write_text(scenario.to_toml(), encoding="utf-8")
    written = [scenario_file,
               results.write_csv(output.path("levels.csv"), predictions, speeds, distances),
               results.write_json(output.path("levels.json"), predictions, speeds, distances,
                                  metadata={"title": scenario.title, "scenario": "scenario.toml"})]
    spectra = results.write_spectra_csv(output.path("spectra.csv"), predictions, speeds, distances)
    if spectra is not None:
        written.append(spectra)
    if netcdf:
        written.append(results.to_netcdf(output.path("levels.nc"), predictions, speeds, distances))
    try:
        from . import plotting
        for prediction, speed in zip(predictions, speeds):
            figure = plotting.plot_levels(prediction, distances, title=plotting.describe_scenario(scenario, speed),
                                          parts=("total", "quasi-static", "dynamic"))
            written.append(plotting.save(figure, output.path(f"levels_{speed:g}mps.png")))
    except ImportError as missing:
        print(f"railvib: no plots: {missing}", file=sys.stderr)
    return written


# -- railvib assess -------------------------------------------------------------------------

ASSESS_OUTPUTS = ("scenario.toml", "passby_*mps.csv", "passby_*mps.nc", "metrics.csv", "metrics.json",
                  "assessment_*mps.png")


def _assess_command(args) -> int:
    import railvib
    from .prediction.assess import check_assessment
    from .scenario.resolved import AssessmentSpec
    scenario = _load(args.scenario).with_overrides(speeds=args.speeds, distances=args.distances, folder=args.out)
    spec = scenario.assessment or AssessmentSpec()
    if args.realisations is not None or args.seed is not None:
        from dataclasses import replace
        spec = replace(spec, **{k: v for k, v in (("realisations", args.realisations), ("seed", args.seed))
                                if v is not None})
    where = f"{scenario.source}: assessment"
    try:
        if spec.realisations < 1:
            raise ValueError(f"realisations must be a whole number >= 1, got {spec.realisations}")
        chosen, _, transfer = check_assessment(spec.criterion, [spec.realisations], spec.passbys, spec.transfer(),
                                               **spec.options)
    except ValueError as problem:
        raise ScenarioError([f"{where}: {problem}"]) from None
    if min(scenario.distances) <= 0:
        raise ScenarioError([f"{scenario.source}: receivers.distances: railvib assess needs receivers beside the "
                             f"track (distances > 0 m), got {list(scenario.distances)}"])
    with _output(scenario, args.out is not None, ASSESS_OUTPUTS) as output:
        model = railvib.TrainModel(scenario.build_train(), scenario.build_track_ground())
        roughness = scenario.build_roughness()
        from .third_octave_bands import ThirdOctaveBands
        results = []
        with _show_warnings():
            for speed in progress.track(scenario.speeds, "speeds"):
                passby = model.passby(speed, list(scenario.distances), roughness, realisations=spec.realisations,
                                      seed=spec.seed, bands=ThirdOctaveBands(*scenario.outputs.bands))
                result = railvib.assess(passby, spec.criterion, per_period=spec.passbys, building=transfer,
                                        **spec.options)
                # the records written and plotted are those assessed: in the building, if one is given
                results.append((speed, passby.in_building(transfer), result))
        written = _write_assessment(scenario, spec, chosen, results, output, netcdf=not args.no_netcdf)
    print("written: " + ", ".join(str(output.final(p)) for p in written))
    return EXIT_OK


def _assessment_table(speed: float, passby, result) -> str:
    """Per receiver: each metric (the largest over the realisations), the limit and the verdict."""
    metrics = result.metrics[0]
    highest = metrics.highest()
    show = {"m/s": (1e3, "mm/s"), "m/s^2": (1e3, "mm/s^2")}
    criterion = result.criterion
    lines = [f"speed {speed:g} m/s ({speed * 3.6:.0f} km/h)   {passby.realisations} realisations (passbys), "
             f"the largest shown   {result.building}",
             f"criterion {criterion.name}: {criterion.source}; "
             + ", ".join(f"{k} {v}" for k, v in criterion.options.items() if k != "land_use_meaning")
             + f"; passbys in the period: {result.per_period[0]}"]
    names = list(highest)
    head = f"{'receiver':>9s}" + "".join(f"{n:>11s}" for n in names) + f"{'value':>11s}{'limit':>8s}  verdict"
    units = f"{'[m]':>9s}" + "".join(f"{'[' + show.get(metrics.units[n], (1, metrics.units[n]))[1] + ']':>11s}"
                                     for n in names) + f"{'[' + criterion.unit + ']':>19s}"
    lines += [head, units]
    for i, row in enumerate(result.rows()):
        text = f"{row['distance']:9g}" + "".join(
            f"{highest[n][i] * show.get(metrics.units[n], (1, ''))[0]:11.4g}" for n in names)
        text += f"{row['value']:11.4g}{row['limit']:8.4g}  {row['verdict']}"
        lines.append(text)
        if row["flags"]:
            lines.append(f"{'':9s}{row['flags']}")
    if criterion.name == "din4150_2":
        lines.append("value: KB_Fmax where it decides (<= A_u), else KB_FTr against A_r (DIN 4150-2 6.2, 6.5.3); "
                     "KB_FTr = " + ", ".join(f"{v:.4g}" for v in result.values["KB_FTr"]))
    return "\n".join(lines)


def _write_assessment(scenario: Scenario, spec, chosen, results, output: _Output, netcdf: bool = True) -> list:
    """Print the tables and write the files of ``railvib assess``; returns them."""
    import csv
    import json
    if scenario.title:
        print(scenario.title)
    for speed, passby, result in results:
        print(_assessment_table(speed, passby, result))
        print()
    from dataclasses import replace
    scenario_file = output.path("scenario.toml")
    scenario_file.write_text(replace(scenario, assessment=spec).to_toml(), encoding="utf-8")
    written = [scenario_file]
    for speed, passby, _ in results:
        path = output.path(f"passby_{speed:g}mps.csv")
        with path.open("w", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            stream.write(f"# vertical ground velocity [m/s] at {speed:g} m/s, {passby.building}; t = 0 when the "
                         "leading axle passes; total (quasi-static + dynamic) per realisation, and the quasi-static "
                         "part\n")
            columns = []
            for i, d in enumerate(passby.distances):
                columns += [(f"v {d:g} m realisation {r} [m/s]", passby.velocity[r, i])
                            for r in range(passby.realisations)]
                columns.append((f"v {d:g} m quasi-static [m/s]", passby.velocity_quasistatic[i]))
            writer.writerow(["time [s]"] + [c[0] for c in columns])
            for n, t in enumerate(passby.time):
                writer.writerow([repr(float(t))] + [repr(float(c[1][n])) for c in columns])
        written.append(path)
        if netcdf:
            try:
                written.append(_passby_netcdf(output.path(f"passby_{speed:g}mps.nc"), passby))
            except ImportError as missing:
                print(f"railvib: no NetCDF: {missing}", file=sys.stderr)
    rows = [row for _, _, result in results for row in result.metrics[0].rows()]
    units = results[0][2].metrics[0].units
    with output.path("metrics.csv").open("w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        keys = list(rows[0])
        writer.writerow([f"{k} [{units[k]}]" if k in units else
                         {"speed": "speed [m/s]", "distance": "distance [m]"}.get(k, k) for k in keys])
        for row in rows:
            writer.writerow([repr(row[k]) if isinstance(row[k], float) else row[k] for k in keys])
    written.append(output.path("metrics.csv"))
    document = {"title": scenario.title, "scenario": "scenario.toml", "units": {"speed": "m/s", "distance": "m",
                                                                                  **units},
                "criterion": {"name": chosen.name, "source": chosen.source, "options": chosen.options,
                              "limits": chosen.limits, "unit": chosen.unit, "rules": chosen.rules},
                "metrics": rows,
                "assessment": [{"speed": speed, **row} for speed, _, result in results for row in result.rows()]}
    with output.path("metrics.json").open("w", encoding="utf-8") as stream:
        json.dump(document, stream, indent=1)
    written.append(output.path("metrics.json"))
    try:
        from . import plotting
        for speed, passby, result in results:
            figure = plotting.plot_passby_assessment(passby, result,
                                                     title=f"{scenario.title or 'railvib'}: {speed:g} m/s")
            written.append(plotting.save(figure, output.path(f"assessment_{speed:g}mps.png")))
    except ImportError as missing:
        print(f"railvib: no plots: {missing}", file=sys.stderr)
    return written


def _passby_netcdf(path, passby) -> Path:
    """The records of a passby as NetCDF (xarray): displacement, velocity, acceleration, total and
    quasi-static, on (realisation, distance, time)."""
    try:
        import xarray
    except ImportError:
        raise ImportError("xarray is needed for NetCDF; install it with: pip install 'railvib[data]'") from None
    coords = {"realisation": np.arange(passby.realisations), "distance": passby.distances, "time": passby.time}
    data = {}
    for name, unit in (("displacement", "m"), ("velocity", "m/s"), ("acceleration", "m/s^2")):
        data[name] = (("realisation", "distance", "time"), getattr(passby, name), {"units": unit})
        data[f"{name}_quasistatic"] = (("distance", "time"), getattr(passby, f"{name}_quasistatic"), {"units": unit})
    dataset = xarray.Dataset(data, coords=coords, attrs={"speed_m_per_s": passby.speed, "building": passby.building,
                                                         "sample_rate_hz": passby.sample_rate, "seed": str(passby.seed)})
    dataset["distance"].attrs["units"] = "m"
    dataset["time"].attrs["units"] = "s"
    dataset.to_netcdf(path)
    return Path(path)


# -- railvib dispersion ---------------------------------------------------------------------


def _dispersion_command(args) -> int:
    scenario = _load(args.scenario).with_overrides(folder=args.out)
    ground = scenario.build_ground()   # layered: a scenario refuses a Winkler bed
    if not args.max_frequency > 0:
        raise ScenarioError([f"--max-frequency: must be a number > 0 [Hz], got {args.max_frequency!r}"])
    if args.modes < 1:
        raise ScenarioError([f"--modes: must be an integer >= 1, got {args.modes!r}"])
    with _output(scenario, args.out is not None, DISPERSION_OUTPUTS) as output:
        written = _dispersion_run(args, scenario, ground, output)
    print("written: " + ", ".join(str(output.final(p)) for p in written))
    return EXIT_OK


def _dispersion_run(args, scenario, ground, output) -> list:
    """Print the dispersion table and write its files into ``output``'s staging folder; returns them."""
    frequency = np.linspace(args.max_frequency / 200.0, args.max_frequency, 200)
    curves = dispersion_curves(ground, frequency, args.modes)
    # The printed table: every 20th frequency of the computed grid (the CSV has them all).
    pick = np.arange(19, frequency.size, 20)
    from .ground.dispersion import DispersionCurves
    subset = DispersionCurves(curves.frequency[pick], curves.phase_velocity[pick], curves.cut_on_frequency,
                              curves.mode_count[pick])
    print(f"ground: {scenario.ground.origin}")
    print("\n".join(_dispersion_table(ground, args.modes, curves=subset)))
    return _write_dispersion(curves, args.modes, output)


def _write_dispersion(curves, modes: int, output: _Output) -> list:
    import csv
    with output.path("dispersion.csv").open("w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(["frequency [Hz]"] + [f"mode {n} phase velocity [m/s]" for n in range(modes)]
                        + ["trapped modes"])
        for f, row, count in zip(curves.frequency, curves.phase_velocity, curves.mode_count):
            writer.writerow([repr(float(f))] + ["" if np.isnan(c) else repr(float(c)) for c in row] + [int(count)])
    written = [output.path("dispersion.csv")]
    try:
        from . import plotting
        written.append(plotting.save(plotting.plot_dispersion(curves), output.path("dispersion.png")))
    except ImportError as missing:
        print(f"railvib: no plot: {missing}", file=sys.stderr)
    return written


# -- railvib critical-speed ----------------------------------------------------------------


def _critical_speed_command(args) -> int:
    from .ground.layered_ground import LayeredGround
    scenario = _load(args.scenario).with_overrides(folder=args.out)
    track_ground = scenario.build_track_ground()
    if not isinstance(track_ground.ground, LayeredGround) or not track_ground.ground.layers:
        raise ScenarioError([f"{scenario.source}: ground: the critical speed needs a layered ground with at least "
                             "one layer over its half-space or rigid base"])
    if not args.points >= 2:
        raise ScenarioError([f"--points: must be an integer >= 2, got {args.points!r}"])
    with _output(scenario, args.out is not None, CRITICAL_SPEED_OUTPUTS) as output:
        written = _critical_speed_run(args, scenario, track_ground, output)
    print("written: " + ", ".join(str(output.final(p)) for p in written))
    return EXIT_OK


def _critical_speed_run(args, scenario, track_ground, output) -> list:
    """Print the critical speeds and write the curves into ``output``'s staging folder; returns them."""
    from .track.critical_speed import critical_speed, dynamic_amplification, free_track_dispersion_curves
    try:
        critical = critical_speed(track_ground)
    except ValueError as problem:
        raise ScenarioError([f"{scenario.source}: {problem}"]) from None
    print(f"track: {scenario.track.origin}")
    print(f"ground: {scenario.ground.origin}")
    where = ("at the end of the lowest branch, where it meets the ground's fundamental mode (no interior "
             "minimum)" if critical.at_branch_end else "where omega = c beta touches the lowest branch")
    print(f"critical speed (coupled, undamped): {critical.speed:.2f} m/s ({critical.speed * 3.6:.0f} km/h), "
          f"{where}")
    print(f"  frequency {critical.frequency:.3f} Hz, wavenumber {critical.wavenumber:.4f} rad/m "
          f"(wavelength {2 * np.pi / critical.wavenumber:.2f} m)")
    print(f"uncoupled estimate (free track crossing the ground's fundamental mode): "
          f"{critical.uncoupled_speed:.2f} m/s at {critical.uncoupled_frequency:.3f} Hz")
    f_top = max(2.5 * critical.branch_end_frequency, 10.0)
    frequency = np.linspace(f_top / 60.0, f_top, 60)
    coupled = track_ground.dispersion_curves(frequency, 2)
    ground_modes = dispersion_curves(track_ground.ground, frequency, 3)
    free = free_track_dispersion_curves(track_ground.track, frequency, 1)
    speeds = critical.speed * np.linspace(0.2, 1.5, args.points)
    amplification = dynamic_amplification(track_ground, speeds)
    print(f"dynamic amplification (damped, moving constant load): peak {amplification.amplification.max():.3f} "
          f"at {amplification.peak_speed:.1f} m/s on a grid of {args.points} speeds")
    import csv
    with output.path("amplification.csv").open("w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(["speed [m/s]", "maximum rail deflection per unit load [m/N]", "amplification [-]",
                         "converged"])
        for c, w, a, ok in zip(amplification.speed, amplification.maximum_deflection, amplification.amplification,
                               amplification.converged):
            writer.writerow([repr(float(c)), repr(float(w)), repr(float(a)), bool(ok)])
    with output.path("track_dispersion.csv").open("w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(["frequency [Hz]"] + [f"branch {n + 1} wavenumber [rad/m]" for n in range(coupled.n_branches)]
                        + ["ground fundamental phase velocity [m/s]"])
        for f, row, c0 in zip(coupled.frequency, coupled.wavenumber, coupled.ground_phase_velocity):
            writer.writerow([repr(float(f))] + ["" if np.isnan(b) else repr(float(b)) for b in row] + [repr(float(c0))])
    written = [output.path("track_dispersion.csv"), output.path("amplification.csv")]
    try:
        from . import plotting
        written.append(plotting.save(plotting.plot_track_dispersion(coupled, ground_modes, free, critical),
                                     output.path("track_dispersion.png")))
        written.append(plotting.save(plotting.plot_amplification(amplification, critical),
                                     output.path("amplification.png")))
    except ImportError as missing:
        print(f"railvib: no plots: {missing}", file=sys.stderr)
    return written


# -- railvib paper --------------------------------------------------------------------------


def _paper_command(args) -> int:
    from .paper import reproduce_paper
    with _show_warnings():  # one line each ("railvib: warning: ..."), as in railvib run
        written = reproduce_paper(args.out, quick=args.quick)
    if written:
        print("written: " + ", ".join(str(p) for p in written))
    return EXIT_OK


# -- railvib study --------------------------------------------------------------------------


def _study_command(args) -> int:
    from .study import read_study, run_study
    study = read_study(args.study)
    if args.workers is not None and args.workers < 1:
        raise ScenarioError([f"--workers: must be an integer >= 1, got {args.workers!r}"])
    where = args.scheduler or ("this process" if args.serial else
                               f"a local Dask cluster of {args.workers or 'one worker per core'}")
    print(f"{study.title or study.source}: {len(study.cases)} cases over {', '.join(study.case_dims)} on {where}")
    result = run_study(study, folder=args.out, scheduler=args.scheduler, workers=args.workers, serial=args.serial,
                       plots=not args.no_plots, timeout=args.timeout)
    stats = result.stats
    print(f"cases: {stats['computed']} computed, {stats['reused']} already done (same inputs), "
          f"{stats['cases'] - stats['distinct']} duplicates")
    overall = result.summary["overall_total"]
    print("overall total level [dB re v0]: P50 (P5 - P95) per receiver")
    for label, values in _study_rows(overall):
        print(f"  {label}: " + "   ".join(
            f"{d:g} m {values.sel(distance=d, statistic='p50').item():.1f} "
            f"({values.sel(distance=d, statistic='p5').item():.1f} - {values.sel(distance=d, statistic='p95').item():.1f})"
            for d in values["distance"].values))
    print("written: " + ", ".join(str(p) for p in result.written))
    return EXIT_OK


def _study_rows(array, limit: int = 12):
    import itertools
    others = [d for d in array.dims if d not in ("statistic", "distance")]
    combos = list(itertools.product(*[range(array.sizes[d]) for d in others]))
    for combo in combos[:limit]:
        selection = dict(zip(others, combo))
        yield ", ".join(f"{d} {array[d].values[i]}" for d, i in selection.items()) or "all", array.isel(selection)
    if len(combos) > limit:
        yield f"... {len(combos) - limit} more in summary.csv", array.isel({d: 0 for d in others})


# -- the parser -----------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="railvib", description=__doc__.splitlines()[0],
                                     epilog="Scenario files: docs/scenario.md. Exit codes: 0 success, "
                                            "2 bad input, 130 interrupted, 1 anything else.")
    parser.add_argument("--traceback", action="store_true", help="show the traceback of an unexpected error")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="predict the vibration of a scenario (the default case without a file)")
    run.add_argument("scenario", nargs="?", help="scenario file (TOML); the built-in default case without one")
    run.add_argument("--speeds", type=_speed_argument, nargs="+", metavar="C",
                     help="train speed(s): m/s, or with a unit: 300km/h")
    run.add_argument("--distances", type=float, nargs="+", metavar="D",
                     help="receiver distance(s) from the track centreline [m]")
    run.add_argument("--v0", "--reference-velocity", dest="reference_velocity", type=float, metavar="V0",
                     help="reference velocity of the levels [m/s] (default 1e-9)")
    run.add_argument("--out", metavar="DIR", help="output folder (default: outputs.folder, railvib-output)")
    run.add_argument("--netcdf", action="store_true", help="also write levels.nc (needs railvib[data])")
    run.set_defaults(handler=_run_command)

    judge = sub.add_parser("assess", help="passby time histories, their metrics and the verdict of the "
                                          "scenario's [assessment] criterion per receiver")
    judge.add_argument("scenario", nargs="?", help="scenario file (TOML); the built-in default case without one")
    judge.add_argument("--speeds", type=_speed_argument, nargs="+", metavar="C",
                       help="train speed(s): m/s, or with a unit: 300km/h")
    judge.add_argument("--distances", type=float, nargs="+", metavar="D",
                       help="receiver distance(s) from the track centreline [m] (> 0)")
    judge.add_argument("--realisations", type=int, metavar="R", help="realisations, each one passby "
                                                                     "(default: assessment.realisations, 15)")
    judge.add_argument("--seed", type=int, help="seed of the realisations' phases (default: assessment.seed, 1)")
    judge.add_argument("--out", metavar="DIR", help="output folder (default: outputs.folder, railvib-output)")
    judge.add_argument("--no-netcdf", action="store_true", help="do not write the NetCDF records")
    judge.set_defaults(handler=_assess_command)

    listing = sub.add_parser("presets", help="list the presets with their key parameters and sources")
    listing.add_argument("kind", nargs="?", choices=("grounds", "tracks", "vehicles", "roughness"))
    listing.set_defaults(handler=_presets_command)

    show = sub.add_parser("show", help="print a preset as TOML to paste into a scenario file")
    show.add_argument("preset", metavar="PRESET", help="a preset name (railvib presets lists them)")
    show.set_defaults(handler=_show_command)

    dispersion = sub.add_parser("dispersion", help="dispersion curves of the scenario's ground: table, CSV, PNG")
    dispersion.add_argument("scenario", nargs="?", help="scenario file (TOML); the default ground without one")
    dispersion.add_argument("--modes", type=int, default=3, help="number of modes (default 3)")
    dispersion.add_argument("--max-frequency", type=float, default=100.0, metavar="F",
                            help="highest frequency [Hz] (default 100)")
    dispersion.add_argument("--out", metavar="DIR", help="output folder (default: outputs.folder, railvib-output)")
    dispersion.set_defaults(handler=_dispersion_command)

    critical = sub.add_parser("critical-speed", help="critical speed of the scenario's track on its ground: "
                                                     "speeds, dispersion and amplification PNG and CSV")
    critical.add_argument("scenario", nargs="?", help="scenario file (TOML); the default case without one")
    critical.add_argument("--points", type=int, default=14, help="speeds of the amplification curve (default 14)")
    critical.add_argument("--out", metavar="DIR", help="output folder (default: outputs.folder, railvib-output)")
    critical.set_defaults(handler=_critical_speed_command)

    ground = sub.add_parser("ground", help="describe a ground preset: layers, wave speeds, compliance, modes")
    ground.add_argument("--ground", default="sheng2004", help="ground preset (default: sheng2004)")
    ground.set_defaults(handler=_ground_command)

    paper = sub.add_parser("paper", help="reproduce the paper's figures")
    paper.add_argument("--out", default="paper-figures", metavar="DIR", help="output folder (default paper-figures)")
    paper.add_argument("--quick", action="store_true", help="coarser grids, for a quick look")
    paper.set_defaults(handler=_paper_command)

    study = sub.add_parser("study", help="run a study (sweeps, soil Monte Carlo, track options) on Dask")
    study.add_argument("study", help="study file (TOML, docs/study.md)")
    study.add_argument("--scheduler", metavar="ADDRESS",
                       help="a running Dask scheduler (tcp://host:port), used as it is; default: a local cluster")
    study.add_argument("--workers", type=int, metavar="N", help="worker processes of the local cluster (default: cores)")
    study.add_argument("--serial", action="store_true", help="compute in this process, without Dask")
    study.add_argument("--out", metavar="DIR", help="output folder (default: the study's outputs.folder)")
    study.add_argument("--timeout", type=float, default=10.0, metavar="S",
                       help="seconds to wait for --scheduler to answer (default 10)")
    study.add_argument("--no-plots", action="store_true", help="no PNG plots")
    study.set_defaults(handler=_study_command)
    return parser


def main(argv=None) -> int:
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # argparse: 0 after --help, 2 for a bad command line
        return int(stop.code or 0)
    try:
        return args.handler(args)
    except ScenarioError as problem:
        for message in problem.errors:
            print(f"railvib: error: {message}", file=sys.stderr)
        count = len(problem.errors)
        if count > 1:
            print(f"railvib: {count} problems; nothing was computed", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        # on a terminal the "^C" echo is left on the line: start a new one
        print(("\n" if sys.stderr.isatty() else "") + "railvib: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader went away (`railvib presets | head`): stop quietly, as Unix tools do, and
        # keep Python from reporting the failed flush of stdout at exit.
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_FAILURE
    except Exception as problem:  # noqa: BLE001 - the command line reports, the traceback is opt-in
        if args.traceback:
            raise
        print(f"railvib: error: {type(problem).__name__}: {problem} (railvib --traceback {args.command} ... "
              "shows where)", file=sys.stderr)
        return EXIT_FAILURE


if __name__ == "__main__":
    raise SystemExit(main())
