"""Energy balance of clutch engagements, from the result columns.

First law over [0, t]:  W_sources = dKE + dPE + E_damper + sum of clutch dissipation E,
with KE = sum 1/2 J w^2 over every inertia (including one a speed source drives, whose
inertial torque the source supplies), PE = sum 1/2 K (phi_b - phi_a - phi_rel0)^2 over
the springs, all computed here from the angle and speed columns - independent of how
the engine integrates its energy columns.

Acceptance (project requirement): the two sides agree within 0.1 % of the dissipated
energy over the whole run. The asserted tolerances are tighter, per solver:
* reference - every energy is an integrated state at rtol = atol = 1e-10 and every mode
  switch is located, so 1e-7 of the dissipation is generous;
* batch - RK4 integrates the energies in the same stages as the motion (error
  ~(omega dt)^4, ~1e-5 here), and at a lock-up the kernel books the kinetic energy its
  projection removes as dissipation, so the balance stays closed; 1e-4 keeps a 10x
  margin below the 0.1 % requirement.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.drivetrain import (
    GROUND,
    Clutch,
    Damper,
    Inertia,
    Network,
    Ramp,
    Sine,
    SpeedSource,
    SpringDamper,
    Sum,
    Table,
    TorqueSource,
    mean_radius_uniform_wear,
    simulate,
)
from judderlab.friction import LinearFriction, StribeckFriction

RTOL = {"reference": 1e-7, "batch": 1e-4}
REQUIREMENT = 1e-3  # 0.1 %


def _angle(res, node):
    return np.zeros_like(res.t) if node == GROUND else res[f"{node}.phi"]


def energy_residual(net, res):
    """(W - dKE - dPE - E_damper) - sum E_clutch over time, and the total dissipation [J]."""
    ke = np.zeros_like(res.t)
    pe = np.zeros_like(res.t)
    for c in net.components:
        if isinstance(c, Inertia):
            ke += 0.5 * c.J * res[f"{c.name}.w"] ** 2
        elif isinstance(c, SpringDamper):
            pe += 0.5 * c.stiffness * (_angle(res, c.b) - _angle(res, c.a) - c.phi_rel0) ** 2
    e_clutch = sum(res[f"{c.name}.E"] for c in net.clutches)
    lhs = res["W_sources"] - (ke - ke[0]) - (pe - pe[0]) - res["E_damper"]
    return lhs - e_clutch, float(e_clutch[-1])


# --- scenarios ------------------------------------------------------------------------------
W500 = 500 * 2 * math.pi / 60  # [rad/s] bench motor speed (thesis §5.2)
W1500 = 1500 * 2 * math.pi / 60  # [rad/s] dyno motor speed (thesis §5.3)
RM_DYNO = mean_radius_uniform_wear(0.100, 0.067)


def wear_dyno():
    """Speed source 1500 rpm -> clutch -> 2 kg*m^2 flywheel (thesis §5.3); one lock-up."""
    return Network((SpeedSource("motor", "motor", W1500),
                    Clutch("clutch", "motor", "flywheel", 1800.0, LinearFriction(0.3, 0.0), RM_DYNO),
                    Inertia("flywheel", 2.0)))


def driven_inertia_dyno():
    """A motor *inertia* run up by its speed source (its KE counts), a falling mu(v) and a
    ramped clamp load, a bearing damper on the flywheel; locks up before the end."""
    return Network((Inertia("motor", 0.5),
                    SpeedSource("drive", "motor", Ramp(height=W1500, duration=0.5, offset=20.0)),
                    Clutch("clutch", "motor", "flywheel", Ramp(1800.0, 0.3, start=0.1),
                           LinearFriction(0.35, -0.004), RM_DYNO),
                    Inertia("flywheel", 0.6),
                    Damper("bearing", "flywheel", 0.05)))


def torque_driven_pair():
    """Torque source on a spinning engine inertia -> clutch -> load inertia with a damper;
    a Stribeck law; the pair locks up and the torque stays within capacity."""
    return Network((Inertia("engine", 0.15, w0=150.0),
                    TorqueSource("engine_torque", "engine", Sum((40.0, Sine(10.0, 7.0)))),
                    Clutch("clutch", "engine", "load", Ramp(2500.0, 0.2),
                           StribeckFriction(0.32, 0.40, 3.0), 0.09),
                    Inertia("load", 0.4),
                    Damper("drag", "load", 0.2)))


def judder_bench_engagement(damping=0.231):
    """The judder bench (thesis §5.2): 500 rpm motor -> clutch -> disc on a torsion bar to
    ground + machine damper; mu = 0.50 - 0.003 v; the load ramps up, slips ~1 s, the
    clutch opens at 1.6 s and the bar rings down freely."""
    return Network((SpeedSource("motor", "motor", W500),
                    Clutch("clutch", "motor", "disc", Table((0.0, 0.5, 1.5, 1.6), (0.0, 1800.0, 1800.0, 0.0)),
                           LinearFriction(0.50, -0.003), 0.0845),
                    Inertia("disc", 0.035),
                    SpringDamper("bar", GROUND, "disc", stiffness=100.0, damping=damping)))


def judder_bench_stick_slip():
    """The bench with a fast (50 ms) load rise and C = 0.066 N*m*s/rad (Fig. 49's diverging
    case): the light disc catches the motor, sticks, the bar winds up until breakaway, and
    the cycle repeats (stick-slip) until the clutch opens."""
    return Network((SpeedSource("motor", "motor", W500),
                    Clutch("clutch", "motor", "disc", Table((0.0, 0.05, 1.5, 1.6), (0.0, 1800.0, 1800.0, 0.0)),
                           LinearFriction(0.50, -0.003), 0.0845),
                    Inertia("disc", 0.035),
                    SpringDamper("bar", GROUND, "disc", stiffness=100.0, damping=0.066)))


SCENARIOS = {  # name: (network factory, t_end [s], output interval [s])
    "wear_dyno": (wear_dyno, 4.0, 1e-2),
    "driven_inertia_dyno": (driven_inertia_dyno, 1.5, 1e-3),
    "torque_driven_pair": (torque_driven_pair, 1.0, 1e-3),
    "judder_bench_C0.231": (lambda: judder_bench_engagement(0.231), 2.5, 1e-3),
    "judder_bench_C0.066": (lambda: judder_bench_engagement(0.066), 2.5, 1e-3),
    "judder_bench_stick_slip": (judder_bench_stick_slip, 2.5, 1e-3),
}

def _cases(tight):
    out = []
    for name in SCENARIOS:
        for solver in ("reference", "batch"):
            marks = []
            out.append(pytest.param(name, solver, marks=marks, id=f"{name}-{solver}"))
    return out


_OUTCOMES: dict = {}  # (name, solver) -> result or exception; both tests share one run


def _run(name, solver, deadline):
    build, t_end, output = SCENARIOS[name]
    net = build()
    key = (name, solver)
    if key not in _OUTCOMES:
        # a correct run takes < 1 s; the deadline turns an integrator hang into a failure
        try:
            with deadline(10.0, f"{name} on the {solver} solver"):
                _OUTCOMES[key] = simulate(net, t_end=t_end, output_interval=output, solver=solver)
        except Exception as exc:  # remembered so that a hang costs the deadline only once
            _OUTCOMES[key] = exc
    res = _OUTCOMES[key]
    if isinstance(res, Exception):
        raise res
    assert res.status == "ok", res.message
    residual, dissipated = energy_residual(net, res)
    assert dissipated > 100.0  # a real engagement: > 100 J through the clutch
    return res, float(np.max(np.abs(residual))), dissipated


@pytest.mark.parametrize(("name", "solver"), _cases(tight=False))
def test_energy_balance_meets_the_requirement(name, solver, deadline):
    res, worst, dissipated = _run(name, solver, deadline)
    assert worst <= REQUIREMENT * dissipated
    # dissipation never decreases and the damper only takes energy out. The reference
    # locates every stick, so its clutch energy is monotone to rounding. The kernel keeps
    # the modes frozen over a step: in the step where w_rel crosses zero the friction
    # torque acts on against the reversed slip for the rest of the step and books
    # -|tau| |w_rel| < 0 there, at most |tau|max * |step change of w_rel|max * dt / 2.
    slack = 1e-9 * dissipated
    if solver == "batch":
        dt = res.metadata["dt"]
        slack += 0.5 * np.max(np.abs(res["clutch.tau"])) * np.max(np.abs(np.diff(res["clutch.w_rel"]))) * dt
    assert np.all(np.diff(res["clutch.E"]) >= -slack)
    assert np.all(np.diff(res["E_damper"]) >= -1e-9 * dissipated)


@pytest.mark.parametrize(("name", "solver"), _cases(tight=True))
def test_energy_balance_to_integrator_accuracy(name, solver, deadline):
    _, worst, dissipated = _run(name, solver, deadline)
    assert worst <= RTOL[solver] * dissipated


def test_scenarios_exercise_the_modes_they_claim():
    """Guard against a scenario silently degenerating (e.g. never locking up)."""
    kinds = {}
    for name, (build, t_end, output) in SCENARIOS.items():
        res = simulate(build(), t_end=t_end, output_interval=output, solver="batch")
        kinds[name] = [e.kind for e in res.events]
    assert kinds["wear_dyno"] == ["close", "stick"]
    assert kinds["driven_inertia_dyno"] == ["close", "stick"]
    assert kinds["torque_driven_pair"] == ["close", "stick"]
    assert kinds["judder_bench_C0.231"] == ["close", "open"]
    assert kinds["judder_bench_C0.066"] == ["close", "open"]
    stick_slip = kinds["judder_bench_stick_slip"]
    assert stick_slip[0] == "close" and stick_slip[-1] == "open"
    assert stick_slip.count("stick") >= 5 and stick_slip.count("breakaway") >= 5
