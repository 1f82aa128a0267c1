"""railvib.reproduce_paper (``railvib paper``): the figure files, light version.

The full figures are a ``railvib paper`` run; here two of them in quick mode check that the
files are written, readable and consistent with the API they come from.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

import railvib as rv


def read(path):
    """(column names, data) of a figure file: a title line, a CSV header, both behind '# '."""
    with path.open() as stream:
        header = [next(stream), next(stream)]
    columns = next(csv.reader([header[1][2:].strip()]))
    return columns, np.loadtxt(path, delimiter=",", comments="#", ndmin=2)


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return out, rv.reproduce_paper(out, quick=True, figures=[2, 16])


def test_figures_are_written_as_csv(figures):
    out, written = figures
    assert sorted(written) == [2, 16]
    for number in (2, 16):
        assert (out / f"fig{number:02d}.csv").exists()


def test_figure_2_is_the_coupled_force_of_the_api(figures):
    out, _ = figures
    columns, data = read(out / "fig02.csv")
    assert columns[0] == "frequency [Hz]" and len(columns) == 4      # 0, 30 and 60 m/s
    # The 0 m/s column is TrainModel.wheel_rail_response at c = 0 (a stationary line, cheap):
    # the same call must give the same numbers to the moving-load tolerance of the quick mode
    # (1e-3 relative; the file keeps 19 digits).
    f = data[[0, 10, 20], 0]
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("sheng2004_single_axle")]),
                          rv.TrackGround(rv.presets.track("sheng2004_lighter"), rv.presets.ground("sheng2004")),
                          tolerance=1e-3)
    force = np.abs(model.wheel_rail_response(f, 0.0, 1e-4).force[:, 0])
    np.testing.assert_allclose(data[[0, 10, 20], 1], force, rtol=1e-3)


def test_figure_16_levels_are_finite_and_ordered(figures):
    out, _ = figures
    columns, data = read(out / "fig16.csv")
    assert columns[1:] == [f"{part}, {track} [dB]" for track in ("lighter", "heavier", "slab")
                           for part in ("total", "quasi-static")]
    assert np.all(np.isfinite(data))
    # a total level is never below its quasi-static part (total = quasi-static + dynamic energy)
    for total, quasi in ((1, 2), (3, 4), (5, 6)):
        assert np.all(data[:, total] >= data[:, quasi] - 1e-9)
