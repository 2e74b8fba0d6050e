"""Vehicle launches of the c180-thesis-sim preset: the thesis's two simulated cases,
modes, lock-up, energy; and the energy balance of the calibrated c180 with its tyre-road
contact.

Thesis ch. 7: mu = 0.43 + 0.013 v gives no judder (Fig. 74), mu = 0.43 - 0.0015 v strong
judder of about 5.0 m/s^2 (Figs. 75/76). The c180-thesis-sim preset's half-shaft damping
was chosen so that the second case judders at about that amplitude (docs/vehicle.md);
the first case's verdict, the frequency, lock-up and the energy balance are predictions.
These checks are on c180-thesis-sim because they reproduce the thesis's *simulation*;
the calibrated c180 (tyres, adhesion limit, damping fitted to the car of ch. 8) is
checked against the car in test_vehicle_car_tests.py.
"""

import numpy as np
import pytest

from judderlab.friction.laws import LinearFriction
from judderlab.vehicle import c180_thesis_sim
from judderlab.vehicle.launch import (
    LaunchCase,
    LaunchScenario,
    simulate_launch,
    simulate_launches,
)
from judderlab.vehicle.modes import first_slipping_mode

RISING = LinearFriction(0.43, 0.013)
FALLING = LinearFriction(0.43, -0.0015)


@pytest.fixture(scope="module")
def launches():
    rising, falling = simulate_launches(c180_thesis_sim(), [RISING, FALLING])
    return {"rising": rising, "falling": falling}


def test_rising_mu_is_acceptable(launches):
    r = launches["rising"]
    assert r.ok and r.lockup_time_s is not None
    assert r.rating.verdict == "acceptable"
    assert r.accel_p2p_ms2 < 1.0  # Table 2 note <= 2: at most an expert user notices


def test_falling_mu_judders_at_about_5_ms2(launches):
    r = launches["falling"]
    assert r.ok and r.lockup_time_s is not None
    assert r.rating.verdict == "not acceptable"
    # "about 5.0 m/s^2" is read off the thesis's Fig. 76; +-30 % covers reading a
    # figure by eye and the one-parameter calibration of the damping
    assert 3.5 <= r.accel_p2p_ms2 <= 6.5
    assert r.accel_p2p_ms2 > 10 * launches["rising"].accel_p2p_ms2


def test_modal_frequency_matches_the_time_response(launches):
    for r, law in ((launches["falling"], FALLING), (launches["rising"], RISING)):
        mode = first_slipping_mode(c180_thesis_sim(), law)
        # the criterion: 5 %; the zero-crossing frequency of a growing judder
        # oscillation differs from the linear mode only by the slow drift of the operating
        # point (normal force, sliding speed) and by stick-slip near lock-up
        assert r.judder.frequency_hz == pytest.approx(mode.frequency_hz, rel=0.05)
        # the rising law locks up after 0.77 s of slip: its rating window (motion start to
        # lock-up - 0.1 s, judder_metrics.rating_window) less 2 periods at each end leaves
        # 0.29 s, 3 periods: 2 full cycles between upward zero crossings
        assert r.judder.n_cycles >= 2


def test_locked_mode_matches_the_ring_down_after_lockup(launches):
    """After lock-up the lock-up shock rings in the locked driveline's first mode (the
    car's shuffle, engine joined to the disc): its zero-crossing frequency against the
    linear model's locked mode, within the same 5 %."""
    from judderlab.vehicle.modes import driveline_modes

    r = launches["rising"]
    t, a = r.t, r["acceleration"]
    after = t > r.lockup_time_s + 0.2  # past the shock itself
    x = a[after] - np.polyval(np.polyfit(t[after], a[after], 1), t[after])
    tt = t[after]
    i = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    crossings = tt[i] - x[i] * (tt[i + 1] - tt[i]) / (x[i + 1] - x[i])
    assert crossings.size >= 5
    f_time = (crossings.size - 1) / (crossings[-1] - crossings[0])
    locked = next(m for m in driveline_modes(c180_thesis_sim(), RISING) if m.phase == "locked")
    assert f_time == pytest.approx(locked.frequency_hz, rel=0.05)


def test_lockup_is_clean_without_judder(launches):
    r = launches["rising"]
    assert r.stick_count == 1
    after = r.t > r.lockup_time_s + 1e-9
    assert np.all(r["clutch_mode"][after] == 0)
    assert np.max(np.abs(r["slip_speed"][after])) < 1e-9  # stuck: no residual slip


def test_stick_slip_is_physical_not_numerical(launches):
    """With judder the clutch sticks and breaks loose once per judder cycle before
    lock-up. The reference integrator, which locates every switch by root finding and
    cannot chatter, sees exactly the same sequence of events at the same times; numerical
    chatter in the kernel would add switches one step apart."""
    r = launches["falling"]
    ev = [e for e in r.events if e.component == "clutch" and e.kind in ("stick", "breakaway")]
    # about two switches per judder period over the stick-slip phase (the reference also
    # shows one extra short stick as the oscillation dies into lock-up: +4 allows it)
    span = ev[-1].time - ev[0].time
    assert len(ev) <= 2 * span * r.judder.frequency_hz + 4
    ref = simulate_launch(c180_thesis_sim(), FALLING, LaunchScenario(t_end=2.7), solver="reference")
    ev_ref = [e for e in ref.events if e.component == "clutch" and e.kind in ("stick", "breakaway")]
    assert [e.kind for e in ev_ref] == [e.kind for e in ev]
    # the batch kernel switches at step ends: each event within one step (1 ms), plus
    # the drift a step's timing error leaves in the later oscillation (2 ms in all)
    np.testing.assert_allclose([e.time for e in ev], [e.time for e in ev_ref], atol=2e-3)
    assert r.accel_p2p_ms2 == pytest.approx(ref.accel_p2p_ms2, rel=0.02)


def _trapezoid(y, t):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


@pytest.mark.parametrize("preset", ["c180-thesis-sim", "c180"])
@pytest.mark.parametrize("law", [RISING, FALLING], ids=["rising", "falling"])
def test_energy_balance_closes(launches, law, preset):
    """Engine work = change of kinetic and spring energy + clutch, road, tyre-road and
    damper losses + work against the grade, every term computed here from the time series
    of the launch network (trapezoidal rule), independently of the engine's bookkeeping.
    On the c180 the rising law spins the wheels at take-up (the clutch torque at 2000 rpm
    of slip, mu = 0.66, passes the adhesion limit), so the tyre-road loss is exercised."""
    from judderlab.drivetrain import simulate
    from judderlab.drivetrain.components import Damper, Inertia, SpringDamper
    from judderlab.vehicle.preset import vehicle_network, vehicle_preset

    v = vehicle_preset(preset)
    net = vehicle_network(v, law)
    sc = LaunchScenario()
    res = simulate(net, t_end=sc.t_end, output_interval=sc.output_interval, solver="batch")
    t, c = res.t, res.columns
    engine_work = _trapezoid(sc.engine.torque * c["engine.w"], t)
    grade_work = _trapezoid(v.grade_torque * c["vehicle.w"], t)
    clutch_loss = _trapezoid(np.abs(c["clutch.tau"] * c["clutch.w_rel"]), t)
    road_loss = _trapezoid(np.abs(c["road.tau"] * c["vehicle.w"]), t)
    if "tyre_road.tau" in c:
        road_loss += _trapezoid(np.abs(c["tyre_road.tau"] * c["tyre_road.w_rel"]), t)
    stored = damper_loss = 0.0
    for comp in net.components:
        if isinstance(comp, Inertia):
            w = c[f"{comp.name}.w"]
            stored += 0.5 * comp.J * (w[-1] ** 2 - w[0] ** 2)
        elif isinstance(comp, SpringDamper):
            twist = c[f"{comp.b}.phi"] - c[f"{comp.a}.phi"]
            stored += 0.5 * comp.stiffness * (twist[-1] ** 2 - twist[0] ** 2)
            damper_loss += _trapezoid(comp.damping * (c[f"{comp.b}.w"] - c[f"{comp.a}.w"]) ** 2, t)
        elif isinstance(comp, Damper):
            damper_loss += _trapezoid(comp.damping * c[f"{comp.node}.w"] ** 2, t)
    balance = engine_work - grade_work - stored - clutch_loss - road_loss - damper_loss
    # the 0.5 % of the engine work; the trapezoidal rule at 1 ms on the 10.8 Hz
    # judder errs by ~(2 pi f dt)^2 / 12 ~ 4e-4 of the oscillating terms, far inside it
    # (the issue asks 0.5 %; here it closes to ~2e-6, so 1e-3 is the bound that still
    # leaves the quadrature room at other steps while catching any missing term)
    assert abs(balance) < 1e-3 * engine_work, (balance, engine_work)
    if preset == "c180":
        assert abs(res.columns["tyre_road.E"][-1]) > (1e-3 * engine_work if law is RISING else -1.0)
        return
    r = launches["rising" if law is RISING else "falling"]
    assert r.dissipated_energy_J == pytest.approx(clutch_loss, rel=0.005)
    assert abs(r.energy_residual) < 1e-6  # the engine's own bookkeeping: round-off


def test_acceleration_is_the_derivative_of_the_vehicle_speed(launches):
    r = launches["falling"]
    dv = np.gradient(r["vehicle_speed"], r.t)
    inner = slice(5, -5)
    # central differences at 1 ms on a 10.8 Hz oscillation of ~3 m/s^2 amplitude:
    # error ~ (2 pi f dt)^2 / 6 * amplitude < 0.01 m/s^2, kinks at mode switches aside
    err = np.abs(dv - r["acceleration"])[inner]
    assert np.percentile(err, 99) < 0.02


def test_batch_members_equal_single_launches(launches):
    single = simulate_launch(c180_thesis_sim(), FALLING)
    # the same kernel, the same step: identical to round-off
    assert single.accel_p2p_ms2 == pytest.approx(launches["falling"].accel_p2p_ms2, rel=1e-9)
    assert single.lockup_time_s == pytest.approx(launches["falling"].lockup_time_s, rel=1e-12)


def test_launch_cases_with_other_vehicles_run_in_one_call():
    v = c180_thesis_sim()
    damped = v.replace(half_shaft_damping=6.0)
    a, b = simulate_launches(v, [LaunchCase(FALLING, label="base"), LaunchCase(FALLING, vehicle=damped,
                                                                                 label="damped")])
    assert (a.label, b.label) == ("base", "damped")
    assert b.accel_p2p_ms2 < a.accel_p2p_ms2  # more driveline damping, less judder


def test_to_dict_has_the_cli_keys(launches):
    d = launches["falling"].to_dict()
    for key in ("lockup_time_s", "accel_p2p_ms2", "judder_frequency_hz", "rating_note", "rating_index",
                "verdict", "judder_band_hz", "dissipated_energy_J", "peak_specific_power_W_cm2",
                "power_regime"):
        assert key in d
    import json

    json.dumps(d)  # JSON-ready


def test_tyre_compliance_and_idle_controller_launches():
    """Other plant and engine models run through the same path: a compliant tyre (its own
    topology, so its own batch) and an idle governor with a throttle ramp."""
    from judderlab.vehicle.scenario import RPM, IdleController

    v = c180_thesis_sim()
    soft = v.replace(tyre_stiffness=20000.0, tyre_damping=2.0)
    rigid, tyre = simulate_launches(v, [LaunchCase(RISING), LaunchCase(RISING, vehicle=soft)])
    assert rigid.ok and tyre.ok and tyre.lockup_time_s is not None
    assert tyre.mode_hz < rigid.mode_hz  # the tyre adds compliance in series
    # the time response's frequency over the whole slip (the judder-free launch's rating
    # window, shorter by the lock-up margin and the 8 Hz band's longer edge trims, holds less
    # than one full cycle)
    from judderlab.vehicle.judder_metrics import judder_metrics

    slip = judder_metrics(tyre.t, tyre["acceleration"], window=(tyre.motion_start_s, tyre.lockup_time_s),
                          mode_hz=tyre.mode_hz)
    assert slip.frequency_hz == pytest.approx(tyre.mode_hz, rel=0.05)
    engine = IdleController(idle_speed=900 * RPM, gain=1.5, throttle_times=(0.0, 0.5), throttle_torques=(20.0, 95.0),
                            initial_speed=1500 * RPM)
    r = simulate_launch(v, RISING, LaunchScenario(engine=engine))
    assert r.ok and r.lockup_time_s is not None and r.stick_count == 1
    assert abs(r.energy_residual) < 1e-6
