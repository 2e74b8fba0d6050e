"""Readers of the run directories other judderlab commands save, registered on import.

Each loader takes (directory, ReportData), adds what it read to the data and returns the
(relative path, SHA-256) of the files it read (listed in the provenance).

* ``judderlab programme --out DIR``: ``stages.json`` (one record per stage) and ``run.json``;
* ``judderlab rate --out DIR``: ``launches.json`` (version, command, settings, inputs with
  SHA-256, one record per launch) and the plots beside it (amplitude against temperature,
  the worst launch); recognised by ``launches.json`` naming ``judderlab rate``;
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


def is_rate_dir(path) -> bool:
    f = Path(path) / "launches.json"
    if not f.is_file():
        return False
    try:
        info = json.loads(f.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return False
    return isinstance(info, dict) and str(info.get("command", "")).startswith("judderlab rate")


def load_rate_dir(path, data) -> list:
    """``judderlab rate --out DIR`` -> data.measured (a dict: directory, launches, inputs, plots)."""
    path = Path(path)
    info = _json(path / "launches.json")
    launches = info.get("launches")
    if not isinstance(launches, list) or not all(isinstance(x, dict) for x in launches):
        raise InputFileError("expected 'launches': a list of launch records", file=path / "launches.json")
    plots = {}
    for png in sorted((path / "plots").glob("*.png")) if (path / "plots").is_dir() else ():
        plots[png.name] = png.read_bytes()
    data.measured.append({"directory": str(path), "launches": launches, "inputs": info.get("inputs") or [],
                          "settings": info.get("settings") or {}, "recordings": info.get("recordings") or [],
                          "plots": plots})
    data.runs.append({"directory": str(path), "judderlab": info.get("judderlab"), "command": info.get("command"),
                      "settings": info.get("settings"),
                      "material_files": [{"path": i.get("path"), "sha256": i.get("sha256")}
                                         for i in info.get("inputs") or [] if isinstance(i, dict)]})
    return [("launches.json", sha256_of(path / "launches.json"))] + [
        (f"plots/{name}", sha256_of(path / "plots" / name)) for name in plots]


RUN_LOADERS["judderlab programme"] = load_programme_dir
