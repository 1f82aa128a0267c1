"""Study files (railvib.study.spec) and the soil Monte Carlo (railvib.study.sampling):
the cases a file makes, the distributions it draws, and every bad input named by its key."""

from __future__ import annotations

import copy
import socket
import time

import numpy as np
import pytest

from railvib import cli
from railvib.study import StudyError, parse_study, read_study
from railvib.study.sampling import MonteCarlo, Variable

BASE = {"scenario": {"speeds": [20.0], "receivers": {"distances": [10.0]}, "outputs": {"bands": [4.0, 16.0]}}}


def _errors(document) -> str:
    with pytest.raises(StudyError) as raised:
        parse_study(document, source="s.toml")
    return "\n".join(raised.value.errors)


def test_axes_make_the_cross_product_in_a_fixed_order():
    study = parse_study({**BASE, "axes": {"speeds": [20.0, 30.0], "grounds": ["sheng2004", "sheng2004_halfspace"],
                                          "tracks": ["sheng2004_heavier", "sheng2004_slab"]}})
    assert study.dims == ("track", "ground", "speed", "distance", "band")
    assert study.shape == (2, 2, 2) and len(study.cases) == 8
    assert [c.index for c in study.cases] == sorted(c.index for c in study.cases)
    assert len({c.digest for c in study.cases}) == 8
    assert len({c.group for c in study.cases}) == 2           # one k_G table per ground (same contact width)
    assert parse_study(copy.deepcopy({**BASE, "axes": {"speeds": [20.0, 30.0]}})).cases[0].digest == \
        parse_study({**BASE, "axes": {"speeds": [20.0, 40.0]}}).cases[0].digest   # same inputs, same digest


def test_another_build_of_the_code_gives_other_digests(monkeypatch):
    import railvib.study.spec as spec
    before = parse_study(copy.deepcopy(BASE)).cases[0].digest
    monkeypatch.setattr(spec, "build_fingerprint", lambda: "another build")
    after = parse_study(copy.deepcopy(BASE)).cases[0]
    assert after.digest != before and after.inputs["build"] == "another build"


def test_a_base_scenario_file_and_inline_sections(tmp_path):
    (tmp_path / "case.toml").write_text('speeds = [30.0]\n[receivers]\ndistances = [8.0, 16.0]\n')
    (tmp_path / "study.toml").write_text('base = "case.toml"\n[scenario.outputs]\nbands = [4.0, 16.0]\n'
                                         '[axes]\nroughness = ["combined_default", "fra_class_4"]\n')
    study = read_study(tmp_path / "study.toml")
    assert study.coords["speed"] == [30.0] and study.coords["distance"] == [8.0, 16.0]
    assert study.coords["roughness"] == ["combined_default", "fra_class_4"] and study.bands == (4.0, 16.0)


def test_lognormal_keeps_its_mean_and_cov_and_truncation_its_bounds():
    z = np.random.default_rng(1).standard_normal(200_000)
    x = Variable("lognormal", 0.3).transform(150.0, z)
    assert abs(x.mean() / 150.0 - 1) < 0.005 and abs(x.std() / x.mean() - 0.3) < 0.01
    t = Variable("normal", 0.5, 1.0, 3.0).transform(2.0, z)
    assert t.min() >= 1.0 and t.max() <= 3.0 and abs(np.median(t) - 2.0) < 0.01
    # inverse-CDF truncation is monotone in the draw: samples keep their order (and correlation)
    assert np.all(np.diff(t[np.argsort(z)]) >= 0)


def test_layers_are_correlated_as_asked_and_the_draws_repeat_with_the_seed():
    layer = {"s_wave_speed": Variable("lognormal", 0.2)}
    mc = MonteCarlo(20_000, 7, (layer, layer), None, np.array([[1.0, 0.6], [0.6, 1.0]]))
    z = mc.draws()
    assert abs(np.corrcoef(z[:, 0, 0], z[:, 0, 1])[0, 1] - 0.6) < 0.02
    assert np.array_equal(z, mc.draws())
    ground = {"layers": [{"thickness": 2.0, "young_modulus": 2.7e8, "poisson_ratio": 0.35, "density": 1550.0,
                          "loss_factor": 0.1}] * 2, "halfspace": "rigid"}
    grounds = MonteCarlo(3, 7, (layer,), None, None).ground_samples(ground)
    assert grounds[0]["layers"][1] == ground["layers"][1]      # the second layer is not random
    assert grounds[0]["layers"][0]["young_modulus"] != grounds[1]["layers"][0]["young_modulus"]


@pytest.mark.parametrize("change, key", [
    ({"axes": {"colours": [1]}}, "axes.colours: unknown key"),
    ({"axes": {"grounds": ["sheng2004", "clay"]}}, "axes.grounds[1] (clay)"),
    ({"axes": {"roughness": ["fra_class_9"]}}, "roughness.preset: unknown preset"),
    ({"axes": {"speeds": [20.0, -5.0]}}, "axes.speeds"),
    ({"monte_carlo": {"samples": 0, "layers": [{"s_wave_speed": 0.2}]}}, "monte_carlo.samples: must be an integer >= 1"),
    ({"monte_carlo": {"samples": 4, "layers": [{"s_wave_speed": -0.2}]}},
     "monte_carlo.layers[0].s_wave_speed.cov: must be >= 0"),
    ({"monte_carlo": {"samples": 4, "layers": [{"thickness": {"distribution": "normal", "cov": 0.3}}]}},
     "monte_carlo.layers[0].thickness.minimum: a normal thickness can go <= 0"),
    ({"monte_carlo": {"samples": 4, "layers": [{"thickness": {"distribution": "normal", "cov": 0.3,
                                                              "minimum": 0.0}}]}}, "thickness.minimum"),
    ({"monte_carlo": {"samples": 4, "layers": [{"s_wave_speed": 0.1}] * 2}},
     "monte_carlo.layers: 2 layer(s) given"),
    ({"monte_carlo": {"samples": 4, "correlation": 1.5, "layers": [{"s_wave_speed": 0.1}]}},
     "monte_carlo.correlation"),
    ({"mitigation": {"options": [{"name": "a", "track": "sheng2004_slab"}]}}, "mitigation.options: must be a list "
                                                                              "of two or more"),
    ({"mitigation": {"reference": "c", "options": [{"name": "a", "track": "sheng2004_slab"},
                                                   {"name": "b", "track": "sheng2004_heavier"}]}},
     "mitigation.reference"),
    ({"settings": {"quadrature_points": 0}}, "settings.quadrature_points"),
])
def test_bad_study_files_name_the_key(change, key):
    assert key in _errors({**copy.deepcopy(BASE), **change})


def test_the_command_line_exits_2_on_a_bad_study_file(tmp_path, capsys):
    (tmp_path / "s.toml").write_text('[monte_carlo]\nsamples = 0\n')
    assert cli.main(["study", str(tmp_path / "s.toml")]) == 2
    assert "monte_carlo.samples" in capsys.readouterr().err
    assert cli.main(["study", str(tmp_path / "missing.toml")]) == 2


def test_a_scheduler_that_does_not_answer_is_a_clear_error_in_bounded_time(tmp_path, capsys):
    pytest.importorskip("dask.distributed")
    with socket.socket() as sock:                   # a free port on this machine: nothing listens there
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    (tmp_path / "s.toml").write_text('[scenario.receivers]\ndistances = [10.0]\n')
    start = time.perf_counter()
    code = cli.main(["study", str(tmp_path / "s.toml"), "--scheduler", f"tcp://127.0.0.1:{port}", "--timeout", "2",
                     "--out", str(tmp_path / "out")])
    assert code == 2 and time.perf_counter() - start < 20
    assert "scheduler: no Dask scheduler answered" in capsys.readouterr().err


def test_the_example_study_file_reads():
    from pathlib import Path
    study = read_study(Path(__file__).resolve().parents[1] / "examples" / "study.toml")
    assert study.dims == ("option", "sample", "speed", "distance", "band") and study.reference == "ballasted"
