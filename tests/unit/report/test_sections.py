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
        if s.key in ("provenance", "references"):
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
    assert "R = 0.3340" in s.body


def test_friction_of_a_plain_material_shows_its_laws():
    from judderlab.friction.materials import shipped_materials

    data = ReportData(materials=[m for m in shipped_materials() if m.name == "F8"])
    s = friction(data)
    assert s.status == "present"
    assert "laws as stated in the material file" in s.body
    assert s.body.count("data:image/png;base64,") == 1


@pytest.mark.parametrize("verdicts, expected", [
    (["low judder sensitivity"], 0),
    (["low judder sensitivity", "judder-prone"], 1),
    (["not measurable"], 1),
])
def test_judder_prone_lists_prone_and_failed_cases(verdicts, expected):
    data = ReportData(bench_cases=[_case("M", f"c{i}", 0.0, v) for i, v in enumerate(verdicts)])
    assert len(data.judder_prone()) == expected
