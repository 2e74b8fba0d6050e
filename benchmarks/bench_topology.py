"""ns per member-step of the engine's generic batched kernel against the kernel generated
for the topology (judderlab.drivetrain._topology), on the C180 launch driveline and the
judder bench.

    .venv/bin/python benchmarks/bench_topology.py                # batch 1000, 1 s simulated
    .venv/bin/python benchmarks/bench_topology.py -B 1000 10000 --t-end 0.5

Each case runs once per kernel after a short warm-up run of the same topology (which
compiles the generated kernel on its first use, or loads it from the cache). The table
gives the kernel's wall time (from the first chunk's start to the last chunk's end, the
chunks of 512 members running on every core as simulate_batch runs them; one recorded
column, energies on: the launch Monte Carlo's setting) over members x steps, and the
whole simulate_batch call's wall time (with building the members' networks). Run it on
an idle machine.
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


class _Clock:
    """Wraps the kernel simulate_batch picks so that its chunks' wall span is recorded."""

    def __init__(self):
        import sys

        self.sim = sys.modules["judderlab.drivetrain.simulate"]
        self.real = self.sim._kernel_run
        self.spans = []
        self.sim._kernel_run = self.pick

    def pick(self, *args):
        run = self.real(*args)

        def timed(*a):
            t0, c0 = time.perf_counter(), time.thread_time()
            run(*a)
            self.spans.append((t0, time.perf_counter(), time.thread_time() - c0))

        return timed

    def take(self) -> tuple:
        """(wall span, CPU time summed over the chunks) of the kernel calls since the last take."""
        span = max(e for _, e, _ in self.spans) - min(s for s, _, _ in self.spans)
        cpu = sum(c for _, _, c in self.spans)
        self.spans = []
        return span, cpu


def main(argv=None):
    from judderlab.drivetrain import simulate_batch

    clock = _Clock()

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-B", "--batch", type=int, nargs="+", default=[1000])
    ap.add_argument("--t-end", type=float, default=1.0, help="simulated time [s] (default 1)")
    ap.add_argument("--cases", nargs="+", default=["c180", "bench"], choices=["c180", "bench"])
    ap.add_argument("--kernels", nargs="+", default=["generic", "generated"], choices=["generic", "generated"])
    ap.add_argument("--threads", type=int, default=None,
                    help="worker threads of simulate_batch (default: every core; 1 for a single-core figure)")
    args = ap.parse_args(argv)
    rows = []
    for case in args.cases:
        for kernel in args.kernels:
            nets, col = _networks(case, 2)
            t0 = time.perf_counter()
            simulate_batch(nets, t_end=0.01, output_interval=1e-3, outputs=[col], kernel=kernel,
                           threads=args.threads)
            warm = time.perf_counter() - t0
            clock.take()
            for B in args.batch:
                nets, col = _networks(case, B)
                t0 = time.perf_counter()
                res = simulate_batch(nets, t_end=args.t_end, output_interval=1e-3, outputs=[col], kernel=kernel,
                                     threads=args.threads)
                wall = time.perf_counter() - t0
                kern, cpu = clock.take()
                steps = round(args.t_end / res.metadata["dt"])
                ns, ns_cpu = 1e9 * kern / (B * steps), 1e9 * cpu / (B * steps)
                rows.append((case, kernel, B, steps, kern, ns, ns_cpu, wall, warm))
                print(f"{case:6s} {kernel:9s} B={B:6d} steps={steps:6d} kernel {kern:7.2f} s {ns:8.1f} ns/member-step "
                      f"({ns_cpu:.1f} ns CPU), simulate_batch {wall:7.2f} s (first call {warm:.1f} s)", flush=True)
    print()
    print("| network | kernel | batch | steps | kernel wall [s] | ns per member-step (wall) | ns per member-step "
          "(CPU, all threads) | simulate_batch [s] | first call [s] |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for case, kernel, B, steps, kern, ns, ns_cpu, wall, warm in rows:
        print(f"| {case} | {kernel} | {B} | {steps} | {kern:.2f} | {ns:.1f} | {ns_cpu:.1f} | {wall:.2f} | {warm:.1f} |")


if __name__ == "__main__":
    main()
