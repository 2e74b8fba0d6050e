"""The thesis's 5-DOF / 4-DOF vehicle equations (5.9-5.15) as a special case of the engine.

The reference is a direct scipy solve of the printed equations (written out here, not
through the engine): the slip phase (5.9-5.14) until engine and disc speeds meet, then
the locked 4-DOF phase (5.15) with J2 joined to J1. Parameters: the c180 preset reduced
to one shaft (gear ratios reflected), a constant torque and normal force as in the thesis.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from judderlab.drivetrain import simulate
from judderlab.friction.laws import LinearFriction
from judderlab.vehicle import c180
from judderlab.vehicle.thesis_model import gregori_network, reflected_parameters

RPM = 2 * np.pi / 60
T_END = 1.5


def _params(normal_force=1433.0):
    return reflected_parameters(c180(), torque=90.0, normal_force=normal_force, engine_speed=2000 * RPM,
                                dampings=(0.01, 0.02, 0.02))


def _direct(p, mu0, slope, t_eval):
    """Eqs. (5.9)-(5.15) as printed (friction of the sliding speed r_m (w1 - w2))."""
    J1, J2, J3, J4, J5 = p.inertias
    K1, K2, K3 = p.stiffnesses
    C1, C3, C4 = p.dampings
    i, F, rm, T = p.surfaces, p.normal_force, p.mean_radius, p.torque

    def slip(t, y):
        th, w = y[:5], y[5:]
        T_emb = i * F * rm * (mu0 + slope * rm * (w[0] - w[1]))            # (5.9), w1 > w2
        dw = [(T - T_emb - C1 * w[0]) / J1,                                  # (5.10)
              (T_emb - K1 * (th[1] - th[2])) / J2,                           # (5.11)
              (K1 * (th[1] - th[2]) - K2 * (th[2] - th[3]) - C3 * w[2]) / J3,  # (5.12)
              (K2 * (th[2] - th[3]) - K3 * (th[3] - th[4]) - C4 * w[3]) / J4,  # (5.13)
              K3 * (th[3] - th[4]) / J5]                                     # (5.14)
        return np.concatenate([w, dw])

    def locked(t, y):  # (5.15): J1 + J2 one body, the angle the disc angle theta2 (twist of K1 kept)
        th, w = y[:4], y[4:]
        dw = [(T - K1 * (th[0] - th[1]) - C1 * w[0]) / (J1 + J2),
              (K1 * (th[0] - th[1]) - K2 * (th[1] - th[2]) - C3 * w[1]) / J3,
              (K2 * (th[1] - th[2]) - K3 * (th[2] - th[3]) - C4 * w[2]) / J4,
              K3 * (th[2] - th[3]) / J5]
        return np.concatenate([w, dw])

    def sync(t, y):
        return y[5] - y[6]
    sync.terminal, sync.direction = True, -1

    y0 = np.zeros(10)
    y0[5] = p.engine_speed
    a = solve_ivp(slip, (0, T_END), y0, method="DOP853", rtol=1e-11, atol=1e-11, events=sync, dense_output=True)
    t_lock = float(a.t_events[0][0])
    ya = a.y[:, -1]
    b = solve_ivp(locked, (t_lock, T_END), np.r_[ya[[1, 2, 3, 4]], ya[[5, 7, 8, 9]]], method="DOP853",
                  rtol=1e-11, atol=1e-11, dense_output=True)
    w = np.empty((5, t_eval.size))
    before = t_eval < t_lock
    w[:, before] = a.sol(t_eval[before])[5:]
    after = b.sol(t_eval[~before])[4:]
    w[:, ~before] = after[[0, 0, 1, 2, 3]]
    return t_lock, w


# The printed 4-DOF phase never breaks loose again. With a rising mu at the launch force
# (1/3 of the c180's clamp load) the lock-up shock stays within the static capacity and
# the whole run compares; with Coulomb friction the shock makes the clutch stick-slip
# (which Eq. 5.15 does not describe), so only the slip phase (5.9-5.14) compares.
@pytest.mark.parametrize("mu0, slope, whole_run", [(0.43, 0.013, True), (0.43, 0.0, False)])
def test_engine_reproduces_the_printed_equations(mu0, slope, whole_run):
    p = _params()
    net = gregori_network(p, LinearFriction(mu0, slope))
    ref = simulate(net, t_end=T_END, output_interval=1e-3, solver="reference")
    t_lock, w = _direct(p, mu0, slope, ref.t)
    sticks = [e.time for e in ref.events if e.kind == "stick"]
    if whole_run:
        assert len(sticks) == 1  # one clean lock-up, stuck to the end
    # Both sides are DOP853 at rtol 1e-10..1e-11 with the switch located by root finding:
    # lock-up times agree to ~1e-9 s; 1e-6 s leaves room for the event tolerances.
    assert sticks[0] == pytest.approx(t_lock, abs=1e-6)
    upto = slice(None) if whole_run else ref.t < t_lock
    scale = p.engine_speed
    for k in range(5):
        # speeds to 1e-6 of the initial engine speed: far inside any physical difference
        # (a wrong sign or a missing term moves them by > 1e-2 of it within 0.1 s)
        np.testing.assert_allclose(ref[f"J{k + 1}.w"][upto], w[k][upto], atol=1e-6 * scale, err_msg=f"J{k + 1}")


def test_batch_kernel_reproduces_the_printed_equations():
    p = _params()
    net = gregori_network(p, LinearFriction(0.43, 0.013))
    res = simulate(net, t_end=T_END, output_interval=1e-3, solver="batch")
    t_lock, w = _direct(p, 0.43, 0.013, res.t)
    sticks = [e.time for e in res.events if e.kind == "stick"]
    assert len(sticks) == 1
    dt = res.metadata["dt"]
    assert abs(sticks[0] - t_lock) <= dt  # the kernel switches modes at step ends
    # RK4 at dt <= 1 ms on a 170 Hz top mode, plus the lock-up step's O(dt * relative
    # acceleration) speed error, which the stuck clutch then carries on: 0.5 % of the
    # initial engine speed bounds both.
    for k in range(5):
        np.testing.assert_allclose(res[f"J{k + 1}.w"], w[k], atol=5e-3 * p.engine_speed, err_msg=f"J{k + 1}")
