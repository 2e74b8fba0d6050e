"""``judderlab report``: registered on the CLI by :func:`register` (stdlib + typer only here)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

__all__ = ["register"]


def register(app: typer.Typer) -> None:
    """Add ``report`` to the judderlab CLI."""

    @app.command()
    def report(
        inputs: Annotated[list[Path] | None, typer.Argument(
            metavar="INPUT", exists=True, show_default=False,
            help="Material files (.toml), dynamometer records (.csv, .tdms, .mf4) and run directories "
                 "saved by judderlab commands (bench --out DIR, ...). None: the shipped thesis "
                 "materials F6, F8, F9.")] = None,
        out: Annotated[Path, typer.Option(
            "--out", "-o", metavar="DIR", help="Directory to write report.html to.")] = Path("report-out"),
        speed: Annotated[list[str] | None, typer.Option(
            "--speed", metavar="SPEED", show_default=False,
            help="Bench motor speed for the materials the report runs, with its unit (repeatable; "
                 "default 500rpm).")] = None,
        damping: Annotated[str | None, typer.Option(
            "--damping", metavar="C", show_default=False,
            help="Fix the bench machine damping [N*m*s/rad] (default: escalate 0.033 -> 0.363).")] = None,
        seed: Annotated[int, typer.Option(min=0, help="Bootstrap seed of the identification of records.")] = 0,
        no_bench: Annotated[bool, typer.Option(
            "--no-bench", help="Do not run the bench; show only the saved runs given.")] = False,
        title: Annotated[str, typer.Option(help="Title of the report.")] = "Clutch judder report",
        fail_on_judder: Annotated[bool, typer.Option(
            "--fail-on-judder",
            help="Exit with status 1 when a case is judder-prone, not measurable or not acceptable.")] = False,
        as_json: Annotated[bool, typer.Option(
            "--json", help="Print the report's path, section statuses and judder-prone cases as JSON.")] = False,
        overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing report folder DIR.")]
            = False,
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

        from judderlab.report.commands_impl import run_report_command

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
