"""The virtual judder bench (thesis §4.5, §5.1-5.4 and ch. 6).

The ZF Sachs judder bench takes more than 30 days per facing; the thesis replaces it by
a simulation fed with the friction law mu(v) measured on a wear dynamometer. Here the
bench is a preset network on the drivetrain engine (motor -> clutch -> disc on a torsion
bar, eddy-current brake), one engagement is a protocol of typed steps (ramp, slip, open,
ring-down), the damping is measured in the coupled and free windows (log decrement,
Eq. 5.7, and a least-squares damped-sinusoid fit), the machine damping is escalated
0.033 -> 0.363 N*m*s/rad while the bar diverges, and the R factor
R = -(C_coupled - C_free) (Eq. 5.8) is compared with its linearised prediction
R_lin = -i F_n r_m^2 dmu/dv(v_op) and with the 0.10 N*m*s/rad threshold.

Example::

    from judderlab.bench import run_bench, cases_from_materials
    from judderlab.friction.materials import shipped_materials
    result = run_bench(cases_from_materials(shipped_materials()))
    for rec in result.to_records():
        print(rec["material"], rec["condition"], rec["R_Nms"], rec["verdict"])

The names are imported from their modules on first use (the programme's path needs few
of them: the bench's results, traces and plots stay unimported), except the R factor's,
whose module shares the name of its function ``r_factor``.
"""

from __future__ import annotations

from judderlab._lazy import lazy_names
from judderlab.bench.r_factor import (  # noqa: F401  (eager: the module and the function are both r_factor)
    R_THRESHOLD,
    VEHICLE_DAMPING_RANGE,
    r_factor,
    r_factor_linearised,
    verdict,
)

_NAMES = {
    **dict.fromkeys(("DampingEstimate", "DampingEstimates", "damping_log_decrement", "damping_log_decrement_batch",
                     "damping_sinusoid_fit", "damping_sinusoid_fit_batch"), "damping"),
    **dict.fromkeys(("DampingEscalation", "choose_levels", "engagement_diverged"), "escalation"),
    **dict.fromkeys(("RPM", "BenchParameters", "bench_network", "clutch_damping_factor", "equilibrium_angle",
                     "natural_frequency", "operating_sliding_speed"), "preset"),
    **dict.fromkeys(("DEFAULT_SPEEDS_RPM", "PROGRAMME_SPEEDS_RPM", "BenchCase", "cases_from_materials", "run_bench"),
                    "run"),
    **dict.fromkeys(("EngagementProtocol", "Open", "Ramp", "RingDown", "Slip", "Windows"), "protocol"),
    **dict.fromkeys(("BenchResult", "CaseResult", "EngagementTrace", "LevelOutcome"), "result"),
}

__all__ = [  # noqa: F822 (resolved lazily by __getattr__)
    "bench_network", "BenchCase", "BenchParameters", "BenchResult", "CaseResult",
    "cases_from_materials", "choose_levels", "clutch_damping_factor", "damping_log_decrement",
    "damping_log_decrement_batch", "damping_sinusoid_fit", "damping_sinusoid_fit_batch",
    "DampingEscalation", "DampingEstimate", "DampingEstimates", "DEFAULT_SPEEDS_RPM",
    "engagement_diverged", "EngagementProtocol", "EngagementTrace", "equilibrium_angle",
    "LevelOutcome", "natural_frequency", "Open", "operating_sliding_speed", "PROGRAMME_SPEEDS_RPM",
    "r_factor", "r_factor_linearised", "R_THRESHOLD", "Ramp", "RingDown", "RPM", "run_bench",
    "Slip", "VEHICLE_DAMPING_RANGE", "verdict", "Windows",
]

__getattr__, __dir__ = lazy_names(__name__, _NAMES, __all__)
