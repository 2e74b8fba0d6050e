"""The bench map's fast path (the fused bench kernel's growth mode) against the engine's kernel.

Reference, independent of the fused kernel: the engine's generic batched kernel
(``simulate_batch``, itself tested against the event-located reference solver) with
the full ``disc.phi`` and ``clutch.mode`` series cut into periods by
:func:`judderlab.analysis.timedomain.envelope_growth` - the path the map took before
(``simulate_growth(..., fused=False)``). Both integrate the same equations with the
same RK4 step and locate the clutch's sticks and breakaways inside the step, so they
agree to round-off: the fused kernel's angle matches the engine's to about 1e-13 rad
(it lets the compiler fuse multiply-adds; its module doc and tests/unit/bench). Hence

* the statuses are equal, and +inf where fewer than two whole periods were valid, in both;
* amplitude: |dA| <= 1e-9 A + ATOL, ATOL = 1e-13 rad (that round-off of the ~1.5-rad
  angle; the decaying points end at amplitudes down to 1e-12 rad, where the round-off
  is all that differs: observed up to 3e-14 rad);
* growth: |d sigma| <= 1e-9 |sigma| + ATOL / (A T), T = 1 s: an angle error ATOL moves
  ln A of the last periods by ATOL / A, and the least-squares slope over the ~1.9-s
  window by less than that per second (observed: |d sigma| A <= 2e-14 rad/s); the
  points whose amplitude stays above 1e-9 rad agree to 1e-8 relative or better, the
  stick-slip points (sticks and breakaways located on both sides) to round-off (observed
  3e-14 relative; asserted at 1e-11, a hundredth of the general 1e-9 bound).
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from judderlab.analysis import timedomain
from judderlab.analysis.maps import linear_growth, parameter_map, parse_axis
from judderlab.analysis.presets import map_preset
from judderlab.analysis.timedomain import fused_plan, simulate_growth
from judderlab.friction.materials import parse_law

ATOL = 1e-13  # [rad], the round-off of the bar angle between the two kernels (module doc)
RTOL = 1e-9
engine = importlib.import_module("judderlab.drivetrain.simulate")  # the module, not the function


def _members(preset, x, y):
    xa, ya = parse_axis(x, preset.axes, "x"), parse_axis(y, preset.axes, "y")
    X, Y = np.meshgrid(xa.values, ya.values)
    return {xa.path: X.ravel(), ya.path: Y.ravel()}


def _periods(preset, members):
    """Each member's period from its linear judder mode, as parameter_map segments them."""
    _, freq = linear_growth(preset.network, members, time=preset.window[0], clutch_states=preset.clutch_states,
                            reference_hz=preset.frequency_hz)
    return np.where(np.isfinite(freq) & (freq > 0), 1.0 / np.where(freq > 0, freq, 1.0), 1.0 / preset.frequency_hz)


def _both(preset, members, monkeypatch, **kw):
    """(fast, generic) GrowthEstimates; the fast run must not touch the engine's kernel."""
    args = dict(column=preset.column, period=_periods(preset, members), window=preset.window,
                output_interval=2e-3, clutch=preset.clutch, **kw)
    assert fused_plan(preset.network, members, column=preset.column, clutch=preset.clutch,
                      t_end=preset.window[1], output_interval=2e-3) is not None
    with monkeypatch.context() as m:
        m.setattr(engine, "simulate_batch", _forbidden)
        fast = simulate_growth(preset.network, members, **args)
    ref = simulate_growth(preset.network, members, fused=False, **args)
    return fast, ref


def _forbidden(*args, **kwargs):
    raise AssertionError("the fast path ran the engine's kernel")


def _assert_agree(fast, ref):
    assert fast.status == ref.status
    g, a = np.asarray(fast.growth), np.asarray(fast.amplitude)
    g_ref, a_ref = np.asarray(ref.growth), np.asarray(ref.amplitude)
    assert np.array_equal(np.isfinite(g), np.isfinite(g_ref))
    assert np.array_equal(np.isfinite(a), np.isfinite(a_ref))
    fin = np.isfinite(a_ref)
    assert np.all(np.abs(a[fin] - a_ref[fin]) <= RTOL * a_ref[fin] + ATOL)
    assert np.all(np.abs(g[fin] - g_ref[fin]) <= RTOL * np.abs(g_ref[fin]) + ATOL / a_ref[fin])


def test_fast_path_equals_the_engine_on_a_damping_by_gradient_grid(monkeypatch):
    preset = map_preset("bench")
    members = _members(preset, "damping=0.01:0.4:7", "slope=-0.02:0.02:7")
    fast, ref = _both(preset, members, monkeypatch)
    assert {"ok", "stick-slip"} <= set(ref.status)  # both regimes, so the breakaways are exercised
    _assert_agree(fast, ref)
    # the stick-slip points follow the engine's located breakaways to round-off
    ss = np.array(ref.status) == "stick-slip"
    assert np.allclose(fast.growth[ss], ref.growth[ss], rtol=1e-11, atol=0.0)
    assert np.allclose(fast.amplitude[ss], ref.amplitude[ss], rtol=1e-11, atol=0.0)


def test_fast_path_splits_the_batch_by_force_and_stiffness(monkeypatch):
    """The clamp load and the bar stiffness are one value per kernel call: the batch is
    run in groups of equal values; motor speed and damping vary per member."""
    preset = map_preset("bench")
    members = _members(preset, "force=900:2700:3", "speed=30:80:3")
    members["bar.stiffness"] = np.repeat([80.0, 120.0, 100.0], 3)
    members["brake.damping"] = np.linspace(0.0, 0.05, 9)
    fast, ref = _both(preset, members, monkeypatch)
    _assert_agree(fast, ref)


def test_diverged_members_use_their_valid_part(monkeypatch):
    """A speed limit just above the motor speed stops the stick-slip points early: the
    status and the growth from the valid periods (or +inf) agree with the engine's."""
    preset = map_preset("bench")
    members = _members(preset, "damping=0.01:0.05:3", "slope=-0.02:-0.01:3")
    fast, ref = _both(preset, members, monkeypatch, speed_limit=70.0)
    assert "diverged" in ref.status
    _assert_agree(fast, ref)


def test_parameter_map_csv_and_summary_keep_their_format(monkeypatch):
    preset = map_preset("bench")
    x = parse_axis("damping=0.01:0.4:5", preset.axes, "x")
    y = parse_axis("slope=-0.02:0.02:5", preset.axes, "y")
    fast = parameter_map(preset, x, y)
    monkeypatch.setattr(timedomain, "fused_plan", lambda *a, **k: None)
    ref = parameter_map(preset, x, y)
    fast_csv, ref_csv = fast.to_csv_text().splitlines(), ref.to_csv_text().splitlines()
    assert fast_csv[:2] == ref_csv[:2] and len(fast_csv) == len(ref_csv) == 2 + 25
    for a, b in zip(fast_csv[2:], ref_csv[2:]):
        fa, fb = a.split(","), b.split(",")
        assert fa[:2] == fb[:2] and fa[3] == fb[3] and fa[5] == fb[5]  # x, y, linear growth, status
        # simulated growth and amplitude, printed to 8 digits (5e-8 relative), within the
        # tolerances of the module doc
        amp = float(fb[4])
        assert abs(float(fa[4]) - amp) <= 1e-7 * amp + ATOL
        assert abs(float(fa[2]) - float(fb[2])) <= 1e-7 * abs(float(fb[2])) + ATOL / amp
    s_fast, s_ref = fast.summary(), ref.summary()
    assert set(s_fast) == set(s_ref) and s_fast["status_counts"] == s_ref["status_counts"]
    for key in ("x", "y", "points", "unstable_sim", "unstable_linear", "verdict_agreement"):
        assert s_fast[key] == s_ref[key]
    meta = {k: v for k, v in s_fast["metadata"].items() if k != "timing"}
    assert meta == {k: v for k, v in s_ref["metadata"].items() if k != "timing"}
    assert set(s_fast["metadata"]["timing"]) == set(s_ref["metadata"]["timing"])


def test_a_dynamic_law_takes_the_engine_path(monkeypatch):
    law = parse_law("lugre(sigma0=1e3, coulomb=0.40, static=0.43, stribeck_velocity=6.0)")
    preset = map_preset("bench", law)
    members = _members(preset, "damping=0.02:0.3:2", "sigma0=500:2000:2")
    assert fused_plan(preset.network, members, column=preset.column, clutch=preset.clutch,
                      t_end=preset.window[1], output_interval=2e-3) is None
    calls = []
    real = engine.simulate_batch

    def spy(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(engine, "simulate_batch", spy)
    est = simulate_growth(preset.network, members, column=preset.column, period=1.0 / preset.frequency_hz,
                          window=preset.window, output_interval=2e-3, clutch=preset.clutch)
    assert calls == [1] and len(est) == 4


@pytest.mark.parametrize("case", ["maucher", "other column", "other path", "stable step", "pre-twisted bar"])
def test_what_the_fused_kernel_does_not_cover_runs_on_the_engine(case):
    preset = map_preset("maucher" if case == "maucher" else "bench")
    net = preset.network
    members = {"clutch.friction.gradient": np.array([-0.003, 0.003])}
    column = "disc.w" if case == "other column" else preset.column
    if case == "other path":
        members["clutch.normal_force.terms.1.values.1"] = np.array([1.0, 0.9])
    if case == "stable step":  # a bar so stiff that the stable step is below 1 ms
        members["bar.stiffness"] = np.array([100.0, 2e5])
    if case == "pre-twisted bar":
        from judderlab.drivetrain.network import with_parameters

        net = with_parameters(net, {"bar.phi_rel0": 0.1})
    if case == "maucher":
        column = preset.column
    assert fused_plan(net, members, column=column, clutch=preset.clutch, t_end=preset.window[1],
                      output_interval=2e-3) is None


def test_bad_periods_raise_as_on_the_engine_path():
    preset = map_preset("bench")
    members = {"clutch.friction.gradient": np.array([-0.003, 0.003])}
    for fused in (True, False):
        with pytest.raises(Exception, match="spans fewer than 4 samples"):
            simulate_growth(preset.network, members, column=preset.column, period=0.005, window=preset.window,
                            output_interval=2e-3, clutch=preset.clutch, fused=fused)



@pytest.mark.parametrize("law_text", ["polynomial([0.45, -0.004, 1e-4])",
                                      "stribeck(mu_coulomb=0.40, mu_static=0.46, stribeck_velocity=3.0, exponent=2.0, viscous=-0.001)"])
def test_other_static_laws_run_on_the_fast_path(law_text, monkeypatch):
    """The kernel evaluates every registered static law (the registry's dispatch); a
    bench network with one, its law held over the batch, takes the fast path too."""
    from judderlab.analysis.presets import _held_force
    from judderlab.bench.preset import BenchParameters, bench_network

    p = BenchParameters()
    net = bench_network(parse_law(law_text), p, normal_force=_held_force(p.normal_force))
    preset = map_preset("bench")
    preset = type(preset)(preset.name, net, preset.axes, preset.column, preset.frequency_hz, preset.window)
    members = {"brake.damping": np.linspace(0.0, 0.3, 6), "motor.speed.value": np.linspace(30.0, 80.0, 6)}
    fast, ref = _both(preset, members, monkeypatch)
    _assert_agree(fast, ref)


def test_a_window_past_the_end_gives_inf_as_on_the_engine_path(monkeypatch):
    preset = map_preset("bench")
    members = {"clutch.friction.gradient": np.array([-0.02, 0.003])}
    args = dict(column=preset.column, period=1.0 / preset.frequency_hz, window=(1.0, 1.5), t_end=0.8,
                output_interval=2e-3, clutch=preset.clutch)
    with monkeypatch.context() as m:
        m.setattr(engine, "simulate_batch", _forbidden)
        fast = simulate_growth(preset.network, members, **args)
    ref = simulate_growth(preset.network, members, fused=False, **args)
    assert fast.status == ref.status == ["ok", "ok"]  # nothing of the window was simulated
    assert np.all(np.isinf(fast.growth)) and np.all(np.isinf(ref.growth))
    assert np.all(np.isinf(fast.amplitude)) and np.all(np.isinf(ref.amplitude))


def test_the_engine_work_limit_bounds_the_fast_path_too():
    from judderlab.errors import WorkLimitError

    preset = map_preset("bench")
    members = {"clutch.friction.gradient": np.zeros(10)}
    # 10 members x 2e8 steps of 1 ms x 2 states = 4e9 state-steps, beyond the default 2e9
    with pytest.raises(WorkLimitError):
        fused_plan(preset.network, members, column=preset.column, clutch=preset.clutch, t_end=2e5,
                   output_interval=2e-3)


def test_per_chunk_parameters_that_share_a_compiled_entry(monkeypatch):
    # surfaces x mean radius (the clutch's i r_m), inertia and the force table's peak varied
    # together: the fused kernel takes them per lockstep chunk, the engine path compiles each
    # member whole (drivetrain.simulate._superposes refuses the stacked sum for such pairs),
    # so the two are independent computations of the same members
    preset = map_preset("bench")
    rng = np.random.default_rng(11)
    B = 8
    members = {"clutch.mean_radius": rng.choice([0.0800, 0.0845, 0.0900], B),
               "clutch.surfaces": rng.choice([1.0, 2.0], B),
               "disc.J": rng.choice([0.015, 0.02], B),
               "clutch.friction.gradient": np.linspace(-0.012, 0.004, B)}
    fast, ref = _both(preset, members, monkeypatch)
    _assert_agree(fast, ref)
