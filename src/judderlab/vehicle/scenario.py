"""Launch scenarios as typed steps: engine torque, pedal release, parking brake.

A :class:`LaunchScenario` is data (frozen dataclasses, SI); :func:`judderlab.vehicle.preset.vehicle_network`
turns it into the signals of the launch network:

* **Engine** - :class:`ConstantTorque` (the thesis's constant input torque T, Eq. 5.10)
  or :class:`IdleController`: a proportional idle-speed governor plus a throttle torque
  over time, T = T_throttle(t) + k (w_idle - w). The governor's speed feedback is exact
  on the engine as a constant torque k w_idle plus a damper k to ground (``engine_governor``).
* **Clutch normal force** - :class:`PedalRelease`: the release bearing travels linearly
  through the three parts of the engagement curve (thesis §3.17, Fig. 30): A torque onset, B the
  launch (about 1/3 of the diaphragm load), held while the car starts, then C to the
  full clamp load. Travel maps to clamp force through the cushion-spring curve
  :func:`cushion_spring_force` (progressive, F = F_clamp (s / s_c)^n).
* **Parking brake** - :class:`ParkingBrake`: holds the car on the grade until released
  (by default when the clutch can hold the car), then the ``road`` brake carries only
  the rolling resistance.

The clutch slips until it sticks (an engine ``stick`` event) and stays locked: the
engine and disc are one body to the end unless the torque exceeds the static capacity.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from judderlab.errors import ModelError
from judderlab.validate import check_number

__all__ = [
    "RPM",
    "ConstantTorque",
    "IdleController",
    "CAMPAIGN_MIN_DURATION",
    "LaunchScenario",
    "ParkingBrake",
    "campaign_scenario",
    "PedalRelease",
    "cushion_spring_force",
    "parse_scenario",
]

from judderlab.units import RPM  # noqa: E402  [rad/s] per rpm, kept importable from here
"""1 rpm in rad/s."""


def cushion_spring_force(travel, clamp_load, exponent=2.0):
    """Clamp force of the cushion (segment) springs over their travel.

    F = F_clamp * clip(s, 0, 1)^n, s the cushion deflection as a fraction of its full
    travel (0.30-1.0 mm, thesis §3.17).

    Parameters
    ----------
    travel : float or array_like
        cushion deflection / full cushion travel. [-]
    clamp_load : float
        diaphragm-spring clamp load reached at full deflection. [N]
    exponent : float
        progression n >= 1 (1: linear springs; the thesis gives the curve only as its
        parts A/B/C, so the shape is an assumption). [-]

    Returns
    -------
    float or ndarray
        clamp force. [N]
    """
    s = np.clip(np.asarray(travel, dtype=float), 0.0, 1.0)
    out = clamp_load * s**exponent
    return float(out) if out.ndim == 0 else out


def _positive(obj, *names, allow_zero=()):
    for n in names:
        check_number(getattr(obj, n), n, positive=n not in allow_zero, nonnegative=n in allow_zero,
                     what="a finite value", field=f"{type(obj).__name__}.{n}")


@dataclass(frozen=True)
class ConstantTorque:
    """Constant engine torque, the thesis's T (Eq. 5.10).

    torque [N*m]; initial_speed: engine speed at t = 0 [rad/s].
    """

    torque: float = 90.0
    initial_speed: float = 2000.0 * RPM

    def __post_init__(self):
        from judderlab.quantity import coerce_fields

        coerce_fields(self, {"torque": "torque", "initial_speed": "angular_velocity"}, prefix="ConstantTorque.")
        _positive(self, "initial_speed")
        if not math.isfinite(self.torque):
            raise ModelError(f"expected a finite torque, got {self.torque!r}", field="ConstantTorque.torque")


@dataclass(frozen=True)
class IdleController:
    """Idle-speed governor plus a throttle torque over time.

    T = T_throttle(t) + gain (idle_speed - w_engine): the throttle torque is the table
    (throttle_times [s], throttle_torques [N*m]), piecewise linear and held outside;
    gain [N*m*s/rad]; idle_speed and initial_speed [rad/s] (initial default: idle).
    """

    idle_speed: float = 800.0 * RPM
    gain: float = 1.5
    throttle_times: tuple = (0.0, 0.3, 1.0)
    throttle_torques: tuple = (10.0, 60.0, 80.0)
    initial_speed: float | None = None

    def __post_init__(self):
        from judderlab.quantity import coerce_fields

        coerce_fields(self, {"idle_speed": "angular_velocity", "gain": "rotational_damping",
                             "initial_speed": "angular_velocity"}, prefix="IdleController.")
        _positive(self, "idle_speed", "gain")
        t = np.asarray(self.throttle_times, dtype=float)
        y = np.asarray(self.throttle_torques, dtype=float)
        if t.ndim != 1 or t.size < 1 or t.shape != y.shape or np.any(np.diff(t) <= 0) or \
                not np.all(np.isfinite(t)) or not np.all(np.isfinite(y)):
            raise ModelError("expected strictly increasing throttle_times and one finite torque per time",
                             field="IdleController.throttle_times")
        object.__setattr__(self, "throttle_times", tuple(float(x) for x in t))
        object.__setattr__(self, "throttle_torques", tuple(float(x) for x in y))
        if self.initial_speed is None:
            object.__setattr__(self, "initial_speed", float(self.idle_speed))
        _positive(self, "initial_speed")


@dataclass(frozen=True)
class PedalRelease:
    """Clutch pedal release through the engagement curve's parts A, B and C (thesis §3.17, Fig. 30).

    Attributes
    ----------
    start : float
        the facings touch (the clutch closes). [s]
    part_a_duration, part_a_level : float
        part A, torque onset: the force reaches part_a_level * clamp load. [s], [-]
    part_b_duration, part_b_level : float
        part B, the launch: the force reaches part_b_level * clamp load (about 1/3 of
        the diaphragm load) and is held. [s], [-]
    part_c_start, part_c_duration : float
        part C: from part_c_start the pedal is let go and the force rises to the full
        clamp load. [s], [s]
    cushion_exponent : float
        progression of the cushion-spring curve (:func:`cushion_spring_force`). [-]
    points_per_part : int
        samples of the curve per part (the force is piecewise linear between them).
    """

    start: float = 0.0
    part_a_duration: float = 0.05
    part_a_level: float = 0.05
    part_b_duration: float = 0.10
    part_b_level: float = 1.0 / 3.0
    part_c_start: float = 3.0
    part_c_duration: float = 0.3
    cushion_exponent: float = 2.0
    points_per_part: int = 8

    def __post_init__(self):
        from judderlab.quantity import coerce_fields

        coerce_fields(self, {"start": "time", "part_a_duration": "time", "part_b_duration": "time", "part_c_start": "time",
                             "part_c_duration": "time"}, prefix="PedalRelease.")
        _positive(self, "part_a_duration", "part_b_duration", "part_c_duration", "cushion_exponent",
                  "part_a_level", "part_b_level")
        _positive(self, "start", allow_zero=("start",))
        if not 0 < self.part_a_level <= self.part_b_level <= 1:
            raise ModelError(f"expected 0 < part_a_level <= part_b_level <= 1, got {self.part_a_level!r}, "
                             f"{self.part_b_level!r}", field="PedalRelease.part_b_level")
        if not self.part_c_start >= self.start + self.part_a_duration + self.part_b_duration:
            raise ModelError("part C starts before part B ends", field="PedalRelease.part_c_start")
        if self.cushion_exponent < 1:
            raise ModelError(f"expected a cushion exponent >= 1, got {self.cushion_exponent!r}",
                             field="PedalRelease.cushion_exponent")

    @property
    def part_b_end(self) -> float:
        """End of the part-B ramp. [s]"""
        return self.start + self.part_a_duration + self.part_b_duration

    def force_table(self, clamp_load: float):
        """(times [s], forces [N]) of the normal force, piecewise linear."""
        return _force_table(self, float(clamp_load))

    def _force_table(self, clamp_load: float):
        n = self.exponent_travel
        s_a, s_b = n(self.part_a_level), n(self.part_b_level)
        k = max(2, int(self.points_per_part))
        t_a = self.start + self.part_a_duration
        parts = [(self.start, t_a, 0.0, s_a), (t_a, self.part_b_end, s_a, s_b),
                 (self.part_c_start, self.part_c_start + self.part_c_duration, s_b, 1.0)]
        times, travel = [], []
        for t0, t1, s0, s1 in parts:
            for j in range(k + 1):
                tj = t0 + (t1 - t0) * j / k
                if times and tj <= times[-1]:
                    continue
                times.append(tj)
                travel.append(s0 + (s1 - s0) * j / k)
        forces = cushion_spring_force(np.asarray(travel), clamp_load, self.cushion_exponent)
        return tuple(times), tuple(float(f) for f in forces)

    def exponent_travel(self, level: float) -> float:
        """Cushion travel fraction at which the force is ``level`` * clamp load. [-]"""
        return level ** (1.0 / self.cushion_exponent)


@functools.lru_cache(maxsize=16)
def _force_table(pedal: PedalRelease, clamp_load: float):
    """:meth:`PedalRelease.force_table`, computed once per pedal and clamp load (a launch
    network reads it for the clutch's normal force and for the parking brake's release)."""
    return pedal._force_table(clamp_load)


@dataclass(frozen=True)
class ParkingBrake:
    """Parking brake that holds the car on the grade until it is released.

    release : float or None
        release time [s]; None: as soon as the clutch torque i F_n r_m mu(v_0) can hold
        the car on the grade (v_0 the sliding speed at t = 0), else at the end of part B.
    duration : float
        the holding force falls to zero over this time. [s]
    hold_factor : float
        holding force / the force the grade needs (> 1 so it really holds). [-]
    """

    release: float | None = None
    duration: float = 0.05
    hold_factor: float = 2.0

    def __post_init__(self):
        from judderlab.quantity import coerce_fields

        coerce_fields(self, {"release": "time", "duration": "time"}, prefix="ParkingBrake.")
        _positive(self, "duration", "hold_factor")
        if self.release is not None:
            _positive(self, "release", allow_zero=("release",))


@dataclass(frozen=True)
class LaunchScenario:
    """A hill start: engine, pedal release, parking brake and the simulated time.

    Attributes
    ----------
    engine : ConstantTorque or IdleController
    pedal : PedalRelease
    parking_brake : ParkingBrake
    t_end : float
        end of the simulation. [s]
    output_interval : float
        spacing of the time series. [s]

    The quantities of the scenario's classes (times, speeds, torques, gains) may also be
    given as unit strings or pint quantities (``LaunchScenario(t_end="3.5 s")``,
    ``ConstantTorque(torque="90 N*m", initial_speed="2000 rpm")``); a plain number is SI
    (a speed in rad/s).
    """

    engine: ConstantTorque | IdleController = field(default_factory=ConstantTorque)
    pedal: PedalRelease = field(default_factory=PedalRelease)
    parking_brake: ParkingBrake = field(default_factory=ParkingBrake)
    t_end: float = 3.5
    output_interval: float = 1e-3

    def __post_init__(self):
        from judderlab.quantity import coerce_fields

        coerce_fields(self, {"t_end": "time", "output_interval": "time"}, prefix="LaunchScenario.")
        _positive(self, "t_end", "output_interval")
        if self.output_interval > self.t_end:
            raise ModelError("output_interval is longer than t_end", field="LaunchScenario.output_interval")

    # --- signals -------------------------------------------------------------------------
    def engine_signals(self):
        """(engine torque signal [N*m], governor damping to ground [N*m*s/rad])."""
        from judderlab.drivetrain.signals import Constant, Sum, Table

        e = self.engine
        if isinstance(e, ConstantTorque):
            return Constant(float(e.torque)), 0.0
        throttle = Table(e.throttle_times, e.throttle_torques)
        return Sum((Constant(e.gain * e.idle_speed), throttle)), float(e.gain)

    def normal_force(self, vehicle):
        """Clutch normal force F_n(t) [N] of ``vehicle`` (a Table signal)."""
        from judderlab.drivetrain.signals import Table

        return Table(*self.pedal.force_table(vehicle.clamp_load))

    def release_time(self, vehicle, law) -> float:
        """When the parking brake lets go. [s]"""
        if self.parking_brake.release is not None:
            return float(self.parking_brake.release)
        v0 = vehicle.mean_radius * self.engine.initial_speed
        mu0 = float(np.asarray(law.mu(v0)))
        times, forces = self.pedal.force_table(vehicle.clamp_load)
        grid = np.linspace(times[0], self.pedal.part_b_end, 400)
        # the normal force's Table on the grid (drivetrain.signals.evaluate's np.interp)
        capacity = vehicle.surfaces * vehicle.mean_radius * mu0 * np.interp(grid, np.asarray(times), np.asarray(forces))
        enough = np.flatnonzero(capacity >= vehicle.hill_holding_torque)
        return float(grid[enough[0]] if enough.size else self.pedal.part_b_end)

    def road_force(self, vehicle, law):
        """Normal force [N] of the ``road`` brake (mu = 1 at radius r_w): rolling
        resistance c_rr m g cos(alpha) plus the parking brake's hold until release."""
        from judderlab.drivetrain.signals import Constant, Table
        from judderlab.units import GRAVITY

        rolling = vehicle.rolling_resistance_force
        need = vehicle.vehicle_mass * GRAVITY * math.sin(vehicle.grade_angle)
        if need <= 0:
            return Constant(rolling)
        hold = self.parking_brake.hold_factor * need
        t_rel = self.release_time(vehicle, law)
        if t_rel <= 0:
            return Table((0.0, self.parking_brake.duration), (rolling + hold, rolling))
        return Table((0.0, t_rel, t_rel + self.parking_brake.duration), (rolling + hold, rolling + hold, rolling))


# --- the [launch] table of a vehicle file ---------------------------------------------------
# key -> (dimension for judderlab.units.to_si, step, field of the step)
_LAUNCH_KEYS = {
    "engine_torque": ("torque", "engine", "torque"),
    "engine_speed": ("angular_velocity", "engine", "initial_speed"),
    "idle_speed": ("angular_velocity", "engine", "idle_speed"),
    "governor_gain": ("rotational_damping", "engine", "gain"),
    "throttle_times": ("time", "engine", "throttle_times"),
    "throttle_torques": ("torque", "engine", "throttle_torques"),
    "pedal_start": ("time", "pedal", "start"),
    "part_a_duration": ("time", "pedal", "part_a_duration"),
    "part_a_level": ("dimensionless", "pedal", "part_a_level"),
    "part_b_duration": ("time", "pedal", "part_b_duration"),
    "part_b_level": ("dimensionless", "pedal", "part_b_level"),
    "part_c_start": ("time", "pedal", "part_c_start"),
    "part_c_duration": ("time", "pedal", "part_c_duration"),
    "cushion_exponent": ("dimensionless", "pedal", "cushion_exponent"),
    "parking_brake_release": ("time", "parking_brake", "release"),
    "t_end": ("time", "scenario", "t_end"),
    "output_interval": ("time", "scenario", "output_interval"),
}
_IDLE_ONLY = {"idle_speed", "governor_gain", "throttle_times", "throttle_torques"}


def parse_scenario(table: dict, *, file=None) -> LaunchScenario:
    """A :class:`LaunchScenario` from the ``[launch]`` table of a vehicle file.

    Keys (all optional; SI numbers or unit strings): ``engine_torque`` and
    ``engine_speed`` (constant torque, the default engine), or ``idle_speed``,
    ``governor_gain``, ``throttle_times``, ``throttle_torques`` (with ``engine_speed`` as
    the initial speed) for an :class:`IdleController`; ``pedal_start``,
    ``part_a_duration``, ``part_a_level``, ``part_b_duration``, ``part_b_level``,
    ``part_c_start``, ``part_c_duration``, ``cushion_exponent``;
    ``parking_brake_release``; ``t_end``, ``output_interval``. Unknown keys and values
    the steps refuse are :class:`ModelError`s naming ``launch.<key>``.
    """
    from judderlab.units import to_si

    unknown = sorted(set(table) - set(_LAUNCH_KEYS))
    if unknown:
        raise ModelError(f"unknown key; expected one of: {', '.join(sorted(_LAUNCH_KEYS))}", file=file,
                         field=f"launch.{unknown[0]}")
    idle = bool(_IDLE_ONLY & set(table))
    if idle and "engine_torque" in table:
        raise ModelError("engine_torque (constant torque) and the idle controller's keys exclude each other",
                         file=file, field="launch.engine_torque")
    parts: dict = {"engine": {}, "pedal": {}, "parking_brake": {}, "scenario": {}}
    for key, raw in table.items():
        dim, step, name = _LAUNCH_KEYS[key]
        where = f"launch.{key}"
        if name in ("throttle_times", "throttle_torques"):
            if not isinstance(raw, list) or not raw:
                raise ModelError("expected a non-empty list", file=file, field=where)
            parts[step][name] = tuple(to_si(x, dim, field=where, file=file) for x in raw)
        else:
            parts[step][name] = to_si(raw, dim, field=where, file=file)
    try:
        engine = IdleController(**parts["engine"]) if idle else ConstantTorque(**parts["engine"])
        pedal = PedalRelease(**parts["pedal"])
        brake = ParkingBrake(**parts["parking_brake"])
        return LaunchScenario(engine=engine, pedal=pedal, parking_brake=brake, **parts["scenario"])
    except ModelError as exc:
        owner = exc.field.split(".")[-1] if exc.field else ""
        key = next((k for k, (_, _, n) in _LAUNCH_KEYS.items() if n == owner), None)
        raise ModelError(exc.message, file=file, field=f"launch.{key}" if key else "launch") from None


CAMPAIGN_MIN_DURATION = 5.0
"""Shortest run of a launch in a vehicle-test campaign [s] (see :func:`campaign_scenario`)."""


def campaign_scenario(scenario: LaunchScenario | None = None) -> LaunchScenario:
    """The scenario run for at least :data:`CAMPAIGN_MIN_DURATION` (5 s; default scenario:
    ``LaunchScenario()``): a slipping after-cooling launch locks up only after ~3.3 s, and
    the recording should show it locked for a while (the default scenario's 3.5 s would not).

    The rule ``vehicle-synth`` runs a campaign's launches by, and the prediction of a
    vehicle test (:mod:`judderlab.vehicle.predict`) with it.
    """
    from dataclasses import replace

    scenario = LaunchScenario() if scenario is None else scenario
    if scenario.t_end < CAMPAIGN_MIN_DURATION:
        return replace(scenario, t_end=max(float(scenario.t_end), CAMPAIGN_MIN_DURATION))
    return scenario
