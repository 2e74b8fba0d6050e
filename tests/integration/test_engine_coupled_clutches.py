"""Dynamically coupled clutches: reference integrator against the batch kernel.

Chain of four inertias joined by three clutches, engaged one after another by ramped
normal forces (starts 0.05, 0.30, 0.60 s), an engine-like drive on the first inertia
(mean 40 N*m plus 15 N*m at 8 Hz), a road load (-10 N*m) and a bearing damper on the
last; three different friction laws (falling linear, rising linear, Stribeck). There is
no closed form, so the two integrators - written independently (readable adaptive DOP853
with located events over the component dataclasses vs. fixed-step RK4 over compiled
arrays) - are each other's reference (style guide habit 7).

Compared: the sequence of (component, kind, mode) events must be identical; event
times agree within 1e-5 s (1 % of the kernel's step: the kernel locates each event
inside its step by re-stepping the member to it; observed 2e-10 s); speeds agree within
1e-8 of the speed range. Why 1e-8: between switches both integrate the same smooth ODE
(RK4 error (lambda dt)^4 ~ 1e-8 here) and the switches happen at the same instants
(observed 7e-11). A mode switch at the step end instead (the kernel before it located
events) left ~1e-3 of the range, a switch a step off alpha dt ~ 2 rad/s (alpha ~ 2300
rad/s^2 from the simulated accelerations).
"""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.drivetrain import (
    Clutch,
    Constant,
    Damper,
    Inertia,
    Network,
    Ramp,
    Sine,
    Sum,
    TorqueSource,
    simulate,
)
from judderlab.friction import LinearFriction, StribeckFriction

T_END = 1.5  # [s]
OUTPUT = 1e-3  # [s]
SPEEDS = ["J1.w", "J2.w", "J3.w", "J4.w"]


def chain(forces):
    """forces: peak normal forces [N] of the three clutches."""
    f1, f2, f3 = forces
    return Network((
        Inertia("J1", 0.2, w0=150.0),  # engine side spinning at ~1430 rpm
        TorqueSource("drive", "J1", Sum((Constant(40.0), Sine(15.0, 8.0)))),
        Clutch("c1", "J1", "J2", Ramp(f1, 0.2, start=0.05), LinearFriction(0.35, -0.002), 0.08),
        Inertia("J2", 0.05),
        Clutch("c2", "J2", "J3", Ramp(f2, 0.2, start=0.30), LinearFriction(0.30, 0.004), 0.09),
        Inertia("J3", 0.1),
        Clutch("c3", "J3", "J4", Ramp(f3, 0.2, start=0.60), StribeckFriction(0.30, 0.38, 2.0), 0.10),
        Inertia("J4", 0.5),
        Damper("bearing", "J4", 0.3),
        TorqueSource("road", "J4", -10.0),
    ))



FORCES = {  # peak normal forces [N] of c1, c2, c3
    # each clutch closes slipping, locks up, and stays locked: close/stick x 3
    "sequential_lockup": (3000.0, 2500.0, 1500.0),
    # c2 is too weak for the load step when c3 engages: it breaks away and re-locks
    "breakaway_and_relock": (1500.0, 1500.0, 1500.0),
}
_XFAIL: dict = {}

EXPECTED_KINDS = {
    "sequential_lockup": [("c1", "close", -1), ("c1", "stick", 0), ("c2", "close", -1), ("c2", "stick", 0),
                          ("c3", "close", -1), ("c3", "stick", 0)],
    "breakaway_and_relock": [("c1", "close", -1), ("c1", "stick", 0), ("c2", "close", -1), ("c2", "stick", 0),
                             ("c3", "close", -1), ("c2", "breakaway", -1), ("c3", "stick", 0), ("c2", "stick", 0)],
}


_KERNEL_RUNS: dict = {}


def _kernel(name):
    if name not in _KERNEL_RUNS:
        _KERNEL_RUNS[name] = simulate(chain(FORCES[name]), t_end=T_END, output_interval=OUTPUT, solver="batch")
    return _KERNEL_RUNS[name]


@pytest.mark.parametrize("name", list(FORCES))
def test_kernel_mode_sequence_is_the_designed_one(name):
    """Guards the scenario itself (on the kernel, which handles every switch kind)."""
    res = _kernel(name)
    assert res.status == "ok", res.message
    assert [(e.component, e.kind, e.mode) for e in res.events] == EXPECTED_KINDS[name]


@pytest.mark.parametrize("name", [pytest.param(n, marks=_XFAIL.get(n, ())) for n in FORCES])
def test_reference_and_kernel_agree(name, deadline):
    net = chain(FORCES[name])
    bat = _kernel(name)
    with deadline(20.0, "reference run of the clutch chain"):  # a correct run takes < 1 s
        ref = simulate(net, t_end=T_END, output_interval=OUTPUT, solver="reference")
    assert ref.status == "ok", ref.message
    assert bat.status == "ok", bat.message

    seq_ref = [(e.component, e.kind, e.mode) for e in ref.events]
    seq_bat = [(e.component, e.kind, e.mode) for e in bat.events]
    assert seq_bat == seq_ref
    dt = bat.metadata["dt"]
    assert dt == pytest.approx(1e-3)
    np.testing.assert_allclose([e.time for e in bat.events], [e.time for e in ref.events], rtol=0, atol=1e-5)

    assert np.array_equal(ref.t, bat.t)
    span = max(float(np.ptp(ref[s])) for s in SPEEDS)
    for s in SPEEDS:
        np.testing.assert_allclose(bat[s], ref[s], rtol=0, atol=1e-8 * span, err_msg=s)
    # a stuck clutch transmits at most its static capacity peak * i * F_n * r_m * mu(0)
    # (1e-9 relative: the constraint torque is computed exactly, not integrated)
    for res in (ref, bat):
        for clutch in net.clutches:
            stuck = res[f"{clutch.name}.mode"] == 0
            cap = (clutch.peak * clutch.surfaces * res[f"{clutch.name}.F_n"] * clutch.mean_radius
                   * float(clutch.friction.mu(0.0)))
            assert np.all(np.abs(res[f"{clutch.name}.tau"][stuck]) <= cap[stuck] * (1 + 1e-9)), \
                (res.metadata["solver"], clutch.name)
