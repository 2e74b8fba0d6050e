"""Batch options that change what is computed or kept, not the motion."""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.drivetrain import (Clutch, Constant, Damper, Inertia, Network, Ramp, SpeedSource, SpringDamper,
                                  simulate_batch)
from judderlab.errors import ModelError
from judderlab.friction import LinearFriction


def _stick_slip_bench():
    # Fig. 49's diverging case: the disc catches the motor, so sticks and breakaways occur
    return Network([SpeedSource("motor", "motor", Constant(52.36)), Inertia("disc", 0.035),
                    SpringDamper("bar", "disc", "ground", stiffness=100.0), Damper("brake", "disc", 0.033),
                    Clutch("clutch", "motor", "disc", Ramp(1800.0, 0.05), LinearFriction(0.5, -0.01), 0.0845, 2)])


def test_energy_off_leaves_the_motion_and_events_unchanged():
    """The energy integrals only observe the motion: switching them off must give the
    very same numbers (exact equality) and the same events."""
    net = _stick_slip_bench()
    params = {"brake.damping": np.array([0.033, 0.1, 0.3])}
    on = simulate_batch(net, params, t_end=1.0, output_interval=1e-3)
    off = simulate_batch(net, params, t_end=1.0, output_interval=1e-3, energy=False)
    for name in ("disc.phi", "disc.w", "clutch.tau", "clutch.mode"):
        assert np.array_equal(on.column(name), off.column(name)), name
    assert on.events == off.events
    assert any(e.kind == "stick" for e in on.events[0])  # the case does exercise the switches
    assert "clutch.E" not in off[0].columns and "W_sources" not in off[0].columns
    with pytest.raises(ValueError, match="energy=False"):
        off.dissipated
    with pytest.raises(ModelError, match="energy=True"):
        simulate_batch(net, params, t_end=0.1, outputs=["clutch.E"], energy=False)


def test_outputs_selects_columns_and_rejects_unknown_names():
    net = _stick_slip_bench()
    res = simulate_batch(net, t_end=0.2, output_interval=1e-3, outputs=["disc.phi"])
    assert set(res[0].columns) == {"disc.phi"}
    with pytest.raises(ModelError, match="unknown output column"):
        simulate_batch(net, t_end=0.2, outputs=["disc.theta"])


@pytest.mark.parametrize("chunk_size", [512, 2])
def test_a_batch_setup_runs_again_the_same(chunk_size):
    """simulate_batch is batch_setup then run_setup; a setup run twice (launch-mc's plans are
    built ahead and could be) gives the same run both times - the kernel integrates its own
    copy of the start state, also when one chunk is the whole batch (chunk_size 512 here)."""
    import sys

    sim = sys.modules["judderlab.drivetrain.simulate"]
    params = {"brake.damping": np.array([0.033, 0.1, 0.3])}
    setup = sim.batch_setup(_stick_slip_bench(), params, t_end=0.5, output_interval=1e-3)
    first = sim.run_setup(setup, chunk_size=chunk_size)
    second = sim.run_setup(setup, chunk_size=chunk_size)
    for name in ("disc.phi", "disc.w", "clutch.tau"):
        assert np.array_equal(first.column(name), second.column(name)), name
    assert first.events == second.events
    direct = simulate_batch(_stick_slip_bench(), params, t_end=0.5, output_interval=1e-3, chunk_size=chunk_size)
    assert np.array_equal(direct.column("disc.phi"), first.column("disc.phi"))


def test_a_cancelled_run_stops_before_its_next_kernel_call():
    """run_setup's cancel event (set by a pipeline ending on Ctrl-C) is checked before each
    kernel call of chunk_size members: set before the run, no call is made; set while the
    run goes (here from the progress of the first call, one thread), the calls after it are
    not made and RunCancelled is raised; never set, the run is the plain one."""
    import sys
    import threading

    sim = sys.modules["judderlab.drivetrain.simulate"]
    params = {"brake.damping": np.array([0.033, 0.1, 0.3, 0.2])}
    setup = sim.batch_setup(_stick_slip_bench(), params, t_end=0.2, output_interval=1e-3)
    cancel = threading.Event()
    plain = sim.run_setup(setup, chunk_size=1, threads=1, cancel=cancel)
    assert np.array_equal(plain.column("disc.phi"), sim.run_setup(setup, chunk_size=1, threads=1).column("disc.phi"))
    cancel.set()
    with pytest.raises(sim.RunCancelled):
        sim.run_setup(setup, chunk_size=1, threads=1, cancel=cancel)
    calls = []

    def progress(done, total):
        calls.append(done)
        cancel.set()

    cancel.clear()
    with pytest.raises(sim.RunCancelled):
        sim.run_setup(setup, chunk_size=1, threads=1, cancel=cancel, progress=progress)
    assert calls == [1]  # one member's kernel call of four made


def test_runs_sharing_one_kernel_pool_are_the_plain_runs():
    """run_setup's ``pool``: two runs submitted at once from two threads to one executor of
    two workers (launch-mc's pipeline: two chunks' engine runs, their kernel calls on one
    pool) give each the run made alone, columns, events and statuses, exactly; a cancel
    set before a run on the pool makes no call and raises RunCancelled, and the pool
    still runs the next run."""
    import sys
    import threading
    from concurrent.futures import ThreadPoolExecutor

    sim = sys.modules["judderlab.drivetrain.simulate"]
    one = sim.batch_setup(_stick_slip_bench(), {"brake.damping": np.array([0.033, 0.1, 0.3, 0.2])},
                          t_end=0.3, output_interval=1e-3)
    two = sim.batch_setup(_stick_slip_bench(), {"brake.damping": np.array([0.05, 0.4, 0.01])},
                          t_end=0.3, output_interval=1e-3)
    alone = [sim.run_setup(s, chunk_size=1, threads=1) for s in (one, two)]
    with ThreadPoolExecutor(2) as pool, ThreadPoolExecutor(2) as drivers:
        runs = [drivers.submit(sim.run_setup, s, chunk_size=1, pool=pool) for s in (one, two)]
        shared = [r.result() for r in runs]
        cancel = threading.Event()
        cancel.set()
        with pytest.raises(sim.RunCancelled):
            sim.run_setup(one, chunk_size=1, pool=pool, cancel=cancel)
        again = sim.run_setup(two, chunk_size=2, pool=pool)
    for a, s in zip(alone, shared, strict=True):
        for name in ("disc.phi", "disc.w", "clutch.tau", "clutch.mode"):
            assert np.array_equal(a.column(name), s.column(name)), name
        assert a.events == s.events and a.status == s.status
    assert any(e.kind == "stick" for e in alone[0].events[0])  # the case exercises the switches
    assert np.array_equal(again.column("disc.phi"), alone[1].column("disc.phi"))
