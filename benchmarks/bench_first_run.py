"""A command's first run on a machine (its kernels compiled) against its later runs.

    .venv/bin/python benchmarks/bench_first_run.py                  # bench F6 and launch-mc -n 100
    .venv/bin/python benchmarks/bench_first_run.py --top 8          # and the costliest compiles
    .venv/bin/python benchmarks/bench_first_run.py -- launch --preset c180 --law "linear(0.43, -0.0015)" --json

Each command runs through the command line in a fresh process with empty cache folders
(``JUDDERLAB_CACHE_DIR`` and ``NUMBA_CACHE_DIR`` set to a new temporary folder: every
kernel it needs is compiled, as on a new machine or after an upgrade), then once more on
the same folders (every kernel loaded), each as the console command runs (``main()``
with its process set-up). The table gives both wall times, the CPU time of the first
run, and the time numba spent compiling judderlab's functions in it (the top-level ones'
compile events, which numba sends on a cache miss only); with ``--top N`` the N
functions whose compiles took longest (nested compiles counted in their caller's time
too, "self" without them). Run it on an idle machine: a compile is single-threaded, so a
busy second core changes little, but a busy machine does.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MATERIAL = ROOT / "src" / "judderlab" / "friction" / "data" / "gregori2010_F6.toml"
DEFAULT = [
    ["bench", str(MATERIAL), "--speed", "500rpm", "--json"],
    ["launch-mc", "--law", "linear(mu0=0.43, slope=-0.0015)", "-n", "100", "--json"],
]

# the command run in-process with a listener on numba's compile events; prints a JSON line
_RUN = r"""
import json, sys, time
from numba.core import event
stack, rec = [], []
class L(event.Listener):
    def on_start(self, ev):
        stack.append([time.perf_counter(), 0.0])
    def on_end(self, ev):
        t0, child = stack.pop()
        dt = time.perf_counter() - t0
        if stack:
            stack[-1][1] += dt
        f = ev.data["dispatcher"].py_func
        rec.append((f.__module__, f.__name__, dt, dt - child, len(stack)))
event.register("numba:compile", L())
from judderlab.cli import main
sys.argv = ["judderlab", *sys.argv[1:]]
status = main()  # as the console command runs (main() without argv: its process set-up too)
ours = [r for r in rec if r[0].startswith(("judderlab", "_jlgen_"))]
print("\nBENCH_FIRST_RUN " + json.dumps({"status": status, "compile_s": sum(r[2] for r in ours if r[4] == 0),
                                         "ours": ours}), flush=True)
sys.exit(status)
"""


def _run(argv, folder) -> dict:
    env = dict(os.environ, JUDDERLAB_CACHE_DIR=str(folder / "judderlab"), NUMBA_CACHE_DIR=str(folder / "numba"),
               JUDDERLAB_BACKGROUND_COMPILE="0")  # (a background compile would outlive its folder)
    t0 = time.perf_counter()
    c0 = os.times()
    proc = subprocess.run([sys.executable, "-c", _RUN, *argv], env=env, capture_output=True, text=True, cwd=ROOT)
    c1 = os.times()
    wall = time.perf_counter() - t0
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("BENCH_FIRST_RUN ")]
    if proc.returncode not in (0, 1) or not line:
        sys.exit(f"{shlex.join(argv)} failed (status {proc.returncode}):\n{proc.stderr[-2000:]}")
    out = json.loads(line[-1].split(" ", 1)[1])
    if out["status"] not in (0, 1):
        sys.exit(f"{shlex.join(argv)} failed (status {out['status']}):\n{proc.stderr[-2000:]}")
    out["wall_s"] = wall
    out["cpu_s"] = (c1.children_user - c0.children_user) + (c1.children_system - c0.children_system)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=0, help="list the N costliest compiles of each first run")
    ap.add_argument("command", nargs="*", help="one judderlab command (after --); default: bench and launch-mc")
    args = ap.parse_args(argv)
    commands = [args.command] if args.command else DEFAULT
    print("| command | first run [s] | its CPU [s] | of which compiling [s] | later run [s] |")
    print("|---|---:|---:|---:|---:|")
    for cmd in commands:
        with tempfile.TemporaryDirectory(prefix="jl-first-run-") as tmp:
            first = _run(cmd, Path(tmp))
            later = _run(cmd, Path(tmp))
        print(f"| `judderlab {shlex.join(cmd)}` | {first['wall_s']:.1f} | {first['cpu_s']:.1f} | "
              f"{first['compile_s']:.1f} | {later['wall_s']:.2f} |", flush=True)
        for mod, name, total, own, _ in sorted(first["ours"], key=lambda r: -r[2])[:args.top]:
            print(f"|   {mod.rsplit('.', 1)[-1][:28]}.{name} | {total:.1f} (self {own:.1f}) | | | |", flush=True)


if __name__ == "__main__":
    main()
