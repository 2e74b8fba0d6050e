"""The kernel generated per network topology against the engine's generic batched kernel.

:mod:`judderlab.drivetrain._topology` writes, for one compiled network, replacements of
the calls of the kernel's time loop (the stage-1 evaluation with the switch pass, the
lockstep RK4 step) and of its event location (its single-member evaluations, event
functions and trial re-steps) with the generic path's arithmetic; mode resolution stays
the generic one. So the two kernels must give the same run: the same events (component,
kind, mode) and statuses, and the same numbers to round-off.

Tolerances. Both kernels evaluate the same expressions in the same order, but for two
freedoms: the compiler's to contract a multiply and an add into one fused multiply-add
(numba's default), an error of one rounding (~1e-16 relative) per operation; and, when
every clutch is on the linear law (the evaluation and step across the members), the
stuck clutches' constraint torques as A^-1 r with A^-1 made once per run instead of A's
elimination at every stage: an error of about cond(A) x 1e-16 relative per stage. Both
are amplified at most by the flow over the run (a few thousand steps, stable networks;
launch-mc's amplitudes, 2,000 launches, differ from the generic kernel's by at most
1.1e-12 relative). Angles are held to 1e-9 rad (the issue's contract), event times to 1e-9 s
(the event bracket is 1e-10 dt), every other recorded column and the final energies to
1e-9 relative to the column's largest magnitude (plus 1e-12 for columns that stay near
zero). Events must be the same: an event whose time moved by round-off across a step
point would show here, and none does on these models.

Each topology's kernel compiles once (about half a minute on its first use, then it is
cached on disk by the hash of its text, see judderlab._codegen); the tests reuse the
pair of runs of each model through a module-level cache.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from judderlab.drivetrain import simulate_batch
from judderlab.drivetrain.modelfile import load_model
from judderlab.errors import ModelError

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"
MODELS = ["breakaway_chain", "gear_train", "judder_bench", "opening_clutch", "three_clutches",
          "wear_dyno_engagement"]
LAW = "linear(mu0=0.43, slope=-0.0015)"
ANGLE_ATOL, TIME_ATOL, RTOL, ATOL = 1e-9, 1e-9, 1e-9, 1e-12

_RUNS: dict = {}


def _sim():
    return sys.modules["judderlab.drivetrain.simulate"]


def _launch_nets():
    from judderlab.friction.registry import parse_law
    from judderlab.vehicle.launch import LaunchScenario
    from judderlab.vehicle.preset import c180, vehicle_network

    sc = LaunchScenario()
    laws = [LAW, "linear(mu0=0.40, slope=0.001)", "linear(mu0=0.36, slope=-0.004)"]
    return [vehicle_network(c180(), parse_law(t), sc) for t in laws], sc.t_end, sc.output_interval


def _bench_nets():
    from judderlab.bench.preset import bench_network
    from judderlab.friction.registry import parse_law

    laws = [LAW, "linear(mu0=0.5, slope=0.002)", "linear(mu0=0.45, slope=-0.01)"]
    return [bench_network(parse_law(t)) for t in laws], 2.5, 1e-3


def _bench_tables_nets():
    """The bench with a clamp-load table whose breakpoints differ from member to member (the
    generated signals find each member's segment, not one for all: see test_uniform_tables)."""
    from judderlab.bench.preset import BenchParameters, bench_network
    from judderlab.bench.protocol import EngagementProtocol
    from judderlab.drivetrain import Table
    from judderlab.friction.registry import parse_law

    base = EngagementProtocol().normal_force(BenchParameters().normal_force)
    t, y = base.times, base.values
    nets = []
    for k, law in enumerate([LAW, "linear(mu0=0.5, slope=0.002)", "linear(mu0=0.45, slope=-0.01)"]):
        times = (t[0], t[1] * (1.0 - 0.2 * k), t[2] - 0.1 * k, t[3] + 0.05 * k)
        nets.append(bench_network(parse_law(law), normal_force=Table(times, y)))
    return nets, 2.5, 1e-3


def _case(name):
    if name == "c180":
        return _launch_nets()
    if name == "bench":
        return _bench_nets()
    if name == "bench_tables":
        return _bench_tables_nets()
    m = load_model(EXAMPLES / f"{name}.toml")
    return [m.network], m.t_end, m.output_interval


def _runs(name, **kw):
    """(generic, generated) BatchResults of a case, made once per test module."""
    key = (name, tuple(sorted(kw.items())))
    if key not in _RUNS:
        nets, t_end, oi = _case(name)
        args = dict(t_end=t_end, output_interval=oi, **kw)
        _RUNS[key] = (simulate_batch(nets, kernel="generic", **args), simulate_batch(nets, kernel="generated", **args))
    return _RUNS[key]


def _events(res, b):
    return [(e.component, e.kind, e.mode) for e in res.events[b]], np.array([e.time for e in res.events[b]])


def _compare(gen, fast):
    assert fast.status == gen.status
    assert np.array_equal(fast.n_valid, gen.n_valid)
    for b in range(len(gen.status)):
        ev_g, t_g = _events(gen, b)
        ev_f, t_f = _events(fast, b)
        assert ev_f == ev_g, f"member {b}"
        np.testing.assert_allclose(t_f, t_g, rtol=0, atol=TIME_ATOL)
    from judderlab.drivetrain.layout import RawLayout

    sl = RawLayout.of(gen.compiled).slices()
    angles = set(range(sl["q"].start, sl["q"].stop)) | set(range(sl["qk"].start, sl["qk"].stop))
    assert angles & set(gen.recorded.tolist())  # the angles are compared
    for (s0, a), (s1, c) in zip(gen.chunks, fast.chunks):
        assert s0 == s1 and a.shape == c.shape
        for j, r in enumerate(gen.recorded.tolist()):
            ref = a[:, j, :]
            if r in angles:
                np.testing.assert_allclose(c[:, j, :], ref, rtol=0, atol=ANGLE_ATOL, err_msg=f"raw row {r}")
            else:
                scale = float(np.max(np.abs(ref))) if ref.size else 0.0
                np.testing.assert_allclose(c[:, j, :], ref, rtol=0, atol=RTOL * scale + ATOL, err_msg=f"raw row {r}")
    scale = np.max(np.abs(gen.final), axis=1, keepdims=True)
    err = np.abs(fast.final - gen.final)
    assert np.all(err <= RTOL * scale + ATOL), float(np.max(err - RTOL * scale))


def _is_generated(fn) -> bool:
    return fn.py_func.__module__.startswith("_jlgen_topology_")


# a topology's first compile takes about 40-70 s of CPU (then it loads from disk in under
# a second): the C180 launch and the bench - the networks the commands run - are in
# `make test`, the shipped model files in `make test-slow`
@pytest.mark.parametrize("name", [pytest.param(m, marks=pytest.mark.slow) for m in MODELS]
                         + ["c180", "bench", "bench_tables"])
def test_generated_equals_generic(name):
    gen, fast = _runs(name)
    _compare(gen, fast)


@pytest.mark.slow
def test_transitions_are_exercised():
    """The models above switch through every transition kind (so the comparison covers the
    stuck solve, breakaway, opening and closing in the generated code)."""
    kinds = set()
    for name in MODELS + ["c180", "bench"]:
        gen, _ = _runs(name)
        for b in range(len(gen.status)):
            kinds |= {k for _, k, _ in _events(gen, b)[0]}
    assert {"stick", "breakaway", "open", "close"} <= kinds


def test_generated_kernel_is_the_one_run():
    """kernel="generated" really runs the generated module (not the generic one by a fallback)."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    nets, t_end, oi = _case("opening_clutch")
    seen = []
    real = _topology.generated_module

    def spy(topo, kmod):
        mod = real(topo, kmod)
        seen.append(mod)
        return mod

    _topology.generated_module = spy
    try:
        simulate_batch(nets, t_end=t_end, output_interval=oi, kernel="generated")
    finally:
        _topology.generated_module = real
    assert len(seen) == 1 and _is_generated(seen[0]._jl_run)
    assert seen[0]._jl_run is not for_registered_laws()._jl_run


def _topo(name, **kw):
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain.layout import RawLayout

    nets, _, _ = _case(name)
    compiled, floats, _ = _sim()._batch_members(nets, None)
    lay = RawLayout.of(compiled)
    ext = _sim()._extended(compiled.ints, floats, lay.ndof, lay.nkin)
    ints = compiled.ints
    # simulate_batch's options with every column recorded: prescribed angles integrated iff any
    opts = dict(energy=True, kin_angles=lay.nkin > 0) | kw
    return _topology.Topology(ndof=lay.ndof, nkin=lay.nkin, sp_a=ext["sp_a"], sp_b=ext["sp_b"], tq_n=ext["tq_n"],
                              tq_sig=ints["tq_sig"], cl_a=ext["cl_a"], cl_b=ext["cl_b"], cl_sig=ints["cl_sig"],
                              cl_law=ints["cl_law"], kin_sig=ints["kin_sig"], sig_ops=ints["sig_ops"],
                              sig_bounds=ints["sig_bounds"], **opts)


def test_source_is_deterministic():
    """The same topology gives the same text (so the same cached file), another topology or
    option another text."""
    from judderlab._codegen import cache_dir
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    kmod = for_registered_laws()
    a = _topology.generated_source(_topo("opening_clutch"), kmod)
    assert a == _topology.generated_source(_topo("opening_clutch"), kmod)
    assert a != _topology.generated_source(_topo("opening_clutch", energy=False), kmod)
    assert a != _topology.generated_source(_topo("gear_train"), kmod)
    mod = _topology.generated_module(_topo("opening_clutch"), kmod)
    assert mod is _topology.generated_module(_topo("opening_clutch"), kmod)
    path = Path(mod.__file__)
    assert path.parent == cache_dir() and path.read_text(encoding="utf-8") == a


def test_dynamic_laws_fall_back_to_the_generic_kernel():
    """A LuGre clutch (lugre_stick_slip.toml) runs on the generic kernel even when the
    generated one is asked for: the same numbers to the bit."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    kmod = for_registered_laws()
    why = _topology.unsupported(_topo("lugre_stick_slip"), kmod._LAWS.DYNAMIC)
    assert "dynamic friction law" in why
    with pytest.raises(ValueError, match="dynamic friction law"):
        _topology.generated_source(_topo("lugre_stick_slip"), kmod)
    m = load_model(EXAMPLES / "lugre_stick_slip.toml")
    kw = dict(t_end=min(m.t_end, 0.2), output_interval=m.output_interval)
    a = simulate_batch([m.network], kernel="generic", **kw)
    b = simulate_batch([m.network], kernel="generated", **kw)
    for (_, x), (_, y) in zip(a.chunks, b.chunks):
        assert np.array_equal(x, y)


def test_too_many_clutches_fall_back():
    from judderlab.drivetrain import _topology

    t = _topo("three_clutches")
    four = _topology.Topology(**{s: getattr(t, s) for s in t.__slots__ if not s.startswith("cl_")},
                              cl_a=t.cl_a + t.cl_a[:1], cl_b=t.cl_b + t.cl_b[:1], cl_sig=t.cl_sig + t.cl_sig[:1],
                              cl_law=t.cl_law + t.cl_law[:1])
    assert _topology.unsupported(t, ()) == ""
    assert "4 clutches" in _topology.unsupported(four, ())


def test_auto_uses_the_generic_kernel_for_small_runs(monkeypatch):
    """kernel="auto" chooses by the batch's members x steps against GENERATED_KERNEL_MIN_WORK
    (a hundredth of it once the topology's kernel is compiled on disk); $JUDDERLAB_KERNEL
    sets the default; an unknown value is an error naming the field."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    S = _sim()  # noqa: N806
    generic = for_registered_laws()._jl_run
    topo = _topo("opening_clutch")
    ext = dict(sp_a=np.array(topo.sp_a), sp_b=np.array(topo.sp_b), tq_n=np.array(topo.tq_n),
               cl_a=np.array(topo.cl_a), cl_b=np.array(topo.cl_b))
    ints = dict(tq_sig=np.array(topo.tq_sig), cl_sig=np.array(topo.cl_sig), cl_law=np.array(topo.cl_law),
                kin_sig=np.array(topo.kin_sig, dtype=np.int64), sig_ops=np.array(topo.sig_ops, dtype=np.int64),
                sig_bounds=np.array(topo.sig_bounds, dtype=np.int64))

    def pick(kernel, work):
        return S._kernel_run(kernel, work, topo.ndof, topo.nkin, ext, ints, True, True)

    monkeypatch.delenv("JUDDERLAB_KERNEL", raising=False)
    full = S.GENERATED_KERNEL_MIN_WORK
    for on_disk in (False, True):
        monkeypatch.setattr(_topology, "compiled_on_disk", lambda topo, kmod, _v=on_disk: _v)
        assert pick(None, 0.99 * full / 100) is generic
        assert pick("auto", 0.99 * full / 100) is generic
        assert (pick("auto", 0.99 * full) is generic) is not on_disk
        assert _is_generated(pick("auto", full))
    assert _is_generated(pick("generated", 1))
    assert pick("generic", 1e12) is generic
    monkeypatch.setenv("JUDDERLAB_KERNEL", "generated")
    assert _is_generated(pick(None, 1))
    monkeypatch.setenv("JUDDERLAB_KERNEL", "fast")
    with pytest.raises(ModelError) as exc:
        pick(None, 1)
    assert exc.value.field == "JUDDERLAB_KERNEL" and "fast" in str(exc.value)
    with pytest.raises(ModelError) as exc:
        pick("quick", 1)
    assert exc.value.field == "kernel"


def test_compiled_on_disk():
    """After a run on the generated kernel its numba cache is in the cache folder."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    _runs("opening_clutch")
    kmod = for_registered_laws()
    assert _topology.compiled_on_disk(_topo("opening_clutch"), kmod)
    never_run = _topo("opening_clutch", kin_angles=True)  # no prescribed cluster: never integrated
    assert never_run.nkin == 0 and not _topology.compiled_on_disk(never_run, kmod)


def test_compiled_on_disk_under_numba_cache_dir(tmp_path, monkeypatch):
    """With $NUMBA_CACHE_DIR set numba keeps the machine code there, in a subfolder named
    for the source's folder; the check looks there (it looked only in __pycache__, so a
    compiled kernel was never found and launch-mc stayed on the generic one)."""
    from numba.core import config

    from judderlab._codegen import cache_dir, module_name, numba_cache_folder
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    kmod = for_registered_laws()
    topo = _topo("opening_clutch", kin_angles=True)  # never compiled (see above)
    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path / "numba"))
    folder = numba_cache_folder(cache_dir())
    assert folder.parent == tmp_path / "numba" and folder.name.startswith(cache_dir().name + "_")
    assert not _topology.compiled_on_disk(topo, kmod)
    folder.mkdir(parents=True)
    name = module_name("topology", _topology.generated_source(topo, kmod))
    (folder / f"{name}._jl_run-1.py311.nbi").write_bytes(b"")  # where numba would write its index
    assert _topology.compiled_on_disk(topo, kmod)
    monkeypatch.setattr(config, "CACHE_DIR", "")
    assert numba_cache_folder(cache_dir()) == cache_dir() / "__pycache__"


def test_generated_equals_generic_without_energy():
    """energy=False (the bench's and the maps' setting) is another generated text: the bench
    network (a speed source: prescribed rows) without the energy rates."""
    gen, fast = _runs("bench", energy=False)
    _compare(gen, fast)


def test_uniform_tables():
    """_jlt_uniform flags a table whose breakpoints (count and times) every member shares, the
    values free to differ; then the generated signals search its segment once for all members.
    The bench's table is shared in "bench" and differs in "bench_tables" (both runs are
    compared with the generic kernel above), and a table of a single member is shared."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    topo = _topo("bench")
    mod = _topology.generated_module(topo, for_registered_laws())
    (p,) = [p for code, p in topo.sig_ops if code == 4]  # the table op's parameter offset

    def par(nets):
        _, floats, _ = _sim()._batch_members(nets, None)
        return np.ascontiguousarray(floats["sig_par"])

    shared, differing = par(_bench_nets()[0]), par(_bench_tables_nets()[0])
    assert shared.shape[1] == differing.shape[1] == 3
    assert mod._jlt_uniform(shared, 3).tolist() == [1]
    assert mod._jlt_uniform(differing, 3).tolist() == [0]
    assert mod._jlt_uniform(differing[:, 1:2].copy(), 1).tolist() == [1]
    values = shared.copy()
    values[p + 1 + 4:p + 1 + 8, 1] *= 2.0  # member 1's values only: still one segment for all
    assert mod._jlt_uniform(values, 3).tolist() == [1]
    times = shared.copy()
    times[p + 2, 2] *= 1.0 + 1e-15  # one breakpoint of member 2 moved by a rounding
    assert mod._jlt_uniform(times, 3).tolist() == [0]


@pytest.mark.parametrize("case", ["bench", "bench_tables", "c180"])
def test_generated_signals_equal_the_generic_signals(case):
    """The generated signals (_jlt_signals: a table alone whose segment every member shares
    stepped without a branch per member, else member by member) give the generic
    _jl_signals' values and slopes to the bit, left- and right-sided, at times before,
    inside and past the tables, on every breakpoint and between them."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import _jl_signals, for_registered_laws

    topo = _topo(case)
    mod = _topology.generated_module(topo, for_registered_laws())
    nets, t_end, _ = _case(case)
    compiled, floats, B = _sim()._batch_members(nets, None)
    ints = compiled.ints
    par = np.ascontiguousarray(floats["sig_par"])
    tu = mod._jlt_uniform(par, B)
    # the bench's one table shared, then differing; C180's three members share one of two
    assert tu.tolist() == {"bench": [1], "bench_tables": [0], "c180": [1, 0]}[case]
    nsig = ints["sig_bounds"].shape[0]
    depth = max(int(ints["sig_depth"][0]), 1)
    points = sorted({float(par[p + 1 + i, b]) for code, p in topo.sig_ops if code == 4
                     for b in range(B) for i in range(int(par[p, b]))})
    times = sorted(set(np.linspace(-0.1, t_end + 0.1, 57).tolist()) | set(points))
    assert len(points) >= 4
    for t in times:
        for left in (False, True):
            want_v, want_d = np.zeros((nsig, B)), np.zeros((nsig, B))
            stack, dstack = np.zeros((depth + 1, B)), np.zeros((depth + 1, B))
            _jl_signals(t, ints["sig_ops"], ints["sig_bounds"], par, want_v, want_d, stack, dstack, left, False, 0, B)
            got_v, got_d = np.zeros((nsig, B)), np.zeros((nsig, B))
            mod._jlt_signals(t, par, got_v, got_d, left, tu, 0, B)
            np.testing.assert_array_equal(got_v, want_v, err_msg=f"t={t}, left={left}")
            np.testing.assert_array_equal(got_d, want_d, err_msg=f"t={t}, left={left}")


def test_a_changed_switch_pass_in_the_template_stops_the_generator():
    # _jlt_ev reproduces _jl_run's switch pass; the generator cuts the pass out of the
    # template by its text and refuses a template whose pass differs (its sha256)
    import inspect

    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    text = inspect.getsource(for_registered_laws()._jl_run.py_func)
    block = _topology._switch_pass(text)
    assert block.startswith(_topology._SWITCH_FIRST) and text.count(block) == 1
    changed = text.replace("(1.0 + _CAPACITY_RTOL)", "(1.0 + 2.0 * _CAPACITY_RTOL)")
    assert changed != text
    with pytest.raises(RuntimeError, match="switch pass"):
        _topology._switch_pass(changed)


def test_members_across_tiles():
    """The step across the members runs tiles of _topology.TILE members, the last one
    padded with the last member's values: a batch of more than one tile and not a multiple
    of it (stuck, sliding and locking members side by side) gives the generic kernel's run."""
    from judderlab.bench.preset import bench_network
    from judderlab.drivetrain import _topology
    from judderlab.friction.registry import parse_law

    n = 2 * _topology.TILE + 3
    grad = (-0.012, -0.002, 0.0)  # every third member judders into sticks (thesis Fig. 49's kind)
    laws = [f"linear(mu0={0.3 + 0.004 * k:.3f}, gradient={grad[k % 3]})" for k in range(n)]
    nets = [bench_network(parse_law(t)) for t in laws]
    args = dict(t_end=2.5, output_interval=1e-3)
    gen = simulate_batch(nets, kernel="generic", **args)
    _compare(gen, simulate_batch(nets, kernel="generated", **args))
    sticks = [any(k == "stick" for _, k, _ in _events(gen, b)[0]) for b in range(n)]
    last = range(2 * _topology.TILE, n)  # the padded tile
    assert any(sticks[b] for b in last) and not all(sticks[b] for b in last)
    assert any(sticks) and not all(sticks)


def test_the_step_across_members_is_written_for_linear_laws_only():
    """Every clutch on the linear law: the evaluation and step across the members (the
    tiles, the packed inverses); another law (three_clutches.toml mixes three): member by
    member. Both generate the event location."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    kmod = for_registered_laws()
    across = _topology.generated_source(_topo("c180"), kmod)
    member = _topology.generated_source(_topo("three_clutches"), kmod)
    assert "def _jlt_tile(" in across and "def _jlt_evtile(" in across
    assert "def _jlt_tile(" not in member and "_jlt_rk4m = _jlt_rk4" in member
    for text in (across, member):
        assert "def _jlt_locate(" in text and "_jlt_locate(P, tu, mdl, " in text
        assert "_jl_sub(" not in text.split("def _jlt_locate(")[1].split("\n@njit")[0]


def test_a_changed_event_location_in_the_template_stops_the_generator(monkeypatch):
    """The generated event location is the template's _jl_locate with its single-member calls
    replaced: a template whose calls the generator does not recognise is refused rather
    than left calling the generic re-step."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    kmod = for_registered_laws()
    real = _topology.inspect.getsource

    def changed(obj):
        text = real(obj)
        if getattr(obj, "__name__", "") == "_jl_locate":
            text = text.replace("_jl_sub(mdl, scr, wk, ms, b,", "_jl_sub(mdl, scr, wk, ms, b + 0,", 1)
        return text

    monkeypatch.setattr(_topology.inspect, "getsource", changed)
    with pytest.raises(RuntimeError, match="_jl_locate calls _jl_sub"):
        _topology._locate_source(kmod)


TIE_UP = (ROOT / "tests" / "models" / "tie_up.toml").read_text()  # brake2 closes at 0.5 s


@pytest.mark.slow
def test_a_tie_up_is_the_generic_kernels(tmp_path):
    """Two brakes holding one inertia tie it up once both are stuck (their torques are
    indeterminate: the stuck set's matrix is singular). The generated kernel ties up the
    same members at the same time as the generic one (the singular sets are found from the
    packed matrices before the run) and runs the others on."""
    nets = []
    for k, start in enumerate(["0.5 s", "0.7 s", "2 s"]):
        path = tmp_path / f"tie{k}.toml"
        path.write_text(TIE_UP.replace('start = "0.5 s"', f'start = "{start}"'))
        nets.append(load_model(path).network)
    args = dict(t_end=1.0, output_interval=1e-3)
    gen = simulate_batch(nets, kernel="generic", **args)
    fast = simulate_batch(nets, kernel="generated", **args)
    assert gen.status == ["tie-up", "tie-up", "ok"]
    _compare(gen, fast)
