"""Throughput of the virtual judder bench (issue 3), against a direct scipy port.

Three measurements, one run:

1. **Default matrix, end to end**: the shipped thesis materials F6, F8, F9 x their
   conditions with numbers (4 + 3 + 3) x 200/500/800 rpm = 30 cases, each escalated over
   the 11 damping levels (330 engagements in one kernel batch), damping estimated by
   both estimators, R, verdicts, plus the re-run that records the 30 time traces
   (``run_bench``); and the same through the command line (``judderlab bench --json``,
   in-process).
2. **60,000 engagements** - the size of the real bench programme - as one batch: linear
   laws mu = 0.43 + mu' v with mu' drawn uniformly from -0.01 .. +0.01 s/m (seeded), at
   500 rpm and the design-limit damping 0.363 N m s/rad (so that every engagement
   converges), 4.31 s each (ramp 0.3 s, slip 2 s, open 0.01 s, ring-down 2 s), through
   ``run_bench`` (the fused bench kernel, judderlab.bench._fused_kernel). Timed, best of
   ``--repeat`` runs after a warm-up, at the kernel's default step dt = 1 ms with the bar
   angle the estimators fit sampled every 10 ms (11.7 samples per bar period; the fit's
   model is exact for a linear law, so the sampling changes R by round-off only - the
   run measures it against the 2 ms sampling), at dt = 2 ms sampled every 10 ms, and
   at dt = 1 ms sampled every 2 ms, the setting of the earlier measurements, and (one run)
   at run_bench's defaults, dt = 1 ms sampled every 1 ms.
   Accuracy: max |R - R_lin| over the batch, R_lin = -i F_n r_m^2 mu', and the largest
   change of R against the dt = 1 ms / 2 ms run (same draws).
3. **Direct scipy port** of the same engagement: the bench's equation of motion written
   as an ``f(t, y)`` for ``scipy.integrate.solve_ivp`` (RK45, rtol = 1e-8,
   atol = 1e-10, integrated piecewise between the normal-force breakpoints, output every
   2 ms), then the same two damping fits with ``scipy.optimize.least_squares``
   (:func:`judderlab.bench.damping_sinusoid_fit`), one engagement at a time; the ratio
   is engagements per second of the bench over those of the port.

Run:  .venv/bin/python benchmarks/bench_bench.py [--engagements 60000] [--scipy 20] [--repeat 5]
      [--generic] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import platform
import time

import numpy as np

RPM = 2.0 * math.pi / 60.0
J, K, R_M, SURFACES, F_N, MU0 = 0.035, 100.0, 0.0845, 2, 1800.0, 0.43
W_MOTOR = 500.0 * RPM
C_LIMIT = 0.363
FACTOR = SURFACES * F_N * R_M**2  # i F_n r_m^2 = 25.7 N m^2


def draw(n, seed=2010):
    return np.random.default_rng(seed).uniform(-0.01, 0.01, n)


def default_matrix():
    from judderlab.bench import cases_from_materials, run_bench
    from judderlab.cli import main
    from judderlab.friction.materials import shipped_materials

    cases = cases_from_materials(shipped_materials(), speeds=[200 * RPM, 500 * RPM, 800 * RPM])
    t0 = time.perf_counter()
    result = run_bench(cases)
    t_lib = time.perf_counter() - t0
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        status = main(["bench", "--speed", "200rpm", "--speed", "500rpm", "--speed", "800rpm", "--json"])
    t_cli = time.perf_counter() - t0
    assert status == 0
    err = max(abs(c.R - c.R_lin) for c in result.cases)
    return dict(cases=len(cases), engagements=result.metadata["engagements"], seconds_library=t_lib,
                seconds_cli=t_cli, seconds_simulation=result.metadata["seconds_simulation"],
                seconds_estimation=result.metadata["seconds_estimation"],
                seconds_traces=result.metadata["seconds_traces"], max_abs_R_error=err)


def programme(n, dt, output_interval, repeat=1, fused=True):
    """Best of ``repeat`` runs of the n-engagement batch; the report and R per engagement."""
    from judderlab.bench import BenchCase, run_bench
    from judderlab.bench import run as prog
    from judderlab.friction import LinearFriction

    g = draw(n)
    cases = [BenchCase("spread", f"{k}", LinearFriction(MU0, float(x)), W_MOTOR) for k, x in enumerate(g)]
    times, best, result = [], None, None
    saved, prog._FUSED = prog._FUSED, fused
    try:
        for _ in range(repeat):
            result = None  # free the previous run's results first
            t0 = time.perf_counter()
            result = run_bench(cases, damping=C_LIMIT, traces=False, dt=dt, output_interval=output_interval)
            times.append(time.perf_counter() - t0)
            if times[-1] == min(times):
                best = result.metadata
    finally:
        prog._FUSED = saved
    total = min(times)
    R = np.array([c.R for c in result.cases])
    R_lin = -FACTOR * g
    err = np.abs(R - R_lin)
    tol = np.maximum(0.02 * np.abs(R_lin), 0.002)
    steps = round(4.31 / dt)
    return R, dict(engagements=n, dt=dt, output_interval=output_interval, fused=fused, seconds_total=total,
                seconds_runs=times,
                kernel_ns_per_member_step=best["seconds_simulation"] / (n * steps) * 1e9,
                seconds_simulation=best["seconds_simulation"],
                seconds_estimation=best["seconds_estimation"],
                engagements_per_s=n / total, converged=int(sum(c.converged for c in result.cases)),
                max_abs_R_error=float(np.nanmax(err)), within_issue_tolerance=int(np.sum(err <= tol)),
                not_measurable=int(np.sum(~np.isfinite(R))))


def scipy_engagement(gradient, damping=C_LIMIT, output_interval=2e-3):
    """One bench engagement as a plain solve_ivp port, then the two damping fits; returns R."""
    from scipy.integrate import solve_ivp

    from judderlab.bench import damping_sinusoid_fit

    t_ramp, t_open, t_free, t_end = 0.3, 2.3, 2.31, 4.31

    def force(t):
        if t < t_ramp:
            return F_N * t / t_ramp
        if t < t_open:
            return F_N
        if t < t_free:
            return F_N * (t_free - t) / (t_free - t_open)
        return 0.0

    def rhs(t, y):
        theta, w = y
        slip = W_MOTOR - w  # > 0 while the motor drags the disc (it never sticks at 0.363)
        tau = SURFACES * force(t) * R_M * (MU0 + gradient * R_M * abs(slip)) * math.copysign(1.0, slip)
        return [w, (tau - K * theta - damping * w) / J]

    ts, ys = [], []
    y0 = [0.0, 0.0]
    edges = [0.0, t_ramp, t_open, t_free, t_end]
    for a, b in zip(edges[:-1], edges[1:]):
        n = int(round((b - a) / output_interval))
        t_eval = a + output_interval * np.arange(n + 1)
        t_eval[-1] = b
        sol = solve_ivp(rhs, (a, b), y0, t_eval=t_eval, method="RK45", rtol=1e-8, atol=1e-10)
        assert sol.success, sol.message
        ts.append(sol.t if not ts else sol.t[1:])
        ys.append(sol.y[0] if not ys else sol.y[0][1:])
        y0 = sol.y[:, -1]
    t = np.concatenate(ts)
    theta = np.concatenate(ys)
    coupled = damping_sinusoid_fit(t, theta, J, window=(0.4, t_open))
    free = damping_sinusoid_fit(t, theta, J, window=(2.36, t_end))
    return -(coupled.damping - free.damping)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engagements", type=int, default=60_000, help="engagements in the programme batch")
    ap.add_argument("--scipy", type=int, default=20, help="engagements timed on the scipy port")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per setting, the fastest counts")
    ap.add_argument("--generic", action="store_true",
                    help="also time the headline setting once on the generic engine kernel (slow)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from judderlab.bench import BenchCase, run_bench
    from judderlab.friction import LinearFriction

    t0 = time.perf_counter()  # numba compile or cache load of the kernels and the estimators
    run_bench([BenchCase("w", "w", LinearFriction(MU0, -0.003))], damping=0.1, traces=False)
    run_bench([BenchCase("w", "w", LinearFriction(MU0, -0.003))], damping=0.1, traces=False, output_interval=1e-2)
    warm = time.perf_counter() - t0

    matrix = default_matrix()
    n = args.engagements
    R_ref, ref = programme(n, 1e-3, 2e-3, repeat=args.repeat)  # the earlier setting: the reference for R
    settings = [(1e-3, 1e-2), (2e-3, 1e-2)]
    runs = []
    for dt, oi in settings:
        R, rep = programme(n, dt, oi, repeat=args.repeat)
        rep["max_abs_R_change_vs_1ms_2ms"] = float(np.nanmax(np.abs(R - R_ref)))
        runs.append(rep)
    ref["max_abs_R_change_vs_1ms_2ms"] = 0.0
    runs.append(ref)
    R, rep = programme(n, 1e-3, 1e-3, repeat=1)  # run_bench's default step and sampling
    rep["max_abs_R_change_vs_1ms_2ms"] = float(np.nanmax(np.abs(R - R_ref)))
    runs.append(rep)
    if args.generic:
        R, rep = programme(n, 1e-3, 1e-2, repeat=1, fused=False)
        rep["max_abs_R_change_vs_1ms_2ms"] = float(np.nanmax(np.abs(R - R_ref)))
        runs.append(rep)

    g = draw(args.scipy)
    t0 = time.perf_counter()
    R_scipy = np.array([scipy_engagement(x) for x in g])
    t_scipy = time.perf_counter() - t0
    scipy_rate = args.scipy / t_scipy
    scipy_err = float(np.max(np.abs(R_scipy + FACTOR * g)))
    for r in runs:
        r["ratio_vs_scipy"] = r["engagements_per_s"] / scipy_rate
    head = runs[0]
    report = dict(
        machine=f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.2f}",
        warmup_seconds=warm, default_matrix=matrix, programme=runs,
        scipy=dict(engagements=args.scipy, seconds=t_scipy, engagements_per_s=scipy_rate,
                   max_abs_R_error=scipy_err),
        target=dict(seconds=5.0, setting=f"dt {head['dt'] * 1e3:g} ms, angle every {head['output_interval'] * 1e3:g} ms",
                    best_seconds=head["seconds_total"], met=bool(head["seconds_total"] < 5.0)),
    )
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    m = matrix
    print(f"machine: {report['machine']}; warm-up {warm:.1f} s")
    print()
    print(f"Default matrix ({m['cases']} cases = 3 materials x conditions x 3 speeds, {m['engagements']} "
          f"engagements with escalation, one batch): run_bench {m['seconds_library']:.2f} s "
          f"(kernel {m['seconds_simulation']:.2f} s, estimators {m['seconds_estimation']:.2f} s, traces "
          f"{m['seconds_traces']:.2f} s); `judderlab bench --json` {m['seconds_cli']:.2f} s; "
          f"max |R - R_lin| {m['max_abs_R_error']:.1e} N m s/rad")
    print()
    print("| programme batch | kernel | dt / sampling | engagements | total [s] (best; all runs) "
          "| kernel [s] (ns/member-step, wall) | estimators [s] | engagements/s | max abs(R - R_lin) "
          "[N m s/rad] | max abs(R - R(1 ms, 2 ms)) | within issue tolerance | vs scipy port |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in runs:
        all_runs = " / ".join(f"{x:.2f}" for x in r["seconds_runs"])
        print(f"| mu' ~ U(-0.01, 0.01) s/m, 0.363 N m s/rad | {'fused' if r['fused'] else 'generic'} "
              f"| {r['dt'] * 1e3:g} ms / {r['output_interval'] * 1e3:g} ms | {r['engagements']:,} | "
              f"**{r['seconds_total']:.2f}** ({all_runs}) | {r['seconds_simulation']:.2f} "
              f"({r['kernel_ns_per_member_step']:.1f}) | {r['seconds_estimation']:.2f} | "
              f"{r['engagements_per_s']:,.0f} | {r['max_abs_R_error']:.1e} | "
              f"{r['max_abs_R_change_vs_1ms_2ms']:.1e} | "
              f"{r['within_issue_tolerance']:,} / {r['engagements']:,} | {r['ratio_vs_scipy']:,.0f}x |")
    s = report["scipy"]
    print(f"| scipy port (solve_ivp RK45 rtol 1e-8 + least_squares fits), one at a time | scipy | adaptive / 2 ms | "
          f"{s['engagements']} | {s['seconds']:.2f} | | | {s['engagements_per_s']:.2f} | "
          f"{s['max_abs_R_error']:.1e} | | | 1x |")
    tg = report["target"]
    print()
    print(f"Target (issue 3): 60,000 engagements in under 5 s. Best at {tg['setting']}: "
          f"{tg['best_seconds']:.2f} s -> {'MET' if tg['met'] else 'NOT met'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
