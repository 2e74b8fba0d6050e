"""ns per member-step of the engine's generic batched kernel against the kernel generated
for the topology (judderlab.drivetrain._topology), on the C180 launch driveline, the
judder bench and the shipped example model files (examples/*.toml).

    .venv/bin/python benchmarks/bench_topology.py                # batch 1000, c180 and bench, 1 s simulated
    .venv/bin/python benchmarks/bench_topology.py -B 1000 10000 --t-end 0.5
    .venv/bin/python benchmarks/bench_topology.py --cases three_clutches gear_train -B 256
    .venv/bin/python benchmarks/bench_topology.py --cases examples   # every example case

The c180 and bench cases are batches of networks whose clutch laws cycle through LAWS;
an example case is its model file's network with one parameter varied over the batch
(EXAMPLES: the parameter, its range, the recorded column), run to the file's t_end
unless ``--t-end`` is given (the c180 and bench cases: 1 s). Not a case:
examples/lugre_stick_slip.toml, whose LuGre law is a dynamic friction law (a state of
its own, updated by the generic kernel): no kernel is generated for it (simulate_batch
runs it on the generic kernel whatever ``kernel=``), so there is nothing to compare. A
case whose "generated" run fell back to the generic kernel all the same is marked so.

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


#: example case -> (model file under examples/, parameter varied over the batch, its range, column)
EXAMPLES = {
    "three_clutches": ("three_clutches.toml", "drag.damping", (0.25, 0.75), "J4.w"),
    "breakaway_chain": ("breakaway_chain.toml", "c2.normal_force.height", (5.0, 7.0), "D.w"),
    "gear_train": ("gear_train.toml", "output_shaft.damping", (1.0, 3.0), "drum.w"),
    "opening_clutch": ("opening_clutch.toml", "c.normal_force.amplitude", (16.0, 24.0), "B.w"),
    "wear_dyno_engagement": ("wear_dyno_engagement.toml", "clutch.normal_force.height", (1600.0, 2000.0),
                             "flywheel.w"),
    "judder_bench": ("judder_bench.toml", "clutch.friction.gradient", (-0.006, 0.0), "disc.phi"),
}
CASES = ["c180", "bench", *EXAMPLES]


def _example(name, n):
    """(network, parameters, column, t_end of the file) of an example case of n members."""
    from pathlib import Path

    import numpy as np

    from judderlab.drivetrain.modelfile import load_model

    file, path, (lo, hi), col = EXAMPLES[name]
    model = load_model(Path(__file__).resolve().parent.parent / "examples" / file)
    return model.network, {path: np.linspace(lo, hi, n)}, col, model.t_end


def _batch(name, n):
    """(networks, parameters or None, recorded column, default t_end) of a case of n members."""
    if name in EXAMPLES:
        return _example(name, n)
    nets, col = _networks(name, n)
    return nets, None, col, 1.0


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
        self.generic = False  # whether the kernel last picked is the generic one
        self.sim._kernel_run = self.pick

    def pick(self, *args):
        from judderlab.drivetrain._kernel import for_registered_laws

        run = self.real(*args)
        self.generic = run is for_registered_laws()._jl_run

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
    ap.add_argument("--t-end", type=float, default=None,
                    help="simulated time [s] (default: 1 for c180 and bench, the model file's for an example)")
    ap.add_argument("--cases", nargs="+", default=["c180", "bench"], choices=[*CASES, "examples"],
                    help="cases to run ('examples': every example model file)")
    ap.add_argument("--kernels", nargs="+", default=["generic", "generated"], choices=["generic", "generated"])
    ap.add_argument("--threads", type=int, default=None,
                    help="worker threads of simulate_batch (default: every core; 1 for a single-core figure)")
    args = ap.parse_args(argv)
    cases = [c for case in args.cases for c in (EXAMPLES if case == "examples" else [case])]
    rows = []
    for case in dict.fromkeys(cases):
        for kernel in args.kernels:
            nets, params, col, _ = _batch(case, 2)
            t0 = time.perf_counter()
            simulate_batch(nets, params, t_end=0.01, output_interval=1e-3, outputs=[col], kernel=kernel,
                           threads=args.threads)
            warm = time.perf_counter() - t0
            clock.take()
            for B in args.batch:
                nets, params, col, t_end = _batch(case, B)
                t_end = args.t_end if args.t_end is not None else t_end
                t0 = time.perf_counter()
                res = simulate_batch(nets, params, t_end=t_end, output_interval=1e-3, outputs=[col], kernel=kernel,
                                     threads=args.threads)
                wall = time.perf_counter() - t0
                kern, cpu = clock.take()
                ran = "generic" if clock.generic else "generated"
                label = kernel if ran == kernel else f"{kernel} (ran {ran})"
                steps = round(t_end / res.metadata["dt"])
                ns, ns_cpu = 1e9 * kern / (B * steps), 1e9 * cpu / (B * steps)
                rows.append((case, label, B, steps, kern, ns, ns_cpu, wall, warm))
                print(f"{case:6s} {label:9s} B={B:6d} steps={steps:6d} kernel {kern:7.2f} s {ns:8.1f} ns/member-step "
                      f"({ns_cpu:.1f} ns CPU), simulate_batch {wall:7.2f} s (first call {warm:.1f} s)", flush=True)
    print()
    print("| network | kernel | batch | steps | kernel wall [s] | ns per member-step (wall) | ns per member-step "
          "(CPU, all threads) | simulate_batch [s] | first call [s] |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for case, kernel, B, steps, kern, ns, ns_cpu, wall, warm in rows:
        print(f"| {case} | {kernel} | {B} | {steps} | {kern:.2f} | {ns:.1f} | {ns_cpu:.1f} | {wall:.2f} | {warm:.1f} |")


if __name__ == "__main__":
    main()
