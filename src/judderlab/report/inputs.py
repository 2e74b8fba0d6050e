"""Classify and load the report's inputs.

What the report accepts (by what the path is, then by its content):

* a **directory** saved by a judderlab command (its ``run.json`` names the command, or
  it holds ``bench_cases.json``): ``judderlab bench --out DIR`` -> the bench records,
  the time traces and the run's own inputs (``run.json``); other run directories are
  read by the loader registered for their command in :data:`RUN_LOADERS`;
* a **material file** (``.toml`` with ``[conditions]``): benched by the report; when it
  was written by ``judderlab identify`` (a ``[provenance]`` table with the fit), also
  the identification: laws with their 95 % intervals and the mu(v) plot saved beside it;
* a **rating directory** (``judderlab rate --out DIR``: launches.json and plots/);
* a **map directory** (``judderlab map --out DIR``: map.json and map.png);
* a **dynamometer record** (``.csv``, ``.tdms``, ``.mf4``, ``.mat``): identified by the report
  (one material per record), then benched.

Anything else is a :class:`~judderlab.errors.InputFileError` naming the file and what
was expected (the CLI exits with status 2).
"""

from __future__ import annotations

import json
from pathlib import Path

from judderlab.errors import InputFileError, JudderlabError
from judderlab.inputfile import check_input_file, read_input_text
from judderlab.provenance import sha256_of
from judderlab.report.loaders import FILE_LOADERS, RUN_LOADERS, is_map_dir, is_rate_dir, named_file  # noqa: F401

__all__ = ["RECORD_SUFFIXES", "RUN_LOADERS", "classify", "load_bench_dir", "read_trace_csv", "sha256_of"]

RECORD_SUFFIXES = (".csv", ".tdms", ".mf4", ".mdf", ".mat")



def _run_command(path: Path) -> str | None:
    info = path / "run.json"
    if not info.is_file():
        return None
    try:
        data = json.loads(read_input_text(info, "run", kind="json"))
    except (ValueError, RecursionError) as exc:
        raise InputFileError(f"not a readable run.json: {exc}", file=info) from None
    command = data.get("command") if isinstance(data, dict) else None
    return command if isinstance(command, str) else None


def classify(path) -> str:
    """What an input is: ``"bench-dir"``, ``"run-dir:<command>"``, ``"material"``,
    ``"identified-material"``, ``"record"``, or a kind from :data:`FILE_LOADERS`.

    Raises InputFileError for a missing path or one of no known kind.
    """
    path = Path(path)
    if not path.exists():
        raise InputFileError("no such file or directory", file=path)
    if path.is_dir():
        command = _run_command(path)
        if (path / "bench_cases.json").is_file() and command in (None, "judderlab bench"):
            return "bench-dir"
        if command is not None:
            return f"run-dir:{command}"
        if is_map_dir(path):
            return "map-dir"
        if is_rate_dir(path):
            return "rate-dir"
        raise InputFileError("a directory given to the report must be saved by a judderlab command "
                             "(run.json, or bench_cases.json from `judderlab bench --out`)", file=path)
    suffix = path.suffix.lower()
    if suffix == ".toml":
        from judderlab.inputfile import read_input_bytes
        from judderlab.tomlfile import loads_toml

        raw = read_input_bytes(path, "TOML", kind="toml")
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputFileError(f"cannot read: {exc}", file=path) from None
        data = loads_toml(text, path)

        if "conditions" in data:
            prov = data.get("provenance", {})
            identified = isinstance(prov, dict) and "identify" in str(prov.get("tool", "")) \
                and isinstance(prov.get("conditions"), dict)
            return "identified-material" if identified else "material"
        for kind, (accepts, _) in FILE_LOADERS.items():
            if accepts(path, data):
                return kind
        raise InputFileError("a TOML input must be a material file ([conditions.NAME] tables)"
                             + (", or one of: " + ", ".join(FILE_LOADERS) if FILE_LOADERS else ""), file=path)
    if suffix in RECORD_SUFFIXES:
        return "record"
    raise InputFileError(f"unknown input kind {suffix or '(no suffix)'!r}; expected a material file (.toml), "
                         "a dynamometer record (.csv, .tdms, .mf4, .mat) or a saved run directory", file=path)


def read_trace_csv(path):
    """A trace CSV of ``judderlab bench --out`` -> TraceData (header JSON gives the case)."""
    import io

    import numpy as np

    from judderlab.report.model import TraceData

    path = Path(path)
    text = read_input_text(path, "bench trace", kind="record")
    lines = text.splitlines()
    if not lines or not lines[0].startswith("# {"):
        raise InputFileError("not a bench trace (first line must be '# {json header}')", file=path)
    try:
        head = json.loads(lines[0][2:])
    except (ValueError, RecursionError) as exc:
        raise InputFileError(f"bad trace header: {exc}", file=path) from None
    if not isinstance(head, dict):
        raise InputFileError("bad trace header: not a JSON object", file=path)
    body = [ln for ln in lines[1:] if not ln.startswith("#")]
    names = body[0].split(",") if body else []
    for need in ("t", "angle", "speed"):
        if need not in names:
            raise InputFileError("column missing from the trace", file=path, channel=need)
    try:  # a tampered trace (text for numbers, short rows, a header without its windows) is an input error
        data = np.loadtxt(io.StringIO("\n".join(body[1:])), delimiter=",", ndmin=2)
        if data.shape[1] != len(names):
            raise ValueError(f"{data.shape[1]} values per row for {len(names)} columns")
        col = {n: data[:, i] for i, n in enumerate(names)}
        return TraceData(str(head.get("material")), str(head.get("condition")), float(head.get("speed_rpm")),
                         float(head.get("damping_Nms")), col["t"], col["angle"], col["speed"],
                         tuple(float(x) for x in head.get("coupled_window_s")),
                         tuple(float(x) for x in head.get("free_window_s")), source=str(path))
    except (ValueError, TypeError, IndexError, OverflowError) as exc:
        raise InputFileError(f"not a bench trace: {exc}", file=path) from None


def load_bench_dir(path):
    """A ``judderlab bench --out`` directory -> (records, trace file per case key, run info, members).

    records : list of dict (bench_cases.json); traces : {(material, condition, speed_rpm):
    path}; run : dict (run.json, or {}); members : ((relative path, sha256), ...) of the
    files read.
    """
    path = Path(path)
    cases_file = path / "bench_cases.json"
    try:
        records = json.loads(read_input_text(cases_file, "bench records", kind="json"))
    except (ValueError, RecursionError) as exc:
        raise InputFileError(f"cannot read the bench records: {exc}", file=cases_file) from None
    if not isinstance(records, list) or not all(isinstance(r, dict) for r in records):
        raise InputFileError("expected a JSON array of case records", file=cases_file)
    for i, r in enumerate(records):
        for key in ("material", "condition", "speed_rpm", "R_Nms", "R_lin_Nms", "verdict", "margin_Nms"):
            if key not in r:
                raise InputFileError(f"record {i} has no {key!r}", file=cases_file)
        for key in ("material", "condition", "verdict"):
            if not isinstance(r[key], str):
                raise InputFileError(f"record {i}: {key} is not a text ({type(r[key]).__name__})", file=cases_file)
        for key, value in r.items():  # every number a number (or null): a hand-edited "0.1" is refused here
            if key.endswith(("_Nms", "_rpm", "_s", "_Hz", "_rad", "_degC")) and value is not None and (
                    isinstance(value, bool) or not isinstance(value, (int, float))):
                raise InputFileError(f"record {i}: {key} is not a number ({value!r:.40})", file=cases_file)
    members = [("bench_cases.json", sha256_of(cases_file))]
    run = {}
    if (path / "run.json").is_file():
        try:
            run = json.loads(read_input_text(path / "run.json", "run", kind="json"))
        except (ValueError, RecursionError) as exc:
            raise InputFileError(f"not a readable run.json: {exc}", file=path / "run.json") from None
        if not isinstance(run, dict):
            raise InputFileError("not a run record (expected a JSON object)", file=path / "run.json")
        members.append(("run.json", sha256_of(path / "run.json")))
    traces = {}
    for f in sorted((path / "traces").glob("*.csv")) if (path / "traces").is_dir() else ():
        try:
            check_input_file(f, "bench trace", kind="record")
            with open(f, encoding="utf-8") as fh:
                head = json.loads(fh.readline(1 << 16)[2:])
            traces[(str(head["material"]), str(head["condition"]), float(head["speed_rpm"]))] = f
        except (JudderlabError, OSError, ValueError, KeyError, TypeError, RecursionError):
            continue  # not a trace of this run; the trace section says what it shows
    return records, traces, run, tuple(members)
