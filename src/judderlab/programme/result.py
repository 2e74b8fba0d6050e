"""Results of a bench programme: per-engagement arrays, per-stage statistics, files."""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field, replace

import numpy as np

from judderlab.provenance import plain as _plain
from judderlab.units import RAD_S_TO_RPM

__all__ = ["ENGAGEMENT_KEYS", "STAGE_KEYS", "SUMMARY_KEYS", "EngagementCsvWriter", "ProgrammeResult", "StageSummary",
           "bench_columns_used", "engagement_columns", "stage_statistics", "wilson_interval"]

R_THRESHOLD = 0.10  # [N*m*s/rad] thesis §5.2 (judderlab.bench.r_factor.R_THRESHOLD)
R_MARGINAL = 0.05   # [N*m*s/rad] lower end of the vehicle-driveline damping range (judderlab.bench.r_factor)

STAGE_KEYS = (
    "stage", "speed_rpm", "target_degC", "engagements", "warmup_engagements", "judder_prone", "share_judder_prone",
    "share_judder_prone_low95", "share_judder_prone_high95", "share_marginal", "not_measurable", "R_median_Nms",
    "R_p25_Nms", "R_p75_Nms", "R_p05_Nms", "R_p95_Nms", "R_std_Nms", "R_lin_median_Nms", "plate_median_degC",
    "plate_min_degC", "plate_max_degC", "flywheel_median_degC", "energy_median_J", "after_cooling_share",
    "clamped", "conditions", "start_h", "end_h", "wait_h",
)


def wilson_interval(k: int, n: int, z: float = 1.959964):
    """Wilson score interval of a binomial share k/n (95 % by default); (nan, nan) for n = 0."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    # the interval contains p exactly (at k = 0 or k = n round-off could put an end a hair
    # on the wrong side of it)
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


@dataclass(frozen=True)
class StageSummary:
    """Distribution of R over one stage's engagements.

    Shares are over the stage's measured engagements: judder-prone = the bench's verdict
    (R >= 0.10 N*m*s/rad, or not measurable beyond the design limit), with its 95 % Wilson
    interval (the probability of judder at that stage); marginal = 0.05 <= R < 0.10.
    R quantiles over the measurable engagements [N*m*s/rad]; temperatures [degC] at the
    engagements' start; times on the programme clock [h].
    """

    stage: str
    speed_rpm: float
    target_degC: float
    engagements: int
    warmup_engagements: int
    judder_prone: int
    share_judder_prone: float
    share_judder_prone_low95: float
    share_judder_prone_high95: float
    share_marginal: float
    not_measurable: int
    R_median_Nms: float
    R_p25_Nms: float
    R_p75_Nms: float
    R_p05_Nms: float
    R_p95_Nms: float
    R_std_Nms: float
    R_lin_median_Nms: float
    plate_median_degC: float
    plate_min_degC: float
    plate_max_degC: float
    flywheel_median_degC: float
    energy_median_J: float
    after_cooling_share: float
    clamped: int
    conditions: str
    start_h: float
    end_h: float
    wait_h: float

    def to_record(self) -> dict:
        return {k: _plain(getattr(self, k)) for k in STAGE_KEYS}




def stage_statistics(R, verdict, *, R_lin=None, plate=None, flywheel=None, energy=None, after_cooling=None,
                     clamped=None, labels=None, label_counts=None):
    """Summary numbers of one stage (see :class:`StageSummary`); arrays over its engagements.

    ``labels``: each engagement's condition label, or ``label_counts``: how many
    engagements have each label (the same ``conditions`` text, without an array of strings)."""
    R = np.asarray(R, dtype=float)
    verdict = np.asarray(verdict)
    n = R.size
    ok = np.isfinite(R)
    prone = int(np.sum(verdict == 1))
    q = np.percentile(R[ok], [5, 25, 50, 75, 95]) if ok.any() else np.full(5, np.nan)
    lo, hi = wilson_interval(prone, n)

    def med(x):
        return float(np.median(x)) if x is not None and np.size(x) else math.nan

    counts = {}
    if labels is not None:
        names, c = np.unique(np.asarray(labels), return_counts=True)
        counts = dict(zip(names.tolist(), c.tolist()))
    elif label_counts is not None:  # in the name order np.unique gives, a name's counts summed
        for name, k in sorted((str(name), int(k)) for name, k in label_counts.items() if k):
            counts[name] = counts.get(name, 0) + k
    return dict(
        engagements=n, judder_prone=prone, share_judder_prone=prone / n if n else math.nan,
        share_judder_prone_low95=lo, share_judder_prone_high95=hi,
        share_marginal=float(np.mean((R >= R_MARGINAL) & (R < R_THRESHOLD))) if n else math.nan,
        not_measurable=int(np.sum(~ok)), R_median_Nms=float(q[2]), R_p25_Nms=float(q[1]), R_p75_Nms=float(q[3]),
        R_p05_Nms=float(q[0]), R_p95_Nms=float(q[4]), R_std_Nms=float(np.std(R[ok])) if ok.any() else math.nan,
        R_lin_median_Nms=med(R_lin), plate_median_degC=med(plate),
        plate_min_degC=float(np.min(plate)) if plate is not None and n else math.nan,
        plate_max_degC=float(np.max(plate)) if plate is not None and n else math.nan,
        flywheel_median_degC=med(flywheel), energy_median_J=med(energy),
        after_cooling_share=float(np.mean(after_cooling)) if after_cooling is not None and n else math.nan,
        clamped=int(np.sum(clamped)) if clamped is not None else 0,
        conditions="; ".join(f"{k} x{v}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1])),
    )


@dataclass
class ProgrammeResult:
    """Result of :func:`judderlab.programme.run_programme`.

    Attributes
    ----------
    stages : list of StageSummary
    engagements : dict of ndarray
        one entry per engagement, time order: ``stage`` (index), ``speed_rpm``,
        ``time_h`` (programme clock at its start), ``plate_degC``, ``flywheel_degC``
        (temperatures at its start), ``peak_degC`` (highest plate temperature so far),
        ``after_cooling`` (an after-cooling law applied), ``clamped`` (the map was asked
        outside its range), ``condition`` (label: "60C", "60C..150C",
        "after-cooling-250C"), ``mu_op`` (mu at v_op), ``dmu_dv_s_m`` (gradient at v_op),
        ``energy_J``, ``R_Nms``, ``R_lin_Nms``, ``R_logdec_Nms``, ``verdict`` (1
        judder-prone, 0 low sensitivity, -1 not measurable), ``converged``, ``level``,
        ``damping_Nms``.
    metadata : dict
        version, inputs (material, programme, seed, thermal and facing parameters,
        scatter), chunking and backend, wall times [s].
    """

    material: str
    programme: object
    stages: list
    engagements: dict
    metadata: dict = field(default_factory=dict)

    def __len__(self):
        return int(self.engagements["R_Nms"].size)

    @classmethod
    def build(cls, *, material, programme, schedule, labels, label_table, clamped, mu0, gradient, laws, v_op,
              bench, metadata, keep=None):
        """The result from the programme's arrays (run_programme). ``keep``: the engagement
        columns to hold (default all; the stage statistics are computed either way from
        :data:`SUMMARY_KEYS`, which are always kept); ``bench`` may then lack the others."""
        # the schedule's arrays are the programme's own (run_programme keeps no other use of
        # them): turned into the columns in place, no second copy of a long programme. With
        # keep, only the columns held are made (run_programme may have dropped the inputs of
        # the others: the schedule's time and peak, v_op, mu0 and gradient)
        held = set(ENGAGEMENT_KEYS) if keep is None else set(keep) | set(SUMMARY_KEYS)
        eng = {}
        for key in ENGAGEMENT_KEYS:
            if key not in held:
                continue
            if key == "speed_rpm":
                rpm = schedule.speed
                rpm *= RAD_S_TO_RPM
                np.round(rpm, 9, out=rpm)
                eng[key] = rpm
            elif key == "time_h":
                time_h = schedule.time
                time_h /= 3600.0
                eng[key] = time_h
            elif key == "mu_op":
                if laws is None:
                    mu_op = mu0  # mu0 + gradient * v_op, in run_programme's array (used no more)
                    mu_op += gradient * v_op
                else:
                    mu_op = np.array([float(law.mu(v)) for law, v in zip(laws, v_op.tolist())])
                eng[key] = mu_op
            elif key == "dmu_dv_s_m":
                eng[key] = gradient if laws is None else np.array([float(law.dmu_dv(v))
                                                                    for law, v in zip(laws, v_op.tolist())])
            elif key == "condition":
                eng[key] = np.asarray(label_table, dtype=object)[labels]
            elif key == "after_cooling":
                eng[key] = schedule.applies >= 0
            elif key == "clamped":
                eng[key] = clamped
            elif key in _BENCH_COLUMNS:
                if _BENCH_COLUMNS[key] in bench:
                    eng[key] = bench[_BENCH_COLUMNS[key]]
            else:
                eng[key] = getattr(schedule, _SCHEDULE_COLUMNS[key])
        cond = eng["condition"]
        stages = []
        # a stage's engagements are consecutive (the programme's time order): its columns are
        # slices, and its conditions are counted on the label indices (no sort of strings)
        bounds = np.searchsorted(schedule.stage, np.arange(len(programme.stages) + 1), side="left")
        contiguous = bool(np.all(np.diff(schedule.stage) >= 0)) if len(schedule.stage) else True
        for s, stage in enumerate(programme.stages):
            if contiguous:
                sel = slice(int(bounds[s]), int(bounds[s + 1]))
                hist = np.bincount(labels[sel].astype(np.intp), minlength=len(label_table))
                names = {}
                for name, k in zip(label_table, hist.tolist()):
                    names[name] = names.get(name, 0) + k
                by_label = dict(labels=None, label_counts=names)
            else:  # pragma: no cover - plan_programme writes the stages in order
                sel = schedule.stage == s
                by_label = dict(labels=cond[sel])
            st = stage_statistics(eng["R_Nms"][sel], eng["verdict"][sel], R_lin=eng["R_lin_Nms"][sel],
                                  plate=eng["plate_degC"][sel], flywheel=eng["flywheel_degC"][sel],
                                  energy=eng["energy_J"][sel], after_cooling=eng["after_cooling"][sel],
                                  clamped=clamped[sel], **by_label)
            stages.append(StageSummary(stage=stage.name, speed_rpm=stage.speed_rpm, target_degC=stage.temperature,
                                       warmup_engagements=schedule.warmups[s], start_h=schedule.start[s] / 3600.0,
                                       end_h=schedule.end[s] / 3600.0, wait_h=schedule.wait[s] / 3600.0, **st))
        metadata = dict(metadata)
        metadata["programme_hours"] = schedule.end[-1] / 3600.0 if schedule.end else 0.0
        return cls(material=material.name, programme=programme, stages=stages, engagements=eng, metadata=metadata)

    # --- views ---------------------------------------------------------------------------
    def stage_records(self) -> list[dict]:
        """One flat dict per stage (keys: STAGE_KEYS; NaN as None)."""
        return [s.to_record() for s in self.stages]

    def share_judder_prone(self) -> np.ndarray:
        """Share of judder-prone engagements per stage. [-]"""
        return np.array([s.share_judder_prone for s in self.stages])

    def to_frame(self):
        """The per-engagement table as a pandas DataFrame: one row per engagement, the
        columns of :attr:`engagements` (units in the names, ``R_Nms``); ``df.attrs["units"]``
        the unit of each column. The per-stage summary is :meth:`stages_frame`."""
        import pandas as pd

        from judderlab.frame import units_of

        frame = pd.DataFrame(self.engagements)
        frame.attrs["units"] = {**units_of(frame.columns), "time_h": "h", "peak_degC": "degC"}
        return frame

    def stages_frame(self):
        """The stage summaries as a pandas DataFrame: one row per stage, columns STAGE_KEYS,
        ``df.attrs["units"]`` the unit of each (the ``programme --xlsx`` sheet)."""
        from judderlab.frame import records_frame

        return records_frame(self.stage_records(), STAGE_KEYS)

    def __getattr__(self, name):
        # the per-engagement columns as arrays, also without their unit suffix (result.R, result.verdict)
        if name.startswith("_"):
            raise AttributeError(name)
        eng = self.__dict__.get("engagements") or {}
        for key in (name, f"{name}_Nms"):
            if key in eng:
                return np.asarray(eng[key])
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def plot(self, axes=None):
        """R and P(judder) per stage (:func:`judderlab.programme.plots.plot_stages`)."""
        from judderlab.programme.plots import plot_stages

        return plot_stages(self, axes)

    def plot_history(self, axes=None):
        """Temperatures and R along the programme (:func:`judderlab.programme.plots.plot_history`)."""
        from judderlab.programme.plots import plot_history

        return plot_history(self, axes)

    def summary(self) -> dict:
        """JSON-ready: metadata and the stage records."""
        return {"metadata": _json_ready(self.metadata), "stages": self.stage_records()}

    def engagement_csv_text(self) -> str:
        """All engagements as CSV (header line with units in the column names)."""
        buf = io.StringIO()
        self.write_engagement_csv(buf)
        return buf.getvalue()

    def write_engagement_csv(self, fh, block: int = 8192) -> None:
        """:meth:`engagement_csv_text` written to the text file ``fh`` ``block`` rows at a
        time (a programme of 10^6 engagements never holds its CSV text or one Python
        object per value in memory)."""
        writer = EngagementCsvWriter(fh, [s.stage for s in self.stages])
        e = self.engagements
        n = len(next(iter(e.values()))) if e else 0
        for a in range(0, n, block):
            writer.write({k: v[a:a + block] for k, v in e.items()})

    def stage_csv_text(self) -> str:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(STAGE_KEYS), lineterminator="\n")
        w.writeheader()
        for r in self.stage_records():
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
        return buf.getvalue()

    def write(self, out, *, inputs=(), plots: bool = True, engagements_csv=None, worker=None) -> list:
        """Write ``stages.csv``, ``stages.json``, ``engagements.csv``, ``run.json`` and
        ``plots/stages.png``, ``plots/history.png`` to ``out`` (atomically; an output path
        that is an input is refused). ``engagements_csv``: a file of the same filesystem
        that already holds engagements.csv (streamed chunk by chunk during the run,
        :class:`EngagementCsvWriter`), moved into ``out``; else it is written from
        :attr:`engagements`, which must then hold every column. ``worker`` (a
        :class:`judderlab._figure.PlotWorker`, started before the run) draws the plots
        while the tables are written; without it they are drawn here."""
        from pathlib import Path

        from judderlab.atomic import write_atomic, write_text_atomic
        from judderlab.errors import ModelError

        out = Path(out)
        files = {
            "stages.csv": self.stage_csv_text(),
            "stages.json": json.dumps(self.stage_records(), indent=2) + "\n",
            "engagements.csv": None,  # streamed to the file below (write_engagement_csv)
            "run.json": json.dumps(_json_ready(self.metadata), indent=2) + "\n",
        }
        resolved = set()
        for p in inputs:
            try:
                resolved.add(Path(p).resolve())
            except OSError:
                pass
        for name in files:
            if (out / name).resolve() in resolved:
                raise ModelError(f"{out / name} is an input file; judderlab never overwrites an input", field="out")
        def engagements(tmp):
            with open(tmp, "w", encoding="utf-8", newline="") as fh:
                self.write_engagement_csv(fh)

        if engagements_csv is None and set(self.engagements) != set(ENGAGEMENT_KEYS):
            raise ValueError("this result keeps a part of the engagement columns: pass the streamed engagements_csv")

        def place(name, text):
            if text is not None:
                return write_text_atomic(out / name, text)
            if engagements_csv is not None:
                import os

                os.replace(engagements_csv, out / name)
                return out / name
            return write_atomic(out / name, engagements)

        from judderlab._figure import PlotJob, drawing
        from judderlab.programme.plots import HISTORY_KEYS, history_figure, stages_figure

        jobs = []
        if plots:  # the worker gets the stages and the columns the plots draw, not the whole table
            slim = replace(self, engagements={k: self.engagements[k] for k in HISTORY_KEYS})
            jobs = [PlotJob(stages_figure, (slim,), out / "plots" / "stages.png"),
                    PlotJob(history_figure, (slim,), out / "plots" / "history.png")]
        with drawing(jobs, worker) as plotter:
            written = [place(name, text) for name, text in files.items()]
            return written + (plotter.finish() if plots else [])


#: The engagement columns, in order (:attr:`ProgrammeResult.engagements`, engagements.csv).
ENGAGEMENT_KEYS = (
    "stage", "speed_rpm", "time_h", "plate_degC", "flywheel_degC", "peak_degC", "after_cooling", "clamped",
    "condition", "mu_op", "dmu_dv_s_m", "energy_J", "R_Nms", "R_lin_Nms", "R_logdec_Nms", "verdict", "converged",
    "level", "damping_Nms",
)
#: The columns the stage statistics and the plots are made of (always kept).
SUMMARY_KEYS = ("stage", "plate_degC", "flywheel_degC", "after_cooling", "clamped", "condition", "energy_J",
                "R_Nms", "R_lin_Nms", "verdict")
#: The schedule's arrays (judderlab.programme.schedule.Schedule) per engagement column taken as they are.
_SCHEDULE_COLUMNS = {"stage": "stage", "plate_degC": "plate", "flywheel_degC": "flywheel", "peak_degC": "peak",
                     "energy_J": "energy"}
#: The bench's columns (run_bench_columns) per engagement column.
_BENCH_COLUMNS = {"R_Nms": "R", "R_lin_Nms": "R_lin", "R_logdec_Nms": "R_logdec", "verdict": "verdict",
                  "converged": "converged", "level": "level", "damping_Nms": "damping"}


def bench_columns_used(keep=None) -> set:
    """The bench's columns (run_bench_columns keys) that the engagement columns ``keep``
    (default all) are made of."""
    return {v for k, v in _BENCH_COLUMNS.items() if keep is None or k in keep}


class EngagementCsvWriter:
    """engagements.csv written a block of engagements at a time: the header line, then
    :meth:`write` of consecutive engagements' columns (all of :data:`ENGAGEMENT_KEYS`)."""

    def __init__(self, fh, stage_names):
        self._writer = csv.writer(fh, lineterminator="\n")
        self._stages = list(stage_names)
        self._writer.writerow(ENGAGEMENT_KEYS)

    def write(self, columns: dict) -> None:
        """The rows of consecutive engagements' ``columns``: the stage by its name, the other
        cells by :func:`judderlab._csvrows.cells` (flags 1/0, numbers by ``repr`` or empty
        where not finite, labels as they are), column by column, then written by :mod:`csv`."""
        from judderlab._csvrows import cells

        table = [np.asarray(self._stages, dtype=object)[np.asarray(columns[c])].tolist() if c == "stage"
                 else cells(columns[c]) for c in ENGAGEMENT_KEYS]
        self._writer.writerows(zip(*table))


def engagement_columns(*, speed, time, plate, flywheel, peak, applies, stage, energy, labels, label_table, clamped,
                       mu0, gradient, laws, v_op, bench) -> dict:
    """The engagement columns of consecutive engagements (a chunk) from the programme's
    arrays of them, as :meth:`ProgrammeResult.build` makes them for the whole programme
    (the same operations, element by element; new arrays, the inputs are left as they are)."""
    rpm = np.round(speed * RAD_S_TO_RPM, 9)
    if laws is None:
        mu_op = mu0 + gradient * v_op
        slope = gradient
    else:
        mu_op = np.array([float(law.mu(v)) for law, v in zip(laws, v_op.tolist())])
        slope = np.array([float(law.dmu_dv(v)) for law, v in zip(laws, v_op.tolist())])
    eng = {
        "stage": stage, "speed_rpm": rpm, "time_h": time / 3600.0, "plate_degC": plate, "flywheel_degC": flywheel,
        "peak_degC": peak, "after_cooling": applies >= 0, "clamped": clamped,
        "condition": np.asarray(label_table, dtype=object)[labels], "mu_op": mu_op, "dmu_dv_s_m": slope,
        "energy_J": energy,
    }
    eng.update({name: bench[key] for name, key in _BENCH_COLUMNS.items()})
    return eng


def _json_ready(value):
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    return _plain(value)
