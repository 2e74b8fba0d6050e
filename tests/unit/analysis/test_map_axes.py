"""Map axes by name: the preset's names (the glossary's ``gradient``, ``slope`` read as it), dotted paths."""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.analysis.maps import parse_axis
from judderlab.errors import ModelError

AXES = {"damping": ("brake.damping", "N m s/rad"), "slope": ("clutch.friction.gradient", "s/m")}


def test_gradient_is_the_slope_axis_under_its_own_name():
    a = parse_axis("gradient=-0.02:0.02:5", AXES, "--y")
    b = parse_axis("slope=-0.02:0.02:5", AXES, "--y")
    assert (a.path, a.unit) == (b.path, b.unit) == ("clutch.friction.gradient", "s/m")
    assert a.name == "gradient" and b.name == "slope"
    np.testing.assert_array_equal(a.values, b.values)


def test_gradient_without_a_slope_axis_is_unknown():
    # a preset without a gradient axis (a dynamic law's bench map) names what it has
    with pytest.raises(ModelError, match="unknown axis 'gradient'; known: damping"):
        parse_axis("gradient=-0.02:0.02:5", {"damping": AXES["damping"]}, "--y")


def test_a_dotted_path_is_its_own_axis():
    a = parse_axis("disc.J=0.1:0.2:3", AXES)
    assert a.path == "disc.J" and a.unit == ""


@pytest.mark.parametrize("preset", ["bench", "maucher", "c180"])
def test_every_map_preset_calls_its_gradient_axis_gradient_and_reads_slope(preset):
    from judderlab.vehicle.stability import map_preset

    axes = map_preset(preset).axes
    assert axes["gradient"] == ("clutch.friction.gradient", "s/m") and "slope" not in axes
    a = parse_axis("gradient=-0.002:0.002:3", axes, "--y")
    b = parse_axis("slope=-0.002:0.002:3", axes, "--y")  # the alias, kept
    assert (a.name, a.path, a.unit) == ("gradient", "clutch.friction.gradient", "s/m")
    assert (b.name, b.path) == ("slope", a.path)
    # an unknown name lists the preset's names: the gradient under the glossary's word
    with pytest.raises(ModelError, match="known: .*gradient") as err:
        parse_axis("warp=0:1:3", axes, "--x")
    assert "slope" not in str(err.value)
