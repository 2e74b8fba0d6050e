"""The vehicle model against the thesis's car: the validation table of docs/vehicle.md.

:func:`validation_rows` simulates every vehicle-test line of the thesis (ch. 8,
:func:`judderlab.launches.summary.thesis_vehicle_tests`) that the shipped materials can
predict, on a vehicle (default the calibrated ``c180``), and names the lines they cannot
predict with the reason; :func:`bench_condition_rows` adds the material conditions the
car was not driven on (predictions to check against a future vehicle test).
:func:`validation_markdown` renders both as the markdown of docs/vehicle.md, and

    python -m judderlab.vehicle.validation docs/vehicle.md

writes it between the ``<!-- validation:start -->`` and ``<!-- validation:end -->``
markers (a test checks that the page holds what the model gives today).

**Agreement.** A measured amplitude agrees when the prediction is within two standard
deviations of its stated uncertainty (|ln(a_pred / a_meas)| <= 2 sigma: a factor 1.49
for the thesis's +-20 % reading); a bound ("< 1", "> 2") agrees when the prediction
satisfies it. The Table 2 notes and verdicts of both are shown beside it: near a band
edge (the thesis's "about 2 m/s^2" is the edge of notes 3 and 3.5) a verdict can differ
while the amplitudes agree.
"""

from __future__ import annotations

import math

__all__ = ["bench_condition_rows", "validation_markdown", "validation_rows"]

START, END = "<!-- validation:start -->", "<!-- validation:end -->"


def _verdict_of_bounds(m) -> tuple[str, str]:
    """(Table 2 note text, verdict) of a measured amplitude or bound."""
    from judderlab.vehicle.rating import judder_rating

    if m.p2p_ms2 is not None:
        r = judder_rating(m.p2p_ms2)
        return f"{r.note:g}", r.verdict
    if m.below_ms2 is not None:
        r = judder_rating(m.below_ms2)
        return f"<= {r.note:g}", "acceptable" if r.verdict == "acceptable" else f"at most {r.verdict}"
    from judderlab.vehicle.rating import TABLE2_MAX, TABLE2_MIN

    # strictly above X: when X is a band's upper edge (Table 2: "> 2" ends note 3), the next band
    a = next((lo for hi, lo in zip(TABLE2_MAX[:-1], TABLE2_MIN[1:]) if hi == m.above_ms2), m.above_ms2)
    r = judder_rating(a)
    return f">= {r.note:g}", "not acceptable" if r.note >= 3.5 else f"at least {r.verdict}"


def _agrees(m, p2p) -> bool:
    if p2p is None:
        return False
    if m.p2p_ms2 is not None:
        return abs(math.log(max(p2p, 1e-3) / m.p2p_ms2)) <= 2 * m.uncertainty
    ok = True
    if m.below_ms2 is not None:
        ok &= p2p < m.below_ms2
    if m.above_ms2 is not None:
        ok &= p2p > m.above_ms2
    return bool(ok)


def validation_rows(vehicle=None, summary=None, materials=None, scenario=None) -> list[dict]:
    """One dict per vehicle-test line: label, material, law (or why none), measured
    amplitude/note/verdict, predicted amplitude/frequency/note/verdict/status, agrees, source."""
    from judderlab.launches.summary import thesis_vehicle_tests
    from judderlab.vehicle.predict import choose_laws, materials_by_name, predict_launches
    from judderlab.vehicle.preset import c180

    vehicle = c180() if vehicle is None else vehicle
    summary = thesis_vehicle_tests() if summary is None else summary
    materials = materials_by_name() if materials is None else materials
    launches = list(summary.launches)
    choices = choose_laws(launches, materials)
    used = [k for k, c in enumerate(choices) if c.predictable]
    preds = predict_launches([vehicle], [choices[k].law for k in used], scenario)[0] if used else []
    rows = []
    for k, (m, c) in enumerate(zip(launches, choices)):
        note, verdict = _verdict_of_bounds(m)
        p = preds[used.index(k)] if k in used else None
        rows.append({
            "label": m.label, "material": m.material, "condition": c.condition, "law": _law(c.law),
            "predictable": c.predictable, "reason": c.reason, "measured": m.amplitude_text,
            "measured_note": note, "measured_verdict": verdict,
            "predicted_p2p_ms2": None if p is None else p.p2p_ms2,
            "predicted_frequency_hz": None if p is None else p.frequency_hz,
            "predicted_note": None if p is None else p.rating_note,
            "predicted_verdict": None if p is None else (p.verdict or p.status),
            "status": None if p is None else p.status,
            "agrees": None if p is None else _agrees(m, p.p2p_ms2 if p.status == "ok" else None),
            "source": m.source,
        })
    return rows


def bench_condition_rows(vehicle=None, materials=None, scenario=None) -> list[dict]:
    """Every condition of the shipped materials launched on ``vehicle``: material,
    condition, law, amplitude, note, verdict, status."""
    from judderlab.vehicle.predict import materials_by_name, predict_launches
    from judderlab.vehicle.preset import c180

    vehicle = c180() if vehicle is None else vehicle
    materials = materials_by_name() if materials is None else materials
    from dataclasses import replace

    from judderlab.vehicle.scenario import IdleController, LaunchScenario

    scenario = LaunchScenario(t_end=5.0) if scenario is None else scenario
    items = [(m, c.name, m.law(c.name)) for m in materials.values() for c in m.conditions]
    preds = predict_launches([vehicle], [law for _, _, law in items], scenario)[0]
    rows = [{"material": m.name, "condition": name, "law": _law(law), "predicted_p2p_ms2": p.p2p_ms2,
             "predicted_note": p.rating_note, "predicted_verdict": p.verdict or p.status, "status": p.status,
             "engine": "constant torque"}
            for (m, name, law), p in zip(items, preds)]
    # a launch the constant engine torque cannot finish (the engine runs away) again on an
    # idle governor, as a driver would close the throttle (docs/vehicle.md, engine runaway)
    failed = [k for k, p in enumerate(preds) if p.status != "ok"]
    if failed:
        idle = replace(scenario, engine=IdleController(initial_speed=scenario.engine.initial_speed))
        again = predict_launches([vehicle], [items[k][2] for k in failed], idle)[0]
        for k, p in zip(failed, again):
            rows[k].update(idle_p2p_ms2=p.p2p_ms2, idle_note=p.rating_note, idle_verdict=p.verdict or p.status)
    return rows


def _law(law):
    if law is None:
        return None
    from judderlab.friction.materials import describe_law

    return describe_law(law)


def _f(x, spec=".2f"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def validation_markdown(rows, bench_rows=(), *, vehicle_name: str = "c180") -> str:
    """The markdown block of docs/vehicle.md (between the markers)."""
    lines = [START, "",
             f"Vehicle `{vehicle_name}`, every vehicle-test line of the thesis (ch. 8); amplitudes in m/s² "
             "(largest cycle peak-to-peak in the judder band), notes and verdicts of Table 2. "
             "Generated by `python -m judderlab.vehicle.validation docs/vehicle.md`.", "",
             "| launch (thesis) | law used | measured | note | verdict | predicted | f [Hz] | note | verdict "
             "| agrees |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        if r["predictable"]:
            pred = [_f(r["predicted_p2p_ms2"]), _f(r["predicted_frequency_hz"], ".1f"),
                    "-" if r["predicted_note"] is None else f"{r['predicted_note']:g}", r["predicted_verdict"] or "-",
                    "yes" if r["agrees"] else "**no**"]
            law = f"`{r['law']}` ({r['condition']})"
        else:
            pred = ["not predictable", "-", "-", "-", "-"]
            law = r["reason"]
        lines.append(f"| {r['label']} ({r['source'].split(':')[0]}) | {law} | {r['measured']} | {r['measured_note']} "
                     f"| {r['measured_verdict']} | " + " | ".join(pred) + " |")
    if bench_rows:
        lines += ["", "The shipped materials' conditions on the same car (no vehicle test in the thesis; "
                  "a launch that does not finish is reported by its status):", "",
                  "| material | condition | law | predicted | note | verdict |", "| --- | --- | --- | --- | --- | --- |"]
        for r in bench_rows:
            note = "-" if r["predicted_note"] is None else f"{r['predicted_note']:g}"
            p2p, verdict = _f(r["predicted_p2p_ms2"]), r["predicted_verdict"]
            if "idle_verdict" in r:
                idle_note = "-" if r["idle_note"] is None else f"{r['idle_note']:g}"
                p2p = f"{r['status']} (constant torque); {_f(r['idle_p2p_ms2'])} on the idle governor"
                note, verdict = idle_note, r["idle_verdict"]
            lines.append(f"| {r['material']} | {r['condition']} | `{r['law']}` | {p2p} | {note} | {verdict} |")
    lines += ["", END]
    return "\n".join(lines)


def write_into(path, text: str) -> None:
    """Replace the block between the markers of the markdown file ``path`` with ``text``."""
    from pathlib import Path

    from judderlab.atomic import write_text_atomic

    page = Path(path).read_text(encoding="utf-8")
    if START not in page or END not in page:
        raise ValueError(f"{path}: no {START} ... {END} block")
    head, rest = page.split(START, 1)
    _, tail = rest.split(END, 1)
    write_text_atomic(path, head + text + tail)


if __name__ == "__main__":  # python -m judderlab.vehicle.validation docs/vehicle.md
    import sys

    write_into(sys.argv[1], validation_markdown(validation_rows(), bench_condition_rows()))
