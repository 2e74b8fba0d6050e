"""Campaign-summary files (judderlab.launches.summary) and the thesis's vehicle tests."""

import pytest

from judderlab.errors import JudderlabError, ModelError
from judderlab.launches.summary import (
    NONE_BELOW_MS2,
    load_summary,
    parse_amplitude,
    parse_summary,
    thesis_vehicle_tests,
)


@pytest.mark.parametrize("raw, expected", [
    (2.5, (2.5, None, None)),
    ("2.5 m/s^2", (2.5, None, None)),
    ("none", (None, NONE_BELOW_MS2, None)),
    ("< 0.5 m/s^2", (None, 0.5, None)),
    ("<0.5", (None, 0.5, None)),
    ("> 2 m/s^2", (None, None, 2.0)),
    ("about 2", (2.0, None, None)),
])
def test_amplitudes(raw, expected):
    assert parse_amplitude(raw) == pytest.approx(expected) if expected[0] is not None else \
        parse_amplitude(raw) == expected


@pytest.mark.parametrize("raw, match", [("lots", "acceleration"), (True, "expected an amplitude"),
                                        ("-1", "expected an amplitude >= 0"), ("2 N", "acceleration")])
def test_bad_amplitudes_name_the_field(raw, match):
    with pytest.raises(JudderlabError, match=match) as exc:
        parse_amplitude(raw, field="launch[3].accel_p2p")
    assert exc.value.field == "launch[3].accel_p2p"


def test_thesis_vehicle_tests_hold_every_line_of_chapter_8():
    s = thesis_vehicle_tests()
    assert s.vehicle == "c180" and s.calibration == 2.25
    rows = {r.label: r for r in s.launches}
    # §8.3-§8.5: three materials x (two heating launches + one after cooling)
    assert len(rows) == 9
    assert {r.material for r in rows.values()} == {"F6", "F8", "F9"}
    assert rows["F6 105C housing"].p2p_ms2 == 2.5 and rows["F6 105C housing"].facing_temperature_c == 237
    assert rows["F6 140C housing"].p2p_ms2 == 1.5
    assert rows["F6 after cooling"].p2p_ms2 == 2.5 and rows["F6 after cooling"].after_cooling
    assert rows["F8 100C housing"].below_ms2 == NONE_BELOW_MS2
    assert rows["F8 after cooling"].above_ms2 == 2.0
    assert rows["F9 140C housing"].below_ms2 == 0.5
    assert rows["F9 after cooling"].p2p_ms2 == 2.0 and rows["F9 after cooling"].condition == "after-cooling-250C"
    assert all(r.source.startswith("§8.") for r in rows.values())


def test_housing_temperature_gives_the_facing_temperature():
    s = parse_summary({"campaign": {"calibration": 2.0},
                       "launch": [{"material": "F8", "housing_temperature": "100 degC", "accel_p2p": "none"}]})
    assert s.launches[0].facing_temperature_c == pytest.approx(200.0)


@pytest.mark.parametrize("data, field", [
    ({"launch": []}, "launch"),
    ({"launches": []}, "launches"),
    ({"launch": [{"material": "F8", "accel_p2p": 1.0}]}, "launch[0].condition"),
    ({"launch": [{"accel_p2p": 1.0, "condition": "60C"}]}, "launch[0].material"),
    ({"launch": [{"material": "F8", "condition": "60C", "accel_p2p": 1.0, "colour": "red"}]}, "launch[0].colour"),
    ({"launch": [{"material": "F8", "accel_p2p": 1.0, "after_cooling": True, "facing_temperature": 80}]},
     "launch[0].stress_temperature"),
    ({"campaign": {"uncertainty": -1}, "launch": [{"material": "F8", "condition": "60C", "accel_p2p": 1.0}]},
     "campaign.uncertainty"),
])
def test_bad_summaries_name_the_field(data, field):
    with pytest.raises(ModelError) as exc:
        parse_summary(data, file="s.toml")
    assert exc.value.field == field


def test_load_summary_reads_a_file(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('[[launch]]\nmaterial = "F9"\ncondition = "after-cooling-250C"\naccel_p2p = "2 m/s^2"\n')
    s = load_summary(p)
    assert s.launches[0].p2p_ms2 == 2.0 and s.launches[0].after_cooling and s.file == str(p)
