"""Results of a bench run: one record per case, optional time traces, plots, CSV/JSON."""

from __future__ import annotations

import csv
import io
import json
import re
from dataclasses import dataclass, field

import numpy as np

from judderlab.provenance import plain as _plain

__all__ = ["LevelOutcome", "CaseResult", "EngagementTrace", "BenchResult", "RECORD_KEYS", "bench_run_info",
           "case_file_stem"]

# keys of to_records(), in column order (units in the names)
RECORD_KEYS = (
    "material", "condition", "speed_rpm", "R_Nms", "R_lin_Nms", "C_coupled_Nms", "C_free_Nms",
    "damping_Nms", "level", "escalations", "diverged", "converged", "verdict", "margin_Nms", "marginal",
    "stuck", "R_logdec_Nms", "C_coupled_logdec_Nms", "C_free_logdec_Nms", "f_coupled_Hz", "f_free_Hz",
    "v_op_m_s", "dmu_dv_s_m", "law", "estimator", "flag", "note",
)


@dataclass(frozen=True)
class LevelOutcome:
    """One engagement of a case at one damping level.

    damping [N*m*s/rad]; C_coupled, C_coupled_logdec: coupled damping by the fit and the
    log decrement [N*m*s/rad] (NaN if not measurable); diverged, reason: see
    :mod:`judderlab.bench.escalation`; stuck: time of the first stick [s] or None.
    """

    damping: float
    C_coupled: float
    C_coupled_logdec: float
    diverged: bool
    reason: str
    stuck: float | None


@dataclass(frozen=True)
class EngagementTrace:
    """Time traces of the engagement R was measured on (thesis Fig. 51).

    t [s]; angle: bar (disc) angle [rad]; speed: disc speed [rad/s]; clutch_torque:
    torque of the clutch on the disc [N*m]; normal_force [N]; sliding_speed at r_m
    [m/s]; mode: clutch mode (-1 slipping, 0 stuck, 2 free); windows: the protocol's
    :class:`~judderlab.bench.protocol.Windows`; coupled_stop: end of the coupled window
    actually used (earlier than the opening if the disc stuck) [s].
    """

    material: str
    condition: str
    speed_rpm: float
    damping: float
    t: np.ndarray
    angle: np.ndarray
    speed: np.ndarray
    clutch_torque: np.ndarray
    normal_force: np.ndarray
    sliding_speed: np.ndarray
    mode: np.ndarray
    windows: object
    coupled_stop: float

    @property
    def label(self) -> str:
        return f"{self.material} {self.condition} {self.speed_rpm:g} rpm, C_maq {self.damping:.3f} N*m*s/rad"

    def to_csv_text(self) -> str:
        header = ("# " + json.dumps({"material": self.material, "condition": self.condition,
                                     "speed_rpm": self.speed_rpm, "damping_Nms": self.damping,
                                     "coupled_window_s": [self.windows.coupled[0], self.coupled_stop],
                                     "free_window_s": list(self.windows.free)}))
        names = ["t", "angle", "speed", "clutch_torque", "normal_force", "sliding_speed", "mode"]
        units = ["s", "rad", "rad/s", "N*m", "N", "m/s", "-"]
        cols = [self.t, self.angle, self.speed, self.clutch_torque, self.normal_force, self.sliding_speed, self.mode]
        lines = [header, "# units: " + ",".join(units), ",".join(names)]
        from judderlab._csvrows import repr_rows

        lines += repr_rows(cols)
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class CaseResult:
    """The bench result of one case (material, condition, motor speed).

    Attributes
    ----------
    material, condition : str
    speed_rpm : float
        motor speed. [rpm]
    law : str
        the friction law (text form).
    R : float
        R factor from the chosen estimator, Eq. (5.8); NaN if not measurable. [N*m*s/rad]
    R_lin : float
        linearised prediction -i F_n r_m^2 dmu/dv(v_op). [N*m*s/rad]
    R_logdec : float
        R from the log-decrement estimates. [N*m*s/rad]
    C_coupled, C_free : float
        damping while slipping and in the free ring-down (chosen estimator). [N*m*s/rad]
    C_coupled_logdec, C_free_logdec : float
        the same by the log decrement (Eq. 5.7). [N*m*s/rad]
    f_coupled, f_free : float
        damped frequencies. [Hz]
    damping : float
        machine damping C_maq of the engagement R was measured on. [N*m*s/rad]
    level : int
        its level, 1 = 0.033 N*m*s/rad ... 11 = 0.363 N*m*s/rad (1 with a fixed damping).
    escalations : int
        damping increases before it (0 with a fixed damping).
    diverged : bool
        that engagement diverged (only at the design limit, or with a fixed damping).
    converged : bool
        not diverged.
    stuck : bool
        the disc caught the motor in that engagement.
    verdict : str
        "low judder sensitivity", "judder-prone" or "not measurable".
    margin : float
        0.10 - R (positive: headroom below the threshold). [N*m*s/rad]
    marginal : bool
        0.05 <= R < 0.10 N*m*s/rad (inside the damping range of vehicle drivelines).
    v_op : float
        operating sliding speed r_m omega_motor. [m/s]
    dmu_dv : float
        friction gradient at v_op. [s/m]
    estimator : str
        "fit" or "log-decrement".
    flag : str
        "did not converge at the design limit ..." or "diverged at the fixed damping ...".
    note : str
        why R is not measurable, or other remarks.
    history : tuple of LevelOutcome
        every engagement of the escalation, in order.
    """

    material: str
    condition: str
    speed_rpm: float
    law: str
    R: float
    R_lin: float
    R_logdec: float
    C_coupled: float
    C_free: float
    C_coupled_logdec: float
    C_free_logdec: float
    f_coupled: float
    f_free: float
    damping: float
    level: int
    escalations: int
    diverged: bool
    converged: bool
    stuck: bool
    verdict: str
    margin: float
    marginal: bool
    v_op: float
    dmu_dv: float
    estimator: str
    flag: str = ""
    note: str = ""
    history: tuple = ()

    @classmethod
    def _from_fields(cls, **fields) -> "CaseResult":
        """The constructor for run_bench's many cases: every field given, no per-field frozen setattr.

        Equivalent to ``CaseResult(**fields)`` (which costs ~8 us for the 31 fields of a
        frozen dataclass, ~0.5 s over 60,000 cases).
        """
        if fields.keys() != _CASE_FIELDS:
            raise TypeError(f"CaseResult fields expected, got {sorted(fields)}")
        obj = object.__new__(cls)
        obj.__dict__.update(fields)
        return obj

    def to_record(self) -> dict:
        """A flat dict with the keys of RECORD_KEYS (units in the names; NaN as None)."""
        values = {
            "material": self.material, "condition": self.condition, "speed_rpm": self.speed_rpm,
            "R_Nms": self.R, "R_lin_Nms": self.R_lin, "C_coupled_Nms": self.C_coupled, "C_free_Nms": self.C_free,
            "damping_Nms": self.damping, "level": self.level, "escalations": self.escalations,
            "diverged": self.diverged, "converged": self.converged, "verdict": self.verdict,
            "margin_Nms": self.margin, "marginal": self.marginal, "stuck": self.stuck,
            "R_logdec_Nms": self.R_logdec, "C_coupled_logdec_Nms": self.C_coupled_logdec,
            "C_free_logdec_Nms": self.C_free_logdec, "f_coupled_Hz": self.f_coupled, "f_free_Hz": self.f_free,
            "v_op_m_s": self.v_op, "dmu_dv_s_m": self.dmu_dv, "law": self.law, "estimator": self.estimator,
            "flag": self.flag, "note": self.note,
        }
        return {k: _plain(values[k]) for k in RECORD_KEYS}


_CASE_FIELDS = frozenset(CaseResult.__dataclass_fields__)
# the CaseResult fields BenchResult gives as arrays over the cases (result.R), with their dtype
_ARRAY_FIELDS = {
    **{k: float for k in ("speed_rpm", "R", "R_lin", "R_logdec", "C_coupled", "C_free", "C_coupled_logdec",
                          "C_free_logdec", "f_coupled", "f_free", "damping", "margin", "v_op", "dmu_dv")},
    **{k: np.int64 for k in ("level", "escalations")},
    **{k: bool for k in ("diverged", "converged", "stuck", "marginal")},
    **{k: object for k in ("material", "condition", "law", "verdict", "estimator", "flag", "note")},
}




@dataclass
class BenchResult:
    """Result of :func:`judderlab.bench.run_bench`.

    Attributes
    ----------
    cases : list of CaseResult
        one per case, in the order given.
    traces : list of EngagementTrace or None
        per case, the engagement R was measured on (None where not kept).
    parameters, protocol, escalation :
        the bench set-up used.
    metadata : dict
        judderlab version, step, output interval, batch sizes, wall times [s].

    The case fields are also arrays over the cases, for vectorised use: ``result.R``,
    ``result.R_lin``, ``result.damping`` [N*m*s/rad], ``result.speed_rpm`` [rpm] (float),
    ``result.converged`` (bool), ``result.verdict``, ``result.material`` (object);
    :meth:`to_frame` is the table with its units.
    """

    cases: list
    traces: list
    parameters: object
    protocol: object
    escalation: object
    metadata: dict = field(default_factory=dict)

    def __len__(self):
        return len(self.cases)

    def __getitem__(self, i) -> CaseResult:
        return self.cases[i]

    def to_records(self) -> list[dict]:
        """One flat dict per case (keys: RECORD_KEYS; NaN as None)."""
        return [c.to_record() for c in self.cases]

    def to_frame(self):
        """The records as a pandas DataFrame, one row per case: columns RECORD_KEYS (units in
        the names, e.g. ``R_Nms``), ``df.attrs["units"]`` the unit of each column
        (:func:`judderlab.frame.records_frame`)."""
        from judderlab.frame import records_frame

        return records_frame(self.to_records(), RECORD_KEYS)

    def column(self, name: str) -> np.ndarray:
        """Field ``name`` of every case as a numpy array (float for numbers, NaN kept; bool;
        object for text): ``result.column("R")`` is ``result.R``."""
        if name not in _ARRAY_FIELDS:
            raise AttributeError(f"BenchResult has no column {name!r}; known: {', '.join(sorted(_ARRAY_FIELDS))}")
        values = [getattr(c, name) for c in self.cases]
        kind = _ARRAY_FIELDS[name]
        return np.array(values, dtype=kind) if kind is not object else np.array(values, dtype=object)

    def __getattr__(self, name):
        # the case fields as arrays over the cases (result.R, result.verdict, result.speed_rpm)
        if name.startswith("_") or name not in _ARRAY_FIELDS:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        return self.column(name)

    def to_csv_text(self) -> str:
        """The records as CSV (empty field for a missing value)."""
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(RECORD_KEYS), lineterminator="\n")
        writer.writeheader()
        for rec in self.to_records():
            writer.writerow({k: ("" if v is None else v) for k, v in rec.items()})
        return buf.getvalue()

    def to_json_text(self) -> str:
        return json.dumps(self.to_records(), indent=2)

    def write_csv(self, path):
        """Write :meth:`to_csv_text` to ``path`` atomically."""
        from judderlab.atomic import write_text_atomic

        write_text_atomic(path, self.to_csv_text())

    def write(self, out, *, run_info: dict | None = None, inputs=(), overwrite: bool = False,
              worker=None) -> list:
        """Write the run folder ``out`` that ``judderlab report`` reads (what ``judderlab bench
        --out DIR`` writes), built beside it and committed whole (:func:`judderlab.atomic.output_directory`):

        * ``bench_cases.csv`` and ``bench_cases.json`` - one record per case;
        * ``traces/NN_<material>_<condition>_<speed>rpm.csv`` - the engagement R was measured on;
        * ``plots/r_factor.png`` (thesis Figs. 63/71) and ``plots/engagement_NN_....png`` (Fig. 51);
        * ``run.json`` - ``run_info`` (default: :func:`bench_run_info` of the cases' materials).

        ``inputs`` are files that must not lie inside ``out``; an existing run folder is
        replaced only with ``overwrite``. ``worker`` (a :class:`judderlab._figure.PlotWorker`,
        started before the run) draws the plots while the tables and traces are written;
        without it they are drawn here. Returns the paths written, inside ``out``.
        """
        from pathlib import Path

        from judderlab.atomic import output_directory, write_text_atomic

        out = Path(out)
        if run_info is None:
            from judderlab.units import RPM

            fixed = None if self.escalation is not None or not self.cases else float(self.cases[0].damping)
            run_info = bench_run_info(list(dict.fromkeys(c.material for c in self.cases)),
                                      speeds=sorted({c.speed_rpm * RPM for c in self.cases}), damping=fixed,
                                      estimator=self.metadata.get("estimator", "fit"))
        with output_directory(out, overwrite=overwrite, inputs=inputs, field="out") as stage:
            written = self._write_files(stage, worker)
            written.append(write_text_atomic(stage / "run.json", json.dumps(run_info, indent=2) + "\n", field="out"))
            written = [out / Path(p).relative_to(stage) for p in written]
        return written

    def _write_files(self, folder, worker=None) -> list:
        """The case tables, traces and plots of :meth:`write` into ``folder``; the plots by
        ``worker`` (drawn here without one), handed to it first. On any failure the worker
        is ended before the error leaves, so that it writes nothing into ``folder`` after."""
        from pathlib import Path

        from judderlab._figure import PlotJob, drawing
        from judderlab.atomic import write_text_atomic
        from judderlab.bench.plots import engagement_figure, r_factor_figure

        tables = [(folder / "bench_cases.csv", self.to_csv_text), (folder / "bench_cases.json",
                                                                    lambda: self.to_json_text() + "\n")]
        jobs = [PlotJob(r_factor_figure, (list(self.cases),), folder / "plots" / "r_factor.png")]
        traces = []
        for i, case in enumerate(self.cases):
            stem = case_file_stem(i, case)
            if self.traces and self.traces[i] is not None:
                traces.append((folder / "traces" / f"{stem}.csv", self.traces[i].to_csv_text))
                jobs.append(PlotJob(engagement_figure, (self.traces[i], case),
                                    folder / "plots" / f"engagement_{stem}.png"))
        (folder / "plots").mkdir(parents=True, exist_ok=True)
        with drawing(jobs, worker) as plots:
            written = [write_text_atomic(path, text(), field="out") for path, text in tables + traces]
            pngs = plots.finish()
        # in the order of the tables, the R-factor plot, then each case's trace and plot
        order = written[:2] + pngs[:1] + [p for pair in zip(written[2:], pngs[1:]) for p in pair]
        return [Path(p) for p in order]

    def plot_r_factor(self, ax=None):
        """R per material and condition with the 0.10 N*m*s/rad line (thesis Figs. 63/71)."""
        from judderlab.bench.plots import plot_r_factor

        return plot_r_factor(self, ax=ax)

    def plot_engagement(self, i: int = 0, axes=None):
        """Bar angle and speed of case i, coupled then free (thesis Fig. 51)."""
        from judderlab.bench.plots import plot_engagement

        trace = self.traces[i] if self.traces else None
        if trace is None:
            raise ValueError(f"no trace kept for case {i}; run with traces=True")
        return plot_engagement(trace, axes=axes, case=self.cases[i])


def case_file_stem(index: int, case) -> str:
    """File-name stem of case ``index``: NN_<material>_<condition>_<speed>rpm (safe characters)."""
    raw = f"{index + 1:02d}_{case.material}_{case.condition}_{case.speed_rpm:g}rpm"
    return re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9._-]+", "_", raw)).strip("_")[:120]


def bench_run_info(materials, *, material_files=(), laws=(), conditions=(), speeds=(), damping=None,
                   estimator="fit", command_line="") -> dict:
    """The ``run.json`` of a bench run folder: the judderlab version and the inputs that made
    the results (material files with SHA-256); ``"command": "judderlab bench"`` is how the
    report recognises the folder.

    materials : names of the materials run; material_files : their files (paths);
    laws : the law texts run besides; conditions : the conditions selected (empty: all);
    speeds : motor speeds [rad/s]; damping : the fixed machine damping [N*m*s/rad], None
    when escalated; estimator : ``"fit"`` or ``"log-decrement"``; command_line : the call.
    """
    from judderlab import __version__
    from judderlab.provenance import sha256_of

    files = [{"path": str(p), "sha256": sha256_of(p)} for p in material_files]
    info = {
        "judderlab": __version__,
        "command": "judderlab bench",  # the report recognises the run directory by this
        "command_line": command_line or "judderlab bench",
        "material_files": files,
        "materials": list(materials),
        "laws": list(laws),
        "conditions": list(conditions or []),
        "speeds_rad_s": [float(w) for w in speeds],
        "damping_Nms": damping,
        "escalated": damping is None,
        "estimator": estimator,
    }
    if not material_files and materials:
        info["note"] = "shipped thesis materials (judderlab.friction.data)"
    return info
