"""Calibrate a vehicle's parameters on measured launches: ``judderlab calibrate``.

The unknowns are vehicle-file fields (:class:`~judderlab.vehicle.preset.VehicleParameters`,
e.g. ``tyre_damping``, ``half_shaft_damping``, ``clamp_load``) with bounds. Each
measured launch (:class:`~judderlab.launches.summary.MeasuredLaunch`) contributes

* an **amplitude residual** ln(a_pred / a_meas) / sigma for a measured amplitude
  ("about 2.5 m/s^2"), sigma the launch's relative uncertainty;
* a **bound residual** for "< X" or "> X" (and "none" = "< 1 m/s^2"):
  max(0, ln(a_pred / X)) / sigma above an upper bound, max(0, ln(X / a_pred)) / sigma
  below a lower one, zero inside - a bound constrains, it does not pull;
* a **frequency residual** ln(f_pred / f_meas) / :data:`FREQUENCY_UNCERTAINTY` when the
  launch's judder frequency was measured on a launch that judders
  (:data:`FREQUENCY_MIN_P2P_MS2`) and both are rated.

Launches the model cannot predict (:func:`judderlab.vehicle.predict.choose_laws`: no
numbers for the condition, temperature outside the material's map) are listed and left
out of the fit.

**Fit.** Bounded least squares (:func:`scipy.optimize.least_squares`, trust-region
reflective) over the parameters in log space (bounds > 0; else linear, scaled by the
bounds' width). Every objective evaluation is one batch of launches; the Jacobian is a
forward difference of step :data:`JACOBIAN_STEP` with all its perturbed parameter sets in
one batch as well.

**Intervals and identifiability.** At the optimum, with J the Jacobian of the residuals
with respect to the (log) parameters, the covariance is s^2 (J^T J)^-1 with
s^2 = max(1, chi^2 / (n - p)) (the residuals are already divided by their sigma: the
stated uncertainty, inflated when the fit is worse than it), and the 95 % interval is
+-1.96 standard deviations (mapped back through exp for log parameters). A parameter is
**not identifiable** when moving it over its whole bounds changes no residual by more
than :data:`MIN_EFFECT` sigma (the launches do not depend on it: it is then not fitted
and keeps its starting value), or when its 95 % interval is wider than its bounds (the
data do not pin it: reported without a value of its own). The result says which and
why; it never presents such a parameter as a fitted number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from judderlab.errors import ModelError

__all__ = ["CalibrationResult", "ParameterBounds", "calibrate_vehicle", "parse_parameter"]

FREQUENCY_UNCERTAINTY = 0.03
"""Relative 1-sigma uncertainty of a measured judder frequency (zero-crossing count over a
few cycles of a growing oscillation). [-]"""
FREQUENCY_MIN_P2P_MS2 = 1.0
"""A measured frequency counts only for launches that judder at least this much (the felt
threshold, thesis §2.1 after Albers & Herbst; Table 2 note 2 ends there): below it the
band-passed trace is the take-up's ringing and sensor noise, whose zero-crossing frequency
jumps by several per cent when a parameter moves the count of crossings - measured on a
0.8 m/s^2 launch, a 3 % parameter step moved it by 15 sigma, which wrecked the Jacobian. [m/s^2]"""
JACOBIAN_STEP = 0.03
"""Forward-difference step of the Jacobian, in log parameter (3 %) or in bounds' widths. [-]"""
MIN_EFFECT = 0.1
"""A parameter whose whole range moves no residual by more than this many sigma does not
influence the launches. [-]"""
MAX_EVALUATIONS = 40
"""Objective evaluations of one fit (each a batch of launches), at most. [-]"""


@dataclass(frozen=True)
class ParameterBounds:
    """One unknown: vehicle-file field ``name`` in ``[low, high]`` (SI)."""

    name: str
    low: float
    high: float

    @property
    def log(self) -> bool:
        return self.low > 0


def parse_parameter(text: str) -> ParameterBounds:
    """``NAME=LO:HI`` (``--parameter``), LO and HI numbers (SI) or unit strings of the
    field's dimension: ``tyre_damping=50:500``, ``clamp_load=3 kN:5 kN``."""
    from judderlab.units import to_si
    from judderlab.vehicle.preset import _DIMENSIONS, VehicleParameters

    where = "parameter"
    if "=" not in text or ":" not in text.split("=", 1)[1]:
        raise ModelError(f"expected NAME=LO:HI, got {text!r}", field=where)
    name, span = (s.strip() for s in text.split("=", 1))
    known = {f.name for f in fields(VehicleParameters)} & set(_DIMENSIONS)
    if name not in known:
        raise ModelError(f"unknown vehicle field {name!r}; expected one of: {', '.join(sorted(known))}", field=where)
    lo_text, hi_text = (s.strip() for s in span.split(":", 1))
    lo, hi = (to_si(_number_or_text(x), _DIMENSIONS[name], field=f"{where} {name}") for x in (lo_text, hi_text))
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ModelError(f"expected LO < HI, got {lo_text!r}:{hi_text!r}", field=f"{where} {name}")
    return ParameterBounds(name, float(lo), float(hi))


def _number_or_text(x: str):
    try:
        return float(x)
    except ValueError:
        return x


@dataclass
class ParameterEstimate:
    """A fitted (or not identifiable) parameter; SI. ``value`` is None for a parameter the
    data do not pin (its 95 % interval is wider than its bounds)."""

    name: str
    initial: float
    low: float
    high: float
    value: float | None
    low95: float | None
    high95: float | None
    identifiable: bool
    effect_sigma: float
    reason: str = ""

    def to_dict(self) -> dict:
        return {"value": self.value, "low95": self.low95, "high95": self.high95, "identifiable": self.identifiable,
                "initial": self.initial, "bounds": [self.low, self.high], "effect_sigma": self.effect_sigma,
                "reason": self.reason}


@dataclass
class CalibrationResult:
    """What ``judderlab calibrate`` reports (``to_dict``: the ``--json`` keys)."""

    parameters: dict
    launches: list
    rms_log_error: float | None
    vehicle: object
    status: str
    message: str
    evaluations: int
    chi2: float
    metadata: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"parameters": {k: p.to_dict() for k, p in self.parameters.items()}, "launches": self.launches,
                "rms_log_error": self.rms_log_error, "status": self.status, "message": self.message,
                "evaluations": self.evaluations, "chi2": self.chi2, "metadata": self.metadata}

    def vehicle_toml(self, raw: dict | None = None, vehicle_input: dict | None = None) -> str:
        """The calibrated vehicle file (what ``judderlab calibrate --out`` writes): the
        calibrated vehicle with a note on each fitted field and a ``[calibration]`` table of
        provenance (version, command line from :attr:`metadata`, the ``vehicle_input`` record,
        inputs, parameters with 95 % intervals, per-launch residuals); the ``[launch]`` and
        ``[notes]`` tables of ``raw`` (the parsed input vehicle file) are kept."""
        from judderlab.vehicle.writer import vehicle_toml

        raw = {} if raw is None else raw
        vehicle_input = {} if vehicle_input is None else vehicle_input
        notes = dict(raw.get("notes") or {})
        for name, p in self.parameters.items():
            if p.identifiable:
                notes[name] = (f"[calibrated] {p.value:.6g} (95 % interval {p.low95:.6g}..{p.high95:.6g}) by "
                               f"judderlab calibrate on the measured launches of [calibration]; was {p.initial:.6g}")
            else:
                notes[name] = f"[not identifiable] kept at {p.initial:.6g}: {p.reason}"
        calibration = {
            "judderlab_version": self.metadata.get("judderlab_version"),
            "command_line": self.metadata.get("command_line"),
            "status": self.status, "message": self.message, "evaluations": self.evaluations,
            "rms_log_error": self.rms_log_error, "chi2": self.chi2,
            "vehicle": vehicle_input,
            "inputs": self.metadata.get("inputs", []),
            "parameters": {n: {k: v for k, v in p.to_dict().items() if v is not None}
                           for n, p in self.parameters.items()},
            "launches": [{k: v for k, v in row.items() if v is not None and v != ""} for row in self.launches],
        }
        tables = {}
        if isinstance(raw.get("launch"), dict):
            tables["launch"] = raw["launch"]
        tables["calibration"] = calibration
        name = self.vehicle.name
        header = (f"Vehicle {name} calibrated by judderlab calibrate (judderlab "
                  f"{self.metadata.get('judderlab_version')}); [calibration] records the inputs and the fit.")
        return vehicle_toml(self.vehicle, notes=notes, tables=tables, header=header)


class _Problem:
    """Residuals of a parameter vector; every call set runs as one batch of launches."""

    def __init__(self, vehicle, bounds, measured, laws, scenario, progress):
        self.vehicle, self.bounds, self.measured, self.laws = vehicle, bounds, measured, laws
        self.scenario, self.progress = scenario, progress
        self.evaluations = 0
        self._cache: dict = {}

    # parameter vector <-> SI values
    def to_values(self, x) -> dict:
        return {b.name: float(math.exp(xi) if b.log else b.low + xi * (b.high - b.low)) for b, xi in zip(self.bounds, x)}

    def to_x(self, values) -> np.ndarray:
        return np.array([math.log(values[b.name]) if b.log else (values[b.name] - b.low) / (b.high - b.low)
                         for b in self.bounds])

    def x_bounds(self):
        lo = [math.log(b.low) if b.log else 0.0 for b in self.bounds]
        hi = [math.log(b.high) if b.log else 1.0 for b in self.bounds]
        return np.array(lo), np.array(hi)

    def vehicle_at(self, x):
        return self.vehicle.replace(**self.to_values(x))

    def residuals_many(self, xs) -> list[np.ndarray]:
        from judderlab.vehicle.predict import predict_launches

        todo = [x for x in xs if tuple(np.round(x, 14)) not in self._cache]
        if todo:
            preds = predict_launches([self.vehicle_at(x) for x in todo], self.laws, self.scenario)
            for x, p in zip(todo, preds):
                self._cache[tuple(np.round(x, 14))] = p
            self.evaluations += 1
            if self.progress is not None:
                self.progress(min(self.evaluations, MAX_EVALUATIONS), MAX_EVALUATIONS)
        return [residuals(self.measured, self._cache[tuple(np.round(x, 14))]) for x in xs]

    def predictions(self, x):
        self.residuals_many([x])
        return self._cache[tuple(np.round(x, 14))]


def residuals(measured, predictions) -> np.ndarray:
    """The residual vector of predictions against measured launches (module docstring)."""
    out = []
    for m, p in zip(measured, predictions):
        a = p.p2p_for_fit
        s = m.uncertainty
        if m.p2p_ms2 is not None:
            out.append(math.log(a / max(m.p2p_ms2, 1e-3)) / s)
        else:
            r = 0.0
            if m.below_ms2 is not None and a > m.below_ms2:
                r = math.log(a / m.below_ms2) / s
            if m.above_ms2 is not None and a < m.above_ms2:
                r = math.log(a / m.above_ms2) / s
            out.append(r)
        if m.frequency_hz is not None and (m.p2p_ms2 or 0.0) >= FREQUENCY_MIN_P2P_MS2:
            f = p.frequency_hz if p.status == "ok" and p.frequency_hz else None
            out.append(0.0 if f is None else math.log(f / m.frequency_hz) / FREQUENCY_UNCERTAINTY)
    return np.asarray(out, dtype=float)


def calibrate_vehicle(vehicle, measured, materials: dict, parameters, *, scenario=None, progress=None,
                      max_evaluations: int = MAX_EVALUATIONS) -> CalibrationResult:
    """Fit ``parameters`` of ``vehicle`` so that its launches reproduce ``measured``.

    Parameters
    ----------
    vehicle : VehicleParameters
        the starting point; every field not in ``parameters`` is kept.
    measured : sequence of MeasuredLaunch
    materials : dict
        material name -> Material (:func:`judderlab.vehicle.predict.materials_by_name`).
    parameters : sequence of ParameterBounds
        the unknowns (vehicle-file field names, SI bounds). The starting value of each is
        the vehicle's, clipped into its bounds.
    scenario : LaunchScenario, optional
        the launch protocol (default the vehicle-test scenario, 5 s).
    progress : callable(done, total), optional
    max_evaluations : int
        objective evaluations at most (each one batch of launches).

    Returns
    -------
    CalibrationResult
        ``vehicle`` is the calibrated vehicle (identifiable parameters at their fitted
        values, the others unchanged).
    """
    from scipy.optimize import least_squares

    from judderlab.vehicle.predict import choose_laws

    bounds = list(parameters)
    if not bounds:
        raise ModelError("give at least one parameter to calibrate (NAME=LO:HI)", field="parameters")
    names = [b.name for b in bounds]
    if len(set(names)) != len(names):
        raise ModelError(f"a parameter is given twice: {names}", field="parameters")
    for b in bounds:
        if getattr(vehicle, b.name, None) is None:
            raise ModelError(f"the vehicle has no value for {b.name!r} to start from (set it in the vehicle file)",
                             field="parameters")
    measured = list(measured)
    choices = choose_laws(measured, materials)
    used = [k for k, c in enumerate(choices) if c.predictable]
    if not used:
        raise ModelError("none of the measured launches can be predicted (see each launch's reason)",
                         field="launches")
    fit_measured = [measured[k] for k in used]
    problem = _Problem(vehicle, bounds, fit_measured, [choices[k].law for k in used], scenario, progress)
    start = {b.name: min(max(float(getattr(vehicle, b.name)), b.low), b.high) for b in bounds}
    x0 = problem.to_x(start)
    lo, hi = problem.x_bounds()
    x0 = np.clip(x0, lo, hi)

    # 1. which parameters the launches depend on: each one at both ends of its bounds
    ends = []
    for i in range(len(bounds)):
        for end in (lo[i], hi[i]):
            xe = x0.copy()
            xe[i] = end
            ends.append(xe)
    r0, *r_ends = problem.residuals_many([x0, *ends])
    effect = [max(float(np.max(np.abs(r_ends[2 * i] - r0), initial=0.0)),
                  float(np.max(np.abs(r_ends[2 * i + 1] - r0), initial=0.0))) for i in range(len(bounds))]
    free = [i for i in range(len(bounds)) if effect[i] > MIN_EFFECT]

    # 2. fit the parameters that matter
    x = x0.copy()
    status, message = "ok", ""
    if free:
        def fun(z):
            xx = x0.copy()
            xx[free] = z
            return problem.residuals_many([xx])[0]

        def jac(z):
            xx = x0.copy()
            xx[free] = z
            return _sub_jacobian(problem, xx, free, np.full(len(free), JACOBIAN_STEP))

        sol = least_squares(fun, x0[free], jac=jac, bounds=(lo[free], hi[free]), method="trf",
                            x_scale=1.0, diff_step=None, max_nfev=max_evaluations, xtol=1e-4, ftol=1e-6)
        x[free] = sol.x
        if sol.status == 0:
            status, message = "max evaluations", (f"the fit stopped after {max_evaluations} evaluations without "
                                                  "converging; the values are the best found")
    r = problem.residuals_many([x])[0]
    chi2 = float(r @ r)

    # 3. intervals at the optimum
    estimates = {}
    values = problem.to_values(x)
    cov = None
    if free:
        J = _sub_jacobian(problem, x, free, np.full(len(free), JACOBIAN_STEP))
        dof = max(r.size - len(free), 1)
        scale = max(1.0, chi2 / dof)
        try:
            cov = scale * np.linalg.inv(J.T @ J)
        except np.linalg.LinAlgError:
            cov = None
    for i, b in enumerate(bounds):
        est = ParameterEstimate(name=b.name, initial=start[b.name], low=b.low, high=b.high, value=None, low95=None,
                                high95=None, identifiable=False, effect_sigma=effect[i])
        if i not in free:
            est.value = start[b.name]
            est.reason = (f"the launches do not depend on it: over its bounds it moves no residual by more than "
                          f"{effect[i]:.2g} sigma (< {MIN_EFFECT:g}); kept at its starting value")
        else:
            j = free.index(i)
            sd = math.sqrt(cov[j, j]) if cov is not None and cov[j, j] >= 0 else math.inf
            half = 1.96 * sd
            width = hi[i] - lo[i]
            if not math.isfinite(half) or 2 * half > width:
                est.reason = ("the data do not pin it: its 95 % interval is wider than its bounds (correlated with "
                              "another parameter, or too few launches); no value of its own")
                est.value = None
            else:
                est.identifiable = True
                est.value = values[b.name]
                lo95, hi95 = x[i] - half, x[i] + half
                est.low95 = float(math.exp(lo95) if b.log else b.low + lo95 * (b.high - b.low))
                est.high95 = float(math.exp(hi95) if b.log else b.low + hi95 * (b.high - b.low))
                if np.isclose(x[i], lo[i]) or np.isclose(x[i], hi[i]):
                    est.reason = "at a bound: the best value may lie beyond it"
        estimates[b.name] = est
    calibrated = vehicle.replace(**{n: e.value for n, e in estimates.items() if e.identifiable})

    preds = problem.predictions(x)
    launches = []
    logs = []
    for k, (m, c) in enumerate(zip(measured, choices)):
        p = preds[used.index(k)] if k in used else None
        row = {"label": m.label, "material": m.material, "condition": c.condition, "law": _law_text(c.law),
               "predictable": c.predictable, "reason": c.reason, "measured": m.amplitude_text,
               "measured_p2p_ms2": m.p2p_ms2, "measured_below_ms2": m.below_ms2, "measured_above_ms2": m.above_ms2,
               "measured_frequency_hz": m.frequency_hz,
               "predicted_p2p_ms2": None if p is None else p.p2p_ms2,
               "predicted_frequency_hz": None if p is None else p.frequency_hz,
               "predicted_note": None if p is None else p.rating_note,
               "predicted_verdict": None if p is None else p.verdict,
               "status": None if p is None else p.status, "residual": None, "source": m.source}
        if p is not None:
            row["residual"] = float(residuals([m], [p])[0])
            if m.p2p_ms2 is not None:
                logs.append(math.log(p.p2p_for_fit / m.p2p_ms2))
        launches.append(row)
    rms = float(math.sqrt(sum(v * v for v in logs) / len(logs))) if logs else None
    return CalibrationResult(parameters=estimates, launches=launches, rms_log_error=rms, vehicle=calibrated,
                             status=status, message=message, evaluations=problem.evaluations, chi2=chi2)


def _sub_jacobian(problem, x, free, steps) -> np.ndarray:
    """Jacobian columns of the ``free`` parameters only (one batch)."""
    lo, hi = problem.x_bounds()
    shifted = []
    for i, h in zip(free, steps):
        xi = x.copy()
        xi[i] = x[i] + h if x[i] + h <= hi[i] else x[i] - h
        shifted.append(xi)
    base, *rest = problem.residuals_many([x, *shifted])
    return np.column_stack([(rr - base) / (xi[i] - x[i]) for i, rr, xi in zip(free, rest, shifted)])


def _law_text(law) -> str | None:
    if law is None:
        return None
    from judderlab.friction.materials import describe_law

    return describe_law(law)
