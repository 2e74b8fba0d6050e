"""Clutch and brake scenarios with closed-form solutions.

1. Wear-dynamometer engagement (thesis §5.3, Sincotec KDK24): motor held at 1500 rpm by its
   inverter (a speed source) -> single-plate clutch (i = 2 surfaces, diaphragm force
   F_n = 1800 N, standard facing 200/134 mm so r_m by Eq. 3.14) -> 2.0 kg*m^2 flywheel at
   rest, constant mu = 0.3. The sliding torque T = i F_n r_m mu is constant, so the
   flywheel accelerates uniformly and locks up at t_lock = J omega / T; a prescribed-speed
   drive then dissipates exactly the flywheel's final kinetic energy 1/2 J omega^2
   (source work T omega t_lock = J omega^2, half stored, half dissipated).

2. Stuck-then-breakaway: an inertia held by a brake (constant force, static peak
   factor p) under a torque ramp T = k t. It stays stuck while k t <= p i F r_m mu(0)
   and breaks away at t_b = p i F r_m mu(0) / k; then it slides with mu(v),
   v = r_m w, which for a linear law mu0 + g v gives the linear ODE
       J dw/dt = k t - i F r_m (mu0 + g r_m w),
   solved in closed form below.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.drivetrain import (
    Brake,
    Clutch,
    Inertia,
    Network,
    Ramp,
    SpeedSource,
    TorqueSource,
    mean_radius_uniform_wear,
    simulate,
)
from judderlab.friction import LinearFriction

# --- 1. wear dynamometer ------------------------------------------------------------------
DYNO_SPEED = 1500 * 2 * math.pi / 60  # [rad/s] motor 1500 rpm, thesis §5.3
DYNO_J = 2.0  # [kg*m^2] flywheel, thesis §5.3
DYNO_RM = mean_radius_uniform_wear(0.200 / 2, 0.134 / 2)  # [m] facing 200/134 mm
DYNO_MU = 0.3  # [-]
SURFACES = 2


def _dyno(force):
    return Network((
        SpeedSource("motor", "motor", DYNO_SPEED),
        Clutch("clutch", "motor", "flywheel", force, LinearFriction(DYNO_MU, 0.0), DYNO_RM, surfaces=SURFACES),
        Inertia("flywheel", DYNO_J),
    ))


def test_mean_radius_of_the_standard_facing():
    # Eq. (3.14) by hand: (2/3)(0.1^3 - 0.067^3)/(0.1^2 - 0.067^2)
    expected = (2 / 3) * (0.001 - 0.067**3) / (0.01 - 0.067**2)
    assert DYNO_RM == pytest.approx(expected, rel=1e-14)
    assert DYNO_RM == pytest.approx(0.084587, abs=1e-6)


@pytest.mark.parametrize("solver", ["reference", "batch"])
@pytest.mark.parametrize("force", [1600.0, 1800.0, 2000.0])  # 1800 +- 200 N, thesis §5.3
def test_wear_dyno_engagement_locks_up_on_time_and_stays_locked(force, solver):
    t_end = 5.0  # [s] lock-up is at ~3.1-3.9 s
    res = simulate(_dyno(force), t_end=t_end, output_interval=1e-2, solver=solver)
    assert res.status == "ok", res.message
    torque = SURFACES * force * DYNO_RM * DYNO_MU  # [N*m]
    t_lock = DYNO_J * DYNO_SPEED / torque  # [s]
    dt = res.metadata.get("dt")

    # events: close into backward slip (w_rel = w_flywheel - w_motor < 0), one stick, nothing after
    kinds = [(e.component, e.kind, e.mode) for e in res.events]
    assert kinds == [("clutch", "close", -1), ("clutch", "stick", 0)]
    assert res.events[0].time == 0.0
    # reference: w_rel is exactly linear in t, its zero is located to rounding -> 1e-9 s;
    # batch: the kernel's documented contract is one step (plus rounding of t = n dt).
    assert res.events[1].time == pytest.approx(t_lock, abs=1e-9 if solver == "reference" else dt * (1 + 1e-9))

    slipping = res.t < t_lock - 1e-9
    locked = res.t > t_lock + (dt or 0.0)
    # slip phase: uniform acceleration, polynomial in t -> both integrators exact to rounding
    np.testing.assert_allclose(res["flywheel.w"][slipping], torque / DYNO_J * res.t[slipping],
                               rtol=1e-10, atol=1e-9)
    np.testing.assert_array_equal(res["clutch.mode"][slipping], -1.0)
    E_slip = torque * (DYNO_SPEED * res.t - 0.5 * torque / DYNO_J * res.t**2)
    np.testing.assert_allclose(res["clutch.E"][slipping], E_slip[slipping], rtol=1e-10, atol=1e-6)
    # locked: stuck to the end, speeds equal, no torque needed at constant speed
    np.testing.assert_array_equal(res["clutch.mode"][locked], 0.0)
    np.testing.assert_allclose(res["flywheel.w"][locked], DYNO_SPEED, rtol=1e-12)
    np.testing.assert_allclose(res["clutch.w_rel"][locked], 0.0, atol=1e-9 * DYNO_SPEED)
    np.testing.assert_allclose(res["clutch.tau"][locked], 0.0, atol=1e-6 * torque)

    # the source's work splits into the flywheel's kinetic energy and the clutch's loss
    E = res.dissipated["clutch"]
    assert res["W_sources"][-1] == pytest.approx(E + 0.5 * DYNO_J * res["flywheel.w"][-1] ** 2, rel=1e-9)




@pytest.mark.parametrize("solver", [
    "reference",
    "batch",
])
# [kg*m^2] the dyno's, and a light one sized so that the lock-up falls mid-step at dt = 1 ms
# (t_lock = 86.5 ms), where the kernel's overshoot is about half a step
@pytest.mark.parametrize("flywheel", [DYNO_J, 86.5e-3 * SURFACES * 1800.0 * DYNO_RM * DYNO_MU / DYNO_SPEED],
                         ids=["dyno_2.0", "light_0.0503"])
def test_prescribed_speed_engagement_dissipates_half_j_omega_squared(flywheel, solver):
    """Closed form: the source does T*omega*t_lock = J*omega^2 of work, half of which ends up
    in the flywheel, so the clutch dissipates exactly 1/2 J omega^2 whatever F_n and mu."""
    net = Network((
        SpeedSource("motor", "motor", DYNO_SPEED),
        Clutch("clutch", "motor", "flywheel", 1800.0, LinearFriction(DYNO_MU, 0.0), DYNO_RM, surfaces=SURFACES),
        Inertia("flywheel", flywheel),
    ))
    torque = SURFACES * 1800.0 * DYNO_RM * DYNO_MU  # [N*m]
    t_lock = flywheel * DYNO_SPEED / torque
    res = simulate(net, t_end=t_lock + 0.5, output_interval=1e-2, solver=solver)
    assert res.status == "ok", res.message
    energy = 0.5 * flywheel * DYNO_SPEED**2  # [J] 24.7 kJ for the dyno (its ~25 kJ per engagement)
    if solver == "reference":
        # energies are integrated states at rtol 1e-10 and the lock-up is located: 1e-8
        rtol = 1e-8
    else:
        # a lock-up detected up to one step late changes the loss only at second order,
        # because w_rel ~ 0 there: |error| <~ T * alpha * dt^2 (alpha = T/J), doubled.
        dt = res.metadata["dt"]
        rtol = 2 * torque * (torque / flywheel) * dt**2 / energy
    assert res.dissipated["clutch"] == pytest.approx(energy, rel=rtol)


# --- 2. stuck then breakaway ----------------------------------------------------------------
BRAKE_J = 0.5  # [kg*m^2]
BRAKE_F = 1000.0  # [N]
BRAKE_RM = 0.0845  # [m] bench mean radius, thesis §5.2
BRAKE_MU0 = 0.4  # [-]
RAMP_RATE = 100.0  # [N*m/s] T = k t
T_END_BRAKE = 1.5  # [s]


def _brake_net(peak, gradient):
    return Network((
        Inertia("J", BRAKE_J),
        Brake("brake", "J", BRAKE_F, LinearFriction(BRAKE_MU0, gradient), BRAKE_RM, surfaces=SURFACES, peak=peak),
        TorqueSource("drive", "J", Ramp(height=RAMP_RATE * 10.0, duration=10.0)),  # k t up to t = 10 s
    ))


def _sliding_speed(t, t_b, gradient):
    """Closed-form w(t) after breakaway at t_b for mu = mu0 + g r_m w (w >= 0)."""
    T0 = SURFACES * BRAKE_F * BRAKE_RM * BRAKE_MU0  # [N*m] kinetic torque at v = 0
    beta = SURFACES * BRAKE_F * BRAKE_RM**2 * gradient / BRAKE_J  # [1/s]
    c0 = (RAMP_RATE * t_b - T0) / BRAKE_J  # [rad/s^2] initial excess acceleration (peak - 1)
    c1 = RAMP_RATE / BRAKE_J  # [rad/s^3]
    tau = np.clip(t - t_b, 0.0, None)
    if beta == 0.0:
        return c0 * tau + 0.5 * c1 * tau**2
    g = -np.expm1(-beta * tau) / beta  # (1 - exp(-beta tau)) / beta
    return c0 * g + c1 * (tau - g) / beta




@pytest.mark.parametrize("solver", [
    "reference",
    "batch",
])
@pytest.mark.parametrize("gradient", [-0.01, 0.01])  # [s/m] the thesis' range of mu'
@pytest.mark.parametrize("peak", [1.0, 1.3])
def test_brake_breaks_away_when_the_ramp_reaches_static_capacity(peak, gradient, solver, deadline):
    # a correct run takes ~0.5 s; 5 s turns the reference hang into a failure quickly
    with deadline(5.0, f"simulate(solver={solver!r})"):
        res = simulate(_brake_net(peak, gradient), t_end=T_END_BRAKE, output_interval=1e-3, solver=solver)
    assert res.status == "ok", res.message
    capacity = peak * SURFACES * BRAKE_F * BRAKE_RM * BRAKE_MU0  # [N*m] static, mu(0) = mu0
    t_b = capacity / RAMP_RATE  # [s] 0.676 s (p = 1) or 0.879 s (p = 1.3)
    dt = res.metadata.get("dt", 0.0)

    kinds = [(e.kind, e.mode) for e in res.events if e.kind != "stick" or e.time > 0.0]
    # closes stuck at t = 0 (at rest), breaks away forward (w_rel = w > 0), nothing else
    assert kinds == [("close", 0), ("breakaway", 1)]
    brk = res.events_of("brake", "breakaway")[0]
    # reference: located root of a linear excess torque -> 1e-9 s. batch: the kernel tests
    # capacity at step starts and interpolates the excess linearly; when the crossing
    # falls on a grid point it is reported one step late, so one step (plus rounding of
    # t = n dt, hence the 1e-9 relative) is the contract.
    assert brk.time == pytest.approx(t_b, abs=1e-9 if solver == "reference" else dt * (1 + 1e-9))

    stuck = res.t < t_b - dt - 1e-9
    np.testing.assert_array_equal(res["brake.mode"][stuck], 0.0)
    np.testing.assert_array_equal(res["J.w"][stuck], 0.0)
    # while stuck the brake holds the drive: tau (on the inertia) = -k t
    np.testing.assert_allclose(res["brake.tau"][stuck], -RAMP_RATE * res.t[stuck], rtol=1e-10, atol=1e-9)

    sliding = res.t > t_b + dt + 1e-9
    np.testing.assert_array_equal(res["brake.mode"][sliding], 1.0)
    expected = _sliding_speed(res.t, t_b, gradient)
    if solver == "reference":
        # located breakaway and rtol 1e-10: 1e-7 of the final speed is generous
        atol = 1e-7 * expected[-1]
    else:
        # the kernel starts sliding at the first step start after t_b, a delay of at most
        # one step: the speed lags by at most max(dw/dt) * dt; RK4's own error is far smaller
        # (smooth linear ODE). 1.5 x that bound.
        max_accel = (RAMP_RATE * T_END_BRAKE - SURFACES * BRAKE_F * BRAKE_RM
                     * (BRAKE_MU0 + gradient * BRAKE_RM * expected.max())) / BRAKE_J
        atol = 1.5 * max_accel * dt
    np.testing.assert_allclose(res["J.w"][sliding], expected[sliding], rtol=0, atol=atol)
    # sliding torque follows mu(v) at the simulated sliding speed
    v = BRAKE_RM * res["J.w"][sliding]
    np.testing.assert_allclose(res["brake.v"][sliding], v, rtol=1e-12)
    np.testing.assert_allclose(res["brake.tau"][sliding],
                               -SURFACES * BRAKE_F * BRAKE_RM * (BRAKE_MU0 + gradient * v), rtol=1e-10)
