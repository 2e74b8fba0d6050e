"""Throughput of the friction identification (issue 4): a 3,000-engagement record.

The record is the thesis's wear programme (thesis §5.3, ch. 6): 3000 engagements of 25 kJ each
(74 MJ), KDK24 defaults (2.0 kg m^2, 1500 rpm, Ø200/Ø134 mm facing, i = 2), engagement
start temperature about 170 °C, sampled at 50 Hz. It is synthesised with
:func:`judderlab.dyno.synthesize_engagements` from a linear law mu = 0.43 - 0.003 v with
realistic imperfections (seeded): per-engagement scatter of mu0 (0.005) and of the
gradient (0.001 s/m), clamp load 1800 ± 100 N (1 sd, so the thesis's ± 200 N is 2 sd),
2 % torque-sensor noise, 0.05 rad/s speed pick-up quantisation; the pressure-plate
cooling time 165 s (C (170 - 25) K over the mean power, J omega^2 / 2 per 7 s cycle)
holds the start temperature near 170 °C over the run. It is written as NI TDMS (time,
motor and disc speed, torque, normal force, temperature) to a temporary folder.

Timed, one after the other (the target, < 10 s, covers steps 1-3; synthesis and the
outputs are reported separately):

1. **read**: ``judderlab.io.read(path)`` (TDMS reader, units and checks).
2. **segment + points + stats**: the parts of
   :func:`judderlab.identify.analyse_record` (``segment_engagements``, ``mu_points`` and
   ``engagement_stats`` per engagement), normal force as recorded.
3. **fits**: ``fit_condition`` (linear) on 30 blocks of 100 engagements (the thesis's
   100 engagements per condition): 3000 per-engagement fits and 30 pooled ones; then a
   pooled ``fit_linear_lstsq`` and ``select_model`` (linear vs polynomial F-test) over
   all points.
4. outputs (not in the target): the per-engagement CSV
   (:func:`judderlab.identify.export.write_engagements_csv`) and a mu(v) PNG of the first
   block (:mod:`judderlab.identify.plots`).

Run:  .venv/bin/python benchmarks/bench_identify.py [--engagements 3000] [--keep DIR] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

MU0, GRADIENT = 0.43, -0.003
BLOCK = 100
TARGET_SECONDS = 10.0


CHUNK = 250  # engagements per synthesize_engagements call (see SyntheticChunks below)


class SyntheticChunks:
    """The record of ``n`` engagements, synthesised ``CHUNK`` at a time and concatenated.

    One ``synthesize_engagements`` call of all 3000 engagements runs out of memory here
    (its peak memory grows faster than linearly: ~0.5 GB for 250, ~1.5 GB for 500
    engagements; 3000 were killed on a 24 GB machine: ``dyno/synth.py`` calls
    ``res.column(...)[j]`` once per member, and each row view keeps a whole (batch, n_out)
    copy alive, memory ~ batch^2), so the programme is made of chunks, each seeded
    ``seed + k`` and starting at the temperature where the previous one ended; the time
    axis is rebuilt as one uniform 50 Hz grid.
    """

    def __init__(self, n, seed=2010):
        from judderlab.dyno import synthesize_engagements
        from judderlab.friction import LinearFriction

        parts, temperature = [], 170.0
        for k, start in enumerate(range(0, n, CHUNK)):
            part = synthesize_engagements(LinearFriction(MU0, GRADIENT), min(CHUNK, n - start), seed=seed + k,
                                          mu0_scatter=0.005, gradient_scatter=0.001, normal_force_scatter=100.0,
                                          torque_noise=0.02, speed_resolution=0.05,
                                          start_temperature=temperature, cooling_time=165.0)
            temperature = float(part.temperature[-1])
            parts.append(part)
        dt = 1.0 / parts[0].metadata["sample_rate"]
        for name in ("motor_speed", "disc_speed", "torque", "normal_force", "temperature"):
            setattr(self, name, np.concatenate([getattr(q, name) for q in parts]))
        self.time = np.arange(self.torque.size) * dt
        self.truth = tuple(t for q in parts for t in q.truth)
        self.parameters = parts[0].parameters


def synthesize(n, seed=2010):
    return SyntheticChunks(n, seed)


def run(n, folder: Path) -> dict:
    from judderlab.io import Record, read, write_tdms

    timings = {}
    t0 = time.perf_counter()
    syn = synthesize(n)
    timings["synthesis"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    path = folder / "wear_programme.tdms"
    write_tdms(path, Record(time=syn.time, motor_speed=syn.motor_speed, disc_speed=syn.disc_speed,
                            torque=syn.torque, normal_force=syn.normal_force, temperature=syn.temperature))
    timings["write TDMS"] = time.perf_counter() - t0
    p = syn.parameters
    energy_mj = sum(t.dissipated_energy for t in syn.truth) / 1e6

    from judderlab.drivetrain import mean_radius_uniform_wear
    from judderlab.identify import (
        engagement_stats,
        fit_condition,
        fit_linear_lstsq,
        mu_points,
        segment_engagements,
        select_model,
    )
    from judderlab.identify.record import RecordAnalysis

    # 1. read
    t0 = time.perf_counter()
    rec, meta = read(path)
    timings["read"] = time.perf_counter() - t0

    # 2. segment, points, stats (what analyse_record does, timed by part)
    args = (rec.time, rec.motor_speed, rec.disc_speed, rec.torque)
    t0 = time.perf_counter()
    seg = segment_engagements(*args)
    timings["segment"] = time.perf_counter() - t0
    r_m = float(mean_radius_uniform_wear(p.outer_radius, p.inner_radius))
    t0 = time.perf_counter()
    points = tuple(mu_points(*args, rec.normal_force, e, mean_radius=r_m, surfaces=p.surfaces,
                             sync_tolerance=seg.sync_tolerance) for e in seg)
    timings["mu points"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    stats = tuple(engagement_stats(*args, rec.temperature, e, outer_radius=p.outer_radius,
                                   inner_radius=p.inner_radius, surfaces=p.surfaces) for e in seg)
    timings["stats"] = time.perf_counter() - t0

    # 3. fits
    t0 = time.perf_counter()
    blocks = [fit_condition(points[k:k + BLOCK]) for k in range(0, len(points), BLOCK)]
    timings["fits per engagement + pooled per block"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    v_all = np.concatenate([q.v for q in points])
    mu_all = np.concatenate([q.mu for q in points])
    pooled, pooled_report = fit_linear_lstsq(v_all, mu_all)
    choice = select_model(v_all, mu_all)
    timings["pooled fit + model choice (all points)"] = time.perf_counter() - t0
    steps = ("read", "segment", "mu points", "stats", "fits per engagement + pooled per block",
             "pooled fit + model choice (all points)")
    target_total = sum(timings[s] for s in steps)

    # 4. outputs
    from judderlab.identify.export import write_engagements_csv
    from judderlab.identify.plots import plot_condition, save_figure

    analysis = RecordAnalysis(seg, points, stats, r_m)
    fits = [f for b in blocks for f in b.per_engagement]
    t0 = time.perf_counter()
    csv_path = write_engagements_csv(folder / "engagements.csv", analysis, fits=fits, inputs=[path])
    timings["per-engagement CSV"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    b0 = blocks[0]
    ax = plot_condition(points[:BLOCK], b0.pooled[0], condition=f"engagements 1-{BLOCK}", r2=b0.pooled[1].r2)
    png = save_figure(ax.figure, folder / "mu_v_block1.png")
    timings["mu(v) PNG (first block)"] = time.perf_counter() - t0

    true_grad = np.array([t.friction.gradient for t in syn.truth])
    mean_grad = np.mean([f[0]["gradient"] for f in fits])
    return dict(
        engagements=n, samples=int(rec.time.size), record_hours=float(rec.time[-1]) / 3600.0,
        file_mb=path.stat().st_size / 1e6, energy_mj=energy_mj,
        start_temperature_range=(float(min(s.start_temperature for s in stats)),
                                 float(max(s.start_temperature for s in stats))),
        complete=len(seg.engagements), incomplete=len(seg.incomplete), points=int(v_all.size),
        true_mean_gradient=float(true_grad.mean()), mean_engagement_gradient=float(mean_grad),
        pooled_gradient=pooled["gradient"], pooled_mu0=pooled["mu0"], model=choice.model,
        model_p_value=choice.p_value, timings=timings, target_steps=list(steps),
        target_seconds=target_total, within_target=target_total < TARGET_SECONDS,
        max_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        csv=str(csv_path), png=str(png), tdms=str(path),
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engagements", type=int, default=3000, help="engagements in the record")
    ap.add_argument("--keep", type=Path, default=None, help="write the record and outputs here (kept)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    command = " ".join([".venv/bin/python", "benchmarks/bench_identify.py", *(argv if argv is not None
                                                                             else sys.argv[1:])])
    if args.keep is not None:
        args.keep.mkdir(parents=True, exist_ok=True)
        report = run(args.engagements, args.keep)
    else:
        with tempfile.TemporaryDirectory(prefix="bench_identify_") as tmp:
            report = run(args.engagements, Path(tmp))
    report["machine"] = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                         f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.2f}")
    report["command"] = command
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    r = report
    print(f"command: {command}")
    print(f"machine: {r['machine']}")
    print(f"record: {r['engagements']:,} engagements, {r['samples']:,} samples at 50 Hz "
          f"({r['record_hours']:.2f} h), {r['energy_mj']:.1f} MJ dissipated, TDMS {r['file_mb']:.0f} MB; "
          f"start temperatures {r['start_temperature_range'][0]:.0f}-{r['start_temperature_range'][1]:.0f} °C")
    print(f"found: {r['complete']:,} complete, {r['incomplete']} incomplete, {r['points']:,} mu(v) points; "
          f"mean per-engagement mu' {r['mean_engagement_gradient']:+.5f} s/m (truth mean "
          f"{r['true_mean_gradient']:+.5f}), pooled mu = {r['pooled_mu0']:.4f} {r['pooled_gradient']:+.5f} v, "
          f"model {r['model']} (F-test p = {r['model_p_value']:.2g}); peak RSS {r['max_rss_mb']:.0f} MB")
    print()
    print("| step | seconds | in target |")
    print("| --- | --- | --- |")
    for name, sec in r["timings"].items():
        print(f"| {name} | {sec:.2f} | {'yes' if name in r['target_steps'] else 'no'} |")
    print(f"| **read + segment + points + stats + fits** | **{r['target_seconds']:.2f}** | target < "
          f"{TARGET_SECONDS:g} s: {'met' if r['within_target'] else 'NOT met'} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
