"""Natural frequencies of the vehicle driveline, slipping and locked.

The launch network linearised by :func:`judderlab.analysis.linear_modes`:

* ``slipping`` - the clutch slides (the engine decoupled from the disc except for the
  friction's damping i F_n r_m^2 mu'(v), which a falling mu makes negative); the first
  mode is the judder mode: disc and gearbox swinging against the vehicle on the
  driveline's compliance (half shafts, prop shaft, disc damper);
* ``locked`` - the clutch stuck, engine and disc one body (the 4-DOF model of Eq. 5.15).

The ``road`` brake slides at launch (Coulomb friction, mu' = 0: no stiffness, no
damping) and the grade torque is constant, so neither enters the linear model.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

__all__ = ["MIN_OSCILLATION_HZ", "DrivelineMode", "driveline_modes", "first_slipping_mode",
           "launch_clutch_states"]

MIN_OSCILLATION_HZ = 0.5
"""Modes whose damped frequency is below this are left out: the rigid-body rotation and,
while slipping, the non-oscillating drift of the engine speed against the driveline
(a real eigenvalue, positive when mu falls with the sliding speed). [Hz]"""


@dataclass(frozen=True)
class DrivelineMode:
    """One mode of the launch driveline.

    frequency_hz : undamped natural frequency [Hz]; damped_frequency_hz [Hz];
    damping_ratio [-] (< 0: the mode grows); phase : ``slipping`` or ``locked``;
    growth_rate_per_s : Re(lambda) [1/s].
    """

    frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    growth_rate_per_s: float
    phase: str
    equivalent_disc_damping_Nms: float | None = None

    def to_dict(self) -> dict:
        return asdict(self)


def _operating_point(vehicle, law, scenario):
    """(time [s], clutch sliding speed [m/s]) the slipping driveline is linearised at:
    the end of part B (the launch force) and the sliding speed at t = 0."""
    return _operating_time(scenario), _operating_speed(vehicle, scenario)


def _operating_time(scenario) -> float:
    """The time of :func:`_operating_point` (the same for every vehicle and law). [s]"""
    return scenario.pedal.part_b_end


def _operating_speed(vehicle, scenario):
    """The clutch sliding speed of :func:`_operating_point` (of the vehicle, not its law). [m/s]"""
    return vehicle.mean_radius * scenario.engine.initial_speed


def launch_clutch_states(network, clutch: str = "slipping") -> dict:
    """The clutch states a launch network is linearised with: the ``clutch`` as given, the
    ``road`` brake sliding (the car rolls; Coulomb rolling resistance adds no damping)
    and the tyres gripping (``tyre_road`` stuck), for the contacts the network has."""
    names = {c.name for c in network.clutches}
    states = {"clutch": clutch, "road": "slipping", "tyre_road": "stuck"}
    return {k: v for k, v in states.items() if k in names}


def driveline_modes(vehicle, law=None, scenario=None, *, phases=("slipping", "locked")) -> list[DrivelineMode]:
    """Modes of the launch driveline of ``vehicle`` (rigid-body modes excluded).

    Parameters
    ----------
    vehicle : VehicleParameters
    law : FrictionLaw, optional
        clutch friction; it sets the slipping clutch's damping (default: Coulomb
        mu = 0.43, no gradient, so the slipping modes carry only the driveline's own
        damping). [-]
    scenario : LaunchScenario, optional
        the normal force is taken at the end of part B, the sliding speed at t = 0.
    phases : sequence of ``slipping`` / ``locked``

    Returns
    -------
    list of DrivelineMode
        the oscillating modes (damped frequency >= ``MIN_OSCILLATION_HZ``), by phase
        (as given), then frequency.
    """
    from judderlab.analysis import linear_modes
    from judderlab.friction.laws import LinearFriction
    from judderlab.vehicle.preset import vehicle_network
    from judderlab.vehicle.scenario import LaunchScenario

    law = LinearFriction(0.43) if law is None else law
    scenario = LaunchScenario() if scenario is None else scenario
    net = vehicle_network(vehicle, law, scenario)
    time, v_op = _operating_point(vehicle, law, scenario)
    out = []
    for phase in phases:
        state = {"slipping": "slipping", "locked": "stuck"}[phase]
        modes = linear_modes(net, clutch_states=launch_clutch_states(net, state),
                             sliding_speed={"clutch": v_op, "road": 1.0}, time=time)
        kept = [DrivelineMode(m.frequency_hz, m.damped_frequency_hz, m.damping_ratio, m.growth_rate, phase)
                for m in modes if m.damped_frequency_hz >= MIN_OSCILLATION_HZ]
        if phase == "slipping" and kept:
            kept[0] = replace(kept[0], equivalent_disc_damping_Nms=equivalent_disc_damping(vehicle, scenario))
        out += kept
    return out


def equivalent_disc_damping(vehicle, scenario=None) -> float | None:
    """The judder mode's damping expressed at the disc. [N*m*s/rad]

    The damper a slipping clutch with a falling mu would have to remove to make the
    judder mode (the first oscillating mode of the slipping driveline) grow:
    c_eq = -i F_n r_m^2 mu'_crit, mu'_crit the gradient at which that mode's growth rate
    crosses zero in the launch network linearised as :func:`driveline_modes` does
    (Coulomb friction mu = 0.43 at the operating point). It compares directly with the
    bench R factor (R = -i F_n r_m^2 mu' for a linear law, thesis Eq. 5.8) and with the
    0.05-0.10 N*m*s/rad of vehicle drivelines (thesis §4.5, after Albers): a material
    whose R exceeds c_eq judders in this car. Unlike
    :func:`judderlab.analysis.critical_slope`, which follows whichever oscillating mode
    loses stability first, this follows the judder mode only. None when no gradient with
    |mu'| <= 100 s/m makes it grow.
    """
    from judderlab._brent import brentq

    from judderlab.analysis.linear import linearize, modes_of
    from judderlab.friction.laws import LinearFriction
    from judderlab.vehicle.preset import vehicle_network
    from judderlab.vehicle.scenario import LaunchScenario

    scenario = LaunchScenario() if scenario is None else scenario
    law = LinearFriction(0.43)
    net = vehicle_network(vehicle, law, scenario)
    time, v_op = _operating_point(vehicle, law, scenario)
    model = linearize(net, clutch_states=launch_clutch_states(net), sliding_speed={"clutch": v_op, "road": 1.0},
                      time=time)
    factor = model.clutch_factor["clutch"]
    f_judder = None

    def growth(slope):
        nonlocal f_judder
        modes = [m for m in modes_of(model, model.damping_with_slope({"clutch": slope}))
                 if m.damped_frequency_hz >= MIN_OSCILLATION_HZ]
        if f_judder is None:
            f_judder = modes[0].frequency_hz
        # follow the judder mode by frequency (a falling mu hardly moves it)
        return min(modes, key=lambda m: abs(m.frequency_hz - f_judder)).growth_rate

    g0 = growth(0.0)
    if g0 >= 0:
        return 0.0
    lo, hi = 0.0, -1e-4
    while growth(hi) < 0:
        lo, hi = hi, 2 * hi
        if hi < -100.0:
            return None
    return float(-factor * brentq(growth, hi, lo, xtol=1e-12, rtol=1e-10))


def first_slipping_mode(vehicle, law=None, scenario=None) -> DrivelineMode:
    """The lowest oscillating mode of the slipping driveline (the judder mode), with its
    ``equivalent_disc_damping_Nms``."""
    return driveline_modes(vehicle, law, scenario, phases=("slipping",))[0]
