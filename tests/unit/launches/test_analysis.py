"""Per-launch analysis on synthetic recordings with known judder, temperature and slip.

Amplitude tolerance 5 %: the analysis measures the largest cycle; on these recordings it
reads 1-3 % high (accelerometer noise 0.03 m/s^2 in the band, and the band-pass's
overshoot as the judder builds up over 0.2 s; measured), within the brief's 10 %.
Frequency: zero crossings over >= 10 cycles, 0.05 Hz (the brief asks 0.5 Hz).
Housing temperature: the synthetic temperature is linear over the slip, so its median is
the truth, plus thermocouple noise 0.1 K / sqrt(1000 samples) and the start/lock-up
timing (30 ms of a 2 K rise over 1.5 s = 0.04 K): 0.1 K.
"""

import math

import pytest

from judderlab.io import Record
from judderlab.launches.analysis import AnalysisSettings, analyse_launches
from judderlab.launches.campaign import rate_record
from judderlab.launches.detect import detect_launches
from judderlab.launches.synth import (
    LaunchSpec,
    SyntheticSettings,
    drop_channel,
    synthetic_launch_record,
)
from judderlab.vehicle.rating import judder_rating


def test_amplitude_frequency_temperature_rating(four):
    record, truth = four
    results = analyse_launches(record, detect_launches(record))
    assert len(results) == 4
    for x, tr in zip(results, truth):
        assert x.complete and x.rated and x.problem is None
        assert x.accel_p2p_ms2 == pytest.approx(tr["p2p_ms2"], rel=0.05)
        assert x.frequency_hz == pytest.approx(tr["frequency_hz"], abs=0.05)
        assert x.housing_temp_c == pytest.approx(tr["housing_temp_c"], abs=0.1)
        assert x.face_temp_c == pytest.approx(2.25 * x.housing_temp_c)
        assert x.slip_time_s == pytest.approx(tr["slip_time_s"], abs=0.06)  # two 30 ms timing tolerances
        expected = judder_rating(x.accel_p2p_ms2)
        assert (x.rating_note, x.rating_index, x.verdict) == (expected.note, expected.index, expected.verdict)
        # the static part: gravity on 16 % (1.55) + offset 0.05 + the launch's mean acceleration
        assert x.static_accel_ms2 > 1.6


def test_thesis_reported_launches_rate_as_the_thesis(four):
    """Thesis Table 2 and §8.2: 2.5 m/s^2 not acceptable, 1.5 m/s^2 borderline, < 0.5 acceptable."""
    record, truth = four
    verdicts = [x.verdict for x in analyse_launches(record, detect_launches(record))]
    assert [tr["p2p_ms2"] for tr in truth[:3]] == [2.5, 1.5, 0.4]
    assert verdicts[:3] == ["not acceptable", "borderline", "acceptable"]


def test_static_part_does_not_enter_the_amplitude():
    """Grade 0 vs 16 % and offsets 0 / 0.3 m/s^2: the same p2p within noise (1 %)."""
    spec = [LaunchSpec(t_start_s=5.0, p2p_ms2=1.2, frequency_hz=10.0)]
    flat, _ = synthetic_launch_record(spec, SyntheticSettings(grade=0.0, accel_offset=0.0), seed=1)
    hill, _ = synthetic_launch_record(spec, SyntheticSettings(grade=0.16, accel_offset=0.3), seed=1)
    a = analyse_launches(flat, detect_launches(flat))[0]
    b = analyse_launches(hill, detect_launches(hill))[0]
    assert b.accel_p2p_ms2 == pytest.approx(a.accel_p2p_ms2, rel=0.01)
    gravity = 9.80665 * math.sin(math.atan(0.16))
    assert b.static_accel_ms2 - a.static_accel_ms2 == pytest.approx(gravity + 0.3, abs=0.01)


def test_calibration_is_configurable(four):
    record, _ = four
    results = analyse_launches(record, detect_launches(record), AnalysisSettings(calibration=2.0))
    assert all(x.face_temp_c == pytest.approx(2.0 * x.housing_temp_c) for x in results)
    with pytest.raises(ValueError, match="calibration"):
        AnalysisSettings(calibration=-1.0)


def _cooling_record(pause_s, drop_k):
    specs = [LaunchSpec(t_start_s=5.0, p2p_ms2=1.0, housing_temp_c=130.0),
             LaunchSpec(t_start_s=45.0, p2p_ms2=1.0, housing_temp_c=140.0),
             LaunchSpec(t_start_s=45.0 + 7.5 + pause_s, p2p_ms2=2.5, housing_temp_c=140.0 - drop_k)]
    return synthetic_launch_record(specs, SyntheticSettings(accel_noise=0.0), seed=0)[0]


@pytest.mark.parametrize("pause_s, drop_k, expected", [
    (900.0, 40.0, True),    # the thesis: 15 min at idle after the heating sequence
    (900.0, 2.0, False),    # a long pause without cooling (parked hot)
    (120.0, 40.0, False),   # a short pause, whatever the temperature says
    (610.0, 11.0, True),    # just over both thresholds (600 s after the end, 10 K)
])
def test_after_cooling_rule(pause_s, drop_k, expected):
    record = _cooling_record(pause_s, drop_k)
    results = analyse_launches(record, detect_launches(record))
    assert [x.after_cooling for x in results] == [False, False, expected]
    assert results[0].pause_s is None
    # the pause runs from the previous launch's end (back at rest) to this start
    assert results[2].pause_s == pytest.approx(pause_s, abs=0.1)


def test_dropped_accelerometer_leaves_other_launches_rated(four):
    record, truth = four
    t0 = truth[1]["t_start_s"] + 0.5
    broken = drop_channel(record, "longitudinal_acceleration", t0, t0 + 0.2)
    results = analyse_launches(broken, detect_launches(broken))
    assert [x.rated for x in results] == [True, False, True, True]
    assert results[1].accel_p2p_ms2 is None and results[1].verdict == "not rated"
    assert not results[1].complete and "longitudinal_acceleration" in results[1].problem
    assert results[1].kind == "dropped channel"
    intact = analyse_launches(record, detect_launches(record))
    for k in (0, 2, 3):
        assert results[k].accel_p2p_ms2 == intact[k].accel_p2p_ms2


def test_temperature_dropout_rates_but_is_not_complete(four):
    record, truth = four
    broken = drop_channel(record, "housing_temperature", truth[0]["t_start_s"] - 1, truth[0]["t_lockup_s"] + 1)
    x = analyse_launches(broken, detect_launches(broken))[0]
    assert x.rated and not x.complete
    assert x.housing_temp_c is None and x.face_temp_c is None
    assert x.kind == "no temperature"
    assert "housing_temperature" in x.problem


def test_no_judder_is_acceptable():
    spec = [LaunchSpec(t_start_s=5.0, p2p_ms2=0.0, frequency_hz=10.0)]
    record, _ = synthetic_launch_record(spec, seed=3)
    x = analyse_launches(record, detect_launches(record))[0]
    # noise 0.03 m/s^2 in a half-octave band: largest cycle well below 0.1 m/s^2
    assert x.accel_p2p_ms2 < 0.1
    assert x.verdict == "acceptable" and x.rating_index == 10


def test_rate_record_summary_and_rows(four):
    record, _truth = four
    rated = rate_record(record, file="four.tdms")
    rows = rated.to_records()
    assert [r["number"] for r in rows] == [1, 2, 3, 4]
    for key in ("t_start_s", "t_lockup_s", "accel_p2p_ms2", "frequency_hz", "rating_note", "rating_index",
                "verdict", "housing_temp_c", "face_temp_c", "complete", "problem"):
        assert key in rows[0]
    s = rated.summary()
    assert s["launches"] == 4 and s["rated"] == 4 and s["worst_launch"] == 1
    assert s["verdicts"] == {"not acceptable": 1, "borderline": 1, "acceptable": 2}


def test_rate_record_without_accelerometer():
    record, _ = synthetic_launch_record([LaunchSpec(t_start_s=5.0, p2p_ms2=1.0)], seed=0)
    bare = Record(time=record.time, engine_speed=record.engine_speed, gearbox_speed=record.gearbox_speed,
                  housing_temperature=record.housing_temperature)
    x = rate_record(bare).launches[0]
    assert not x.rated and "no longitudinal_acceleration" in x.problem
