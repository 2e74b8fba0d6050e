"""The array forms of launch-mc's per-launch set-up (issue 17) against the per-launch
expressions they replace, to the bit (``tobytes``: every comparison exact, NaN and the
sign of zero included):

* ``_columns._VehicleColumns.evaluate``: a vehicle expression once over all launches (the
  varied fields as arrays) against the expression per vehicle, for every property of
  :class:`~judderlab.vehicle.preset.VehicleParameters` on vehicles scattered in every
  field a Monte Carlo varies; an expression that is not exact elementwise arithmetic (a
  power, a math function, a truth test of a varied value) goes vehicle by vehicle;
* ``_columns._interp_rows`` against ``np.interp`` row by row (points shared or per row, x
  on the points, between them, outside; a row of repeated or non-finite points);
* ``_columns._laws_mu``, ``_laws_dmu_dv`` and ``_laws_kernel_parameters`` against each law's
  own ``mu``, ``dmu_dv`` and ``_compiled``, for linear laws (at once) and others (law by law).
"""

import math
import warnings

import numpy as np
import pytest

from judderlab.friction.laws import LinearFriction, PolynomialFriction, StribeckFriction, TableFriction
from judderlab.vehicle import _columns, preset
from judderlab.vehicle.preset import VARIANT_PARAMETERS, VehicleParameters, c180, c180_thesis_sim


def _bits(a):
    return np.asarray(a, dtype=float).tobytes()


def _scattered(base, n, seed=1, names=tuple(VARIANT_PARAMETERS)):
    """n vehicles with every named field multiplied by its own factor (as launch-mc's chunks)."""
    names = tuple(k for k in names if isinstance(getattr(base, k), float))
    rng = np.random.default_rng(seed)
    factors = np.exp(0.3 * rng.standard_normal((n, len(names))))
    return [base._unchecked_replace({k: getattr(base, k) * float(f) for k, f in zip(names, row)})
            for row in factors.tolist()], names


PROPERTIES = [name for name, attr in vars(VehicleParameters).items() if isinstance(attr, property)]


@pytest.mark.parametrize("make", [c180, c180_thesis_sim, lambda: c180().replace(grade=0.0)],
                         ids=["c180", "thesis", "flat"])
def test_evaluate_equals_every_vehicles_own_property(make):
    vehicles, names = _scattered(make(), 17)
    columns = _columns._VehicleColumns(vehicles, names)
    numeric = [p for p in PROPERTIES if isinstance(getattr(vehicles[0], p), float)]
    assert {"grade_torque", "rolling_resistance_force", "hill_holding_torque", "vehicle_node_inertia",
            "driven_axle_load", "mean_radius"} <= set(numeric)
    for name in numeric:
        got = columns.evaluate(lambda v: getattr(v, name))
        expected = [getattr(v, name) for v in vehicles]
        assert got.shape == (17,) and _bits(got) == _bits(expected), name
    # an expression of fields and math functions of the fields that do not vary
    expr = lambda v: v.vehicle_mass * preset.GRAVITY * math.sin(v.grade_angle)  # noqa: E731
    assert _bits(columns.evaluate(expr)) == _bits([expr(v) for v in vehicles])
    # the varied values differ launch by launch (the comparison is not of 17 equal numbers)
    assert len(set(columns.evaluate(lambda v: v.hill_holding_torque).tolist())) == 17


def test_evaluate_goes_vehicle_by_vehicle_where_the_arithmetic_is_not_elementwise():
    vehicles, names = _scattered(c180(), 9)
    columns = _columns._VehicleColumns(vehicles, names)
    seen = []

    def spy(expr):
        def get(v):
            seen.append(type(v).__name__)
            return expr(v)
        return get

    for expr in (lambda v: v.vehicle_mass ** 1.5,  # a power: numpy's and libm's may round apart
                 lambda v: math.sqrt(v.clamp_load),  # a math function of a varied value
                 lambda v: max(v.half_shaft_damping, 0.05),  # a comparison
                 lambda v: v.tyre_damping or 0.0,  # a truth test
                 lambda v: np.exp(v.disc_damper_damping)):  # a numpy function
        seen.clear()
        got = columns.evaluate(spy(expr))
        assert _bits(got) == _bits([expr(v) for v in vehicles])
        assert seen.count("VehicleParameters") == 9  # the fallback ran, once per vehicle
    # a varied field that is not a float for every vehicle: the expressions reading it per vehicle
    odd = vehicles[:3] + [vehicles[3]._unchecked_replace({"tyre_damping": None})]
    got = _columns._VehicleColumns(odd, ("tyre_damping",)).evaluate(lambda v: v.tyre_damping or 0.0)
    assert _bits(got) == _bits([v.tyre_damping or 0.0 for v in odd])


def _np_interp_rows(x, xp, fp):
    xp = np.broadcast_to(np.asarray(xp, dtype=float), np.shape(fp))
    return np.array([np.interp(np.atleast_1d(x), xp[b], fp[b]) for b in range(len(fp))])


def test_interp_rows_is_np_interp_row_by_row():
    rng = np.random.default_rng(5)
    B, n = 40, 9
    xp = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.3, n - 1))])
    fp = rng.uniform(-1e3, 1e3, (B, n)) * np.exp(rng.standard_normal((B, 1)))
    fp[3] = 0.0  # a row of zeros (signed zeros: the same formula, the same zero)
    fp[4, 2:4] = -0.0
    x = np.concatenate([rng.uniform(-0.1, xp[-1] + 0.1, 300), xp, [xp[-1] + 1.0, -1.0]])  # between, on, outside
    got = _columns._interp_rows(x, xp, fp)
    assert got.shape == (B, x.size) and _bits(got) == _bits(_np_interp_rows(x, xp, fp))
    fp[6, 4], fp[7, 0] = np.nan, np.inf  # rows np.interp itself interpolates (its NaN rules)
    assert _bits(_columns._interp_rows(x, xp, fp)) == _bits(_np_interp_rows(x, xp, fp))
    # points per row (the parking brake's release table) and one x
    xps = np.column_stack([np.zeros(B), rng.uniform(0.1, 0.5, B), rng.uniform(0.6, 1.0, B)])
    vals = rng.uniform(0, 100, (B, 3))
    for t in (0.0, 0.3, 0.55, xps[7, 1], 1.2, -0.2):
        assert _bits(_columns._interp_rows(t, xps, vals)) == _bits(_np_interp_rows(t, xps, vals)), t
    # rows np.interp itself interpolates: repeated points, a non-finite point or value
    bad = xps.copy()
    bad[1, 2] = bad[1, 1]
    bad[2, 2] = np.inf
    vals[5, 1] = np.nan
    for t in (0.3, bad[1, 1], 0.9):
        assert _bits(_columns._interp_rows(t, bad, vals)) == _bits(_np_interp_rows(t, bad, vals)), t


LAWS = [
    [LinearFriction(0.43 + 0.01 * k, -0.0015 + 0.001 * k) for k in range(-3, 4)],
    [PolynomialFriction((0.43 + 0.01 * k, 0.01, -0.0003 * k)) for k in range(5)],
    [StribeckFriction(0.40 + 0.01 * k, 0.46, 0.3 + 0.1 * k) for k in range(5)],
    [TableFriction((0.0, 0.5, 1.0, 2.0), (0.42, 0.425 + 0.001 * k, 0.43, 0.426)) for k in range(5)],
]


@pytest.mark.parametrize("laws", LAWS, ids=["linear", "polynomial", "stribeck", "table"])
def test_laws_at_once_equal_each_law(laws):
    v = np.linspace(0.0, 3.0, len(laws)) + 0.37
    assert _bits(_columns._laws_mu(laws, v)) == _bits([float(np.asarray(law.mu(x))) for law, x in zip(laws, v)])
    assert _bits(_columns._laws_dmu_dv(laws, v)) == _bits([float(np.asarray(law.dmu_dv(x)))
                                                         for law, x in zip(laws, v)])
    same = [laws[1]] * 4
    assert _bits(_columns._laws_dmu_dv(same, 0.9)) == _bits([float(np.asarray(laws[1].dmu_dv(0.9)))] * 4)
    pars = _columns._laws_kernel_parameters(laws)
    assert _bits(pars) == _bits([law._compiled()[1] for law in laws])
    assert pars.shape == (len(laws), len(laws[0]._compiled()[1]))


def test_kernel_parameters_of_laws_of_another_width_are_refused():
    laws = [PolynomialFriction((0.43, 0.01)), PolynomialFriction((0.43, 0.01, -0.0003))]
    assert _columns._laws_kernel_parameters(laws) is None


def test_evaluate_goes_vehicle_by_vehicle_for_a_method_of_the_vehicle():
    # a method is bound to one vehicle: called on the first, it would give the first's varied
    # values for every launch
    vehicles, names = _scattered(c180(), 5, names=("vehicle_mass",))
    columns = _columns._VehicleColumns(vehicles, names)
    expr = lambda v: v.to_dict()["vehicle_mass"] * 2.0  # noqa: E731
    expected = [expr(v) for v in vehicles]
    assert len(set(expected)) == 5
    assert _bits(columns.evaluate(expr)) == _bits(expected)


def test_evaluate_goes_vehicle_by_vehicle_on_any_error_or_floating_point_warning():
    base = c180()
    vehicles = [base._unchecked_replace({"vehicle_mass": 1e308 * (1.0 + 0.1 * k)}) for k in range(3)]
    columns = _columns._VehicleColumns(vehicles, ("vehicle_mass",))
    for expr in (lambda v: v.vehicle_mass * 10.0,  # overflows to inf (Python: silently, numpy: a warning)
                 lambda v: float.fromhex(v.vehicle_mass.hex())):  # AttributeError on the array
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            got = columns.evaluate(expr)
        assert _bits(got) == _bits([expr(v) for v in vehicles])


def test_evaluate_goes_vehicle_by_vehicle_when_the_first_or_last_vehicle_disagrees():
    # a branch on the type of a varied field takes another branch on the arrays (they are not
    # floats): the result is checked against the first and the last vehicle's own values
    vehicles, names = _scattered(c180(), 6, names=("vehicle_mass",))
    columns = _columns._VehicleColumns(vehicles, names)
    expr = lambda v: v.vehicle_mass * 2.0 if isinstance(v.vehicle_mass, float) else 0.0  # noqa: E731
    assert _bits(columns.evaluate(expr)) == _bits([expr(v) for v in vehicles])
    assert _bits(_columns._VehicleColumns(vehicles[:1], names).evaluate(expr)) == _bits([expr(vehicles[0])])
