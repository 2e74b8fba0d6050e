"""A rated recording: one row per launch, the campaign summary, files written by ``rate --out``.

:func:`rate_record` = detection (:mod:`judderlab.launches.detect`) + per-launch analysis
(:mod:`judderlab.launches.analysis`) of one :class:`judderlab.io.Record`;
:func:`rate_recording` reads the file first. The result, :class:`RatedRecording`, keeps
the record (for the trace plot) and gives the rows as dicts, CSV and JSON, the summary,
and the plots (:mod:`judderlab.launches.plots`).

:func:`write_outputs` (``judderlab rate --out DIR``) writes, atomically, never over an
input:

* ``launches.csv`` - one row per launch of every recording (``file`` first);
* ``launches.json`` - ``judderlab`` version, command, settings, the inputs with SHA-256,
  per recording its gear ratio, gaps and summary, and the launch rows;
* ``plots/amplitude_vs_temperature.png`` - peak-to-peak against face temperature, all
  launches, Table 2 verdict bands;
* ``plots/worst_launch_<stem>.png`` - per recording, the trace of its worst rated launch
  with the slip window and the band-passed acceleration.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from os import PathLike, fspath
from pathlib import Path

from judderlab.errors import InputFileError
from judderlab.io.record import Record
from judderlab.launches.analysis import AnalysisSettings, LaunchResult, analyse_launches
from judderlab.launches.detect import Detection, detect_launches
from judderlab.provenance import sha256_of

__all__ = ["JSON_KEYS", "RatedRecording", "rate_record", "rate_recording", "write_outputs"]

JSON_KEYS = ("file", "number", "t_start_s", "t_lockup_s", "slip_time_s", "accel_p2p_ms2",
             "accel_p2p_median_ms2", "frequency_hz", "band_hz", "static_accel_ms2", "rating_window_s",
             "judder_window_s",
             "window_rule", "rating_note", "rating_index", "verdict", "noticed_by", "housing_temp_c",
             "face_temp_c", "after_cooling", "pause_s", "complete", "rated", "kind", "problem")
"""Keys of one launch record (``--json``, ``launches.json``) in order; ``launches.csv`` columns."""


@dataclass(frozen=True, eq=False)
class RatedRecording:
    """The launches of one recording, rated.

    Attributes
    ----------
    file : str
    launches : tuple of LaunchResult
    detection : Detection
    settings : AnalysisSettings
    record : Record
        the channels analysed (kept for plots; not serialised).
    metadata : dict
        the reader's metadata (format, native channel names, units, ...).
    """

    file: str
    launches: tuple[LaunchResult, ...]
    detection: Detection
    settings: AnalysisSettings
    record: Record = field(repr=False)
    metadata: dict = field(default_factory=dict, repr=False)

    def to_records(self) -> list[dict]:
        """One dict per launch with :data:`JSON_KEYS`."""
        rows = []
        for launch in self.launches:
            row = {"file": self.file, **launch.to_record()}
            rows.append({k: row[k] for k in JSON_KEYS})
        return rows

    def to_frame(self):
        """The launch rows as a pandas DataFrame: columns :data:`JSON_KEYS` (units in the
        names), ``df.attrs["units"]`` the unit of each (:func:`judderlab.frame.records_frame`)."""
        from judderlab.frame import records_frame

        return records_frame(self.to_records(), JSON_KEYS)

    def column(self, name: str):
        """Field ``name`` of every launch as a numpy array (``rated.verdict``, ``rated.accel_p2p_ms2``)."""
        from judderlab.frame import column

        return column(self.to_records(), name, JSON_KEYS)

    def __getattr__(self, name):
        # the launch fields as arrays (rated.accel_p2p_ms2, rated.verdict)
        if name.startswith("_") or name not in JSON_KEYS:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        return self.column(name)

    def worst(self) -> LaunchResult | None:
        """The rated launch with the largest peak-to-peak (None if none is rated)."""
        rated = [x for x in self.launches if x.rated]
        return max(rated, key=lambda x: x.accel_p2p_ms2) if rated else None

    def summary(self) -> dict:
        """Counts, verdicts, the worst launch, gear ratio, problems."""
        verdicts: dict[str, int] = {}
        for x in self.launches:
            verdicts[x.verdict] = verdicts.get(x.verdict, 0) + 1
        worst = self.worst()
        return {
            "file": self.file,
            "launches": len(self.launches),
            "complete": sum(x.complete for x in self.launches),
            "rated": sum(x.rated for x in self.launches),
            "verdicts": verdicts,
            "worst_launch": None if worst is None else worst.number,
            "worst_p2p_ms2": None if worst is None else worst.accel_p2p_ms2,
            "worst_verdict": None if worst is None else worst.verdict,
            "after_cooling_launches": [x.number for x in self.launches if x.after_cooling],
            "gear_ratio": self.detection.gear_ratio,
            "gear_ratio_source": self.detection.gear_ratio_source,
            "sample_rate_hz": self.detection.sample_rate_hz,
            "gaps": [list(g) for g in self.detection.gaps],
            "problems": [f"launch {x.number}: {x.problem}" for x in self.launches if x.problem],
        }

    def plot_amplitude_temperature(self, ax=None):
        from judderlab.launches.plots import plot_amplitude_temperature

        return plot_amplitude_temperature([self], ax=ax)

    def plot_launch(self, number: int | None = None, ax=None):
        """Trace of launch ``number`` (default: the worst rated launch)."""
        from judderlab.launches.plots import plot_launch_trace

        if number is None:
            worst = self.worst()
            if worst is None:
                raise ValueError("no rated launch to plot")
            number = worst.number
        return plot_launch_trace(self, number, ax=ax)


def rate_record(record: Record, *, file: str = "<record>", gear_ratio: float | None = None,
                settings: AnalysisSettings | None = None, metadata: dict | None = None,
                **detect_options) -> RatedRecording:
    """Detect and rate the launches of a record (see the module docstring)."""
    missing = [c for c in ("engine_speed", "gearbox_speed") if getattr(record, c) is None]
    if missing:
        raise InputFileError("channel needed to find launches is missing", file=file, channel=missing[0])
    settings = settings or AnalysisSettings()
    detection = detect_launches(record, gear_ratio=gear_ratio, file=file, **detect_options)
    launches = analyse_launches(record, detection, settings)
    return RatedRecording(file=file, launches=tuple(launches), detection=detection, settings=settings,
                          record=record, metadata=dict(metadata or {}))


def rate_recording(path: str | PathLike[str], channel_map: dict[str, str] | None = None,
                   units: dict[str, str] | None = None, *, gear_ratio: float | None = None,
                   settings: AnalysisSettings | None = None, **detect_options) -> RatedRecording:
    """Read a CSV/TDMS/MDF4 launch recording and rate its launches."""
    from judderlab.launches.channels import read_launch_record

    record, meta = read_launch_record(path, channel_map, units)
    return rate_record(record, file=fspath(path), gear_ratio=gear_ratio, settings=settings,
                       metadata=meta, **detect_options)


def _csv_value(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else repr(value)
    if isinstance(value, (list, tuple)):
        return " ".join(_csv_value(v) for v in value)
    return str(value)


def rows_to_csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(JSON_KEYS)
    for row in rows:
        writer.writerow([_csv_value(row[k]) for k in JSON_KEYS])
    return buffer.getvalue()




def _same(a: Path, b: Path) -> bool:
    import os

    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def _stem(text: str) -> str:
    import re

    return re.sub(r"[^A-Za-z0-9._-]+", "_", Path(text).stem).strip("_")[:80] or "record"


def write_outputs(rated: list[RatedRecording], out: str | PathLike[str], *, inputs=(), command: str = "",
                  extra_inputs: dict | None = None, worker=None) -> list[Path]:
    """Write ``launches.csv``, ``launches.json`` and the plots to ``out`` (see the module docstring).

    ``worker`` (a :class:`judderlab._figure.PlotWorker`, started before the recordings were
    rated) draws the plots while the tables are written; without it they are drawn here.
    On any failure the worker is ended before the error leaves, so that it writes nothing
    into ``out`` after.

    Raises
    ------
    InputFileError
        when ``out`` is a file or an output path is one of the inputs.
    """
    from judderlab import __version__
    from judderlab._figure import PlotJob, drawing
    from judderlab.atomic import write_text_atomic
    from judderlab.launches.plots import amplitude_temperature_figure, launch_trace_figure, plot_view

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputFileError("--out exists and is not a directory", file=fspath(out))
    stems = []
    for r in rated:
        stem = _stem(r.file)
        while stem in stems:
            stem += "_"
        stems.append(stem)
    plan = [out / "launches.csv", out / "launches.json", out / "plots" / "amplitude_vs_temperature.png"]
    plan += [out / "plots" / f"worst_launch_{s}.png" for r, s in zip(rated, stems) if r.worst() is not None]
    input_paths = [Path(p) for p in inputs] + [Path(r.file) for r in rated]
    for path in plan:
        for p in input_paths:
            if _same(path, p):
                raise InputFileError("is an input file; judderlab never overwrites an input", file=fspath(path))
    rows = [row for r in rated for row in r.to_records()]
    first = rated[0].settings if rated else AnalysisSettings()
    info = {
        "judderlab": __version__,
        "command": command or "judderlab rate",
        "settings": {"calibration": first.calibration, "cooling_pause_s": first.cooling_pause_s,
                     "cooling_drop_k": first.cooling_drop_k, "search_hz": list(first.search_hz),
                     "mode_hz": first.mode_hz, "band_hz": None if first.band_hz is None else list(first.band_hz),
                     "detection": rated[0].detection.settings if rated else {}},
        "inputs": [{"path": r.file, "sha256": sha256_of(r.file) if Path(r.file).exists() else None,
                    "format": r.metadata.get("format"), "channels": r.metadata.get("channels"),
                    "units": r.metadata.get("units")} for r in rated],
        "recordings": [r.summary() for r in rated],
        "launches": rows,
    }
    if extra_inputs:
        info["inputs_other"] = extra_inputs
    # the plots get the launches and, of each record, the samples its worst launch's trace draws
    jobs = [PlotJob(amplitude_temperature_figure, ([plot_view(r) for r in rated],), plan[2])]
    for r, stem in zip(rated, stems):
        worst = r.worst()
        if worst is not None:
            jobs.append(PlotJob(launch_trace_figure, (plot_view(r, worst.number), worst.number),
                                out / "plots" / f"worst_launch_{stem}.png"))
    with drawing(jobs, worker) as plotter:
        write_text_atomic(plan[0], rows_to_csv(rows))
        write_text_atomic(plan[1], json.dumps(info, indent=2, default=_json_default) + "\n")
        return plan[:2] + plotter.finish()


def _json_default(value):
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON-serialisable")
