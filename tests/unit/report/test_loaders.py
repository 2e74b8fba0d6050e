"""Saved programme and map directories, and the stability margins the report computes."""

import json

import pytest

from judderlab.errors import InputFileError
from judderlab.report.build import ReportOptions, gather
from judderlab.report.inputs import classify
from judderlab.report.sections import programme, stability

PNG = (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x02\x00\x00\x00\x90wS\xde\x00"
       b"\x00\x00\x0cIDATx\x9cc\xf8\xff\xff?\x00\x05\xfe\x02\xfe\xa7\x35\x81\x84\x00\x00\x00\x00IEND\xaeB`\x82")


def _stage(name, prone, n=100):
    return {"stage": name, "speed_rpm": 500.0, "target_degC": 60.0, "engagements": n, "judder_prone": prone,
            "share_judder_prone": prone / n, "share_judder_prone_low95": 0.0, "share_judder_prone_high95": 0.05,
            "R_median_Nms": 0.02, "R_p25_Nms": 0.01, "R_p75_Nms": 0.03, "R_p05_Nms": 0.0, "R_p95_Nms": 0.12,
            "plate_median_degC": 61.0}


def test_programme_dir_feeds_its_section_and_fail_on_judder(tmp_path):
    d = tmp_path / "prog"
    d.mkdir()
    (d / "stages.json").write_text(json.dumps([_stage("60C-500rpm", 0), _stage("250C-500rpm", 3)]))
    (d / "run.json").write_text(json.dumps({"judderlab": "x", "command": "judderlab programme", "material": "F6"}))
    assert classify(d) == "run-dir:judderlab programme"
    data = gather([d], ReportOptions(bench=False))
    s = programme(data)
    assert s.status == "present"
    assert s.body.count('<tr class="bad">') == 1 and s.body.count('<tr class="ok">') == 1
    assert data.judder_prone() == ["programme stage 250C-500rpm: 3 of 100 engagements judder-prone"]


def test_map_dir_is_embedded(tmp_path):
    d = tmp_path / "map"
    d.mkdir()
    summary = {"x": {"name": "damping", "min": 0.01, "max": 0.4, "count": 6, "unit": "N m s/rad"},
               "y": {"name": "slope", "min": -0.02, "max": 0.02, "count": 6, "unit": "s/m"},
               "points": 36, "unstable_sim": 12, "unstable_linear": 12, "verdict_agreement": 1.0}
    (d / "map.json").write_text(json.dumps(summary))
    (d / "map.png").write_bytes(PNG)
    assert classify(d) == "map-dir"
    s = stability(gather([d], ReportOptions(bench=False)))
    assert s.status == "present" and "36 points, 12 growing" in s.body
    assert "data:image/png;base64," in s.body


def test_programme_dir_without_stages_is_named(tmp_path):
    d = tmp_path / "prog"
    d.mkdir()
    (d / "run.json").write_text(json.dumps({"command": "judderlab programme"}))
    with pytest.raises(InputFileError, match="stages.json"):
        gather([d], ReportOptions(bench=False))


def test_bench_margin_of_the_linear_analysis_matches_the_bench_R_lin(tmp_path):
    """Two independent routes: bench.R_lin = -i F_n r_m^2 mu' and analysis.critical_slope on the
    bench preset at C_maq = 0.033 N*m*s/rad; margin = C_maq - R_lin for a linear law."""
    d = tmp_path / "bench"
    d.mkdir()
    recs = []
    for cond, slope in (("60C", -0.013), ("150C", 0.01)):
        r_lin = -2 * 1800.0 * 0.0845 ** 2 * slope  # i F_n r_m^2 mu', the bench of docs/bench.md
        recs.append({"material": "F8", "condition": cond, "speed_rpm": 500.0, "R_Nms": r_lin, "R_lin_Nms": r_lin,
                     "verdict": "judder-prone" if r_lin >= 0.1 else "low judder sensitivity",
                     "margin_Nms": 0.1 - r_lin, "law": f"linear(mu0=0.43, gradient={slope})"})
    (d / "bench_cases.json").write_text(json.dumps(recs))
    data = gather([d], ReportOptions(bench=False))
    by_cond = {r["condition"]: r for r in data.stability}
    for rec in recs:
        margin = by_cond[rec["condition"]]["bench"]["margin_Nms"]
        # 1e-6 N*m*s/rad: both are exact linear expressions in mu'; only rounding differs
        assert margin == pytest.approx(0.033 - rec["R_lin_Nms"], abs=1e-6)
    assert stability(data).status == "present"


def test_rate_dir_lists_launches_coloured_by_verdict(tmp_path):
    from judderlab.report.sections import measured

    d = tmp_path / "rate"
    (d / "plots").mkdir(parents=True)
    (d / "plots" / "amplitude_vs_temperature.png").write_bytes(PNG)
    launch = {"file": "c.tdms", "number": 1, "t_start_s": 10.0, "accel_p2p_ms2": 2.6, "frequency_hz": 10.5,
              "rating_note": 3.5, "rating_index": 4, "verdict": "not acceptable", "housing_temp_c": 105.0,
              "face_temp_c": 236.0, "after_cooling": False, "rated": True, "problem": None}
    ok = {**launch, "number": 2, "accel_p2p_ms2": 0.3, "rating_note": 1.0, "rating_index": 10, "verdict": "acceptable"}
    cut = {**launch, "number": 3, "rated": False, "verdict": None, "problem": "cut at the end of the file"}
    (d / "launches.json").write_text(json.dumps({"judderlab": "x", "command": "judderlab rate c.tdms --out rate",
                                                 "settings": {"calibration": 2.25}, "recordings": [],
                                                 "launches": [launch, ok, cut],
                                                 "inputs": [{"path": "c.tdms", "sha256": "ab" * 32}]}))
    assert classify(d) == "rate-dir"
    data = gather([d], ReportOptions(bench=False))
    s = measured(data)
    assert s.status == "present"
    assert s.body.count('<tr class="bad">') == 1 and s.body.count('<tr class="ok">') == 1
    assert s.body.count('<tr class="na">') == 1 and "cut at the end of the file" in s.body
    assert s.body.count("data:image/png;base64,") == 1
    # only the rated, not acceptable launch counts for --fail-on-judder
    assert len(data.judder_prone()) == 1 and "not acceptable" in data.judder_prone()[0]


def test_a_launch_recording_is_rated_not_identified(tmp_path):
    """A recording with launch channels and no dynamometer channels feeds the measured
    section, rated as `judderlab rate` rates it (truth of the synthetic campaign: the
    judder amplitude of every launch, compared at the rate tests' 10 %)."""
    from judderlab.io import write
    from judderlab.launches.synth import heating_campaign, synthetic_launch_record
    from judderlab.report.sections import measured

    record, truth = synthetic_launch_record(heating_campaign(3, seed=1, after_cooling=0), seed=1)
    path = tmp_path / "campaign.csv"
    write(path, record)
    data = gather([path], ReportOptions(bench=False))
    assert data.inputs[0].kind == "vehicle launch recording"
    launches = data.measured[0]["launches"]
    assert len(launches) == 3
    for x, t in zip(launches, truth):
        assert x["accel_p2p_ms2"] == pytest.approx(t["p2p_ms2"], rel=0.10)
    assert measured(data).status == "present"


def test_a_recording_of_neither_kind_names_the_dynamometer_channel(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("time,a\n0,1\n0.1,2\n")
    with pytest.raises(InputFileError, match="motor_speed|disc_speed|torque"):
        gather([path], ReportOptions(bench=False))


def _f8_bench_dir(tmp_path, material_path):
    from judderlab.report.inputs import sha256_of

    d = tmp_path / "bench"
    d.mkdir()
    rec = {"material": "F8", "condition": "60C", "speed_rpm": 500.0, "R_Nms": 0.334, "R_lin_Nms": 0.334,
           "verdict": "judder-prone", "margin_Nms": -0.234, "law": "linear(mu0=0.43, gradient=-0.013)"}
    (d / "bench_cases.json").write_text(json.dumps([rec]))
    (d / "run.json").write_text(json.dumps({"command": "judderlab bench", "material_files": [
        {"path": str(material_path), "sha256": sha256_of(material_path)}]}))
    return d


def test_bench_run_brings_the_conditions_without_numbers_of_its_material_files(tmp_path):
    from pathlib import Path

    from judderlab.report.sections import verdict

    shipped = Path(__file__).resolve().parents[3] / "src/judderlab/friction/data/gregori2010_F8.toml"
    material = tmp_path / "F8.toml"
    material.write_bytes(shipped.read_bytes())
    d = _f8_bench_dir(tmp_path, material)
    data = gather([d], ReportOptions(bench=False, stability=False))
    assert sorted(c for m, c, _ in data.omitted if m == "F8") == ["after-cooling-150C", "after-cooling-250C"]
    body = verdict(data).body
    assert body.count("not predictable") >= 3  # two conditions and the material's reason
    # the same material given as a file as well is not listed twice
    data = gather([d, material], ReportOptions(bench=False, stability=False))
    assert len(data.omitted) == 2
    # a material file changed or removed since the bench run: said, not guessed
    material.write_text(material.read_text() + "\n# edited\n")
    data = gather([d], ReportOptions(bench=False, stability=False))
    assert data.omitted == [] and any("changed since" in n for n in data.notes)
    material.unlink()
    data = gather([d], ReportOptions(bench=False, stability=False))
    assert data.omitted == [] and any("is missing" in n for n in data.notes)


def test_stability_rows_give_the_equivalent_disc_damping():
    """margin = c_eq - d_clutch with c_eq = -i F r^2 mu'_crit and d_clutch = -i F r^2 mu'; on the
    bench preset c_eq is the machine damping C_maq = 0.033 N*m*s/rad (thesis §5.2: mu'_crit =
    -C_maq / (i F_n r_m^2)), an independent check of the damping factor stored."""
    from judderlab.report.model import ReportData
    from judderlab.report.build import _stability
    from judderlab.report.verdict import StabilityEvidence

    data = ReportData(bench_cases=[{"material": "F9", "condition": "60C",
                                    "law": "linear(mu0=0.43, gradient=-0.0008)"}])
    _stability(data)
    (row,) = data.stability
    bench = StabilityEvidence.from_record(row["bench"], row["bench"]["vehicle"])
    # 1e-6 N*m*s/rad: Brent's method on the growth rate, xtol far below that
    assert bench.equivalent_disc_damping_Nms == pytest.approx(0.033, abs=1e-6)
    assert bench.clutch_damping_loss_Nms == pytest.approx(2 * 1800.0 * 0.0845 ** 2 * 0.0008, rel=1e-9)
    for preset in ("bench", "c180"):
        s = StabilityEvidence.from_record(row[preset], row[preset]["vehicle"])
        assert s.margin_Nms == pytest.approx(s.equivalent_disc_damping_Nms - s.clutch_damping_loss_Nms, abs=1e-12)
    assert row["c180"]["vehicle"] and row["c180"]["damping_factor_Nms_per_s_per_m"] > 0


def test_launch_dir_records_name_their_material_and_condition(tmp_path):
    from judderlab.report.loaders import _launch_condition

    assert _launch_condition("F8_60C", ["60C", "250C"]) == {"material": "F8", "condition": "60C"}
    assert _launch_condition("F6_x_after-cooling-250C", ["250C", "after-cooling-250C"]) == {
        "material": "F6_x", "condition": "after-cooling-250C"}  # the longest condition name wins
    assert _launch_condition("law2", ["60C"]) == {}
    assert _launch_condition("_60C", ["60C"]) == {}
    assert _launch_condition("F9_60C", ["60C"], material="F8") == {}

    d = tmp_path / "launch"
    d.mkdir()
    (d / "run.json").write_text(json.dumps({"command": "judderlab launch", "preset": "c180",
                                            "conditions": ["60C"], "vehicle_file": None}))
    (d / "launches.json").write_text(json.dumps([
        {"label": "F8_60C", "vehicle": "c180", "law": "linear(mu0=0.43, gradient=-0.013)", "status": "ok",
         "accel_p2p_ms2": 2.0, "rating_note": 3.0, "verdict": "borderline"},
        {"label": "law", "vehicle": "c180", "law": "linear(mu0=0.43, gradient=0.0)", "status": "ok",
         "accel_p2p_ms2": 0.1, "rating_note": 1.0, "verdict": "acceptable"}]))
    data = gather([d], ReportOptions(bench=False))
    run = data.vehicle[0]
    assert run["vehicle"] == "c180"
    assert (run["launches"][0]["material"], run["launches"][0]["condition"]) == ("F8", "60C")
    assert "material" not in run["launches"][1]
    from judderlab.report.verdict import verdicts_from_data

    (m,) = verdicts_from_data(data)
    c = m.conditions[0]
    assert (m.material, c.condition, c.verdict) == ("F8", "60C", "marginal")
    assert c.launch.vehicle == "c180"


def test_programme_stage_on_a_substituted_law_is_flagged_in_the_table(tmp_path):
    d = tmp_path / "prog"
    d.mkdir()
    sub = {**_stage("250C-500rpm", 0, n=40), "clamped": 40, "conditions": "150C x40"}
    (d / "stages.json").write_text(json.dumps([{**_stage("60C-500rpm", 0), "conditions": "60C x100"}, sub]))
    (d / "run.json").write_text(json.dumps({"judderlab": "x", "command": "judderlab programme", "material": "F6",
                                            "warnings": ["F6: 40 engagement(s) <outside> the range"]}))
    s = programme(gather([d], ReportOptions(bench=False)))
    assert s.body.count('<tr class="warn">') == 1 and s.body.count('<tr class="ok">') == 1
    assert "40 of 40 engagements outside the material&#x27;s conditions: the nearest condition&#x27;s law" in s.body
    assert "150C x40" in s.body
    assert "Warnings of the run: F6: 40 engagement(s) &lt;outside&gt; the range" in s.body


def test_stage_class_judder_prone_before_substituted_law():
    # the one rule of the report's stage rows and of programme --xlsx's judder_prone cells
    from judderlab.report.sections import stage_class

    assert [stage_class(st) for st in ({"judder_prone": 0, "clamped": 0}, {"judder_prone": 0, "clamped": 5},
                                       {"judder_prone": 2, "clamped": 5}, {"judder_prone": 2},
                                       {"judder_prone": None})] == ["ok", "warn", "bad", "bad", "ok"]
