"""The work behind ``judderlab report`` (imported when the command runs)."""


from __future__ import annotations

from pathlib import Path
from typing import Annotated
import json

import typer

from judderlab.cli._options import Damping, FailOnJudder, Json, Overwrite, Speeds
from judderlab.cli._common import _done, _fail_status, flags
from judderlab.errors import ModelError
from judderlab.safetext import terminal_safe

__all__ = ['register', 'run_report_command']


def register(app: typer.Typer) -> None:
    """Add ``report`` to the judderlab CLI."""

    @app.command()
    def report(
        inputs: Annotated[list[Path] | None, typer.Argument(
            metavar="INPUT", exists=True, show_default=False,
            help="Material files (.toml), dynamometer records (.csv, .tdms, .mf4, .mat) and run directories "
                 "saved by judderlab commands (bench --out DIR, ...). None: the shipped thesis "
                 "materials F6, F8, F9.")] = None,
        out: Annotated[Path, typer.Option(
            "--out", "-o", metavar="DIR", help="Directory to write report.html to.")] = Path("report-out"),
        speed: Speeds("Bench motor speed for the materials the report runs, with its unit (repeatable; "
                      "default 500rpm).") = None,
        damping: Damping("Fix the bench machine damping [N*m*s/rad] (default: escalate 0.033 -> 0.363).") = None,
        seed: Annotated[int, typer.Option(min=0, help="Bootstrap seed of the identification of records.")] = 0,
        no_bench: Annotated[bool, typer.Option(
            "--no-bench", help="Do not run the bench; show only the saved runs given.")] = False,
        title: Annotated[str, typer.Option(help="Title of the report.")] = "Clutch judder report",
        fail_on_judder: FailOnJudder(
            "Exit with status 1 when a case is judder-prone, not measurable or not acceptable.") = False,
        as_json: Json("Print the report's path, section statuses and judder-prone cases as JSON.") = False,
        overwrite: Overwrite("Replace an existing report folder DIR.") = False,
        provenance: Annotated[str, typer.Option(
            "--provenance", metavar="short|full",
            help="short: versions, command and inputs; full: also the host's platform (OS, kernel build).")]
            = "short",
    ) -> None:
        """Write a self-contained HTML report (DIR/report.html) of bench, identification and vehicle results.

        One file, opens offline: summary table (R, R_lin, verdict, margin), R per material and
        condition (Figs. 63/71), mu(v) with fitted laws (Figs. 54-62), a bench trace (Fig. 51),
        vehicle and measured launches, stability, provenance (inputs with SHA-256) and
        references. Sections whose input was not given say so.

        \b
        Examples:
          judderlab report --out report-out
          judderlab report bench-out F8_identified.toml F8.tdms --out report-out
          judderlab report my_facing.toml --speed 200rpm --speed 500rpm --fail-on-judder --out qa
        """
        import shlex

        # the call as given (sys.argv is someone else's when run in-process)
        words = ["judderlab", "report", *map(str, inputs or []), "--out", str(out)]
        words += [w for s in speed or [] for w in ("--speed", s)] + (["--damping", damping] if damping else [])
        words += (["--seed", str(seed)] if seed else []) + (["--no-bench"] if no_bench else [])
        words += ["--fail-on-judder"] if fail_on_judder else []
        status = run_report_command(inputs or [], out, speed, damping, seed, not no_bench, title, as_json,
                                    fail_on_judder, command=shlex.join(words), overwrite=overwrite,
                                    provenance=provenance)
        if status:
            raise typer.Exit(status)


def run_report_command(inputs, out, speeds, damping, seed, bench, title, as_json, fail_on_judder,
                       command="", overwrite=False, provenance="short") -> int:
    """Gather, render, write; returns 0, or 1 with ``fail_on_judder`` and judder-prone results."""
    from judderlab.cli.bench import _speed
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
    from judderlab.report.build import draw_figures
    from judderlab.report.plots import FigureBatch
    from judderlab.report.sections import all_sections

    info(f"reading {len(paths)} input(s)")
    # the figures' process imports matplotlib while the inputs are read and the sections
    # made; then it draws the figures, two at a time, into a temporary folder beside DIR
    with FigureBatch(_figure_folder(out)) as figures:
        with progress_callback("report: simulating engagements") as progress:
            data = gather(paths, options, progress=progress, command=command)
        sections = draw_figures(figures, data, all_sections(data))
    html_text = build_report(data, options, sections=sections)
    with output_directory(out, overwrite=overwrite, inputs=paths) as stage:  # no folder until it is complete
        with flags(out_dir="--out"):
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

    _done(f"report written to {path}", as_json)  # with --json on stderr: stdout stays pure JSON

    return _fail_status(fail_on_judder, f"{len(bad)} judder-prone or failed result(s) in the report" if bad else None)


def _figure_folder(out: Path):
    """Where the report's figures are drawn: beside DIR when its folder exists, else the system's
    temporary folder (None)."""
    parent = out.absolute().parent
    return parent if parent.is_dir() else None
