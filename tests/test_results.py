"""Results writers (CSV, JSON), pandas/xarray views and NetCDF, and the plots."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import railvib as rv
from railvib import results
from dataclasses import dataclass


@dataclass(frozen=True)
class PredictionLike:
    """The attributes of railvib.Prediction that the writers read."""

    band_centres: np.ndarray
    level_total: np.ndarray
    level_quasistatic: np.ndarray
    level_dynamic: np.ndarray
    passby_time: float
    reference_velocity: float
    speed: float
    distances: np.ndarray
    frequency: np.ndarray
    velocity_total: np.ndarray

CENTRES = 10.0 ** (np.arange(0, 4) / 10)          # 1 to 2 Hz, four bands
DISTANCES = np.array([5.0, 10.0])


def prediction(speed=25.0, offset=0.0, frequency=(1.0, 2.0, 3.0)):
    total = np.array([[70.0, 71.0, 72.0, -np.inf], [60.0, 61.0, 62.0, 63.0]]) + offset
    frequency = np.asarray(frequency, float)
    spectrum = 1e-12 * np.arange(1, 2 * frequency.size + 1, dtype=float).reshape(2, -1)
    return PredictionLike(CENTRES, total, total - 3.0, total - 1.0, 0.92, 1e-9, speed, DISTANCES, frequency,
                          spectrum)


def test_csv_has_one_row_per_speed_receiver_band_with_units(tmp_path):
    path = results.write_csv(tmp_path / "l.csv", [prediction(25.0), prediction(60.0, offset=5.0)])
    with path.open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 2 * 2 * 4
    row = rows[4 + 1]    # speed 25, receiver 10 m, band 1.25 Hz
    assert row["speed [m/s]"] == "25.0" and row["distance [m]"] == "10.0" and row["band [Hz]"] == "1.25"
    assert float(row["band centre [Hz]"]) == CENTRES[1] and float(row["level_total [dB]"]) == 61.0
    assert float(rows[-1]["level_total [dB]"]) == 68.0 and float(rows[-1]["level_quasistatic [dB]"]) == 65.0


def test_json_keeps_values_and_writes_minus_infinity_as_null(tmp_path):
    path = results.write_json(tmp_path / "l.json", [prediction()], metadata={"title": "t"})
    document = json.loads(path.read_text())
    assert document["units"]["levels"] == "dB re 1e-09 m/s" and document["metadata"] == {"title": "t"}
    entry = document["speeds"][0]
    assert entry["level_total"][0] == [70.0, 71.0, 72.0, None]
    assert entry["frequency"] == [1.0, 2.0, 3.0] and entry["velocity_esd_two_sided_total"][1][2] == 6e-12
    # the one-sided PSD over T: 2 ESD / T
    assert entry["velocity_psd_one_sided_total"][1][2] == pytest.approx(2 * 6e-12 / 0.92, rel=1e-15)
    assert document["units"]["velocity_psd_one_sided_total"] == "(m/s)^2/Hz"
    assert "one-sided" in document["meaning"]["velocity_psd_one_sided_total"]
    assert "two-sided" in document["meaning"]["velocity_esd_two_sided_total"]


def test_spectra_csv_only_when_there_are_spectra(tmp_path):
    assert results.write_spectra_csv(tmp_path / "s.csv", prediction()).exists()
    bare = type("Bare", (), dict(band_centres=CENTRES, level_total=np.zeros((2, 4)), level_quasistatic=np.zeros((2, 4)),
                                 level_dynamic=np.zeros((2, 4)), passby_time=1.0, reference_velocity=1e-9))()
    assert results.write_spectra_csv(tmp_path / "t.csv", bare, speeds=[25.0], distances=DISTANCES) is None
    with pytest.raises(ValueError, match="distances"):
        results.write_csv(tmp_path / "u.csv", bare, speeds=[25.0])


def test_dataframe_is_long_format_with_units():
    pytest.importorskip("pandas")
    frame = results.to_dataframe([prediction(25.0), prediction(60.0)])
    assert len(frame) == 16 and list(frame.columns[:4]) == ["speed", "distance", "band", "band_centre"]
    assert frame.attrs["units"]["level_total"] == "dB re 1e-09 m/s"
    assert frame.query("speed == 60 and distance == 5 and band == 1.6")["level_total"].item() == 72.0


def test_xarray_dims_and_netcdf_round_trip_with_two_speeds(tmp_path):
    # Each speed has its own frequency grid (a prediction's follows c / axle span): the two
    # speeds here have 3 and 5 frequencies, which once failed to stack ("all input arrays must
    # have the same shape").
    xarray = pytest.importorskip("xarray")
    both = [prediction(25.0), prediction(60.0, offset=5.0, frequency=(1.0, 1.5, 2.0, 2.5, 3.0))]
    data = results.to_xarray(both)
    assert data["level_total"].dims == ("speed", "receiver", "band")
    assert data["overall_level_total"].dims == ("speed", "receiver")
    assert data["velocity_psd_one_sided_total"].dims == ("speed", "receiver", "frequency_index")
    assert data["frequency"].dims == ("speed", "frequency_index")
    assert data["level_total"].sel(speed=60.0, receiver=10.0).values[0] == 65.0
    # the shorter grid is padded with NaN
    np.testing.assert_array_equal(data["frequency"].sel(speed=25.0).values, [1.0, 2.0, 3.0, np.nan, np.nan])
    assert data["velocity_esd_two_sided_total"].sel(speed=60.0, receiver=10.0).values[4] == 10e-12
    path = results.to_netcdf(tmp_path / "l.nc", both)
    with xarray.open_dataset(path) as back:
        xarray.testing.assert_identical(back.load(), data)


def test_predictions_with_different_bands_are_refused_together():
    pytest.importorskip("xarray")
    shifted = prediction(60.0)
    shifted = PredictionLike(**{**shifted.__dict__, "band_centres": 10.0 ** (np.arange(1, 5) / 10)})
    with pytest.raises(ValueError, match="band_centres"):
        results.to_xarray([prediction(25.0), shifted])


def test_csv_has_exposure_overall_and_coverage_columns(tmp_path):
    p = prediction()
    path = results.write_csv(tmp_path / "l.csv", [p])
    with path.open() as stream:
        rows = list(csv.DictReader(stream))
    row = rows[4]    # receiver 10 m, band 1 Hz
    # exposure = level + 10 lg(T / 1 s), from the levels when a prediction-like has none
    assert float(row["exposure_total [dB]"]) == pytest.approx(60.0 + 10 * np.log10(0.92), abs=1e-12)
    # the overall level: the energy sum over the bands, the same on every row of the receiver
    overall = 10 * np.log10(np.sum(10 ** (p.level_total[1] / 10)))
    assert [float(r["overall_level_total [dB]"]) for r in rows[4:]] == pytest.approx([overall] * 4, abs=1e-12)
    assert float(rows[0]["overall_level_total [dB]"]) == pytest.approx(10 * np.log10(np.sum(10 ** (
        np.array([70.0, 71.0, 72.0]) / 10))), abs=1e-12)     # a -inf band adds nothing
    assert float(row["overall_exposure_total [dB]"]) == pytest.approx(overall + 10 * np.log10(0.92), abs=1e-12)
    # no coverage on a prediction-like without it: blank, not invented
    assert row["roughness_coverage [-]"] == ""


def test_spectra_write_each_frequency_once_with_sides_in_the_names(tmp_path):
    # Band edges reach the grid from two constructions, 4.4e-16 apart: written once.
    edge = 10 ** 0.05
    p = prediction(frequency=(1.0, edge, edge * (1 + 4e-16)))
    path = results.write_spectra_csv(tmp_path / "s.csv", p)
    with path.open() as stream:
        rows = list(csv.DictReader(stream))
    assert [float(r["frequency [Hz]"]) for r in rows[:2]] == [1.0, edge] and len(rows) == 2 * 2
    assert list(rows[0])[3:] == ["velocity_psd_one_sided_total [(m/s)^2/Hz]",
                                 "velocity_esd_two_sided_total [(m/s)^2/Hz^2]"]


# -- plots --------------------------------------------------------------------------------


def axes_of(figure):
    assert len(figure.axes) == 1
    return figure.axes[0]


def test_levels_plot_shows_total_and_quasistatic_per_receiver(tmp_path):
    plotting = pytest.importorskip("railvib.plotting")
    pytest.importorskip("matplotlib")
    axes = axes_of(plotting.plot_levels(prediction()))
    assert axes.get_ylabel() == "vertical velocity level [dB re 1e-09 m/s]"
    assert "[Hz]" in axes.get_xlabel()
    labels = [line.get_label() for line in axes.get_lines()]
    assert labels == ["5 m, total", "5 m, quasi-static", "10 m, total", "10 m, quasi-static"]
    np.testing.assert_array_equal(axes.get_lines()[3].get_ydata(), prediction().level_quasistatic[1])


def test_force_spectra_plot(tmp_path):
    plotting = pytest.importorskip("railvib.plotting")
    pytest.importorskip("matplotlib")
    f = np.linspace(1, 80, 50)
    force = np.stack([1e3 / f, 2e3 / f], axis=1) * (1 + 1j)
    figure = plotting.plot_force_spectra(f, force, unit="N/m")
    axes = axes_of(figure)
    assert axes.get_ylabel() == "wheel-rail force amplitude [N/m]" and axes.get_xlabel() == "frequency [Hz]"
    np.testing.assert_allclose(axes.get_lines()[1].get_ydata(), np.abs(force[:, 1]), rtol=1e-15)
    assert plotting.save(figure, tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"


def test_dispersion_plot_has_one_curve_per_mode():
    plotting = pytest.importorskip("railvib.plotting")
    pytest.importorskip("matplotlib")
    curves = rv.dispersion_curves(rv.presets.ground("sheng2004"), np.linspace(5, 30, 6), 2)
    axes = axes_of(plotting.plot_dispersion(curves))
    assert [line.get_label() for line in axes.get_lines()] == ["mode 0", "mode 1"]
    assert axes.get_ylabel() == "phase velocity [m/s]"


def test_displacement_along_the_track_on_a_winkler_bed(tmp_path):
    plotting = pytest.importorskip("railvib.plotting")
    pytest.importorskip("matplotlib")
    # A Winkler bed at c = 0 (the cheap case): the rail line only, |w| peaking under the load.
    track_ground = rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.WinklerFoundation(1e8, 1e5))
    figure = plotting.plot_displacement_along_track(track_ground, 5.0, 0.0, 20.0)
    axes = axes_of(figure)
    magnitude = axes.get_lines()[0]
    assert magnitude.get_label() == "rail: |w|" and axes.get_ylabel() == "displacement per unit load [m/N]"
    x, w = magnitude.get_xdata(), magnitude.get_ydata()
    # A standing load (c = 0) deflects the rail symmetrically: the peak sits at x = 0, to within
    # the line's grid spacing (<= half_length/100 = 0.2 m).
    assert abs(x[np.argmax(w)]) <= 0.2
    plotting.save(figure, tmp_path / "d.png")


def test_the_level_error_is_written_inf_where_unbounded(tmp_path):
    # CSV: a column, inf written as inf; JSON: null for inf, with the undamped waves; xarray:
    # a variable (speed, receiver, band). A prediction-like object without it writes a blank.
    import dataclasses

    @dataclass(frozen=True)
    class WithError(PredictionLike):
        level_error: np.ndarray = None
        undamped_waves: tuple = ()

    base = prediction()
    error = np.array([[0.1, 0.1, np.inf, 0.3], [0.1, 0.1, np.inf, 0.1]])
    p = WithError(**{f.name: getattr(base, f.name) for f in dataclasses.fields(base)}, level_error=error,
                  undamped_waves=((1.62, 1.7),))
    with results.write_csv(tmp_path / "l.csv", p).open() as stream:
        rows = list(csv.DictReader(stream))
    assert [float(r["level_error [dB]"]) for r in rows[:4]] == [0.1, 0.1, np.inf, 0.3]
    entry = results.results_document(p)["speeds"][0]
    assert entry["level_error"][0] == [0.1, 0.1, None, 0.3] and entry["undamped_waves"] == [[1.62, 1.7]]
    with results.write_csv(tmp_path / "m.csv", base).open() as stream:
        assert next(csv.DictReader(stream))["level_error [dB]"] == ""
    pytest.importorskip("xarray")
    np.testing.assert_array_equal(results.to_xarray(p)["level_error"].values[0], error)
