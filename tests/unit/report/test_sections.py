"""Sections from in-memory results: present with the numbers, absent with a note, escaped."""

import numpy as np
import pytest

from judderlab.report.model import SECTION_KEYS, ReportData, TraceData
from judderlab.report.sections import all_sections, bench_trace, friction, summary


def _case(material, condition, R, verdict, marginal=False, flag=""):
    # a bench record as judderlab.bench writes it (bench_cases.json), R_lin = R for a linear law
    return {"material": material, "condition": condition, "speed_rpm": 500.0, "R_Nms": R, "R_lin_Nms": R,
            "C_coupled_Nms": 0.033 - R if R is not None else None, "C_free_Nms": 0.033,
            "damping_Nms": 0.033, "verdict": verdict, "margin_Nms": None if R is None else 0.10 - R,
            "marginal": marginal, "flag": flag, "source": "test"}


def _data():
    return ReportData(bench_cases=[
        _case("F8", "60C", 0.334, "judder-prone"),
        _case("F6", "after-cooling-250C", 0.077, "low judder sensitivity", marginal=True),
        _case("F9", "150C", -0.28, "low judder sensitivity"),
        _case("X<script>", "60C", None, "not measurable"),
    ])


def test_summary_rows_coloured_by_verdict_with_margin():
    s = summary(_data())
    assert s.status == "present"
    # one row per case, class by verdict; marginal low-sensitivity rows are 'warn'
    assert s.body.count('<tr class="bad">') == 1
    assert s.body.count('<tr class="warn">') == 1
    assert s.body.count('<tr class="ok">') == 1
    assert s.body.count('<tr class="na">') == 1
    assert "-0.2340" in s.body  # margin 0.10 - 0.334 of F8 60C
    assert "<script>" not in s.body and "X&lt;script&gt;" in s.body


def test_every_section_absent_with_a_note_when_nothing_was_given():
    sections = all_sections(ReportData())
    assert [s.key for s in sections] == list(SECTION_KEYS)
    for s in sections:
        if s.key in ("glossary", "provenance", "references"):
            assert s.status == "present"
        else:
            assert s.status == "absent", s.key
            assert s.note.startswith("not computed: "), s.note


def test_bench_trace_needs_traces_and_says_so():
    data = _data()
    s = bench_trace(data)
    assert s.status == "absent" and "no traces" in s.note
    t = np.linspace(0.0, 4.3, 431)
    data.bench_traces = [TraceData("F8", "60C", 500.0, 0.363, t, 0.1 * np.sin(50 * t), 5 * np.cos(50 * t),
                                   (0.4, 2.3), (2.36, 4.31))]
    s = bench_trace(data)
    assert s.status == "present" and "data:image/png;base64," in s.body
    assert "R = 0.334 N·m·s/rad" in s.body


def test_friction_of_a_plain_material_shows_its_laws():
    from judderlab.friction.materials import shipped_materials

    data = ReportData(materials=[m for m in shipped_materials() if m.name == "F8"])
    s = friction(data)
    assert s.status == "present"
    assert "laws as stated in the material file" in s.body
    assert s.body.count("data:image/png;base64,") == 1


def test_identification_table_heads_the_gradient_and_reads_the_identify_keys():
    # the conditions as judderlab identify writes them to --json and a material file's
    # [provenance] (every version: the keys slope, slope_ci95, local_slope are kept)
    from judderlab.report.glossary import definition_for_head
    from judderlab.report.model import IdentifiedMaterial

    cond = {"condition": "60C", "n_engagements": 6, "model": "linear", "mu0": 0.452, "mu0_ci95": [0.45, 0.454],
            "slope": -0.01234, "slope_ci95": [-0.0131, -0.0116], "r2": 0.97, "local_slope": -0.01234,
            "cjme_critical": True, "local_slope_negative": True}
    s = friction(ReportData(identified=[IdentifiedMaterial("F8_id", "F8.tdms", [cond])]))
    heads = ["gradient [s/m]", "gradient 95 % CI [s/m]", "local gradient at v_op [s/m]"]
    for head in heads:
        assert f'class="term">{head}</th>' in s.body, head  # headed, with the glossary's tooltip
        assert definition_for_head(head).startswith("μ'(v_op), friction gradient")
    assert "slope [s/m]" not in s.body and "slope 95" not in s.body
    assert s.body.count("-0.01234") == 2 and "[-0.01310, -0.01160]" in s.body  # gradient and local gradient
    assert "fitted gradient < -0.005 s/m" in s.note


@pytest.mark.parametrize("verdicts, expected", [
    (["low judder sensitivity"], 0),
    (["low judder sensitivity", "judder-prone"], 1),
    (["not measurable"], 1),
])
def test_judder_prone_lists_prone_and_failed_cases(verdicts, expected):
    data = ReportData(bench_cases=[_case("M", f"c{i}", 0.0, v) for i, v in enumerate(verdicts)])
    assert len(data.judder_prone()) == expected


def test_verdict_section_puts_the_sources_side_by_side_and_escapes():
    from judderlab.report.sections import verdict

    data = _data()
    data.stability = [{"material": "F6", "condition": "after-cooling-250C",
                       "c180": {"margin_Nms": -0.0567, "stable": False, "critical_slope_s_per_m": -0.000233,
                                "operating_slope_s_per_m": -0.003, "damping_factor_Nms_per_s_per_m": 21.0,
                                "vehicle": "c180 <preset>"}}]
    data.vehicle = [{"directory": "launch", "vehicle": "c180-idle", "launches": [
        {"label": "F8_60C", "material": "F8", "condition": "60C", "status": "ok", "accel_p2p_ms2": 5.3,
         "rating_note": 4.5, "verdict": "not acceptable"}], "modes": []}]
    data.omitted = [("F8", "after-cooling-250C", "§6.8, Fig. 68: no number <given>")]
    s = verdict(data)
    assert s.status == "present"
    # the material table: F8 judder-prone (60C), F6 judder-prone (marginal bench + growing judder mode),
    # F9 passes, X<script> not measurable
    head = s.body.split("<h3>Per condition</h3>")[0]
    assert head.count('<tr class="bad">') == 2 and head.count('<tr class="ok">') == 1
    assert head.count('<tr class="na">') == 1
    rows = s.body.split("<h3>Per condition</h3>")[1]
    assert "5.30" in rows and "note 4.5, not acceptable (c180-idle)" in rows
    assert "-0.0567" in rows and "judders (c180 &lt;preset&gt;)" in rows
    assert "c180 &lt;preset&gt; (linear analysis): c_eq = 0.0049 N·m·s/rad" in rows
    # the disagreement in words: c_eq = 21 * 0.000233 = 0.0049 is below the 0.05-0.10 of drivelines
    assert "below the 0.05-0.10 N·m·s/rad of real drivelines" in rows
    assert "not predictable" in rows and "no number &lt;given&gt;" in rows
    assert "Not simulated (no numbers in the thesis): " in rows  # issue 18's wording for F8 after cooling
    # the material line carries the numbers: worst bench R, worst launch, smallest stability margin
    assert "worst bench R [N*m*s/rad]" in head and "smallest stability margin [N*m*s/rad]" in head
    assert "<script>" not in s.body and "<preset>" not in s.body and "X&lt;script&gt;" in s.body
    assert "Measured launches" not in s.note


def test_verdict_section_says_what_it_lacks():
    from judderlab.report.sections import verdict

    s = verdict(ReportData())
    assert s.status == "absent" and s.note.startswith("not computed: ")
    data = ReportData(bench_cases=[_case("M", "60C", 0.02, "low judder sensitivity")],
                      vehicle=[{"directory": "d", "vehicle": "car", "modes": [],
                                "launches": [{"label": "law", "status": "ok", "verdict": "acceptable"}]}],
                      measured=[{"directory": "rate", "launches": [], "plots": {}}])
    s = verdict(data)
    assert "no launch" in s.body and "not analysed" in s.body
    assert "launched with --law" in s.note and "Measured launches (rate) are not in this table" in s.note


def test_summary_and_stability_name_two_different_quantities():
    from judderlab.report.sections import stability

    s = summary(_data())
    assert "bench headroom 0.10 - R [N*m*s/rad]" in s.body and ">margin 0.10 - R" not in s.body
    data = ReportData(stability=[{"material": "F8", "condition": "60C", "bench": {"margin_Nms": -0.3},
                                  "c180": {"margin_Nms": -0.26, "stable": False}}])
    body = stability(data).body
    assert "stability margin, bench at C_maq 0.033 [N*m*s/rad]" in body
    assert "stability margin, C180 [N*m*s/rad]" in body and "headroom" not in body
    assert "<th>note</th>" not in body  # empty in every row: left out
    data.stability[0]["c180"].update(critical_slope_s_per_m=-0.0027, damping_factor_Nms_per_s_per_m=20.0,
                                     message="linearised <at> 0.5 s")
    body = stability(data).body
    assert ">c_eq, C180 [N*m*s/rad]</th>" in body and ">0.0540<" in body  # 20 * 0.0027
    assert "<th>note</th>" in body and "linearised &lt;at&gt; 0.5 s" in body


def test_provenance_labels_the_digest_of_a_record_identified_in_memory(tmp_path):
    # identify_records on a Record (not a file) keeps the SHA-256 of its samples, marked
    # sha256_of = "channels" in [provenance]: the report must not show it as a file's digest
    from judderlab.friction.materials import load_material, write_material
    from judderlab.identify import IdentifyOptions, identify_records, synthesize_material_record
    from judderlab.io import write
    from judderlab.report.sections import provenance

    f8 = load_material("F8")
    on_disk = write(tmp_path / "F8.csv", synthesize_material_record(f8, ["60C"], 3, seed=1)[0])
    rec = synthesize_material_record(f8, ["60C"], 3, seed=2)[0]  # another record, in memory
    result = identify_records([on_disk, rec], IdentifyOptions(n_resamples=20, seed=1))
    out = write_material(tmp_path / "F8_id.toml", result.material("F8_id"), result.provenance())
    body = provenance(ReportData(materials=[load_material(out)])).body
    file_digest, channels_digest = (f["sha256"] for f in result.files)
    assert f"<td>{file_digest}</td>" in body  # a file's digest as it is
    assert f"<td>{channels_digest} (of the channels&#x27; values)</td>" in body
