"""Issue 18: the judder map shows the point — the unstable corner is the most saturated red, colour bars have units.

The grid imitates the bench map of the demo: growth rises towards low damping and
negative gradient, but once stick-slip sets in the simulated growth saturates near
zero (0.07 1/s in the worst corner against 7.2 1/s from the linear analysis), so a map
of the raw simulated growth would draw that corner nearly white.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from judderlab.analysis.maps import MapAxis, MapResult


def _grid():
    x = np.linspace(0.01, 0.4, 6)  # damping [N m s/rad]
    y = np.linspace(-0.02, 0.02, 6)  # gradient [s/m]
    X, Y = np.meshgrid(x, y)
    linear = -400.0 * Y - 5.0 * X  # grows for negative gradients and little damping [1/s]
    stick = linear > 2.0
    sim = np.where(stick, 0.07 + 0.2 * X, linear)  # saturated where stick-slip sets in
    amplitude = np.where(linear > 0, 1.0 + 0.01 * linear, 0.0)
    status = np.where(stick, "stick-slip", "ok")
    return MapResult(MapAxis("damping", "brake.damping", x, "N m s/rad"), MapAxis("slope", "clutch.slope", y, "s/m"),
                     sim, amplitude, linear, status, "disc.phi", {"preset": "bench"})


def _cells(ax):
    """The coloured cells: an image on an evenly spaced grid, else a mesh (analysis.maps._cells)."""
    return ax.images[0] if ax.images else ax.collections[0]


def _positions(ax):
    """Where each cell sits on the colour map: 0 darkest blue, 0.5 white (neutral), 1 darkest red."""
    mesh = _cells(ax)
    return np.asarray(mesh.norm(np.asarray(mesh.get_array()).reshape(6, 6)))


def test_unstable_corner_is_the_most_saturated_red():
    result = _grid()
    ax = result.plot(quantity="growth_sim")
    pos = _positions(ax)
    corner = pos[0, 0]  # most negative gradient, least damping
    assert corner == pytest.approx(pos.max()), pos
    assert corner > 0.95  # at the saturated end of the palette, not near white (0.5)
    assert pos[-1, -1] < 0.1  # decaying corner: saturated blue
    assert _cells(ax).norm(0.0) == pytest.approx(0.5)  # centred on the neutral line
    assert _cells(ax).cmap.name == "RdBu_r"  # diverging


def test_uneven_axes_draw_the_same_cells_as_a_mesh():
    # an evenly spaced grid is drawn as one image, an uneven one as a mesh; the colours per
    # point are the same, and each cell is centred on its grid point
    even = _grid()
    ax_even = even.plot(quantity="growth_sim")
    assert ax_even.images and np.allclose(ax_even.images[0].get_extent(), [0.01 - 0.039, 0.4 + 0.039, -0.024, 0.024])
    x = even.x.values.copy()
    x[1] += 0.01  # no longer evenly spaced
    uneven = MapResult(MapAxis("damping", "brake.damping", x, "N m s/rad"), even.y, even.growth_sim, even.amplitude,
                       even.growth_linear, even.status, even.column, even.metadata)
    ax_uneven = uneven.plot(quantity="growth_sim")
    assert not ax_uneven.images
    np.testing.assert_allclose(_positions(ax_uneven), _positions(ax_even), rtol=0, atol=1e-12)


def test_raw_growth_would_hide_the_corner():
    """The measure, not the palette, makes the corner visible: the raw simulated growth is small there."""
    result = _grid()
    assert result.growth_sim[0, 0] < 0.2 * np.nanmax(result.growth_sim)
    assert result.plot_measure("growth_sim")[0, 0] == pytest.approx(np.nanmax(result.plot_measure("growth_sim")))


@pytest.mark.parametrize("quantity, unit", [("growth_sim", "[1/s]"), ("growth_linear", "[1/s]"),
                                            ("amplitude", "[rad]")])
def test_every_colour_bar_has_a_unit(quantity, unit):
    ax = _grid().plot(quantity=quantity)
    bars = [a for a in ax.figure.axes if a is not ax]
    assert len(bars) == 1
    assert unit in bars[0].get_ylabel(), bars[0].get_ylabel()
