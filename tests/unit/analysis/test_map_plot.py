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


def _positions(ax):
    """Where each cell sits on the colour map: 0 darkest blue, 0.5 white (neutral), 1 darkest red."""
    mesh = ax.collections[0]
    return np.asarray(mesh.norm(np.asarray(mesh.get_array()).reshape(6, 6)))


def test_unstable_corner_is_the_most_saturated_red():
    result = _grid()
    ax = result.plot(quantity="growth_sim")
    pos = _positions(ax)
    corner = pos[0, 0]  # most negative gradient, least damping
    assert corner == pytest.approx(pos.max()), pos
    assert corner > 0.95  # at the saturated end of the palette, not near white (0.5)
    assert pos[-1, -1] < 0.1  # decaying corner: saturated blue
    assert ax.collections[0].norm(0.0) == pytest.approx(0.5)  # centred on the neutral line
    assert ax.collections[0].cmap.name == "RdBu_r"  # diverging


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
