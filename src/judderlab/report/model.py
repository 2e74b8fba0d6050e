"""The report's small data model: sections, inputs, and the results the sections read.

Nothing here imports numpy at module level; arrays arrive in the fields from
:mod:`judderlab.report.inputs` and :mod:`judderlab.report.compute`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

__all__ = ["SECTION_KEYS", "IdentifiedMaterial", "InputFile", "ReportData", "Section", "TraceData"]

# Section keys in page order (also the HTML ids: <section id="...">).
SECTION_KEYS = (
    "verdict", "summary", "r-factor", "friction", "bench-trace", "vehicle", "measured", "stability",
    "programme", "glossary", "provenance", "references",
)


@dataclass(frozen=True)
class Section:
    """One section of the report.

    Attributes
    ----------
    key : str  one of :data:`SECTION_KEYS` (the element id in the page).
    title : str  heading (plain text).
    status : "present" or "absent"
    body : str  the section's HTML, every text in it already escaped (empty when absent).
    note : str  plain text shown under the heading: why the section is absent, or a
        remark on what it shows (escaped when rendered).
    """

    key: str
    title: str
    status: Literal["present", "absent"]
    body: str = ""
    note: str = ""

    @classmethod
    def present(cls, key: str, title: str, body: str, note: str = "") -> Section:
        return cls(key, title, "present", body, note)

    @classmethod
    def absent(cls, key: str, title: str, note: str) -> Section:
        return cls(key, title, "absent", "", note)


@dataclass(frozen=True)
class InputFile:
    """One input as given on the command line.

    path : str; kind : what it was read as ("material file", "identified material file",
    "dynamometer record", "bench run directory", ...); sha256 : of the file (None for a
    directory, whose files are listed in ``members``); members : (relative path, sha256)
    of the files read from a directory.
    """

    path: str
    kind: str
    sha256: str | None
    size: int | None = None
    members: tuple = ()


@dataclass(frozen=True)
class TraceData:
    """A bench engagement's time trace (thesis Fig. 51), from a run or a saved trace CSV.

    t [s]; angle : bar angle [rad]; speed : disc speed [rad/s]; coupled, free : the
    measurement windows (start, stop) [s]; damping : machine damping [N*m*s/rad].
    """

    material: str
    condition: str
    speed_rpm: float
    damping: float
    t: object
    angle: object
    speed: object
    coupled: tuple
    free: tuple
    source: str = ""


@dataclass(frozen=True)
class IdentifiedMaterial:
    """Identification output of one material (thesis Figs. 54-62).

    name : material name; source : where it came from (record or material file);
    conditions : list of dicts with the ``judderlab identify --json`` keys (condition,
    n_engagements, model, mu0, slope, mu0_ci95, slope_ci95, coefficients, r2, ...);
    curves : ConditionCurve objects with the mu(v) points (records identified in the
    report), or None; figure_png : a saved mu(v) plot from ``judderlab identify`` (PNG
    bytes), or None.
    """

    name: str
    source: str
    conditions: list
    curves: list | None = None
    figure_png: bytes | None = None


@dataclass
class ReportData:
    """Everything the sections read.

    Attributes
    ----------
    inputs : list of InputFile
    materials : list of Material  given material files (identified or not).
    bench_cases : list of dict  bench records (keys of judderlab.bench.RECORD_KEYS).
    bench_traces : list of TraceData
    bench_sources : list of str  where the bench records came from.
    omitted : list of tuple  (material, condition, reason): conditions without numbers.
    identified : list of IdentifiedMaterial
    runs : list of dict  run.json of the saved run directories given.
    vehicle : list of dict  simulated launch runs (directory, launches with rating, plots).
    measured : list of dict  rated measured launches (``judderlab rate --out``: directory,
        launches, inputs, settings, plots).
    stability : list of dict  per material and condition: the linear stability margins on
        the bench and C180 presets (:func:`judderlab.analysis.critical_slope`).
    programme : list of dict  saved bench programmes (directory, stages, run).
    maps : list of dict  saved judder maps (directory, summary, png).
    vehicle_files : list of (path, VehicleParameters)  vehicle files given.
    parameters : dict  the report's own parameters (speeds, damping, estimator, seed).
    created : str  ISO date-time (UTC) of the report.
    command : str  the command line.
    notes : list of str  remarks gathered while loading (e.g. skipped engagements).
    host_details : bool  show the host's platform string (kernel build ...) in the provenance
        section (``report --provenance full``); off by default.
    """

    inputs: list = field(default_factory=list)
    materials: list = field(default_factory=list)
    bench_cases: list = field(default_factory=list)
    bench_traces: list = field(default_factory=list)
    bench_sources: list = field(default_factory=list)
    omitted: list = field(default_factory=list)
    identified: list = field(default_factory=list)
    runs: list = field(default_factory=list)
    vehicle: list = field(default_factory=list)
    measured: list = field(default_factory=list)
    stability: list = field(default_factory=list)
    programme: list = field(default_factory=list)
    maps: list = field(default_factory=list)
    vehicle_files: list = field(default_factory=list)
    parameters: dict = field(default_factory=dict)
    created: str = ""
    command: str = ""
    notes: list = field(default_factory=list)
    host_details: bool = False

    def judder_prone(self) -> list[str]:
        """Descriptions of the judder-prone or failed results (for ``--fail-on-judder``).

        Counted: bench cases not "low judder sensitivity" (judder-prone or not measurable),
        programme stages with judder-prone engagements, simulated launches that failed
        (status not ok, e.g. diverged) or whose rating is not "acceptable", rated measured
        launches not "acceptable". Not counted: the linear stability margins of the C180 preset (an
        assumed vehicle; shown in the report).
        """
        from judderlab.numfmt import fixed, plural, short

        bad = []
        for c in self.bench_cases:
            if c.get("verdict") != "low judder sensitivity":
                bad.append(f"bench {c.get('material')} {c.get('condition')} {short(c.get('speed_rpm'))} rpm: "
                           f"{c.get('verdict')}")
        for prog in self.programme:
            for st in prog["stages"]:
                if st.get("judder_prone"):
                    bad.append(f"programme stage {st.get('stage')}: {st.get('judder_prone')} of "
                               f"{plural(st.get('engagements') or 0, 'engagement')} judder-prone")
        for run in self.vehicle:
            for x in run.get("launches", []):
                if x.get("status") not in (None, "ok"):
                    bad.append(f"launch {x.get('label')}: {x.get('status')} ({x.get('message') or 'failed'})")
                elif x.get("verdict") not in (None, "acceptable"):
                    bad.append(f"launch {x.get('label')}: {x.get('verdict')}, "
                               f"{fixed(x.get('accel_p2p_ms2'), 2)} m/s² peak to peak")
        for run in self.measured:
            for x in run.get("launches", []):
                if x.get("rated", True) and x.get("verdict") not in (None, "acceptable"):
                    bad.append(f"launch {x.get('number')} of {x.get('file')}: {x.get('verdict')}, "
                               f"{fixed(x.get('accel_p2p_ms2'), 2)} m/s² peak to peak")
        return bad
