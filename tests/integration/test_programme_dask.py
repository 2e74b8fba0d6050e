"""The programme on a local Dask cluster (loopback): same bits as in-process, lost workers.

Small and quick on purpose: 2 worker processes with one thread each, a few chunks of a
few dozen engagements; the cluster is shut down by the fixture (and by run_tasks for
--workers, whose end-to-end test is in ``make test-slow``).
"""

from __future__ import annotations

import json
import os
import signal
import warnings

import numpy as np
import pytest

from judderlab.friction.materials import parse_material
from judderlab.programme import parse_programme, run_programme

distributed = pytest.importorskip("distributed")

MATERIAL = parse_material({"name": "hot-judder", "conditions": {
    "60C": {"law": "linear", "mu0": 0.42, "gradient": 0.004},
    "150C": {"law": "linear", "mu0": 0.43, "gradient": -0.002},
    "250C": {"law": "linear", "mu0": 0.40, "gradient": -0.006},
    "after-cooling-250C": {"law": "linear", "mu0": 0.43, "gradient": -0.003, "after_cooling": True},
}})
PROGRAMME = parse_programme({
    "seed": 5, "scatter": {"mu0": 0.01, "gradient": "0.001 s/m"}, "bench": {"chunk_size": 30},
    "stages": [{"speed": "500 rpm", "temperature": "60 degC", "engagements": 60},
               {"speed": "800 rpm", "temperature": "250 degC", "engagements": 60, "cool_to": "50 degC"},
               {"speed": "200 rpm", "temperature": "60 degC", "engagements": 60}]})
KEYS = ("R_Nms", "R_lin_Nms", "R_logdec_Nms", "plate_degC", "flywheel_degC", "energy_J", "verdict", "level")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


@pytest.fixture(scope="module")
def in_process():
    return run_programme(MATERIAL, PROGRAMME)


def _same(a, b):
    for key in KEYS:
        np.testing.assert_array_equal(a.engagements[key], b.engagements[key], err_msg=key)
    assert a.stage_records() == b.stage_records()


def test_dask_equals_in_process_to_the_last_bit(client, in_process):
    remote = run_programme(MATERIAL, PROGRAMME, client=client)
    assert remote.metadata["backend"].startswith("dask") and remote.metadata["chunks"] == 6
    _same(remote, in_process)
    # and with another chunking: still the same bits
    _same(run_programme(MATERIAL, PROGRAMME, client=client, chunk_size=45), in_process)


def test_scheduler_address(client, in_process):
    # the --scheduler path: connect to a running scheduler by its tcp:// address
    remote = run_programme(MATERIAL, PROGRAMME, scheduler=client.scheduler.address)
    assert remote.metadata["backend"] == f"dask {client.scheduler.address}"
    _same(remote, in_process)


def test_bench_tasks_on_dask(client):
    from judderlab.bench import RPM, BenchCase
    from judderlab.friction.laws import LinearFriction
    from judderlab.scaleout import run_bench_tasks

    cases = [BenchCase("m", f"c{k}", LinearFriction(0.43, float(g)), 500 * RPM)
             for k, g in enumerate(np.linspace(-0.01, 0.01, 8))]
    local, _ = run_bench_tasks(cases, chunk_size=3, damping=0.363, dt=5e-3, output_interval=1e-2)
    remote, info = run_bench_tasks(cases, chunk_size=3, client=client, damping=0.363, dt=5e-3, output_interval=1e-2)
    assert info["backend"].startswith("dask") and remote == local


def test_killing_a_worker_mid_run_still_gives_the_same_result(client, in_process):
    """A worker killed while it computes (SIGKILL, after the run's first chunk finished and
    while chunks are still assigned) loses its tasks; the scheduler computes them again
    and the result is the in-process one to the bit. The kill comes from a thread watching
    the scheduler rather than from a finished chunk's callback: the chunks are reported in
    order, and where chunk 0's worker started slower than the other, every chunk could be
    done by the time chunk 0 is reported (no worker busy then to kill)."""
    import threading
    import time

    killed = []
    stop = threading.Event()

    def finished(dask_scheduler):  # tasks whose results are held: the run's finished chunks
        return sum(1 for ts in dask_scheduler.tasks.values() if ts.state == "memory")

    def kill_one():
        while not stop.is_set():
            processing = {w: keys for w, keys in client.processing().items() if keys}
            if processing and client.run_on_scheduler(finished) >= 1:  # one chunk done, others under way
                worker = sorted(processing)[0]
                pid = client.run(os.getpid, workers=[worker])[worker]
                os.kill(pid, signal.SIGKILL)
                killed.append((worker, pid, len(processing[worker])))
                return
            time.sleep(0.002)

    watcher = threading.Thread(target=kill_one, daemon=True)
    watcher.start()
    try:
        remote = run_programme(MATERIAL, PROGRAMME, client=client, chunk_size=15)
    finally:
        stop.set()
        watcher.join(30)
    assert killed and killed[0][2] >= 1, "no worker was busy after the first chunk finished"
    _same(remote, in_process)
    client.wait_for_workers(2, timeout=60)  # the nanny restarts the killed worker


# `make test-slow`: the command line end to end on a second local cluster it starts itself
# (two more worker processes importing judderlab: ~14 s of CPU, most of this file's cost);
# the same programme on Dask equal to in-process is
# test_dask_equals_in_process_to_the_last_bit above, --workers 0 and a bad --scheduler are
# refused in tests/unit (test_cli_bad_input.py, programme/test_runner.py)
@pytest.mark.slow
def test_cli_workers_option(tmp_path, capsys, in_process):
    from judderlab.cli import main

    mfile = tmp_path / "m.toml"
    mfile.write_text(
        'name = "hot-judder"\n'
        '[conditions.60C]\nlaw = "linear"\nmu0 = 0.42\ngradient = 0.004\n'
        '[conditions.150C]\nlaw = "linear"\nmu0 = 0.43\ngradient = -0.002\n'
        '[conditions.250C]\nlaw = "linear"\nmu0 = 0.40\ngradient = -0.006\n'
        '[conditions.after-cooling-250C]\nlaw = "linear"\nmu0 = 0.43\ngradient = -0.003\nafter_cooling = true\n',
        encoding="utf-8")
    pfile = tmp_path / "p.toml"
    pfile.write_text(
        'seed = 5\n[scatter]\nmu0 = 0.01\ngradient = "0.001 s/m"\n[bench]\nchunk_size = 30\n'
        '[[stages]]\nspeed = "500 rpm"\ntemperature = "60 degC"\nengagements = 60\n'
        '[[stages]]\nspeed = "800 rpm"\ntemperature = "250 degC"\nengagements = 60\ncool_to = "50 degC"\n'
        '[[stages]]\nspeed = "200 rpm"\ntemperature = "60 degC"\nengagements = 60\n', encoding="utf-8")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        status = main(["programme", str(mfile), "--programme", str(pfile), "--workers", "2", "--json"])
    assert status == 0
    data = json.loads(capsys.readouterr().out)
    assert data["metadata"]["backend"] == "dask LocalCluster (2 workers)"
    assert data["stages"] == in_process.stage_records()
