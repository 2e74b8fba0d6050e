"""Friction identification from wear-dynamometer records (thesis §5.3).

Plain arrays in: time [s], motor speed [rad/s], disc speed [rad/s], torque [N*m],
normal force [N] (scalar or array), temperature [degC]. The file readers of
:mod:`judderlab.io` produce these arrays.

Steps: :func:`segment_engagements` (closing to synchronisation, incomplete ones reported
with a reason), :func:`mu_points` (v, mu of the slipping part), :func:`engagement_stats`
(temperatures, slip time, energy, specific friction power and its regime), the fits
``fit_<law>_lstsq`` returning ``(params, report)``, :func:`select_model` (linear vs
polynomial, F-test) and :func:`fit_condition` (pooled fit and mean of per-engagement fits);
:func:`analyse_record` runs segmentation, points and statistics in one call;
:func:`group_engagements` groups engagements into conditions (label, temperature band,
after cooling) and :func:`bootstrap_condition` gives the pooled law of a condition with
95 % intervals over engagements and the judder flags. :mod:`judderlab.identify.pipeline`
runs a whole identification (records to material file), as ``judderlab identify`` does:
:func:`identify_records`, the synthetic records to test it on
(:func:`synthesize_material_record`) and the mu(v) points, law and intervals per condition
(:func:`condition_curves`), drawn by :func:`plot_condition` / :func:`plot_conditions`.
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
from judderlab.identify.grouping import Grouping, condition_metadata, engagement_labels, group_engagements  # noqa: F401
from judderlab.identify.record import RecordAnalysis, analyse_record  # noqa: F401
from judderlab.identify.segment import Engagement, IncompleteEngagement, Segmentation, segment_engagements  # noqa: F401
from judderlab.identify.uncertainty import (  # noqa: F401
    BENCH_OPERATING_SPEED,
    CJME_GRADIENT_LIMIT,
    ConditionUncertainty,
    bootstrap_condition,
)
from judderlab.identify.pipeline import (  # noqa: F401
    IdentifyOptions,
    IdentifyResult,
    condition_curves,
    identify_records,
    synthesize_material_record,
)
from judderlab.identify.plots import ConditionCurve, plot_condition, plot_conditions  # noqa: F401

__all__ = [
    "analyse_record", "BENCH_OPERATING_SPEED", "bootstrap_condition", "CJME_GRADIENT_LIMIT",
    "condition_curves", "ConditionCurve", "condition_metadata", "ConditionFit", "ConditionUncertainty",
    "Engagement", "engagement_labels",
    "engagement_stats", "EngagementStats", "fit_condition", "fit_linear_lstsq",
    "fit_polynomial_lstsq", "fit_stribeck_lstsq", "FitReport", "friction_power_regime",
    "group_engagements", "Grouping", "identify_records", "IdentifyOptions", "IdentifyResult",
    "IncompleteEngagement",
    "ModelChoice", "mu_points", "MuPoints", "plot_condition", "plot_conditions",
    "RecordAnalysis", "segment_engagements", "Segmentation", "select_model", "synthesize_material_record",
]
