"""Gather the inputs, compute what they call for, render the sections, write the page.

:func:`gather` reads every input into a :class:`~judderlab.report.model.ReportData`:

1. saved run directories give their records as they are (nothing is recomputed);
2. dynamometer records are identified, one material per record (``judderlab identify``'s
   method: pooled least squares, F-test model choice, bootstrap over engagements); a
   recording without the dynamometer channels that has the launch channels (engine and
   gearbox speed, longitudinal acceleration) is rated as vehicle launches
   (``judderlab rate``'s method, default settings);
3. material files given, and materials identified from records, are run on the virtual
   bench at the report's speeds (default 500 rpm) unless a saved bench run given
   already holds that material;
4. vehicle files given are launched with the most and the least judder-prone benched law
   (:func:`judderlab.report.loaders.vehicle_launches`);
5. the linear stability margins of every benched law (:func:`_stability`).

:func:`build_report` renders the sections (:mod:`judderlab.report.sections`) to HTML;
:func:`write_report` writes ``DIR/report.html`` atomically.
"""

from __future__ import annotations

import datetime as _dt
import os
from dataclasses import dataclass
from pathlib import Path

from judderlab.errors import InputFileError, JudderlabError, ModelError

__all__ = ["ReportOptions", "build_report", "draw_figures", "gather", "write_report"]


@dataclass(frozen=True)
class ReportOptions:
    """Parameters of a report run.

    speeds : motor speeds of the bench runs the report makes. [rad/s] (500 rpm)
    damping : fixed machine damping, or None to escalate 0.033 -> 0.363. [N*m*s/rad]
    estimator : damping estimator of R ("fit" or "log-decrement").
    seed : bootstrap seed of the identification of records.
    bench : run the bench on materials not covered by a saved run.
    stability : compute the linear stability margins of the benched laws.
    title : page title.
    provenance : "short" (default: versions, command, inputs) or "full" (also the host's
        platform string: operating system and kernel build).
    """

    speeds: tuple = (500.0 * 2.0 * 3.141592653589793 / 60.0,)
    damping: float | None = None
    estimator: str = "fit"
    seed: int = 0
    bench: bool = True
    stability: bool = True
    title: str = "Clutch judder report"
    provenance: str = "short"


def _trace_from_engagement(tr):
    from judderlab.report.model import TraceData

    return TraceData(tr.material, tr.condition, float(tr.speed_rpm), float(tr.damping), tr.t, tr.angle, tr.speed,
                     (float(tr.windows.coupled[0]), float(tr.coupled_stop)),
                     (float(tr.windows.free[0]), float(tr.windows.free[1])), source="computed by the report")


def _identified_from_file(material, path: Path):
    from judderlab.report.model import IdentifiedMaterial

    prov = material.provenance or {}
    conds = []
    for name, rec in (prov.get("conditions") or {}).items():
        if isinstance(rec, dict):
            conds.append({"condition": name, **rec})
    png = path.with_name(f"{path.stem}_mu_v.png")
    return IdentifiedMaterial(material.name, str(path), conds, None,
                              png.read_bytes() if png.is_file() else None)


def _identify_record(path: Path, seed: int, data):
    from judderlab.identify.pipeline import (
        IdentifyOptions,
        condition_curves,
        identify_records,
    )
    from judderlab.report.model import IdentifiedMaterial

    result = identify_records([path], IdentifyOptions(seed=seed))
    name = path.stem
    curves = condition_curves(result)
    data.notes.extend(f"{path.name}: {msg}" for msg in result.skipped)
    return result.material(name), IdentifiedMaterial(name, str(path), result.to_records(), curves, None)


def _rate_recording(path: Path, data, dyno_error):
    """A recording that is not a dynamometer record: rate it as vehicle launches, if it is one.

    Returns the rated recording, or None when it is not a launch recording either (the
    caller re-raises the dynamometer reader's error, which names the missing channel).
    """
    import importlib.util

    if importlib.util.find_spec("judderlab.launches.campaign") is None:
        return None
    from judderlab.launches.campaign import rate_recording
    from judderlab.launches.plots import amplitude_temperature_figure, launch_trace_figure, plot_view
    from judderlab.report.plots import figure_png

    try:
        rated = rate_recording(path)
    except InputFileError:
        return None
    # the figures get the launches and the worst launch's samples, not the whole recording
    plots = {"amplitude_vs_temperature.png": figure_png(amplitude_temperature_figure, [plot_view(rated)],
                                                        "constrained")}
    worst = rated.worst()
    if worst is not None:
        plots["worst_launch.png"] = figure_png(launch_trace_figure, plot_view(rated, worst.number), worst.number,
                                               "constrained")
    s = rated.settings
    data.measured.append({"directory": str(path), "launches": rated.to_records(), "inputs": [],
                          "settings": {"calibration": s.calibration}, "recordings": [rated.summary()],
                          "plots": plots})
    data.notes.append(f"{path.name}: read as a vehicle launch recording (it has the launch channels, engine and "
                      "gearbox speed and longitudinal acceleration, and not the dynamometer channels) and rated as "
                      "judderlab rate does")
    return rated


def shown_path(path) -> str:
    """How the report names an input: shipped data by its package-relative name
    (``judderlab/friction/data/gregori2010_F8.toml``), not the install path the user never
    typed (``.../site-packages/judderlab/...``); any other path as given."""
    import judderlab

    package = Path(judderlab.__file__).resolve().parent
    try:
        return "judderlab/" + Path(path).resolve().relative_to(package).as_posix()
    except (ValueError, OSError, RuntimeError):
        return str(path)


#: What reading a tampered saved run raises (strings where numbers belong, lists for objects ...).
_TAMPERED = (TypeError, ValueError, KeyError, AttributeError, IndexError, ArithmeticError, RecursionError)


def gather(paths, options: ReportOptions | None = None, *, progress=None, command: str = ""):
    """Read the inputs and compute what they call for (module docstring) -> ReportData."""
    from judderlab import __version__
    from judderlab.report import inputs as inp
    from judderlab.report.model import InputFile, ReportData

    o = ReportOptions() if options is None else options
    data = ReportData(created=_dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat(),
                      command=command, host_details=o.provenance == "full")
    data.parameters = {"judderlab": __version__, "bench speeds [rpm]": "",
                       "machine damping [N*m*s/rad]": "escalated 0.033 -> 0.363" if o.damping is None else o.damping,
                       "damping estimator": o.estimator, "identification bootstrap seed": o.seed,
                       "bench runs by the report": o.bench}
    def input_file(path, kind):  # a single input file, listed with its SHA-256 and size
        return InputFile(shown_path(path), kind, inp.sha256_of(path), path.stat().st_size)

    to_bench, covered, trace_files = [], set(), {}
    seen = set()
    for raw in paths:
        try:  # a saved run edited by hand (strings for numbers, lists for objects) is bad input, not a crash
            path = Path(raw)
            key = path.resolve()
            if key in seen:
                continue
            seen.add(key)
            kind = inp.classify(path)
            if kind == "bench-dir":
                records, traces, run, members = inp.load_bench_dir(path)
                data.bench_cases.extend({**r, "source": str(path)} for r in records)
                data.bench_sources.append(str(path))
                trace_files.update(traces)
                if run:
                    data.runs.append({"directory": str(path), **run})
                covered.update(r["material"] for r in records)
                _omitted_of_bench_run(run, records, data, path)
                data.inputs.append(InputFile(str(path), "bench run directory (judderlab bench --out)", None, None, members))
            elif kind == "rate-dir":
                from judderlab.report.loaders import load_rate_dir

                members = load_rate_dir(path, data)
                data.inputs.append(InputFile(str(path), "launch rating directory (judderlab rate --out)", None, None,
                                             tuple(members)))
            elif kind == "map-dir":
                from judderlab.report.loaders import load_map_dir

                members = load_map_dir(path, data)
                data.inputs.append(InputFile(str(path), "judder map directory (judderlab map --out)", None, None,
                                             tuple(members)))
            elif kind.startswith("run-dir:"):
                import judderlab.report.loaders  # noqa: F401  (registers the run loaders)

                command_name = kind.split(":", 1)[1]
                loader = inp.RUN_LOADERS.get(command_name)
                if loader is None:
                    raise InputFileError(f"a run directory of {command_name!r}, which this report cannot read yet",
                                         file=path)
                members = loader(path, data)
                data.inputs.append(InputFile(str(path), f"run directory ({command_name} --out)", None, None,
                                             tuple(members)))
            elif kind in ("material", "identified-material"):
                from judderlab.friction.materials import load_material

                material = load_material(path)
                data.materials.append(material)
                data.omitted.extend((material.name, n, r) for n, r in material.omitted
                                    if (material.name, n, r) not in data.omitted)
                if kind == "identified-material":
                    data.identified.append(_identified_from_file(material, path))
                to_bench.append(material)
                data.inputs.append(input_file(path, kind.replace("-", " ") + " file"))
            elif kind == "record":
                try:
                    material, ident = _identify_record(path, o.seed, data)
                except InputFileError as dyno_error:
                    if _rate_recording(path, data, dyno_error) is None:
                        raise
                    data.inputs.append(input_file(path, "vehicle launch recording"))
                    continue
                data.identified.append(ident)
                to_bench.append(material)
                data.inputs.append(input_file(path, "dynamometer record"))
            else:
                _, load = inp.FILE_LOADERS[kind]
                load(path, data)
                data.inputs.append(input_file(path, kind))

        except JudderlabError:
            raise
        except _TAMPERED as exc:
            raise InputFileError(f"not a valid judderlab input: {type(exc).__name__}: {exc} (a saved run edited "
                                 "or damaged?)", file=raw) from None

    pending = [m for m in to_bench if m.name not in covered]
    if o.bench and pending:
        _run_bench(pending, o, data, progress)
    _load_traces(data, trace_files)
    if data.vehicle_files:
        from judderlab.report.loaders import vehicle_launches

        vehicle_launches(data, progress=progress)
    if o.stability:
        _stability(data)
    _mark_synthetic(data)
    _bench_speeds_parameter(data, o)
    _redraw_maps(data)
    return data


def _redraw_maps(data) -> None:
    """Draw saved judder maps again from their ``map.csv`` with the report's colour scale.

    The growth map on a saturating diverging scale with stick-slip points saturated
    and the amplitude map with its unit (:func:`judderlab.report.plots.map_pngs`);
    ``map.csv`` is listed with its SHA-256 among the directory's files. A map whose
    table cannot be read keeps its saved ``map.png`` and a note says why.
    """
    import dataclasses

    from judderlab.errors import JudderlabError
    from judderlab.report.inputs import sha256_of
    from judderlab.report.plots import map_from_saved, map_pngs

    for m in data.maps:
        try:
            growth, amplitude = map_pngs(map_from_saved(m["directory"], m.get("summary") or {}))
        except (JudderlabError, ValueError, KeyError) as exc:
            data.notes.append(f"judder map {m['directory']} shown as saved (map.png): {exc}")
            continue
        m["png"], m["amplitude_png"] = growth, amplitude
        for k, inp in enumerate(data.inputs):
            if inp.path == str(m["directory"]):
                members = tuple(inp.members) + (("map.csv", sha256_of(Path(m["directory"]) / "map.csv")),)
                data.inputs[k] = dataclasses.replace(inp, members=members)


def _bench_speeds_parameter(data, o: ReportOptions) -> None:
    """The parameters name the bench speeds of the records shown, not only the report's own."""
    from judderlab.numfmt import short

    own = [short(w * 60 / (2 * 3.141592653589793)) for w in o.speeds]
    shown = sorted({float(c["speed_rpm"]) for c in data.bench_cases if c.get("speed_rpm") is not None})
    data.parameters["bench speeds [rpm]"] = (
        ", ".join(short(v) for v in shown) + " (of the bench records shown)" if shown else ", ".join(own))
    if o.bench:
        data.parameters["bench speeds [rpm]"] += f"; the report benches new materials at {', '.join(own)}"


def _truth_of(recording: Path):
    """The truth file a judderlab generator wrote beside a synthetic recording, or None."""
    import json

    for candidate in (recording.with_suffix(".truth.json"), recording.with_name(recording.stem + "_truth.json")):
        if candidate.is_file():
            try:
                doc = json.loads(candidate.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if isinstance(doc, dict) and str(doc.get("command", "")).startswith("judderlab "):
                return candidate, doc
    return None


def _mark_synthetic(data) -> None:
    """Mark measured-launch campaigns whose recordings a judderlab generator wrote (vehicle-synth).

    A recording with a truth file beside it (``<stem>.truth.json`` naming ``judderlab
    vehicle-synth``) is synthetic: its entry in ``data.measured`` gets ``synthetic``, a
    list of dicts (recording, generator, model, material, vehicle, seed, truth) shown
    by the measured-launches section.
    """
    for run in data.measured:
        paths = [i.get("path") for i in run.get("inputs") or () if isinstance(i, dict) and i.get("path")]
        if not paths:
            paths = [r.get("file") for r in run.get("recordings") or () if isinstance(r, dict) and r.get("file")]
        if not paths and Path(str(run.get("directory", ""))).is_file():
            paths = [run["directory"]]
        found = []
        for p in dict.fromkeys(map(str, paths)):
            truth = _truth_of(Path(p))
            if truth is None:
                continue
            where, doc = truth
            inputs = doc.get("inputs") if isinstance(doc.get("inputs"), dict) else {}
            material = inputs.get("material") if isinstance(inputs.get("material"), dict) else {}
            vehicle = inputs.get("vehicle") if isinstance(inputs.get("vehicle"), dict) else {}
            found.append({"recording": p, "generator": str(doc.get("command")), "model": doc.get("model"),
                          "material": material.get("name"), "vehicle": vehicle.get("name"),
                          "seed": doc.get("seed"), "truth": str(where)})
        if found:
            run["synthetic"] = found


def _omitted_of_bench_run(run: dict, records: list, data, run_dir=".") -> None:
    """Add the ``[omitted]`` conditions of the material files a saved bench run read.

    ``bench_cases.json`` holds only the conditions that were run; the conditions the
    source describes without numbers live in the material files, which ``run.json``
    names with their SHA-256. A file that is still there with the same SHA-256 is read
    for its omitted conditions; otherwise a note says they are unknown.
    """
    from judderlab.errors import JudderlabError
    from judderlab.friction.materials import load_material
    from judderlab.report.inputs import named_file

    benched = {str(r.get("material")) for r in records}
    for f in run.get("material_files") or ():
        if not isinstance(f, dict) or not f.get("path"):
            continue
        path = Path(f["path"])
        if not os.path.lexists(path):
            data.notes.append(f"conditions without numbers of {path} unknown: the file the bench run read is missing")
            continue
        try:  # a file outside the run folder only when regular and of the recorded SHA-256
            path = named_file(run_dir, f, "material file", data.notes)
        except JudderlabError as exc:
            data.notes.append(f"conditions without numbers of {path} unknown: {exc}")
            continue
        try:
            material = load_material(path)
        except JudderlabError as exc:
            data.notes.append(f"conditions without numbers of {path} unknown: {exc}")
            continue
        if material.name not in benched:
            continue
        for name, reason in material.omitted:
            if (material.name, name, reason) not in data.omitted:
                data.omitted.append((material.name, name, reason))


def _stability(data):
    """Linear stability margin per material and condition on the bench and C180 presets.

    stability margin = i F_n r_m^2 (mu'(v_op) - mu'_crit) [N*m*s/rad], > 0 stable
    (:func:`judderlab.analysis.critical_slope`; docs/stability.md). Laws are read back
    from the bench records' law text; a law that cannot be analysed is noted, not fatal.

    Each row: material, condition, law, and per preset (``bench``, ``c180``) the keys
    margin_Nms [N*m*s/rad], critical_slope_s_per_m and operating_slope_s_per_m [s/m],
    stable, sliding_speed_m_per_s [m/s], message, damping_factor_Nms_per_s_per_m
    (i F_n r_m^2 [N*m*s/rad per s/m], so that the equivalent disc damping is
    -damping_factor * critical_slope, :mod:`judderlab.report.verdict`),
    growth_rate_per_s [1/s] (None when no mode oscillates) and vehicle (the network's name).
    """
    import importlib.util
    import math

    if importlib.util.find_spec("judderlab.analysis.stability") is None:
        return
    from judderlab.vehicle.stability import analysis_options, preset_network
    from judderlab.analysis.stability import critical_slope
    from judderlab.errors import JudderlabError
    from judderlab.friction.materials import parse_law

    names = {"bench": "judder bench", "c180": "c180"}
    try:
        from judderlab.vehicle.preset import c180

        names["c180"] = str(c180().name)
    except (ImportError, JudderlabError):
        pass
    seen = set()
    for c in data.bench_cases:
        key = (c["material"], c["condition"])
        if key in seen or not c.get("law"):
            continue
        seen.add(key)
        row = {"material": key[0], "condition": key[1], "law": c["law"]}
        try:
            law = parse_law(c["law"], check=False)
            for preset in ("bench", "c180"):
                res = critical_slope(preset_network(preset, law), **analysis_options(preset))
                row[preset] = {"margin_Nms": res.margin, "critical_slope_s_per_m": res.critical_slope,
                               "operating_slope_s_per_m": res.operating_slope, "stable": res.stable,
                               "sliding_speed_m_per_s": res.sliding_speed, "message": res.message,
                               "time_s": res.time,
                               "damping_factor_Nms_per_s_per_m": res.damping_factor,
                               "growth_rate_per_s": res.growth_rate if math.isfinite(res.growth_rate) else None,
                               "vehicle": names[preset]}
        except (JudderlabError, ValueError, ArithmeticError) as exc:
            data.notes.append(f"stability of {key[0]} {key[1]} not computed: {exc}")
            continue
        data.stability.append(row)


def _run_bench(materials, o: ReportOptions, data, progress):
    from judderlab.bench.run import cases_from_materials, run_bench

    cases = cases_from_materials(materials, speeds=list(o.speeds))
    if not cases:
        return
    result = run_bench(cases, damping=o.damping, estimator=o.estimator, progress=progress)
    data.bench_cases.extend({**r, "source": "computed by the report"} for r in result.to_records())
    data.bench_sources.append(f"computed by the report: {', '.join(m.name for m in materials)}")
    data.bench_traces.extend(_trace_from_engagement(t) for t in (result.traces or []) if t is not None)


def _load_traces(data, trace_files):
    """Keep the traces of the most and least judder-prone cases (Fig. 51), reading saved ones."""
    from judderlab.report.inputs import read_trace_csv

    finite = [c for c in data.bench_cases if c.get("R_Nms") is not None]
    if not finite:
        data.bench_traces = data.bench_traces[:1]
        return
    worst = max(finite, key=lambda c: c["R_Nms"])
    best = min(finite, key=lambda c: c["R_Nms"])
    chosen = []
    for c in [worst] if best is worst else [worst, best]:
        key = (c["material"], c["condition"], float(c["speed_rpm"]))
        found = [t for t in data.bench_traces if (t.material, t.condition, t.speed_rpm) == key]
        if found:
            chosen.append(found[0])
        elif key in trace_files:
            chosen.append(read_trace_csv(trace_files[key]))
    data.bench_traces = chosen


def draw_figures(batch, data, sections) -> list:
    """Draw the figures ``batch`` (a :class:`judderlab.report.plots.FigureBatch`) collected
    while ``data`` was gathered and its ``sections`` rendered; returns the sections with
    the images in place, and puts the drawn PNGs in ``data`` where it holds them (maps,
    rated recordings' plots)."""
    import dataclasses

    batch.finish()
    for m in data.maps:
        for key in ("png", "amplitude_png"):
            if key in m:
                m[key] = batch.png(m[key])
    for run in data.measured:
        if isinstance(run.get("plots"), dict):
            run["plots"] = {name: batch.png(png) for name, png in run["plots"].items()}
    return [dataclasses.replace(s, body=batch.resolve(s.body)) for s in sections]


def build_report(data, options: ReportOptions | None = None, *, sections=None) -> str:
    """The HTML page of ``data``: every section, present or absent with its note.

    ``sections`` (from :func:`judderlab.report.sections.all_sections`) when already built.
    """
    from judderlab.report.html import page
    from judderlab.report.sections import all_sections

    o = ReportOptions() if options is None else options
    given = ", ".join(Path(i.path).name for i in data.inputs) or "no inputs"
    return visible_text(page(o.title, f"judderlab {data.parameters.get('judderlab', '')} · {data.created} · {given}",
                             all_sections(data) if sections is None else sections))


def visible_text(html_text: str) -> str:
    """The page with every control and bidirectional-override character shown as an escape.

    The page's own markup holds none of them, so any that remain came from an input (a
    material name with U+202E, a label with ESC) through the sections' HTML escaping,
    which leaves them raw; one pass over the whole page (:data:`judderlab.safetext.UNSAFE`,
    newline and tab kept) catches every section.
    """
    from judderlab.safetext import terminal_safe

    return terminal_safe(html_text)


def write_report(out_dir, html_text: str, inputs=()) -> Path:
    """Write ``out_dir/report.html`` atomically (refusing to overwrite an input)."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ModelError(f"{out_dir} exists and is not a directory", field="out_dir")
    target = out_dir / "report.html"
    for p in inputs:
        p = Path(p)
        if p.exists() and target.exists() and p.resolve() == target.resolve():
            raise ModelError(f"{target} is an input; judderlab never overwrites an input", field="out_dir")
    from judderlab.atomic import write_text_atomic

    return write_text_atomic(target, visible_text(html_text))
