"""Critical friction gradient and stability margin of a slipping clutch.

With every other parameter fixed, the linear model of a network (see
:mod:`judderlab.analysis.linear`) depends on the friction gradient s = mu'(v_op) of one
slipping clutch only through its damper ``i F_n r_m^2 s`` between the clutch's nodes.
The *critical gradient* mu'_crit is the root of

    g(s) = max_k Re(lambda_k(s)) = 0                                          (1)

(the least-damped oscillating mode loses stability), found by bracketing from the operating
gradient and Brent's method. The *stability margin* is the damping the clutch may still
remove before the network judders,

    margin = i F_n r_m^2 (mu'(v_op) - mu'_crit)  [N m s/rad]                   (2)

comparable with the bench R factor (R = -i F_n r_m^2 mu' for a linear law in pure slip)
and with the 0.05-0.10 N m s of real drivelines (thesis §4.4, §5.2). On the judder bench
(disc J on a bar K, machine damping C_maq to ground) the only mode has the damping
C_maq + i F_n r_m^2 s, so mu'_crit = -C_maq / (i F_n r_m^2) and the margin is
C_maq + i F_n r_m^2 mu' (docs/thesis.md, the judder bench).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from judderlab.analysis.linear import (
    LinearModel,
    Mode,
    eigenvalues,
    linearize,
    modes_of,
)
from judderlab.errors import ModelError

__all__ = ["ClutchStateCheck", "StabilityResult", "clutch_state_at", "critical_slope", "linearisation_warning",
           "max_growth_rate", "slip_time"]

#: search range of the gradient [s/m]: |mu'| beyond 100 s/m has no physical meaning
SLOPE_LIMIT = 100.0

#: A clutch's state by its engine mode (+-1 slipping, 0 stuck, 2 open; judderlab.drivetrain.Event).
_MODE_STATES = {0: "stuck", 1: "slipping", -1: "slipping", 2: "open"}


@dataclass(frozen=True)
class StabilityResult:
    """Stability of a network with respect to one clutch's friction gradient.

    Attributes
    ----------
    clutch : str
        the clutch whose gradient is varied.
    sliding_speed : float
        operating sliding speed v_op. [m/s]
    operating_slope : float
        mu'(v_op) of the clutch's friction law. [s/m]
    damping_factor : float
        i F_n r_m^2, the clutch's damping per unit gradient. [N m s/rad per s/m]
    critical_slope : float or None
        mu'_crit, Eq. (1); None when no sign change of the growth rate lies within
        |mu'| <= 100 s/m (see ``message``). [s/m]
    margin : float or None
        Eq. (2); > 0 stable, < 0 judders. [N m s/rad]
    growth_rate : float
        largest Re(lambda) at the operating gradient over the modes judged (oscillating
        ones by default, see :func:`critical_slope`). [1/s]
    modes : list of Mode
        the modes at the operating gradient.
    critical_mode : Mode or None
        the mode that crosses the imaginary axis at mu'_crit.
    time : float
        time at which the network was linearised. [s]
    message : str
        why there is no critical gradient, else "".
    """

    clutch: str
    sliding_speed: float
    operating_slope: float
    damping_factor: float
    critical_slope: float | None
    margin: float | None
    growth_rate: float
    modes: list = field(compare=False)
    critical_mode: Mode | None = field(compare=False, default=None)
    time: float = 0.0
    message: str = ""

    @property
    def stable(self) -> bool:
        return self.growth_rate < 0

    def to_dict(self) -> dict:
        """The JSON record of ``judderlab stability`` (growth rate None when no mode oscillates)."""
        return {
            "clutch": self.clutch,
            "sliding_speed_m_per_s": self.sliding_speed,
            "operating_slope_s_per_m": self.operating_slope,
            "damping_factor_Nms_per_s_per_m": self.damping_factor,
            "critical_slope_s_per_m": self.critical_slope,
            "margin_Nms": self.margin,
            "growth_rate_per_s": self.growth_rate if math.isfinite(self.growth_rate) else None,
            "stable": self.stable,
            "time_s": self.time,
            "message": self.message,
            "critical_mode": None if self.critical_mode is None else self.critical_mode.to_dict(),
            "modes": [m.to_dict() for m in self.modes],
        }


def max_growth_rate(model: LinearModel, slopes: dict | None = None, *, oscillatory: bool = False) -> float:
    """Largest Re(lambda) of the model [1/s], with clutch gradients replaced by ``slopes``.

    oscillatory : only eigenvalues with Im(lambda) != 0 (the judder criterion, see
        :func:`critical_slope`). -inf when there is no such eigenvalue.
    """
    C = model.damping_with_slope(slopes) if slopes else None
    lam = eigenvalues(model, C)
    if oscillatory:
        lam = lam[np.abs(lam.imag) > 1e-9 * np.abs(lam)]
    return float(np.max(lam.real)) if lam.size else -math.inf


def slip_time(network, clutch: str | None = None) -> float:
    """The earliest time at which the clutch's normal force is at its maximum. [s]

    ``clutch`` None: every clutch's at once (else the time of the largest total). Looks
    at the signals' breakpoints (and t = 0); used as the default linearisation time of
    :func:`critical_slope` so that a network whose clamp load ramps up from zero (the
    bench protocol) is analysed while it slips, not at t = 0 when it is still open.
    """
    from judderlab.drivetrain.signals import breakpoints, evaluate

    clutches = [c for c in network.clutches if clutch is None or c.name == clutch]
    if not clutches:
        return 0.0
    times = sorted({0.0, *(t for c in clutches for t in breakpoints(c.normal_force) if t >= 0)})
    force = np.array([[evaluate(c.normal_force, t) for t in times] for c in clutches])
    full = np.all(force >= force.max(axis=1, keepdims=True) * (1 - 1e-12), axis=0)
    return float(times[int(np.argmax(full))]) if full.any() else float(times[int(np.argmax(force.sum(axis=0)))])


def critical_slope(
    network,
    *,
    clutch: str | None = None,
    clutch_states: dict | None = None,
    sliding_speed: dict | None = None,
    time: float | None = None,
    oscillatory: bool = True,
) -> StabilityResult:
    """Critical friction gradient mu'_crit and stability margin of a slipping clutch.

    Parameters
    ----------
    network : judderlab.drivetrain.Network
    clutch : str, optional
        the clutch whose gradient is varied; default the only slipping clutch.
    clutch_states, sliding_speed :
        as in :func:`~judderlab.analysis.linear.linearize`. [-], [m/s]
    time : float, optional
        linearisation time [s]; default :func:`slip_time` (the clamp load of ``clutch``,
        or of every clutch, at its maximum).
    oscillatory : bool
        judge only oscillating modes (complex eigenvalues), the judder criterion. A real
        eigenvalue that turns positive is the slow drift of the slip speed of a
        torque-driven engine side (a falling mu lets the engine run away), not judder;
        it is still listed in ``modes``. False: every eigenvalue counts.

    Returns
    -------
    StabilityResult
        Eqs. (1) and (2) of the module.

    Raises
    ------
    ModelError
        no slipping clutch, or ``clutch`` is not slipping.
    """
    from judderlab._brent import brentq

    t = slip_time(network, clutch) if time is None else time
    model = linearize(network, clutch_states=clutch_states, sliding_speed=sliding_speed, time=t)
    slipping = list(model.clutch_vectors)
    if clutch is None:
        if len(slipping) != 1:
            raise ModelError(f"expected exactly one slipping clutch to vary, found {slipping}; "
                             "name one with clutch=", field="clutch")
        clutch = slipping[0]
    if clutch not in model.clutch_states:
        raise ModelError(f"no clutch named '{clutch}'; the network's clutches: "
                         f"{', '.join(model.clutch_states) or 'none'}", field="clutch")
    if clutch not in slipping:
        raise ModelError(f"clutch '{clutch}' is not slipping at t = {t:g} s "
                         f"(states: {model.clutch_states})", field="clutch")
    fac = model.clutch_factor[clutch]
    if not fac > 0:
        raise ModelError(f"clutch '{clutch}' has no normal force at t = {t:g} s", field="clutch")
    s0 = model.clutch_damping[clutch] / fac

    def g(s):
        return max_growth_rate(model, {clutch: s}, oscillatory=oscillatory)

    g0 = g(s0)
    modes = modes_of(model)
    bracket = None
    h = max(abs(s0), 1e-3)
    direction = 1.0 if g0 >= 0 else -1.0  # unstable: more gradient (damping) restabilises
    a, ga = s0, g0
    while h <= 2 * SLOPE_LIMIT:
        b = s0 + direction * h
        gb = g(b)
        if (ga >= 0) != (gb >= 0):
            bracket = (a, b) if a < b else (b, a)
            break
        a, ga = b, gb
        h *= 2.0
    message = ""
    s_crit = margin = crit_mode = None
    if bracket is None:
        message = ("the network is unstable for every gradient with |mu'| <= 100 s/m: the instability "
                   "does not come from this clutch" if g0 >= 0 else
                   "no gradient with |mu'| <= 100 s/m destabilises the network")
    else:
        s_crit = float(brentq(g, *bracket, xtol=1e-14, rtol=1e-12, maxiter=200))
        margin = fac * (s0 - s_crit)
        crit_modes = modes_of(model, model.damping_with_slope({clutch: s_crit}))
        crit_mode = min(crit_modes, key=lambda m: abs(m.growth_rate)) if crit_modes else None
    return StabilityResult(clutch=clutch, sliding_speed=model.sliding_speeds[clutch], operating_slope=s0,
                           damping_factor=fac, critical_slope=s_crit, margin=margin, growth_rate=g0,
                           modes=modes, critical_mode=crit_mode, time=float(t), message=message)


@dataclass(frozen=True)
class ClutchStateCheck:
    """What a simulation of the network says about a clutch at the linearisation time.

    Attributes
    ----------
    clutch : str
    time : float  the linearisation time. [s]
    state : "slipping", "stuck", "open" or "unknown" (the simulation did not reach it).
    events : int  mode switches of the clutch up to ``time``.
    message : str  why the state is unknown, else empty.
    """

    clutch: str
    time: float
    state: str
    events: int = 0
    message: str = ""

    @property
    def slipping(self) -> bool:
        return self.state == "slipping"


def clutch_state_at(network, clutch: str, time: float, *, solver: str = "batch",
                    max_events: int = 100_000) -> ClutchStateCheck:
    """Simulate ``network`` from its initial state to ``time`` [s] and report the clutch's mode.

    :func:`critical_slope` linearises about a *slipping* clutch at its sliding speed
    from the initial node speeds; a clutch that has already locked at that time
    (e.g. a launch whose engagement ends before the clamp-load ramp does) has no
    friction gradient to judge. This check says which state the nonlinear model is in.

    Parameters
    ----------
    network : judderlab.drivetrain.Network
    clutch : str  the clutch's name.
    time : float  linearisation time. [s]
    solver : "batch" or "reference"
        the engine's solver (:func:`judderlab.drivetrain.simulate`). "batch", the default:
        the fixed-step kernel, whose mode switches are located within its step as the
        reference solver's are (the same modes; tested on the shipped presets and
        examples), without importing scipy's integrators (0.4 s of a 1 s command).
    max_events : int
        mode switches the run keeps (:func:`judderlab.drivetrain.simulate`); past them the
        state is the mode column's at ``time``.

    Returns
    -------
    ClutchStateCheck
        state from the last mode switch (event) of the clutch before ``time``:
        mode 0 stuck, +-1 slipping, 2 open; no switch: "slipping" when the clutch's
        initial sliding speed is not zero, "stuck" otherwise.
    """
    from judderlab.drivetrain.simulate import simulate
    from judderlab.errors import JudderlabError

    t_end = max(float(time), 1e-3)
    try:
        res = simulate(network, t_end=t_end, output_interval=min(1e-2, t_end / 10), solver=solver,
                       max_events=max_events)
    except (JudderlabError, ValueError, ArithmeticError) as exc:
        return ClutchStateCheck(clutch, float(time), "unknown", message=str(exc))
    if res.status != "ok":
        return ClutchStateCheck(clutch, float(time), "unknown", message=f"the simulation ended '{res.status}'")
    events = [e for e in res.events if e.component == clutch and e.time <= time]
    column = res.columns.get(f"{clutch}.mode")
    if column is not None and len(column) and any("event log full" in w for w in res.warnings):
        # more switches than the log holds (max_events): the last ones stored are not the last
        # ones; the run ends at ``time``, so its mode column's last value is the state there
        mode = int(column[-1])
    elif events:
        mode = events[-1].mode
    else:
        model = linearize(network, time=float(time))
        return ClutchStateCheck(clutch, float(time), model.clutch_states.get(clutch, "unknown"), 0)
    return ClutchStateCheck(clutch, float(time), _MODE_STATES.get(mode, "unknown"), len(events))


def linearisation_warning(result: StabilityResult, check: ClutchStateCheck) -> str:
    """A warning when the simulated clutch is not slipping at the linearisation time, else ``""``."""
    if check.slipping:
        return ""
    if check.state == "unknown":
        return (f"could not check that clutch '{check.clutch}' slips at t = {check.time:.4g} s "
                f"({check.message}); the analysis assumes it does")
    return (f"clutch '{check.clutch}' is {check.state} at t = {check.time:.4g} s in the simulation, but the "
            f"analysis linearised it as slipping at v_op = {result.sliding_speed:.4g} m/s (from the initial "
            "speeds): the margin describes a state the model is not in; give --time SECONDS during the slip")
