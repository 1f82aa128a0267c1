"""Free waves of the undamped track on its ground, the critical speed and the brute-force check
(docs/model.md, section 12)."""

import dataclasses
import math

import numpy as np
import pytest

import railvib as rv
from railvib.track.critical_speed import (CriticalSpeedWarning, free_track_dispersion_curves, speed_warning,
                                          undamped_strip_compliance)

TABLE2 = rv.presets.ground("sheng2004")


def track_ground(track, ground="sheng2004"):
    return rv.TrackGround(rv.presets.track(track), rv.presets.ground(ground))


@pytest.fixture(scope="module")
def lighter():
    return track_ground("sheng2004_lighter")


def test_undamped_strip_compliance_is_the_limit_of_the_damped_engine():
    """H of the undamped ground: the static value of the engine exactly, and at 20 Hz the limit of
    the damped engine as the loss factor -> 0 (error proportional to eta)."""
    beta = np.array([0.05, 0.3, 1.0, 3.0])
    static = rv.strip_load_response(TABLE2, beta, [0.0], 0.0, half_width=1.35, tolerance=1e-8)[:, 0].real
    np.testing.assert_allclose(undamped_strip_compliance(TABLE2, beta, 0.0, 1.35), static, rtol=1e-6)
    beta = np.array([1.2, 1.5, 3.0])
    mine = undamped_strip_compliance(TABLE2, beta, 20.0, 1.35)
    errors = []
    for eta in (1e-3, 1e-4):
        damped = rv.LayeredGround([rv.Layer(2.0, 30e6, 0.47, 1550.0, eta)], rv.HalfSpace(360e6, 0.49, 2000.0, eta))
        H = rv.strip_load_response(damped, beta, [0.0], 20.0, half_width=1.35, tolerance=1e-8)[:, 0]
        errors.append(np.max(np.abs(mine / H.real - 1)))
    assert errors[1] < 2e-5 and errors[1] < 0.2 * errors[0]


def test_compliance_increases_with_frequency():
    """Foster: dH/d(omega^2) > 0 for a lossless ground without radiation: the count is monotone."""
    beta = 3.0
    H = [undamped_strip_compliance(TABLE2, beta, f, 1.35)[0] for f in (0.0, 10.0, 20.0, 30.0)]
    assert np.all(np.diff(H) > 0)


def test_lowest_branch_hugs_the_ground_mode_and_ends_on_it(lighter):
    f = np.array([5.0, 10.0, 15.0, 19.0, 21.0, 23.0, 30.0])
    curves = lighter.dispersion_curves(f, 2)
    c, c0 = curves.phase_velocity[:, 0], curves.ground_phase_velocity
    trapped = f < 21.28
    assert np.all(c[trapped] < c0[trapped])          # slower than the ground: trapped
    assert np.all(c[trapped][:2] > 0.999 * c0[trapped][:2])   # the ground's mode, barely slowed
    assert c[2] < 0.97 * c0[2]                         # 15 Hz: visibly slowed by the track
    assert np.all(np.isnan(c[~trapped]))               # beyond the end it radiates


def test_finer_grid_finds_the_same_branches(lighter):
    """None skipped: twice and four times the wavenumber grid give the same roots."""
    f = np.array([8.0, 17.0, 20.0, 40.0, 90.0, 130.0])
    coarse = lighter.dispersion_curves(f, 3, grid_size=48)
    fine = lighter.dispersion_curves(f, 3, grid_size=192)
    np.testing.assert_array_equal(np.isnan(coarse.wavenumber), np.isnan(fine.wavenumber))
    np.testing.assert_allclose(coarse.wavenumber, fine.wavenumber, rtol=1e-8)
    np.testing.assert_array_equal(coarse.root_count, fine.root_count)


def test_track_modified_cut_on_of_the_lighter_track(lighter):
    """Paper Fig. 4: the rail receptance at 0 m/s peaks at 16 Hz. That is where the lowest branch
    turns away from the ground's fundamental mode: its group velocity is smallest there."""
    f = np.linspace(12.0, 21.0, 37)
    beta = lighter.dispersion_curves(f, 1).wavenumber[:, 0]
    group = 2 * math.pi * np.diff(f) / np.diff(beta)
    f_mid = 0.5 * (f[1:] + f[:-1])
    assert 15.0 < f_mid[np.argmin(group)] < 17.5


@pytest.mark.parametrize("track, expected", [("sheng2004_lighter", 103.09), ("sheng2004_heavier", 85.02),
                                             ("sheng2004_slab", 170.47)])
def test_critical_speed_of_the_paper_tracks(track, expected):
    result = rv.critical_speed(track_ground(track))
    assert result.speed == pytest.approx(expected, rel=2e-3)
    # for these tracks the lowest phase velocity is at the end of the branch, flagged as such,
    # where it equals the uncoupled crossing (the free track's bending wave on the ground's mode)
    assert result.at_branch_end
    assert result.uncoupled_speed == pytest.approx(result.speed, rel=1e-9)
    assert result.wavenumber == pytest.approx(2 * math.pi * result.frequency / result.speed, rel=1e-9)


def test_critical_speed_of_the_soft_soil_case():
    result = rv.critical_speed(track_ground("mezher2016", "mezher2016"))
    assert result.speed == pytest.approx(76.32, rel=2e-3)
    assert result.frequency == pytest.approx(11.87, rel=5e-3)


def test_uncoupled_crossing_is_the_free_track_on_the_ground_mode(lighter):
    result = rv.critical_speed(lighter)
    free = free_track_dispersion_curves(lighter.track, [result.uncoupled_frequency], 1)
    assert free.wavenumber[0, 0] == pytest.approx(result.uncoupled_wavenumber, rel=1e-6)
    modes = rv.dispersion_curves(TABLE2, [result.uncoupled_frequency], 1)
    assert modes.phase_velocity[0, 0] == pytest.approx(result.uncoupled_speed, rel=1e-6)


def test_critical_speed_is_remembered_by_the_parameters(lighter):
    first = rv.critical_speed(lighter)
    assert rv.critical_speed(lighter) is first
    # a new model of the same parameters (a study's next case) finds it without a search
    assert rv.critical_speed(track_ground("sheng2004_lighter")) is first
    # other parameters, another search: a pad 1 % stiffer changes the coupled branch
    stiffer = dataclasses.replace(rv.presets.track("sheng2004_lighter"),
                                  pad_stiffness=1.01 * rv.presets.track("sheng2004_lighter").pad_stiffness)
    other = rv.critical_speed(rv.TrackGround(stiffer, TABLE2))
    assert other is not first and other.speed != first.speed
    # where there is none, the refusal is remembered and repeated
    for _ in range(2):
        with pytest.raises(ValueError, match="max_frequency"):
            rv.critical_speed(lighter, max_frequency=5.0)


@pytest.fixture
def fresh_memory(tmp_path, monkeypatch):
    """An empty in-process memo and a cache folder of this test's own: (folder, memo)."""
    import importlib
    from collections import OrderedDict
    module = importlib.import_module("railvib.track.critical_speed")   # the package exports the function
    monkeypatch.setenv("RAILVIB_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(module, "_FOUND", OrderedDict())
    return tmp_path, module


def _no_search(*args):
    raise AssertionError("searched again: the stored result was not used")


def test_critical_speed_is_kept_on_disk_for_other_processes(fresh_memory, monkeypatch):
    """A search's result is saved in the cache folder; a process that has not searched (here:
    this one with its memo cleared and the search disabled; and a second process) reads the
    same numbers bit for bit, the original search's elapsed time included (recomputing would
    give another), and its refusals too."""
    import subprocess
    import sys
    from collections import OrderedDict
    folder, module = fresh_memory
    first = rv.critical_speed(track_ground("sheng2004_lighter"))
    with pytest.raises(ValueError, match="max_frequency") as refused:
        rv.critical_speed(track_ground("sheng2004_lighter"), max_frequency=5.0)
    assert len(list(folder.glob("critical-speed-*.json"))) == 2
    monkeypatch.setattr(module, "_FOUND", OrderedDict())
    monkeypatch.setattr(module, "_search", _no_search)
    again = rv.critical_speed(track_ground("sheng2004_lighter"))
    assert again == first and again.elapsed == first.elapsed
    assert [float(v).hex() for v in dataclasses.astuple(again)[:3]] == [v.hex() for v in (
        first.speed, first.frequency, first.wavenumber)]
    with pytest.raises(ValueError) as repeated:
        rv.critical_speed(track_ground("sheng2004_lighter"), max_frequency=5.0)
    assert str(repeated.value) == str(refused.value)
    child = ("import dataclasses, importlib, json, railvib as rv\n"
             "module = importlib.import_module('railvib.track.critical_speed')\n"
             "module._search = None  # a search would fail: the result must come from the file\n"
             "found = rv.critical_speed(rv.TrackGround(rv.presets.track('sheng2004_lighter'),"
             " rv.presets.ground('sheng2004')))\n"
             "print(json.dumps({k: float(v).hex() for k, v in dataclasses.asdict(found).items()}))")
    done = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, check=True,
                          env={**__import__("os").environ, "RAILVIB_CACHE_DIR": str(folder)})
    import json
    assert json.loads(done.stdout) == {k: float(v).hex() for k, v in dataclasses.asdict(first).items()}


def test_a_corrupt_critical_speed_file_is_recomputed_and_replaced(fresh_memory, monkeypatch):
    from collections import OrderedDict
    folder, module = fresh_memory
    first = rv.critical_speed(track_ground("sheng2004_heavier"))
    (path,) = folder.glob("critical-speed-*.json")
    text = path.read_text(encoding="utf-8")
    for damaged in (text[: len(text) // 2], text.replace('"speed"', '"sped"'), text.replace("true", '"yes"')):
        path.write_text(damaged, encoding="utf-8")
        monkeypatch.setattr(module, "_FOUND", OrderedDict())
        with pytest.warns(RuntimeWarning, match="ignoring the critical-speed cache file"):
            recomputed = rv.critical_speed(track_ground("sheng2004_heavier"))
        assert recomputed == first and recomputed.elapsed != first.elapsed   # searched again
        assert path.read_text(encoding="utf-8") != damaged                    # and replaced


def test_critical_speed_files_are_by_parameters_and_off_with_the_cache(fresh_memory, monkeypatch):
    folder, module = fresh_memory
    rv.critical_speed(track_ground("sheng2004_heavier"))
    rv.critical_speed(track_ground("sheng2004_heavier"), max_frequency=150.0)
    assert len(list(folder.glob("critical-speed-*.json"))) == 2
    monkeypatch.setenv("RAILVIB_CACHE_DIR", "off")
    rv.critical_speed(track_ground("sheng2004_heavier"), max_frequency=120.0)
    assert len(list(folder.glob("critical-speed-*.json"))) == 2


def test_brute_force_peak_light(lighter):
    """The maximum rail deflection under a moving constant load peaks at the critical speed,
    within 10 % (damping, eta = 0.1 in the ground and up to 1 in the ballast, shifts and broadens
    the peak; the undamped prediction is a tangency)."""
    critical = rv.critical_speed(lighter).speed
    curve = rv.dynamic_amplification(lighter, critical * np.array([0.5, 0.9, 1.0, 1.1, 1.4]))
    assert curve.peak_speed == pytest.approx(critical, rel=0.1)
    assert curve.amplification.max() > 1.5 and np.all(curve.converged)


@pytest.mark.slow
@pytest.mark.parametrize("track, ground", [("sheng2004_lighter", "sheng2004"), ("sheng2004_heavier", "sheng2004"),
                                           ("sheng2004_slab", "sheng2004"), ("mezher2016", "mezher2016")])
def test_brute_force_peak_sweep(track, ground):
    tg = track_ground(track, ground)
    critical = rv.critical_speed(tg).speed
    speeds = critical * np.linspace(0.2, 1.5, 27)
    curve = rv.dynamic_amplification(tg, speeds)
    assert curve.peak_speed == pytest.approx(critical, rel=0.1)


def test_warning_above_the_fraction(lighter):
    critical = rv.critical_speed(lighter).speed
    assert speed_warning(lighter, 0.5 * critical) is None
    assert "critical speed" in speed_warning(lighter, 0.8 * critical)
    assert issubclass(CriticalSpeedWarning, Warning)


def test_bad_input(lighter):
    with pytest.raises(ValueError, match="layer"):
        rv.critical_speed(track_ground("sheng2004_lighter", "sheng2004_halfspace"))
    with pytest.raises(ValueError, match="max_frequency"):
        rv.critical_speed(lighter, max_frequency=5.0)
    with pytest.raises(ValueError, match="speeds"):
        rv.dynamic_amplification(lighter, [0.0, 10.0])
    with pytest.raises(ValueError, match="frequency"):
        lighter.dispersion_curves([0.0, 10.0], 1)
    with pytest.raises(ValueError, match="n_branches"):
        lighter.dispersion_curves([10.0], 0)
    winkler = rv.TrackGround(rv.presets.track("sheng2004_lighter"), rv.WinklerFoundation(1e8, 0.0))
    with pytest.raises(ValueError, match="LayeredGround"):
        rv.critical_speed(winkler)


def test_predict_states_the_critical_speed_and_warns():
    from railvib.track.critical_speed import critical_speed_or_none
    tg = track_ground("sheng2004_heavier")
    assert critical_speed_or_none(tg).speed == pytest.approx(85.02, rel=2e-3)
    with pytest.warns(CriticalSpeedWarning, match="critical speed"):
        from railvib.prediction.spectra import _check_critical_speed
        assert _check_critical_speed(tg, 83.0).speed == pytest.approx(85.02, rel=2e-3)


def test_command_line(tmp_path, capsys):
    from railvib.cli import main
    assert main(["critical-speed", "--out", str(tmp_path), "--points", "3"]) == 0
    out = capsys.readouterr().out
    assert "critical speed (coupled, undamped): 85.02 m/s" in out and "uncoupled estimate" in out
    for name in ("track_dispersion.png", "amplification.png", "track_dispersion.csv", "amplification.csv"):
        assert (tmp_path / name).stat().st_size > 0
    assert main(["critical-speed", "--out", str(tmp_path), "--points", "1"]) == 2
    assert "--points" in capsys.readouterr().err


def test_command_line_refuses_an_unusable_output_folder_before_computing(tmp_path, capsys):
    # The files appear whole or not at all, through the same staging folder as railvib run: an
    # --out that is a file is refused (exit 2, the option named) and nothing is written beside it.
    from railvib.cli import main
    target = tmp_path / "taken"
    target.write_text("a user's file", encoding="utf-8")
    assert main(["critical-speed", "--out", str(target), "--points", "3"]) == 2
    assert "--out" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]
    assert target.read_text(encoding="utf-8") == "a user's file"
