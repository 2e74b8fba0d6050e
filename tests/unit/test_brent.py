"""judderlab._brent.brentq against scipy.optimize.brentq: the same iteration, so the same
root to the bit (an independent implementation, scipy's C code, as the reference), on
functions that take every branch of the iteration (interpolation, extrapolation,
bisection, a root at a bracket's end, tolerances given or default), and on a launch
driveline's growth rate (vehicle.modes.equivalent_disc_damping's)."""

import math

import numpy as np
import pytest
from scipy import optimize

from judderlab._brent import brentq

CASES = [
    (lambda x: x * x - 2.0, 0.0, 2.0, {}),
    (lambda x: x * x - 2.0, 2.0, 0.0, {}),
    (lambda x: math.cos(x) - x, 0.0, 1.0, {}),
    (lambda x: (x - 1.0) ** 3, -3.0, 2.5, {"maxiter": 200}),  # a triple root: 124 iterations, many bisections
    (lambda x: (x - 1.0) ** 3 + 1e-3 * (x - 1.0), -3.0, 2.5, {}),
    (lambda x: math.exp(x) - 1e4, 0.0, 20.0, {"xtol": 1e-14, "rtol": 1e-12, "maxiter": 200}),
    (lambda x: math.atan(50.0 * (x - 0.3)), -1.0, 1.0, {"xtol": 1e-12, "rtol": 1e-10}),
    (lambda x: x ** 9 - 1e-3, 0.0, 1.5, {}),
    (lambda x: x, 0.0, 1.0, {}),  # f(a) = 0
    (lambda x: x - 1.0, 0.0, 1.0, {}),  # f(b) = 0
    (lambda x: math.tanh(x) - 0.999999, 0.0, 30.0, {}),
]


@pytest.mark.parametrize("k", range(len(CASES)))
def test_the_root_is_scipys_to_the_bit(k):
    f, a, b, kw = CASES[k]
    assert brentq(f, a, b, **kw) == optimize.brentq(f, a, b, **kw)


def test_random_cubics_equal_scipys_to_the_bit():
    rng = np.random.default_rng(7)
    for _ in range(300):
        c = rng.standard_normal(4)
        a, b = sorted(rng.uniform(-5, 5, 2))
        f = lambda x, c=c: ((c[0] * x + c[1]) * x + c[2]) * x + c[3]  # noqa: E731
        if f(a) * f(b) >= 0:
            continue
        assert brentq(f, a, b) == optimize.brentq(f, a, b)


def test_a_growth_rate_root_is_scipys():
    from judderlab.analysis.linear import linearize, modes_of
    from judderlab.friction.laws import LinearFriction
    from judderlab.vehicle.modes import MIN_OSCILLATION_HZ, _operating_point, launch_clutch_states
    from judderlab.vehicle.preset import c180, vehicle_network
    from judderlab.vehicle.scenario import LaunchScenario

    v, sc, law = c180(), LaunchScenario(), LinearFriction(0.43)
    net = vehicle_network(v, law, sc)
    time, v_op = _operating_point(v, law, sc)
    model = linearize(net, clutch_states=launch_clutch_states(net), sliding_speed={"clutch": v_op, "road": 1.0},
                      time=time)

    def growth(slope):
        modes = [m for m in modes_of(model, model.damping_with_slope({"clutch": slope}))
                 if m.damped_frequency_hz >= MIN_OSCILLATION_HZ]
        return modes[0].growth_rate

    assert growth(0.0) < 0 < growth(-0.5)
    assert brentq(growth, -0.5, 0.0, xtol=1e-12, rtol=1e-10) == optimize.brentq(growth, -0.5, 0.0, xtol=1e-12,
                                                                                 rtol=1e-10)


def test_bad_brackets_and_tolerances_are_refused():
    with pytest.raises(ValueError, match="different signs"):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="NaN"):
        brentq(lambda x: math.nan if x > 0.5 else x - 0.7, 0.0, 1.0)
    with pytest.raises(ValueError, match="xtol"):
        brentq(lambda x: x, -1.0, 1.0, xtol=0.0)
    with pytest.raises(ValueError, match="rtol"):
        brentq(lambda x: x, -1.0, 1.0, rtol=1e-17)
    with pytest.raises(RuntimeError, match="did not converge in 100"):  # scipy's too, at its default
        brentq(lambda x: (x - 1.0) ** 3, -3.0, 2.5)
    with pytest.raises(RuntimeError):
        optimize.brentq(lambda x: (x - 1.0) ** 3, -3.0, 2.5)


def test_maxiter_is_checked_as_scipy_checks_it():
    """A negative count is a ValueError and a float count a TypeError (scipy's, not a
    RuntimeError after no iterations or a silently truncated count); 0 evaluates the
    bracket's ends only: a root there is returned, otherwise no convergence."""
    def f(x):
        return x - 0.3

    for mod in (brentq, optimize.brentq):
        with pytest.raises(ValueError, match="maxiter"):
            mod(f, 0.0, 1.0, maxiter=-1)
        with pytest.raises(TypeError):
            mod(f, 0.0, 1.0, maxiter=1.5)
        with pytest.raises(RuntimeError):
            mod(f, 0.0, 1.0, maxiter=0)
        assert mod(f, 0.3, 1.0, maxiter=0) == 0.3
