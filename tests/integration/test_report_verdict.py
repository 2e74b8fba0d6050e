"""The report reconciles (issue 13 item 9): bench R, vehicle launch and stability margin side by side.

On the shipped thesis materials: every condition the material files give is judged with
its bench R and its C180 stability margin, every condition the thesis describes without
numbers is listed as not predictable, and wherever the bench and the C180 disagree the
verdict says why in words. The contradiction the issue found - F9 60C green on the bench
(R = 0.021 N*m*s/rad) and red in the weakly damped car of the thesis's simulation - is
reproduced on ``c180_thesis_sim`` and explained by its equivalent disc damping.
"""

import re
from pathlib import Path

import pytest

from judderlab.report.build import ReportOptions, build_report, gather
from judderlab.report.verdict import (
    BenchEvidence,
    StabilityEvidence,
    bench_level,
    condition_verdict,
    stability_level,
    verdicts_from_data,
)


DATA = Path(__file__).resolve().parents[2] / "src/judderlab/friction/data"


@pytest.fixture(scope="module")
def shipped():
    # the shipped materials F6, F8, F9, benched by the report at 500 rpm
    data = gather([DATA / f"gregori2010_{m}.toml" for m in ("F6", "F8", "F9")], ReportOptions())
    verdicts = verdicts_from_data(data)
    assert [m.material for m in verdicts] == ["F6", "F8", "F9"]
    return data, verdicts


def test_every_shipped_condition_is_judged_or_listed(shipped):
    from judderlab.friction.materials import shipped_materials

    _, verdicts = shipped
    by = {(c.material, c.condition): c for m in verdicts for c in m.conditions}
    for material in shipped_materials():
        for cond in material.conditions:
            c = by[(material.name, cond.name)]
            assert c.bench is not None and c.stability is not None, (material.name, cond.name)
            assert c.verdict in ("passes", "marginal", "judder-prone"), (material.name, cond.name, c.verdict)
        for name, reason in material.omitted:
            c = by[(material.name, name)]
            assert c.verdict == "not predictable" and reason in c.reasons[0]
    # F8 60C: R = 0.334 on the bench, not acceptable in every source (thesis §6.2, Fig. 57)
    assert by[("F8", "60C")].verdict == "judder-prone"
    assert {m.material: m.verdict for m in verdicts}["F8"] == "judder-prone"


def test_every_disagreement_is_explained(shipped):
    _, verdicts = shipped
    checked = 0
    for m in verdicts:
        for c in m.conditions:
            if c.bench is None or c.stability is None:
                continue
            checked += 1
            b, s = bench_level(c.bench), stability_level(c.stability)
            s_eq = c.stability
            # stability margin = c_eq - d_clutch, the one definition the report uses
            assert s_eq.margin_Nms == pytest.approx(
                s_eq.equivalent_disc_damping_Nms - s_eq.clutch_damping_loss_Nms, abs=1e-12)
            if b in ("pass", "marginal") and s == "fail":
                assert c.reasons[0].startswith("The bench passes it"), c
                assert "equivalent damping at the disc" in c.reasons[1]
            elif b == "fail" and s == "pass":
                assert c.reasons[0].startswith("The bench finds it judder-prone"), c
            else:
                assert not any(r.startswith(("The bench passes", "The bench finds")) for r in c.reasons), c
    assert checked == 10  # the conditions with numbers: F6 4, F8 3, F9 3


def test_the_thesis_simulation_car_contradiction_is_reconciled():
    """F9 60C: mu' = -0.0008 s/m, bench R = +0.021 N*m*s/rad (low judder sensitivity); the car of
    the thesis's simulation (c180_thesis_sim, Figs. 74-76) judders with it. The reason given is
    its equivalent disc damping, below the 0.05-0.10 N*m*s/rad the bench threshold stands for."""
    from judderlab.vehicle.stability import analysis_options
    from judderlab.analysis.stability import critical_slope
    from judderlab.friction.laws import LinearFriction
    from judderlab.vehicle.preset import c180_thesis_sim, vehicle_network

    vehicle = c180_thesis_sim()
    net = vehicle_network(vehicle, LinearFriction(0.43, -0.0008))
    opts = analysis_options("c180")
    names = {c.name for c in net.clutches} if hasattr(net, "clutches") else set()
    opts["clutch_states"] = {k: v for k, v in opts["clutch_states"].items() if not names or k in names}
    res = critical_slope(net, **opts)
    stab = StabilityEvidence(vehicle.name, res.margin, res.stable, res.critical_slope, res.operating_slope,
                             res.damping_factor, res.growth_rate)
    r = 2 * 1800.0 * 0.0845 ** 2 * 0.0008  # R = -i F_n r_m^2 mu' on the bench (thesis §5.2, Eq. 5.8)
    bench = BenchEvidence(r, "low judder sensitivity", False, 500.0, r)
    assert stab.stable is False and stab.equivalent_disc_damping_Nms < 0.05
    v = condition_verdict("F9", "60C", bench=bench, stability=stab)
    assert v.verdict == "marginal"
    text = " ".join(v.reasons)
    assert "below the 0.05-0.10 N·m·s/rad of real drivelines" in text
    assert "judders at a smaller negative gradient than the bench tolerates" in text


def test_the_verdict_opens_the_page(shipped):
    data, verdicts = shipped
    page = build_report(data)
    ids = re.findall(r'<section id="([^"]+)"', page)
    assert ids[:2] == ["verdict", "summary"]
    section = page[page.index('<section id="verdict"'):page.index('<section id="summary"')]
    for m in verdicts:
        assert f'<td class="key">{m.material}</td><td class="verdict">{m.verdict}</td>' in section
