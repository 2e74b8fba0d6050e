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
   converges), 4.31 s each (ramp 0.3 s, slip 2 s, open 0.01 s, ring-down 2 s). Timed
   at the kernel's default step dt = 1 ms with the bar angle sampled every 2 ms (59
   samples per period), at dt = 2 ms sampled every 4 ms (29 per period): RK4 at
   omega h = 0.107 is still far inside its stability region and its numerical damping,
   ~(omega h)^6/144 per step, is ~4e-7 N m s/rad -- and at dt = 5 ms sampled every
   10 ms (12 per period, omega h = 0.27; measured error 5.5e-5 N m s/rad, against the
   issue's 0.002). Accuracy: max |R - R_lin| over the batch, R_lin = -i F_n r_m^2 mu'.
3. **Direct scipy port** of the same engagement: the bench's equation of motion written
   as an ``f(t, y)`` for ``scipy.integrate.solve_ivp`` (RK45, rtol = 1e-8,
   atol = 1e-10, integrated piecewise between the normal-force breakpoints, output every
   2 ms), then the same two damping fits with ``scipy.optimize.least_squares``
   (:func:`judderlab.bench.damping_sinusoid_fit`), one engagement at a time; the ratio
   is engagements per second of the bench over those of the port.

Run:  .venv/bin/python benchmarks/bench_bench.py [--engagements 60000] [--scipy 20] [--json]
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


def programme(n, dt, output_interval):
    from judderlab.bench import BenchCase, run_bench
    from judderlab.friction import LinearFriction

    g = draw(n)
    cases = [BenchCase("spread", f"{k}", LinearFriction(MU0, float(x)), W_MOTOR) for k, x in enumerate(g)]
    t0 = time.perf_counter()
    result = run_bench(cases, damping=C_LIMIT, traces=False, dt=dt, output_interval=output_interval)
    total = time.perf_counter() - t0
    R = np.array([c.R for c in result.cases])
    R_lin = -FACTOR * g
    err = np.abs(R - R_lin)
    tol = np.maximum(0.02 * np.abs(R_lin), 0.002)
    steps = round(4.31 / dt)
    return dict(engagements=n, dt=dt, output_interval=output_interval, seconds_total=total,
                kernel_ns_per_member_step=result.metadata["seconds_simulation"] / (n * steps) * 1e9,
                seconds_simulation=result.metadata["seconds_simulation"],
                seconds_estimation=result.metadata["seconds_estimation"],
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
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from judderlab.bench import BenchCase, run_bench
    from judderlab.friction import LinearFriction

    t0 = time.perf_counter()  # numba compile or cache load of the kernel and the fits
    run_bench([BenchCase("w", "w", LinearFriction(MU0, -0.003))], damping=0.1, traces=False)
    warm = time.perf_counter() - t0

    matrix = default_matrix()
    runs = [programme(args.engagements, 1e-3, 2e-3), programme(args.engagements, 2e-3, 4e-3),
            programme(args.engagements, 5e-3, 1e-2)]

    g = draw(args.scipy)
    t0 = time.perf_counter()
    R_scipy = np.array([scipy_engagement(x) for x in g])
    t_scipy = time.perf_counter() - t0
    scipy_rate = args.scipy / t_scipy
    scipy_err = float(np.max(np.abs(R_scipy + FACTOR * g)))

    report = dict(
        machine=f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.2f}",
        warmup_seconds=warm, default_matrix=matrix, programme=runs,
        scipy=dict(engagements=args.scipy, seconds=t_scipy, engagements_per_s=scipy_rate,
                   max_abs_R_error=scipy_err,
                   ratio_dt1ms=runs[0]["engagements_per_s"] / scipy_rate,
                   ratio_dt2ms=runs[1]["engagements_per_s"] / scipy_rate),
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
    print("| programme batch | dt / sampling | engagements | total [s] | kernel [s] (ns/member-step, wall) "
          "| estimators [s] | engagements/s | max abs(R - R_lin) [N m s/rad] | within issue tolerance | vs scipy port |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r, ratio in zip(runs, (report["scipy"]["ratio_dt1ms"], report["scipy"]["ratio_dt2ms"])):
        print(f"| mu' ~ U(-0.01, 0.01) s/m, 0.363 N m s/rad | {r['dt'] * 1e3:g} ms / {r['output_interval'] * 1e3:g} ms "
              f"| {r['engagements']:,} | "
              f"{r['seconds_total']:.2f} | {r['seconds_simulation']:.2f} ({r['kernel_ns_per_member_step']:.0f}) | "
              f"{r['seconds_estimation']:.2f} | "
              f"{r['engagements_per_s']:,.0f} | {r['max_abs_R_error']:.1e} | "
              f"{r['within_issue_tolerance']:,} / {r['engagements']:,} | {ratio:,.0f}x |")
    s = report["scipy"]
    print(f"| scipy port (solve_ivp RK45 rtol 1e-8 + least_squares fits), one at a time | adaptive | "
          f"{s['engagements']} | {s['seconds']:.2f} | | | {s['engagements_per_s']:.2f} | "
          f"{s['max_abs_R_error']:.1e} | | 1x |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
