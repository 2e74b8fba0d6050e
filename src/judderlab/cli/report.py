"""The work behind ``judderlab report`` (imported when the command runs)."""

from __future__ import annotations

import json
from pathlib import Path

from judderlab.errors import ModelError
from judderlab.safetext import terminal_safe

__all__ = ["run_report_command"]


def run_report_command(inputs, out, speeds, damping, seed, bench, title, as_json, fail_on_judder,
                       command="", overwrite=False, provenance="short") -> int:
    """Gather, render, write; returns 0, or 1 with ``fail_on_judder`` and judder-prone results."""
    from judderlab.bench.cli_impl import _speed
    from judderlab.progress import info, progress_callback
    from judderlab.report.build import ReportOptions, build_report, gather, write_report
    from judderlab.units import to_si

    out = Path(out)
    paths = [Path(p) for p in inputs]
    for p in paths:
        if p.resolve() == out.resolve():
            raise ModelError(f"{out} is an input; judderlab never overwrites an input", field="--out")
    from judderlab.atomic import check_output_directory, output_directory

    if provenance not in ("short", "full"):
        raise ModelError(f"expected short or full, got {provenance!r}", field="--provenance")

    check_output_directory(out, overwrite=overwrite, inputs=paths)  # before any work
    if not paths:
        from judderlab.friction.materials import shipped_material_paths

        paths = shipped_material_paths()
    fixed = None if damping is None else to_si(damping, "rotational_damping", field="--damping")
    if fixed is not None and fixed < 0:
        raise ModelError(f"expected a machine damping >= 0 N*m*s/rad, got {damping!r}", field="--damping")
    options = ReportOptions(speeds=tuple(_speed(s, to_si) for s in speeds) if speeds else ReportOptions().speeds,
                            damping=fixed, seed=seed, bench=bench, title=title, provenance=provenance)
    info(f"reading {len(paths)} input(s)")
    with progress_callback("report: simulating engagements") as progress:
        data = gather(paths, options, progress=progress, command=command)
    from judderlab.report.sections import all_sections

    sections = all_sections(data)
    html_text = build_report(data, options, sections=sections)
    with output_directory(out, overwrite=overwrite, inputs=paths) as stage:  # no folder until it is complete
        write_report(stage, html_text, paths)
    path = out / "report.html"
    bad = data.judder_prone()
    from judderlab.report.verdict import verdicts_from_data

    verdicts = verdicts_from_data(data)
    if as_json:
        print(json.dumps({"report": str(path), "sections": {s.key: s.status for s in sections},
                          "absent": {s.key: s.note for s in sections if s.status == "absent"},
                          "judder_prone": bad,
                          "verdicts": [{"material": m.material, "verdict": m.verdict, "reason": m.reason,
                                        "conditions": [{"condition": c.condition, "verdict": c.verdict,
                                                        "reasons": list(c.reasons)} for c in m.conditions]}
                                       for m in verdicts]}, indent=2))
    else:
        for m in verdicts:
            print(terminal_safe(f"{m.material}: {m.verdict}. {m.reason}"))
        for s in sections:
            if s.status == "absent":
                print(terminal_safe(f"{s.title}: {s.note}"))
        if bad:
            print(f"{len(bad)} judder-prone or failed result(s):")
            for b in bad:
                print(terminal_safe(f"  {b}"))
    from judderlab.cli import _done, _fail_status

    _done(f"report written to {path}", as_json)  # with --json on stderr: stdout stays pure JSON

    return _fail_status(fail_on_judder, f"{len(bad)} judder-prone or failed result(s) in the report" if bad else None)
