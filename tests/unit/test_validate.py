"""judderlab.validate.check_number: one check for every number a caller passes in.

Accepts any real number type (numpy scalars included) and returns a plain float or int;
refuses bool, non-numbers, NaN, inf and out-of-range values, naming the parameter. The
second half shows the library accepting numpy scalars wherever it accepts a float, and
the bench giving the same R for ``np.int64(50)`` rad/s as for ``50.0``.
"""

from __future__ import annotations

import fractions
import math

import numpy as np
import pytest

from judderlab.errors import IdentificationError, ModelError
from judderlab.validate import check_number


@pytest.mark.parametrize("value", [50, 50.0, np.int64(50), np.int32(50), np.float32(50.0), np.float64(50.0),
                                   np.uint8(50), fractions.Fraction(100, 2)])
def test_any_real_number_type_comes_back_as_a_plain_float(value):
    out = check_number(value, "motor_speed", positive=True)
    assert type(out) is float
    assert out == 50.0


@pytest.mark.parametrize("value", [True, False, np.bool_(True), "50", None, [50.0], np.array([50.0]),
                                   complex(50, 0), float("nan"), float("inf"), -math.inf, np.float32("nan")])
def test_bool_non_numbers_nan_and_inf_are_refused_with_the_name(value):
    with pytest.raises(ModelError) as err:
        check_number(value, "motor_speed", what="a motor speed")
    assert err.value.field == "motor_speed"
    assert str(err.value) == f"motor_speed: expected a motor speed, got {value!r}"


def test_an_integer_beyond_the_float_range_is_refused_without_printing_it():
    with pytest.raises(ModelError, match="an integer of 401 digits"):
        check_number(10 ** 400, "t_end")


@pytest.mark.parametrize("kw, good, bad", [
    (dict(positive=True), 1e-300, 0.0),
    (dict(nonnegative=True), 0.0, -1e-300),
    (dict(minimum=1.0), 1.0, 0.999),
    (dict(maximum=1.0), 1.0, 1.001),
    (dict(minimum=0.0, maximum=1.0), 0.5, -0.5),
])
def test_range_bounds_are_inclusive_and_exact(kw, good, bad):
    assert check_number(good, "share", **kw) == good
    with pytest.raises(ModelError, match=r"share: expected a number .*, got"):
        check_number(bad, "share", **kw)


def test_the_message_states_the_range_and_unit():
    with pytest.raises(ModelError) as err:
        check_number(-5.0, "motor_speed", positive=True, what="a motor speed", unit="rad/s", field="F8.60C")
    assert str(err.value) == "F8.60C: expected a motor speed > 0 rad/s, got -5.0"
    with pytest.raises(ModelError, match=r"expected a number >= 0 and <= 1, got 2"):
        check_number(2, "share", minimum=0, maximum=1)


def test_integer_accepts_integral_types_only_and_returns_int():
    assert type(check_number(np.int64(3), "launches", integer=True, minimum=1)) is int
    for bad in (3.0, np.float64(3.0), True, 0):
        with pytest.raises(ModelError, match="launches: expected an integer"):
            check_number(bad, "launches", integer=True, minimum=1)


def test_other_error_classes_get_the_name_as_a_prefix():
    with pytest.raises(ValueError, match=r"^calibration: expected a number > 0, got -1$"):
        check_number(-1, "calibration", positive=True, error=ValueError)
    with pytest.raises(IdentificationError, match=r"^mean_radius: expected a number > 0 m, got 0$"):
        check_number(0, "mean_radius", positive=True, unit="m", error=IdentificationError)


# --- numpy scalars wherever a float is accepted -------------------------------------------

def test_library_objects_accept_numpy_scalars():
    from judderlab.bench import (BenchCase, BenchParameters, DampingEscalation, EngagementProtocol, Open, Ramp,
                                 RingDown, Slip)
    from judderlab.dyno import DynoParameters
    from judderlab.friction import LinearFriction
    from judderlab.thermal import ClutchThermal

    case = BenchCase("F8", "60C", LinearFriction(0.43, -0.013), motor_speed=np.int64(50))
    assert type(case.motor_speed) is float and case.motor_speed == 50.0
    BenchParameters(inertia=np.float32(0.035), normal_force=np.int64(1800))
    DampingEscalation(start=np.float32(0.033), step=np.float64(0.033))
    EngagementProtocol(steps=(Ramp(duration=np.float32(0.3)), Slip(duration=np.int64(2)), Open(), RingDown()))
    DynoParameters(inertia=np.int64(2))
    ClutchThermal(plate_mass=np.float32(3.7))


def test_library_objects_still_refuse_bool_and_nan():
    from judderlab.bench import BenchParameters, Slip

    with pytest.raises(ModelError, match="bench.inertia: expected a finite value > 0, got True"):
        BenchParameters(inertia=True)
    with pytest.raises(ModelError, match="protocol.Slip.duration: expected a finite duration > 0 s, got nan"):
        Slip(duration=float("nan"))


def test_run_bench_gives_the_same_r_for_a_numpy_speed():
    from judderlab.bench import BenchCase, run_bench
    from judderlab.friction import LinearFriction
    from judderlab.units import RPM

    law = LinearFriction(0.5, -0.003)
    plain = run_bench([BenchCase("x", "plain", law, motor_speed=500.0 * RPM)], damping=0.363, traces=False)
    numpy = run_bench([BenchCase("x", "numpy", law, motor_speed=np.float32(500.0 * RPM))],
                      damping=np.float64(0.363), output_interval=np.float32(1e-3), traces=False)
    a, b = plain.cases[0], numpy.cases[0]
    # np.float32(52.36 rad/s) is the float rounded to 24 bits (relative error < 6e-8, i.e. the
    # operating sliding speed moves by < 3e-7 m/s); R of this linear law does not depend on
    # the speed to first order (R = -i F_n r_m^2 mu'), so R agrees to 1e-6 N*m*s, far below
    # the 1e-4 N*m*s the bench resolves.
    assert b.R == pytest.approx(a.R, abs=1e-6)
    # and it is the bench's R: -i F_n r_m^2 mu' = 25.705 * 0.003 = 0.0771 N*m*s; the bench
    # validation (docs/bench.md) holds linear laws to 2 % or 0.002 N*m*s of it
    assert b.R == pytest.approx(0.0771, abs=2e-3)
    assert type(b.R) is float


def test_numbers_for_people_format_numpy_scalars_like_floats():
    # numfmt used to show np.int64(50) and np.float32(0.5) as "n/m" (not measurable)
    from judderlab.numfmt import NOT_MEASURABLE, short, value_text

    assert short(np.int64(50)) == short(50) == "50"
    assert short(np.float32(0.5)) == short(0.5)
    assert value_text(np.int64(3)) == value_text(3)
    assert short(np.float32("nan")) == NOT_MEASURABLE
