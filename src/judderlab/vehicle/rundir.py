"""The run folder of ``judderlab launch --out DIR``, written from the library.

:func:`write_launch_dir` writes, built beside ``out`` and committed whole
(:func:`judderlab.atomic.output_directory`), the folder ``judderlab report`` reads:

* ``launches.json`` - one record per launch (:meth:`~judderlab.vehicle.launch.LaunchResult.to_dict`);
* ``run.json`` - judderlab version and the inputs (:func:`launch_run_info`);
* ``series/NN_<label>.csv`` - the launch's time series;
* ``plots/NN_<label>.png`` - speeds and acceleration over the launch (thesis Figs. 74-76).

A notebook::

    from judderlab.vehicle import load_vehicle, simulate_launches
    from judderlab.vehicle.launch import LaunchCase
    from judderlab.vehicle.rundir import write_launch_dir
    results = simulate_launches(load_vehicle("c180"), [LaunchCase(law, label="law")])
    write_launch_dir("launch-out", results)
"""

from __future__ import annotations

import json
import re
from pathlib import Path

__all__ = ["launch_file_stem", "launch_run_info", "write_launch_dir"]


def _json_default(value):
    """numpy scalars and arrays in a record."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} in a launch record is not JSON-serialisable")


def launch_file_stem(index: int, label: str) -> str:
    """File-name stem of launch ``index``: NN_<label> (safe characters)."""
    raw = f"{index + 1:02d}_{label}"
    return re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9._-]+", "_", raw)).strip("_")[:120]


def launch_run_info(results, *, scenario=None, vehicle_file=None, preset="c180", material_file=None, laws=(),
                    conditions=(), solver="batch", command_line="") -> dict:
    """The ``run.json`` of a launch run folder; ``"command": "judderlab launch"`` is how the
    report recognises it. ``vehicle_file`` / ``material_file``: the files (recorded with
    their SHA-256), else the vehicle ``preset`` name; ``scenario``: the launch scenario run
    (default ``LaunchScenario()``)."""
    from judderlab import __version__
    from judderlab.provenance import sha256_of
    from judderlab.vehicle.launch import _scenario_meta
    from judderlab.vehicle.scenario import LaunchScenario

    return {
        "judderlab": __version__,
        "command": "judderlab launch",  # the report recognises the run directory by this
        "command_line": command_line or "judderlab launch",
        "vehicle_file": None if vehicle_file is None else {"path": str(vehicle_file), "sha256": sha256_of(vehicle_file)},
        "preset": None if vehicle_file is not None else (preset or "c180"),
        "material_file": None if material_file is None else {"path": str(material_file),
                                                             "sha256": sha256_of(material_file)},
        "laws": list(laws or []),
        "conditions": list(conditions or []),
        "solver": solver,
        "scenario": _scenario_meta(LaunchScenario() if scenario is None else scenario),
        "cases": [{"label": r.label, "law": r.law} for r in results],
    }


def write_launch_dir(out, results, *, run_info: dict | None = None, records=None, inputs=(),
                     overwrite: bool = False, worker=None) -> list:
    """Write the launch run folder ``out`` (module docstring); returns the paths written.

    ``records``: the launches.json records (default: each result's ``to_dict()``);
    ``run_info``: default :func:`launch_run_info` of the results; ``inputs``: files that
    must not lie inside ``out``; an existing run folder is replaced only with ``overwrite``.
    ``worker`` (a :class:`judderlab._figure.PlotWorker`, started before the launches ran)
    draws the plots while the records and series are written; without it they are drawn here.
    """
    from judderlab.atomic import output_directory

    out = Path(out)
    records = [r.to_dict() for r in results] if records is None else records
    run_info = launch_run_info(results) if run_info is None else run_info
    with output_directory(out, overwrite=overwrite, inputs=inputs, field="out") as stage:
        written = _write_files(stage, results, records, run_info, worker)
        written = [out / Path(p).relative_to(stage) for p in written]
    return written


def _write_files(folder: Path, results, records, run_info, worker=None) -> list:
    """The records, run information, series and plots of :func:`write_launch_dir` into
    ``folder``; the plots by ``worker`` (drawn here without one), handed to it first. On
    any failure the worker is ended before the error leaves, so that it writes nothing
    into ``folder`` after."""
    from judderlab._figure import PlotJob, drawing
    from judderlab.atomic import write_text_atomic
    from judderlab.vehicle.plots import launch_figure, plot_view

    stems = [launch_file_stem(i, r.label) for i, r in enumerate(results)]
    jobs = [PlotJob(launch_figure, (plot_view(r),), folder / "plots" / f"{stem}.png")
            for r, stem in zip(results, stems)]
    with drawing(jobs, worker) as plots:
        written = [write_text_atomic(folder / "launches.json",
                                     json.dumps(records, indent=2, default=_json_default) + "\n", field="out"),
                   write_text_atomic(folder / "run.json", json.dumps(run_info, indent=2, default=_json_default) + "\n",
                                     field="out")]
        series = [write_text_atomic(folder / "series" / f"{stem}.csv", r.to_csv_text(), field="out")
                  for r, stem in zip(results, stems)]
        pngs = plots.finish()
    # in the order of the records, the run information, then each launch's series and plot
    return written + [p for pair in zip(series, pngs) for p in pair]
