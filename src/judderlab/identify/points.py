"""Per-engagement friction points and statistics (thesis Eq. 3.12, §5.3).

mu(v) points follow the thesis's reading of the dynamometer: sliding speed at the mean
radius v = r_m |omega_motor - omega_disc| and mu = T / (i F_n r_m), Eq. (3.12) solved
for mu, over the slipping part of the engagement only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from judderlab.errors import IdentificationError
from judderlab.validate import check_number
from judderlab.identify.segment import Engagement

__all__ = ["MuPoints", "EngagementStats", "mu_points", "engagement_stats", "friction_power_regime"]


@dataclass(frozen=True)
class MuPoints:
    """Friction points of one engagement.

    Attributes
    ----------
    time : ndarray  sample times. [s]
    v : ndarray  sliding speed at the mean radius. [m/s]
    mu : ndarray  friction coefficient. [-]
    """

    time: np.ndarray
    v: np.ndarray
    mu: np.ndarray

    def __len__(self):
        return self.v.size


def _force_at(normal_force, n):
    f = np.asarray(normal_force, dtype=float)
    if f.ndim == 0:
        return np.full(n, float(f)), True
    if f.shape != (n,):
        raise IdentificationError(f"normal_force: expected a scalar or {n} samples, got shape {f.shape}")
    return f, False


def mu_points(time, motor_speed, disc_speed, torque, normal_force, engagement: Engagement, *,
              mean_radius: float, surfaces: int = 2, min_force_fraction: float = 0.95,
              ramp_duration: float = 0.3, sync_tolerance: float = 0.0) -> MuPoints:
    """mu(v) points of the slipping part of one engagement, ramp-in excluded.

    Parameters
    ----------
    time, motor_speed, disc_speed, torque : array_like (n,)
        the record. [s], [rad/s], [rad/s], [N*m]
    normal_force : float or array_like (n,)
        clamp load. [N]
    engagement : Engagement
        from :func:`~judderlab.identify.segment_engagements`.
    mean_radius : float
        r_m. [m]
    surfaces : int
        friction surfaces i. [-]
    min_force_fraction : float
        ramp-in exclusion with a recorded (array) normal force: keep samples from the
        first one at which the clamp load reaches this fraction of its maximum within
        the engagement. [-] (0.95)
    ramp_duration : float
        ramp-in exclusion with a scalar (unrecorded, nominal) normal force, where the
        ramp cannot be seen in F_n: samples less than this after the closing sample are
        left out. [s] (0.3, the ramp of :class:`~judderlab.dyno.DynoParameters`)
    sync_tolerance : float
        samples with |delta omega| <= this are not slipping and are left out. [rad/s]

    Returns
    -------
    MuPoints
    """
    check_number(mean_radius, "mean_radius", positive=True, unit="m", error=IdentificationError)
    if not 0 < min_force_fraction <= 1:
        raise IdentificationError(f"min_force_fraction must be in (0, 1], got {min_force_fraction!r}")
    sl = slice(engagement.start, engagement.lock)
    t = np.asarray(time, dtype=float)[sl]
    dw = np.abs(np.asarray(motor_speed, dtype=float)[sl] - np.asarray(disc_speed, dtype=float)[sl])
    tq = np.asarray(torque, dtype=float)[sl]
    f_all, scalar = _force_at(normal_force, np.asarray(time).size)
    f = f_all[sl]
    if scalar:
        if not ramp_duration >= 0:
            raise IdentificationError(f"ramp_duration must be >= 0 s, got {ramp_duration!r}")
        reached = np.flatnonzero(t - engagement.start_time >= ramp_duration)
    else:
        reached = np.flatnonzero(f >= min_force_fraction * float(np.max(f)))
    first = int(reached[0]) if reached.size else tq.size
    keep = np.zeros(tq.size, dtype=bool)
    keep[first:] = True
    keep &= (dw > sync_tolerance) & (f > 0) & np.isfinite(tq) & np.isfinite(dw)
    v = mean_radius * dw[keep]
    mu = tq[keep] / (surfaces * f[keep] * mean_radius)
    return MuPoints(t[keep], v, mu)


_REGIMES = ((1.0, "wear"), (10.0, "thermal destruction"))


def friction_power_regime(specific_power):
    """Thermal regime of a specific friction power (thesis §3.18, Fig. 31).

    ``"wear"`` below 1 W/cm^2 (design target), ``"thermal destruction"`` from 1 to
    10 W/cm^2 (of organic facings), ``"fading"`` above 10 W/cm^2.

    Parameters
    ----------
    specific_power : float
        friction power per unit friction area. [W/cm^2]
    """
    for limit, name in _REGIMES:
        if specific_power < limit:
            return name
    return "fading"


@dataclass(frozen=True)
class EngagementStats:
    """Statistics of one engagement.

    Attributes
    ----------
    start_time : float  closing time. [s]
    start_temperature : float  temperature at closing. [degC]
    peak_temperature : float  highest temperature from closing to lock-up + 1 sample. [degC]
    slip_time : float  lock-up time minus closing time (one-sample resolution). [s]
    dissipated_energy : float  integral of T |delta omega| dt over the engagement. [J]
    peak_specific_power : float  peak friction power per friction area. [W/cm^2]
    mean_specific_power : float  dissipated energy / (slip time * friction area). [W/cm^2]
    regime : str  :func:`friction_power_regime` of the peak specific power.
    """

    start_time: float
    start_temperature: float
    peak_temperature: float
    slip_time: float
    dissipated_energy: float
    peak_specific_power: float
    mean_specific_power: float
    regime: str


def engagement_stats(time, motor_speed, disc_speed, torque, temperature, engagement: Engagement, *,
                     outer_radius: float, inner_radius: float, surfaces: int = 2) -> EngagementStats:
    """Temperatures, slip time, dissipated energy and specific friction power of one engagement.

    Parameters
    ----------
    time, motor_speed, disc_speed, torque : array_like (n,)
        the record. [s], [rad/s], [rad/s], [N*m]
    temperature : array_like (n,) or None
        pressure-plate temperature. [degC] (NaN statistics if None)
    engagement : Engagement
    outer_radius, inner_radius : float
        facing radii r_a > r_i. [m]
    surfaces : int
        friction surfaces i. [-]

    Notes
    -----
    Energy: E = integral of T |omega_motor - omega_disc| dt by the trapezoidal rule from
    the sample before closing to the lock-up sample (the friction power is zero at both
    ends). Specific friction power convention: the friction power P = T |delta omega|
    shared by all i surfaces, each of area A = pi (r_a^2 - r_i^2), so
    q = P / (i A), in W/cm^2 (1 W/cm^2 = 1e4 W/m^2). The thesis's limits (Fig. 31) are
    for the mean specific power; the regime here is judged on the peak, which is the
    conservative reading (both are returned).
    """
    if not outer_radius > inner_radius >= 0:
        raise IdentificationError(f"expected outer_radius > inner_radius >= 0, got {outer_radius!r}, "
                                  f"{inner_radius!r}")
    a = max(engagement.start - 1, 0)
    b = engagement.lock + 1
    t = np.asarray(time, dtype=float)[a:b]
    power = np.asarray(torque, dtype=float)[a:b] * np.abs(
        np.asarray(motor_speed, dtype=float)[a:b] - np.asarray(disc_speed, dtype=float)[a:b])
    energy = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))
    area_cm2 = surfaces * math.pi * (outer_radius**2 - inner_radius**2) * 1e4
    peak = float(np.max(power)) / area_cm2
    slip = engagement.slip_time
    mean = energy / slip / area_cm2 if slip > 0 else float("nan")
    if temperature is None:
        t_start = t_peak = float("nan")
    else:
        temp = np.asarray(temperature, dtype=float)
        t_start = float(temp[engagement.start])
        t_peak = float(np.nanmax(temp[engagement.start:b]))
    return EngagementStats(engagement.start_time, t_start, t_peak, slip, energy, peak, mean,
                           friction_power_regime(peak))
