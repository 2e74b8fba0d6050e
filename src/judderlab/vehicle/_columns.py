"""The launches of a Monte Carlo chunk as columns: vehicle values, friction laws and tables
evaluated across the launches at once, to the bit as launch by launch.

Private; :func:`judderlab.vehicle.preset.vehicle_network_columns` and the chunk set-up of
:mod:`judderlab.vehicle.launch` use them:

* :class:`_VehicleColumns` - a vehicle property's own code run once on the varied fields
  as arrays that allow only exact elementwise arithmetic (``+ - * /``), else launch by
  launch (and checked against the first and last launch's own values);
* :func:`_laws_mu`, :func:`_laws_dmu_dv`, :func:`_laws_kernel_parameters` - each launch's
  friction law evaluated over the launches by kind;
* :func:`_interp_rows` - ``np.interp``'s arithmetic over rows (one table per launch).
"""

from __future__ import annotations

import functools

def _exact_ufuncs() -> frozenset:
    import numpy as np

    return frozenset((np.add, np.subtract, np.multiply, np.true_divide, np.negative, np.positive))


@functools.cache
def _elementwise_type():
    import numpy as np

    exact = _exact_ufuncs()

    class Elementwise(np.ndarray):
        """An array that takes part only in correctly rounded elementwise arithmetic (+, -,
        *, / and the sign): each element the number Python's float arithmetic gives for it.
        Any other numpy function (a power, a transcendental function, a reduction) raises
        TypeError, and so do Python's math functions and truth tests of more than one
        element; :meth:`_VehicleColumns.evaluate` then goes launch by launch."""

        def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
            if method != "__call__" or ufunc not in exact or kwargs:
                raise TypeError(f"{ufunc.__name__}.{method} is not exact elementwise arithmetic")
            plain = [np.asarray(x) if isinstance(x, np.ndarray) else x for x in inputs]
            if any(not (isinstance(x, (float, int, np.ndarray)) and not isinstance(x, bool)) for x in plain):
                raise TypeError("an operand that is neither a number nor an array")
            if any(isinstance(x, np.ndarray) and x.dtype != np.float64 for x in plain):
                raise TypeError("an operand that is not an array of floats")
            if ufunc is np.true_divide and np.any(np.asarray(plain[1]) == 0):
                raise TypeError("a division by zero (Python raises ZeroDivisionError)")
            return ufunc(*plain).view(type(self))

        def __iter__(self):
            raise TypeError("the launches' values one by one")

        def __array_function__(self, func, types, args, kwargs):
            raise TypeError(f"{func.__name__} is not exact elementwise arithmetic")

        def __bool__(self):
            if self.size != 1:
                raise TypeError("the truth of several launches' values")
            return bool(np.asarray(self).item())

        def __float__(self):
            if self.size != 1:
                raise TypeError("several launches' values as one float")
            return float(np.asarray(self).item())

    return Elementwise


class _VehicleColumns:
    """Vehicles that differ from ``vehicles[0]`` only in the fields ``varied`` (the caller's
    statement, as for :func:`vehicle_network_columns`) seen as one vehicle whose varied
    fields are arrays (one value per vehicle): :meth:`evaluate` runs an expression of a
    vehicle (a property of :class:`VehicleParameters`, a lambda) once on them instead of
    once per vehicle.

    The expression's own code runs, unchanged; where it is exact elementwise arithmetic on
    the varied fields (``+ - * /`` with numbers that do not vary: Python floats, the
    results of Python's math functions of fields that do not vary) every element is the
    number the expression gives for that vehicle, to the bit (IEEE arithmetic is correctly
    rounded both ways). Anything else on a varied value (a power, a math or numpy
    function, a comparison in an ``if``, ``or``) raises TypeError inside the expression and
    the expression is then evaluated vehicle by vehicle, as before; so it is when it reads
    a method of the vehicle, fails in any other way on the arrays, or gives another number
    than the first or the last vehicle's own (a branch on a field's type)."""

    def __init__(self, vehicles, varied=()):
        self._vehicles = list(vehicles)
        self._first = self._vehicles[0]
        self._varied = frozenset(varied)
        self._fields = {}  # a varied field's array, made when an expression first reads it

    def __len__(self):
        return len(self._vehicles)

    def _field(self, name):
        import numpy as np

        if name not in self._fields:
            values = [getattr(v, name) for v in self._vehicles]
            # None, an int or another type: the expressions that read it go vehicle by vehicle
            self._fields[name] = (np.array(values, dtype=float).view(_elementwise_type())
                                  if set(map(type, values)) == {float} else None)
        value = self._fields[name]
        if value is None:
            raise TypeError(f"{name} is not a float of every vehicle")
        return value

    def _get(self, name):
        if name in self._varied:
            return self._field(name)
        attr = getattr(type(self._first), name, None)
        if isinstance(attr, property):
            return attr.fget(_ColumnsView(self))
        state = vars(self._first)
        if name in state:  # a field that does not vary: the first vehicle's is every vehicle's
            return state[name]
        # a method (bound to one vehicle it reads that vehicle's varied fields), a cached
        # property, another descriptor: the expression goes vehicle by vehicle
        raise TypeError(f"{name} is neither a field nor a property of the vehicle")

    def evaluate(self, get):
        """``[get(v) for v in vehicles]`` as an array of floats, to the bit (see the class)."""
        import numpy as np

        B = len(self._vehicles)
        try:
            with np.errstate(all="raise"):  # an overflow, NaN or underflow: FloatingPointError, vehicle by vehicle
                value = get(_ColumnsView(self))
        except Exception:  # anything the arrays do not allow (or a real error, raised again per vehicle)
            value = None
        out = None
        if value is not None:
            arr = np.asarray(value)
            if arr.dtype == np.float64 and arr.shape in ((), (B,)):
                out = np.array(np.broadcast_to(arr, (B,)))
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                out = np.full(B, float(value))
        # checked against the first and the last vehicle's own values (an expression that
        # branches on a type, isinstance(v.field, float), takes another branch on the arrays)
        if out is not None and all(out[k:k + 1].tobytes() == np.array([get(self._vehicles[k])], dtype=float).tobytes()
                                   for k in sorted({0, B - 1})):
            return out
        return np.array([get(v) for v in self._vehicles], dtype=float)


class _ColumnsView:
    """The vehicle :meth:`_VehicleColumns.evaluate` hands an expression (attribute access only)."""

    __slots__ = ("_columns",)

    def __init__(self, columns):
        object.__setattr__(self, "_columns", columns)

    def __getattr__(self, name):
        return self._columns._get(name)


def _laws_mu(laws, speeds):
    """``float(np.asarray(laws[b].mu(speeds[b])))`` of every b as an array, to the bit: linear
    laws at once (``friction_linear``'s mu0 + gradient v, the same two operations per launch),
    any other law launch by launch."""
    import numpy as np

    from judderlab.friction.laws import LinearFriction

    speeds = np.broadcast_to(np.asarray(speeds, dtype=float), (len(laws),))
    if all(type(law) is LinearFriction for law in laws):
        mu0 = np.array([law.mu0 for law in laws], dtype=float)
        gradient = np.array([law.gradient for law in laws], dtype=float)
        return mu0 + gradient * speeds
    return np.array([float(np.asarray(law.mu(v))) for law, v in zip(laws, speeds.tolist())])


def _laws_dmu_dv(laws, speeds):
    """``float(np.asarray(laws[b].dmu_dv(speeds[b])))`` of every b as an array, to the bit:
    linear laws at once (their gradient, which ``friction_linear`` returns), the same law at
    the same speed once, any other launch by launch."""
    import numpy as np

    from judderlab.friction.laws import LinearFriction

    speeds = np.broadcast_to(np.asarray(speeds, dtype=float), (len(laws),))
    if all(type(law) is LinearFriction for law in laws):
        return np.array([law.gradient for law in laws], dtype=float)
    if laws and all(law is laws[0] for law in laws) and np.all(speeds == speeds[0]):
        return np.full(len(laws), float(np.asarray(laws[0].dmu_dv(speeds.tolist()[0]))))
    return np.array([float(np.asarray(law.dmu_dv(v))) for law, v in zip(laws, speeds.tolist())])


def _laws_kernel_parameters(laws):
    """The kernel parameters of laws of ``laws[0]``'s class, ``law._compiled()[1]`` of each,
    as a (B, width) array, to the bit; None when a law's kernel code or parameter count is
    not the first's. A registered law of scalar parameters only (linear, Stribeck, ...):
    the parameters read from every law at once as the registry's ``kernel_params`` reads
    them (``float`` of each, in the spec's order), checked against ``_compiled`` for the
    first and the last law; any other launch by launch."""
    import numpy as np

    from judderlab.friction import registry

    law0 = laws[0]
    code0, pars0 = law0._compiled()
    spec = registry.spec_of(law0)
    params = getattr(spec, "params", None)
    if (type(law0)._compiled is registry._compiled and params is not None
            and not any(p.sequence for p in params) and len(params) == len(pars0)):
        names = [p.name for p in params]
        pars = np.array([[getattr(law, name) for name in names] for law in laws], dtype=float).reshape(len(laws), -1)
        if (pars[0].tobytes() == np.asarray(pars0, dtype=float).tobytes()
                and pars[-1].tobytes() == np.asarray(laws[-1]._compiled()[1], dtype=float).tobytes()):
            return pars  # every law of the class: the spec's code (checked above: the same class)
    rows = []
    for law in laws:
        code, p = law._compiled()
        if code != code0 or len(p) != len(pars0):
            return None
        rows.append(p)
    return np.array(rows, dtype=float).reshape(len(laws), len(pars0))


def _interp_rows(x, xp, fp):
    """``np.interp(x, xp[b], fp[b])`` of every row b at once, to the bit: numpy's own
    arithmetic (between the points j and j + 1 ``slope * (x - xp[j]) + fp[j]``, slope =
    ``(fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])``; ``fp[j]`` at a point; the end values
    outside), each operation over the rows. ``x`` (m,) or a number, ``xp`` (n,) or
    (B, n), ``fp`` (B, n); (B, m) out (m = 1 for a number; with shared points a view of an
    x-major array). Rows whose points are not strictly increasing and finite, or whose
    result is not finite, are interpolated by ``np.interp`` itself."""
    import numpy as np

    fp = np.asarray(fp, dtype=float)
    B, n = fp.shape
    xp = np.asarray(xp, dtype=float)
    x = np.atleast_1d(np.asarray(x, dtype=float))
    rows_xp = np.broadcast_to(xp, (B, n))
    if n < 2 or not np.all(np.isfinite(x)):
        return np.array([np.interp(x, rows_xp[b], fp[b]) for b in range(B)]).reshape(B, x.size)
    if xp.ndim == 1:  # one search for every row; the rows gathered at the same points, x-major
        j = np.searchsorted(xp, x, side="right") - 1  # xp[j] <= x < xp[j + 1]
        k = np.clip(j, 0, n - 2)
        x0 = xp[k]
        fp_t = np.ascontiguousarray(fp.T)
        with np.errstate(all="ignore"):
            out_t = ((fp_t[1:] - fp_t[:-1]) / (xp[1:] - xp[:-1])[:, None])[k]  # the slope at each x
            out_t *= (x - x0)[:, None]
            out_t += fp_t[k]
        at = x0 == x
        out_t[at] = fp_t[k[at]]
        out_t[j < 0] = fp_t[0]
        out_t[j >= n - 1] = fp_t[-1]
        out = out_t.T
        ok = bool(np.all(np.diff(xp) > 0) and np.all(np.isfinite(xp))) & np.isfinite(out_t.sum(axis=0))
    else:
        j = np.sum(xp[:, None, :] <= x[None, :, None], axis=2) - 1
        k = np.clip(j, 0, n - 2)
        rows = np.arange(B)[:, None]
        x0, x1, f0, f1 = xp[rows, k], xp[rows, k + 1], fp[rows, k], fp[rows, k + 1]
        with np.errstate(all="ignore"):
            inner = (f1 - f0) / (x1 - x0) * (x[None, :] - x0) + f0
        inner = np.where(x0 == x[None, :], f0, inner)
        out = np.where(j < 0, fp[:, :1], np.where(j >= n - 1, fp[:, -1:], inner))
        ok = np.all(np.diff(xp, axis=1) > 0, axis=1) & np.all(np.isfinite(xp), axis=1) & np.isfinite(out.sum(axis=1))
    # a sum is finite only where every term is: the rows with a NaN or an infinity done by np.interp
    for b in np.flatnonzero(~ok):
        out[b] = np.interp(x, rows_xp[b], fp[b])
    return out
