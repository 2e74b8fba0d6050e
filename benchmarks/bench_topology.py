"""ns per member-step of the engine's generic batched kernel against the kernel generated
for the topology (judderlab.drivetrain._topology), on the C180 launch driveline and the
judder bench.

    .venv/bin/python benchmarks/bench_topology.py                # batch 1000, 1 s simulated
    .venv/bin/python benchmarks/bench_topology.py -B 1000 10000 --t-end 0.5

Each case runs once per kernel after a short warm-up run of the same topology (which
compiles the generated kernel on its first use, or loads it from the cache), and the
table gives the wall time of simulate_batch (one recorded column, energies on: the
launch Monte Carlo's setting) over members x steps. Run it on an idle machine; it uses
every core (simulate_batch's chunks of 512 members run in threads).
"""

from __future__ import annotations

import argparse
import time

LAWS = ["linear(mu0=0.43, slope=-0.0015)", "linear(mu0=0.40, slope=0.001)", "linear(mu0=0.36, slope=-0.004)"]


def _networks(name, n):
    from judderlab.friction.registry import parse_law

    laws = [parse_law(LAWS[k % len(LAWS)]) for k in range(n)]
    if name == "c180":
        from judderlab.vehicle.launch import LaunchScenario
        from judderlab.vehicle.preset import c180, vehicle_network

        sc = LaunchScenario()
        veh = c180()
        cache = {}
        return [cache.setdefault(id(law), vehicle_network(veh, law, sc)) for law in laws], "vehicle.w"
    from judderlab.bench.preset import bench_network

    return [bench_network(law) for law in laws], "disc.phi"


def main(argv=None):
    from judderlab.drivetrain import simulate_batch

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-B", "--batch", type=int, nargs="+", default=[1000])
    ap.add_argument("--t-end", type=float, default=1.0, help="simulated time [s] (default 1)")
    ap.add_argument("--cases", nargs="+", default=["c180", "bench"], choices=["c180", "bench"])
    ap.add_argument("--kernels", nargs="+", default=["generic", "generated"], choices=["generic", "generated"])
    args = ap.parse_args(argv)
    rows = []
    for case in args.cases:
        for kernel in args.kernels:
            nets, col = _networks(case, 2)
            t0 = time.perf_counter()
            simulate_batch(nets, t_end=0.01, output_interval=1e-3, outputs=[col], kernel=kernel)
            warm = time.perf_counter() - t0
            for B in args.batch:
                nets, col = _networks(case, B)
                t0 = time.perf_counter()
                res = simulate_batch(nets, t_end=args.t_end, output_interval=1e-3, outputs=[col], kernel=kernel)
                wall = time.perf_counter() - t0
                steps = round(args.t_end / res.metadata["dt"])
                rows.append((case, kernel, B, steps, wall, 1e9 * wall / (B * steps), warm))
                print(f"{case:6s} {kernel:9s} B={B:6d} steps={steps:6d} {wall:8.2f} s "
                      f"{1e9 * wall / (B * steps):8.1f} ns/member-step (warm-up {warm:.1f} s)", flush=True)
    print()
    print("| network | kernel | batch | steps | wall [s] | ns per member-step | first call [s] |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for case, kernel, B, steps, wall, ns, warm in rows:
        print(f"| {case} | {kernel} | {B} | {steps} | {wall:.2f} | {ns:.1f} | {warm:.1f} |")


if __name__ == "__main__":
    main()
