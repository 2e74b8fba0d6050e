"""The R factor of a friction facing and its verdict (thesis §5.2, Eq. 5.8).

R = -(C_coupled - C_free): the damping the slipping clutch *removes* from the bar [N*m*s/rad].
A facing whose friction coefficient falls with sliding speed (dmu/dv < 0) removes
damping (R > 0); R > 0.10 N*m*s/rad means it may excite a vehicle driveline, whose own
damping is about 0.05-0.10 N*m*s/rad (Albers & Herbst, thesis §5.2).

Linearised prediction: while the disc slips, the clutch torque on it is
i F_n r_m mu(r_m (omega_motor - w)); its derivative with respect to the disc speed w is
-i F_n r_m^2 mu'(v), which adds i F_n r_m^2 mu'(v_op) to the damping, so

    R_lin = -i F_n r_m^2 dmu/dv (v_op),   v_op = r_m omega_motor

(docs/thesis.md, the judder bench; exact for a linear law while the disc slips, whatever C_maq is).

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010, §5.2.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "R_THRESHOLD",
    "VEHICLE_DAMPING_RANGE",
    "r_factor",
    "r_factor_linearised",
    "verdict",
    "VERDICT_LOW",
    "VERDICT_PRONE",
    "VERDICT_UNKNOWN",
]

R_THRESHOLD = 0.10  # [N*m*s/rad], thesis §5.2
VEHICLE_DAMPING_RANGE = (0.05, 0.10)  # [N*m*s/rad], driveline damping of current vehicles (Albers)
VERDICT_LOW = "low judder sensitivity"
VERDICT_PRONE = "judder-prone"
VERDICT_UNKNOWN = "not measurable"


def r_factor(damping_coupled, damping_free):
    """R = -(C_coupled - C_free), Eq. (5.8) in [1].

    Parameters
    ----------
    damping_coupled : float or array_like
        damping measured while the clutch slips. [N*m*s/rad]
    damping_free : float or array_like
        damping of the free ring-down. [N*m*s/rad]

    Returns
    -------
    float or ndarray
        R. [N*m*s/rad]
    """
    return -(np.asarray(damping_coupled, dtype=float) - np.asarray(damping_free, dtype=float))


def r_factor_linearised(gradient, normal_force, mean_radius, surfaces=2):
    """R_lin = -i F_n r_m^2 dmu/dv, the linearised R of a slipping clutch.

    Parameters
    ----------
    gradient : float or array_like
        friction gradient dmu/dv at the operating sliding speed. [s/m]
    normal_force : float
        F_n. [N]
    mean_radius : float
        r_m. [m]
    surfaces : int
        friction surfaces i. [-]

    Returns
    -------
    float or ndarray
        R_lin. [N*m*s/rad]
    """
    return -surfaces * normal_force * mean_radius**2 * np.asarray(gradient, dtype=float)


def verdict(R, threshold: float = R_THRESHOLD):
    """Verdict and margin of an R factor (thesis §5.2).

    Parameters
    ----------
    R : float
        R factor [N*m*s/rad]; NaN if it could not be measured.
    threshold : float
        0.10 N*m*s/rad in the thesis.

    Returns
    -------
    verdict : str
        "low judder sensitivity" (R < threshold), "judder-prone" (R >= threshold) or
        "not measurable" (NaN).
    margin : float
        threshold - R [N*m*s/rad]: positive = headroom below the threshold, negative =
        by how much R exceeds it.
    marginal : bool
        R below the threshold but inside the damping range of vehicle drivelines
        (0.05 <= R < 0.10 N*m*s/rad): may judder in a poorly damped vehicle ("marginal"
        in thesis §6.11).
    """
    R = float(R)
    if not math.isfinite(R):
        return VERDICT_UNKNOWN, float("nan"), False
    margin = threshold - R
    return (VERDICT_LOW if R < threshold else VERDICT_PRONE), margin, bool(VEHICLE_DAMPING_RANGE[0] <= R < threshold)
