"""The map's linear growth batched over the clutch gradient, against point-by-point linearisation.

The batch linearises once per value of the other axis and puts each point's gradient into
the damping matrix (Eq. (1) of judderlab.analysis.linear: c = i F_n r_m^2 mu'), so its
growth rates differ from linearising every point only by the order the damping matrix is
summed in: round-off. Tolerance 1e-12 1/s on rates of up to ~10 1/s (the thesis bench:
C/(2J) and i F_n r_m^2 mu'/(2J)), and the same frequency of the judder mode to 1e-12.
"""

import numpy as np

from judderlab.analysis import maps
from judderlab.analysis.maps import parse_axis
from judderlab.analysis.presets import map_preset


def _members(preset, n):
    x = parse_axis(f"damping=0.01:0.4:{n}", preset.axes)
    y = parse_axis(f"slope=-0.02:0.02:{n}", preset.axes)
    X, Y = np.meshgrid(x.values, y.values)
    return {x.path: X.ravel(), y.path: Y.ravel()}


def test_gradient_batch_equals_point_by_point(monkeypatch):
    preset = map_preset("bench")
    members = _members(preset, 9)  # 81 points: above the batch's minimum of 64
    at = preset.window[0] if preset.time is None else preset.time
    fast = maps._linear_growth_by_gradient(preset.network, members, time=at, clutch_states=preset.clutch_states,
                                           reference_hz=preset.frequency_hz)
    assert fast is not None
    monkeypatch.setattr(maps, "_linear_growth_by_gradient", lambda *a, **k: None)
    ref = maps.linear_growth(preset.network, members, time=at, clutch_states=preset.clutch_states,
                             reference_hz=preset.frequency_hz)
    (g, f), (gr, fr) = fast, ref
    assert np.array_equal(np.isfinite(g), np.isfinite(gr))
    np.testing.assert_allclose(g[np.isfinite(gr)], gr[np.isfinite(gr)], rtol=0, atol=1e-12)
    assert np.array_equal(np.sign(g), np.sign(gr))  # the stable / unstable verdict of every point
    assert (gr > 0).any() and (gr < 0).any()  # the grid crosses the boundary
    np.testing.assert_allclose(f, fr, rtol=1e-12)


def test_an_axis_that_is_not_a_linear_gradient_is_left_to_the_point_by_point_path():
    preset = map_preset("bench")
    x = parse_axis("damping=0.01:0.4:9", preset.axes)
    members = {x.path: np.repeat(x.values, 9), "bar.stiffness": np.tile(np.linspace(80.0, 120.0, 9), 9)}
    at = preset.window[0] if preset.time is None else preset.time
    assert maps._linear_growth_by_gradient(preset.network, members, time=at, clutch_states=preset.clutch_states,
                                           reference_hz=None) is None


def test_few_points_are_left_to_the_point_by_point_path():
    preset = map_preset("bench")
    at = preset.window[0] if preset.time is None else preset.time
    assert maps._linear_growth_by_gradient(preset.network, _members(preset, 4), time=at,
                                           clutch_states=preset.clutch_states, reference_hz=None) is None
