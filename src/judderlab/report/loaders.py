"""Readers of the run directories other judderlab commands save, registered on import.

Each loader takes (directory, ReportData), adds what it read to the data and returns the
(relative path, SHA-256) of the files it read (listed in the provenance).

* ``judderlab programme --out DIR``: ``stages.json`` (one record per stage) and ``run.json``;
* ``judderlab rate --out DIR``: ``launches.json`` (version, command, settings, inputs with
  SHA-256, one record per launch) and the plots beside it (amplitude against temperature,
  the worst launch); recognised by ``launches.json`` naming ``judderlab rate``;
* ``judderlab launch --out DIR``: ``launches.json``, ``run.json``, ``plots/`` (Figs. 74-76);
* a **vehicle file** (``[vehicle]`` table): launched with the most and the least
  judder-prone benched law (:func:`vehicle_launches`);
* ``judderlab map --out DIR``: ``map.json`` (summary) and ``map.png`` (growth-rate heat map
  with both stability boundaries); recognised by those two files (no run.json).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from judderlab.errors import InputFileError, JudderlabError
from judderlab.inputfile import read_input_bytes, read_input_text
from judderlab.provenance import sha256_of

__all__ = ["FILE_LOADERS", "RUN_LOADERS", "is_map_dir", "load_map_dir", "load_programme_dir", "named_file"]

# Loaders of other run directories and input files, filled at the end of this module:
#   RUN_LOADERS[command] = function(path, data: ReportData) -> members
#   FILE_LOADERS[kind] = (accepts(path, toml_data) -> bool, function(path, data) -> None)
RUN_LOADERS: dict = {}
FILE_LOADERS: dict = {}


def named_file(run_dir, entry, what: str, notes: list | None = None) -> Path:
    """The file a saved run's ``run.json`` names (``{"path": ..., "sha256": ...}`` or a path),
    checked before the report opens it.

    A file inside the run's own folder is read like the run's other files. A file outside
    it is read only when it is a regular file within the size bound of a TOML input and
    its SHA-256 is the one ``run.json`` recorded; the report says so in ``notes``. So a
    tampered ``run.json`` naming ``/dev/zero`` or ``/etc/shadow`` gets a message, never a read.

    Parameters
    ----------
    run_dir : path
        The run's folder.
    entry : dict or str
        The entry of ``run.json``.
    what : str
        "vehicle file", "material file", for the messages.
    notes : list, optional
        Where the note of an outside file read is appended.

    Raises
    ------
    InputFileError
        The file is outside the folder and not a regular file, too large, of another
        SHA-256 than recorded, or recorded without one.
    """
    from judderlab.inputfile import check_input_file, inside_folder

    path_text = entry.get("path") if isinstance(entry, dict) else entry
    if not isinstance(path_text, str) or not path_text:
        raise InputFileError(f"run.json names no {what}", file=Path(run_dir) / "run.json")
    recorded = entry.get("sha256") if isinstance(entry, dict) else None
    path = Path(path_text)
    if not path.is_absolute() and not path.exists():
        path = Path(run_dir) / path
    check_input_file(path, what, kind="toml")
    if inside_folder(path, run_dir):
        return path
    if not isinstance(recorded, str) or not recorded:
        raise InputFileError(f"run.json names the {what} {path_text} outside the run folder without its SHA-256; "
                             "not read", file=Path(run_dir) / "run.json")
    if sha256_of(path) != recorded:
        raise InputFileError(f"run.json names the {what} {path_text} outside the run folder, and its SHA-256 is "
                             "not the one recorded (changed since the run, or not the run's file); not read",
                             file=Path(run_dir) / "run.json")
    if notes is not None:
        notes.append(f"{Path(run_dir)}: read the {what} {path_text} that run.json names outside the run folder "
                     "(its SHA-256 is the one recorded)")
    return path


def _json(path: Path, expect: type | None = None):
    value = _json_any(path)
    if expect is not None and not isinstance(value, expect):
        raise InputFileError(f"expected a JSON {'object' if expect is dict else 'array'}, got "
                             f"{type(value).__name__}", file=path)
    return value


def _json_any(path: Path):
    from judderlab.inputfile import read_input_text

    if not os.path.lexists(path):
        raise InputFileError("missing from the run directory", file=path)
    try:
        return json.loads(read_input_text(path, "run", kind="json"))
    except (ValueError, RecursionError) as exc:
        raise InputFileError(f"cannot read: {exc}", file=path) from None


def _plots(path: Path) -> dict:
    """name -> bytes of the PNG files in ``path/plots`` (sorted by name; empty without that directory)."""
    plots = {}
    for png in sorted((path / "plots").glob("*.png")) if (path / "plots").is_dir() else ():
        plots[png.name] = read_input_bytes(png, "plot", kind="png")
    return plots


def load_programme_dir(path, data) -> list:
    """``judderlab programme --out DIR`` -> data.programme (a dict: directory, stages, run)."""
    path = Path(path)
    stages = _json(path / "stages.json")
    run = _json(path / "run.json", dict)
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
    if not isinstance(summary, dict) or not all(isinstance(summary.get(k), dict) for k in ("x", "y")):
        raise InputFileError("not a map summary (expected the x and y axes as tables)", file=path / "map.json")
    data.maps.append({"directory": str(path), "summary": summary, "png": read_input_bytes(path / "map.png", "plot", kind="png")})
    return [("map.json", sha256_of(path / "map.json")), ("map.png", sha256_of(path / "map.png"))]


def is_rate_dir(path) -> bool:
    f = Path(path) / "launches.json"
    if not f.is_file():
        return False
    try:
        info = json.loads(read_input_text(f, "run", kind="json"))
    except (JudderlabError, ValueError, RecursionError):
        return False
    # recognised by its shape (the command string can be anything when run in-process)
    return isinstance(info, dict) and isinstance(info.get("launches"), list) and "recordings" in info \
        and "settings" in info


def load_rate_dir(path, data) -> list:
    """``judderlab rate --out DIR`` -> data.measured (a dict: directory, launches, inputs, plots)."""
    path = Path(path)
    info = _json(path / "launches.json")
    launches = info.get("launches")
    if not isinstance(launches, list) or not all(isinstance(x, dict) for x in launches):
        raise InputFileError("expected 'launches': a list of launch records", file=path / "launches.json")
    plots = _plots(path)
    data.measured.append({"directory": str(path), "launches": launches, "inputs": info.get("inputs") or [],
                          "settings": info.get("settings") or {}, "recordings": info.get("recordings") or [],
                          "plots": plots})
    data.runs.append({"directory": str(path), "judderlab": info.get("judderlab"), "command": info.get("command"),
                      "settings": info.get("settings"),
                      "material_files": [{"path": i.get("path"), "sha256": i.get("sha256")}
                                         for i in info.get("inputs") or [] if isinstance(i, dict)]})
    return [("launches.json", sha256_of(path / "launches.json"))] + [
        (f"plots/{name}", sha256_of(path / "plots" / name)) for name in plots]


def is_vehicle_file(path, toml_data) -> bool:
    """A vehicle TOML file (``[vehicle]`` table, judderlab.vehicle.preset.parse_vehicle)."""
    return isinstance(toml_data.get("vehicle"), dict)


def load_vehicle_file(path, data) -> None:
    """Remember the vehicle; :func:`judderlab.report.build.gather` launches it afterwards."""
    from judderlab.vehicle.preset import load_vehicle

    data.vehicle_files.append((str(path), load_vehicle(path)))


def vehicle_launches(data, progress=None) -> None:
    """Launch each given vehicle with the most and the least judder-prone benched law.

    The laws are read back from the bench records (largest and smallest finite R); each
    launch is rated by Table 2 (:func:`judderlab.vehicle.launch.simulate_launches`) and the
    driveline modes are computed with its law (:func:`judderlab.vehicle.modes.driveline_modes`).
    """
    from judderlab.errors import JudderlabError
    from judderlab.friction.materials import parse_law
    from judderlab.vehicle.launch import LaunchCase, simulate_launches
    from judderlab.vehicle.modes import driveline_modes

    finite = [c for c in data.bench_cases if c.get("R_Nms") is not None and c.get("law")]
    if not data.vehicle_files:
        return
    if not finite:
        data.notes.append("vehicle launches not computed: no benched friction law to launch with")
        return
    worst = max(finite, key=lambda c: c["R_Nms"])
    best = min(finite, key=lambda c: c["R_Nms"])
    picks = [("most judder-prone", worst)] + ([("least judder-prone", best)] if best is not worst else [])
    for path, vehicle in data.vehicle_files:
        cases, picked = [], []
        for role, c in picks:
            try:
                law = parse_law(c["law"], check=False)
            except JudderlabError as exc:
                data.notes.append(f"launch with {c['material']} {c['condition']} not computed: {exc}")
                continue
            label = f"{c['material']} {c['condition']} ({role}, bench R = {c['R_Nms']:.3f} N*m*s/rad)"
            cases.append(LaunchCase(law, label=label))
            picked.append((law, label, c))
        if not cases:
            continue
        results = simulate_launches(vehicle, cases, progress=progress)
        launches, modes = [], []
        for (law, label, c), r in zip(picked, results):
            rec = r.to_dict()
            rec.pop("metadata", None)
            rec.pop("events", None)
            rec["rated"] = r.rating is not None
            rec["material"], rec["condition"] = c["material"], c["condition"]
            launches.append(rec)
            try:
                modes.append((label, [m.to_dict() for m in driveline_modes(vehicle, law)]))
            except (JudderlabError, ValueError, ArithmeticError) as exc:
                data.notes.append(f"modes of {label} not computed: {exc}")
        data.vehicle.append({"directory": path, "vehicle": getattr(vehicle, "name", path), "launches": launches,
                             "results": results, "modes": modes})


def load_launch_dir(path, data) -> list:
    """``judderlab launch --out DIR`` -> data.vehicle (launch records, the saved plots, modes).

    The driveline modes are recomputed from the run's vehicle (preset or vehicle file, as
    run.json names it) and each launch's law text; where that is not possible the
    section shows the launches without modes and a note says why.
    """
    from judderlab.errors import JudderlabError

    path = Path(path)
    run = _json(path / "run.json", dict)
    launches = _json(path / "launches.json")
    if not isinstance(launches, list) or not all(isinstance(x, dict) and "status" in x for x in launches):
        raise InputFileError("expected a JSON array of launch records", file=path / "launches.json")
    plots = _plots(path)
    records = []
    material = _run_material_name(run, path, data.notes)
    for x in launches:
        rec = {k: v for k, v in x.items() if k not in ("metadata", "events")}
        rec["rated"] = x.get("verdict") is not None
        rec.update(_launch_condition(str(x.get("label") or ""), run.get("conditions") or (), material))
        records.append(rec)
    modes = []
    try:
        from judderlab.friction.materials import parse_law
        from judderlab.vehicle.modes import driveline_modes

        vehicle = _run_vehicle(run, path, data.notes)
        for x in records:
            if x.get("law"):
                modes.append((x.get("label") or x["law"], [m.to_dict() for m in
                                                           driveline_modes(vehicle, parse_law(x["law"], check=False))]))
    except (JudderlabError, ValueError, ArithmeticError, OSError) as exc:
        data.notes.append(f"driveline modes of {path} not computed: {exc}")
    data.vehicle.append({"directory": str(path), "vehicle": _run_vehicle_name(run, launches),
                         "launches": records, "results": [], "modes": modes, "plots": plots})
    files = [f for f in (run.get("vehicle_file"), run.get("material_file")) if isinstance(f, dict)]
    data.runs.append({"directory": str(path), "judderlab": run.get("judderlab"), "command": run.get("command"),
                      "preset": run.get("preset"), "laws": run.get("laws"), "conditions": run.get("conditions"),
                      "solver": run.get("solver"), "material_files": files})
    return [("run.json", sha256_of(path / "run.json")), ("launches.json", sha256_of(path / "launches.json"))] + [
        (f"plots/{name}", sha256_of(path / "plots" / name)) for name in plots]


def _run_vehicle_name(run, launches) -> str:
    """The launched vehicle's name: from the launch records, else the preset or the file name."""
    for x in launches:
        if isinstance(x, dict) and x.get("vehicle"):
            return str(x["vehicle"])
    vf = run.get("vehicle_file")
    if isinstance(vf, dict) and vf.get("path"):
        return Path(str(vf["path"])).name
    return str(run.get("preset") or vf or "vehicle")


def _run_material_name(run, run_dir=".", notes=None) -> str | None:
    """The name of the material a ``judderlab launch`` run read (its file, if still there and
    safe to open, :func:`named_file`), else None."""
    mf = run.get("material_file")
    if not isinstance(mf, dict) or not mf.get("path"):
        return None
    from judderlab.friction.materials import load_material

    try:
        return load_material(named_file(run_dir, mf, "material file", notes)).name
    except JudderlabError as exc:
        if notes is not None and os.path.lexists(str(mf["path"])):
            notes.append(f"{run_dir}: {exc}")
        return None


def _launch_condition(label: str, conditions, material: str | None = None) -> dict:
    """{material, condition} of a launch label ``<material>_<condition>`` (``judderlab launch``).

    ``conditions`` are the run's condition names; a label that is none of them after an
    underscore (a ``--law`` launch, ``law``/``law2``) names no condition: {}.
    ``material`` (the run's material file's name), when known, must match.
    """
    for cond in sorted(conditions, key=len, reverse=True):
        suffix = f"_{cond}"
        if label.endswith(suffix) and len(label) > len(suffix):
            name = label[: -len(suffix)]
            if material is None or name == material:
                return {"material": name, "condition": str(cond)}
    return {}


def _run_vehicle(run, run_dir=".", notes=None):
    vf = run.get("vehicle_file")
    if (isinstance(vf, dict) and vf.get("path")) or isinstance(vf, str):
        from judderlab.vehicle.preset import load_vehicle

        return load_vehicle(named_file(run_dir, vf, "vehicle file", notes))
    if isinstance(run.get("preset"), str):  # a shipped preset, from the one registry
        from judderlab.errors import ModelError
        from judderlab.vehicle.preset import vehicle_preset

        try:
            return vehicle_preset(run["preset"])
        except ModelError:
            pass
    raise ValueError(f"unknown vehicle of the run (preset {run.get('preset')!r})")


RUN_LOADERS["judderlab programme"] = load_programme_dir
RUN_LOADERS["judderlab launch"] = load_launch_dir
FILE_LOADERS["vehicle file"] = (is_vehicle_file, load_vehicle_file)
