"""The bench's fused kernel (judderlab.bench._fused_kernel) against the engine it replaces.

References, independent of the fused kernel:

* the engine's generic batched kernel (``simulate_batch``, the readable reference with
  its own tests against the event-located DOP853 solver): same scheme and step, so the
  bar angle up to the first stick and the run statuses must agree to round-off on a
  seeded random set of laws of every kind, damping levels and speeds, and the first
  stick time to the fused kernel's interpolation error (the engine locates the stick
  inside the step and switches there; the fused kernel interpolates the time and
  switches at the step end, which the measurement never sees: see its module doc);
* the event-located reference solver (``judderlab.drivetrain.simulate``, DOP853,
  rtol = atol = 1e-10) for R and the divergence decision;
* ``run_bench`` on the generic path (``bench.run._FUSED = False``): every reported field.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.bench import (RPM, BenchCase, BenchParameters, EngagementProtocol, bench_network,
                             clutch_damping_factor, damping_sinusoid_fit, run_bench)
from judderlab.bench import run as bench_run
from judderlab.bench.fast import covers, simulate_engagements
from judderlab.drivetrain import simulate, simulate_batch
from judderlab.friction import LinearFriction, PolynomialFriction, StribeckFriction, TableFriction

PARAMS = BenchParameters()
PROTOCOL = EngagementProtocol()
WINDOWS = PROTOCOL.windows()
FACTOR = clutch_damping_factor(PARAMS)  # i F_n r_m^2 = 25.7 N m^2


def _random_laws(kind, n, rng):
    """Seeded laws of one kind, mu > 0 over the bench's sliding speeds (0 .. 18 m/s)."""
    if kind == "linear":  # includes steep falling laws that make the disc catch the motor
        return [LinearFriction(0.45, float(g)) for g in rng.uniform(-0.02, 0.01, n)]
    if kind == "polynomial":
        return [PolynomialFriction((0.45, float(a), float(b), float(c)))
                for a, b, c in zip(rng.uniform(-0.02, 0.01, n), rng.uniform(-1e-3, 1e-3, n),
                                   rng.uniform(-2e-5, 2e-5, n))]
    if kind == "stribeck":
        return [StribeckFriction(float(mc), float(mc + d), float(vs), 2.0, float(vis))
                for mc, d, vs, vis in zip(rng.uniform(0.35, 0.45, n), rng.uniform(0.0, 0.1, n),
                                          rng.uniform(1.0, 5.0, n), rng.uniform(-0.002, 0.002, n))]
    speeds = (0.0, 2.0, 4.0, 6.0, 9.0)
    return [TableFriction(speeds, tuple(float(m) for m in 0.45 + np.cumsum(rng.uniform(-0.02, 0.01, 5))))
            for _ in range(n)]


def _generic(laws, speeds, damps, dt, output_interval):
    force = PROTOCOL.normal_force(PARAMS.normal_force)
    nets = [bench_network(law, PARAMS.with_(motor_speed=float(w), machine_damping=float(c)), normal_force=force)
            for law, w, c in zip(laws, speeds, damps)]
    return simulate_batch(nets, t_end=WINDOWS.end, output_interval=output_interval, dt=dt, outputs=["disc.phi"],
                          energy=False)


@pytest.mark.parametrize("kind", ["linear", "polynomial", "stribeck", "table"])
def test_fused_kernel_equals_the_generic_kernel(kind):
    rng = np.random.default_rng({"linear": 1, "polynomial": 2, "stribeck": 3, "table": 4}[kind])
    n = 24
    laws = _random_laws(kind, n, rng)
    speeds = rng.choice([200.0, 500.0, 800.0], n) * RPM
    damps = rng.uniform(0.0, 0.363, n)
    dt, out = 1e-3, 2e-3
    fused = simulate_engagements(laws, speeds, damps, PARAMS, PROTOCOL, dt=dt, output_interval=out)
    ref = _generic(laws, speeds, damps, dt, out)
    phi = ref.column("disc.phi")
    c0 = int(np.searchsorted(ref.t, fused.t_coupled[0]))
    f0 = int(np.searchsorted(ref.t, fused.t_free[0]))
    assert np.array_equal(ref.t[c0:c0 + fused.t_coupled.size], fused.t_coupled)
    n_stuck = 0
    for b in range(n):
        assert fused.status[b] == ref.status[b]
        assert fused.n_valid[b] == ref.n_valid[b]
        stick = next((e.time for e in ref.events[b] if e.kind == "stick" and e.time <= WINDOWS.open_start), None)
        assert (stick is None) == math.isnan(fused.stick[b]), b
        v = int(ref.n_valid[b])
        if stick is not None:
            n_stuck += 1
            # located inside the step by both kernels: without a reversal before it the
            # same arithmetic to round-off (observed below 1e-12 s); after a reversal inside
            # a step the kernels re-step differently, each to its RK4 error (both within
            # 5e-8 s of the DOP853 reference): 1e-7 s. A linear interpolation is ~5e-6 s off.
            assert fused.stick[b] == pytest.approx(stick, abs=1e-7)
        # the angles up to the first stick or reversal (after it the kernels re-step
        # differently, see above)
        first = next((e.time for e in ref.events[b] if e.kind in ("stick", "reverse")), None)
        if first is not None:
            v = min(v, int(np.searchsorted(ref.t, first)))
        # same operations up to their order: round-off (1e-13 rad on angles of ~2 rad),
        # 1e-9 rad leaves room for its growth over 4,310 steps
        np.testing.assert_allclose(fused.angle_coupled[b, :max(0, v - c0)], phi[b, c0:v][:fused.t_coupled.size],
                                   rtol=0, atol=1e-9)
        np.testing.assert_allclose(fused.angle_free[b, :max(0, v - f0)], phi[b, f0:v][:fused.t_free.size],
                                   rtol=0, atol=1e-9)
    if kind == "linear":
        assert n_stuck > 0  # the set exercises stick / slip (mu' down to -0.02 s/m)


def test_run_bench_fused_equals_generic(monkeypatch):
    """Every reported field, linear + polynomial + table + Stribeck laws, with escalation."""
    rng = np.random.default_rng(7)
    laws = (_random_laws("linear", 4, rng) + _random_laws("polynomial", 2, rng)
            + _random_laws("table", 2, rng) + _random_laws("stribeck", 2, rng))
    cases = [BenchCase("r", f"{k}", law, float(w) * RPM)
             for k, (law, w) in enumerate(zip(laws, rng.choice([200.0, 500.0, 800.0], len(laws))))]
    fast = run_bench(cases, traces=False)
    monkeypatch.setattr(bench_run, "_FUSED", False)
    slow = run_bench(cases, traces=False)
    for a, b in zip(fast.cases, slow.cases):
        ra, rb = a.to_record(), b.to_record()
        for key, va in ra.items():
            vb = rb[key]
            if isinstance(va, float) and math.isfinite(va):
                # round-off of the angles (< 1e-9 rad, above) through the fits
                assert va == pytest.approx(vb, rel=1e-7, abs=1e-9), (a.condition, key)
            elif isinstance(va, float):
                assert not math.isfinite(vb), (a.condition, key)
            elif key not in ("note", "flag"):
                assert va == vb, (a.condition, key)
        assert [h.diverged for h in a.history] == [h.diverged for h in b.history]


def test_fused_r_and_divergence_against_the_reference_solver():
    """R and the divergence decision of the fused path against DOP853 + the same fit."""
    rng = np.random.default_rng(11)
    laws = [LinearFriction(0.45, float(g)) for g in rng.uniform(-0.012, 0.008, 3)]
    laws.append(PolynomialFriction((0.45, -0.02, 0.0018)))
    damps = [0.066, 0.231, 0.363, 0.099]
    for law, c in zip(laws, damps):
        (case,) = run_bench([BenchCase("ref", "x", law)], damping=c, traces=False).cases
        p = PARAMS.with_(machine_damping=c)
        res = simulate(bench_network(law, p), t_end=WINDOWS.end, output_interval=1e-3)
        stuck = [e.time for e in res.events_of("clutch", "stick") if e.time <= WINDOWS.open_start]
        assert bool(stuck) == case.stuck
        if stuck:
            assert case.diverged
            continue
        coupled = damping_sinusoid_fit(res.t, res["disc.phi"], p.inertia, window=WINDOWS.coupled)
        free = damping_sinusoid_fit(res.t, res["disc.phi"], p.inertia, window=WINDOWS.free)
        assert (coupled.damping < 0) == case.diverged
        # RK4 at 1 ms against DOP853 at 1e-10: both resolve the slip dynamics far better than
        # 1e-5 N m s/rad (the thesis-figure test's bound)
        assert case.C_coupled == pytest.approx(coupled.damping, abs=1e-5)
        assert case.R == pytest.approx(-(coupled.damping - free.damping), abs=1e-5)


class _UserLaw(LinearFriction):
    """A law kind the fused kernel does not know (a subclass may change mu(v))."""


def test_unknown_law_kinds_fall_back_to_the_generic_kernel():
    law = _UserLaw(0.45, -0.003)
    assert not covers([law]) and covers([LinearFriction(0.45, -0.003)])
    (a,) = run_bench([BenchCase("u", "user", law)], damping=0.231, traces=False).cases
    (b,) = run_bench([BenchCase("u", "plain", LinearFriction(0.45, -0.003))], damping=0.231, traces=False).cases
    assert a.R == pytest.approx(b.R, abs=1e-9)  # same law, the other kernel: round-off


def test_traces_come_with_the_fused_path():
    result = run_bench([BenchCase("t", "x", LinearFriction(0.5, -0.003))], damping=0.231)
    assert result.metadata["traces_rerun"]
    tr = result.traces[0]
    assert tr.t.size == round(WINDOWS.end / 1e-3) + 1 and np.all(tr.mode[(tr.t > 0.4) & (tr.t < 2.3)] == -1)


def test_coarser_step_error_is_measured():
    """dt = 2 ms with the angle every 10 ms (the 60,000-engagement benchmark's setting).

    Linear laws over the thesis's spread at the design limit: R against the closed form
    -i F_n r_m^2 mu' and against dt = 1 ms. Measured: 1.4e-6 N m s/rad at 2 ms over
    60,000 engagements (BENCHMARKS.md); RK4's numerical damping grows as dt^4, so 2e-5
    bounds it with a margin and stays far inside the issue's 0.002 N m s/rad and the
    1e-4 of the linear-law test.
    """
    g = np.linspace(-0.01, 0.01, 21)
    cases = [BenchCase("s", f"{x:+.4f}", LinearFriction(0.43, float(x))) for x in g]
    coarse = run_bench(cases, damping=0.363, traces=False, dt=2e-3, output_interval=1e-2)
    fine = run_bench(cases, damping=0.363, traces=False, dt=1e-3, output_interval=2e-3)
    Rc = np.array([c.R for c in coarse.cases])
    Rf = np.array([c.R for c in fine.cases])
    assert np.all(np.isfinite(Rc))
    assert np.max(np.abs(Rc + FACTOR * g)) < 2e-5
    assert np.max(np.abs(Rc - Rf)) < 2e-5
    assert np.max(np.abs(Rf + FACTOR * g)) < 1e-6  # RK4 at 1 ms: ~1e-8 N m s/rad (test_bench_linear_laws)


def test_concurrent_calls_from_threads_give_the_serial_results():
    """run_bench from several Python threads at once (e.g. a threaded Dask worker)."""
    from concurrent.futures import ThreadPoolExecutor

    groups = [[BenchCase("c", f"{k}", LinearFriction(0.45, float(g))) for g in np.linspace(-0.01, 0.01, 8)]
              for k in range(3)]
    serial = [[c.R for c in run_bench(cases, damping=0.231, traces=False).cases] for cases in groups]
    with ThreadPoolExecutor(3) as pool:
        threaded = list(pool.map(lambda cases: [c.R for c in run_bench(cases, damping=0.231, traces=False).cases],
                                 groups))
    assert threaded == serial  # bit for bit: the same kernels on the same inputs


def test_large_programmes_run_in_blocks_with_the_same_results(monkeypatch):
    """Blocks bound the recorded angle's memory; members are independent, so R is unchanged."""
    cases = [BenchCase("b", f"{g:+.4f}", LinearFriction(0.45, float(g))) for g in np.linspace(-0.01, 0.01, 9)]
    whole = run_bench(cases, traces=False)
    calls = []
    monkeypatch.setattr(bench_run, "_BLOCK_MIN", 10)
    monkeypatch.setattr(bench_run, "_BLOCK_BYTES", 1.0)
    blocked = run_bench(cases, traces=False, progress=lambda done, total: calls.append((done, total)))
    assert blocked.metadata["batches"] == whole.metadata["batches"] == [99]
    assert blocked.metadata["kernel_batches"] == 10 and whole.metadata["kernel_batches"] == 1  # 99 = 9 x 10 + 9
    assert [c.R for c in blocked.cases] == [c.R for c in whole.cases]  # bit for bit
    assert [c.level for c in blocked.cases] == [c.level for c in whole.cases]
    assert calls[-1] == (99, 99) and all(t == 99 for _, t in calls)


def test_fused_path_takes_the_bench_parameters_and_protocol(monkeypatch):
    """Non-default bench (inertia, stiffness, radius, surfaces, force) and protocol steps."""
    from judderlab.bench import Open, Ramp, RingDown, Slip

    params = BenchParameters(inertia=0.05, stiffness=140.0, mean_radius=0.09, surfaces=4, normal_force=1500.0)
    protocol = EngagementProtocol((Ramp(0.25, force=1200.0), Slip(1.5, 0.12), Open(0.02), RingDown(1.6, 0.04)))
    cases = [BenchCase("p", f"{g:+.3f}", LinearFriction(0.4, float(g)), 600 * RPM) for g in (-0.006, -0.001, 0.004)]
    cases.append(BenchCase("p", "table", TableFriction((0.0, 3.0, 8.0), (0.45, 0.44, 0.43)), 600 * RPM))
    kw = dict(parameters=params, protocol=protocol, traces=False, dt=1e-3, output_interval=2e-3)
    fast = run_bench(cases, **kw)
    monkeypatch.setattr(bench_run, "_FUSED", False)
    slow = run_bench(cases, **kw)
    for a, b in zip(fast.cases, slow.cases):
        assert a.level == b.level and a.diverged == b.diverged and a.stuck == b.stuck
        assert a.R == pytest.approx(b.R, abs=1e-9)  # round-off, as above
        assert a.C_free == pytest.approx(b.C_free, abs=1e-9)
    # and the physics: i F r_m^2 with this bench's numbers (the ramp's 1200 N)
    lin = [c for c in fast.cases if c.condition != "table" and c.converged]
    assert lin and all(abs(c.R - (-4 * 1200.0 * 0.09**2 * c.dmu_dv)) < 1e-4 for c in lin)


@pytest.mark.parametrize("force", ["on", "off", "mixed"])
@pytest.mark.parametrize("way", [0, 1, -1])
def test_the_steps_of_every_member_open_or_sliding_one_way_are_the_general_step_to_the_bit(way, force):
    # _jlb_rk4_free (every clutch open: the ring-down) and _jlb_rk4_sliding (every member
    # sliding the same way) replace _jlb_rk4_linear there: on seeded random states, forces
    # and laws (falling and rising, mu clamped at 0 for some) every output array equals the
    # general step's bit for bit, NaN and the flags included (no tolerance: the same values).
    # The kernel takes the free step whenever every clutch is open (n_free == nb), the normal
    # force on or off, so it is checked with random forces too, not only F = 0 (where the
    # general step's friction torque is -0.0 for want of a force as well as of a sign): its
    # one precondition on them is the caller's, forces max(F_n, 0) >= 0.
    from judderlab.bench._fused_kernel import for_registered_laws

    k = for_registered_laws()
    rng = np.random.default_rng(17 + way + {"on": 0, "off": 100, "mixed": 200}[force])
    nb = 203  # not a multiple of the vector width
    Wm = rng.uniform(10.0, 90.0, nb)
    C = rng.uniform(0.0, 0.4, nb)
    lp = np.ascontiguousarray(np.stack([rng.uniform(0.05, 0.6, nb), rng.uniform(-0.05, 0.02, nb)]))
    theta0 = rng.normal(1.5, 0.5, nb)
    w0 = Wm * rng.uniform(0.0, 1.5, nb)
    w0[:3] = [math.nan, 1e9, Wm[2]]  # a diverged, a too fast and one at w_rel = 0
    F = {"on": tuple(rng.uniform(0.0, 1800.0, 3)), "off": (0.0, 0.0, 0.0),
         "mixed": (float(rng.uniform(0.0, 1800.0)), 0.0, 1e7)}[force]  # mixed: a stage at 0 N, one far too high
    assert min(F) >= 0.0  # the caller's Fp0, Fph, Fpl: max(F_n, 0)
    mode = np.full(nb, 2 if way == 0 else way, dtype=np.int64)
    consts = (1e-3, float(PARAMS.stiffness), float(PARAMS.surfaces * PARAMS.mean_radius), float(PARAMS.mean_radius),
              1.0 / float(PARAMS.inertia))

    def outputs():
        return [theta0.copy(), w0.copy(), np.zeros(nb), np.zeros(nb, dtype=np.int64), np.full(nb, 0.1), np.zeros(nb)]

    ref = outputs()
    n_ref = k._jlb_rk4_linear(*consts, Wm, C, lp, *F, 1e4, ref[0], ref[1], mode, ref[2], ref[3], ref[4], ref[5])
    got = outputs()
    if way == 0:
        irm = consts[2]
        n_got = k._jlb_rk4_free(*consts, Wm, C, lp, -0.0 * irm * F[0], 1e4, got[0], got[1], got[2], got[3], got[4],
                                got[5])
    else:
        n_got = k._jlb_rk4_sliding(*consts, Wm, C, lp, *F, 1e4, got[0], got[1], float(way), 1.0, got[2], got[3],
                                   got[4], got[5], *(np.full(nb, math.nan) for _ in range(6)), lp[1] * consts[3])
    assert n_got == n_ref
    for r, g in zip(ref, got):
        assert r.tobytes() == g.tobytes()
    if way == 0 and force != "off":  # with a force a clutch not open changes the states (at F = 0 only mu_min, flag)
        sliding = mode.copy()
        sliding[10] = 1
        other = outputs()
        k._jlb_rk4_linear(*consts, Wm, C, lp, *F, 1e4, other[0], other[1], sliding, *other[2:])
        assert other[1].tobytes() != got[1].tobytes()
