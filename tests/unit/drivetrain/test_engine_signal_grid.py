"""A signal breakpoint on the kernel's step grid is honoured when the grid time is a rounding error off.

At dt = 1 ms the grid point of 0.7 s is 700 * 0.001 = 0.7000000000000001 s, so a step at
0.7 s lies 1e-16 s inside the step from 0.699 s. Exactly, that shifts nothing; a kernel
that compares times strictly sees the step already on in the step's last RK4 stage
(weight dt/6) and is off by dt/6 times the jump of acceleration for the rest of the run
(1e-3 rad/s here). The closed form is the independent check.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.drivetrain import Inertia, Network, Sine, Step, TorqueSource, simulate

T0 = 0.7  # [s] 700 * 0.001 != 0.7 in floating point
assert 700 * 0.001 != T0


@pytest.mark.parametrize("solver", ["batch", "reference"])
def test_torque_step_a_rounding_error_before_the_grid_point(solver):
    # J = 1 kg m^2: w = t before T0, then slope -5 rad/s^2
    net = Network((Inertia("A", 1.0), TorqueSource("T", "A", Step(height=-6.0, offset=1.0, start=T0))))
    res = simulate(net, t_end=1.0, output_interval=1e-3, solver=solver)
    exact = np.where(res.t < T0, res.t, T0 - 5.0 * (res.t - T0))
    # RK4 integrates a piecewise-constant torque exactly (rounding, measured 3e-14 rad/s);
    # the reference's DOP853 to its tolerances (measured 3.5e-10 rad/s). 1e-9 rad/s is
    # 1e-6 of the error of a step taken in the wrong stage (dt/6 * 6 rad/s^2 = 1e-3 rad/s)
    np.testing.assert_allclose(res["A.w"], exact, rtol=0, atol=1e-9)


@pytest.mark.parametrize("solver", ["batch", "reference"])
def test_sine_starting_a_rounding_error_before_the_grid_point(solver):
    # a sine torque of 2 N*m at 1 Hz and phase 90 deg switched on at T0: w = 2 sin(2 pi (t - T0)) / (2 pi)
    # + 0 before (J = 1 kg m^2, zero offset)
    net = Network((Inertia("A", 1.0),
                   TorqueSource("T", "A", Sine(amplitude=2.0, frequency=1.0, phase=math.pi / 2, offset=0.0, start=T0))))
    res = simulate(net, t_end=1.0, output_interval=1e-3, solver=solver)
    exact = np.where(res.t < T0, 0.0, np.sin(2 * math.pi * (res.t - T0)) / math.pi)
    # RK4's error on the smooth sine: (2 pi dt)^4 / 120 * 2 rad/s ~ 3e-11 rad/s; reference as above
    np.testing.assert_allclose(res["A.w"], exact, rtol=0, atol=1e-9)
