"""The judder bench's damping control: escalate the machine damping until the bar converges.

On the real bench an eddy-current brake damps the bar. Each engagement starts at
C_maq = 0.033 N*m*s/rad; when the sensors see the bar oscillating divergently the
engagement is interrupted, the damping raised by 0.033 N*m*s/rad and the engagement
repeated, at most up to 0.363 N*m*s/rad - eleven levels, the machine's design limit
(thesis §5.2 and §5.4). R is measured at the first level that converges.

Divergence of one engagement is defined here as any of

1. **the disc catches the motor**: the clutch sticks (a ``stick`` event) between the
   start of the engagement and the opening. Its speed swing has reached the motor
   speed, the amplitude bound A * omega_d >= omega_motor (about 1 rad at 500 rpm);
   past it the motion is stick-slip and the linear picture no longer holds;
2. **a growing envelope**: the damping measured in the coupled window is negative
   (C_coupled < 0, i.e. the fitted envelope exp(-delta t) grows). Any growth counts: in
   the noise-free simulation the sign of the decay rate is the sharpest criterion, and
   a tolerance would hide marginal cases such as the thesis's Fig. 49 (mu = 0.50 -
   0.003 v at 0.066 N*m*s/rad), whose envelope grows by only about 35 % over the 1.9 s window;
3. **a failed run**: the engine stopped the integration (status other than "ok").

When even the last level diverges, the result is flagged "did not converge at the
design limit" and R is still estimated from the growth rate in the coupled window
(up to the first stick), or reported as not measurable with the lower bound R > C_maq
that divergence implies (C_maq - R < 0 in the linear picture).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from judderlab.errors import ModelError
from judderlab.validate import check_number

__all__ = ["DampingEscalation", "engagement_diverged", "choose_levels"]


@dataclass(frozen=True)
class DampingEscalation:
    """Machine-damping levels: ``start``, ``start + step``, ... (``count`` levels). [N*m*s/rad]

    Defaults: the thesis's 0.033, 0.066, ..., 0.363 N*m*s/rad (11 levels).
    """

    start: float = 0.033
    step: float = 0.033
    count: int = 11

    def __post_init__(self):
        for name in ("start", "step"):
            check_number(getattr(self, name), name, nonnegative=True, what="a finite value", unit="N*m*s/rad",
                         field=f"escalation.{name}")
        if int(self.count) != self.count or self.count < 1:
            raise ModelError(f"expected a whole number of levels >= 1, got {self.count!r}", field="escalation.count")
        if self.count > 1 and self.step <= 0:
            raise ModelError("the damping step must be > 0 when there is more than one level", field="escalation.step")

    @property
    def levels(self) -> tuple:
        """The damping levels in escalation order. [N*m*s/rad]"""
        return tuple(round(self.start + k * self.step, 12) for k in range(int(self.count)))

    @property
    def limit(self) -> float:
        """The last level, the design limit (0.363 N*m*s/rad). [N*m*s/rad]"""
        return self.levels[-1]


def engagement_diverged(damping_coupled, stuck, status="ok"):
    """Whether one engagement diverged, and why (see the module docstring).

    Parameters
    ----------
    damping_coupled : float
        damping measured in the coupled window [N*m*s/rad]; NaN if not measurable.
    stuck : float or None
        time of the first stick of the clutch before the opening [s], None if it never stuck.
    status : str
        the engine's run status.

    Returns
    -------
    diverged : bool
    reason : str
        "" when it converged.
    """
    if status != "ok":
        return True, f"the simulation stopped ({status})"
    if stuck is not None:
        return True, f"the disc caught the motor and stuck at t = {stuck:.3f} s"
    if math.isfinite(damping_coupled) and damping_coupled < 0:
        return True, f"the coupled oscillation grows (C_coupled = {damping_coupled:.4g} N*m*s/rad < 0)"
    return False, ""


def choose_levels(diverged):
    """Apply the escalation rule to a (cases, levels) table of divergence flags.

    Returns
    -------
    level : ndarray of int (cases,)
        index of the level R is measured at: the first that converged, else the last.
    converged : ndarray of bool (cases,)
        False where every level diverged ("did not converge at the design limit").
    """
    d = np.asarray(diverged, dtype=bool)
    if d.ndim != 2 or d.shape[1] < 1:
        raise ValueError("diverged must have shape (cases, levels)")
    ok = ~d
    converged = ok.any(axis=1)
    level = np.where(converged, np.argmax(ok, axis=1), d.shape[1] - 1)
    return level.astype(int), converged
