"""One call from record arrays to per-engagement points and statistics."""

from __future__ import annotations

from dataclasses import dataclass

from judderlab.identify.points import engagement_stats, mu_points
from judderlab.identify.segment import Segmentation, segment_engagements

__all__ = ["RecordAnalysis", "analyse_record"]


@dataclass(frozen=True)
class RecordAnalysis:
    """Segmentation, mu(v) points and statistics of a record, one entry per engagement.

    Attributes
    ----------
    segmentation : Segmentation  engagements and the incomplete ones with reasons.
    points : tuple of MuPoints  aligned with ``segmentation.engagements``.
    stats : tuple of EngagementStats  aligned with ``segmentation.engagements``.
    mean_radius : float  r_m used. [m]
    """

    segmentation: Segmentation
    points: tuple
    stats: tuple
    mean_radius: float


def analyse_record(time, motor_speed, disc_speed, torque, *, normal_force, outer_radius: float,
                   inner_radius: float, surfaces: int = 2, temperature=None, min_force_fraction: float = 0.95,
                   ramp_duration: float = 0.3, torque_threshold: float | None = None,
                   sync_tolerance: float | None = None) -> RecordAnalysis:
    """Segment a record and compute each engagement's mu(v) points and statistics.

    Parameters
    ----------
    time, motor_speed, disc_speed, torque : array_like (n,)
        [s], [rad/s], [rad/s], [N*m]
    normal_force : float or array_like (n,)
        clamp load, recorded or nominal. [N]
    outer_radius, inner_radius : float
        facing radii; r_m from Eq. (3.14). [m]
    surfaces : int  friction surfaces i. [-]
    temperature : array_like (n,), optional  pressure-plate temperature. [degC]
    min_force_fraction, ramp_duration :
        ramp-in exclusion, see :func:`~judderlab.identify.mu_points`. [-], [s]
    torque_threshold, sync_tolerance :
        see :func:`~judderlab.identify.segment_engagements`. [N*m], [rad/s]
    """
    from judderlab.drivetrain import mean_radius_uniform_wear

    r_m = float(mean_radius_uniform_wear(outer_radius, inner_radius))
    seg = segment_engagements(time, motor_speed, disc_speed, torque, torque_threshold=torque_threshold,
                              sync_tolerance=sync_tolerance)
    points = tuple(mu_points(time, motor_speed, disc_speed, torque, normal_force, e, mean_radius=r_m,
                             surfaces=surfaces, min_force_fraction=min_force_fraction,
                             ramp_duration=ramp_duration, sync_tolerance=seg.sync_tolerance) for e in seg)
    stats = tuple(engagement_stats(time, motor_speed, disc_speed, torque, temperature, e,
                                   outer_radius=outer_radius, inner_radius=inner_radius, surfaces=surfaces)
                  for e in seg)
    return RecordAnalysis(seg, points, stats, r_m)
