"""Throughput of the batched kernel against a direct scipy port of the same model.

Model (single DOF, judder-bench-like, thesis §5.2): a motor at a prescribed 500 rpm
drives, through a slipping dry clutch (i = 2, r_m = 0.0845 m, normal force ramped to
1800 N in 0.1 s, mu = 0.5 + mu' v), a disc inertia J = 0.035 kg m^2 on a torsion bar
K = 100 N m/rad to ground with a machine damper C. The batch varies C over
0.033-0.363 N m s/rad and mu' over -0.01..+0.01 s/m (seeded), keeping the pairs that
stay slipping (effective damping >= 0.02 N m s/rad), which the scipy port can handle. 4.5 s of simulated
time, output every 1 ms for both codes.

* kernel: :func:`judderlab.drivetrain.simulate_batch`, RK4 at dt = 1 ms, all cores.
* scipy port: the same equations hand-written as an ``f(t, y)`` for
  ``scipy.integrate.solve_ivp`` (t_eval every 1 ms), one scenario at a time, at three
  settings: RK45 ``rtol=1e-6, atol=1e-9``; RK45 with ``max_step=1 ms`` (the kernel's
  step: the direct port of the fixed-step run); DOP853 ``rtol=1e-9`` (about the
  kernel's accuracy).

Accuracy: every code's disc angle is compared with a DOP853 solution at
rtol = 1e-12 of the same port, as the maximum error over the run relative to the
angle's range; the kernel must be at least as accurate as the scipy setting it is
compared with.

Every time is the fastest of ``--repeat`` runs (the machine is a shared VM whose speed
drifts by tens of per cent between runs).

Run:  .venv/bin/python benchmarks/bench_kernel.py [--batch 4096] [--scipy 12] [--repeat 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time

import numpy as np

T_END, DT = 4.5, 1e-3
J, K = 0.035, 100.0
SURFACES, R_M, F_MAX, T_RAMP, MU0 = 2, 0.0845, 1800.0, 0.1, 0.5
W_MOTOR = 500.0 * 2.0 * math.pi / 60.0


def draw(n, seed=2010):
    """(damping, gradient) pairs whose effective damping C + i F r_m^2 mu' >= 0.02 N m s/rad.

    The disc then keeps slipping (no stick-slip), which the plain scipy port, having no
    stiction logic, could not integrate (its sign switch chatters at w_rel = 0).
    """
    rng = np.random.default_rng(seed)
    c, g = np.empty(0), np.empty(0)
    while c.size < n:
        cc, gg = rng.uniform(0.033, 0.363, 2 * n), rng.uniform(-0.01, 0.01, 2 * n)
        keep = cc + SURFACES * F_MAX * R_M**2 * gg >= 0.02
        c, g = np.concatenate([c, cc[keep]]), np.concatenate([g, gg[keep]])
    return c[:n], g[:n]


def network():
    from judderlab.drivetrain import Clutch, Constant, Damper, Inertia, Network, Ramp, SpeedSource, SpringDamper
    from judderlab.friction import LinearFriction

    return Network([
        SpeedSource("motor", "motor", Constant(W_MOTOR)),
        Inertia("disc", J),
        SpringDamper("bar", "disc", "ground", stiffness=K),
        Damper("brake", "disc", 0.066),
        Clutch("clutch", "motor", "disc", Ramp(F_MAX, T_RAMP), LinearFriction(MU0, -0.003), R_M, SURFACES),
    ])


def scipy_port(damping, gradient, **options):
    """The same model as a plain solve_ivp right-hand side; returns the disc angle at 1 ms."""
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        theta, w = y
        force = F_MAX * min(t / T_RAMP, 1.0)
        w_rel = W_MOTOR - w  # the motor drags the disc forward while it slips
        mu = MU0 + gradient * R_M * abs(w_rel)
        tau = math.copysign(SURFACES * force * R_M * mu, w_rel)
        return [w, (tau - K * theta - damping * w) / J]

    t_eval = np.arange(int(round(T_END / DT)) + 1) * DT
    sol = solve_ivp(rhs, (0.0, T_END), [0.0, 0.0], t_eval=t_eval, **options)
    assert sol.success, sol.message
    return sol.y[0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=4096, help="scenarios in the kernel run")
    ap.add_argument("--scipy", type=int, default=12, help="scenarios timed per scipy setting")
    ap.add_argument("--repeat", type=int, default=3,
                    help="timed repetitions of every measurement; the fastest counts (as timeit)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from judderlab.drivetrain import simulate_batch

    damping, gradient = draw(args.batch)
    net = network()
    params = {"brake.damping": damping, "clutch.friction.gradient": gradient}

    t0 = time.perf_counter()
    simulate_batch(net, {k: v[:2] for k, v in params.items()}, t_end=0.01, output_interval=DT, dt=DT)
    warm = time.perf_counter() - t0  # numba compile or cache load

    def best(run):
        """(fastest time, last result) of args.repeat runs: the machine is a shared VM."""
        times, out = [], None
        for _ in range(max(1, args.repeat)):
            t0 = time.perf_counter()
            out = run()
            times.append(time.perf_counter() - t0)
        return min(times), out

    t_kernel_energy, batch_e = best(lambda: simulate_batch(
        net, params, t_end=T_END, output_interval=DT, dt=DT, outputs=["disc.phi"]))
    # the scipy port integrates only the motion, so the like-for-like run skips the
    # kernel's energy integrals (clutch dissipation, damper losses, source work)
    t_kernel, batch = best(lambda: simulate_batch(
        net, params, t_end=T_END, output_interval=DT, dt=DT, outputs=["disc.phi"], energy=False))
    assert all(s == "ok" for s in batch.status) and all(s == "ok" for s in batch_e.status)
    theta_kernel = batch.column("disc.phi")
    assert np.array_equal(theta_kernel, batch_e.column("disc.phi"))  # energy bookkeeping only observes

    n_ref = min(args.scipy, args.batch)
    settings = {
        "RK45 rtol=1e-6 atol=1e-9": dict(method="RK45", rtol=1e-6, atol=1e-9),
        "RK45 max_step=1ms rtol=1e-6": dict(method="RK45", rtol=1e-6, atol=1e-9, max_step=DT),
        "DOP853 rtol=1e-9 atol=1e-12 (about the kernel's accuracy)": dict(method="DOP853", rtol=1e-9, atol=1e-12),
    }
    rows = []
    ref = [scipy_port(damping[i], gradient[i], method="DOP853", rtol=1e-12, atol=1e-14) for i in range(n_ref)]
    span = [np.ptp(r) for r in ref]
    err_kernel = max(np.max(np.abs(theta_kernel[i] - ref[i])) / span[i] for i in range(n_ref))
    kernel_rate = args.batch / t_kernel
    for name, opts in settings.items():
        t_scipy, sols = best(lambda: [scipy_port(damping[i], gradient[i], **opts) for i in range(n_ref)])
        err = max(np.max(np.abs(sols[i] - ref[i])) / span[i] for i in range(n_ref))
        rate = n_ref / t_scipy
        rows.append(dict(setting=name, scenarios_per_s=rate, max_rel_error=err, speedup=kernel_rate / rate))

    report = dict(
        machine=f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        batch=args.batch, kernel_seconds=t_kernel, kernel_scenarios_per_s=kernel_rate,
        kernel_with_energy_seconds=t_kernel_energy, kernel_with_energy_scenarios_per_s=args.batch / t_kernel_energy,
        kernel_max_rel_error=err_kernel, warmup_seconds=warm, scipy=rows,
    )
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"machine: {report['machine']}")
    print(f"kernel: {args.batch} scenarios in {t_kernel:.2f} s = {kernel_rate:,.0f} scenarios/s "
          f"(max error {err_kernel:.1e} of the angle range; warm-up {warm:.1f} s)")
    print(f"kernel with the energy integrals: {t_kernel_energy:.2f} s = "
          f"{args.batch / t_kernel_energy:,.0f} scenarios/s")
    print("| scipy port setting | scenarios/s | max error (rel. to range) | kernel speed-up |")
    print("| --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['setting']} | {r['scenarios_per_s']:.2f} | {r['max_rel_error']:.1e} | {r['speedup']:,.0f}x |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
