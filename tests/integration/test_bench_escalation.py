"""Damping escalation on the virtual bench: strategies, design limit, stick-slip."""

import pytest

from judderlab.bench import RPM, BenchCase, cases_from_materials, run_bench
from judderlab.friction import LinearFriction
from judderlab.friction.materials import shipped_materials


def test_sequential_strategy_equals_all_levels():
    cases = cases_from_materials(shipped_materials())
    a = run_bench(cases, traces=False)
    b = run_bench(cases, traces=False, strategy="sequential")
    assert a.metadata["batches"] == [110]
    assert b.metadata["batches"][0] == 10 and len(b.metadata["batches"]) == 11  # F8 60C runs all 11 levels
    assert sum(b.metadata["batches"]) < sum(a.metadata["batches"])
    for x, y in zip(a.cases, b.cases):
        assert (x.level, x.escalations, x.diverged) == (y.level, y.escalations, y.diverged)
        # each member is integrated independently of the others in its batch
        assert x.R == pytest.approx(y.R, abs=1e-12)


def test_did_not_converge_at_the_design_limit():
    # R_lin = 25.7 * 0.02 = 0.514 N m s/rad > 0.363: every level diverges
    law = LinearFriction(0.5, -0.02)
    (c,) = run_bench([BenchCase("hot", "x", law)]).cases
    assert not c.converged and c.diverged
    assert c.escalations == 10 and c.damping == pytest.approx(0.363)
    assert "did not converge at the design limit" in c.flag
    assert c.verdict == "judder-prone"
    # at 0.363 the bar grows for ~0.8 s (7 cycles) before the disc catches the motor:
    # R comes from that growth rate, within the linear-law tolerance of 2 %
    assert c.history[-1].stuck is not None
    assert c.R == pytest.approx(c.R_lin, rel=0.02)
    assert "R estimated from the growth rate" in c.flag


def test_stick_slip_is_divergence():
    # at 200 rpm the disc catches the motor early when the damping is too low
    law = LinearFriction(0.45, -0.013)
    (c,) = run_bench([BenchCase("F8-like", "60C", law, 200 * RPM)]).cases
    assert any(h.stuck is not None for h in c.history)
    assert all(h.diverged for h in c.history[:-1])
    assert c.converged and c.R == pytest.approx(c.R_lin, rel=0.02)
    result = run_bench([BenchCase("F8-like", "60C", law, 200 * RPM)], damping=0.033)
    (fixed,) = result.cases
    assert fixed.diverged and fixed.stuck
    tr = result.traces[0]
    assert (tr.mode == 0).any()  # stuck samples in the trace
    assert tr.coupled_stop < tr.windows.coupled[1]  # the coupled window ends before the first stick
