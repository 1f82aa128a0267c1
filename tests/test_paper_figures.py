"""railvib.reproduce_paper (``railvib paper``): the figure files, light version.

The full figures are a ``railvib paper`` run; here two of them in quick mode check that the
files are written, readable and consistent with the API they come from.
"""

from __future__ import annotations

import csv
import importlib.util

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
def paper_run(tmp_path_factory):
    """One quick run of the paper's Figs. 2 and 16: (folder, written paths, {figure number:
    (matplotlib Figure, frequency axis)}), the Figures kept as reproduce_paper draws them
    (railvib.paper._figure wrapped; none without matplotlib)."""
    from railvib import paper
    out = tmp_path_factory.mktemp("paper")
    kept = {}
    original = paper._figure

    def keep(frequency, series, title, ylabel, kind):
        figure = original(frequency, series, title, ylabel, kind)
        kept[int(title.split(":")[0].split()[1])] = (figure, frequency)
        return figure

    # Fig. 16 has the slab at 25 m/s to 100 Hz: its wave is undamped at 86.7 Hz, the 80 Hz
    # band's energy unbounded in the model (docs/model.md, section 11), and that is said
    with pytest.MonkeyPatch.context() as patch, pytest.warns(rv.UndampedWaveWarning, match="86.7"):
        patch.setattr(paper, "_figure", keep)
        written = rv.reproduce_paper(out, quick=True, figures=[2, 16])
    return out, written, kept


@pytest.fixture(scope="module")
def figures(paper_run):
    return paper_run[:2]


@pytest.fixture(scope="module")
def drawn(paper_run):
    pytest.importorskip("matplotlib")
    return paper_run[2]


def test_figures_are_written_as_csv(figures):
    out, written = figures
    assert sorted(written) == [2, 16]
    for number in (2, 16):
        assert (out / f"fig{number:02d}.csv").exists()
        if importlib.util.find_spec("matplotlib") is not None:
            assert (out / f"fig{number:02d}.png").exists()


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


def test_figures_are_marked_quick_and_not_clipped(drawn):
    from test_plotting import assert_enough_y_ticks, assert_legend_in_words, assert_nothing_clipped
    assert sorted(drawn) == [2, 16]
    for figure, _ in drawn.values():
        assert figure.axes[0].get_title().replace("\n", " ").endswith("(quick settings)")
        assert_nothing_clipped(figure)
        assert_enough_y_ticks(figure)
        assert_legend_in_words(figure)


def test_figure_16_axes_colours_and_legend(drawn):
    from test_plotting import assert_band_ticks, assert_one_colour_per_group, draw, legend_texts
    figure, centres = drawn[16]
    axes = figure.axes[0]
    assert "dB re 1e-09 m/s" in axes.get_ylabel()
    draw(figure)
    assert_band_ticks(axes, centres)
    tracks = [f"{track} track" for track in ("lighter", "heavier", "slab")]
    assert_one_colour_per_group(axes, tracks, ["total", "quasi-static"])
    assert legend_texts(figure) == [f"{track}, {part}" for track in tracks for part in ("total", "quasi-static")]


def test_figure_2_legend_names_the_speeds(drawn):
    from test_plotting import legend_texts
    figure, _ = drawn[2]
    assert legend_texts(figure) == ["0 m/s", "30 m/s", "60 m/s"]
    assert figure.axes[0].get_ylabel() == "|wheel-rail force| [N]"
