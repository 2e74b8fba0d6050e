"""Bench plots draw on the Agg backend and show what the thesis figures show."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from judderlab.bench import RPM, BenchCase, run_bench  # noqa: E402
from judderlab.friction import LinearFriction  # noqa: E402


@pytest.fixture(scope="module")
def result():
    cases = [BenchCase("A", "60C", LinearFriction(0.45, -0.013)), BenchCase("B", "60C", LinearFriction(0.45, 0.003)),
             BenchCase("A", "after-cooling-250C", LinearFriction(0.43, -0.003)),
             BenchCase("A", "60C", LinearFriction(0.45, -0.013), 800 * RPM)]
    return run_bench(cases)


def test_engagement_plot_fig51(result):
    ax_angle, ax_speed = result.plot_engagement(0)
    assert ax_angle.get_ylabel() == "bar angle [rad]" and ax_speed.get_ylabel() == "bar speed [rad/s]"
    assert "R = 0.334" in ax_angle.get_title()
    plt.close(ax_angle.figure)


def test_r_factor_plot_figs63_71(result):
    axes = result.plot_r_factor()
    assert len(axes) == 2  # one panel per motor speed
    labels = [t.get_text() for t in axes[0].get_xticklabels()]
    assert labels == ["60C", "after-cooling-250C"]  # temperatures first, then after cooling
    lines = [l for l in axes[0].get_lines() if list(l.get_ydata()) == [0.10, 0.10]]
    assert lines, "the 0.10 N m s/rad line"
    plt.close(axes[0].figure)


def test_plot_without_traces_raises():
    r = run_bench([BenchCase("A", "x", LinearFriction(0.45, 0.0))], traces=False)
    with pytest.raises(ValueError, match="traces=True"):
        r.plot_engagement(0)


def test_run_folder_figures_are_the_notebook_plots_without_pyplot(result):
    """The figures the run folder saves (drawn by the plot worker, no pyplot) hold the same
    plots; the engagement's fixed margins (ENGAGEMENT_MARGINS, in place of the constrained
    layout) keep every text inside the figure and the two panels apart, for an engagement
    with the two-line title of a measured case."""
    import numpy as np

    from judderlab.bench.plots import engagement_figure, r_factor_figure

    fig = engagement_figure(result.traces[0], result.cases[0])
    ax_angle, ax_speed = fig.axes
    assert "R = 0.334" in ax_angle.get_title() and ax_speed.get_xlabel() == "t [s]"
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    upper, lower = (ax.get_tightbbox(renderer) for ax in fig.axes)
    for box in (upper, lower):  # nothing clipped at the figure's edges (half a pixel of rounding)
        assert box.x0 >= -0.5 and box.y0 >= -0.5 and box.x1 <= fig.bbox.x1 + 0.5 and box.y1 <= fig.bbox.y1 + 0.5
    assert upper.y0 >= lower.y1 - 0.5  # the panels do not overlap
    # the R-factor figure keeps the constrained layout: the same pixels as the notebook's plot
    axes = result.plot_r_factor()
    axes[0].figure.canvas.draw()
    notebook = np.asarray(axes[0].figure.canvas.buffer_rgba())
    plt.close(axes[0].figure)
    own = r_factor_figure(result.cases)
    own.canvas.draw()
    assert np.array_equal(np.asarray(own.canvas.buffer_rgba()), notebook)


def test_a_run_folder_figure_whose_texts_do_not_fit_its_margins_is_laid_out(result, tmp_path):
    """The fixed margins stand for the constrained layout of the usual labels. A material
    named at length makes the engagement's title wider than the figure: save_png then lays
    the figure out with the constrained layout and writes it again, so that nothing drawn
    reaches past its edges; a usual engagement keeps its margins (no layout pass)."""
    from judderlab._figure import overflows, save_png
    from judderlab.bench.plots import ENGAGEMENT_MARGINS, engagement_figure

    usual = engagement_figure(result.traces[0], result.cases[0])
    save_png(usual, tmp_path / "usual.png")
    assert usual.get_layout_engine() is None and not overflows(usual)
    assert usual.axes[0].get_position().x0 == pytest.approx(ENGAGEMENT_MARGINS["left"])

    long = BenchCase("Supplier X organic lining, batch 2026-11-17, revision 3, second supplier sample",
                     "after-cooling-250C", LinearFriction(0.45, -0.013))
    run = run_bench([long])
    fig = engagement_figure(run.traces[0], run.cases[0])
    fig.canvas.draw()
    assert overflows(fig)  # the case does not fit the fixed margins
    path = save_png(fig, tmp_path / "long.png")
    assert path.stat().st_size > 0
    assert type(fig.get_layout_engine()).__name__ == "ConstrainedLayoutEngine"
    assert not overflows(fig)  # after the layout pass nothing reaches past the edges
