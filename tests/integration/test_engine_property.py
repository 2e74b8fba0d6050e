"""Property-based cross-check: the reference solver against the batch kernel on random networks.

Hypothesis draws networks of 2-6 inertias joined by clutches, brakes, spring-dampers,
dampers and ideal gears (a random tree of the constraint elements, so stuck clutches
never close a loop, plus extra spring-dampers and dampers), optionally hung on ground
or on a speed-driven motor node, driven by torque sources with steps, ramps, sines
crossing zero and sums, with clamp loads that close, open and re-close the clutches
(steps, ramps, tables, sines crossing zero), and static friction laws (linear with
mu > 0 over the speeds reached, Stribeck, polynomial, table). Each network is run
for ``T_END`` on both solvers and must satisfy:

1. the reference solver runs to the end (status ok: no stall, issue 14 item 1);
2. the batch kernel runs to the end too;
3. the same sequence of (kind, mode) switches per clutch;
4. event times within ``EVENT_TIME_TOL`` (1e-5 s) of each other;
5. node speeds within ``SPEED_TOL_TIME`` (below) times the run's largest node
   acceleration at every output time;
6. the energy balance W_sources = dKE + dPE + E_damper + sum E_clutch closed on
   both, within ``ENERGY_RTOL`` of the run's energy scale;
7. on the reference: a stuck clutch's torque within its static capacity, a free
   clutch transmits nothing, a sliding one i F_n r_m mu(v).

Near a decision threshold the two solvers may legitimately decide differently (the
kernel decides on its own RK4 state, which differs from the reference's by the
integration error): a sliding clutch whose |w_rel| comes within ``MARGIN_STEPS`` steps
of relative acceleration of zero without crossing, a stuck one whose torque comes within
as much of its capacity without breaking away, a clutch that closes at such a small
|w_rel|, or a stick or slip episode shorter than ``MARGIN_STEPS`` steps. Where the two
part at such a decision (:func:`ambiguity`) the example is compared up to that point
only; any other parting fails. (None of the ci examples parts at all today.)

Profiles (``HYPOTHESIS_PROFILE``, default ``ci``): ``ci`` - 25 examples, no deadline (a
reference run takes 0.2-2 s), ~1 min on a 2-core machine; ``nightly`` - 400 examples.
Every profile draws from the fixed seed 14 (``@seed``), has no example database
(``database=None``: a ``.hypothesis`` folder in a working tree replays nothing, so a
fresh clone and a working tree run the same examples) and
descends from Hypothesis's own ``default`` profile, not from whatever profile another
suite loaded first (the fuzz suite loads its own ``ci``); ``ci`` and ``dev`` do not
shrink. Hypothesis also mixes into 5 % of its draws constants harvested from the local
modules imported (so the examples would differ with the other test files collected in
the same process and with the source text); :func:`_no_local_constants` empties that
harvest while this module runs::

    HYPOTHESIS_PROFILE=nightly .venv/bin/python -m pytest -q tests/integration/test_engine_property.py

A failing example is printed as a ``spec`` literal; it becomes a regression test by
adding it to ``REGRESSIONS`` below.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, event, given, note, seed, settings
from hypothesis import strategies as st

from judderlab.drivetrain import (
    GROUND,
    Brake,
    Clutch,
    Constant,
    Damper,
    Gear,
    Inertia,
    Network,
    Ramp,
    Sine,
    SpeedSource,
    SpringDamper,
    Step,
    Sum,
    Table,
    TorqueSource,
    simulate,
)
from judderlab.drivetrain.reference import FORCE_ATOL
from judderlab.friction import LinearFriction, PolynomialFriction, StribeckFriction, TableFriction

T_END = 1.0  # [s] long enough for several closings, stick-slip cycles and openings
OUTPUT = 1e-3  # [s] output interval; the kernel's default step is then min(1 ms, stable step)

#: Event-time tolerance [s]. The batch kernel locates every event inside its step
#: (Illinois on the event function of the member re-stepped by RK4, issue 14 item 2), so
#: its event times differ from the reference's by the RK4 state error over the event
#: function's slope: ~1e-8 s on the examples (docs/engine.md); 1e-5 s, the issue's
#: requirement, leaves room for the shallow crossings random networks produce. (Before
#: the in-step localisation the kernel switched at step ends and this was 2 dt.)
EVENT_TIME_TOL = 1e-5
#: Conditioning margin, in kernel steps: a decision closer than this many steps (of the
#: run's largest relative acceleration, or rate of change of the excess torque) to its
#: threshold may go either way on the kernel, whose decisions are up to one step late;
#: 5 steps leave a factor 5 over that.
MARGIN_STEPS = 5.0
#: Speed tolerance [s], in units of the run's largest node acceleration a_max [rad/s^2]:
#: a switch located up to EVENT_TIME_TOL away from the reference's leaves a speed error of
#: at most (jump of acceleration) * EVENT_TIME_TOL <= 2 a_max EVENT_TIME_TOL; RK4's own
#: error between switches, (omega dt)^4 with omega <= 90 rad/s here, is far below that.
#: Measured on the ci examples and the regressions (2026-12-17): at most 1.1e-6 dt a_max
#: (3.0e-7 rad/s), event times within 2.8e-9 s. (Before the in-step localisation the kernel
#: switched up to a step late and this was 4 dt a_max, 200 times wider.)
SPEED_TOL_TIME = 2.0 * EVENT_TIME_TOL
#: Energy balance, relative to the run's energy scale (largest of |W_sources|, sum E_clutch,
#: E_damper and the kinetic and spring energy ranges): the reference integrates every
#: energy as a state at rtol = atol = 1e-10 with located switches, 1e-7 is generous; the
#: kernel integrates them with RK4 in the same stages as the motion and books the kinetic
#: energy a lock-up projection removes as dissipation, so its balance is closed to RK4
#: accuracy (at most 6.5e-8 of the scale on the ci examples and the regressions,
#: 2026-12-17; the reference 6.1e-8); 1e-4 keeps a factor 10 below the 0.1 % requirement.
ENERGY_RTOL = {"reference": 1e-7, "batch": 1e-4}
#: Absolute floor of the energy balance [J]: the reference's atol = 1e-10 on each
#: integrated energy, over the ~100 restarts of a run with many switches.
ENERGY_ATOL = 1e-8
#: Smallest friction coefficient a generated law may reach over the speeds of the run [-]:
#: the issue's laws are kept positive (a negative mu drives the clutch the wrong way).
MU_MIN = 0.02

# own profile names (the fuzz suite registers and loads "ci" / "nightly" globally); every
# setting that matters is given explicitly, so neither suite's default leaks into the other
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci")
_COMMON = dict(parent=settings.get_profile("default"), database=None, deadline=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large])
# ci: no shrinking (a failure is reported as generated; shrink with the nightly profile)
settings.register_profile("engine-ci", max_examples=25, derandomize=True, phases=[Phase.explicit, Phase.generate],
                          **_COMMON)
settings.register_profile("engine-nightly", max_examples=400, derandomize=False, **_COMMON)
# "dev": the ci examples without shrinking, to see every failing example quickly
settings.register_profile("engine-dev", max_examples=25, derandomize=True, phases=[Phase.explicit, Phase.generate],
                          **_COMMON)
SETTINGS = settings.get_profile({"nightly": "engine-nightly", "dev": "engine-dev"}.get(PROFILE, "engine-ci"))


# --- specs: plain data, so that a shrunk case prints as a literal -------------------------
def build_signal(s):
    kind, *p = s
    if kind == "const":
        return Constant(p[0])
    if kind == "step":
        return Step(height=p[0], offset=p[1], start=p[2])
    if kind == "ramp":
        return Ramp(height=p[0], duration=p[1], offset=p[2], start=p[3])
    if kind == "sine":
        return Sine(amplitude=p[0], frequency=p[1], phase=p[2], offset=p[3])
    if kind == "table":
        return Table(tuple(p[0]), tuple(p[1]))
    if kind == "sum":
        return Sum(tuple(build_signal(x) for x in p))
    raise ValueError(kind)


def build_law(s):
    kind, *p = s
    if kind == "linear":
        return LinearFriction(p[0], p[1])
    if kind == "stribeck":
        return StribeckFriction(p[0], p[1], p[2])
    if kind == "polynomial":
        return PolynomialFriction(tuple(p))
    if kind == "table":
        return TableFriction(tuple(p[0]), tuple(p[1]))
    raise ValueError(kind)


def build_network(spec):
    """The Network of a spec dict (see :func:`network_specs`)."""
    comps = [Inertia(f"J{i}", J, w0=w0) for i, (J, w0) in enumerate(spec["inertias"])]
    if spec["root"] == "motor":
        comps.append(SpeedSource("motor_src", "motor", build_signal(spec["motor_speed"])))
    for k, (kind, a, b, p) in enumerate(spec["edges"]):
        name = f"{kind}{k}"
        if kind == "clutch":
            comps.append(Clutch(name, a, b, build_signal(p["force"]), build_law(p["law"]), p["r_m"],
                                surfaces=p["surfaces"], peak=p["peak"]))
        elif kind == "brake":
            comps.append(Brake(name, b, build_signal(p["force"]), build_law(p["law"]), p["r_m"],
                               surfaces=p["surfaces"], peak=p["peak"]))
        elif kind == "spring":
            comps.append(SpringDamper(name, a, b, stiffness=p["k"], damping=p["c"]))
        elif kind == "damper":
            comps.append(Damper(name, b, p["c"]))
        elif kind == "gear":
            comps.append(Gear(name, a, b, p["ratio"]))
    for k, (node, sig) in enumerate(spec["sources"]):
        comps.append(TorqueSource(f"T{k}", node, build_signal(sig)))
    return Network(tuple(comps))


def _f(lo, hi):
    """Floats on a grid of 1e-4 (3 significant digits above 1): shrunk cases print short."""
    return st.floats(lo, hi, allow_nan=False).map(lambda x: min(max(float(f"{round(x, 4):.3g}"), lo), hi))


def _t(lo, hi):
    """Times [s] (signal starts, ramp durations) on the 1 ms step grid: the kernel integrates a
    torque or speed breakpoint exactly only on its grid and does not locate one inside a
    step (docs/engine.md), so an off-grid time would test that stated limit (an error of
    order dt x the jump), not the agreement of the two solvers. (_f's 3 significant
    digits put a time below 0.1 s off the grid, e.g. a step at 0.0728 s.)"""
    return _f(lo, hi).map(lambda x: min(max(round(x, 3), lo), hi))


def torque_signals():
    amp = _f(1.0, 40.0)
    start = _t(0.05, 0.9)
    base = st.one_of(
        st.tuples(st.just("const"), _f(-30.0, 30.0)),
        st.tuples(st.just("step"), _f(-40.0, 40.0), _f(-20.0, 20.0), start),
        st.tuples(st.just("ramp"), _f(-40.0, 40.0), _t(0.05, 0.5), _f(-20.0, 20.0), start),
        # sines crossing zero: |offset| < amplitude
        st.tuples(amp, _f(0.5, 8.0), _f(0.0, 6.28), _f(-0.8, 0.8)).map(
            lambda p: ("sine", p[0], p[1], p[2], float(f"{p[3] * p[0]:.3g}"))),
    )
    return st.one_of(base, st.tuples(st.just("sum"), base, base))


def force_signals():
    """Clamp loads [N] that close, open and re-close: steps up and down, ramps, tables to
    zero and back, sines crossing zero (the clutch is free while F_n <= 0)."""
    level = _f(50.0, 1500.0)
    start = _t(0.05, 0.9)
    return st.one_of(
        st.tuples(st.just("const"), level),
        st.tuples(st.just("step"), level, st.just(0.0), start),  # closes at start
        level.flatmap(lambda F: st.tuples(st.just("step"), st.just(-F), st.just(F), start)),  # opens at start
        st.tuples(st.just("ramp"), level, _t(0.02, 0.5), st.just(0.0), start),  # closes from F = 0
        level.flatmap(lambda F: st.tuples(st.just("ramp"), st.just(-F), _t(0.05, 0.5), st.just(F), start)),
        st.tuples(level, _f(0.1, 0.5), st.sampled_from([0.2, 0.5])).map(  # closed, open, closed again
            lambda p: ("table", (0.0, p[1], p[1] + 0.05, p[1] + p[2], p[1] + p[2] + 0.05),
                       (p[0], p[0], 0.0, 0.0, p[0]))),
        st.tuples(level, _f(0.5, 3.0), _f(0.0, 6.28), _f(-0.8, 0.8)).map(
            lambda p: ("sine", p[0], p[1], p[2], float(f"{p[3] * p[0]:.3g}"))),
    )


def laws():
    mu0 = _f(0.2, 0.6)
    return st.one_of(
        st.tuples(st.just("linear"), mu0, _f(-0.02, 0.02)),
        st.tuples(st.just("stribeck"), _f(0.2, 0.45), _f(0.0, 0.15), _f(0.2, 3.0)).map(
            lambda p: ("stribeck", p[1], float(f"{p[1] + p[2]:.3g}"), p[3])),
        st.tuples(st.just("polynomial"), mu0, _f(-0.02, 0.02), _f(0.0, 0.002)),
        st.tuples(mu0, _f(0.5, 5.0), _f(-0.1, 0.1), _f(-0.1, 0.1)).map(
            lambda p: ("table", (0.0, p[1], 2 * p[1]),
                       (p[0], float(f"{p[0] + p[2]:.3g}"), float(f"{p[0] + p[2] + p[3]:.3g}")))),
    )


def clutch_params():
    return st.fixed_dictionaries(dict(
        force=force_signals(), law=laws(), r_m=_f(0.05, 0.2), surfaces=st.sampled_from([1, 2]),
        peak=st.one_of(st.just(1.0), _f(1.0, 1.5))))


@st.composite
def network_specs(draw):
    """A random network spec: inertias J0..Jn-1, a tree of constraint elements, extras."""
    n = draw(st.integers(2, 6))
    root = draw(st.sampled_from(["ground", "ground", "motor", None]))
    nodes = [f"J{i}" for i in range(n)] + ([GROUND if root == "ground" else "motor"] if root else [])
    order = draw(st.permutations(nodes))
    edges = []
    for i in range(1, len(order)):
        a, b = order[draw(st.integers(0, i - 1))], order[i]
        if b in (GROUND, "motor"):
            a, b = b, a
        if a == GROUND:
            kind = draw(st.sampled_from(["brake", "brake", "spring", "damper"]))
        elif a == "motor":
            kind = draw(st.sampled_from(["clutch", "clutch", "spring"]))
        else:
            kind = draw(st.sampled_from(["clutch", "clutch", "clutch", "spring", "gear"]))
        if kind in ("clutch", "brake"):
            p = draw(clutch_params())
        elif kind == "spring":
            p = dict(k=draw(_f(0.0, 200.0)), c=draw(_f(0.0, 2.0)))
        elif kind == "damper":
            p = dict(c=draw(_f(0.01, 1.0)))
        else:
            p = dict(ratio=draw(st.sampled_from([-2.0, -0.5, 0.5, 1.5, 3.0])))
        edges.append((kind, a, b, p))
    assume(any(e[0] in ("clutch", "brake") for e in edges))
    inertia_nodes = [f"J{i}" for i in range(n)]
    for _ in range(draw(st.integers(0, 2))):  # extras: no constraint, loops allowed
        if draw(st.booleans()):
            a, b = draw(st.permutations(inertia_nodes))[:2]
            edges.append(("spring", a, b, dict(k=draw(_f(0.0, 100.0)), c=draw(_f(0.0, 1.0)))))
        else:
            edges.append(("damper", GROUND, draw(st.sampled_from(inertia_nodes)), dict(c=draw(_f(0.01, 0.5)))))
    # initial speeds: one per gear cluster (the others follow through the gears, given as 0)
    parent = {x: x for x in inertia_nodes}

    def find(x):
        while parent[x] != x:
            x = parent[x]
        return x

    for kind, a, b, _ in edges:
        if kind == "gear":
            parent[find(b)] = find(a)
    seen, inertias = set(), []
    for name in inertia_nodes:
        first = find(name) not in seen
        seen.add(find(name))
        w0 = draw(st.one_of(st.just(0.0), _f(-20.0, 20.0))) if first else 0.0
        inertias.append((draw(_f(0.05, 1.0)), w0))
    sources = [(draw(st.sampled_from(inertia_nodes)), draw(torque_signals())) for _ in range(draw(st.integers(1, 3)))]
    spec = dict(inertias=inertias, root=root, edges=edges, sources=sources)
    if root == "motor":
        spec["motor_speed"] = draw(st.one_of(
            st.tuples(st.just("const"), _f(-30.0, 30.0)),
            st.tuples(st.just("ramp"), _f(-30.0, 30.0), _t(0.1, 0.8), _f(-10.0, 10.0), _t(0.0, 0.5)),
            st.tuples(_f(5.0, 20.0), _f(0.5, 3.0), _f(0.0, 6.28), _f(-0.8, 0.8)).map(
                lambda p: ("sine", p[0], p[1], p[2], float(f"{p[3] * p[0]:.3g}")))))
    return spec


@pytest.fixture(scope="module", autouse=True)
def _no_local_constants():
    """The same examples whatever else is imported: Hypothesis (>= 6.1xx) mixes into its draws,
    with probability 5 % each, constants it harvests from every local module in
    ``sys.modules`` (here the judderlab sources), so the examples changed with the set of
    test files collected in the same process (a single file, ``make test``'s xdist
    workers, ...) and with the source text (a working tree with other edits against a
    fresh clone) - the run-to-run difference a fresh-clone CI run met. While this module
    runs, the harvest is empty (Hypothesis's own global constants stay) and its cache of
    constant pools is cleared on entry and exit. Private API: if it moves, nothing is
    patched and the examples may depend on the imports again."""
    try:
        from hypothesis.internal.conjecture import providers
        from hypothesis.internal.constants_ast import Constants

        pools = providers.CONSTANTS_CACHE.cache
        providers._get_local_constants  # noqa: B018 (present in this Hypothesis)
    except (ImportError, AttributeError):
        yield
        return
    empty = Constants()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(providers, "_get_local_constants", lambda: empty)
        pools.clear()
        yield
        pools.clear()


def _note(text, what=None):
    """hypothesis note / event inside a given-test; nothing in the plain regression tests."""
    from hypothesis.control import currently_in_test_context

    if currently_in_test_context():
        note(text)
        if what:
            event(what)


def _assume(condition, why):
    """hypothesis.assume inside a given-test; in a plain regression test the case must meet
    it (a regression that no longer qualifies fails rather than passing without a check)."""
    from hypothesis.control import currently_in_test_context

    if currently_in_test_context():
        assume(condition)
    else:
        assert condition, why


# --- checks --------------------------------------------------------------------------------
def energy_residual(net, res):
    """max |W - dKE - dPE - E_damper - sum E_clutch| [J] and the run's energy scale [J]."""
    ke = np.zeros_like(res.t)
    pe = np.zeros_like(res.t)
    for c in net.components:
        if isinstance(c, Inertia):
            ke += 0.5 * c.J * res[f"{c.name}.w"] ** 2
        elif isinstance(c, SpringDamper):
            pa = 0.0 if c.a == GROUND else res[f"{c.a}.phi"]
            pb = 0.0 if c.b == GROUND else res[f"{c.b}.phi"]
            pe += 0.5 * c.stiffness * (pb - pa - c.phi_rel0) ** 2
    e_cl = sum(res[f"{c.name}.E"] for c in net.clutches)
    resid = res["W_sources"] - (ke - ke[0]) - (pe - pe[0]) - res["E_damper"] - e_cl
    scale = max(float(np.max(np.abs(res["W_sources"]))), float(e_cl[-1]), float(res["E_damper"][-1]),
                float(np.ptp(ke)), float(np.ptp(pe)), 1e-3)
    return float(np.max(np.abs(resid))), scale


def _speed_names(res):
    return [k for k in res.columns if k.endswith(".w")]


def _first_divergence(net, ref, bat):
    """(time [s], clutch name) of the earliest switch that differs in kind or mode, or (inf, None)."""
    first = (math.inf, None)
    for cl in net.clutches:
        er, eb = ref.events_of(cl.name), kernel_events(bat, cl.name)
        for k in range(max(len(er), len(eb))):
            a = er[k] if k < len(er) else None
            b = eb[k] if k < len(eb) else None
            if a is None or b is None or (a.kind, a.mode) != (b.kind, b.mode):
                t = min(e.time for e in (a, b) if e is not None)
                first = min(first, (t, cl.name))
                break
    return first


def ambiguity(net, ref, bat, t_div, name, dt):
    """Why the two solvers may legitimately differ at the switch of ``name`` at ``t_div``, or None.

    The kernel decides at step ends on a state that differs from the reference's by the
    error its earlier (up to a step late) switches left, e_w in w_rel and e_tau in a stuck
    clutch's torque (measured before t_div); a decision whose margin in the reference is
    within MARGIN_STEPS times (that error + one step of the local rate) may go either way.
    """
    cl = next(c for c in net.clutches if c.name == name)
    t = ref.t
    span = MARGIN_STEPS * dt
    before = t < t_div - dt
    win = (t >= t_div - span) & (t <= t_div + span)
    if not win.any():
        win = np.abs(t - t_div) == np.min(np.abs(t - t_div))
    w_ref, w_bat = ref[f"{name}.w_rel"], bat[f"{name}.w_rel"]
    e_w = float(np.max(np.abs(w_bat - w_ref)[before], initial=0.0))
    a_rel = np.abs(np.gradient(w_ref, t))
    d_w = MARGIN_STEPS * (e_w + dt * float(np.max(a_rel[win])))
    for res in (ref, bat):  # 1. a stick or slip episode shorter than the margin
        times = [e.time for e in (res.events_of(name) if res is ref else kernel_events(bat, name))]
        if any(b - a < span and abs(a - t_div) < 2 * span for a, b in zip(times, times[1:])):
            return f"{name}: two switches within {MARGIN_STEPS:g} steps near t = {t_div:.4f} s"
    mode = ref[f"{name}.mode"][win]
    if np.any(np.abs(mode) == 1) or np.any(mode == 2):  # 2. sliding or closing near w_rel = 0
        if float(np.min(np.abs(w_ref[win]))) < d_w:
            return f"{name}: |w_rel| within {d_w:.3g} rad/s of zero near t = {t_div:.4f} s"
    if np.any(mode == 0):  # 3. stuck near its capacity
        cap = cl.peak * cl.surfaces * np.maximum(ref[f"{name}.F_n"], 0.0) * cl.mean_radius * float(cl.friction.mu(0.0))
        excess = np.abs(ref[f"{name}.tau"]) - cap
        both = before & (ref[f"{name}.mode"] == 0) & (bat[f"{name}.mode"] == 0)
        e_tau = float(np.max(np.abs(bat[f"{name}.tau"] - ref[f"{name}.tau"])[both], initial=0.0))
        rate = np.abs(np.gradient(excess, t))
        d_e = MARGIN_STEPS * (e_tau + dt * float(np.max(rate[win])))
        if float(np.max(excess[win])) > -d_e:
            return f"{name}: held torque within {d_e:.3g} N*m of its capacity near t = {t_div:.4f} s"
    return None


def mu_low(net, res):
    """Smallest mu over 0 .. 1.2 x the fastest sliding speed of each clutch [-]."""
    low = math.inf
    for cl in net.clutches:
        v = float(np.max(np.abs(res[f"{cl.name}.v"]), initial=0.0))
        low = min(low, float(np.min(cl.friction.mu(np.linspace(0.0, 1.2 * v + 1e-3, 200)))))
    return low


def check_reference_invariants(net, ref):
    for cl in net.clutches:
        mode, tau, F = ref[f"{cl.name}.mode"], ref[f"{cl.name}.tau"], ref[f"{cl.name}.F_n"]
        cap = cl.peak * cl.surfaces * np.maximum(F, 0.0) * cl.mean_radius * float(cl.friction.mu(0.0))
        stuck, free, slide = mode == 0, mode == 2, np.abs(mode) == 1
        # the constraint torque is solved, not integrated: within capacity to 1e-9 relative
        assert np.all(np.abs(tau[stuck]) <= cap[stuck] * (1 + 1e-9) + 1e-9), cl.name
        np.testing.assert_array_equal(tau[free], 0.0, err_msg=cl.name)
        assert np.all(F[free] <= FORCE_ATOL), cl.name  # free only while the force is off
        v = ref[f"{cl.name}.v"][slide]
        expected = -mode[slide] * cl.surfaces * F[slide] * cl.mean_radius * np.maximum(cl.friction.mu(v), 0.0)
        np.testing.assert_allclose(tau[slide], expected, rtol=1e-12, atol=1e-12, err_msg=cl.name)


def kernel_events(bat, name):
    """The batch kernel's events of one clutch (one place to undo a known kernel deviation;
    none today: the two found by this suite - a closing at zero slip that cannot hold
    logged as ``reverse`` at t = 0 and as ``close`` 0 + ``breakaway`` later - were fixed in
    the kernel with its in-step event localisation and are covered by
    tests/unit/drivetrain/test_engine_transitions.py)."""
    return bat.events_of(name)


def cross_check(spec):
    """Run both solvers on one spec and assert the properties of the module docstring.

    Returns the reference and batch results and, when their switches part at a decision
    near its threshold (see :func:`ambiguity`), the time they part [s] (else inf).
    """
    net = build_network(spec)
    ref = simulate(net, t_end=T_END, output_interval=OUTPUT, solver="reference")
    # 1. every generated network runs to the end on the reference solver
    assert ref.status == "ok", ref.message
    check_reference_invariants(net, ref)  # 7.
    _assume(mu_low(net, ref) > MU_MIN, f"mu falls below {MU_MIN} over the speeds reached")
    bat = simulate(net, t_end=T_END, output_interval=OUTPUT, solver="batch")
    dt = bat.metadata["dt"]
    # 2. the kernel runs to the end too
    assert bat.status == "ok", bat.message
    # 6. energy balance on both, over the whole run
    for res in (ref, bat):
        resid, scale = energy_residual(net, res)
        solver = res.metadata["solver"]
        assert resid <= ENERGY_RTOL[solver] * scale + ENERGY_ATOL, (solver, resid, scale)
    # 3. the same switches per clutch - up to a decision that is ambiguous within the step
    t_div, name = _first_divergence(net, ref, bat)
    if name is not None:
        why = ambiguity(net, ref, bat, t_div, name, dt)
        seqs = {c.name: ([(round(e.time, 6), e.kind, e.mode) for e in ref.events_of(c.name)],
                         [(round(e.time, 6), e.kind, e.mode) for e in kernel_events(bat, c.name)])
                for c in net.clutches}
        assert why is not None, (f"{name} switches differently at t = {t_div:.6f} s, clear of any threshold "
                                 f"(reference, batch): {seqs}")
        _note(f"solvers part at an ambiguous decision: {why}", "parts at an ambiguous decision")
    else:
        _note("same switches throughout", "same switches throughout")
    # 4. the times of the switches before that
    for cl in net.clutches:
        pairs = [(a.time, b.time) for a, b in zip(ref.events_of(cl.name), kernel_events(bat, cl.name))
                 if min(a.time, b.time) < t_div]
        if pairs:
            r, b = np.asarray(pairs).T
            np.testing.assert_allclose(b, r, rtol=0, atol=EVENT_TIME_TOL, err_msg=f"{cl.name} event times")
    # 5. speeds, up to a step before the solvers part
    keep = ref.t < t_div - dt
    names = _speed_names(ref)
    a_max = max(float(np.max(np.abs(np.diff(ref[n])) / np.diff(ref.t))) for n in names)
    atol = SPEED_TOL_TIME * a_max + 1e-9
    for n in names:
        np.testing.assert_allclose(bat[n][keep], ref[n][keep], rtol=0, atol=atol, err_msg=n)
    return ref, bat, t_div


@SETTINGS
@seed(14)  # used when the profile does not derandomize (nightly): random, but reproducible
@given(spec=network_specs())
def test_reference_and_batch_agree_on_random_networks(spec):
    note(f"spec = {spec!r}")
    cross_check(spec)


# --- shrunk failing cases, kept as explicit regression tests ------------------------------
REGRESSIONS: dict = {
    # a ramp of the clamp load ending at 0 N left F_n = 2.3e-13 N by rounding: the reference
    # took the clutch as closed, its force event function was flat at its root and was
    # "located" 10 ms late (open at 0.597 s instead of 0.587 s); fixed by FORCE_ATOL
    "ramp_force_ends_a_rounding_error_above_zero": {
        'inertias': [(0.05, 0.0), (0.333, 0.0), (0.4, 0.0), (0.638, 0.0), (0.05, 0.0)], 'root': None,
        'edges': [('clutch', 'J0', 'J3', {'force': ('table', (0.0, 0.1, 0.15, 0.3, 0.35), (934.0, 934.0, 0.0, 0.0, 934.0)),
                                          'law': ('linear', 0.52, -0.00101), 'r_m': 0.1, 'surfaces': 1, 'peak': 1.0}),
                  ('spring', 'J0', 'J4', {'k': 86.2, 'c': 1.81}),
                  ('clutch', 'J0', 'J2', {'force': ('ramp', -1500.0, 0.462, 1500.0, 0.125), 'law': ('linear', 0.282, 0.0),
                                          'surfaces': 1, 'r_m': 0.104, 'peak': 1.0}),
                  ('clutch', 'J0', 'J1', {'peak': 1.0, 'surfaces': 1, 'r_m': 0.05, 'law': ('linear', 0.2, 0.0),
                                          'force': ('ramp', 50.0, 0.02, 0.0, 0.05)}),
                  ('damper', 'ground', 'J0', {'c': 0.01})],
        'sources': [('J0', ('const', 0.1))]},
    # a torque step at 0.7 s on a 1 ms grid whose point is 700 * 0.001 = 0.7000000000000001 s:
    # the kernel's left-sided signals at the end of the step from 0.699 s saw the step
    # already on, so its last RK4 stage carried the jump (J3.w off by dt/6 x the jump's
    # acceleration, 9.5e-4 rad/s), and clutch0's reversal came 1.0e-4 s early (0.955367 s
    # against the reference's 0.955468 s); fixed by the kernel's breakpoint tolerance
    # (_jl_on: a breakpoint within 1e-12 relative of the evaluation time is at it)
    "torque_step_a_rounding_error_before_the_grid_point": {
        'inertias': [(0.333, 0.0), (0.831, 0.16), (0.15, 0.0), (0.3, 0.0), (0.25, -9.76)], 'root': 'ground',
        'edges': [('clutch', 'J3', 'J1', {'force': ('const', 50.0), 'law': ('table', (0.0, 0.5, 1.0), (0.2, 0.2, 0.2)),
                                          'r_m': 0.05, 'surfaces': 1, 'peak': 1.0}),
                  ('gear', 'J3', 'J2', {'ratio': 3.0}),
                  ('clutch', 'J1', 'J0', {'force': ('const', 1440.0), 'r_m': 0.05, 'peak': 1.0,
                                          'law': ('linear', 0.398, 0.0054), 'surfaces': 1}),
                  ('clutch', 'J3', 'J4', {'force': ('const', 50.0), 'law': ('linear', 0.2, 0.0), 'r_m': 0.05,
                                          'surfaces': 1, 'peak': 1.0}),
                  ('brake', 'ground', 'J3', {'surfaces': 1, 'law': ('polynomial', 0.2, 0.0, 0.0), 'peak': 1.0,
                                             'force': ('const', 50.0), 'r_m': 0.05}),
                  ('damper', 'ground', 'J0', {'c': 0.126})],
        'sources': [('J2', ('step', -5.42, 9.81, 0.7)), ('J2', ('step', -13.7, 2.25, 0.389)),
                    ('J4', ('sum', ('const', 15.8), ('const', 0.0)))]},
    # a clamp load 50 sin(6 pi t) N rises through zero exactly at the end time 1 s: a force
    # within FORCE_ATOL and rising counts as closed, so the kernel, which resolves at every
    # step point, closed the brake at t = 1 s, while the reference ended its last segment
    # without resolving (its force event lies 1e-9 s after the end); fixed by resolving
    # the reference at the end time as at every segment start (found with seed 3)
    "clamp_load_rising_through_zero_at_the_end_time": {
        'inertias': [(0.831, 0.0), (0.465, -0.0)], 'root': 'ground',
        'edges': [('spring', 'ground', 'J1', {'k': 0.0, 'c': 1.1}),
                  ('brake', 'ground', 'J0', {'law': ('stribeck', 0.329, 0.466, 1.39), 'peak': 1.0, 'surfaces': 2,
                                             'r_m': 0.109, 'force': ('sine', 50.0, 3.0, 0.0, 0.0)}),
                  ('damper', 'ground', 'J1', {'c': 0.01})],
        'sources': [('J1', ('step', 29.8, -20.0, 0.873))]},
    # two clutches with the same clamp load, a ramp to exactly 0 N at 0.628 s: their force
    # events coincide and scipy reports one; the reference opened that clutch, found the
    # other a rounding error above FORCE_ATOL (still closed), and the next step fired it
    # at once while re-closing the first - an open / close loop to too-many-events; fixed
    # by switching clutches with the same signal together (found once the examples no
    # longer depended on Hypothesis's local-constant harvest, ci example 17)
    "two_clutches_share_a_clamp_load_ramping_to_zero": {
        'inertias': [(0.51, 0.0), (0.585, -0.0)], 'root': 'motor',
        'edges': [('clutch', 'J0', 'J1', {'peak': 1.0, 'law': ('table', (0.0, 3.13, 6.26), (0.286, 0.286, 0.285)),
                                          'force': ('ramp', -309.0, 0.128, 309.0, 0.5), 'surfaces': 2, 'r_m': 0.066}),
                  ('clutch', 'motor', 'J1', {'peak': 1.0, 'law': ('table', (0.0, 3.13, 6.26), (0.286, 0.286, 0.285)),
                                             'force': ('ramp', -309.0, 0.128, 309.0, 0.5), 'surfaces': 2, 'r_m': 0.066}),
                  ('spring', 'J0', 'J1', {'k': 65.0, 'c': 0.329})],
        'sources': [('J1', ('sine', 17.3, 1.79, 5.76, 9.69))], 'motor_speed': ('const', 26.2)},
}


@pytest.mark.parametrize("spec", [pytest.param(s, id=k) for k, s in REGRESSIONS.items()])
def test_regression_case(spec):
    cross_check(spec)
