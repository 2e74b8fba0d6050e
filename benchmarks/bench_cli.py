"""Every command end to end, as a user runs it, beside the in-process and kernel times and a scipy port.

For each command of the table below, one run measures:

* **CLI wall** - ``judderlab <command>`` started as a fresh process (``.venv/bin/judderlab``),
  wall time, user + system CPU time and peak resident memory of that process
  (``os.wait4``), best of ``--repeat`` runs after one warm-up run on a small workload
  (numba caches and bytecode written, files in the page cache);
* **in-process** - the same command line through :func:`judderlab.cli.main` inside this
  process, after a warm-up call: the work without the interpreter's start and the imports;
* **kernel** - of that in-process run, the wall time during which a compiled integration
  kernel (any top-level function of a generated kernel module called from Python: the
  engine's batched kernel, the fused bench kernel and any kernel generated per topology)
  was running, on any thread (the union of the intervals, so two threads at once count
  once);
* **scipy port** - one unit of the command's work (one bench engagement with its two
  damping fits, one C180 launch, one bench map point, one model file on the reference
  solver) written directly on ``scipy.integrate.solve_ivp``, timed in the same run after
  one untimed call (best of ``--scipy`` calls); the ratio is the command's units per
  second of CLI wall time over the port's.

The start-up (``--startup``): fresh processes timed the same way that only start - the
interpreter with the command line (``judderlab --version``), the imports of a batch
command (the command line, numpy, scipy, numba and a kernel module) and the same plus the
first call of a cached kernel (one bench engagement), so that each step's cost is the
difference of two rows. "cores busy" in the command table is CLI CPU / CLI wall (2.0 =
both cores for the whole run).

Then how the cost grows: the bench kernel (``run_bench``, the programme's engagement) over
batch sizes 1 .. 10^6 engagements, and the engine's batched kernel over simulated time.

Run:  .venv/bin/python benchmarks/bench_cli.py [--repeat 3] [--only NAME ...] [--quick] [--scaling]
      [--startup] [--json]
(``--quick``: small workloads, to check the script; the table in BENCHMARKS.md uses the
defaults.)
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
EXE = Path(sys.executable).with_name("judderlab")
MATERIALS = ROOT / "src" / "judderlab" / "friction" / "data"
LAW = "linear(mu0=0.43, gradient=-0.0015)"


def commands(work: Path, quick: bool):
    """(name, argv, units of work, unit, scipy port key, set-up or None); the set-up is one
    argv or a list of argvs, run in order before the command (an argv already run in this
    run of the script is not run again)."""
    f6 = str(MATERIALS / "gregori2010_F6.toml")
    f8 = str(MATERIALS / "gregori2010_F8.toml")
    n_mc = 200 if quick else 10_000
    n_prog = 600 if quick else 60_000
    n_prog_out = 600 if quick else 6_000
    n_map = 10 if quick else 100
    dyno = str(work / "F8_dyno.tdms")
    campaign = str(work / "campaign.tdms")
    bench_in, launch_in = str(work / "bench-in"), str(work / "launch-in")
    make_dyno = ["dyno-synth", "--material", f8, "--engagements", "10", "--seed", "1", "--out", dyno, "--overwrite"]
    make_campaign = ["vehicle-synth", "--launches", "12", "--out", campaign, "--overwrite"]
    make_bench_in = ["bench", "--out", bench_in, "--overwrite"]
    make_launch_in = ["launch", "--preset", "c180", "--law", LAW, "--out", launch_in, "--overwrite"]
    summary = str(ROOT / "src" / "judderlab" / "vehicle" / "data" / "gregori2010_vehicle_tests.toml")
    return [
        ("bench (default matrix)", ["bench", "--json"], 330, "engagements", "engagement", None),
        ("bench (default matrix) --out (run folder: tables, traces, plots)",
         ["bench", "--out", str(work / "bench"), "--overwrite"], 330, "engagements", "engagement", None),
        (f"programme F6 ({n_prog:,} engagements)", ["programme", f6, "--json"] + ([] if not quick else
                                                  ["--engagements", str(n_prog)]), n_prog, "engagements",
         "engagement", None),
        (f"map --preset bench {n_map} x {n_map}",
         ["map", "--preset", "bench", "--x", f"damping=0.01:0.4:{n_map}", "--y", f"gradient=-0.02:0.02:{n_map}",
          "--out", str(work / "map"), "--overwrite"], n_map * n_map, "points", "map point", None),
        (f"map --preset bench {n_map} x {n_map} --json (no files, no plots)",
         ["map", "--preset", "bench", "--x", f"damping=0.01:0.4:{n_map}", "--y", f"gradient=-0.02:0.02:{n_map}",
          "--json"], n_map * n_map, "points", "map point", None),
        (f"launch-mc -n {n_mc:,}", ["launch-mc", "--law", LAW, "-n", str(n_mc), "--json"], n_mc, "launches",
         "launch", None),
        ("launch --preset c180 (one law)", ["launch", "--preset", "c180", "--law", LAW, "--json"], 1, "launches",
         "launch", None),
        ("launch --preset c180 (one law) --out (run folder with its plot)",
         ["launch", "--preset", "c180", "--law", LAW, "--out", str(work / "launch"), "--overwrite"], 1, "launches",
         "launch", None),
        ("simulate wear_dyno_engagement (reference solver)",
         ["simulate", str(ROOT / "examples" / "wear_dyno_engagement.toml"), "--out", str(work / "r.csv"),
          "--overwrite", "--json"], 1, "runs", "model file", None),
        ("simulate wear_dyno_engagement --solver batch",
         ["simulate", str(ROOT / "examples" / "wear_dyno_engagement.toml"), "--solver", "batch", "--out",
          str(work / "rb.csv"), "--overwrite", "--json"], 1, "runs", "model file", None),
        ("modes --preset c180", ["modes", "--preset", "c180", "--json"], 1, "-", None, None),
        ("identify (KDK24 record, 10 engagements per F8 condition)", ["identify", dyno, "--out",
                                                                       str(work / "F8_id.toml"), "--overwrite",
                                                                       "--json"], 30, "engagements", None, make_dyno),
        ("rate (12-launch campaign)", ["rate", campaign, "--json"], 12, "launches", None, make_campaign),
        ("rate (12-launch campaign) --out (run folder with plots)",
         ["rate", campaign, "--out", str(work / "rate"), "--overwrite"], 12, "launches", None, make_campaign),
        ("stability --preset bench", ["stability", "--preset", "bench", "--law", "linear(mu0=0.5, gradient=-0.003)",
                                      "--json"], 1, "-", None, None),
        ("stability --preset c180", ["stability", "--preset", "c180", "--law", LAW, "--json"], 1, "-", None, None),
        ("calibrate --summary (thesis vehicle tests, c180, tyre_damping)",
         ["calibrate", "--summary", summary, "--preset", "c180", "--parameter", "tyre_damping=20:2000", "--out",
          str(work / "cal.toml"), "--overwrite", "--json"], 1, "-", None, None),
        ("dyno-synth F8 (10 engagements per condition, 3 conditions)",
         ["dyno-synth", "--material", f8, "--engagements", "10", "--seed", "1", "--out", str(work / "x.tdms"),
          "--overwrite"], 30, "engagements", None, None),
        ("vehicle-synth (12-launch campaign)",
         ["vehicle-synth", "--launches", "12", "--out", str(work / "c.tdms"), "--overwrite"], 12, "launches",
         "launch", None),
        (f"programme F6 ({n_prog_out:,} engagements) --out (run folder)",
         ["programme", f6, "--engagements", str(n_prog_out), "--out", str(work / "prog"), "--overwrite"],
         n_prog_out, "engagements", "engagement", None),
        ("pca (bench run folder's R values + virtual bench F6, F8, F9)",
         ["pca", str(Path(bench_in) / "bench_cases.csv"), "--json"], 1, "-", None, [make_bench_in]),
        ("report (bench and launch run folders)",
         ["report", bench_in, launch_in, "--out", str(work / "report"), "--overwrite"], 1, "-", None,
         [make_bench_in, make_launch_in]),
    ]


# --- the kernel clock: wrap the top-level functions of generated kernel modules ------------------
class KernelClock:
    """Union of the intervals during which a generated module's function called from Python runs."""

    def __init__(self):
        self.lock = threading.Lock()
        self.intervals = []

    def reset(self):
        with self.lock:
            self.intervals = []

    def seconds(self) -> float:
        with self.lock:
            spans = sorted(self.intervals)
        total, end = 0.0, -math.inf
        for a, b in spans:
            if b <= end:
                continue
            total += b - max(a, end)
            end = b
        return total

    def wrap(self, fn):
        return _TimedCall(fn, self)


class _TimedCall:
    """A numba dispatcher whose calls from Python are timed; every other attribute is the
    dispatcher's (``py_func``, ``signatures``, ... for code that inspects it)."""

    def __init__(self, fn, clock):
        self._fn, self._clock = fn, clock

    def __getattr__(self, name):
        return getattr(self._fn, name)

    def __call__(self, *args, **kwargs):
        t0 = time.perf_counter()
        try:
            return self._fn(*args, **kwargs)
        finally:
            t1 = time.perf_counter()
            with self._clock.lock:
                self._clock.intervals.append((t0, t1))


class _Timed:
    """A generated module seen from Python, its numba functions timed."""

    def __init__(self, module, clock):
        object.__setattr__(self, "_m", module)
        object.__setattr__(self, "_c", clock)

    def __getattr__(self, name):
        value = getattr(self._m, name)
        if hasattr(value, "py_func") and callable(value):  # a numba dispatcher
            return self._c.wrap(value)
        return value


def install_clock() -> KernelClock:
    import judderlab._codegen as codegen

    clock = KernelClock()
    original = codegen.load_generated

    def load_generated(stem, source):
        module = original(stem, source)
        return module if stem == "laws" else _Timed(module, clock)

    codegen.load_generated = load_generated
    return clock


# --- the scipy ports (one unit of work each) -------------------------------------------------------
def scipy_units(n: int) -> dict:
    """Seconds per unit of each scipy port, the best of n units."""
    import bench_bench
    import bench_map
    import bench_vehicle

    from judderlab.drivetrain import simulate
    from judderlab.drivetrain.modelfile import load_model

    out = {}
    rng = np.random.default_rng(2010)

    def best(fn):
        fn()  # untimed: the first call imports and warms up (it read ~9x the steady time)
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        return min(times)

    out["engagement"] = best(lambda: bench_bench.scipy_engagement(rng.uniform(-0.01, 0.01)))
    out["map point"] = best(lambda: bench_map.scipy_port(rng.uniform(0.01, 0.4), rng.uniform(-0.02, 0.02),
                                                         method="RK45", rtol=1e-6, atol=1e-9))
    v, sc = bench_vehicle._setup()
    out["launch"] = best(lambda: bench_vehicle.scipy_port(v, sc, -0.0015, v.half_shaft_damping))
    model = load_model(ROOT / "examples" / "wear_dyno_engagement.toml")
    out["model file"] = best(lambda: simulate(model.network, t_end=model.t_end, solver="reference",
                                              output_interval=model.output_interval))
    return out


# --- one command -----------------------------------------------------------------------------------
def _child_env(cwd):
    """The environment of a user's shell: Python keeps its bytecode (a sandbox that sets
    PYTHONDONTWRITEBYTECODE would recompile every module on every start), here in a folder
    of the run's own so the source tree is not written."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(Path(cwd) / "pycache")
    # no background compile of a generated kernel (judderlab._compile_later) running on
    # during the next measurements: the kernels a row needs are compiled by its warm-up
    env["JUDDERLAB_BACKGROUND_COMPILE"] = "0"
    return env


def _fresh_out(argv):
    """argv with a new ``--out`` folder: a command that reuses the finished chunks of a run
    folder (map, programme) must not be timed on the previous run's results."""
    out = list(argv)
    if "--out" in out:
        k = out.index("--out") + 1
        out[k] = tempfile.mkdtemp(prefix="out-", dir=Path(out[k]).parent) + "/" + Path(out[k]).name
    return out


# A fresh process's peak RSS must be its own: a child forked from this (large) process and
# exec'd inherits this process's high-water mark as its ru_maxrss (Linux carries it across
# exec), so every row would read at least this process's size. The child is started by
# a small trampoline instead, which forks and execs the command and reports the wall
# time, the CPU time and the peak RSS of that grandchild (os.wait4) in a file.
_TRAMPOLINE = """
import json, os, sys, time
t0 = time.perf_counter()
pid = os.fork()
if pid == 0:
    try:
        os.execv(sys.argv[2], sys.argv[2:])
    except OSError as exc:
        print(f"cannot start {sys.argv[2]}: {exc}", file=sys.stderr)
    finally:
        os._exit(127)
_, status, usage = os.wait4(pid, 0)
wall = time.perf_counter() - t0
with open(sys.argv[1], "w") as fh:
    json.dump([wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0, os.waitstatus_to_exitcode(status)], fh)
"""


def spawn(argv, cwd, stderr=subprocess.PIPE):
    """(wall s, user + sys s, peak RSS MB, exit status, stderr text) of ``argv`` (a program and
    its arguments) as a fresh process, measured by the trampoline above."""
    fd, result = tempfile.mkstemp(prefix="rusage-", suffix=".json", dir=cwd)
    os.close(fd)
    try:
        proc = subprocess.run([sys.executable, "-c", _TRAMPOLINE, result, *argv], cwd=cwd,
                              stdout=subprocess.DEVNULL, stderr=stderr, env=_child_env(cwd))
        wall, cpu, rss, status = json.loads(Path(result).read_text())
    finally:
        os.unlink(result)
    err = proc.stderr.decode(errors="replace") if proc.stderr is not None else ""
    return wall, cpu, rss, status, err


def cli_run(argv, cwd):
    """(wall s, user + sys s, peak RSS MB, exit status, stderr) of one fresh `judderlab` process."""
    return spawn([str(EXE), *_fresh_out(argv)], cwd)


def in_process(argv, clock):
    from judderlab.cli import main

    argv = _fresh_out(argv)
    clock.reset()
    sink = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(io.StringIO()):
        status = main(argv)
    return time.perf_counter() - t0, clock.seconds(), status


def _small(argv):
    """The command on a small workload, for the warm-ups (the same kernels and code paths)."""
    out = list(argv)
    for flag, small in (("-n", 100), ("--engagements", 600)):
        if flag in out:  # never larger than the command's own workload (dyno-synth --engagements 10)
            k = out.index(flag) + 1
            out[k] = str(min(int(out[k]), small))
    if out[0] == "programme" and "--engagements" not in out:
        out += ["--engagements", "600"]
    return [a.replace(":100", ":10") if a.startswith(("damping=", "gradient=")) else a for a in out]


def setup_argvs(setup) -> list:
    """The set-up argvs of a row: None, one argv or a list of argvs."""
    if not setup:
        return []
    return [list(setup)] if isinstance(setup[0], str) else [list(a) for a in setup]


def measure(name, argv, units, unit, port, setup, *, repeat, clock, ports, cwd, done=None):
    """One row; ``done`` (a set) holds the set-up argvs already run, which are not run again."""
    for step in setup_argvs(setup):
        if done is not None and tuple(step) in done:
            continue
        subprocess.run([str(EXE), *step], cwd=cwd, check=True, stdout=subprocess.DEVNULL, env=_child_env(cwd))
        if done is not None:
            done.add(tuple(step))
    cli_run(_small(argv), cwd)  # warm-up (numba caches, page cache)
    runs = [cli_run(argv, cwd) for _ in range(repeat)]
    best = min(runs, key=lambda r: r[0])
    if best[3] not in (0, 1):
        raise RuntimeError(f"{name}: exit {best[3]}\n{best[4]}")
    in_process(_small(argv), clock)  # warm-up in this process
    ip, kernel, ip_status = min((in_process(argv, clock) for _ in range(min(repeat, 2))), key=lambda r: r[0])
    if ip_status not in (0, 1):
        raise RuntimeError(f"{name}: in-process exit {ip_status}")
    row = dict(command=name, argv=["judderlab", *argv], units=units, unit=unit,
               cli_wall_s=best[0], cli_walls_s=[r[0] for r in runs], cli_cpu_s=best[1], peak_rss_mb=best[2],
               exit_status=best[3], in_process_s=ip, kernel_s=kernel,
               units_per_s=units / best[0] if unit != "-" else None)
    if port:
        row["port"] = port
        row["port_s_per_unit"] = ports[port]
        row["vs_port"] = units / best[0] * ports[port]
    return row


# --- scaling ---------------------------------------------------------------------------------------
def scaling_batch(sizes, clock):
    """The bench engagement (4.31 s, dt 1 ms) through run_bench at each batch size."""
    from bench_bench import programme

    rows = []
    for n in sizes:
        programme(min(n, 1000), 1e-3, 10e-3)  # warm-up
        clock.reset()
        t0 = time.perf_counter()
        _, info = programme(n, 1e-3, 10e-3)
        total = time.perf_counter() - t0
        steps = round(4.31 / 1e-3)
        rows.append(dict(batch=n, total_s=total, kernel_s=info["seconds_simulation"],
                         ns_per_member_step=info["seconds_simulation"] / (n * steps) * 1e9,
                         us_per_engagement=total / n * 1e6))
    return rows


def scaling_time(t_ends, batch):
    """The engine's batched kernel (bench_kernel's single-DOF network) over simulated time."""
    import bench_kernel

    from judderlab.drivetrain import simulate_batch

    net = bench_kernel.network()
    c, g = bench_kernel.draw(batch)
    params = {"brake.damping": c, "clutch.friction.gradient": g}
    rows = []
    for t_end in t_ends:
        simulate_batch(net, params, t_end=min(t_end, 0.1), dt=1e-3, output_interval=1e-3)
        t0 = time.perf_counter()
        simulate_batch(net, params, t_end=t_end, dt=1e-3, output_interval=1e-3)
        s = time.perf_counter() - t0
        rows.append(dict(t_end_s=t_end, batch=batch, seconds=s,
                         ns_per_member_step=s / (batch * round(t_end / 1e-3)) * 1e9))
    return rows


def machine() -> str:
    import numba
    import scipy

    load = os.getloadavg()[0]
    return (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python "
            f"{platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, numba "
            f"{numba.__version__}, load average {load:.2f} at the start, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")


def markdown(report) -> str:
    lines = [report["machine"], "",
             "| command | work | CLI wall [s] (runs) | CLI CPU [s] | peak RSS [MB] | in-process [s] | kernel [s] "
             "| cores busy | units/s (CLI) | scipy port [s/unit] | CLI vs port |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in report["commands"]:
        runs = " / ".join(f"{w:.2f}" for w in r["cli_walls_s"])
        ups = f"{r['units_per_s']:,.3g}" if r.get("units_per_s") else "–"
        port = f"{r['port_s_per_unit']:.3f} ({r['port']})" if r.get("port") else "–"
        vs = f"{r['vs_port']:,.3g}x" if r.get("port") else "–"
        work = f"{r['units']:,} {r['unit']}" if r["unit"] != "-" else "–"
        lines.append(f"| `{' '.join(r['argv'][:2])}` {r['command']} | {work} | {r['cli_wall_s']:.2f} ({runs}) | "
                     f"{r['cli_cpu_s']:.2f} | {r['peak_rss_mb']:.0f} | {r['in_process_s']:.2f} | {r['kernel_s']:.2f} "
                     f"| {r['cli_cpu_s'] / r['cli_wall_s']:.2f} | {ups} | {port} | {vs} |")
    if report.get("startup"):
        lines += ["", "| start-up step (fresh process) | wall [s] | CPU [s] | peak RSS [MB] |", "| --- | --- | --- | --- |"]
        for r in report["startup"]:
            lines.append(f"| {r['step']} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | {r['peak_rss_mb']:.0f} |")
    if report.get("scaling_batch"):
        lines += ["", "| engagements in the batch | total [s] | kernel [s] | ns per member-step (kernel, wall) | "
                  "µs per engagement (total) |", "| --- | --- | --- | --- | --- |"]
        for r in report["scaling_batch"]:
            lines.append(f"| {r['batch']:,} | {r['total_s']:.3f} | {r['kernel_s']:.3f} | "
                         f"{r['ns_per_member_step']:.1f} | {r['us_per_engagement']:.1f} |")
    if report.get("scaling_time"):
        lines += ["", "| simulated time [s] | batch | kernel wall [s] | ns per member-step |", "| --- | --- | --- | --- |"]
        for r in report["scaling_time"]:
            lines.append(f"| {r['t_end_s']:g} | {r['batch']:,} | {r['seconds']:.3f} | {r['ns_per_member_step']:.1f} |")
    return "\n".join(lines)


#: the start-up steps: (what, argv after the venv's python); each a superset of the one before
STARTUP = [
    ("interpreter only", ["-c", "pass"]),
    ("`judderlab --version` (the command line)", ["-m", "judderlab", "--version"]),
    ("+ numpy, scipy, numba and the bench kernel module imported",
     ["-c", "import judderlab.cli, judderlab.bench.run, scipy.linalg, judderlab.bench._fused_kernel"]),
    ("+ the first call of the cached kernels (one engagement through run_bench)",
     ["-c", "import judderlab.cli; from judderlab.bench import BenchCase, run_bench; "
            "from judderlab.friction import LinearFriction; "
            "run_bench([BenchCase('m', 'c', LinearFriction(0.45, -0.004), '500 rpm')])"]),
]


def startup(repeat, cwd):
    """Best-of-``repeat`` wall, CPU and RSS of each STARTUP step as a fresh process."""
    rows = []
    for what, argv in STARTUP:
        best = None
        for _ in range(repeat + 1):  # the first run writes the bytecode
            *run, status, err = spawn([sys.executable, *argv], cwd)
            if status != 0:
                raise SystemExit(f"start-up step {what!r} failed: {err}")
            best = run if best is None or run[0] < best[0] else best
        rows.append(dict(step=what, wall_s=best[0], cpu_s=best[1], peak_rss_mb=best[2]))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed CLI runs per command (fastest counts)")
    ap.add_argument("--scipy", type=int, default=3, help="units timed on each scipy port (fastest counts)")
    ap.add_argument("--only", action="append", default=[], help="commands whose name contains this text")
    ap.add_argument("--quick", action="store_true", help="small workloads (checks the script)")
    ap.add_argument("--scaling", action="store_true", help="also the batch-size and simulated-time scaling")
    ap.add_argument("--startup", action="store_true", help="also the start-up steps (fresh processes)")
    ap.add_argument("--json", action="store_true", help="print the full report as JSON")
    args = ap.parse_args(argv)
    clock = install_clock()
    work = Path(tempfile.mkdtemp(prefix="judderlab-bench-cli-"))
    try:
        report = {"machine": machine()}
        ports = scipy_units(1 if args.quick else args.scipy)
        report["scipy_port_s_per_unit"] = ports
        rows, done = [], set()
        for name, cmd, units, unit, port, setup in commands(work, args.quick):
            if args.only and not any(o in name for o in args.only) or "none" in args.only:
                continue
            rows.append(measure(name, cmd, units, unit, port, setup, repeat=1 if args.quick else args.repeat,
                                clock=clock, ports=ports, cwd=work, done=done))
            print(f"{name}: {rows[-1]['cli_wall_s']:.2f} s", file=sys.stderr)
        report["commands"] = rows
        if args.startup:
            report["startup"] = startup(1 if args.quick else args.repeat, work)
        print(markdown(report), file=sys.stderr)  # kept if the scaling below fails
        if args.scaling:
            sizes = [1, 10, 100, 1000] if args.quick else [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000]
            report["scaling_batch"] = scaling_batch(sizes, clock)
            report["scaling_time"] = scaling_time([0.5, 1.0] if args.quick else [1.0, 2.0, 4.0, 8.0],
                                                  256 if args.quick else 1024)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(json.dumps(report, indent=2) if args.json else markdown(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
