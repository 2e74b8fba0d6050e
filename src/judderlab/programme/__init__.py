"""The bench programme as a digital twin: stages of speed and temperature, clutch heating,
temperature-dependent friction with per-engagement scatter, run in chunks on the virtual
bench, in-process or on Dask (see ``docs/programme.md``).

    from judderlab.programme import run_programme
    from judderlab.friction.materials import load_material

    result = run_programme(load_material("F6.toml"))        # thesis-like, 60,000 engagements
    result.stage_records()                                  # per-stage distributions of R
"""

from judderlab.programme.file import (
    BenchSettings,
    FacingRule,
    Programme,
    Scatter,
    Stage,
    default_programme,
    default_programme_path,
    load_programme,
    parse_programme,
    scale_engagements,
)
from judderlab.programme.result import ProgrammeResult, StageSummary
from judderlab.programme.runner import run_programme

__all__ = [
    "BenchSettings", "FacingRule", "Programme", "ProgrammeResult", "Scatter", "Stage", "StageSummary",
    "default_programme", "default_programme_path", "load_programme", "parse_programme", "run_programme",
    "scale_engagements",
]
