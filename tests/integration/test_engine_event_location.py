"""Events located inside the step by the batch kernel, against the reference integrator.

The batch kernel (RK4, dt = 1 ms) re-steps a member to each event it finds inside a
step (judderlab.drivetrain._kernel._jl_locate) and switches its modes there; the
reference integrator (adaptive DOP853 at rtol = atol = 1e-10) locates the same events
with scipy's root finding. Models: the two shipped multi-event examples and
examples/breakaway_chain.toml (four inertias, three clutches, a 5 Hz drive: closings by
force steps between step points, sticks, breakaways, reversals and an opening under a
falling normal force).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from judderlab.drivetrain import simulate
from judderlab.drivetrain.modelfile import load_model

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
# (file, simulated time [s]): judder_bench's first 2.5 s hold the closing and the opening
# at 2.11 s (a force falling to zero on a step point); three_clutches' 2 s all three
# lock-ups; breakaway_chain's 2 s every kind of event
MODELS = [("three_clutches.toml", 2.0), ("judder_bench.toml", 2.5), ("breakaway_chain.toml", 2.0)]
DT = 1e-3  # [s] the kernel's default step
# Tolerance of the issue: 1e-5 s = 1 % of dt. What the kernel reaches is the root
# bracket (1e-10 dt) plus the RK4 error of the event function divided by its slope;
# measured: below 2e-8 s on all three models.
TIME_TOL = 1e-5  # [s]

_RUNS: dict = {}


def _runs(name, t_end):
    if name not in _RUNS:
        net = load_model(EXAMPLES / name).network
        bat = simulate(net, t_end=t_end, output_interval=1e-3, solver="batch", dt=DT)
        ref = simulate(net, t_end=t_end, output_interval=1e-3, solver="reference")
        _RUNS[name] = (bat, ref)
    return _RUNS[name]


def _seq(res):
    return [(e.component, e.kind, e.mode) for e in res.events]


@pytest.mark.parametrize("name, t_end", MODELS)
def test_event_sequence_and_times_match_the_reference(name, t_end):
    bat, ref = _runs(name, t_end)
    assert bat.status == ref.status == "ok", (bat.message, ref.message)
    assert _seq(bat) == _seq(ref)
    np.testing.assert_allclose([e.time for e in bat.events], [e.time for e in ref.events], rtol=0, atol=TIME_TOL)


def test_breakaway_chain_has_every_kind_of_event_off_the_step_grid():
    """The model exercises what the localisation is for: every kind of event, most of
    them between step points (a switch at the step end would be off by up to dt)."""
    bat, ref = _runs("breakaway_chain.toml", 2.0)
    assert {e.kind for e in ref.events} == {"close", "stick", "breakaway", "reverse", "open"}
    off_grid = [e for e in ref.events if abs(e.time / DT - round(e.time / DT)) > 0.05]
    assert len(off_grid) >= 8
    assert {e.kind for e in off_grid} >= {"close", "stick", "breakaway", "reverse"}


@pytest.mark.parametrize("name, t_end", MODELS)
def test_energies_across_events_match_the_reference(name, t_end):
    """Slip energy per clutch: relative 1e-6. A switch made at the step end instead of
    the event (the kernel before localisation) errs by about the slip power times dt,
    1e-3 to 1e-2 of the energy on these models; RK4 with located events errs by
    (omega dt)^4-like terms, observed below 1e-7 relative."""
    bat, ref = _runs(name, t_end)
    for clutch, energy in ref.dissipated.items():
        assert bat.dissipated[clutch] == pytest.approx(energy, rel=1e-6, abs=1e-9), clutch
