"""A 100 x 100 judder map by batched simulation, against a direct scipy port of the same model.

Map (Maucher's Fig. 38 on the judder bench, thesis §4.4-§5.2): machine damping 0.01-0.4
N m s/rad x friction gradient -0.02..+0.02 s/m, 100 x 100 = 10,000 engagements of the
bench preset of ``judderlab map`` (clamp load ramped to 1800 N in 0.3 s and held,
motor at 500 rpm, mu = 0.5 + mu' v), 2.3 s each, the bar angle sampled every 2 ms and its
growth rate d ln A/dt measured over whole periods of 0.4-2.3 s
(:func:`judderlab.analysis.maps.parameter_map`).

* map: the whole ``parameter_map`` call with the linear analysis switched off (batch
  build, kernel at the engine's default step of 1 ms on all cores, growth estimation),
  then the linear analysis of every point on its own.
* scipy port: the same bench equations hand-written for ``scipy.integrate.solve_ivp``
  (RK45, ``max_step`` = 1 ms: the direct port of the kernel's fixed step; and RK45
  adaptive at rtol 1e-6), one engagement at a time, with the same growth estimator, on
  ``--scipy`` map points that stay slipping (the plain port has no stick-slip logic);
  its time for the whole map is extrapolated from the time per engagement.

Run:  .venv/bin/python benchmarks/bench_map.py [--n 100] [--scipy 10] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time

import numpy as np

J, K, SURFACES, R_M, F_MAX, T_RAMP, MU0 = 0.035, 100.0, 2, 0.0845, 1800.0, 0.3, 0.5
W_MOTOR = 500.0 * 2.0 * math.pi / 60.0
T_END, OUT = 2.3, 2e-3


def scipy_port(damping, gradient, **options):
    """The bench map model as a plain solve_ivp right-hand side; the bar angle every 2 ms."""
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        theta, w = y
        force = F_MAX * min(t / T_RAMP, 1.0)
        w_rel = W_MOTOR - w
        mu = MU0 + gradient * R_M * abs(w_rel)
        tau = math.copysign(SURFACES * force * R_M * mu, w_rel)
        return [w, (tau - K * theta - damping * w) / J]

    t_eval = np.linspace(0.0, T_END, round(T_END / OUT) + 1)
    sol = solve_ivp(rhs, (0.0, T_END), [0.0, 0.0], t_eval=t_eval, **options)
    if not sol.success:
        raise RuntimeError(sol.message)
    return t_eval, sol.y[0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="points per axis (n x n map)")
    ap.add_argument("--scipy", type=int, default=10, help="map points run on the scipy port")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from judderlab.analysis.maps import linear_growth, parameter_map, parse_axis
    from judderlab.analysis.presets import map_preset
    from judderlab.analysis.timedomain import envelope_growth

    p = map_preset("bench")
    x = parse_axis(f"damping=0.01:0.4:{args.n}", p.axes)
    y = parse_axis(f"gradient=-0.02:0.02:{args.n}", p.axes, "--y")
    parameter_map(p, parse_axis("damping=0.01:0.4:2", p.axes), parse_axis("gradient=-0.02:0.02:2", p.axes),
                  linear=False)  # warm-up: numba compile or cache load

    t0 = time.perf_counter()
    res = parameter_map(p, x, y, linear=False)
    t_map = time.perf_counter() - t0
    X, Y = np.meshgrid(x.values, y.values)
    t0 = time.perf_counter()
    gl = linear_growth(p.network, {x.path: X.ravel(), y.path: Y.ravel()}, time=p.window[0]).reshape(X.shape)
    t_lin = time.perf_counter() - t0
    agree = float(np.mean(np.sign(res.growth_sim) == np.sign(gl)))
    status, counts = np.unique(res.status, return_counts=True)

    ok = np.flatnonzero(res.status.ravel() == "ok")
    rng = np.random.default_rng(2010)
    pick = rng.choice(ok, size=min(args.scipy, ok.size), replace=False)
    settings = {"RK45 max_step=1ms rtol=1e-6 (direct port of the fixed step)":
                {"method": "RK45", "rtol": 1e-6, "atol": 1e-9, "max_step": 1e-3},
                "RK45 rtol=1e-6 atol=1e-9 (adaptive)": {"method": "RK45", "rtol": 1e-6, "atol": 1e-9}}
    rows = []
    n_points = X.size
    for name, opts in settings.items():
        t0 = time.perf_counter()
        sols = [scipy_port(X.ravel()[i], Y.ravel()[i], **opts) for i in pick]
        dt = time.perf_counter() - t0
        g_port = np.array([envelope_growth(t, th[None, :], 1.0 / p.frequency_hz, p.window)[0][0] for t, th in sols])
        err = float(np.max(np.abs(g_port - res.growth_sim.ravel()[pick])))
        per = dt / len(pick)
        rows.append({"setting": name, "seconds_per_engagement": per, "map_seconds_extrapolated": per * n_points,
                         "speedup": per * n_points / t_map, "max_growth_difference_per_s": err})

    report = {
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                f"Python {platform.python_version()}",
        "points": n_points, "map_seconds": t_map, "target_seconds": 60.0, "met": t_map < 60.0,
        "linear_seconds": t_lin, "verdict_agreement": agree,
        "status_counts": {str(k): int(v) for k, v in zip(status, counts)}, "scipy": rows,
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"machine: {report['machine']}")
    print(f"map {args.n} x {args.n} = {n_points} engagements by batched simulation: {t_map:.2f} s "
          f"(target < 60 s: {'met' if report['met'] else 'NOT met'})")
    print(f"linear analysis of every point: {t_lin:.2f} s; stable/unstable verdicts agree on "
          f"{100 * agree:.1f} % of the points; statuses {report['status_counts']}")
    print("| scipy port setting | s per engagement | whole map (extrapolated) | map speed-up | "
          "max growth difference [1/s] |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['setting']} | {r['seconds_per_engagement']:.3f} | {r['map_seconds_extrapolated']:.0f} s | "
              f"{r['speedup']:,.0f}x | {r['max_growth_difference_per_s']:.1e} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
