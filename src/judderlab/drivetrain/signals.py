"""Time signals as data.

A signal is a frozen dataclass (not a callable) so that the batched kernel can compile it
to a small stack program. Every signal has a value and a time derivative; composite
signals are sums and products of primitives.

Primitives (all times in [s], values in the SI unit of whatever they drive):

=========  ======================================================================
Constant   ``value``
Step       ``offset + height`` for ``t >= start``, else ``offset``
Ramp       ``offset + height * clip((t - start) / duration, 0, 1)``
Sine       ``offset + amplitude * sin(2 pi frequency (t - start) + phase)`` for
           ``t >= start``, else ``offset`` (Modelica ``Blocks.Sources.Sine``)
Table      piecewise-linear through ``(times, values)``, held constant outside
=========  ======================================================================

``Sum(terms)`` and ``Product(terms)`` combine any of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Union

import numpy as np

__all__ = [
    "Constant",
    "Step",
    "Ramp",
    "Sine",
    "Table",
    "Sum",
    "Product",
    "Signal",
    "as_signal",
    "evaluate",
    "derivative",
    "breakpoints",
    "compile_signals",
    "OP_CONST",
    "OP_STEP",
    "OP_RAMP",
    "OP_SINE",
    "OP_TABLE",
    "OP_ADD",
    "OP_MUL",
]


@dataclass(frozen=True)
class Constant:
    """Constant signal. value: [SI unit of the driven quantity]."""

    value: float


@dataclass(frozen=True)
class Step:
    """Step of ``height`` at ``start`` [s] on top of ``offset``."""

    height: float
    offset: float = 0.0
    start: float = 0.0


@dataclass(frozen=True)
class Ramp:
    """Linear ramp of ``height`` over ``duration`` [s] from ``start`` [s], on ``offset``."""

    height: float
    duration: float
    offset: float = 0.0
    start: float = 0.0

    def __post_init__(self):
        if not self.duration > 0:
            raise ValueError(f"Ramp.duration must be > 0 s, got {self.duration!r}")


@dataclass(frozen=True)
class Sine:
    """Sine of ``amplitude``, ``frequency`` [Hz], ``phase`` [rad], from ``start`` [s]."""

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0
    start: float = 0.0


@dataclass(frozen=True)
class Table:
    """Piecewise-linear signal through ``times`` [s] (strictly increasing) and ``values``."""

    times: tuple
    values: tuple

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float)
        y = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or t.size < 1 or t.shape != y.shape:
            raise ValueError("Table needs 1-D times and values of equal, non-zero length")
        if np.any(np.diff(t) <= 0):
            raise ValueError("Table.times must be strictly increasing")
        object.__setattr__(self, "times", tuple(float(v) for v in t))
        object.__setattr__(self, "values", tuple(float(v) for v in y))


@dataclass(frozen=True)
class Sum:
    """Sum of signals."""

    terms: tuple = field(default_factory=tuple)

    def __post_init__(self):
        object.__setattr__(self, "terms", tuple(as_signal(s) for s in self.terms))
        if not self.terms:
            raise ValueError("Sum needs at least one term")


@dataclass(frozen=True)
class Product:
    """Product of signals."""

    terms: tuple = field(default_factory=tuple)

    def __post_init__(self):
        object.__setattr__(self, "terms", tuple(as_signal(s) for s in self.terms))
        if not self.terms:
            raise ValueError("Product needs at least one term")


Signal = Union[Constant, Step, Ramp, Sine, Table, Sum, Product]
_PRIMITIVES = (Constant, Step, Ramp, Sine, Table)


def as_signal(value) -> Signal:
    """A number becomes a :class:`Constant`; a signal is returned unchanged."""
    if isinstance(value, (Constant, Step, Ramp, Sine, Table, Sum, Product)):
        return value
    if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
        return Constant(float(value))
    raise TypeError(f"not a signal: {value!r}")


def _value_and_slope(sig: Signal, t: np.ndarray):
    if isinstance(sig, Constant):
        return np.full_like(t, sig.value), np.zeros_like(t)
    if isinstance(sig, Step):
        on = t >= sig.start
        return sig.offset + sig.height * on, np.zeros_like(t)
    if isinstance(sig, Ramp):
        s = (t - sig.start) / sig.duration
        inside = (s >= 0.0) & (s < 1.0)  # right-sided slope at the corners
        return (
            sig.offset + sig.height * np.clip(s, 0.0, 1.0),
            np.where(inside, sig.height / sig.duration, 0.0),
        )
    if isinstance(sig, Sine):
        on = t >= sig.start
        arg = 2.0 * math.pi * sig.frequency * (t - sig.start) + sig.phase
        w = 2.0 * math.pi * sig.frequency
        return (
            sig.offset + np.where(on, sig.amplitude * np.sin(arg), 0.0),
            np.where(on, sig.amplitude * w * np.cos(arg), 0.0),
        )
    if isinstance(sig, Table):
        x = np.asarray(sig.times)
        y = np.asarray(sig.values)
        val = np.interp(t, x, y)
        if x.size == 1:
            return val, np.zeros_like(t)
        slopes = np.diff(y) / np.diff(x)
        k = np.clip(np.searchsorted(x, t, side="right") - 1, 0, x.size - 2)
        inside = (t >= x[0]) & (t < x[-1])
        return val, np.where(inside, slopes[k], 0.0)
    if isinstance(sig, Sum):
        v = np.zeros_like(t)
        d = np.zeros_like(t)
        for term in sig.terms:
            tv, td = _value_and_slope(term, t)
            v = v + tv
            d = d + td
        return v, d
    if isinstance(sig, Product):
        v = np.ones_like(t)
        d = np.zeros_like(t)
        for term in sig.terms:
            tv, td = _value_and_slope(term, t)
            d = d * tv + v * td
            v = v * tv
        return v, d
    raise TypeError(f"not a signal: {sig!r}")


def evaluate(signal: Signal, t):
    """Value of ``signal`` at time(s) ``t`` [s]; scalar in, scalar out."""
    arr = np.asarray(t, dtype=float)
    v, _ = _value_and_slope(as_signal(signal), np.atleast_1d(arr))
    return float(v[0]) if arr.ndim == 0 else v


def derivative(signal: Signal, t):
    """Time derivative of ``signal`` at ``t`` [unit/s] (right-sided at kinks)."""
    arr = np.asarray(t, dtype=float)
    _, d = _value_and_slope(as_signal(signal), np.atleast_1d(arr))
    return float(d[0]) if arr.ndim == 0 else d


def breakpoints(signal: Signal) -> list[float]:
    """Times [s] where the signal or its slope may jump (for the reference integrator)."""
    sig = as_signal(signal)
    if isinstance(sig, Constant):
        return []
    if isinstance(sig, Step):
        return [sig.start]
    if isinstance(sig, Ramp):
        return [sig.start, sig.start + sig.duration]
    if isinstance(sig, Sine):
        return [sig.start]
    if isinstance(sig, Table):
        return list(sig.times)
    out: list[float] = []
    for term in sig.terms:
        out.extend(breakpoints(term))
    return sorted(set(out))


# --- compilation to a stack program for the kernels ------------------------------------
# Each op is (code, first parameter row). Primitive parameter layouts:
#   CONST: value | STEP: height, offset, start | RAMP: height, duration, offset, start
#   SINE: amplitude, frequency, phase, offset, start | TABLE: n, t_0..t_{n-1}, y_0..y_{n-1}
OP_CONST, OP_STEP, OP_RAMP, OP_SINE, OP_TABLE, OP_ADD, OP_MUL = range(7)


def _emit(sig: Signal, ops: list, params: list) -> int:
    """Append the program of ``sig``; return the stack depth it needs."""
    if isinstance(sig, (Sum, Product)):
        code = OP_ADD if isinstance(sig, Sum) else OP_MUL
        depth = _emit(sig.terms[0], ops, params)
        for term in sig.terms[1:]:
            depth = max(depth, 1 + _emit(term, ops, params))
            ops.append((code, -1))
        return depth
    start = len(params)
    if isinstance(sig, Constant):
        ops.append((OP_CONST, start))
        params.append(sig.value)
    elif isinstance(sig, Step):
        ops.append((OP_STEP, start))
        params.extend([sig.height, sig.offset, sig.start])
    elif isinstance(sig, Ramp):
        ops.append((OP_RAMP, start))
        params.extend([sig.height, sig.duration, sig.offset, sig.start])
    elif isinstance(sig, Sine):
        ops.append((OP_SINE, start))
        params.extend([sig.amplitude, sig.frequency, sig.phase, sig.offset, sig.start])
    elif isinstance(sig, Table):
        ops.append((OP_TABLE, start))
        params.append(float(len(sig.times)))
        params.extend(sig.times)
        params.extend(sig.values)
    else:
        raise TypeError(f"not a signal: {sig!r}")
    return 1


def compile_signals(signals):
    """Compile signals to one stack program.

    Returns
    -------
    ops : ndarray of int64, shape (n_ops, 2)
        (op code, first parameter row) per op.
    bounds : ndarray of int64, shape (n_signals, 2)
        first op and op count of each signal.
    params : ndarray of float64, shape (n_params,)
        primitive parameters, addressed by the ops.
    depth : int
        stack depth the program needs.
    """
    ops: list = []
    params: list = []
    bounds = []
    depth = 1
    for sig in signals:
        first = len(ops)
        depth = max(depth, _emit(as_signal(sig), ops, params))
        bounds.append((first, len(ops) - first))
    return (
        np.asarray(ops, dtype=np.int64).reshape(-1, 2),
        np.asarray(bounds, dtype=np.int64).reshape(-1, 2),
        np.asarray(params, dtype=np.float64),
        depth,
    )
