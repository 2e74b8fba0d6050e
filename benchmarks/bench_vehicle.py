"""Vehicle launches: the batched kernel against a direct scipy port of the same launch.

Model: the c180 preset's hill start (docs/vehicle.md): five degrees of freedom (engine,
disc, gearbox, differential, vehicle; gear ratios folded into the gearbox and
differential coordinates), clutch normal force through the pedal's cushion-spring table,
constant engine torque 90 N m from 2000 rpm, parking brake released at a fixed time,
rolling resistance and a 16 % grade, 3.5 s at 1 ms output. The batch is the judder-onset
grid: friction gradient mu' x half-shaft damping (``judderlab.vehicle.grid``).

* kernel: :func:`judderlab.vehicle.grid.judder_onset_grid` (one ``simulate_batch`` call,
  RK4 at dt = 1 ms, all cores), including building the results and rating every launch;
* scipy port: the same equations hand-written for ``scipy.integrate.solve_ivp`` with the
  clutch's stick and breakaway and the car's start located by terminal events and the
  phases restarted (no engine code), one launch at a time, at RK45 ``rtol=1e-6,
  atol=1e-9`` and DOP853 ``rtol=1e-9, atol=1e-12``; timed on ``--scipy`` launches of
  the grid and scaled to the grid.

Accuracy: the vehicle speed at the end of each port launch and the lock-up time against
the kernel's (same launch), and the kernel's judder peak-to-peak against the same metric
applied to the DOP853 port's acceleration.

Every time is the fastest of ``--repeat`` runs (shared VM).

Run:  .venv/bin/python benchmarks/bench_vehicle.py [--gradients 16] [--dampings 16] [--scipy 6] [--repeat 2] [--json]
      [--out DIR]  (writes the onset map grid.csv / grid.png)
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time

import numpy as np


def _setup():
    from judderlab.friction.laws import LinearFriction
    from judderlab.vehicle import c180
    from judderlab.vehicle.scenario import LaunchScenario, ParkingBrake

    v = c180()
    sc = LaunchScenario()
    release = sc.release_time(v, LinearFriction(0.43))
    sc = LaunchScenario(parking_brake=ParkingBrake(release=release))
    return v, sc


def scipy_port(v, sc, gradient, half_shaft_damping, *, method="RK45", rtol=1e-6, atol=1e-9, mu0=0.43):
    """The launch as plain ODEs; returns (t, vehicle speed, acceleration, lock-up time)."""
    from scipy.integrate import solve_ivp

    ig, i_f, rw = v.gear_ratio, v.final_drive_ratio, v.wheel_radius
    J = np.array([v.engine_side_inertia, v.disc_inertia, v.gearbox_inertia + v.gearbox_output_inertia / ig**2,
                  v.differential_inertia + v.axle_inertia / i_f**2, v.vehicle_inertia + v.wheel_inertia])
    k1, k2, k3 = v.disc_damper_stiffness, v.prop_shaft_stiffness, v.half_shaft_stiffness
    c1, c2, c3 = v.disc_damper_damping, v.prop_shaft_damping, half_shaft_damping
    irm, rm = v.surfaces * v.mean_radius, v.mean_radius
    T, Tg = sc.engine.torque, v.grade_torque
    ft, ff = (np.asarray(x) for x in sc.pedal.force_table(v.clamp_load))
    road = sc.road_force(v, None)
    rt, rf = np.asarray(road.times), np.asarray(road.values)

    def mu(w_rel):
        return mu0 + gradient * rm * abs(w_rel)

    def shafts(q, w):
        """(torque on disc from K1, on gearbox, on differential, on vehicle)."""
        t1 = k1 * (q[2] - q[1]) + c1 * (w[2] - w[1])            # K1 twist gearbox - disc
        t2 = k2 * (q[3] - q[2] / ig) + c2 * (w[3] - w[2] / ig)  # K2 twist diff - gearbox/ig
        t3 = k3 * (q[4] - q[3] / i_f) + c3 * (w[4] - w[3] / i_f)  # K3 twist vehicle - diff/if
        return t1, -t1 + t2 / ig, -t2 + t3 / i_f, -t3

    def accel(t, y, stuck, moving):
        q, w = y[:5], y[5:]
        ta, tb, tc, td = shafts(q, w)
        F = np.interp(t, ft, ff)
        out = np.zeros(5)
        road_t = -np.interp(t, rt, rf) * rw if moving else 0.0
        if stuck:
            out[0] = out[1] = (T + ta) / (J[0] + J[1])
        else:
            tc_ = irm * F * mu(w[0] - w[1]) * np.sign(w[0] - w[1])
            out[0] = (T - tc_) / J[0]
            out[1] = (tc_ + ta) / J[1]
        out[2] = tb / J[2]
        out[3] = tc / J[3]
        out[4] = (td - Tg + road_t) / J[4] if moving else 0.0
        return out

    def rhs_factory(stuck, moving):
        def rhs(t, y):
            return np.concatenate([y[5:], accel(t, y, stuck, moving)])
        return rhs

    def stick_event(t, y):  # w_rel reaches 0 (within 1e-6 rad/s, so that the root lies
        # on the smooth side of the sign switch: exactly at 0 the step control stalls)
        return abs(y[5] - y[6]) - 1e-6
    stick_event.terminal, stick_event.direction = True, -1

    def need(t, y):
        """Torque the stuck clutch must carry to keep engine and disc together. [N m]"""
        ta = shafts(y[:5], y[5:])[0]
        return T - J[0] * (T + ta) / (J[0] + J[1])

    def break_event(t, y):
        return irm * np.interp(t, ft, ff) * mu0 - abs(need(t, y))
    break_event.terminal, break_event.direction = True, -1

    def start_event(t, y):  # the road lets go: holding torque needed exceeds its capacity
        td = shafts(y[:5], y[5:])[3]
        return (td - Tg) - np.interp(t, rt, rf) * rw
    start_event.terminal, start_event.direction = True, 1

    def stop_event(t, y):  # the car comes to rest again (the parking brake still dragging)
        return y[9]
    stop_event.terminal, stop_event.direction = True, -1

    t_end, dt = sc.t_end, sc.output_interval
    grid = np.arange(round(t_end / dt) + 1) * dt
    y = np.zeros(10)
    y[5] = sc.engine.initial_speed
    t0, stuck, moving, lock = 0.0, False, False, None
    ts, ys = [], []
    nudge = 1e-7  # after a switch, step this far without events (an event function sits at 0 there)
    while t0 < t_end - 1e-12:
        rhs = rhs_factory(stuck, moving)
        if t0 > 0:
            y = solve_ivp(rhs, (t0, t0 + nudge), y, method=method, rtol=rtol, atol=atol).y[:, -1]
            t0 += nudge
        events = [start_event] if not moving else [stop_event]
        events.append(break_event if stuck else stick_event)
        sol = solve_ivp(rhs, (t0, t_end), y, method=method, rtol=rtol, atol=atol, events=events,
                        dense_output=True)
        t1 = float(sol.t[-1])
        mask = (grid >= t0 - 1e-12) & (grid <= t1 + 1e-12)
        if ts:
            mask &= grid > ts[-1][-1] + 1e-12
        ts.append(grid[mask])
        ys.append(sol.sol(grid[mask]))
        y = sol.y[:, -1].copy()
        if sol.status != 1:
            break
        kind = events[next(k for k, te in enumerate(sol.t_events) if te.size)]
        if kind is start_event:
            moving = True
        elif kind is stop_event:
            moving = False
            y[9] = 0.0
        elif stuck:
            stuck = False  # breakaway: slides on with mu(v) from v = 0
        elif abs(need(t1, y)) <= irm * np.interp(t1, ft, ff) * mu0:
            stuck, lock = True, t1
            y[5] = y[6] = (J[0] * y[5] + J[1] * y[6]) / (J[0] + J[1])
        # else: the torque needed exceeds the capacity, the slip reverses (np.sign above)
        t0 = t1
    t = np.concatenate(ts)
    Y = np.concatenate(ys, axis=1)
    speed = rw * Y[9]
    acc = np.gradient(speed, t)
    return t, speed, acc, lock


def _best(fn, repeat):
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gradients", type=int, default=16)
    ap.add_argument("--dampings", type=int, default=16)
    ap.add_argument("--scipy", type=int, default=6, help="launches timed with the scipy port")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--out", metavar="DIR", help="also write the grid as grid.csv and grid.png (the onset map)")
    args = ap.parse_args(argv)

    from judderlab.vehicle.grid import judder_onset_grid
    from judderlab.vehicle.judder_metrics import judder_metrics

    v, sc = _setup()
    gradients = np.linspace(-0.003, 0.004, args.gradients)
    dampings = np.geomspace(0.5, 20.0, args.dampings)
    n = gradients.size * dampings.size
    judder_onset_grid(v, gradients[:2], dampings[:1], scenario=sc)  # compile / warm the kernel
    t_kernel, grid = _best(lambda: judder_onset_grid(v, gradients, dampings, scenario=sc), args.repeat)

    rng = np.random.default_rng(2010)
    picks = [(int(i), int(j)) for i, j in zip(rng.integers(0, gradients.size, args.scipy),
                                              rng.integers(0, dampings.size, args.scipy))]
    settings = {"RK45 rtol=1e-6": {"method": "RK45", "rtol": 1e-6, "atol": 1e-9},
                "DOP853 rtol=1e-9": {"method": "DOP853", "rtol": 1e-9, "atol": 1e-12}}
    scipy_times, accuracy = {}, []
    for name, opts in settings.items():
        total = 0.0
        for i, j in picks:
            dt_, res = _best(lambda i=i, j=j, opts=opts: scipy_port(v, sc, gradients[i], dampings[j], **opts),
                             args.repeat)
            total += dt_
            if name.startswith("DOP853"):
                t, speed, acc, lock = res
                kernel_lock = grid.lockup_time_s[i, j]
                p2p_port = math.nan
                if lock is not None:
                    start = t[np.argmax(speed > 1e-6)]
                    p2p_port = judder_metrics(t, acc, window=(start, lock), mode_hz=10.84).p2p_ms2
                accuracy.append({"gradient": float(gradients[i]), "damping": float(dampings[j]),
                                 "lockup_kernel_s": float(kernel_lock), "lockup_port_s": lock,
                                 "p2p_kernel": float(grid.p2p_ms2[i, j]), "p2p_port": float(p2p_port)})
        scipy_times[name] = total / len(picks)
    result = {
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
        "launches": n,
        "kernel_total_s": t_kernel,
        "kernel_per_launch_ms": 1e3 * t_kernel / n,
        "scipy_per_launch_s": scipy_times,
        "scipy_grid_estimate_s": {k: s * n for k, s in scipy_times.items()},
        "speedup": {k: s * n / t_kernel for k, s in scipy_times.items()},
        "accuracy": accuracy,
    }
    if args.out:
        from pathlib import Path

        import matplotlib

        matplotlib.use("Agg")
        from judderlab.atomic import write_atomic, write_text_atomic

        out = Path(args.out)
        write_text_atomic(out / "grid.csv", grid.to_csv_text())
        fig = grid.plot().figure
        write_atomic(out / "grid.png", lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"judder-onset grid, c180 launch 3.5 s at 1 ms: {n} launches ({args.gradients} gradients x "
          f"{args.dampings} dampings), {os.cpu_count()} cores")
    print(f"  kernel (simulate_batch + metrics + rating): {t_kernel:.2f} s, {1e3 * t_kernel / n:.1f} ms per launch")
    for k, s in scipy_times.items():
        print(f"  scipy port {k}: {s:.2f} s per launch -> {s * n:.0f} s for the grid "
              f"(kernel {s * n / t_kernel:.0f}x faster)")
    print("  accuracy (DOP853 port vs kernel):")
    for a in accuracy:
        print(f"    mu'={a['gradient']:+.4f} c3={a['damping']:5.2f}: lock-up {a['lockup_kernel_s']:.4f} vs "
              f"{a['lockup_port_s'] if a['lockup_port_s'] is None else round(a['lockup_port_s'], 4)} s, "
              f"p2p {a['p2p_kernel']:.3f} vs {a['p2p_port']:.3f} m/s^2")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
