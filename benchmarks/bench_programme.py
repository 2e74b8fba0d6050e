"""Throughput of the bench programme digital twin (issue 9), against a direct scipy port.

The thesis-like default programme (``judderlab/programme/data/thesis_programme.toml``):
60,000 engagements in 15 stages (60, 150, 250 degC and after cooling from 150 and
250 degC, each at 200, 500 and 800 rpm), on a shipped thesis material (default F6), run
in-process end to end by :func:`judderlab.programme.run_programme`: the thermal time line
(clutch heating and cooling, thermostat, facing states), the friction law of every
engagement (temperature map + scatter), the 60,000 engagements on the virtual bench in
chunks (dt = 1 ms, angle sampled every 10 ms, damping fixed at 0.363 N m s/rad) and the
per-stage statistics. The fastest of ``--repeat`` runs counts (a shared VM's speed
drifts); a warm-up run (numba compile or cache load) is not counted.

The ratio is engagements per second of the programme over those of a direct scipy port of
one bench engagement (``solve_ivp`` RK45 rtol 1e-8 + ``least_squares`` damping fits, one
at a time), measured in the same run: ``scipy_engagement`` of ``benchmarks/bench_bench.py``.

Accuracy: max |R - R_lin| over the programme, R_lin = -i F_n r_m^2 mu'(v_op) of each
engagement's own law (exact for the linear laws of the thesis materials).

With ``--workers N`` the same programme is also run once on a local Dask cluster of N
worker processes (cluster start-up not counted) and checked bit for bit against the
in-process run.

Run:  .venv/bin/python benchmarks/bench_programme.py [--material F6] [--engagements 60000]
      [--repeat 3] [--scipy 10] [--workers N] [--json]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import time
import warnings
from pathlib import Path

import numpy as np


def _scipy_port():
    path = Path(__file__).with_name("bench_bench.py")
    spec = importlib.util.spec_from_file_location("bench_bench", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--material", default="F6", help="shipped material F6, F8 or F9 (default F6)")
    ap.add_argument("--engagements", type=int, default=None, help="total engagements (default: the programme's)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs; the fastest counts")
    ap.add_argument("--scipy", type=int, default=10, help="engagements timed on the scipy port")
    ap.add_argument("--workers", type=int, default=None, help="also time a local Dask cluster of N workers")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from judderlab.friction.materials import shipped_materials
    from judderlab.programme import default_programme, run_programme

    material = next(m for m in shipped_materials() if m.name == args.material)
    programme = default_programme()
    warnings.simplefilter("ignore")  # F6 has no 250 degC law: the map's clamp warning is expected

    t0 = time.perf_counter()
    run_programme(material, programme, engagements=30)
    warm = time.perf_counter() - t0

    runs = []
    result = None
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        result = run_programme(material, programme, engagements=args.engagements)
        runs.append(dict(seconds=time.perf_counter() - t0, plan=result.metadata["seconds_plan"],
                         bench=result.metadata["seconds_bench"]))
    best = min(runs, key=lambda r: r["seconds"])
    n = len(result)
    e = result.engagements
    err = float(np.nanmax(np.abs(e["R_Nms"] - e["R_lin_Nms"])))

    dask = None
    if args.workers:
        from judderlab.scaleout import dask_client

        with dask_client(workers=args.workers) as client:
            run_programme(material, programme, engagements=30, client=client)  # workers load the kernels
            t0 = time.perf_counter()
            remote = run_programme(material, programme, engagements=args.engagements, client=client)
            t_dask = time.perf_counter() - t0
        same = all(np.array_equal(remote.engagements[k], e[k]) for k in ("R_Nms", "plate_degC", "verdict"))
        dask = dict(workers=args.workers, seconds=t_dask, engagements_per_s=n / t_dask, identical=bool(same))

    port = _scipy_port()
    g = port.draw(args.scipy)
    t0 = time.perf_counter()
    R_scipy = np.array([port.scipy_engagement(x) for x in g])
    t_scipy = time.perf_counter() - t0
    scipy_rate = args.scipy / t_scipy
    rate = n / best["seconds"]

    report = dict(
        machine=f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.2f}",
        material=material.name, engagements=n, warmup_seconds=warm, runs=runs, best_seconds=best["seconds"],
        engagements_per_s=rate, max_abs_R_minus_R_lin=err, programme_hours=result.metadata["programme_hours"],
        scipy=dict(engagements=args.scipy, seconds=t_scipy, engagements_per_s=scipy_rate,
                   max_abs_R_error=float(np.max(np.abs(R_scipy + port.FACTOR * g)))),
        ratio=rate / scipy_rate, target_seconds=5.0, target_met=best["seconds"] < 5.0, dask=dask,
        stages=[dict(stage=s.stage, share_judder_prone=s.share_judder_prone, R_median_Nms=s.R_median_Nms)
                for s in result.stages],
    )
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"machine: {report['machine']}; warm-up {warm:.1f} s")
    print()
    print("| run | engagements | total [s] (fastest of runs) | thermal plan [s] | bench chunks [s] | engagements/s "
          "| max abs(R - R_lin) [N m s/rad] | vs scipy port | target < 5 s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    times = ", ".join(f"{r['seconds']:.2f}" for r in runs)
    print(f"| default programme, {material.name}, in-process | {n:,} | {best['seconds']:.2f} "
          f"({times}) | {best['plan']:.2f} | {best['bench']:.2f} "
          f"| {rate:,.0f} | {err:.1e} | {report['ratio']:,.0f}x | {'met' if report['target_met'] else 'NOT met'} |")
    s = report["scipy"]
    print(f"| scipy port (solve_ivp RK45 rtol 1e-8 + least_squares fits), one at a time | {s['engagements']} | "
          f"{s['seconds']:.2f} | | | {s['engagements_per_s']:.2f} | {s['max_abs_R_error']:.1e} | 1x | |")
    if dask:
        print(f"| the same on a local Dask cluster, {dask['workers']} workers x 1 thread | {n:,} | {dask['seconds']:.2f} "
              f"| | | {dask['engagements_per_s']:,.0f} | identical to in-process: {dask['identical']} | | |")
    print()
    print(f"simulated bench time: {report['programme_hours']:,.0f} h "
          f"({report['programme_hours'] / 24:.0f} days)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
