"""Friction identification from wear-dynamometer records (digest §6).

Plain arrays in: time [s], motor speed [rad/s], disc speed [rad/s], torque [N*m],
normal force [N] (scalar or array), temperature [degC]. The file readers of
:mod:`judderlab.io` produce these arrays.

Steps: :func:`segment_engagements` (closing to synchronisation, incomplete ones reported
with a reason), :func:`mu_points` (v, mu of the slipping part), :func:`engagement_stats`
(temperatures, slip time, energy, specific friction power and its regime), the fits
``fit_<law>_lstsq`` returning ``(params, report)``, :func:`select_model` (linear vs
polynomial, F-test) and :func:`fit_condition` (pooled fit and mean of per-engagement fits);
:func:`analyse_record` runs segmentation, points and statistics in one call.
"""

from judderlab.identify.condition import ConditionFit, fit_condition  # noqa: F401
from judderlab.identify.fit import (  # noqa: F401
    FitReport,
    ModelChoice,
    fit_linear_lstsq,
    fit_polynomial_lstsq,
    fit_stribeck_lstsq,
    select_model,
)
from judderlab.identify.points import (  # noqa: F401
    EngagementStats,
    MuPoints,
    engagement_stats,
    friction_power_regime,
    mu_points,
)
from judderlab.identify.record import RecordAnalysis, analyse_record  # noqa: F401
from judderlab.identify.segment import Engagement, IncompleteEngagement, Segmentation, segment_engagements  # noqa: F401
