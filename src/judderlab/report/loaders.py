"""Readers of the run directories other judderlab commands save, registered on import.

Each loader takes (directory, ReportData), adds what it read to the data and returns the
(relative path, SHA-256) of the files it read (listed in the provenance).

* ``judderlab programme --out DIR``: ``stages.json`` (one record per stage) and ``run.json``;
* ``judderlab map --out DIR``: ``map.json`` (summary) and ``map.png`` (growth-rate heat map
  with both stability boundaries); recognised by those two files (no run.json).
"""

from __future__ import annotations

import json
from pathlib import Path

from judderlab.errors import InputFileError
from judderlab.report.inputs import RUN_LOADERS, sha256_of

__all__ = ["is_map_dir", "load_map_dir", "load_programme_dir"]


def _json(path: Path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputFileError("missing from the run directory", file=path) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputFileError(f"cannot read: {exc}", file=path) from None


def load_programme_dir(path, data) -> list:
    """``judderlab programme --out DIR`` -> data.programme (a dict: directory, stages, run)."""
    path = Path(path)
    stages = _json(path / "stages.json")
    run = _json(path / "run.json")
    if not isinstance(stages, list) or not all(isinstance(s, dict) and "stage" in s for s in stages):
        raise InputFileError("expected a JSON array of stage records", file=path / "stages.json")
    data.programme.append({"directory": str(path), "stages": stages, "run": run})
    data.runs.append({"directory": str(path), **{k: v for k, v in run.items() if k in
                                                  ("judderlab", "command", "material", "inputs", "seed",
                                                   "engagements")}})
    return [("stages.json", sha256_of(path / "stages.json")), ("run.json", sha256_of(path / "run.json"))]


def is_map_dir(path) -> bool:
    path = Path(path)
    return (path / "map.json").is_file() and (path / "map.png").is_file()


def load_map_dir(path, data) -> list:
    """``judderlab map --out DIR`` -> data.maps (a dict: directory, summary, png)."""
    path = Path(path)
    summary = _json(path / "map.json")
    if not isinstance(summary, dict) or "x" not in summary or "y" not in summary:
        raise InputFileError("not a map summary (expected the x and y axes)", file=path / "map.json")
    data.maps.append({"directory": str(path), "summary": summary, "png": (path / "map.png").read_bytes()})
    return [("map.json", sha256_of(path / "map.json")), ("map.png", sha256_of(path / "map.png"))]


RUN_LOADERS["judderlab programme"] = load_programme_dir
