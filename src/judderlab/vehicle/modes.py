"""Natural frequencies of the vehicle driveline, slipping and locked.

The launch network linearised by :func:`judderlab.analysis.linear_modes` (issue 7):

* ``slipping`` - the clutch slides (the engine decoupled from the disc except for the
  friction's damping i F_n r_m^2 mu'(v), which a falling mu makes negative); the first
  mode is the judder mode: disc and gearbox swinging against the vehicle on the
  driveline's compliance (half shafts, prop shaft, disc damper);
* ``locked`` - the clutch stuck, engine and disc one body (the 4-DOF model of Eq. 5.15).

The ``road`` brake slides at launch (Coulomb friction, mu' = 0: no stiffness, no
damping) and the grade torque is constant, so neither enters the linear model.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

__all__ = ["MIN_OSCILLATION_HZ", "DrivelineMode", "driveline_modes", "first_slipping_mode"]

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

    def to_dict(self) -> dict:
        return asdict(self)


def _operating_point(vehicle, law, scenario):
    """(time [s], clutch sliding speed [m/s]) the slipping driveline is linearised at:
    the end of part B (the launch force) and the sliding speed at t = 0."""
    return scenario.pedal.part_b_end, vehicle.mean_radius * scenario.engine.initial_speed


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
        modes = linear_modes(net, clutch_states={"clutch": state, "road": "slipping"},
                             sliding_speed={"clutch": v_op, "road": 1.0}, time=time)
        out += [DrivelineMode(m.frequency_hz, m.damped_frequency_hz, m.damping_ratio, m.growth_rate, phase)
                for m in modes if m.damped_frequency_hz >= MIN_OSCILLATION_HZ]
    return out


def first_slipping_mode(vehicle, law=None, scenario=None) -> DrivelineMode:
    """The lowest oscillating mode of the slipping driveline (the judder mode)."""
    return driveline_modes(vehicle, law, scenario, phases=("slipping",))[0]
