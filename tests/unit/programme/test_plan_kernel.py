"""The compiled stage loop of plan_programme (programme._plan_kernel) against the Python loop it
replaced: the same schedule to the bit, the same errors.

``_plan_python`` below is plan_programme as it was before the loop was compiled (Python
floats, ``bisect``, ``math``), kept here as the independent reference: the compiled loop
promises the same operations in the same order, so every array must be equal exactly
(no tolerance; a reordered sum or a fused multiply-add would show as a 1-ulp difference).
One deliberate change: the wind-up term's square. The Python loop wrote ``x ** 2``, which
CPython computes with the C library's ``pow``; that misrounds by 1 ulp in about 1 of
30,000 of the thesis programme's energies, where the compiled loop's ``x * x`` (LLVM's
exact form of ``pow(x, 2.0)``) is correctly rounded, as numpy's element-wise
``engagement_energy`` is. The reference below squares by multiplication.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
import pytest

from judderlab.bench import BenchParameters, EngagementProtocol
from judderlab.errors import ModelError
from judderlab.friction.materials import load_material, parse_material
from judderlab.friction.thermal_map import STATE_MAP, friction_map
from judderlab.programme.file import load_programme, parse_programme
from judderlab.programme.schedule import (
    _MAX_WARMUPS,
    Schedule,
    _interp,
    force_impulse,
    plan_programme,
    stage_rngs,
)
from judderlab.thermal import ClutchThermal
from judderlab.thermal.lumped import cooling_time, steady_cycle_temperature

MATERIAL = parse_material({"name": "M", "conditions": {
    "60C": {"law": "linear", "mu0": 0.42, "gradient": 0.004},
    "150C": {"law": "linear", "mu0": 0.44, "gradient": 0.002},
    "250C": {"law": "linear", "mu0": 0.40, "gradient": -0.006},
    "after-cooling-250C": {"law": "linear", "mu0": 0.43, "gradient": -0.003, "after_cooling": True},
}})


def _plan_python(fmap, programme, thermal, parameters, protocol) -> Schedule:
    """Advance the temperatures and facing states through the whole programme.

    Parameters
    ----------
    fmap : FrictionMap
    programme : Programme
    thermal : ClutchThermal
    parameters : BenchParameters
    protocol : EngagementProtocol

    Returns
    -------
    Schedule
    """
    n = programme.engagements
    out = {k: np.empty(n) for k in ("speed", "time", "plate", "flywheel", "peak", "d_mu0", "d_gradient",
                                     "mu_op", "energy")}
    stage_of = np.empty(n, dtype=np.int32)  # small integers: a long programme's arrays stay small
    applies = np.empty(n, dtype=np.int16)
    impulse = force_impulse(protocol, parameters.normal_force)
    torque_per_mu = parameters.surfaces * parameters.normal_force * parameters.mean_radius  # i F_n r_m [N*m]
    two_k = 2.0 * parameters.stiffness
    i_surf = parameters.surfaces
    length = protocol.windows().end
    Ta = thermal.ambient
    Cp, Cf, share = thermal.plate_capacity, thermal.flywheel_capacity, thermal.plate_share
    tau_p, tau_f = thermal.plate_time_constant, thermal.flywheel_time_constant
    X = [x - fmap.stress_margin for x in fmap.stress_temperatures.tolist()]
    cooled_below = fmap.cooled_below
    ts = list(fmap.temperatures)

    T0 = programme.facing.initial_temperature
    plate = flywheel = Ta if T0 is None else float(T0)
    clock = 0.0
    peak = plate
    rngs = stage_rngs(programme.seed, len(programme.stages))
    sched = Schedule(stage_of, out["speed"], out["time"], out["plate"], out["flywheel"], out["peak"], applies,
                     out["d_mu0"], out["d_gradient"], out["mu_op"], out["energy"])

    def level_of(pk):
        return bisect.bisect_right(X, pk) - 1  # highest X - margin <= peak, or -1

    def mean_mu(T, pk, mu_map, mu_ac):
        """mu(v_op) of the facing's mean law at plate temperature T after the peak pk, and its state."""
        lvl = level_of(pk)
        if lvl >= 0 and T < cooled_below:
            return mu_ac[lvl], lvl
        return _interp(ts, mu_map, T), STATE_MAP

    def energy(mu):
        """Eq. (1) at the current stage's v_op: engagement_energy with the wind-up term, on scalars. [J]"""
        return i_surf * mu * v_op * impulse - (torque_per_mu * mu) * (torque_per_mu * mu) / two_k

    j = 0
    r_speed, r_time, r_plate, r_fly, r_peak, r_mu, r_energy, r_state = ([] for _ in range(8))
    bisect_right = bisect.bisect_right
    for s, stage in enumerate(programme.stages):
        v_op = parameters.mean_radius * stage.speed
        mu_map = [float(law.mu(v_op)) for law in fmap.laws]
        mu_ac = [float(law.mu(v_op)) for _, _, law in fmap.after_cooling]
        for name, mu in [*zip(fmap.names, mu_map), *zip([c[1] for c in fmap.after_cooling], mu_ac)]:
            if not mu > 0:  # the warm-up would never heat the plate
                raise ModelError(f"the law of condition {name} gives mu({v_op:.3g} m/s) = {mu:.3g} at the "
                                 f"{stage.speed_rpm:g} rpm of stage {stage.name!r}; a friction coefficient must "
                                 "stay > 0", field=f"conditions.{name}")
        z = rngs[s].standard_normal((stage.engagements, 2))
        d0 = programme.scatter.mu0 * z[:, 0]
        dg = programme.scatter.gradient * z[:, 1]
        cycle = length + stage.pause
        qp, qf = math.exp(-cycle / tau_p), math.exp(-cycle / tau_f)
        lo, hi = stage.temperature - stage.tolerance, stage.temperature + stage.tolerance
        warm, wait = 0, 0.0
        start = clock

        # is the band reachable at this pause? periodic steady state with the law at the target
        mu_target, _ = mean_mu(lo, max(peak, lo), mu_map, mu_ac)
        rise = share * energy(mu_target) / Cp
        steady = steady_cycle_temperature(rise, Ta, cycle, tau_p)
        if plate < lo and steady < lo:
            raise ModelError(f"stage {stage.name!r}: the target {stage.temperature:g} degC cannot be reached at "
                             f"{stage.speed_rpm:g} rpm with a pause of {stage.pause:g} s (the plate settles at "
                             f"{steady:.0f} degC); shorten the pause", file=programme.file, field=f"stages[{s}]")
        # the loop below is mean_mu and energy inlined, the same operations in the same order
        # (Python floats, lists filled and turned into arrays at the end: the bits of the
        # element-wise version; tests/unit/programme/test_schedule.py)
        ts_lo, ts_hi = ts[0], ts[-1]
        mu_lo, mu_hi = mu_map[0], mu_map[-1]
        exp_f = math.exp
        d0_list, dg_list = d0.tolist(), dg.tolist()
        speed = stage.speed
        for k in range(stage.engagements):
            while plate < lo:  # warm-up slip with the mean law
                mu, _ = mean_mu(plate, peak, mu_map, mu_ac)
                E = energy(mu)
                if not E > 0 or warm > _MAX_WARMUPS:
                    raise ModelError(f"stage {stage.name!r}: the plate does not warm up to {lo:g} degC (stuck at "
                                     f"{plate:.0f} degC after {warm} warm-up slips at {stage.speed_rpm:g} rpm)",
                                     file=programme.file, field=f"stages[{s}]")
                plate += share * E / Cp
                flywheel += (1.0 - share) * E / Cf
                peak = max(peak, plate)
                plate = Ta + (plate - Ta) * qp
                flywheel = Ta + (flywheel - Ta) * qf
                clock += cycle
                warm += 1
            if plate > hi:
                if stage.temperature <= Ta:
                    raise ModelError(f"stage {stage.name!r}: the target {stage.temperature:g} degC is not above the "
                                     f"ambient {Ta:g} degC (never reached by cooling)", file=programme.file,
                                     field=f"stages[{s}].temperature")
                w = cooling_time(plate, stage.temperature, Ta, tau_p)
                plate = stage.temperature
                flywheel = Ta + (flywheel - Ta) * exp_f(-w / tau_f)
                clock += w
                wait += w
            pk = plate if plate > peak else peak  # max(peak, plate)
            lvl = bisect_right(X, pk) - 1  # level_of
            if lvl >= 0 and plate < cooled_below:
                mu, state = mu_ac[lvl], lvl
            else:  # _interp
                if plate <= ts_lo:
                    mu = mu_lo
                elif plate >= ts_hi:
                    mu = mu_hi
                else:
                    q = bisect_right(ts, plate) - 1
                    wq = (plate - ts[q]) / (ts[q + 1] - ts[q])
                    mu = (1.0 - wq) * mu_map[q] + wq * mu_map[q + 1]
                state = STATE_MAP
            a, b = d0_list[k], dg_list[k]
            mu += a + b * v_op
            E = i_surf * mu * v_op * impulse - (torque_per_mu * mu) * (torque_per_mu * mu) / two_k  # energy(mu)
            r_speed.append(speed)
            r_time.append(clock)
            r_plate.append(plate)
            r_fly.append(flywheel)
            peak = pk
            r_peak.append(peak)
            r_mu.append(mu)
            r_energy.append(E)
            r_state.append(state)
            plate += share * E / Cp
            flywheel += (1.0 - share) * E / Cf
            if plate > peak:
                peak = plate
            plate = Ta + (plate - Ta) * qp
            flywheel = Ta + (flywheel - Ta) * qf
            clock += cycle
        # the stage's values into the arrays (lists of one stage at a time: a long
        # programme's Python floats never all exist at once)
        j1 = j + stage.engagements
        for key, values in (("speed", r_speed), ("time", r_time), ("plate", r_plate), ("flywheel", r_fly),
                            ("peak", r_peak), ("mu_op", r_mu), ("energy", r_energy)):
            out[key][j:j1] = values
            values.clear()
        out["d_mu0"][j:j1] = d0
        out["d_gradient"][j:j1] = dg
        stage_of[j:j1] = s
        applies[j:j1] = r_state
        r_state.clear()
        j = j1
        if stage.cool_to is not None and plate > stage.cool_to:
            if stage.cool_to <= Ta:
                raise ModelError(f"cool_to {stage.cool_to:g} degC is not above the ambient {Ta:g} degC (never "
                                 f"reached)", file=programme.file, field=f"stages[{s}].cool_to")
            w = cooling_time(plate, stage.cool_to, Ta, tau_p)
            plate = stage.cool_to
            flywheel = Ta + (flywheel - Ta) * math.exp(-w / tau_f)
            clock += w
        if stage.cool_for > 0:
            plate = Ta + (plate - Ta) * math.exp(-stage.cool_for / tau_p)
            flywheel = Ta + (flywheel - Ta) * math.exp(-stage.cool_for / tau_f)
            clock += stage.cool_for
        sched.warmups.append(warm)
        sched.wait.append(wait)
        sched.start.append(start)
        sched.end.append(clock)
    return sched


def _same(a, b):
    for name in ("stage", "speed", "time", "plate", "flywheel", "peak", "applies", "d_mu0", "d_gradient", "mu_op",
                 "energy"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.warmups, a.wait, a.start, a.end) == (b.warmups, b.wait, b.start, b.end)


def _both(fmap, prog):
    args = (fmap, prog, ClutchThermal(), BenchParameters(), EngagementProtocol())
    return plan_programme(*args), _plan_python(*args)


def test_thesis_programme_on_a_shipped_material_is_the_same_to_the_bit():
    from importlib.resources import files

    prog = load_programme(files("judderlab.programme") / "data" / "thesis_programme.toml")
    for name in ("F6", "F8"):
        fmap = friction_map(load_material(name))
        _same(*_both(fmap, prog))


def test_thermostat_waits_warm_ups_and_after_cooling_are_the_same_to_the_bit():
    prog = parse_programme({"stages": [
        {"speed": "800 rpm", "temperature": "150 degC", "engagements": 300, "pause": "1 s", "tolerance": 5,
         "cool_to": "50 degC"},
        {"speed": "500 rpm", "temperature": "250 degC", "engagements": 200, "cool_to": "40 degC"},
        {"speed": "200 rpm", "temperature": "60 degC", "engagements": 100, "pause": "1 s", "cool_for": "30 s"},
        {"speed": "500 rpm", "temperature": "60 degC", "engagements": 100}], "seed": 7})
    new, old = _both(friction_map(MATERIAL), prog)
    _same(new, old)
    # the cases this covers did occur: warm-ups, waits above the band, the after-cooling law
    assert new.warmups[0] > 0 and new.wait[0] > 0 and np.any(new.applies >= 0)


@pytest.mark.parametrize("stage, words", [
    # a law whose energy is <= 0 at this speed: the periodic steady state stays below the band
    # (caught before the stage loop, in both)
    ({"speed": "1 rpm", "temperature": "150 degC", "engagements": 3, "pause": "0 s"}, "cannot be reached"),
    # a target at the ambient, approached from above: never reached by cooling
    ({"speed": "800 rpm", "temperature": "25 degC", "engagements": 50, "tolerance": 0.5}, "not above the ambient"),
])
def test_the_errors_are_the_python_loops(stage, words):
    prog = parse_programme({"stages": [stage]})
    fmap = friction_map(MATERIAL)
    with pytest.raises(ModelError, match=words) as new:
        plan_programme(fmap, prog, ClutchThermal(), BenchParameters(), EngagementProtocol())
    with pytest.raises(ModelError) as old:
        _plan_python(fmap, prog, ClutchThermal(), BenchParameters(), EngagementProtocol())
    assert str(new.value) == str(old.value)


def _stage(mu_map, max_warmups, n=4, plate=25.0):
    """_jl_plan_stage on a one-condition map at 500 rpm of the default bench (plate at ``plate``)."""
    from judderlab.programme._plan_kernel import _jl_plan_stage

    p, th = BenchParameters(), ClutchThermal()
    v_op = p.mean_radius * 500 * math.pi / 30
    cycle = EngagementProtocol().windows().end + 1.0
    state = np.array([plate, plate, plate, 0.0, 0.0, 0.0])
    out = [np.zeros(n) for _ in range(7)] + [np.zeros(n, dtype=np.int16)]
    status, k = _jl_plan_stage(
        state, 100.0, 110.0, 105.0, th.ambient, cycle, math.exp(-cycle / th.plate_time_constant),
        math.exp(-cycle / th.flywheel_time_constant), th.plate_time_constant, th.flywheel_time_constant,
        th.plate_share, th.plate_capacity, th.flywheel_capacity, float(p.surfaces), v_op,
        force_impulse(EngagementProtocol(), p.normal_force), p.surfaces * p.normal_force * p.mean_radius,
        2.0 * p.stiffness, np.zeros(0), -math.inf, np.array([20.0]), np.asarray(mu_map, dtype=float), np.zeros(0),
        STATE_MAP, np.zeros(n), np.zeros(n), 500 * math.pi / 30, max_warmups, *out)
    return status, k, state


def test_the_kernels_warm_up_failures():
    # the two ways a warm-up fails, which the steady-state check before the loop normally
    # prevents: too many slips (a bound of 3 against the ~hundreds needed from 25 to 100
    # degC) and a slip that would not heat (mu so large that the wind-up term exceeds the
    # sliding work: E = i mu v I - (i F r mu)^2 / 2K <= 0)
    from judderlab.programme._plan_kernel import PLAN_NO_WARMUP, PLAN_OK

    status, k, state = _stage([0.4], max_warmups=3)
    assert (status, k, state[4]) == (PLAN_NO_WARMUP, 0, 4.0)  # refused when the 4th would exceed 3
    status, k, state = _stage([200.0], max_warmups=10**6)
    assert (status, k, state[4]) == (PLAN_NO_WARMUP, 0, 0.0)
    status, k, state = _stage([0.4], max_warmups=10**6, plate=104.0)  # in the band: no warm-up
    assert (status, k, state[4]) == (PLAN_OK, -1, 0.0)
