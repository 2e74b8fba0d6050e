"""The map's figures (analysis.maps.map_figure, MapResult.write): fixed margins that hold every text.

map_figure places the axes by the fixed MAP_MARGINS instead of a layout pass; this checks
on the axes of the presets (their names, units and value ranges, the CLI help's examples)
that nothing drawn leaves the figure and the colour bar's labels do not run into the map's.
The data are synthetic: the layout depends on the labels and tick values only.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from judderlab.analysis.maps import MAP_FIGSIZE, MapAxis, MapResult, map_figure

#: (x axis, y axis, column, largest growth rate [1/s], largest amplitude [unit of column])
CASES = [
    (("damping", "N m s/rad", 0.01, 0.4), ("gradient", "s/m", -0.02, 0.02), "disc.phi", 13.0, 1.5),
    (("force", "N", 500.0, 3000.0), ("gradient", "s/m", -0.02, 0.02), "disc.phi", 80.0, 2.0),
    (("damper_stiffness", "N m/rad", 200.0, 2000.0), ("disc_inertia", "kg m^2", 0.002, 0.02), "gearbox.phi",
     25.0, 0.03),
    (("damper_stiffness", "N m/rad", 150.0, 1500.0), ("gradient", "s/m", -0.002, 0.002), "disc_damper.tau",
     4.0, 120.0),
    (("sigma0", "1/m", 1e4, 1e6), ("sigma2", "s/m", 0.0, 0.004), "disc.w", 1234.0, 0.0042),
]


def _result(case, n=30):
    (xn, xu, x0, x1), (yn, yu, y0, y1), column, growth, amplitude = case
    x, y = np.linspace(x0, x1, n), np.linspace(y0, y1, n)
    X, Y = np.meshgrid((x - x0) / (x1 - x0), (y - y0) / (y1 - y0))
    g = growth * (0.6 - X - Y)  # grows in one corner [1/s]
    return MapResult(MapAxis(xn, f"a.{xn}", x, xu), MapAxis(yn, f"b.{yn}", y, yu), np.where(g > 0.5 * growth, 0.1, g),
                     amplitude * np.clip(g / growth, 0.0, None), g,
                     np.where(g > 0.5 * growth, "stick-slip", "ok").astype(object), column, {"preset": "bench"})


@pytest.mark.parametrize("quantity", ["growth_sim", "amplitude"])
@pytest.mark.parametrize("case", CASES, ids=[f"{c[0][0]}-{c[1][0]}" for c in CASES])
def test_everything_drawn_lies_inside_the_figure(case, quantity):
    fig = map_figure(_result(case), quantity)
    renderer = fig.canvas.get_renderer()
    box = fig.get_tightbbox(renderer)  # [in]: the union of what the figure draws
    assert (box.x0, box.y0) >= (0.0, 0.0) and (box.x1, box.y1) <= MAP_FIGSIZE, box
    ax, bar = fig.axes
    a, b = ax.get_tightbbox(renderer), bar.get_tightbbox(renderer)  # [px], labels included
    assert a.x1 < b.x0, (a, b)  # the map's legend, title and labels stop before the colour bar


def test_write_gives_csv_json_and_both_pngs_without_a_worker(tmp_path):
    result = _result(CASES[0], n=6)
    written = result.write(tmp_path / "out", amplitude=True)
    assert [p.name for p in written] == ["map.csv", "map.json", "map.png", "map_amplitude.png"]
    assert written[0].read_text().splitlines()[1].startswith("damping,gradient,growth_sim_per_s")
    assert json.loads(written[1].read_text())["points"] == 36
    for png in written[2:]:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted(p.name for p in written)  # no temporaries
    assert [p.name for p in result.write(tmp_path / "two")] == ["map.csv", "map.json", "map.png"]


def test_plot_without_axes_draws_on_a_pyplot_figure_and_map_figure_on_its_own():
    import matplotlib.pyplot as plt

    result = _result(CASES[0], n=6)
    ax = result.plot()
    try:
        assert ax.figure in [plt.figure(n) for n in plt.get_fignums()]  # shown by plt.show(), a notebook
        assert tuple(ax.figure.get_size_inches()) == MAP_FIGSIZE
    finally:
        plt.close(ax.figure)
    fig = map_figure(result)
    assert fig not in [plt.figure(n) for n in plt.get_fignums()]  # the PNG's figure: no pyplot
    assert type(fig.canvas).__name__ == "FigureCanvasAgg"


@pytest.mark.parametrize("error", [OSError("disk full"), KeyboardInterrupt()], ids=["write-error", "ctrl-c"])
def test_a_failed_write_ends_the_worker_before_the_error_leaves(tmp_path, monkeypatch, error):
    import judderlab.atomic
    from judderlab._figure import PlotWorker

    def fail(path, text, **kwargs):
        raise error

    monkeypatch.setattr(judderlab.atomic, "write_text_atomic", fail)
    with PlotWorker() as worker:
        pgid = worker._proc.pid
        try:
            _result(CASES[0], n=6).write(tmp_path / "out", amplitude=True, worker=worker)
        except type(error):
            # where the caller removes the folder (atomic.output_directory): nothing writes into it any more
            assert not worker.running
            if os.name == "posix":
                with pytest.raises(ProcessLookupError):
                    os.killpg(pgid, 0)
        else:
            pytest.fail("the write did not fail")
