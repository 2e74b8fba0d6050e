"""Launch detection on synthetic recordings of known start and lock-up.

Timing tolerances: the start is the last sample with the engine-side gearbox speed at or
below 0.5 rad/s; the synthetic profile w_lock * tau^1.2 (w_lock = 136 rad/s, 1.4-1.8 s
slip) reaches 0.5 rad/s 10-20 ms after the true start, plus pick-up noise: 30 ms.
Lock-up is the first sample with |slip| <= 1 rad/s; the synthetic slip speed falls at
~70-110 rad/s^2 at the end, so that is 10-15 ms early: 30 ms.
"""

import numpy as np
import pytest

from judderlab.errors import InputFileError
from judderlab.io import Record
from judderlab.launches.detect import detect_launches, estimate_gear_ratio, time_gaps
from judderlab.launches.synth import cut_record, drop_channel, remove_span

TOL_S = 0.03


def test_every_launch_found_with_start_and_lockup(four):
    record, truth = four
    d = detect_launches(record)
    assert len(d.launches) == len(truth)
    for w, tr in zip(d.launches, truth):
        assert w.kind == "complete" and w.problem is None
        assert w.t_start_s == pytest.approx(tr["t_start_s"], abs=TOL_S)
        assert w.t_lockup_s == pytest.approx(tr["t_lockup_s"], abs=TOL_S)
        assert w.t_start_s <= tr["t_start_s"] + TOL_S and w.t_lockup_s <= tr["t_lockup_s"]


@pytest.mark.parametrize("ratio", [1.0, 3.91, 0.8])
def test_gear_ratio_estimated_from_locked_phases(ratio, make_four):
    record, _truth = make_four(gear_ratio=ratio)
    d = detect_launches(record)
    # locked samples: w_e / w_g = ratio exactly up to pick-up noise (0.05 rad/s on
    # >= 136 rad/s, 4e-4 relative); the median of the cluster: 1e-3
    assert d.gear_ratio == pytest.approx(ratio, rel=1e-3)
    assert d.gear_ratio_source == "estimated from the locked phases"
    assert len(d.launches) == 4 and all(w.complete for w in d.launches)
    given = detect_launches(record, gear_ratio=ratio)
    assert given.gear_ratio_source == "given"
    assert [w.i_lockup for w in given.launches] == pytest.approx([w.i_lockup for w in d.launches], abs=2)


def test_wrong_gear_ratio_finds_no_lockup(four):
    """A ratio 10 % off makes engine and gearbox never synchronise: reported, not hidden."""
    record, _ = four
    d = detect_launches(record, gear_ratio=1.1)
    assert len(d.launches) == 4
    assert all(not w.complete for w in d.launches)
    assert all(w.kind == "aborted" for w in d.launches)


@pytest.mark.parametrize("given", [1.1, 3.9])
def test_wrong_gear_ratio_names_the_likely_ratio(four, given):
    """Issue 18: no lock-up under a given ratio -> the problem names the ratio the locked phases show."""
    record, _ = four
    d = detect_launches(record, gear_ratio=given)
    assert d.launches and all(w.t_lockup_s is None for w in d.launches)
    for w in d.launches:
        assert f"the gear ratio {given:.4g} given is the likely cause" in w.problem, w.problem
        assert "--gear-ratio 1 " in w.problem or "--gear-ratio 1," in w.problem or "--gear-ratio 1.0" in w.problem


def test_right_gear_ratio_gives_no_hint(four):
    record, _ = four
    assert all(w.problem is None for w in detect_launches(record, gear_ratio=1.0).launches)


def test_no_locked_phase_cannot_estimate_ratio():
    t = np.arange(0, 10, 1e-3)
    with pytest.raises(InputFileError, match="cannot estimate the gear ratio"):
        estimate_gear_ratio(100 + 50 * np.sin(t), 10 + 9 * np.cos(3 * t) + t)


def test_cut_at_end_reported(four):
    record, truth = four
    cut = cut_record(record, truth[3]["t_start_s"] + 0.8)  # in the middle of the last slip
    d = detect_launches(cut)
    assert len(d.launches) == 4
    assert [w.kind for w in d.launches] == ["complete"] * 3 + ["cut at end"]
    last = d.launches[-1]
    assert last.t_lockup_s is None and "ends during slip" in last.problem


def test_dropped_speed_channel_during_slip(four):
    record, truth = four
    t0 = truth[1]["t_start_s"] + 0.5
    d = detect_launches(drop_channel(record, "gearbox_speed", t0, t0 + 0.3))
    assert [w.kind for w in d.launches] == ["complete", "dropped channel", "complete", "complete"]
    assert "gearbox_speed" in d.launches[1].problem
    assert "gearbox_speed" in d.nonfinite


def test_gap_during_slip(four):
    record, truth = four
    t0 = truth[2]["t_start_s"] + 0.6
    gapped = remove_span(record, t0, t0 + 0.25)
    d = detect_launches(gapped)
    assert [w.kind for w in d.launches] == ["complete", "complete", "gap", "complete"]
    assert "gap in time of 0.25" in d.launches[2].problem
    assert len(d.gaps) == 1 and d.gaps[0][1] == pytest.approx(0.251, abs=1.5e-3)
    assert time_gaps(gapped.time).size == 1


def test_gap_between_launches_is_harmless(four):
    record, _truth = four
    d = detect_launches(remove_span(record, 30.0, 35.0))
    assert all(w.complete for w in d.launches)
    assert len(d.gaps) == 1


def test_aborted_launch(four):
    """The car starts to move, then comes back to rest before lock-up (driver aborts)."""
    record, truth = four
    t = record.time
    wg = record.gearbox_speed.copy()
    t0 = truth[1]["t_start_s"]
    span = (t >= t0) & (t < t0 + 8.0)
    tau = (t[span] - t0)
    wg[span] = np.where(tau < 0.7, 40 * tau, np.maximum(28 - 40 * (tau - 0.7), 0.0))
    we = record.engine_speed.copy()
    we[span] = 84.0
    record = Record(time=t, engine_speed=we, gearbox_speed=wg,
                    longitudinal_acceleration=record.longitudinal_acceleration,
                    housing_temperature=record.housing_temperature)
    d = detect_launches(record, gear_ratio=1.0)
    assert [w.kind for w in d.launches] == ["complete", "aborted", "complete", "complete"]
    assert "came back to rest" in d.launches[1].problem


def test_cut_at_start(four):
    record, truth = four
    d = detect_launches(record.slice(int(np.searchsorted(record.time, truth[0]["t_start_s"] + 0.5)), len(record)))
    assert d.launches[0].kind == "cut at start"
    assert [w.kind for w in d.launches[1:]] == ["complete"] * 3


def test_record_starting_locked_is_not_a_launch(four):
    record, truth = four
    i = int(np.searchsorted(record.time, truth[0]["t_lockup_s"] + 0.5))
    d = detect_launches(record.slice(i, len(record)), gear_ratio=1.0)
    assert len(d.launches) == 3 and all(w.complete for w in d.launches)


def test_missing_speed_channel():
    t = np.arange(0, 1, 1e-3)
    with pytest.raises(InputFileError, match="gearbox_speed"):
        detect_launches(Record(time=t, engine_speed=t), file="x.csv")


def test_gearbox_never_turning_means_no_launch():
    t = np.arange(0, 10, 1e-3)
    rest = Record(time=t, engine_speed=80 + 0 * t, gearbox_speed=0 * t)
    d = detect_launches(rest)
    assert d.launches == () and d.gear_ratio is None
    assert "never turns" in d.gear_ratio_source
