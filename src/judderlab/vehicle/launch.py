"""Vehicle launch simulation: one launch, many launches as a batch, and their results.

:func:`simulate_launch` glues plant (:class:`~judderlab.vehicle.preset.VehicleParameters`),
protocol (:class:`~judderlab.vehicle.scenario.LaunchScenario`) and solver (the drivetrain
engine's ``reference`` or ``batch`` integrator) and returns a :class:`LaunchResult`:
the time series the thesis plots (Figs. 74-76), lock-up, dissipated energy, specific
friction power, the judder metrics of the slip phase and the Table 2 rating.
:func:`simulate_launches` runs many friction laws / parameter sets in one call on
:func:`judderlab.drivetrain.simulate_batch`.

Definitions (all SI):

* **longitudinal acceleration** a = r_w * dw_vehicle/dt from the torque balance of the
  vehicle node, (tau_half_shafts (or tau_tyre) + tau_road - m g sin(alpha) r_w) / J_vehicle:
  the kinematic acceleration along the road (an accelerometer on the grade also reads
  g sin(alpha) = 1.55 m/s^2 more, which the judder band-pass removes);
* **slip phase** from the moment the car starts to move (the ``road`` brake's
  breakaway, after the parking brake's release) to **lock-up**, the clutch's last
  ``stick`` event (after it the clutch stays stuck to the end); while the driveline
  judders the clutch may stick and break loose several times (stick-slip) before that;
* **rating window** the part of the slip phase the judder is measured on, defined once
  for simulated and measured launches (:func:`judderlab.vehicle.judder_metrics.rating_window`:
  from the car's motion start seen in the acceleration to lock-up - 0.1 s), stated in every
  record (``rating_window_s``, ``judder_window_s``, ``window_rule``);
* **dissipated energy** the clutch's friction work (the engine's energy bookkeeping);
* **specific friction power** q = |tau w_rel| / (i A), A = pi (r_a^2 - r_i^2) one
  facing's area, in W/cm^2; regime from the peak (thesis §3.18, Fig. 31; the same
  convention as :func:`judderlab.identify.points.engagement_stats`);
* **judder metrics** :func:`judderlab.vehicle.judder_metrics.judder_metrics` of the
  acceleration over the rating window, band half an octave each side of the first slipping
  mode (:func:`judderlab.vehicle.modes.first_slipping_mode`); **rating** Table 2 of
  the largest cycle's peak-to-peak (:func:`judderlab.vehicle.rating.judder_rating`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from judderlab.provenance import plain
from judderlab.vehicle.scenario import (
    ConstantTorque,
    IdleController,
    LaunchScenario,
    ParkingBrake,
    PedalRelease,
)

__all__ = [
    "ConstantTorque",
    "IdleController",
    "LaunchCase",
    "LaunchResult",
    "LaunchScenario",
    "ParkingBrake",
    "PedalRelease",
    "launch_ratings",
    "launch_result",
    "prepare_launches",
    "simulate_launch",
    "simulate_launches",
]

SPEED_LIMIT = 1000.0
"""A launch whose speeds pass this stops as ``diverged`` (about 9500 rpm, above any car
engine's rev limit: e.g. the engine flaring when the clutch torque falls below a constant
engine torque). [rad/s]"""

# Result columns of the engine each launch needs.
_OUTPUTS = ("engine.w", "disc.w", "gearbox.w", "vehicle.w", "vehicle.phi", "clutch.tau", "clutch.w_rel",
            "clutch.mode", "clutch.F_n", "clutch.E", "road.tau", "road.E", "E_damper", "W_sources")


@dataclass(frozen=True)
class LaunchCase:
    """One member of a batch of launches: a friction law, optionally another vehicle
    (e.g. ``c180().replace(half_shaft_damping=2.0)``) or scenario, and a label."""

    law: object
    vehicle: object | None = None
    scenario: LaunchScenario | None = None
    label: str = ""


@dataclass
class LaunchResult:
    """Result of one simulated launch.

    Attributes
    ----------
    t : ndarray (n,)
        time. [s]
    series : dict of str -> ndarray (n,)
        ``engine_speed``, ``disc_speed``, ``gearbox_speed``, ``wheel_speed`` [rad/s];
        ``clutch_torque`` (on the disc) [N*m]; ``slip_speed`` engine - disc [rad/s];
        ``sliding_speed`` at r_m [m/s]; ``clutch_mode`` (-1 slipping, 0 stuck, 2 open);
        ``normal_force`` [N]; ``vehicle_speed`` [m/s]; ``acceleration`` [m/s^2];
        ``acceleration_band`` the acceleration band-passed in the judder band [m/s^2]
        (zero outside the slip phase's analysis window); ``friction_power`` [W].
    units : dict of str -> str
    status, message : str
        the engine's status (``ok``, ``diverged``, ``tie-up``, ...) and why.
    events : list of judderlab.drivetrain.result.Event
    vehicle_name, law : str
    motion_start_s : float or None
        the car starts to move (``road`` breakaway). [s]
    first_stick_s, lockup_time_s : float or None
        first and last ``stick`` of the clutch (None: never locked). [s]
    stick_count : int
        clutch ``stick`` events (1 for a clean lock-up; more with stick-slip judder).
    dissipated_energy_J : float
        clutch friction work. [J]
    road_energy_J, damper_loss_J, source_work_J : float
        rolling-resistance and damper losses, work of engine and grade. [J]
    energy_residual : float
        (source work - kinetic - spring - losses) / source work, from the engine's own
        bookkeeping (exact to round-off in the batch kernel). [-]
    peak_specific_power_W_cm2, mean_specific_power_W_cm2 : float
        peak and mean (energy / slip time) friction power per facing area. [W/cm^2]
    power_regime : str
        ``wear``, ``thermal destruction`` or ``fading`` of the peak (Fig. 31).
    mode_hz : float
        first slipping mode the judder band is centred on. [Hz]
    judder : JudderMetrics or None
        None when the run did not finish (``status`` not ``ok``), the car never moved or
        the slip phase is too short to measure.
    rating : JudderRating or None
    metadata : dict
        judderlab version, solver and settings, vehicle and scenario, law.
    """

    t: np.ndarray
    series: dict
    units: dict
    status: str
    message: str
    events: list
    vehicle_name: str
    law: str
    motion_start_s: float | None
    first_stick_s: float | None
    lockup_time_s: float | None
    stick_count: int
    dissipated_energy_J: float
    road_energy_J: float
    damper_loss_J: float
    source_work_J: float
    energy_residual: float
    peak_specific_power_W_cm2: float
    mean_specific_power_W_cm2: float
    power_regime: str
    mode_hz: float
    judder: object | None
    rating: object | None
    label: str = ""
    metadata: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.series[name]

    def to_frame(self):
        """The time series as a pandas DataFrame: ``t_s`` and one column per series, one row
        per sample; ``df.attrs["units"]`` the unit of each column (:attr:`units`). The
        summary of many launches is :func:`judderlab.frame.launches_frame`."""
        import pandas as pd

        frame = pd.DataFrame({"t_s": np.asarray(self.t), **{k: np.asarray(v) for k, v in self.series.items()}})
        frame.attrs["units"] = {"t_s": "s", **{k: self.units.get(k, "") for k in self.series}}
        return frame

    def to_record(self) -> dict:
        """:meth:`to_dict` without the events and metadata, lists as text (``"8-13.5"``): one
        flat row of a summary table (:func:`judderlab.frame.launches_frame`)."""
        row = self.to_dict()
        row.pop("events")
        row.pop("metadata")
        return {k: ("-".join(f"{x:g}" for x in v) if isinstance(v, list) else v) for k, v in row.items()}

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def accel_p2p_ms2(self) -> float | None:
        """Largest cycle peak-to-peak acceleration in the judder band. [m/s^2]"""
        return None if self.judder is None else float(self.judder.p2p_ms2)

    def to_dict(self) -> dict:
        """JSON-ready summary (no time series): the keys of ``judderlab launch --json``."""
        j, r = self.judder, self.rating
        return {
            "label": self.label,
            "vehicle": self.vehicle_name,
            "law": self.law,
            "status": self.status,
            "message": self.message,
            "lockup_time_s": self.lockup_time_s,
            "first_stick_s": self.first_stick_s,
            "motion_start_s": self.motion_start_s,
            "stick_count": self.stick_count,
            "accel_p2p_ms2": self.accel_p2p_ms2,
            "accel_p2p_median_ms2": None if j is None else plain(j.p2p_median_ms2),
            "judder_frequency_hz": None if j is None else plain(j.frequency_hz),
            "judder_band_hz": None if j is None else [float(x) for x in j.band_hz],
            "rating_window_s": None if j is None else [float(x) for x in j.window_s],
            "judder_window_s": None if j is None else [float(x) for x in j.measured_s],
            "window_rule": None if j is None else j.window_rule,
            "judder_cycles": None if j is None else int(j.n_cycles),
            "judder_status": "no slip phase" if j is None else j.status,
            "mode_hz": self.mode_hz,
            "rating_note": None if r is None else r.note,
            "rating_index": None if r is None else r.index,
            "verdict": None if r is None else r.verdict,
            "noticed_by": None if r is None else r.noticed_by,
            "rating_within_table": None if r is None else r.within_table,
            "dissipated_energy_J": self.dissipated_energy_J,
            "road_energy_J": self.road_energy_J,
            "damper_loss_J": self.damper_loss_J,
            "source_work_J": self.source_work_J,
            "energy_residual": self.energy_residual,
            "peak_specific_power_W_cm2": self.peak_specific_power_W_cm2,
            "mean_specific_power_W_cm2": self.mean_specific_power_W_cm2,
            "power_regime": self.power_regime,
            "final_vehicle_speed_m_s": float(self.series["vehicle_speed"][-1]) if len(self.t) else None,
            "events": [{"time": e.time, "component": e.component, "kind": e.kind, "mode": e.mode} for e in self.events],
            "metadata": self.metadata,
        }

    def to_csv_text(self) -> str:
        """The time series as CSV: a metadata comment line, a units comment line, header, rows."""
        names = list(self.series)
        head = "# " + json.dumps({"vehicle": self.vehicle_name, "law": self.law, **self.metadata},
                                 default=str, sort_keys=True)
        units = "# units: " + ",".join(["s"] + [self.units[n] for n in names])
        from judderlab._csvrows import repr_rows

        rows = repr_rows([self.t] + [self.series[n] for n in names])
        return "\n".join([head, units, ",".join(["t"] + names), *rows]) + "\n"

    def plot(self, axes=None):
        """Speeds and acceleration over the launch (thesis Figs. 74-76); matplotlib is
        imported here only. Returns the two axes."""
        from judderlab.vehicle.plots import plot_launch

        return plot_launch(self, axes=axes)


def launch_result(sim, vehicle, law, network, *, mode_hz: float, label: str = "",
                  metadata: dict | None = None) -> LaunchResult:
    """A :class:`LaunchResult` from the engine's result of a launch network.

    Parameters
    ----------
    sim : judderlab.drivetrain.result.SimulationResult
        of ``vehicle_network(vehicle, law, scenario)`` with at least the columns the
        launch needs (``engine.w``, ``disc.w``, ``gearbox.w``, ``vehicle.w``, ``clutch.*``,
        ``road.tau``, ``road.E``, the drive torque of the vehicle node
        (:attr:`~judderlab.vehicle.preset.VehicleParameters.drive_column`), ``E_damper``, ``W_sources``
        and the angles and speeds of every inertia for the energy balance).
    vehicle, law :
        the plant and the clutch friction law it was built with.
    network : judderlab.drivetrain.Network
        the simulated network (its inertias and springs give the stored energy).
    mode_hz : float
        the first slipping mode, the judder band's centre. [Hz]
    """
    from judderlab.friction.materials import describe_law
    from judderlab.identify.points import friction_power_regime
    from judderlab.vehicle.judder_metrics import band_pass, rated_judder_metrics, takeup_time
    from judderlab.vehicle.rating import judder_rating

    c = sim.columns
    t = sim.t
    wheels = "wheels.w" in c
    drive = c[vehicle.drive_column]
    accel = vehicle.wheel_radius * (drive + c["road.tau"] - vehicle.grade_torque) / vehicle.vehicle_node_inertia
    power = np.abs(c["clutch.tau"] * c["clutch.w_rel"])
    series = {
        "engine_speed": c["engine.w"],
        "disc_speed": c["disc.w"],
        "gearbox_speed": c["gearbox.w"],
        "wheel_speed": c["wheels.w"] if wheels else c["vehicle.w"],
        "clutch_torque": c["clutch.tau"],
        "slip_speed": -c["clutch.w_rel"],
        "sliding_speed": vehicle.mean_radius * np.abs(c["clutch.w_rel"]),
        "clutch_mode": c["clutch.mode"],
        "normal_force": c["clutch.F_n"],
        "vehicle_speed": vehicle.wheel_radius * c["vehicle.w"],
        "acceleration": accel,
        "acceleration_band": np.zeros_like(accel),
        "friction_power": power,
    }
    if "tyre_road.w_rel" in c:
        series["tyre_slip_speed"] = vehicle.wheel_radius * c["tyre_road.w_rel"]
    units = {"engine_speed": "rad/s", "disc_speed": "rad/s", "gearbox_speed": "rad/s", "wheel_speed": "rad/s",
             "clutch_torque": "N*m", "slip_speed": "rad/s", "sliding_speed": "m/s", "clutch_mode": "-",
             "normal_force": "N", "vehicle_speed": "m/s", "acceleration": "m/s^2",
             "acceleration_band": "m/s^2", "friction_power": "W", "tyre_slip_speed": "m/s"}

    sticks = [e.time for e in sim.events if e.component == "clutch" and e.kind == "stick"]
    clutch_events = [e for e in sim.events if e.component == "clutch"]
    locked = bool(clutch_events) and clutch_events[-1].kind == "stick"
    lockup = clutch_events[-1].time if locked else None
    moves = [e.time for e in sim.events if e.component == "road" and e.kind == "breakaway"]
    closes = [e.time for e in sim.events if e.component == "clutch" and e.kind == "close"]
    motion = moves[0] if moves else None

    energy = float(c["clutch.E"][-1]) if len(t) else 0.0
    road_energy = float(c["road.E"][-1]) if len(t) else 0.0
    if "tyre_road.E" in c and len(t):  # wheel spin dissipates at the tyre-road contact
        road_energy += float(c["tyre_road.E"][-1])
    damper = float(c["E_damper"][-1]) if len(t) else 0.0
    work = float(c["W_sources"][-1]) if len(t) else 0.0
    stored = _stored_energy(sim, network)
    residual = (work - stored - damper - energy - road_energy) / work if work else math.nan

    area_cm2 = vehicle.surfaces * vehicle.friction_area * 1e4
    peak_q = float(np.max(power)) / area_cm2 if len(t) else 0.0
    slip_start = closes[0] if closes else 0.0
    slip_end = lockup if lockup is not None else (float(t[-1]) if len(t) else 0.0)
    slip_time = slip_end - slip_start
    mean_q = energy / slip_time / area_cm2 if slip_time > 0 else math.nan

    judder = rating = None
    # a run that stopped (diverged, tie-up) is reported by its status, never rated
    if sim.status == "ok" and motion is not None and len(t) >= 8:
        try:  # the rating window: judderlab.vehicle.judder_metrics.rating_window
            judder = rated_judder_metrics(t, accel, takeup_s=takeup_time(t, c["gearbox.w"]), lockup_s=lockup,
                                          mode_hz=mode_hz)
        except ValueError:
            judder = None
        if judder is not None:
            if math.isfinite(judder.p2p_ms2):
                rating = judder_rating(judder.p2p_ms2)
            inside = (t >= judder.window_s[0]) & (t <= judder.window_s[1])
            fs = judder.sample_rate_hz
            series["acceleration_band"] = np.where(
                inside, band_pass(accel, fs, judder.band_hz), 0.0)
    message = sim.message
    engine_kind = ((metadata or {}).get("scenario") or {}).get("engine", {}).get("kind")
    if (sim.status == "diverged" and engine_kind == "ConstantTorque" and len(t)
            and abs(float(series["engine_speed"][-1])) > 0.5 * SPEED_LIMIT):
        message += ("; the engine ran away: with a constant engine torque (the thesis's model) it "
                    "accelerates without bound once the clutch torque falls below it as the slip "
                    "grows (mu' < 0); an idle-speed controller with a throttle map limits the "
                    "engine speed (judderlab launch --engine idle, or idle_speed, throttle_times, "
                    "throttle_torques in the [launch] table, docs/vehicle.md)")
    law_text = describe_law(law)
    meta = {**sim.metadata, **(metadata or {}), "vehicle": vehicle.name, "law": law_text,
            "overall_ratio": vehicle.overall_ratio}
    return LaunchResult(
        t=t, series=series, units=units, status=sim.status, message=message, events=list(sim.events),
        vehicle_name=vehicle.name, law=law_text, motion_start_s=motion,
        first_stick_s=sticks[0] if sticks else None, lockup_time_s=lockup, stick_count=len(sticks),
        dissipated_energy_J=energy, road_energy_J=road_energy, damper_loss_J=damper, source_work_J=work,
        energy_residual=float(residual), peak_specific_power_W_cm2=peak_q, mean_specific_power_W_cm2=mean_q,
        power_regime=friction_power_regime(peak_q), mode_hz=float(mode_hz), judder=judder, rating=rating,
        label=label, metadata=meta)


def _stored_energy(sim, network) -> float:
    """Change of kinetic and spring energy over the run, from the network's components. [J]"""
    if not len(sim.t):
        return math.nan
    from judderlab.drivetrain.components import Inertia, SpringDamper

    c = sim.columns
    total = 0.0
    for comp in network.components:
        if isinstance(comp, Inertia) and f"{comp.name}.w" in c:
            w = c[f"{comp.name}.w"]
            total += 0.5 * comp.J * (w[-1] ** 2 - w[0] ** 2)
        elif isinstance(comp, SpringDamper) and f"{comp.a}.phi" in c and f"{comp.b}.phi" in c:
            twist = c[f"{comp.b}.phi"] - c[f"{comp.a}.phi"] - comp.phi_rel0
            total += 0.5 * comp.stiffness * (twist[-1] ** 2 - twist[0] ** 2)
    return total


def _mode_hz(vehicle, law, scenario, network=None) -> float:
    """The judder band's centre: the first oscillating mode of the slipping driveline,
    :func:`judderlab.vehicle.modes.first_slipping_mode`'s ``frequency_hz`` computed the same
    way (one linearisation of the launch network; ``network`` = ``vehicle_network(vehicle,
    law, scenario)`` when the caller has it) without the mode's equivalent disc damping,
    which the band does not need (a root search of about 14 more eigenproblems). [Hz]"""
    from judderlab.analysis import linear_modes
    from judderlab.vehicle.modes import MIN_OSCILLATION_HZ, _operating_point, launch_clutch_states
    from judderlab.vehicle.preset import vehicle_network

    net = vehicle_network(vehicle, law, scenario) if network is None else network
    time, v_op = _operating_point(vehicle, law, scenario)
    modes = linear_modes(net, clutch_states=launch_clutch_states(net, "slipping"),
                         sliding_speed={"clutch": v_op, "road": 1.0}, time=time)
    kept = [m for m in modes if m.damped_frequency_hz >= MIN_OSCILLATION_HZ]
    return float(kept[0].frequency_hz)


def _step(dt):
    """A kernel step given as a number [s], a unit string or a pint quantity, as seconds."""
    if dt is None:
        return None
    from judderlab.quantity import as_si

    return as_si(dt, "time", "dt")


def simulate_launch(vehicle, law, scenario: LaunchScenario | None = None, *,
                    solver: Literal["batch", "reference"] = "batch", dt: float | None = None,
                    label: str = "") -> LaunchResult:
    """Simulate one launch of ``vehicle`` with clutch friction ``law``.

    Parameters
    ----------
    vehicle : VehicleParameters
    law : FrictionLaw
        mu(v), v the sliding speed at the mean radius [m/s].
    scenario : LaunchScenario, optional
        default ``LaunchScenario()``: constant engine torque 90 N*m from 2000 rpm, pedal
        to 1/3 of the clamp load in 0.15 s, parking brake released when the clutch can
        hold the car, 3.5 s at 1 ms.
    solver : "batch" or "reference"
        the fixed-step RK4 kernel (default) or the adaptive DOP853 reference with every
        mode switch located.
    dt : float, str or pint quantity, optional
        kernel step: a plain number in s or with its unit (``"0.5 ms"``) (batch solver;
        default min(1 ms, output interval, stable step)).

    Returns
    -------
    LaunchResult
        a run that diverges is reported by its ``status``, the series stop there.
    """
    from judderlab.drivetrain import simulate
    from judderlab.vehicle.preset import vehicle_network

    dt = _step(dt)
    scenario = LaunchScenario() if scenario is None else scenario
    net = vehicle_network(vehicle, law, scenario)
    sim = simulate(net, t_end=scenario.t_end, output_interval=scenario.output_interval, solver=solver, dt=dt,
                   speed_limit=SPEED_LIMIT)
    return launch_result(sim, vehicle, law, net, mode_hz=_mode_hz(vehicle, law, scenario, net), label=label,
                         metadata={"scenario": _scenario_meta(scenario)})


def simulate_launches(vehicle, cases: Sequence, scenario: LaunchScenario | None = None, *,
                      dt: float | None = None, progress=None) -> list[LaunchResult]:
    """Simulate many launches as batches on :func:`judderlab.drivetrain.simulate_batch`.

    Parameters
    ----------
    vehicle : VehicleParameters
        the default vehicle of the cases.
    cases : sequence of LaunchCase or friction laws
        a bare law is ``LaunchCase(law)``. Cases whose networks share a topology (the
        same law kind, tyre model and engine model) run as one batch.
    scenario : LaunchScenario, optional
        the default scenario of the cases; all cases must share t_end and output interval.
    dt : float, str or pint quantity, optional
        kernel step: a plain number in s or with its unit (``"0.5 ms"``).
    progress : callable(done, total), optional

    Returns
    -------
    list of LaunchResult, in the order of ``cases``.
    """
    dt = _step(dt)
    scenario = LaunchScenario() if scenario is None else scenario
    items = [c if isinstance(c, LaunchCase) else LaunchCase(c) for c in cases]
    out: list = [None] * len(items)
    for members, batch, resolved in _launch_batches(vehicle, items, scenario, dt, progress):
        for j, k in enumerate(members):
            veh, sc, net = resolved[k]
            out[k] = launch_result(batch[j], veh, items[k].law, net, mode_hz=_mode_hz(veh, items[k].law, sc, net),
                                   label=items[k].label or f"case{k + 1}",
                                   metadata={"scenario": _scenario_meta(sc)})
    return out


def prepare_launches(vehicle, cases: Sequence, scenario: LaunchScenario | None = None) -> list:
    """The set-up of :func:`launch_ratings` (each case's vehicle, scenario and launch
    network), to build ahead of the engine: pass the list as ``prepared=`` with the same
    arguments (``launch-mc`` builds the next chunk's networks while the engine runs one)."""
    scenario = LaunchScenario() if scenario is None else scenario
    items = [c if isinstance(c, LaunchCase) else LaunchCase(c) for c in cases]
    return _resolve(vehicle, items, scenario)


def _prepare_ratings(vehicle, cases: Sequence, scenario: LaunchScenario | None = None, *,
                     dt: float | None = None, varied: tuple | None = None) -> _LaunchPlan:
    """All the set-up of :func:`launch_ratings` (:func:`prepare_launches`, and the batches
    compiled, their steps chosen and every launch's mode computed), to build ahead of the
    engine: pass it as ``prepared=`` with the same arguments (``launch-mc``). ``varied``:
    the vehicle fields in which the cases' vehicles differ from the first's (a Monte Carlo
    chunk's scattered parameters): the chunk set up as arrays (:func:`_plan_columns`)
    where that serves, the same numbers."""
    scenario = LaunchScenario() if scenario is None else scenario
    items = [c if isinstance(c, LaunchCase) else LaunchCase(c) for c in cases]
    if varied is not None:
        plan = _plan_columns(vehicle, items, scenario, dt, tuple(varied))
        if plan is not None:
            return plan
    return _plan(vehicle, items, scenario, dt, rating=True)


def launch_ratings(vehicle, cases: Sequence, scenario: LaunchScenario | None = None, *,
                   dt: float | None = None, progress=None, prepared: list | None = None,
                   run_members: int | None = None) -> dict:
    """The ratings of :func:`simulate_launches` as columns, without a LaunchResult per launch.

    The same batches on the engine, rated across the batch rather than launch by launch:
    the engine records only the three columns the rating reads (the vehicle node's drive
    torque, ``road.tau``, ``gearbox.w``) and no energies; the judder band's centre of every
    launch comes from one batched eigenproblem (:func:`_modes_hz`, the same bits as
    :func:`_mode_hz`); the rating window, band-pass and peak-to-peak of every launch from one
    compiled pass over the block of accelerations (:mod:`judderlab.vehicle._rating_kernel`).
    Statuses, rating windows and rules equal those of the LaunchResults to the bit; the
    amplitudes to about 1e-13 relative (the band-pass designed and run in closed form;
    tested to 1e-10, so a Table 2 note could differ only for an amplitude that close to a
    band edge).

    ``prepared``: :func:`prepare_launches` of the same vehicle, cases and scenario (or
    ``_prepare_ratings``' whole set-up of them, as ``launch-mc`` builds it ahead).
    ``run_members``: launches of the whole run these cases are a chunk of (the engine's
    choice of kernel weighs the run's work: ``simulate_batch``'s ``run_members``).

    Returns
    -------
    dict of ndarray, one entry per case
        ``amplitude_ms2`` (the rating's peak-to-peak, NaN when not rated) [m/s^2],
        ``status`` (engine status), ``rating_window_start_s``, ``rating_window_end_s``
        (NaN without judder metrics) [s], ``window_rule`` ("" without).
    """
    scenario = LaunchScenario() if scenario is None else scenario
    items = [c if isinstance(c, LaunchCase) else LaunchCase(c) for c in cases]
    plan = prepared if isinstance(prepared, _LaunchPlan) else None
    if plan is not None and (not plan.rating or plan.dt != dt or len(plan.resolved) != len(items)):
        plan, prepared = None, plan.resolved  # set up otherwise: set up again from its networks
        if len(prepared) == len(items):  # (built here where a plan of columns holds none)
            prepared = [_resolved_network(r, c.law) for r, c in zip(prepared, items)]
    if plan is None:
        plan = _plan(vehicle, items, scenario, dt, rating=True, resolved=prepared)
    # one topology's batch run and rated at a time (its engine columns freed before the next)
    return _rate_runs(plan, items, _run_plan(plan, progress=progress, run_members=run_members))


def _run_plan(plan: _LaunchPlan, progress=None, run_members=None, cancel=None, pool=None):
    """(member indices, BatchResult) per topology of a :class:`_LaunchPlan`: the engine's runs,
    one after the other as they are iterated (``launch-mc`` runs a chunk's on another
    thread while the chunk before is rated). ``cancel``, ``pool``: see
    :func:`judderlab.drivetrain.simulate.run_setup`."""
    from judderlab.drivetrain.simulate import run_setup

    for members, setup in plan.groups:
        # a batch smaller than the kernel's default chunk (512) split over the cores: every core
        # runs (the members are stepped independently: the same numbers whatever the split), in
        # whole tiles where the generated kernel runs (the kernel chosen here, as run_setup would)
        kernel = _kernel_of(setup, run_members)
        yield members, run_setup(setup, progress=progress, speed_limit=SPEED_LIMIT, kernel=kernel,
                                 chunk_size=_kernel_chunk(len(members), tiles=kernel == "generated"),
                                 run_members=run_members, cancel=cancel, pool=pool)


def _kernel_of(setup, run_members=None) -> str:
    """"generic" or "generated": the kernel ``run_setup`` runs ``setup`` on (its choice:
    ``$JUDDERLAB_KERNEL``, the topology, the run's work; a ModelError for an unknown
    kernel), made once so that the chunk split can follow it."""
    from judderlab.drivetrain._kernel import for_registered_laws
    from judderlab.drivetrain.simulate import _setup_kernel

    return "generic" if _setup_kernel(setup, None, run_members) is for_registered_laws()._jl_run else "generated"


def _rate_runs(plan: _LaunchPlan, items, runs) -> dict:
    """:func:`launch_ratings`' columns from the engine's ``runs`` of the plan's batches
    ((member indices, BatchResult) per topology, :func:`_run_plan`)."""
    from judderlab.vehicle import judder_metrics as jm
    from judderlab.vehicle._rating_kernel import rate_rows

    n = len(items)
    amp = np.full(n, np.nan)
    window = np.full((n, 2), np.nan)
    status = np.full(n, "", dtype="U32")
    rule = np.full(n, "", dtype=object)
    rules = {code: jm.window_rule(moved=code in (0, 1), locked=code in (0, 2)) for code in range(4)}
    resolved = plan.resolved
    for members, batch in runs:
        idx = np.asarray(members)
        vehicles = [resolved[k][0] for k in members]
        accel = _batch_accel(batch, vehicles, plan.varied)
        st = np.array(batch.status, dtype="U32")
        status[idx] = st
        eligible = (st == "ok") & (np.asarray(batch.n_valid) >= 8)
        moved, lockup = _moved_and_lockup(batch.events)
        eligible &= moved  # the car never moved: not rated (launch_result's condition)
        mode = np.full(len(members), np.nan)
        if plan.modes is not None:
            mode[eligible] = plan.modes[idx[eligible]]
        elif eligible.any():
            chosen = [members[j] for j in np.flatnonzero(eligible)]
            mode[eligible] = _modes_hz([_resolved_network(resolved[k], items[k].law) for k in chosen],
                                       [items[k].law for k in chosen])
        a_out, s_out, e_out = np.empty(len(members)), np.empty(len(members)), np.empty(len(members))
        r_out = np.empty(len(members), dtype=np.int64)
        rate_rows(np.ascontiguousarray(batch.t), accel, _batch_column(batch, "gearbox.w"),
                  np.asarray(batch.n_valid, dtype=np.int64), eligible, lockup, mode, jm.RATING_REST_SPEED,
                  jm.RATING_REST_S, jm.RATING_MOTION_ACCEL, jm.RATING_LOCKUP_MARGIN_S, 1.0, 2.0,
                  a_out, s_out, e_out, r_out)
        amp[idx] = a_out
        window[idx, 0], window[idx, 1] = s_out, e_out
        rule[idx] = [rules.get(int(c), "") for c in r_out]
    return {"amplitude_ms2": amp, "status": status, "rating_window_start_s": window[:, 0],
            "rating_window_end_s": window[:, 1], "window_rule": rule.astype(str)}


def _raw_spec(batch, name):
    """(the raw row of column ``name`` among the batch's recorded rows, its scale) as
    :meth:`~judderlab.drivetrain.result.BatchResult.column` finds them; None when the batch
    is not a BatchResult of raw chunks (then its ``column``)."""
    from judderlab.drivetrain.result import _column_spec

    chunks, recorded, compiled = (getattr(batch, f, None) for f in ("chunks", "recorded", "compiled"))
    if chunks is None or recorded is None or compiled is None:  # pragma: no cover (another result)
        return None
    spec = next((s for s in _column_spec(compiled) if s[0] == name), None)
    where = np.flatnonzero(np.asarray(recorded) == spec[2]) if spec is not None else np.empty(0)
    if spec is None or where.size == 0 or any(np.ndim(raw) != 3 for _, raw in chunks):
        return None
    return int(where[0]), spec[3]


def _batch_column(batch, name) -> np.ndarray:
    """``batch.column(name)``, the same array, copied out of the engine's chunks by a compiled
    loop in their memory order (:func:`judderlab.vehicle._rating_kernel.raw_rows`) and
    scaled as ``column`` scales it."""
    from judderlab.vehicle._rating_kernel import raw_rows

    found = _raw_spec(batch, name)
    if found is None:
        return batch.column(name)
    row, scale = found
    out = np.empty((len(batch), batch.t.size))
    for first, raw in batch.chunks:
        raw_rows(raw, row, first, out)
    if scale is not None:  # BatchResult.column's scaling
        key, k = scale
        factor = batch.floats[key][k]
        if key == "cl_rm":
            np.abs(out, out=out)
        if not np.all(factor == 1.0):
            out *= factor[:, None]
    return out


def _batch_accel(batch, vehicles, varied=None) -> np.ndarray:
    """The longitudinal acceleration of every member, a = r_w (drive + road - grade) / J
    (launch_result's expression element by element, :func:`judderlab.vehicle._rating_kernel.accel_rows`),
    read from the engine's chunks (``accel_raw``) where both torques are recorded as they are,
    else from the batch's columns. ``varied``: the fields in which the vehicles may differ
    from the first (:class:`~judderlab.vehicle._columns._VehicleColumns`: their properties
    evaluated once over the members, the same numbers), None: any. [m/s^2]"""
    from judderlab.vehicle._rating_kernel import accel_raw, accel_rows

    if varied is None:
        radius = np.array([v.wheel_radius for v in vehicles], dtype=float)
        grade = np.array([v.grade_torque for v in vehicles], dtype=float)
        inertia = np.array([v.vehicle_node_inertia for v in vehicles], dtype=float)
    else:
        from judderlab.vehicle._columns import _VehicleColumns

        columns = _VehicleColumns(vehicles, varied)
        radius, grade, inertia = (columns.evaluate(lambda v, f=f: getattr(v, f))
                                  for f in ("wheel_radius", "grade_torque", "vehicle_node_inertia"))
    drive, road = _raw_spec(batch, vehicles[0].drive_column), _raw_spec(batch, "road.tau")
    if drive is None or road is None or drive[1] is not None or road[1] is not None:
        accel = batch.column(vehicles[0].drive_column)
        accel_rows(accel, batch.column("road.tau"), radius, grade, inertia, accel)
        return accel
    accel = np.empty((len(batch), batch.t.size))
    for first, raw in batch.chunks:
        accel_raw(raw, drive[0], road[0], first, radius, grade, inertia, accel)
    return accel


def _moved_and_lockup(events) -> tuple:
    """(whether the ``road`` brake broke away, the time of the clutch's last event when it is
    a ``stick``, else NaN) of every member of a batch's
    :class:`~judderlab.drivetrain.result.EventLog`: launch_result's motion start and lock-up,
    read from the log's arrays for the whole batch at once (the same times: an Event's time
    is the array's value); member by member from its Event lists for another log."""
    from judderlab.drivetrain.layout import EVENT_CODES

    B = len(events)
    moved = np.zeros(B, dtype=bool)
    lockup = np.full(B, np.nan)
    arrays, count, names = (getattr(events, f, None) for f in ("_arrays", "_count", "_names"))
    if arrays is None or count is None or names is None:  # pragma: no cover (another log)
        for j, log in enumerate(events):
            moved[j] = any(e.component == "road" and e.kind == "breakaway" for e in log)
            clutch = [e for e in log if e.component == "clutch"]
            if clutch and clutch[-1].kind == "stick":
                lockup[j] = clutch[-1].time
        return moved, lockup
    time, comp, kind, _ = arrays
    width = int(count.max(initial=0))
    time, comp, kind = time[:, :width], comp[:, :width], kind[:, :width]
    stored = np.arange(width)[None, :] < count[:, None]
    if "road" in names:
        moved = np.any(stored & (comp == names.index("road")) & (kind == EVENT_CODES["breakaway"]), axis=1)
    if "clutch" in names and width:
        mine = stored & (comp == names.index("clutch"))
        last = width - 1 - np.argmax(mine[:, ::-1], axis=1)  # the last clutch event, where there is one
        rows = np.arange(B)
        stuck = mine.any(axis=1) & (kind[rows, last] == EVENT_CODES["stick"])
        lockup[stuck] = time[rows[stuck], last[stuck]]
    return moved, lockup


def _structure(net, memo: dict | None = None) -> tuple:
    """What the launch networks of one batch share: every component's kind, name and
    connections, its signals' kinds and table lengths and its friction law's kind
    (the compiled topology follows from these; ``simulate_batch`` checks it again).
    ``memo``: id(component) -> its part, for networks sharing component objects (the
    caller keeps the components alive while it uses the memo)."""
    from judderlab.drivetrain.signals import Product, Sum, Table

    def shape(sig):
        if isinstance(sig, (Sum, Product)):
            return (type(sig).__name__, tuple(shape(s) for s in sig.terms))
        return (type(sig).__name__, len(sig.times)) if isinstance(sig, Table) else type(sig).__name__

    out = []
    for c in net.components:
        item = None if memo is None else memo.get(id(c))
        if item is None:
            ends, signals, friction = _STRUCTURE_FIELDS.get(type(c)) or _structure_fields(c)
            item = [type(c).__name__, c.name, *[getattr(c, f) if f else None for f in ends]]
            for f in signals:
                sig = getattr(c, f)
                item.append((Table.__name__, len(sig.times)) if type(sig) is Table else shape(sig))
            if friction:
                law = c.friction
                item.append((type(law).__name__, getattr(law, "kind", "")))
            item = tuple(item)
            if memo is not None:
                memo[id(c)] = item
        out.append(item)
    return tuple(out)


_STRUCTURE_FIELDS: dict = {}  # component class -> its fields _structure reads


def _structure_fields(c) -> tuple:
    """(the connection fields a, b, node, each "" where the class has none; the signal fields;
    whether it has a friction law) of ``c``'s class (dataclasses: every object of a class has
    the same fields)."""
    from dataclasses import fields, is_dataclass

    def answer(has):
        return (tuple(f if has(f) else "" for f in ("a", "b", "node")),
                tuple(f for f in ("torque", "speed", "normal_force") if has(f)), has("friction"))

    def on_object(f):
        return hasattr(c, f)

    if not is_dataclass(c):  # pragma: no cover (every drivetrain component is a dataclass)
        return answer(on_object)
    names = {f.name for f in fields(c)}
    if any(on_object(f) != (f in names) for f in ("a", "b", "node", "torque", "speed", "normal_force", "friction")):
        return answer(on_object)  # pragma: no cover (a property besides the fields: this object's answer)
    got = _STRUCTURE_FIELDS[type(c)] = answer(names.__contains__)  # the fields alone: the class's answer
    return got


def _modes_hz(resolved, laws) -> np.ndarray:
    """:func:`_mode_hz` of many launches as one batched eigenproblem, to the bit. [Hz]

    ``resolved``: (vehicle, scenario, network) per launch, ``laws`` their clutch laws.
    The linear model of :func:`judderlab.analysis.linearize` (the clutch slipping at the
    launch's operating point, ``road`` sliding, ``tyre_road`` stuck) is assembled with
    the same operations for every launch of one structure (the components, their
    connections and gear ratios of the first launch), its state matrices stacked and
    their eigenvalues taken by one ``numpy.linalg.eig`` call (LAPACK's ``geev`` on each
    matrix, as the per-launch call); a launch of another structure is linearised alone.
    """
    from judderlab.analysis.linear import linearize
    from judderlab.drivetrain.components import Gear
    from judderlab.vehicle.modes import _operating_point, launch_clutch_states

    B = len(resolved)
    out = np.full(B, np.nan)
    if not B:
        return out
    veh0, sc0, net0 = resolved[0]
    time0, v0 = _operating_point(veh0, laws[0], sc0)
    states = launch_clutch_states(net0, "slipping")
    model = linearize(net0, clutch_states=states, sliding_speed={"clutch": v0, "road": 1.0}, time=time0)

    parts: dict = {}  # id(component) -> its part of the key (variants share components)

    def part(c):
        p = parts.get(id(c))
        if p is None:
            p = parts[id(c)] = (type(c).__name__, c.name, getattr(c, "a", None), getattr(c, "b", None),
                                getattr(c, "node", None), c.ratio if isinstance(c, Gear) else None)
        return p

    def key(net):
        return tuple(part(c) for c in net.components)

    ref = key(net0)
    same = [b for b in range(B) if key(resolved[b][2]) == ref]
    for b in sorted(set(range(B)) - set(same)):
        veh, sc, net = resolved[b]
        out[b] = _mode_hz(veh, laws[b], sc, net)
    if not same:
        return out

    nets = [resolved[b][2] for b in same]

    def value(i, attr):
        return np.array([getattr(net.components[i], attr) for net in nets])

    clutch_lists = [net.clutches for net in nets]

    def slope(p, name):  # the slipping clutch p's i F_n r_m^2 dmu/dv at each launch's operating point
        fac_slope = np.empty(len(same))
        for row, b in enumerate(same):
            veh, sc, _ = resolved[b]
            c = clutch_lists[row][p]
            time, v_op = _operating_point(veh, laws[b], sc)
            v = v_op if name == "clutch" else 1.0
            fac = c.surfaces * max(_signal_value(c.normal_force, time), 0.0) * c.mean_radius**2
            fac_slope[row] = fac * float(np.asarray(c.friction.dmu_dv(v)))
        return fac_slope

    out[same] = _first_modes(net0, model, len(same), value, slope)
    return out


def _first_modes(net0, model, m, value, slope) -> np.ndarray:
    """The first slipping mode [Hz] of m launches of ``net0``'s structure (``model``: its
    :func:`judderlab.analysis.linearize` at a launch's operating point, for the layout)
    from their values: ``value(i, attr)`` component i's ``attr`` at each launch (m,),
    ``slope(p, name)`` the slipping clutch p's i F_n r_m^2 dmu/dv (m,). The state matrices
    stacked, their eigenvalues by one ``numpy.linalg.eig`` (see :func:`_modes_hz`)."""
    from judderlab.analysis.linear import coupling_vector
    from judderlab.drivetrain.components import GROUND, Damper, Inertia, SpringDamper
    from judderlab.vehicle.modes import MIN_OSCILLATION_HZ

    node_map, n = model.node_map, model.n_dof

    def vector(a, b):
        return coupling_vector(node_map, n, a, b)

    M = np.zeros((m, n))
    K = np.zeros((m, n, n))
    C = np.zeros((m, n, n))
    comps0 = net0.components
    for i, comp in enumerate(comps0):
        if isinstance(comp, Inertia):
            j, r = node_map[comp.name]
            if j >= 0:
                M[:, j] += value(i, "J") * r * r
    if np.any(M <= 0):
        raise ValueError("a degree of freedom without inertia")  # linearize refuses it for the first already
    for i, comp in enumerate(comps0):
        if isinstance(comp, SpringDamper):
            g = vector(comp.a, comp.b)
            G = np.outer(g, g)
            K += value(i, "stiffness")[:, None, None] * G
            C += value(i, "damping")[:, None, None] * G
        elif isinstance(comp, Damper):
            g = vector(GROUND, comp.node)
            C += value(i, "damping")[:, None, None] * np.outer(g, g)
    slipping = [c.name for c in net0.clutches if model.clutch_states[c.name] == "slipping"]
    positions = {c.name: p for p, c in enumerate(net0.clutches)}
    for name in slipping:
        p = positions[name]
        g = vector(net0.clutches[p].a, net0.clutches[p].b)
        G = np.outer(g, g)
        C += slope(p, name)[:, None, None] * G
    minv = np.zeros((m, n, n))
    minv[:, np.arange(n), np.arange(n)] = 1.0 / M
    A = np.zeros((m, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -minv @ K
    A[:, n:, n:] = -minv @ C
    # the eigenvalues alone (LAPACK's dgeev without eigenvectors: the same balancing, Hessenberg
    # reduction and QR iterations on the same active blocks, so the eigenvalues of
    # analysis.linear.modes_of's eig to the bit, in the same order; about 45 % less CPU)
    lam = np.linalg.eigvals(A)
    # |lambda| as Python's abs(complex) takes it (libm hypot; numpy's complex abs rounds otherwise)
    mag = np.hypot(lam.real, lam.imag)
    tol = 1e-6 * np.maximum(mag.max(axis=1), 1.0)[:, None]  # analysis.linear._rigid_tol
    real = np.abs(lam.imag) <= 1e-12 * mag
    lam = np.where(real, lam.real + 0j, lam)
    mag = np.hypot(lam.real, lam.imag)
    keep = ~((mag <= tol) | (lam.imag < -tol * 1e-3)) & (np.abs(lam.imag) / (2 * math.pi) >= MIN_OSCILLATION_HZ)
    freq = np.where(keep, mag / (2 * math.pi), np.inf)
    first = freq.min(axis=1)
    return np.where(np.isfinite(first), first, np.nan)


def _modes_columns(net0, vehicles, laws, scenario, columns, varied=None) -> np.ndarray:
    """:func:`_modes_hz` of the launches of a chunk set up as columns
    (:func:`judderlab.vehicle.preset.vehicle_network_columns`, ``net0`` launch 0's
    network): the same linearisation, values and eigenproblem, to the bit, the values
    read from the columns (the others ``net0``'s). ``varied``: the vehicle fields in which
    the vehicles may differ (as for the columns; None: any), for the operating points.

    Every launch's slipping clutches' i F_n r_m^2 dmu/dv at once: the operating time is
    the same for every launch, so a normal force that is net0's signal is evaluated once,
    a column's table by :func:`judderlab.vehicle._columns._interp_rows` (``np.interp``'s
    arithmetic over the launches), the slopes of linear laws read from the laws
    (:func:`judderlab.vehicle._columns._laws_dmu_dv`); the same numbers as launch by launch."""
    from judderlab.analysis.linear import linearize
    from judderlab.vehicle.modes import _operating_point, _operating_speed, _operating_time, launch_clutch_states
    from judderlab.vehicle._columns import _interp_rows, _laws_dmu_dv, _VehicleColumns

    m = len(vehicles)
    time0, v0 = _operating_point(vehicles[0], laws[0], scenario)
    model = linearize(net0, clutch_states=launch_clutch_states(net0, "slipping"),
                      sliding_speed={"clutch": v0, "road": 1.0}, time=time0)
    comps0 = net0.components

    def value(i, attr):
        given = columns.get(comps0[i].name, {}).get(attr)
        return np.array([getattr(comps0[i], attr)] * m if given is None else given)

    clutches0 = net0.clutches
    time = _operating_time(scenario)
    if varied is None:
        speeds = np.array([_operating_speed(v, scenario) for v in vehicles], dtype=float)
    else:
        speeds = _VehicleColumns(vehicles, varied).evaluate(lambda v: _operating_speed(v, scenario))

    def slope(p, name):
        c = clutches0[p]
        force = columns.get(name, {}).get("normal_force")
        own = name == "clutch" and "friction" in columns.get(name, {})  # each launch's law, else net0's
        if force is None:
            f = np.full(m, _signal_value(c.normal_force, time))
        elif force[0] == "table":
            f = _interp_rows(time, force[1], force[2])[:, 0]
        else:
            f = np.array(force[1], dtype=float)
        # c.surfaces * max(f, 0.0) * c.mean_radius**2, max as Python's (f unless 0.0 > f)
        fac = c.surfaces * np.where(0.0 > f, 0.0, f) * c.mean_radius**2
        if own:
            dmu = _laws_dmu_dv(laws, speeds)
        elif name == "clutch":
            dmu = _laws_dmu_dv([c.friction] * m, speeds)
        else:  # a law and speed the launches share: its slope once (the same call, the same number)
            dmu = float(np.asarray(c.friction.dmu_dv(1.0)))
        return fac * dmu

    return _first_modes(net0, model, m, value, slope)


def _signal_value(sig, time: float) -> float:
    """``float(drivetrain.signals.evaluate(sig, time))``, its Table and Constant without
    the slope evaluate also computes (the same np.interp, the same number)."""
    from judderlab.drivetrain.signals import Constant, Table, evaluate

    if isinstance(sig, Table):
        return float(np.interp(np.atleast_1d(np.asarray(time, dtype=float)), np.asarray(sig.times),
                               np.asarray(sig.values))[0])
    if isinstance(sig, Constant):
        return float(sig.value)
    return float(evaluate(sig, time))


def _resolve(vehicle, items, scenario) -> list:
    """(vehicle, scenario, launch network) of every case.

    A case whose scenario is the previous whole-built case's and whose vehicle and law of
    the same kind differ from that case's only in values a variant rebuilds
    (:func:`judderlab.vehicle.preset.vehicle_network_variant`: the law, clamp load, damping,
    mass) gets that network with only the components built again that depend on them (the
    launches of a Monte Carlo chunk); the first variant of each base is compared with the
    network built whole (equal component by component, else every case is built whole)."""
    from judderlab.errors import ModelError
    from judderlab.vehicle.preset import vehicle_network, vehicle_network_variant

    if not items:
        raise ModelError("no launch to simulate", field="cases")
    resolved = []
    base = None  # (vehicle, law, scenario, network, variants checked)
    for k, case in enumerate(items):
        veh = case.vehicle or vehicle
        sc = case.scenario or scenario
        if (sc.t_end, sc.output_interval) != (scenario.t_end, scenario.output_interval):
            raise ModelError("all launches of a batch share t_end and output_interval",
                             field=f"cases.{k}.scenario")
        net = None
        if base is not None and base[2] is sc and type(base[1]) is type(case.law) and base[4] is not False:
            net = vehicle_network_variant(base[3], base[0], base[1], veh, case.law, sc)
            if net is not None and base[4] is None:
                whole = vehicle_network(veh, case.law, sc)
                ok = whole.components == net.components
                base = (*base[:4], ok)
                net = net if ok else whole
        if net is None:
            net = vehicle_network(veh, case.law, sc)
            base = (veh, case.law, sc, net, None if base is None else base[4])
        resolved.append((veh, sc, net))
    return resolved


@dataclass
class _LaunchPlan:
    """The launches of :func:`simulate_launches` or :func:`launch_ratings` set up for the
    engine, everything before the kernel runs (built ahead by ``launch-mc`` on another thread
    while the engine runs the chunk before): ``resolved`` (vehicle, scenario, network) per
    case, ``groups`` (member indices, :class:`~judderlab.drivetrain.simulate.BatchSetup`)
    per topology, ``modes`` the first slipping mode of every case for the rating (:func:`_modes_hz`;
    None: not computed ahead, then computed after the runs for the rated launches only),
    ``rating`` whether the batches record only the rating's columns, ``varied`` the vehicle
    fields in which the cases' vehicles may differ from the first's (:func:`_plan_columns`'
    statement; None: any)."""

    resolved: list
    groups: list
    modes: np.ndarray | None
    rating: bool
    dt: float | None
    varied: tuple | None = None


def _plan(vehicle, items, scenario, dt, rating=False, resolved=None) -> _LaunchPlan:
    """:class:`_LaunchPlan` of the cases (``rating``: the engine records only the columns
    :func:`launch_ratings` reads, no energies, and the modes are computed ahead;
    ``resolved``: :func:`_resolve`'s list when built already)."""
    from judderlab.drivetrain.simulate import batch_setup
    from judderlab.errors import ModelError

    if resolved is None:
        resolved = _resolve(vehicle, items, scenario)
    elif len(resolved) != len(items):
        raise ModelError(f"{len(resolved)} prepared launches for {len(items)} cases", field="prepared")
    groups: dict = {}
    memo: dict = {}  # the networks (and so their components) are alive while it is used
    for k, (_, _, net) in enumerate(resolved):
        groups.setdefault(_structure(net, memo), []).append(k)
    plans = []
    for members in groups.values():
        nets = [resolved[k][2] for k in members]
        veh0 = resolved[members[0]][0]
        if rating:
            outputs, energy = sorted({veh0.drive_column, "road.tau", "gearbox.w"}), False
        else:
            outputs, energy = _batch_outputs(nets[0], veh0), True
        plans.append((members, batch_setup(nets, t_end=scenario.t_end, output_interval=scenario.output_interval,
                                           dt=dt, outputs=outputs, energy=energy)))
    modes = None
    if rating:
        from judderlab.errors import JudderlabError

        try:  # every case's mode (the same bits as the rated ones' alone: one eigenproblem each)
            modes = _modes_hz(resolved, [c.law for c in items])
        except (JudderlabError, ValueError, ArithmeticError, np.linalg.LinAlgError):
            modes = None  # a launch that is not rated may have no slipping mode: the rated ones' after the runs
    return _LaunchPlan(resolved=resolved, groups=plans, modes=modes, rating=rating, dt=dt)


def _plan_columns(vehicle, items, scenario, dt, varied) -> _LaunchPlan | None:
    """:func:`_plan` with ``rating`` of the launches of a Monte Carlo chunk, set up as arrays:
    launch 0's network built whole and every launch's values as columns
    (:func:`judderlab.vehicle.preset.vehicle_network_columns`) compiled into one batch
    (:func:`judderlab.drivetrain.network.compile_columns`), its modes from the same columns
    (:func:`_modes_columns`), no network per launch. The same floats and modes as
    :func:`_plan`'s, to the bit; checked for launch 0 against its network compiled and for
    the last launch against its network built and compiled whole (else None, as when the
    columns do not serve: set up launch by launch then).

    ``varied``: the vehicle fields in which the cases' vehicles may differ from the first's
    (see ``vehicle_network_columns``); the cases share ``scenario`` and their laws' class.
    The plan's ``resolved`` holds (vehicle, scenario, None) for every launch but the first
    (:func:`_resolved_network` builds a network when one is needed)."""
    from judderlab.drivetrain.network import compile_network
    from judderlab.drivetrain.simulate import _check_laws, _check_times, _check_work, _compiled_setup
    from judderlab.errors import JudderlabError, ModelError
    from judderlab.vehicle.preset import vehicle_network, vehicle_network_columns

    if not items:
        raise ModelError("no launch to simulate", field="cases")
    if any(c.scenario is not None and c.scenario is not scenario for c in items):
        return None
    vehicles = [c.vehicle or vehicle for c in items]
    laws = [c.law for c in items]
    B = len(items)
    net0 = vehicle_network(vehicles[0], laws[0], scenario)
    columns = vehicle_network_columns(net0, vehicles, laws, scenario, varied)
    if columns is None:
        return None
    from judderlab.drivetrain.network import compile_columns

    outputs = sorted({vehicles[0].drive_column, "road.tau", "gearbox.w"})
    t_end, interval = scenario.t_end, scenario.output_interval
    _check_times(t_end, interval)
    _check_work(net0, None, t_end=t_end, output_interval=interval, dt=dt, max_work=None, members=B,
                columns=len(outputs))
    _check_laws(net0)  # the members' clutch laws: the first's class, kernel code and parameter count
    c0 = compile_network(net0)
    compiled, floats, _ = compile_columns(net0, columns, B, compiled=c0)

    def same(b, cb):
        return all(floats[k][..., b].tobytes() == v.tobytes() for k, v in cb.floats.items())

    if not same(0, c0):
        return None
    if B > 1:
        last = compile_network(vehicle_network(vehicles[-1], laws[-1], scenario))
        if last.topology_key() != c0.topology_key() or not same(B - 1, last):
            return None
    setup = _compiled_setup(compiled, floats, B, t_end=t_end, output_interval=interval, dt=dt, outputs=outputs,
                            energy=False, max_work=None)
    try:  # every case's mode, as _plan computes them ahead
        modes = _modes_columns(net0, vehicles, laws, scenario, columns, varied)
    except (JudderlabError, ValueError, ArithmeticError, np.linalg.LinAlgError):
        modes = None
    resolved = [(vehicles[0], scenario, net0)] + [(v, scenario, None) for v in vehicles[1:]]
    return _LaunchPlan(resolved=resolved, groups=[(list(range(B)), setup)], modes=modes, rating=True, dt=dt,
                       varied=tuple(varied))


def _resolved_network(entry, law) -> tuple:
    """(vehicle, scenario, network) of a plan's ``resolved`` entry, its network built when the
    plan holds none (:func:`_plan_columns`)."""
    veh, sc, net = entry
    if net is None:
        from judderlab.vehicle.preset import vehicle_network

        net = vehicle_network(veh, law, sc)
    return veh, sc, net


def _launch_batches(vehicle, items, scenario, dt, progress, rating=False, resolved=None, run_members=None):
    """(member indices, BatchResult, resolved (vehicle, scenario, network) per case) per
    topology, the launches of :func:`simulate_launches` (``rating``, ``resolved``: see
    :func:`_plan`)."""
    plan = _plan(vehicle, items, scenario, dt, rating=rating, resolved=resolved)
    for members, batch in _run_plan(plan, progress=progress, run_members=run_members):
        yield members, batch, plan.resolved


def _kernel_chunk(members: int, default: int = 512, tiles: bool = True) -> int:
    """Members per kernel call: the engine's default, or fewer so that a small batch still
    gives every core a share; with ``tiles`` (the generated kernel runs) a share of whole
    tiles of the generated kernel (16 members stepped together,
    :data:`judderlab.drivetrain._topology.TILE`) where the batch has a tile per core: 100
    launches on two cores as 64 + 36 (4 + 3 tiles) rather than 50 + 50 (4 + 4 tiles, 14
    lanes of the last ones idle). The generic kernel steps member by member: an even split
    (64 + 36 would keep one core 28 % longer). The members are stepped independently: the
    same numbers whatever the split."""
    from judderlab._cores import cores as _cores
    from judderlab.drivetrain._topology import TILE

    cores = _cores()
    share = -(-members // cores)
    if tiles and members >= TILE * cores:
        share = -(-share // TILE) * TILE
    return max(1, min(default, share))


def _scenario_meta(scenario) -> dict:
    """The scenario as plain data for run records."""
    from dataclasses import asdict

    out = asdict(scenario)
    out["engine"]["kind"] = type(scenario.engine).__name__
    return out


def _batch_outputs(net, vehicle) -> list:
    """The columns :func:`launch_result` needs from a batch of launch networks like ``net``
    (of ``vehicle``'s wheel end), sorted: the fixed ones, the vehicle node's drive torque
    and every inertia's angle and speed (for the energy balance)."""
    from judderlab.drivetrain.components import Inertia

    inertias = [c.name for c in net.components if isinstance(c, Inertia)]
    outputs = list(_OUTPUTS) + [vehicle.drive_column]
    if vehicle.tyre_road_contact:
        outputs += ["tyre_road.mode", "tyre_road.w_rel", "tyre_road.E"]
    outputs += [f"{n}.phi" for n in inertias] + [f"{n}.w" for n in inertias]
    return sorted(set(outputs))
