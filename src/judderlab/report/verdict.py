"""One verdict per material and condition from the bench, the vehicle launch and the stability margin.

The report holds up to three judgements of the same friction law, each with its own
criterion:

* **bench** - the R factor of the virtual judder bench, R = -(C_coupled - C_free)
  (thesis Eq. 5.8): R < 0.10 N*m*s/rad is "low judder sensitivity" (thesis §5.2),
  0.05 <= R < 0.10 N*m*s/rad "marginal" (inside the damping range of vehicle
  drivelines, thesis §4.5/§6.11), R >= 0.10 N*m*s/rad "judder-prone";
* **launch** - the peak-to-peak longitudinal acceleration of a simulated vehicle launch,
  rated by thesis Table 2 (notes 1-2.5 acceptable, 3 borderline, 3.5-4.5 not
  acceptable);
* **stability** - the linear *stability margin* of the vehicle driveline,
  ``i F_n r_m^2 (mu'(v_op) - mu'_crit)`` [N*m*s/rad], > 0 stable, < 0 the judder mode
  grows (:func:`judderlab.analysis.critical_slope`).

Vocabulary (one name per quantity):

* *bench headroom* = 0.10 - R [N*m*s/rad]: how far R lies below the bench threshold
  (``margin_Nms`` of the bench records);
* *stability margin* = c_eq - d_clutch [N*m*s/rad], where
* *equivalent disc damping* c_eq = -i F_n r_m^2 mu'_crit [N*m*s/rad] is the damping of
  the vehicle's judder mode expressed at the clutch disc (what a slipping clutch may
  remove before the mode grows), and
* *clutch damping loss* d_clutch = -i F_n r_m^2 mu'(v_op) [N*m*s/rad] is what the
  slipping clutch removes at the vehicle's operating point.

The bench threshold 0.10 N*m*s/rad stands for a driveline whose judder mode has
0.05-0.10 N*m*s/rad of damping (thesis §5.2 after Albers & Herbst, §4.5). A vehicle whose
c_eq is below the bench threshold judders at a smaller negative gradient than the bench
tolerates (unless its clamp load makes i F_n r_m^2 much smaller than the bench's; the
reasons compare mu'_crit with the bench's -0.10 / (i F_n r_m^2) when both are known): a
law can pass the bench and judder in that vehicle. :func:`disagreement_reasons` says so
in words, with the numbers, wherever the sources disagree.

Each source gives a *level* - ``"pass"``, ``"marginal"``, ``"fail"`` or None (no
evidence) - and :func:`combine_levels` turns the levels of one condition into its
verdict:

==================================  ====================
levels present                      condition verdict
==================================  ====================
none (and no numbers in the source) ``"not predictable"``
none                                ``"not measurable"``
only "pass"                         ``"passes"``
"fail" and "pass"                   ``"marginal"`` (the sources disagree)
"fail", no "pass"                   ``"judder-prone"``
"marginal", no "fail"               ``"marginal"``
==================================  ====================

The verdict of a material is the worst verdict of its conditions (judder-prone >
marginal > passes); conditions that are not predictable or not measurable are named
beside it, never dropped.

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI / ZF Sachs Brazil, 2010: Eq. (5.8), §4.5, §5.2,
    §6.11, Table 2, ch. 7-8.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Literal

from judderlab.bench.r_factor import R_THRESHOLD, VEHICLE_DAMPING_RANGE

__all__ = [
    "BENCH_THRESHOLD_NMS",
    "DRIVELINE_DAMPING_NMS",
    "BenchEvidence",
    "ConditionVerdict",
    "LaunchEvidence",
    "MaterialVerdict",
    "StabilityEvidence",
    "bench_level",
    "combine_levels",
    "condition_verdict",
    "disagreement_reasons",
    "launch_level",
    "material_verdict",
    "stability_level",
    "verdicts_from_data",
]

BENCH_THRESHOLD_NMS = R_THRESHOLD
"""R threshold of the judder bench, thesis §5.2 (:data:`judderlab.bench.r_factor.R_THRESHOLD`). [N*m*s/rad]"""

DRIVELINE_DAMPING_NMS = VEHICLE_DAMPING_RANGE
"""Damping range of current vehicle drivelines the bench threshold stands for (thesis
§5.2 after Albers & Herbst, §4.5); its lower end is the bench's "marginal" limit
(:data:`judderlab.bench.r_factor.VEHICLE_DAMPING_RANGE`). [N*m*s/rad]"""

Level = Literal["pass", "marginal", "fail"]
Verdict = Literal["passes", "marginal", "judder-prone", "not measurable", "not predictable"]

_ORDER = {"judder-prone": 3, "marginal": 2, "passes": 1}


def _num(value, sig: int = 2) -> str:
    """``value`` with ``sig`` significant digits in fixed notation, never ``-0``."""
    if value is None or not math.isfinite(value):
        return "n/m"
    if value == 0:
        return "0"
    decimals = max(0, sig - 1 - math.floor(math.log10(abs(value))))
    text = f"{value:.{decimals}f}"
    return "0" if float(text) == 0 else text


def _signed(value, sig: int = 2) -> str:
    text = _num(value, sig)
    return text if text in ("n/m", "0") or text.startswith("-") else "+" + text


@dataclass(frozen=True)
class BenchEvidence:
    """The bench result of one material and condition (the worst speed when several).

    Attributes
    ----------
    R_Nms : float or None
        R factor, thesis Eq. (5.8); None when not measurable. [N*m*s/rad]
    verdict : str
        the bench record's verdict ("low judder sensitivity", "judder-prone", "not measurable").
    marginal : bool
        0.05 <= R < 0.10. [N*m*s/rad]
    speed_rpm : float
        motor speed of the case. [rpm]
    R_lin_Nms : float or None
        -i F_n r_m^2 dmu/dv at the bench's sliding speed. [N*m*s/rad]
    flag : str
        why it was not measurable (e.g. diverged at the design limit), else "".
    damping_factor_Nms_per_s_per_m : float or None
        i F_n r_m^2 of the bench (R_lin = -i F_n r_m^2 dmu/dv), when the record gives
        both R_lin and a non-zero dmu/dv. [N*m*s/rad per s/m]
    """

    R_Nms: float | None
    verdict: str
    marginal: bool = False
    speed_rpm: float = 500.0
    R_lin_Nms: float | None = None
    flag: str = ""
    damping_factor_Nms_per_s_per_m: float | None = None

    @classmethod
    def from_record(cls, record: dict) -> BenchEvidence:
        """From a bench record (``judderlab bench`` keys)."""
        r_lin, slope = record.get("R_lin_Nms"), record.get("dmu_dv_s_m")
        factor = None
        if r_lin is not None and slope and math.isfinite(r_lin) and math.isfinite(slope) and -r_lin / slope > 0:
            factor = -r_lin / slope
        return cls(record.get("R_Nms"), str(record.get("verdict") or "not measurable"),
                   bool(record.get("marginal")), float(record.get("speed_rpm") or 0.0),
                   r_lin, str(record.get("flag") or ""), factor)

    @property
    def tolerated_slope_s_per_m(self) -> float | None:
        """The most negative gradient the bench passes, -0.10 / (i F_n r_m^2). [s/m]"""
        f = self.damping_factor_Nms_per_s_per_m
        return None if f is None else -BENCH_THRESHOLD_NMS / f


@dataclass(frozen=True)
class LaunchEvidence:
    """A simulated vehicle launch of one material and condition, rated by thesis Table 2.

    Attributes
    ----------
    vehicle : str
        the vehicle launched (name or file).
    accel_p2p_ms2 : float or None
        largest peak-to-peak longitudinal acceleration in the judder band during slip. [m/s^2]
    rating_note : float or None
        Table 2 F&S note (1-4.5). [-]
    verdict : str or None
        Table 2 verdict ("acceptable", "borderline", "not acceptable"); None: not rated.
    status : str
        "ok", or why the launch failed (e.g. "diverged").
    message : str
        the launch's message when it failed.
    lockup_time_s : float or None
        time of lock-up (end of slip). [s]
    stick_count : int or None
        number of stick phases during slip.
    equivalent_disc_damping_Nms : float or None
        c_eq of the launched vehicle's judder mode when its mode analysis gives it
        (``equivalent_disc_damping_Nms`` of :mod:`judderlab.vehicle.modes`). [N*m*s/rad]
    """

    vehicle: str
    accel_p2p_ms2: float | None
    rating_note: float | None
    verdict: str | None
    status: str = "ok"
    message: str = ""
    lockup_time_s: float | None = None
    stick_count: int | None = None
    equivalent_disc_damping_Nms: float | None = None

    @classmethod
    def from_record(cls, record: dict, vehicle: str, modes=()) -> LaunchEvidence:
        """From a launch record (``judderlab launch`` keys) and its driveline mode dicts."""
        c_eq = None
        for m in modes or ():
            value = m.get("equivalent_disc_damping_Nms") if isinstance(m, dict) else None
            if m.get("phase", "slipping") == "slipping" and value is not None and math.isfinite(value):
                c_eq = float(value)
                break
        return cls(vehicle, record.get("accel_p2p_ms2"), record.get("rating_note"), record.get("verdict"),
                   str(record.get("status") or "ok"), str(record.get("message") or ""),
                   record.get("lockup_time_s"), record.get("stick_count"), c_eq)


@dataclass(frozen=True)
class StabilityEvidence:
    """The linear stability of the vehicle driveline with one material's law.

    Attributes
    ----------
    vehicle : str
        the vehicle analysed (the report's ``c180`` stability preset).
    margin_Nms : float or None
        stability margin i F_n r_m^2 (mu'(v_op) - mu'_crit); > 0 stable. [N*m*s/rad]
    stable : bool or None
        the oscillating modes decay at the operating point.
    critical_slope_s_per_m : float or None
        mu'_crit. [s/m]
    operating_slope_s_per_m : float or None
        mu'(v_op) of the law at the vehicle's operating sliding speed. [s/m]
    damping_factor_Nms_per_s_per_m : float or None
        i F_n r_m^2 at the linearisation time. [N*m*s/rad per s/m]
    growth_rate_per_s : float or None
        largest Re(lambda) of the oscillating modes. [1/s]
    message : str
        why there is no critical gradient, else "".
    """

    vehicle: str
    margin_Nms: float | None
    stable: bool | None
    critical_slope_s_per_m: float | None = None
    operating_slope_s_per_m: float | None = None
    damping_factor_Nms_per_s_per_m: float | None = None
    growth_rate_per_s: float | None = None
    message: str = ""

    @classmethod
    def from_record(cls, record: dict, vehicle: str) -> StabilityEvidence:
        """From the ``c180`` part of a stability row of the report."""
        return cls(vehicle, record.get("margin_Nms"), record.get("stable"), record.get("critical_slope_s_per_m"),
                   record.get("operating_slope_s_per_m"), record.get("damping_factor_Nms_per_s_per_m"),
                   record.get("growth_rate_per_s"), str(record.get("message") or ""))

    @property
    def equivalent_disc_damping_Nms(self) -> float | None:
        """c_eq = -i F_n r_m^2 mu'_crit [N*m*s/rad]; None when a factor is unknown."""
        if self.damping_factor_Nms_per_s_per_m is None or self.critical_slope_s_per_m is None:
            return None
        return -self.damping_factor_Nms_per_s_per_m * self.critical_slope_s_per_m

    @property
    def clutch_damping_loss_Nms(self) -> float | None:
        """d_clutch = -i F_n r_m^2 mu'(v_op) [N*m*s/rad]; None when a factor is unknown."""
        if self.damping_factor_Nms_per_s_per_m is None or self.operating_slope_s_per_m is None:
            return None
        return -self.damping_factor_Nms_per_s_per_m * self.operating_slope_s_per_m


@dataclass(frozen=True)
class ConditionVerdict:
    """The verdict of one material and condition with the evidence behind it.

    Attributes
    ----------
    material, condition : str
    verdict : one of "passes", "marginal", "judder-prone", "not measurable", "not predictable"
    bench, launch, stability : the evidence, or None where the report has none.
    reasons : tuple of str
        plain-words sentences: why the sources disagree, or what is missing.
    """

    material: str
    condition: str
    verdict: Verdict
    bench: BenchEvidence | None = None
    launch: LaunchEvidence | None = None
    stability: StabilityEvidence | None = None
    reasons: tuple = ()


@dataclass(frozen=True)
class MaterialVerdict:
    """The verdict of one material: the worst of its conditions, with the reason in words."""

    material: str
    verdict: Verdict
    conditions: tuple
    reason: str


def bench_level(bench: BenchEvidence | None) -> Level | None:
    """"pass" (R < 0.05), "marginal" (0.05 <= R < 0.10), "fail" (R >= 0.10 N*m*s/rad), None (no R)."""
    if bench is None or bench.R_Nms is None or not math.isfinite(bench.R_Nms):
        return None
    if bench.R_Nms >= BENCH_THRESHOLD_NMS:
        return "fail"
    return "marginal" if bench.marginal or bench.R_Nms >= DRIVELINE_DAMPING_NMS[0] else "pass"


def launch_level(launch: LaunchEvidence | None) -> Level | None:
    """Table 2: "pass" (acceptable), "marginal" (borderline), "fail" (not acceptable, or the
    launch failed, e.g. diverged), None (no launch or not rated)."""
    if launch is None:
        return None
    if launch.status not in ("ok", ""):
        return "fail"
    return {"acceptable": "pass", "borderline": "marginal", "not acceptable": "fail"}.get(launch.verdict)


def stability_level(stability: StabilityEvidence | None) -> Level | None:
    """"pass" (stable), "fail" (the judder mode grows), None (not analysed)."""
    if stability is None or stability.stable is None:
        return None
    return "pass" if stability.stable else "fail"


def combine_levels(levels, *, predictable: bool = True) -> Verdict:
    """The verdict of a condition from its sources' levels (table of the module docstring)."""
    present = {x for x in levels if x is not None}
    if not present:
        return "not measurable" if predictable else "not predictable"
    if present == {"pass"}:
        return "passes"
    if "fail" in present:
        return "marginal" if "pass" in present else "judder-prone"
    return "marginal"


def _vehicle_damping(launch, stability, level):
    """The judder-mode damping of the vehicle whose source has ``level``.

    Returns (c_eq [N*m*s/rad], where it came from, d_clutch [N*m*s/rad], mu'(v_op) [s/m],
    mu'_crit [s/m]); None for what is unknown. The linear analysis gives all four; a launched vehicle's
    own mode analysis gives c_eq only, or the linear analysis's when it is the same vehicle.
    """
    def of_stability():
        return (stability.equivalent_disc_damping_Nms,
                f"{stability.vehicle} (μ'_crit = {_signed(stability.critical_slope_s_per_m)} s/m)",
                stability.clutch_damping_loss_Nms, stability.operating_slope_s_per_m,
                stability.critical_slope_s_per_m)

    if stability_level(stability) == level and stability.equivalent_disc_damping_Nms is not None:
        return of_stability()
    if launch_level(launch) == level:
        if launch.equivalent_disc_damping_Nms is not None:
            return launch.equivalent_disc_damping_Nms, f"{launch.vehicle} (driveline modes)", None, None, None
        if (stability is not None and stability.vehicle == launch.vehicle
                and stability.equivalent_disc_damping_Nms is not None):
            return of_stability()
    return None, "", None, None, None


def _vehicle_says(launch, stability, level) -> str:
    """What the vehicle sources with ``level`` say, as a clause."""
    parts = []
    if launch_level(launch) == level:
        if launch.status not in ("ok", ""):
            parts.append(f"the launch of {launch.vehicle} {launch.status}")
        else:
            parts.append(f"the launch of {launch.vehicle} is {launch.verdict} "
                         f"({_num(launch.accel_p2p_ms2)} m/s² peak to peak, note {_num(launch.rating_note)})")
    if stability_level(stability) == level:
        parts.append(f"the linear analysis of {stability.vehicle} finds the judder mode "
                     f"{'damped' if level == 'pass' else 'growing'} "
                     f"(stability margin {_signed(stability.margin_Nms)} N·m·s/rad)")
    return " and ".join(parts)


def disagreement_reasons(bench: BenchEvidence | None, launch: LaunchEvidence | None,
                         stability: StabilityEvidence | None) -> list[str]:
    """Why the sources of one condition disagree, in words with the numbers (empty: they agree).

    Covers: the bench passes (or is marginal) and the vehicle judders - explained by the
    vehicle's equivalent disc damping c_eq against the 0.05-0.10 N*m*s/rad the bench
    threshold stands for, or by a larger clutch damping loss in the vehicle; the bench
    fails and the vehicle does not; the linear analysis and the launch disagree; and the
    sources the report lacks.
    """
    b, lv, s = bench_level(bench), launch_level(launch), stability_level(stability)
    vehicle_fail = "fail" in (lv, s)
    vehicle_pass = "pass" in (lv, s)
    reasons = []
    low, high = DRIVELINE_DAMPING_NMS
    if b in ("pass", "marginal") and vehicle_fail:
        head = (f"The bench passes it (R = {_signed(bench.R_Nms)} N·m·s/rad < {BENCH_THRESHOLD_NMS:.2f}"
                f"{', marginal' if b == 'marginal' else ''}), but {_vehicle_says(launch, stability, 'fail')}.")
        c_eq, where, loss, slope, crit = _vehicle_damping(launch, stability, "fail")
        at = f" (μ' = {_signed(slope)} s/m)" if slope is not None else ""
        if c_eq is None:
            name = launch.vehicle if launch_level(launch) == "fail" else stability.vehicle
            why = (f"The report does not know the judder-mode damping of {name} at the disc (no critical "
                   f"gradient of that vehicle), so it cannot say how far it falls below the bench threshold "
                   f"{BENCH_THRESHOLD_NMS:.2f} N·m·s/rad, which stands for a driveline damping of {low:.2f}-"
                   f"{high:.2f} N·m·s/rad (thesis §5.2, §4.5).")
        elif c_eq < BENCH_THRESHOLD_NMS:
            where_range = (f"below the {low:.2f}-{high:.2f} N·m·s/rad of real drivelines" if c_eq < low else
                           f"inside the {low:.2f}-{high:.2f} N·m·s/rad of real drivelines but below the "
                           "bench threshold")
            why = (f"The bench threshold {BENCH_THRESHOLD_NMS:.2f} N·m·s/rad stands for a driveline damping of "
                   f"{low:.2f}-{high:.2f} N·m·s/rad (thesis §5.2, §4.5); the judder mode of {where} has "
                   f"c_eq = {_num(c_eq)} N·m·s/rad of equivalent damping at the disc, {where_range}")
            tol = bench.tolerated_slope_s_per_m
            if crit is not None and tol is not None and crit <= tol:
                why += (f", but its critical gradient is not smaller than the {_signed(tol)} s/m the bench passes: "
                        f"the law falls more steeply at the vehicle's sliding speed{at} than at the bench's.")
            else:
                why += ", so it judders at a smaller negative gradient than the bench tolerates"
                if crit is not None and tol is not None:
                    why += f" (the bench passes gradients down to {_signed(tol)} s/m)"
                why += (f": the clutch removes d_clutch = {_num(loss)} N·m·s/rad there{at}, more than c_eq."
                        if loss is not None and loss > c_eq else ".")
        elif loss is not None and bench.R_lin_Nms is not None and loss > bench.R_lin_Nms:
            why = (f"The judder mode of {where} has c_eq = {_num(c_eq)} N·m·s/rad of equivalent damping at the "
                   f"disc, not below the bench threshold; the clutch removes more damping in the vehicle "
                   f"(d_clutch = {_num(loss)} N·m·s/rad{at}) than on the bench (R_lin = "
                   f"{_signed(bench.R_lin_Nms)} N·m·s/rad): the vehicle's clamp load or sliding speed differs "
                   "from the bench's.")
        else:
            why = (f"The judder mode of {where} has c_eq = {_num(c_eq)} N·m·s/rad of equivalent damping at the "
                   "disc, not below the bench threshold: the vehicle judders beyond the linear picture "
                   "(stick-slip, or sliding speeds where the law falls more steeply than at the bench's).")
        reasons += [head, why]
    elif b == "fail" and vehicle_pass and not vehicle_fail:
        head = (f"The bench finds it judder-prone (R = {_signed(bench.R_Nms)} N·m·s/rad ≥ "
                f"{BENCH_THRESHOLD_NMS:.2f}), but {_vehicle_says(launch, stability, 'pass')}.")
        c_eq, where, loss, _, _ = _vehicle_damping(launch, stability, "pass")
        if c_eq is not None and loss is not None:
            why = (f"The judder mode of {where} has {_num(c_eq)} N·m·s/rad of equivalent damping at the disc, "
                   f"more than the {_num(loss)} N·m·s/rad the clutch removes there: this vehicle damps more than "
                   "the bench threshold assumes, or its clamp load is lower than the bench's.")
        else:
            why = ("The vehicle damps the judder mode more than the bench threshold assumes, or its clamp load is "
                   "lower than the bench's; the bench verdict is the conservative one.")
        reasons += [head, why]
    if s == "fail" and lv == "pass":
        text = (f"The linear analysis of {stability.vehicle} finds the judder mode growing (stability margin "
                f"{_signed(stability.margin_Nms)} N·m·s/rad"
                + (f", growth rate {_num(stability.growth_rate_per_s)} 1/s" if stability.growth_rate_per_s else "")
                + f"), but the launch of {launch.vehicle} stays acceptable ({_num(launch.accel_p2p_ms2)} m/s²)")
        if stability.vehicle != launch.vehicle:
            text += ": they are different vehicles, and "
        else:
            text += ": "
        text += ("a linear growth about one operating point need not build up a felt amplitude before lock-up"
                 + (f" ({_num(launch.lockup_time_s)} s)." if launch.lockup_time_s is not None else "."))
        reasons.append(text)
    elif s == "pass" and lv == "fail":
        text = (f"The linear analysis of {stability.vehicle} finds the judder mode damped (stability margin "
                f"{_signed(stability.margin_Nms)} N·m·s/rad), but "
                f"{_vehicle_says(launch, None, 'fail')}")
        if stability.vehicle != launch.vehicle:
            text += ": they are different vehicles, and "
        else:
            text += ": "
        text += ("the launch leaves the linear operating point (stick-slip"
                 + (f", {launch.stick_count} sticks" if launch.stick_count else "")
                 + ", or sliding speeds where the law falls more steeply).")
        reasons.append(text)
    if b is None and bench is not None:
        reasons.append(f"The bench could not measure R ({bench.flag or bench.verdict}).")
    return reasons


def condition_verdict(material: str, condition: str, *, bench: BenchEvidence | None = None,
                      launch: LaunchEvidence | None = None, stability: StabilityEvidence | None = None,
                      omitted: str | None = None, notes=()) -> ConditionVerdict:
    """The verdict of one condition (module docstring) with the reasons in words.

    Parameters
    ----------
    material, condition : str
    bench, launch, stability : the evidence the report has, or None.
    omitted : str, optional
        why the source gives no numbers for this condition (the material file's
        ``[omitted]`` table): the condition is "not predictable".
    notes : sequence of str
        further sentences appended to the reasons (e.g. programme stages that ran on a
        substituted law); they do not change the verdict.
    """
    if omitted is not None and bench is None and launch is None and stability is None:
        return ConditionVerdict(material, condition, "not predictable",
                                reasons=(f"Not simulated (no numbers in the thesis): {omitted}.", *notes))
    levels = (bench_level(bench), launch_level(launch), stability_level(stability))
    verdict = combine_levels(levels)
    reasons = disagreement_reasons(bench, launch, stability)
    judged = [name for name, level in zip(("the bench", f"the launch ({launch.vehicle})" if launch else "",
                                            f"the linear analysis ({stability.vehicle})" if stability else ""),
                                           levels) if level is not None]
    if not reasons and len(set(x for x in levels if x is not None)) == 1:
        text = (f"only {judged[0]} judged it." if len(judged) == 1 else
                f"{', '.join(judged[:-1])} and {judged[-1]} agree.")
        reasons = [text[0].upper() + text[1:]]
    if verdict == "not measurable" and not reasons:
        reasons = ["No source could judge it (no measurable R, no rated launch, no stability analysis)."]
    if verdict == "marginal" and bench_level(bench) == "marginal":
        reasons.append(f"R lies in {DRIVELINE_DAMPING_NMS[0]:.2f}-{DRIVELINE_DAMPING_NMS[1]:.2f} N·m·s/rad, "
                       "the damping range of vehicle drivelines: it may judder in a poorly damped vehicle "
                       "(thesis §6.11).")
    if verdict == "marginal" and launch_level(launch) == "marginal":
        reasons.append("The launch is borderline (Table 2 note 3).")
    reasons.extend(notes)
    return ConditionVerdict(material, condition, verdict, bench, launch, stability, tuple(reasons))


def material_verdict(material: str, conditions) -> MaterialVerdict:
    """The worst verdict of the conditions, and a sentence naming which conditions set it.

    Conditions that are not predictable or not measurable never make a material pass
    silently: they are named in the reason.
    """
    conditions = tuple(conditions)
    by = {}
    for c in conditions:
        by.setdefault(c.verdict, []).append(c.condition)
    judged = [c for c in conditions if c.verdict in _ORDER]
    if judged:
        verdict = max((c.verdict for c in judged), key=_ORDER.get)
    elif by.get("not measurable"):
        verdict = "not measurable"
    else:
        verdict = "not predictable"
    parts = []
    for v in ("judder-prone", "marginal"):
        if by.get(v):
            parts.append(f"{v} at {', '.join(by[v])}")
    if verdict == "passes":
        parts.append(f"passes at {', '.join(by['passes'])}"
                     + (f" ({len(by['passes'])} of {len(conditions)} conditions)"
                        if len(by["passes"]) < len(conditions) else ""))
    elif by.get("passes"):
        parts.append(f"passes at {', '.join(by['passes'])}")
    if by.get("not measurable"):
        parts.append(f"not measurable at {', '.join(by['not measurable'])}")
    if by.get("not predictable"):
        parts.append(f"not simulated (no numbers in the thesis) at {', '.join(by['not predictable'])}")
    reason = "; ".join(parts) + "." if parts else "no conditions."
    return MaterialVerdict(material, verdict, conditions, reason[0].upper() + reason[1:])


def _worst_bench(cases):
    finite = [c for c in cases if c.get("R_Nms") is not None and math.isfinite(c["R_Nms"])]
    return max(finite, key=lambda c: c["R_Nms"]) if finite else cases[0]


def _worst_launch(items):
    def badness(item):
        rec = item[0]
        failed = rec.get("status") not in (None, "ok", "")
        amp = rec.get("accel_p2p_ms2")
        return (failed, -math.inf if amp is None or not math.isfinite(amp) else amp)

    return max(items, key=badness)


def verdicts_from_data(data) -> list[MaterialVerdict]:
    """Verdicts per material and condition from a :class:`~judderlab.report.model.ReportData`.

    Reads ``data.bench_cases`` (worst speed per condition), the simulated launches in
    ``data.vehicle`` whose records name their material and condition (the worst launch
    when several), the ``c180`` part of ``data.stability``, ``data.omitted``, and the
    programme stages that ran on a substituted law (``clamped`` engagements; stage
    ``<condition>-<speed>rpm``), which are named in the reasons of their condition.
    Materials in page order: as first seen in the bench records, then the others.
    """
    from judderlab.report.plots import condition_sort_key

    keys = []

    def seen(key):
        if key not in keys:
            keys.append(key)

    bench, launches, stab, omitted = {}, {}, {}, {}
    for c in data.bench_cases:
        key = (str(c.get("material")), str(c.get("condition")))
        seen(key)
        bench.setdefault(key, []).append(c)
    for run in data.vehicle:
        modes = dict((label, m) for label, m in run.get("modes") or ())
        for x in run.get("launches", []):
            if x.get("material") is None or x.get("condition") is None:
                continue
            key = (str(x["material"]), str(x["condition"]))
            seen(key)
            launches.setdefault(key, []).append((x, str(run.get("vehicle") or run.get("directory")),
                                                 modes.get(x.get("label")) or ()))
    for r in data.stability:
        key = (str(r.get("material")), str(r.get("condition")))
        if isinstance(r.get("c180"), dict):
            seen(key)
            stab[key] = r["c180"]
    for material, condition, reason in data.omitted:
        key = (str(material), str(condition))
        seen(key)
        omitted.setdefault(key, str(reason))
    substituted = {}
    for prog in data.programme:
        material = (prog.get("run") or {}).get("material")
        for st in prog.get("stages") or ():
            if not material or not st.get("clamped"):
                continue
            key = (str(material), re.sub(r"-\d+(?:\.\d+)?rpm$", "", str(st.get("stage"))))
            seen(key)
            substituted.setdefault(key, []).append(f"{st.get('stage')} ({st.get('conditions') or 'another law'})")
    order = condition_sort_key([k[1] for k in keys])
    materials = list(dict.fromkeys(k[0] for k in keys))
    out = []
    for m in materials:
        rows = []
        for key in sorted((k for k in keys if k[0] == m), key=lambda k: order(k[1])):
            b = BenchEvidence.from_record(_worst_bench(bench[key])) if key in bench else None
            lv = None
            if key in launches:
                rec, vehicle_name, modes = _worst_launch(launches[key])
                lv = LaunchEvidence.from_record(rec, vehicle_name, modes)
            s = (StabilityEvidence.from_record(stab[key], str(stab[key].get("vehicle") or "C180 preset"))
                 if key in stab else None)
            notes = ()
            if key in substituted:
                notes = (f"The programme's stages {', '.join(substituted[key])} ran on the nearest condition's law "
                         f"(no law at this temperature in the material file): their result says nothing about "
                         f"{key[1]}.",)
            rows.append(condition_verdict(m, key[1], bench=b, launch=lv, stability=s, omitted=omitted.get(key),
                                          notes=notes))
        out.append(material_verdict(m, rows))
    return out
