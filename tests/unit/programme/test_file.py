"""Programme files (programme.file)."""

from __future__ import annotations

import math

import pytest

from judderlab.errors import ModelError
from judderlab.programme.file import (
    default_programme,
    load_programme,
    parse_programme,
    scale_engagements,
)


def test_default_programme_is_the_thesis_programme():
    p = default_programme()
    assert p.engagements == 60_000  # thesis §5.1
    assert {round(s.speed_rpm) for s in p.stages} == {200, 500, 800}
    assert {s.temperature for s in p.stages} == {60.0, 150.0, 250.0}
    assert p.bench.damping == pytest.approx(0.363)
    assert p.scatter.mu0 > 0 and p.scatter.gradient > 0


def test_units_and_defaults(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('[bench]\ndamping = "escalate"\ndt = "2 ms"\noutput_interval = "4 ms"\n'
                 '[[stages]]\nspeed = "500 rpm"\ntemperature = "150 degC"\nengagements = 10\npause = "0.5 min"\n'
                 'tolerance = "3 K"\ncool_for = "15 min"\n', encoding="utf-8")
    p = load_programme(f)
    s = p.stages[0]
    assert s.speed == pytest.approx(500 * 2 * math.pi / 60) and s.pause == pytest.approx(30.0)
    assert s.tolerance == 3.0 and s.cool_for == pytest.approx(900.0) and s.name == "150C-500rpm"
    assert p.bench.damping is None and p.bench.dt == pytest.approx(2e-3)
    assert p.file == str(f)


@pytest.mark.parametrize("data, field", [
    ({}, "stages"),
    ({"stages": [{"speed": "500 rpm", "temperature": 60}]}, "stages[0]"),
    ({"stages": [{"speed": "500 Hz", "temperature": 60, "engagements": 3}]}, "stages[0].speed"),
    ({"stages": [{"speed": "500 rpm", "temperature": 60, "engagements": 0}]}, "stages[0].engagements"),
    ({"stages": [{"speed": "500 rpm", "temperature": 60, "engagements": 3, "colour": 1}]}, "stages[0].colour"),
    ({"bench": {"dt": "20 ms"}, "stages": [{"speed": "500 rpm", "temperature": 60, "engagements": 3}]}, "bench.dt"),
    ({"scatter": {"gradient": "0.001 m/s"}, "stages": [{"speed": "5 rpm", "temperature": 60, "engagements": 3}]},
     "scatter.gradient"),
    ({"thermal": {"plate_mass": "-1 kg"}, "stages": [{"speed": "5 rpm", "temperature": 60, "engagements": 3}]},
     "thermal.plate_mass"),
    ({"seed": -1, "stages": [{"speed": "5 rpm", "temperature": 60, "engagements": 3}]}, "seed"),
])
def test_bad_files_name_the_field(data, field):
    with pytest.raises(ModelError) as info:
        parse_programme(data, file="p.toml")
    assert info.value.field == field
    assert str(info.value).startswith("p.toml: ")


def test_scale_engagements_keeps_the_proportions():
    p = scale_engagements(default_programme(), 6000)
    assert p.engagements == 6000 and all(s.engagements == 400 for s in p.stages)
    p = scale_engagements(default_programme(), 31)
    assert p.engagements == 31 and min(s.engagements for s in p.stages) >= 1
    with pytest.raises(ModelError, match="--engagements"):
        scale_engagements(default_programme(), 3)
