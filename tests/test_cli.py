"""End-to-end tests of the ``railvib`` command line, run as a subprocess.

The default case runs once (a module fixture, tens of seconds); the round trip and the
overrides use a quick scenario: bands 1-8 Hz, one receiver and a heavily damped two-layer
ground (loss factor 0.4), whose moving-load table of k_G is about eight times coarser
(railvib.ground.under_track.ground_under_track). It exercises the same code at a fraction of the cost.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import railvib as rv
from quick_scenarios import DAMPED_GROUND
from railvib import cli

HERE = Path(__file__).parent
RAILVIB = [sys.executable, "-m", "railvib"]
QUICK = """title = "quick"
speeds = [25.0]
""" + DAMPED_GROUND + """[receivers]
distances = [10.0]
[outputs]
bands = [1.0, 8.0]
"""
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def railvib(*args, cwd):
    return subprocess.run([*RAILVIB, *map(str, args)], cwd=cwd, capture_output=True, text=True)


def bad_input(result, *needles):
    """Exit 2, every needle in the message, and no traceback."""
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    for needle in needles:
        assert needle in result.stderr, result.stderr


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("run")
    return railvib("run", "--out", "out", cwd=folder), folder / "out"


def test_default_run_prints_the_table_and_writes_readable_files(default_run):
    result, out = default_run
    assert result.returncode == 0, result.stderr
    # Header: the speed, the passby time of one 23 m Mk 3 at 25 m/s (0.92 s) and v0.
    assert "speed 25 m/s" in result.stdout and "T = 0.92 s" in result.stdout and "v0 = 1e-09 m/s" in result.stdout
    for receiver in ("receiver 5 m", "receiver 10 m", "receiver 20 m"):
        assert receiver in result.stdout
    # One row per band from 1 to 80 Hz (20 bands) after the two header lines.
    rows = [line for line in result.stdout.splitlines() if line.strip() and line.split()[0] in ("1", "80", "16")]
    assert len(rows) == 3
    with (out / "levels.csv").open() as stream:
        table = list(csv.DictReader(stream))
    assert len(table) == 3 * 20
    assert {float(r["distance [m]"]) for r in table} == {5.0, 10.0, 20.0}
    document = json.loads((out / "levels.json").read_text())
    assert document["distances"] == [5.0, 10.0, 20.0] and document["reference_velocity"] == 1e-9
    assert np.shape(document["speeds"][0]["level_total"]) == (3, 20)
    resolved = tomllib.loads((out / "scenario.toml").read_text())
    assert resolved["speeds"] == [25.0] and resolved["track"]["ballast_mass"] == 3300.0
    assert (out / "levels_25mps.png").read_bytes()[:8] == PNG_SIGNATURE
    # the single numbers: the energy sum over the bands and the exposure level, in the table
    # and in the files (one per speed and receiver)
    overall = next(line for line in result.stdout.splitlines() if line.split()[:1] == ["overall"]).split()
    exposure = next(line for line in result.stdout.splitlines() if line.split()[:1] == ["exposure"]).split()
    at_5m = [float(r["level_total [dB]"]) for r in table if r["distance [m]"] == "5.0"]
    assert float(overall[1]) == pytest.approx(10 * np.log10(np.sum(10 ** (np.array(at_5m) / 10))), abs=0.05)
    assert float(table[0]["overall_level_total [dB]"]) == pytest.approx(float(overall[1]), abs=0.05)
    # exposure = overall + 10 lg(T / 1 s), T = 0.92 s
    exposure_5m = float(table[0]["overall_exposure_total [dB]"])
    assert exposure_5m == pytest.approx(float(table[0]["overall_level_total [dB]"]) + 10 * np.log10(0.92), abs=1e-9)
    assert float(exposure[1]) == pytest.approx(exposure_5m, abs=0.05)
    assert np.shape(document["speeds"][0]["overall_exposure_total"]) == (3,)
    # the default roughness covers every band's wavelengths at 25 m/s: no column, no warning
    assert "roughness" not in result.stdout.split("overall")[0] and "warning" not in result.stderr
    assert {r["roughness_coverage [-]"] for r in table} == {"1.0"}


def test_the_levels_plot_opens_and_has_one_line_per_curve(default_run):
    matplotlib_image = pytest.importorskip("matplotlib.image")
    _, out = default_run
    pixels = matplotlib_image.imread(out / "levels_25mps.png")
    # 7 x 4.5 inches at 120 dpi, RGBA.
    assert pixels.shape == (540, 840, 4)
    # Not blank: the curves put several distinct colours on the canvas.
    assert len(np.unique(pixels.reshape(-1, 4)[:, :3].round(2), axis=0)) > 20


def test_resolved_scenario_rerun_gives_identical_results(tmp_path):
    (tmp_path / "quick.toml").write_text(QUICK)
    first_run = railvib("run", "quick.toml", "--out", "out", cwd=tmp_path)
    assert first_run.returncode == 0, first_run.stderr
    out = tmp_path / "out"
    again = railvib("run", out / "scenario.toml", "--out", tmp_path / "again", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "again" / "levels.csv").read_text() == (out / "levels.csv").read_text()
    assert (tmp_path / "again" / "levels.json").read_text() == (out / "levels.json").read_text()
    # Re-resolving changes no value but the output folder (the comments say where values came from).
    first = tomllib.loads((out / "scenario.toml").read_text())
    second = tomllib.loads((tmp_path / "again" / "scenario.toml").read_text())
    assert first["outputs"].pop("folder") == "out"
    assert second["outputs"].pop("folder") == str(tmp_path / "again")
    assert first == second


def test_command_line_overrides_reach_the_results(tmp_path):
    (tmp_path / "quick.toml").write_text(QUICK)
    # 216 km/h is 60 m/s; --netcdf with two speeds once failed after the whole computation
    result = railvib("run", "quick.toml", "--speeds", 25, "216km/h", "--distances", 8, "--v0", 5e-8, "--out", "o",
                     "--netcdf", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    out = tmp_path / "o"
    document = json.loads((out / "levels.json").read_text())
    assert [s["speed"] for s in document["speeds"]] == pytest.approx([25.0, 60.0], rel=1e-15)
    assert document["distances"] == [8.0] and document["reference_velocity"] == 5e-8
    assert tomllib.loads((out / "scenario.toml").read_text())["speeds"] == pytest.approx([25.0, 60.0], rel=1e-15)
    assert (out / "levels_60mps.png").exists()
    # staged in a private temporary folder, renamed into place: the permissions of any new folder
    (tmp_path / "reference").mkdir()
    assert out.stat().st_mode & 0o777 == (tmp_path / "reference").stat().st_mode & 0o777
    xarray = pytest.importorskip("xarray")
    with xarray.open_dataset(out / "levels.nc") as data:
        assert data["level_total"].dims == ("speed", "receiver", "band") and data["level_total"].shape == (2, 1, 10)
        assert data["velocity_psd_one_sided_total"].dims == ("speed", "receiver", "frequency_index")
    # Output is not a terminal here: no progress bar on stderr.
    assert "speeds:" not in result.stderr and "%|" not in result.stderr

    # A second run into the same folder with one speed, on the centreline and without
    # --netcdf: the first run's levels_60mps.png and levels.nc go, a user's file stays.
    (out / "notes.txt").write_text("mine")
    again = railvib("run", "quick.toml", "--distances", 0, "--out", "o", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert sorted(p.name for p in out.iterdir()) == ["levels.csv", "levels.json", "levels_25mps.png", "notes.txt",
                                                     "scenario.toml", "spectra.csv"]
    assert not list(tmp_path.glob(".o.partial-*"))
    # y = 0 is computed, and flagged: the ground under the track, not the free field
    assert "railvib: warning: distances: the receiver(s) at 0 m lie within the track's half-width" in again.stderr
    assert np.all(np.isfinite(json.loads((out / "levels.json").read_text())["speeds"][0]["level_total"]))


WRONG_KEY = '[ground]\nprest = "sheng2004"\n'
NU = """[ground]
[[ground.layers]]
thickness = 2.0
young_modulus = 30e6
poisson_ratio = 0.6
density = 1550
[ground.halfspace]
young_modulus = 360e6
poisson_ratio = 0.49
density = 2000
"""


@pytest.mark.parametrize("text, needles", [
    (WRONG_KEY, ["ground.prest", "did you mean 'preset'"]),
    (NU, ["ground.layers[0].poisson_ratio", "(-1, 0.5)", "0.6"]),
    (NU.replace("thickness = 2.0", "thickness = -2.0").replace("0.6", "0.4"),
     ["ground.layers[0].thickness", "> 0 [m]", "-2.0"]),
    ("[ground\npreset = 1\n", ["not valid TOML", "line 1"]),
], ids=["unknown key", "poisson 0.6", "negative thickness", "malformed"])
def test_bad_scenario_files_exit_2_naming_file_and_key(tmp_path, text, needles):
    (tmp_path / "bad.toml").write_text(text)
    bad_input(railvib("run", "bad.toml", cwd=tmp_path), "bad.toml", *needles)


@pytest.mark.parametrize("text, options, needles", [
    ('[outputs]\nbands = [1.0, 400.0]\n', [], ["bad.toml: outputs.bands[1]", "in [1, 250] [Hz]", "400.0"]),
    ('[ground.winkler]\nstiffness = 1e8\n', [], ["bad.toml: ground.winkler", "not accepted", "layered ground"]),
    ('speeds = ["300 mph"]\n', [], ["bad.toml: speeds[0]", '"300 km/h"', "'300 mph'"]),
    ("", ["--speeds", "fast"], ["command line: speeds[0]", "> 0 [m/s]", "'fast'"]),
    ("", ["--out", "a_file"], ["--out: 'a_file' is an existing file, not a folder"]),
    ("", ["--out", "a_file/below"], ["--out: 'a_file/below' cannot be written"]),
    ('[outputs]\nfolder = "a_file"\n', [], ["bad.toml: outputs.folder: 'a_file' is an existing file"]),
], ids=["bands above 250 Hz", "winkler", "speed unit", "speed word", "out is a file", "out below a file",
        "folder is a file"])
def test_bad_input_exits_2_before_computing_and_writes_nothing(tmp_path, text, options, needles):
    (tmp_path / "bad.toml").write_text(text)
    (tmp_path / "a_file").write_text("not a folder")
    bad_input(railvib("run", "bad.toml", *options, cwd=tmp_path), *needles)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file", "bad.toml"]


def test_missing_file_exits_2(tmp_path):
    bad_input(railvib("run", "nowhere.toml", cwd=tmp_path), "nowhere.toml", "no such file")


def test_every_error_in_a_file_is_reported_at_once(tmp_path):
    text = NU.replace("thickness = 2.0", "thickness = -2.0") + 'speeds = 3\n[outputs]\nreference_velocty = 1\n'
    # (speeds after [ground.halfspace] belongs to that table: an unknown key there too)
    (tmp_path / "bad.toml").write_text(text)
    result = railvib("run", "bad.toml", cwd=tmp_path)
    bad_input(result, "ground.layers[0].thickness", "ground.layers[0].poisson_ratio", "ground.halfspace.speeds",
              "outputs.reference_velocty", "did you mean 'reference_velocity'", "4 problems")


def test_bad_command_line_exits_2(tmp_path):
    assert railvib("run", "--speeds", "fast", cwd=tmp_path).returncode == 2
    assert railvib("frobnicate", cwd=tmp_path).returncode == 2
    bad_input(railvib("run", "--speeds", -5, cwd=tmp_path), "command line", "speeds[0]", "> 0 [m/s]")


def test_presets_lists_every_preset_with_its_source(tmp_path):
    result = railvib("presets", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    for names in rv.presets.names().values():
        for name in names:
            assert f"  {name}\n" in result.stdout
    assert "Table 2" in result.stdout and "Table 5" in result.stdout
    only = railvib("presets", "tracks", cwd=tmp_path).stdout
    assert "sheng2004_slab" in only and "mk3" not in only


@pytest.mark.parametrize("name, section", [("sheng2004", "ground"), ("sheng2004_slab", "track"),
                                           ("mk3", "train"), ("sheng2004_single_axle", "train")])
def test_show_prints_toml_that_builds_the_preset(tmp_path, name, section):
    from railvib.scenario import parse_scenario
    result = railvib("show", name, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    # The single axle has no length (the paper gives none), so T must be given.
    document = {**tomllib.loads(result.stdout), "outputs": {"passby_time": 1.0}}
    scenario = parse_scenario(document, source="shown")
    if section == "ground":
        built, preset = scenario.build_ground(), rv.presets.ground(name)
        assert built.layers == preset.layers and built.halfspace == preset.halfspace
    elif section == "track":
        assert scenario.build_track() == rv.presets.track(name)
    else:
        assert scenario.build_train().vehicles[0] == rv.presets.vehicle(name)


def test_show_roughness_gives_band_levels_that_match_the_preset(tmp_path):
    from railvib.scenario import parse_scenario
    result = railvib("show", "fra_class_6", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    spectrum = parse_scenario(tomllib.loads(result.stdout)).build_roughness()
    reference = rv.roughness.preset("fra_class_6")
    wavelengths = reference.band_wavelengths()
    # The levels are printed to 3 decimals: 5e-4 dB is the rounding.
    np.testing.assert_allclose(spectrum.band_levels(wavelengths), reference.band_levels(wavelengths), atol=5e-4)


def test_show_unknown_preset_exits_2_with_a_hint(tmp_path):
    bad_input(railvib("show", "mk4", cwd=tmp_path), "unknown preset 'mk4'", "did you mean 'mk3'")


def test_dispersion_writes_table_csv_and_png(tmp_path):
    result = railvib("dispersion", "--max-frequency", 40, "--modes", 2, "--out", "d", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "cut-on" in result.stdout
    with (tmp_path / "d" / "dispersion.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 200
    # At 40 Hz the Table 2 ground's fundamental mode runs near the layer's Rayleigh speed
    # (77 m/s), above it and below the layer's shear speed (81 m/s): the short-wave limit.
    assert 77.0 < float(rows[-1]["mode 0 phase velocity [m/s]"]) < 81.1
    assert (tmp_path / "d" / "dispersion.png").read_bytes()[:8] == PNG_SIGNATURE


def test_dispersion_of_a_winkler_bed_is_bad_input(tmp_path):
    (tmp_path / "w.toml").write_text("[ground.winkler]\nstiffness = 1e8\n")
    bad_input(railvib("dispersion", "w.toml", cwd=tmp_path), "w.toml", "ground.winkler", "layered ground")


def test_ground_describes_the_preset(tmp_path):
    result = railvib("ground", cwd=tmp_path)
    assert result.returncode == 0 and "surface compliance" in result.stdout
    bad_input(railvib("ground", "--ground", "clay", cwd=tmp_path), "unknown ground preset 'clay'")


# -- in-process: the parts a subprocess cannot steer -----------------------------------------


def test_unexpected_errors_exit_1_without_traceback(monkeypatch, capsys):
    def broken(args):
        raise RuntimeError("boom")
    monkeypatch.setattr(cli, "_presets_command", broken)
    assert cli.main(["presets"]) == 1
    err = capsys.readouterr().err
    assert "RuntimeError: boom" in err and "Traceback" not in err


@pytest.mark.parametrize("interruption", [RuntimeError("boom"), KeyboardInterrupt()], ids=["failure", "ctrl-c"])
def test_a_failed_or_interrupted_run_leaves_the_previous_output(tmp_path, monkeypatch, capsys, interruption):
    # The previous run's files, then a run that fails (or is interrupted) during the
    # computation: scenario.toml was once written before it and replaced the old one.
    out = tmp_path / "out"
    out.mkdir()
    before = {"scenario.toml": "old scenario", "levels.csv": "old levels", "levels_60mps.png": "old plot"}
    for name, text in before.items():
        (out / name).write_text(text)
    (tmp_path / "quick.toml").write_text(QUICK)

    def broken(*args, **kwargs):
        raise interruption
    monkeypatch.setattr(cli, "_predict", broken)
    code = cli.main(["run", str(tmp_path / "quick.toml"), "--out", str(out)])
    assert code == (130 if isinstance(interruption, KeyboardInterrupt) else 1)
    assert {p.name: p.read_text() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "quick.toml"]   # no staging folder left


def test_the_table_marks_bands_the_roughness_does_not_cover():
    from types import SimpleNamespace
    centres = 10.0 ** (np.arange(0, 3) / 10)
    levels = np.array([[60.0, 61.0, 62.0]])
    p = SimpleNamespace(band_centres=centres, level_total=levels, level_quasistatic=levels,
                        level_dynamic=np.array([[-np.inf, 50.0, 55.0]]), passby_time=1.0, reference_velocity=1e-9,
                        roughness_coverage=np.array([0.0, 0.5, 1.0]))
    rows = cli._level_table(p, 25.0, [10.0]).splitlines()
    assert rows[2].rstrip().endswith("roughness")
    assert rows[3].split()[-2:] == ["-inf", "none"] and rows[4].split()[-1] == "50%"
    assert rows[5].split()[-1] == "55.0"     # a band fully covered has no mark
    assert any(line.startswith("roughness: ") for line in rows)


def test_the_table_shows_the_error_where_it_exceeds_the_validated_floor():
    # level_error at the floor everywhere but one band (0.34 dB at one receiver) and one
    # unbounded band: the column appears with those two marked; a prediction at the floor
    # everywhere has no column.
    from types import SimpleNamespace
    from railvib.prediction.spectra import ERROR_FLOOR
    centres = 10.0 ** (np.arange(0, 3) / 10)
    levels = np.array([[60.0, 61.0, 62.0], [50.0, 51.0, 52.0]])
    error = np.array([[ERROR_FLOOR, 0.34, np.inf], [ERROR_FLOOR, ERROR_FLOOR, np.inf]])
    p = SimpleNamespace(band_centres=centres, level_total=levels, level_quasistatic=levels, level_dynamic=levels,
                        passby_time=1.0, reference_velocity=1e-9, level_error=error)
    rows = cli._level_table(p, 25.0, [5.0, 10.0]).splitlines()
    assert rows[2].rstrip().endswith("error")
    assert rows[3].split()[-1] == "50.0" and rows[4].split()[-1] == "+-0.34" and rows[5].split()[-1] == "unbounded"
    assert any(line.startswith("error: ") for line in rows)
    p.level_error = np.full(levels.shape, ERROR_FLOOR)
    assert "error" not in cli._level_table(p, 25.0, [5.0, 10.0]).splitlines()[2]
