"""The bench programme as a digital twin: stages of speed and temperature, clutch heating,
temperature-dependent friction with per-engagement scatter, run in chunks on the virtual
bench, in-process or on Dask (see ``docs/programme.md``).

    from judderlab.programme import run_programme
    from judderlab.friction.materials import load_material

    result = run_programme(load_material("F6.toml"))        # thesis-like, 60,000 engagements
    result.stage_records()                                  # per-stage distributions of R

The names below are imported on first use, so that importing the package stays free of
numpy.
"""

from __future__ import annotations

from judderlab._lazy import lazy_names

_NAMES = {
    "BenchSettings": "file", "FacingRule": "file", "Programme": "file", "Scatter": "file", "Stage": "file",
    "default_programme": "file", "default_programme_path": "file", "load_programme": "file",
    "parse_programme": "file", "scale_engagements": "file",
    "ProgrammeResult": "result", "StageSummary": "result",
    "run_programme": "runner",
}

__all__ = [  # noqa: F822 (resolved lazily by __getattr__)
    "BenchSettings", "FacingRule", "Programme", "ProgrammeResult", "Scatter", "Stage", "StageSummary",
    "default_programme", "default_programme_path", "load_programme", "parse_programme", "run_programme",
    "scale_engagements",
]


__getattr__, __dir__ = lazy_names(__name__, _NAMES, __all__)
