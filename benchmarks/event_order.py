"""Convergence of quantities integrated across clutch events in the batch kernel.

The batch kernel locates every event inside its RK4 step (docs/engine.md, "Batched
kernel"), so integrals that run across stick, breakaway and closing events - the slip
energy of each clutch, the time each clutch spends stuck - should converge at RK4's
order 4 in dt. This script runs the shipped models with events inside steps -
examples/breakaway_chain.toml (four inertias, three clutches, 12 events of every kind,
most of them between step points), examples/judder_bench.toml (slip from the closing at t = 0 to the
opening at 2.11 s) and examples/three_clutches.toml - on the batch
kernel at several steps and on the reference integrator (DOP853, rtol = atol = 1e-12)
and prints the errors and the observed order log2(err(2 dt) / err(dt)) as Markdown
tables. The output interval is 8 ms so that every step divides it (a step longer than
the output interval would be cut to it).

Run:  .venv/bin/python benchmarks/event_order.py [--json]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from judderlab.drivetrain import simulate
from judderlab.drivetrain.modelfile import load_model

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
MODELS = (("breakaway_chain.toml", 2.0), ("judder_bench.toml", 2.5), ("three_clutches.toml", 2.0))  # [s]
STEPS = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)  # [s]
OUTPUT = 8e-3  # [s]


def stuck_time(res, t_end):
    """Time each clutch spends stuck over the run, from the event log. [s]"""
    out = {}
    for name in res.dissipated:
        total, since = 0.0, None
        for e in res.events:
            if e.component != name:
                continue
            if e.mode == 0 and since is None:
                since = e.time
            elif e.mode != 0 and since is not None:
                total += e.time - since
                since = None
        out[name] = total + (t_end - since if since is not None else 0.0)
    return out


def measure(name, t_end):
    net = load_model(EXAMPLES / name).network
    ref = simulate(net, t_end=t_end, output_interval=OUTPUT, solver="reference", rtol=1e-12, atol=1e-12)
    e_ref, s_ref = ref.dissipated, stuck_time(ref, t_end)
    rows = []
    for dt in STEPS:
        bat = simulate(net, t_end=t_end, output_interval=OUTPUT, solver="batch", dt=dt)
        assert abs(bat.metadata["dt"] - dt) < 1e-15, bat.metadata["dt"]
        same = [(e.component, e.kind, e.mode) for e in bat.events] == [(e.component, e.kind, e.mode)
                                                                        for e in ref.events]
        e_err = sum(abs(bat.dissipated[k] - v) for k, v in e_ref.items())
        s_err = sum(abs(v - s_ref[k]) for k, v in stuck_time(bat, t_end).items())
        t_err = max((abs(a.time - b.time) for a, b in zip(bat.events, ref.events)), default=0.0)
        rows.append(dict(dt=dt, same_events=same, energy_error=e_err, stuck_time_error=s_err, event_time_error=t_err))
    for prev, row in zip(rows, rows[1:]):
        for key in ("energy_error", "stuck_time_error"):
            row[key.replace("error", "order")] = (math.log2(prev[key] / row[key])
                                                   if row[key] > 0 and prev[key] > 0 else float("nan"))
    return dict(model=name, t_end=t_end, events=len(ref.events), energy=sum(e_ref.values()), rows=rows)


def table(rep):
    lines = [f"{rep['model']}, {rep['t_end']} s, {rep['events']} events, total slip energy "
             f"{rep['energy']:.6g} J (reference DOP853 rtol = atol = 1e-12)", "",
             "| dt [ms] | same events | max event-time error [s] | slip-energy error [J] | order | "
             "stuck-time error [s] | order |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in rep["rows"]:
        eo, so = r.get("energy_order"), r.get("stuck_time_order")
        lines.append(f"| {r['dt'] * 1e3:g} | {'yes' if r['same_events'] else 'no'} | {r['event_time_error']:.1e} | "
                     f"{r['energy_error']:.2e} | {'' if eo is None else f'{eo:.2f}'} | "
                     f"{r['stuck_time_error']:.2e} | {'' if so is None else f'{so:.2f}'} |")
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    reps = [measure(name, t_end) for name, t_end in MODELS]
    print(json.dumps(reps, indent=2) if a.json else "\n\n".join(table(r) for r in reps))


if __name__ == "__main__":
    main()
