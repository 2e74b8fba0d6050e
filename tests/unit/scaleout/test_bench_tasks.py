"""The bench's batch API over the backends (scaleout.run_bench_tasks), in-process."""

from __future__ import annotations

import numpy as np

from judderlab.bench import RPM, BenchCase, run_bench
from judderlab.friction.laws import LinearFriction
from judderlab.scaleout import run_bench_tasks


def _cases(n=9):
    g = np.linspace(-0.008, 0.008, n)
    return [BenchCase("m", f"c{k}", LinearFriction(0.43, float(x)), (200 + 100 * (k % 3)) * RPM)
            for k, x in enumerate(g)]


def test_records_equal_one_run_bench_call_and_resume(tmp_path):
    cases = _cases()
    whole = run_bench(cases, damping=0.363, dt=5e-3, output_interval=1e-2, traces=False).to_records()
    records, info = run_bench_tasks(cases, chunk_size=4, out=tmp_path, damping=0.363, dt=5e-3,
                                    output_interval=1e-2)
    assert info["computed"] == 3 and info["reused"] == 0
    assert records == whole  # every field, to the last bit (JSON keeps the shortest exact repr)
    again, info = run_bench_tasks(cases, chunk_size=4, out=tmp_path, damping=0.363, dt=5e-3, output_interval=1e-2)
    assert info["computed"] == 0 and info["reused"] == 3 and again == whole
