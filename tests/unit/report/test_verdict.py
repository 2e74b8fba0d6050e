"""The verdict per material and condition: levels, their combination, the reasons in words."""

import math

import pytest

from judderlab.report.model import ReportData
from judderlab.report.verdict import (
    BenchEvidence,
    LaunchEvidence,
    StabilityEvidence,
    bench_level,
    combine_levels,
    condition_verdict,
    disagreement_reasons,
    launch_level,
    material_verdict,
    stability_level,
    verdicts_from_data,
)

# i F_n r_m^2 of a vehicle clutch: 2 surfaces x 1000 N x (0.1 m)^2 = 20 N*m*s/rad per s/m
FACTOR = 20.0


def _bench(R, marginal=None, R_lin=None, verdict=None, flag=""):
    if verdict is None:
        verdict = "not measurable" if R is None else "judder-prone" if R >= 0.10 else "low judder sensitivity"
    if marginal is None:
        marginal = R is not None and 0.05 <= R < 0.10
    return BenchEvidence(R, verdict, marginal, 500.0, R if R_lin is None else R_lin, flag)


def _stab(c_eq, slope, vehicle="car"):
    """Stability of a vehicle with equivalent disc damping c_eq [N*m*s/rad] at the gradient slope [s/m]."""
    crit = -c_eq / FACTOR
    margin = FACTOR * (slope - crit)
    return StabilityEvidence(vehicle, margin, margin > 0, crit, slope, FACTOR, -1.0 if margin > 0 else 2.0)


def _launch(verdict, p2p=1.0, vehicle="car", status="ok", c_eq=None, sticks=3):
    note = {"acceptable": 2.0, "borderline": 3.0, "not acceptable": 4.0}.get(verdict)
    return LaunchEvidence(vehicle, p2p, note, verdict, status, "" if status == "ok" else "solver failed", 1.2,
                          sticks, c_eq)


# --- levels -----------------------------------------------------------------------------

@pytest.mark.parametrize("bench, expected", [
    (None, None),
    (_bench(None), None),
    (_bench(math.nan), None),
    (_bench(0.334), "fail"),
    (_bench(0.10), "fail"),          # R >= 0.10 is judder-prone (thesis §5.2)
    (_bench(0.077), "marginal"),     # 0.05 <= R < 0.10
    (_bench(0.05), "marginal"),
    (_bench(0.04, marginal=True), "marginal"),  # the record's own marginal flag counts
    (_bench(0.021), "pass"),
    (_bench(-0.33), "pass"),
])
def test_bench_level(bench, expected):
    assert bench_level(bench) == expected


@pytest.mark.parametrize("launch, expected", [
    (None, None),
    (_launch("acceptable"), "pass"),
    (_launch("borderline"), "marginal"),
    (_launch("not acceptable"), "fail"),
    (_launch(None), None),                                  # not rated
    (_launch(None, status="diverged"), "fail"),             # a failed launch is never silently dropped
])
def test_launch_level(launch, expected):
    assert launch_level(launch) == expected


@pytest.mark.parametrize("stable, expected", [(True, "pass"), (False, "fail"), (None, None)])
def test_stability_level(stable, expected):
    assert stability_level(StabilityEvidence("car", None, stable)) == expected
    assert stability_level(None) is None


@pytest.mark.parametrize("levels, predictable, expected", [
    ((None, None, None), True, "not measurable"),
    ((None, None, None), False, "not predictable"),
    (("pass", None, "pass"), True, "passes"),
    (("pass", "fail", None), True, "marginal"),       # the sources disagree
    (("fail", "fail", "fail"), True, "judder-prone"),
    (("marginal", None, "fail"), True, "judder-prone"),
    (("marginal", "pass", None), True, "marginal"),
    (("marginal", None, None), True, "marginal"),
])
def test_combine_levels(levels, predictable, expected):
    assert combine_levels(levels, predictable=predictable) == expected


# --- evidence ---------------------------------------------------------------------------

def test_stability_margin_is_equivalent_disc_damping_minus_clutch_damping_loss():
    s = _stab(0.06, -0.0040)
    # c_eq = -i F r^2 mu'_crit = 0.06; d_clutch = -i F r^2 mu' = 20 * 0.004 = 0.08
    assert s.equivalent_disc_damping_Nms == pytest.approx(0.06, rel=1e-12)
    assert s.clutch_damping_loss_Nms == pytest.approx(0.08, rel=1e-12)
    assert s.margin_Nms == pytest.approx(s.equivalent_disc_damping_Nms - s.clutch_damping_loss_Nms, abs=1e-15)
    unknown = StabilityEvidence("car", -0.01, False, critical_slope_s_per_m=-0.001)
    assert unknown.equivalent_disc_damping_Nms is None and unknown.clutch_damping_loss_Nms is None


def test_launch_evidence_takes_the_slipping_judder_mode_equivalent_damping():
    modes = [{"phase": "locked", "equivalent_disc_damping_Nms": 9.0},
             {"phase": "slipping", "equivalent_disc_damping_Nms": None},
             {"phase": "slipping", "equivalent_disc_damping_Nms": float("nan")},
             {"phase": "slipping", "equivalent_disc_damping_Nms": 0.07},
             {"phase": "slipping", "equivalent_disc_damping_Nms": 0.5}]
    rec = {"accel_p2p_ms2": 2.5, "rating_note": 3.5, "verdict": "not acceptable", "status": "ok",
           "lockup_time_s": 1.5, "stick_count": 4}
    x = LaunchEvidence.from_record(rec, "car", modes)
    assert x.equivalent_disc_damping_Nms == 0.07
    assert (x.accel_p2p_ms2, x.verdict, x.stick_count) == (2.5, "not acceptable", 4)
    assert LaunchEvidence.from_record(rec, "car").equivalent_disc_damping_Nms is None


# --- reasons ----------------------------------------------------------------------------

def test_agreeing_sources_give_no_disagreement():
    assert disagreement_reasons(_bench(0.02), _launch("acceptable"), _stab(0.06, 0.001)) == []
    assert disagreement_reasons(_bench(0.33), _launch("not acceptable"), _stab(0.06, -0.013)) == []
    assert disagreement_reasons(None, None, None) == []


def test_bench_passes_vehicle_below_the_driveline_range_judders():
    # R = 0.021 passes the bench; the car's judder mode has c_eq = 0.005 (below 0.05-0.10)
    reasons = disagreement_reasons(_bench(0.021), None, _stab(0.005, -0.0008, "c180"))
    text = " ".join(reasons)
    assert text.startswith("The bench passes it (R = +0.021 N·m·s/rad < 0.10)")
    assert "the linear analysis of c180 finds the judder mode growing" in text
    assert "c_eq = 0.0050 N·m·s/rad" in text and "below the 0.05-0.10 N·m·s/rad of real drivelines" in text
    assert "thesis §5.2, §4.5" in text
    assert "judders at a smaller negative gradient than the bench tolerates" in text
    # d_clutch = 20 * 0.0008 = 0.016 > c_eq
    assert "d_clutch = 0.016 N·m·s/rad there (μ' = -0.00080 s/m), more than c_eq." in text


def test_bench_factor_from_the_record_gives_the_tolerated_gradient():
    # the bench of docs/bench.md: i F_n r_m^2 = 2 x 1800 N x (0.0845 m)^2 = 25.7 N*m*s/rad per s/m
    factor = 2 * 1800.0 * 0.0845 ** 2
    rec = {"R_Nms": 0.021, "R_lin_Nms": factor * 0.0008, "dmu_dv_s_m": -0.0008, "verdict": "low judder sensitivity",
           "speed_rpm": 500.0}
    b = BenchEvidence.from_record(rec)
    assert b.damping_factor_Nms_per_s_per_m == pytest.approx(factor, rel=1e-12)
    assert b.tolerated_slope_s_per_m == pytest.approx(-0.10 / factor, rel=1e-12)  # -0.0039 s/m
    assert BenchEvidence.from_record({**rec, "dmu_dv_s_m": 0.0}).tolerated_slope_s_per_m is None
    # the car's mu'_crit = -0.005 / 20 = -0.00025 s/m is smaller than the bench's -0.0039 s/m
    text = " ".join(disagreement_reasons(b, None, _stab(0.005, -0.0008)))
    assert "smaller negative gradient than the bench tolerates (the bench passes gradients down to -0.0039 s/m)" \
        in text
    # a car whose mu'_crit is below the bench's tolerance judders only where its local gradient is steeper
    steep = StabilityEvidence("car", -0.02, False, -0.004, -0.005, 12.0)  # c_eq = 0.048, d_clutch = 0.06
    text = " ".join(disagreement_reasons(b, None, steep))
    assert "not smaller than the -0.0039 s/m the bench passes" in text
    assert "falls more steeply at the vehicle's sliding speed (μ' = -0.0050 s/m)" in text


def test_bench_marginal_vehicle_inside_the_range_but_below_the_threshold_judders():
    reasons = disagreement_reasons(_bench(0.077), None, _stab(0.059, -0.0031))
    text = " ".join(reasons)
    assert "(R = +0.077 N·m·s/rad < 0.10, marginal)" in text
    assert "inside the 0.05-0.10 N·m·s/rad of real drivelines but below the bench threshold" in text


def test_vehicle_below_threshold_judders_in_the_launch_only():
    # linear analysis stable (d_clutch 0.02 < c_eq 0.06), launch not acceptable: no 'more than c_eq' claim
    reasons = disagreement_reasons(_bench(0.03), _launch("not acceptable", 3.0), _stab(0.06, -0.001))
    assert "the launch of car is not acceptable (3.0 m/s² peak to peak, note 4.0)" in reasons[0]
    assert reasons[1].endswith("than the bench tolerates.")
    assert any("leaves the linear operating point (stick-slip, 3 sticks" in r for r in reasons)


def test_vehicle_above_threshold_judders_because_the_clutch_removes_more_than_on_the_bench():
    # c_eq = 0.12 >= 0.10; d_clutch = 20 * 0.008 = 0.16 > R_lin = 0.08 on the bench
    reasons = disagreement_reasons(_bench(0.08, R_lin=0.08), None, _stab(0.12, -0.008))
    assert "removes more damping in the vehicle (d_clutch = 0.16 N·m·s/rad" in reasons[1]
    assert "R_lin = +0.080 N·m·s/rad" in reasons[1] and "clamp load or sliding speed" in reasons[1]


def test_vehicle_above_threshold_judders_beyond_the_linear_picture():
    # c_eq = 0.12, linear analysis stable (d_clutch = 0.02), the launch judders
    reasons = disagreement_reasons(_bench(0.02), _launch("not acceptable"), _stab(0.12, -0.001))
    assert "beyond the linear picture" in reasons[1]


def test_vehicle_damping_unknown_is_said():
    reasons = disagreement_reasons(_bench(0.02), _launch("not acceptable", vehicle="van"), None)
    assert "does not know the judder-mode damping of van at the disc" in reasons[1]
    # with the launched vehicle's own modes the damping is known
    reasons = disagreement_reasons(_bench(0.02), _launch("not acceptable", vehicle="van", c_eq=0.004), None)
    assert "the judder mode of van (driveline modes) has c_eq = 0.0040 N·m·s/rad" in reasons[1]
    # the damping of another vehicle does not explain this one's judder
    reasons = disagreement_reasons(_bench(0.02), _launch("not acceptable", vehicle="van"), _stab(0.06, -0.001))
    assert "does not know the judder-mode damping of van at the disc" in reasons[1]
    # the launched vehicle's own c_eq, not the (stable) analysed car's
    reasons = disagreement_reasons(_bench(0.02), _launch("not acceptable", vehicle="van", c_eq=0.004),
                                   _stab(0.06, -0.001))
    assert "the judder mode of van (driveline modes) has c_eq = 0.0040" in reasons[1]
    # a stability analysis without a critical gradient names its vehicle
    no_crit = StabilityEvidence("truck", -0.01, False, None, -0.001, FACTOR)
    reasons = disagreement_reasons(_bench(0.02), None, no_crit)
    assert "does not know the judder-mode damping of truck" in reasons[1]


def test_failed_launch_is_named():
    reasons = disagreement_reasons(_bench(0.02), _launch(None, status="diverged"), None)
    assert "the launch of car diverged" in reasons[0]


def test_bench_fails_vehicle_passes():
    # c_eq 0.2 > d_clutch 20 * 0.006 = 0.12 although R = 0.15 on the bench
    reasons = disagreement_reasons(_bench(0.15), _launch("acceptable", 0.3), _stab(0.2, -0.006))
    assert reasons[0].startswith("The bench finds it judder-prone (R = +0.15 N·m·s/rad ≥ 0.10)")
    assert "the launch of car is acceptable (0.30 m/s² peak to peak" in reasons[0]
    assert "and the linear analysis of car finds the judder mode damped" in reasons[0]
    assert "c_eq = " not in reasons[1] and "0.20 N·m·s/rad of equivalent damping" in reasons[1]
    assert "more than the 0.12 N·m·s/rad the clutch removes there" in reasons[1]
    reasons = disagreement_reasons(_bench(0.15), _launch("acceptable"), None)
    assert "the bench verdict is the conservative one" in reasons[1]


@pytest.mark.parametrize("launch_vehicle, different", [("car", False), ("c180-idle", True)])
def test_linear_analysis_grows_launch_acceptable(launch_vehicle, different):
    reasons = disagreement_reasons(None, _launch("acceptable", 0.4, vehicle=launch_vehicle), _stab(0.005, -0.001))
    assert len(reasons) == 1
    assert "finds the judder mode growing (stability margin -0.015 N·m·s/rad, growth rate 2.0 1/s)" in reasons[0]
    assert ("they are different vehicles" in reasons[0]) is different
    assert "before lock-up (1.2 s)." in reasons[0]


@pytest.mark.parametrize("launch_vehicle, different", [("car", False), ("van", True)])
def test_linear_analysis_damped_launch_judders(launch_vehicle, different):
    reasons = disagreement_reasons(None, _launch("not acceptable", 2.8, vehicle=launch_vehicle),
                                   _stab(0.06, 0.001))
    assert len(reasons) == 1
    assert "finds the judder mode damped (stability margin +0.080 N·m·s/rad)" in reasons[0]
    assert ("they are different vehicles" in reasons[0]) is different


def test_unmeasurable_bench_is_said():
    reasons = disagreement_reasons(_bench(None, flag="diverged at the design limit"), None, None)
    assert reasons == ["The bench could not measure R (diverged at the design limit)."]


# --- condition and material verdicts ----------------------------------------------------

def test_condition_without_numbers_is_not_predictable():
    v = condition_verdict("F8", "after-cooling-250C", omitted="§6.8, Fig. 68: no number is given")
    assert v.verdict == "not predictable"
    assert v.reasons == ("Not simulated (no numbers in the thesis): §6.8, Fig. 68: no number is given.",)
    # a condition the report does have evidence for is judged on it
    assert condition_verdict("F8", "x", bench=_bench(0.02), omitted="r").verdict == "passes"


def test_condition_with_no_evidence_is_not_measurable():
    v = condition_verdict("M", "60C")
    assert v.verdict == "not measurable" and v.reasons[0].startswith("No source could judge it")
    v = condition_verdict("M", "60C", bench=_bench(None, flag="diverged"))
    assert v.verdict == "not measurable" and v.reasons == ("The bench could not measure R (diverged).",)


def test_condition_agreement_is_said_with_the_sources():
    assert condition_verdict("M", "c", bench=_bench(0.02)).reasons == ("Only the bench judged it.",)
    v = condition_verdict("M", "c", bench=_bench(0.02), launch=_launch("acceptable", vehicle="C180"),
                          stability=_stab(0.06, 0.001, "C180"))
    assert v.verdict == "passes"
    assert v.reasons == ("The bench, the launch (C180) and the linear analysis (C180) agree.",)


def test_condition_marginal_reasons():
    v = condition_verdict("M", "c", bench=_bench(0.07))
    assert v.verdict == "marginal"
    assert v.reasons[0] == "Only the bench judged it." and "thesis §6.11" in v.reasons[1]
    v = condition_verdict("M", "c", launch=_launch("borderline", 1.8))
    assert v.verdict == "marginal" and v.reasons[-1] == "The launch is borderline (Table 2 note 3)."
    # bench passes, the vehicle judders: marginal, with the reason
    v = condition_verdict("F9", "60C", bench=_bench(0.021), stability=_stab(0.005, -0.0008))
    assert v.verdict == "marginal" and v.reasons[0].startswith("The bench passes it")


def test_material_takes_the_worst_condition_and_names_the_rest():
    rows = [condition_verdict("F8", "60C", bench=_bench(0.33)),
            condition_verdict("F8", "150C", bench=_bench(-0.25)),
            condition_verdict("F8", "after-cooling-150C", bench=_bench(0.021), stability=_stab(0.005, -0.0008)),
            condition_verdict("F8", "after-cooling-250C", omitted="no number"),
            condition_verdict("F8", "odd")]
    m = material_verdict("F8", rows)
    assert m.verdict == "judder-prone"
    assert m.reason == ("Judder-prone at 60C; marginal at after-cooling-150C; passes at 150C; not measurable at "
                        "odd; not simulated (no numbers in the thesis) at after-cooling-250C.")
    assert [c.condition for c in m.conditions] == ["60C", "150C", "after-cooling-150C", "after-cooling-250C", "odd"]


def test_material_passes_only_on_the_conditions_predicted():
    rows = [condition_verdict("F6", "60C", bench=_bench(-0.08)), condition_verdict("F6", "250C", omitted="x")]
    m = material_verdict("F6", rows)
    assert m.verdict == "passes"
    assert m.reason == ("Passes at 60C (1 of 2 conditions); not simulated (no numbers in the thesis) at 250C.")
    assert material_verdict("F6", rows[:1]).reason == "Passes at 60C."


@pytest.mark.parametrize("rows, expected", [
    ([condition_verdict("M", "a", omitted="x")], "not predictable"),
    ([condition_verdict("M", "a", omitted="x"), condition_verdict("M", "b")], "not measurable"),
    ([], "not predictable"),
])
def test_material_without_judged_conditions(rows, expected):
    assert material_verdict("M", rows).verdict == expected


# --- from the report's data -------------------------------------------------------------

def _case(material, condition, R, speed=500.0):
    verdict = "judder-prone" if R >= 0.10 else "low judder sensitivity"
    return {"material": material, "condition": condition, "speed_rpm": speed, "R_Nms": R, "R_lin_Nms": R,
            "verdict": verdict, "marginal": 0.05 <= R < 0.10, "flag": "", "margin_Nms": 0.10 - R}


def test_verdicts_from_report_data():
    data = ReportData(
        bench_cases=[_case("F9", "after-cooling-250C", 0.06, 200.0), _case("F9", "after-cooling-250C", 0.077),
                     _case("F9", "60C", 0.021), _case("F8", "60C", 0.334)],
        vehicle=[{"directory": "launch", "vehicle": "c180",
                  "launches": [{"label": "F8_60C", "material": "F8", "condition": "60C", "status": "ok",
                                "accel_p2p_ms2": 2.0, "rating_note": 3.0, "verdict": "borderline"},
                               {"label": "F8_60C b", "material": "F8", "condition": "60C", "status": "ok",
                                "accel_p2p_ms2": 5.3, "rating_note": 4.5, "verdict": "not acceptable"},
                               {"label": "law", "status": "ok", "accel_p2p_ms2": 9.0, "verdict": "not acceptable"}],
                  "modes": [("F8_60C b", [{"phase": "slipping", "equivalent_disc_damping_Nms": 0.058}])]}],
        stability=[{"material": "F9", "condition": "60C",
                    "c180": {"margin_Nms": 0.04, "stable": True, "critical_slope_s_per_m": -0.0029,
                             "operating_slope_s_per_m": -0.0008, "damping_factor_Nms_per_s_per_m": 20.2,
                             "vehicle": "c180"}}],
        omitted=[("F9", "250C", "§6.3: no law is given"), ("F9", "250C", "§6.3: no law is given")])
    out = verdicts_from_data(data)
    assert [m.material for m in out] == ["F9", "F8"]
    f9 = {c.condition: c for c in out[0].conditions}
    assert list(f9) == ["60C", "250C", "after-cooling-250C"]   # temperatures, then after cooling
    assert f9["after-cooling-250C"].bench.R_Nms == 0.077        # the worst speed
    assert f9["after-cooling-250C"].verdict == "marginal"
    assert f9["250C"].verdict == "not predictable"
    assert f9["60C"].verdict == "passes" and f9["60C"].stability.vehicle == "c180"
    assert f9["60C"].stability.equivalent_disc_damping_Nms == pytest.approx(20.2 * 0.0029, rel=1e-12)
    f8 = out[1].conditions[0]
    assert f8.launch.accel_p2p_ms2 == 5.3 and f8.launch.equivalent_disc_damping_Nms == 0.058  # worst launch
    assert f8.verdict == "judder-prone" and out[1].verdict == "judder-prone"
    assert verdicts_from_data(ReportData()) == []


def test_a_failed_launch_is_the_worst_launch():
    data = ReportData(vehicle=[{"directory": "d", "vehicle": "car", "launches": [
        {"material": "M", "condition": "c", "status": "ok", "accel_p2p_ms2": 3.0, "verdict": "not acceptable"},
        {"material": "M", "condition": "c", "status": "diverged", "accel_p2p_ms2": None, "verdict": None}]}])
    (m,) = verdicts_from_data(data)
    assert m.conditions[0].launch.status == "diverged" and m.verdict == "judder-prone"


def test_programme_stages_on_a_substituted_law_are_named_for_their_condition():
    stage = {"stage": "250C-500rpm", "engagements": 40, "judder_prone": 0, "clamped": 40, "conditions": "150C x40"}
    data = ReportData(omitted=[("F6", "250C", "§6.1: no coefficients")],
                      programme=[{"directory": "p", "run": {"material": "F6"},
                                  "stages": [stage, {**stage, "stage": "250C-800rpm"},
                                             {**stage, "stage": "60C-500rpm", "clamped": 0}]}])
    (m,) = verdicts_from_data(data)
    (c,) = m.conditions
    assert (c.condition, c.verdict) == ("250C", "not predictable")
    assert c.reasons[0] == "Not simulated (no numbers in the thesis): §6.1: no coefficients."
    assert c.reasons[1].startswith("The programme's stages 250C-500rpm (150C x40), 250C-800rpm (150C x40) ran on "
                                   "the nearest condition's law")
    assert c.reasons[1].endswith("their result says nothing about 250C.")
    # notes never change a verdict
    v = condition_verdict("M", "c", bench=_bench(0.02), notes=("a note.",))
    assert (v.verdict, v.reasons) == ("passes", ("Only the bench judged it.", "a note."))
