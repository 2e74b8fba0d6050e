"""launch-mc's set-up ahead and pipeline (issue 17): every piece a rewriting of the same
arithmetic, checked for equality with the path it replaces.

* the in-process pipeline (``montecarlo._Ahead``: set-up two chunks ahead, the next chunk's
  engine run on its own thread while a chunk is rated) against each chunk computed alone
  (``compute_launch_chunk``) and against ``launch_ratings`` on the chunk's cases, also with
  chunks reused from the store (gaps in the chunks computed);
* the chunk's plan (networks, compile, step, every launch's mode, built ahead) against
  ``launch_ratings`` set up from its networks after the runs (the modes of the rated
  launches only, as before);
* ``compile_variants`` written one component place at a time over the members against
  ``compile_network`` of every member, on networks whose members differ in every way it
  handles (values, signals of other kinds, tables of another length, another law kind,
  masses, dampers, a member that is the first's object);
* the batch's motion start and lock-up read from the event log's arrays against its Event
  lists; the cached component fields of ``_structure`` against its definition; the friction
  law check once per law class against once per law object.

All comparisons are exact (``tobytes`` or array equality, NaN equal to NaN): the rewritten
paths do the same floating-point operations in the same order, so there is no tolerance
to state; a difference in the last bit fails.
"""

import importlib
from dataclasses import replace

import numpy as np
import pytest

from judderlab.drivetrain import Clutch, Constant, Damper, Inertia, Network, SpringDamper, Table, TorqueSource
from judderlab.drivetrain.network import compile_network, compile_variants
from judderlab.drivetrain.signals import Sum
from judderlab.errors import ModelError
from judderlab.friction.dynamic import LuGreFriction
from judderlab.friction.laws import LinearFriction, StribeckFriction
from judderlab.programme import montecarlo as mc
from judderlab.vehicle import launch
from judderlab.vehicle.launch import LaunchCase, LaunchScenario, launch_ratings, prepare_launches
from judderlab.vehicle.preset import c180

SHORT = LaunchScenario(t_end=1.2)  # the car moves, some launches lock up; a fraction of the run time


def _payloads(n, chunk, scenario=SHORT, law=LinearFriction(0.43, -0.0015), seed=5):
    scatter = mc.LaunchScatter(mu0=0.05, gradient=0.01)  # wide: rated, diverged and never-moving launches
    names = tuple(name for name, _ in scatter.relative)
    z = np.random.default_rng(seed).standard_normal((n, 2 + len(names)))
    factors = np.exp(z[:, 2:] * np.array([s for _, s in scatter.relative]))
    return [mc._LaunchChunk(law, c180(), scenario, None, scatter.mu0 * z[a:a + chunk, 0],
                            scatter.gradient * z[a:a + chunk, 1], names, factors[a:a + chunk], n)
            for a in range(0, n, chunk)]


def assert_columns_equal(got, expected):
    assert set(got) == set(expected)
    for key, value in expected.items():
        a, b = np.asarray(got[key]), np.asarray(value)
        assert a.dtype == b.dtype and a.shape == b.shape, key
        assert (a.tobytes() == b.tobytes()) if a.dtype.kind == "f" else np.array_equal(a, b), key


@pytest.mark.parametrize("todo", [None, [0, 2, 3]], ids=["all", "gaps"])
def test_pipeline_equals_each_chunk_computed_alone(todo):
    payloads = _payloads(16, 4)
    ahead = mc._Ahead(payloads, todo)
    try:
        got = [ahead(payloads[i]) for i in (todo or range(len(payloads)))]
    finally:
        ahead.close()
    for i, columns in zip(todo or range(len(payloads)), got):
        assert_columns_equal(columns, mc.compute_launch_chunk(payloads[i]))
    statuses = np.concatenate([c["status"] for c in got])
    assert "ok" in statuses  # the set is not trivially equal


def test_chunk_plan_equals_ratings_set_up_after_the_runs():
    payload = _payloads(10, 10, scenario=LaunchScenario())[0]
    cases = mc._chunk_cases(payload) + [LaunchCase(LinearFriction(0.43, -0.03)),  # runs away: diverged
                                        LaunchCase(LinearFriction(0.43, -0.0015), vehicle=c180().replace(
                                            vehicle_mass=1800.0))]  # a vehicle built whole
    plan = launch._prepare_ratings(payload.vehicle, cases, payload.scenario)
    assert plan.modes is not None and plan.modes.shape == (12,)
    ahead = launch_ratings(payload.vehicle, cases, payload.scenario, prepared=plan)
    networks = prepare_launches(payload.vehicle, cases, payload.scenario)
    # the modes after the runs, of the rated launches only (the path before the plan)
    after = launch._plan(payload.vehicle, cases, payload.scenario, None, rating=True, resolved=networks)
    after.modes = None
    late = launch._rate_runs(after, cases, launch._run_plan(after))
    assert_columns_equal(ahead, late)
    assert_columns_equal(ahead, launch_ratings(payload.vehicle, cases, payload.scenario, prepared=networks))
    rated = np.isfinite(ahead["amplitude_ms2"])
    assert rated.any() and (ahead["status"] != "ok").any()  # (unrated ones: test_launch_ratings' short runs)


def test_a_plan_of_other_settings_is_set_up_again():
    payload = _payloads(3, 3)[0]
    cases, plan = mc._prepare_chunk(payload)
    other = launch_ratings(payload.vehicle, cases, payload.scenario, dt=2.5e-4, prepared=plan)
    assert_columns_equal(other, launch_ratings(payload.vehicle, cases, payload.scenario, dt=2.5e-4))


def test_motion_and_lockup_from_the_event_arrays_equal_the_event_lists():
    payload = _payloads(12, 12, scenario=LaunchScenario(t_end=2.5))[0]
    cases, plan = mc._prepare_chunk(payload)
    (members, batch), = launch._run_plan(plan)
    moved, lockup = launch._moved_and_lockup(batch.events)
    for j in range(len(members)):
        events = batch.events[j]
        assert moved[j] == any(e.component == "road" and e.kind == "breakaway" for e in events)
        clutch = [e for e in events if e.component == "clutch"]
        expected = clutch[-1].time if clutch and clutch[-1].kind == "stick" else np.nan
        assert np.array_equal(lockup[j], expected, equal_nan=True)
    assert moved.any() and np.isfinite(lockup).any() and np.isnan(lockup).any()


def _structure_by_definition(net):
    """launch._structure as first written (hasattr and getattr on every component)."""
    from judderlab.drivetrain.signals import Product

    def shape(sig):
        if isinstance(sig, (Sum, Product)):
            return (type(sig).__name__, tuple(shape(s) for s in sig.terms))
        return (type(sig).__name__, len(sig.times)) if isinstance(sig, Table) else type(sig).__name__

    out = []
    for c in net.components:
        item = [type(c).__name__, c.name] + [getattr(c, f, None) for f in ("a", "b", "node")]
        for f in ("torque", "speed", "normal_force"):
            if hasattr(c, f):
                item.append(shape(getattr(c, f)))
        if hasattr(c, "friction"):
            item.append((type(c.friction).__name__, getattr(c.friction, "kind", "")))
        out.append(tuple(item))
    return tuple(out)


def _small(J=1.0, k=100.0, damping=0.5, force=Table((0.0, 0.1), (0.0, 500.0)), law=LinearFriction(0.4, -0.01),
           torque=Constant(20.0), extra=0.0):
    return Network((Inertia("engine", 0.2, w0=100.0), Inertia("disc", J), Inertia("load", 2.0 + extra),
                    Clutch("clutch", "engine", "disc", force, law, 0.1),
                    SpringDamper("shaft", "disc", "load", k, damping), Damper("drag", "load", damping),
                    TorqueSource("drive", "engine", torque)))


def test_structure_of_the_cached_fields_equals_its_definition():
    from judderlab.vehicle.preset import c180_thesis_sim, vehicle_network
    from judderlab.vehicle.scenario import IdleController

    law = LinearFriction(0.43, -0.0015)
    nets = [vehicle_network(c180(), law), vehicle_network(c180_thesis_sim(), law),
            vehicle_network(c180(), law, LaunchScenario(engine=IdleController())),
            _small(torque=Sum((Constant(1.0), Table((0.0, 1.0), (0.0, 2.0)))))]
    memo = {}
    for net in nets + nets:  # the second pass from the memo
        assert launch._structure(net, memo) == _structure_by_definition(net) == launch._structure(net)


def _stacked_whole(nets):
    compiled = [compile_network(n) for n in nets]
    return {k: np.stack([c.floats[k] for c in compiled], axis=-1) for k in compiled[0].floats}


def test_compile_variants_by_component_place_equals_compiling_every_member():
    base = _small()
    comps = list(base.components)
    shared = Network(tuple(comps[:3]) + (replace(comps[3], normal_force=Table((0.0, 0.2), (0.0, 700.0))),)
                     + tuple(comps[4:]))  # only the clutch's force differs
    nets = [base, base, shared,
            _small(J=1.5, k=150.0, damping=0.7, force=Table((0.0, 0.3), (0.0, 600.0)), torque=Constant(25.0),
                   law=LinearFriction(0.5, 0.02), extra=0.25),  # every value (and the masses)
            _small(torque=Sum((Constant(20.0), Constant(1.0)))),  # not the first's signal kind: compiled whole
            _small(force=Sum((Table((0.0, 0.1), (0.0, 400.0)),))),  # not a bare table: compiled whole
            _small(damping=0.0)]
    with pytest.raises(ModelError, match="member 4 has a different topology"):
        compile_variants(nets)  # the Sum torque is another signal program
    nets = nets[:4] + nets[6:]
    c0, floats, B = compile_variants(nets)
    whole = _stacked_whole(nets)
    assert B == len(nets) and set(floats) == set(whole)
    for key in whole:
        assert floats[key].tobytes() == whole[key].tobytes(), key
    # members of another table length or law kind are another topology
    for other in (_small(force=Table((0.0, 0.1, 0.2), (0.0, 500.0, 600.0))),
                  _small(law=StribeckFriction(0.3, 0.4, 0.5))):
        with pytest.raises(ModelError, match="member 1 has a different topology"):
            compile_variants([base, other])


def test_friction_law_check_per_class_still_refuses_a_law_object_of_another_code():
    import importlib

    from judderlab.drivetrain.network import _unchecked_network

    S = importlib.import_module("judderlab.drivetrain.simulate")  # noqa: N806
    base = _small()
    good = [base, _small(law=LinearFriction(0.41, -0.01))]
    S._check_laws(good)
    odd = LinearFriction(0.42, -0.01)
    object.__setattr__(odd, "_compiled", lambda: (999, (0.42, -0.01)))  # an object's own kernel code
    comps = list(base.components)
    comps[3] = replace(comps[3], friction=LinearFriction(0.42, -0.01))
    object.__setattr__(comps[3], "friction", odd)
    with pytest.raises(ModelError, match="no implementation of the friction law kind 'linear'"):
        S._check_laws(good + [_unchecked_network(comps)])

    class Renamed(LinearFriction):
        kind = "not-a-law"

    comps[3] = replace(comps[3], friction=LinearFriction(0.42, -0.01))
    object.__setattr__(comps[3], "friction", Renamed(0.42, -0.01))
    with pytest.raises(ModelError, match="kind 'not-a-law'"):
        S._check_laws(good + [_unchecked_network(comps)])


def test_launch_mc_resumed_with_a_chunk_missing_equals_the_whole_run(tmp_path):
    law = LinearFriction(0.43, -0.0015)
    whole = mc.vehicle_monte_carlo(law, 9, scenario=SHORT, chunk_size=3, seed=2)
    out = tmp_path / "run"
    mc.vehicle_monte_carlo(law, 9, scenario=SHORT, chunk_size=3, seed=2, out=out)
    files = sorted((out / "chunks").iterdir())
    assert len(files) == 3
    files[1].unlink()  # the middle chunk computed again, the others reused
    again = mc.vehicle_monte_carlo(law, 9, scenario=SHORT, chunk_size=3, seed=2, out=out)
    assert again.metadata["chunks_computed"] == 1 and again.metadata["chunks_reused"] == 2
    for key, value in whole.launches.items():
        a, b = np.asarray(again.launches[key]), np.asarray(value)
        assert (a.tobytes() == b.tobytes()) if a.dtype.kind == "f" else np.array_equal(a, b), key


def test_cases_of_another_structure_in_one_chunk_rate_as_before():
    """Two topologies in one call (another law kind): two batches, the plan's modes for both."""
    cases = [LaunchCase(LinearFriction(0.43, -0.0015)), LaunchCase(StribeckFriction(0.4, 0.45, 0.5)),
             LaunchCase(LinearFriction(0.44, -0.001))]
    plan = launch._prepare_ratings(c180(), cases, SHORT)
    assert [m for m, _ in plan.groups] == [[0, 2], [1]]
    late = launch._plan(c180(), cases, SHORT, None, rating=True)
    late.modes = None
    assert_columns_equal(launch_ratings(c180(), cases, SHORT, prepared=plan),
                         launch._rate_runs(late, cases, launch._run_plan(late)))


def test_an_error_in_a_chunk_set_up_ahead_reaches_the_caller_at_that_chunk(tmp_path, monkeypatch):
    """A chunk whose set-up fails on the set-up thread raises when the run reaches it (the chunks
    before are finished and stored, as without the pipeline), and no thread is left running."""
    import threading

    real = mc._chunk_cases

    def third_fails(payload):
        if payload.d_mu0[0] == third:
            raise ModelError("a bad chunk", field="cases")
        return real(payload)

    law = LinearFriction(0.43, -0.0015)
    z = np.random.default_rng(np.random.SeedSequence(2)).standard_normal((9, 8))
    third = 0.01 * z[6, 0]  # the first launch of the third chunk (the default scatter's draw)
    monkeypatch.setattr(mc, "_chunk_cases", third_fails)
    before = threading.active_count()
    with pytest.raises(ModelError, match="a bad chunk"):
        mc.vehicle_monte_carlo(law, 9, scenario=SHORT, chunk_size=3, seed=2, out=tmp_path / "run")
    assert len(list((tmp_path / "run" / "chunks").iterdir())) == 2
    assert threading.active_count() == before


def test_acceleration_pass_equals_the_numpy_expression():
    from judderlab.vehicle._rating_kernel import accel_rows

    rng = np.random.default_rng(4)
    drive, road = 300.0 * rng.standard_normal((7, 501)), 50.0 * rng.standard_normal((7, 501))
    drive[0, :4] = [np.inf, -np.inf, np.nan, -0.0]
    road[1, :2] = [-0.0, np.nan]
    radius, grade, inertia = 0.3 + 0.01 * rng.random(7), 600.0 * rng.random(7), 200.0 + rng.random(7)
    expected = radius[:, None] * ((drive + road) - grade[:, None]) / inertia[:, None]
    out = np.empty_like(drive)
    accel_rows(drive, road, radius, grade, inertia, out)
    assert out.tobytes() == expected.tobytes()
    accel_rows(drive, road, radius, grade, inertia, drive)  # in place, as launch._rate_runs calls it
    assert drive.tobytes() == expected.tobytes()


def test_kernel_calls_take_whole_tiles_and_rate_as_an_even_split(monkeypatch):
    """A chunk's share per core is whole tiles of the generated kernel where the chunk has a
    tile per core (100 launches on two cores: 64 + 36, not 50 + 50); the members are stepped
    independently, so the ratings are the even split's to the bit (generated kernel both)."""
    monkeypatch.setattr("os.sched_getaffinity", lambda pid: {0, 1}, raising=False)  # two cores
    assert [launch._kernel_chunk(n) for n in (1, 10, 31, 32, 50, 100, 200, 2000)] == [1, 5, 16, 16, 32, 64, 112, 512]
    payload = _payloads(40, 40)[0]
    cases, plan = mc._prepare_chunk(payload)
    monkeypatch.setenv("JUDDERLAB_KERNEL", "generated")
    tiles = launch_ratings(payload.vehicle, cases, payload.scenario)
    monkeypatch.setattr(launch, "_kernel_chunk", lambda members, tiles=True: -(-members // 2))  # 20 + 20
    even = launch_ratings(payload.vehicle, cases, payload.scenario)
    assert_columns_equal(tiles, even)
    assert np.isfinite(tiles["amplitude_ms2"]).any()


@pytest.mark.parametrize("env, law", [("generic", LinearFriction(0.43, -0.0015)),
                                      ("generated", LuGreFriction(1e3, 0.0, 0.05, 0.40, 0.43, 6.0))])
def test_the_generic_kernel_takes_an_even_split(monkeypatch, env, law):
    """Where the generic kernel runs (JUDDERLAB_KERNEL=generic; a dynamic law, which the
    generated kernel does not handle) the chunk is split evenly over the cores, not in whole
    tiles (it steps member by member: 64 + 36 keeps one core 28 % longer than 50 + 50); the
    kernel run_setup is given is that choice, and the ratings are the same."""
    sim = importlib.import_module("judderlab.drivetrain.simulate")  # the module (the package exports a function)
    monkeypatch.setattr("os.sched_getaffinity", lambda pid: {0, 1}, raising=False)  # two cores
    monkeypatch.setenv("JUDDERLAB_KERNEL", env)
    assert launch._kernel_chunk(100, tiles=False) == 50 and launch._kernel_chunk(100) == 64
    payload = _payloads(34, 34, law=law)[0]
    cases, plan = mc._prepare_chunk(payload)
    calls = []
    real = sim.run_setup

    def spy(setup, **kwargs):
        calls.append((kwargs["chunk_size"], kwargs["kernel"]))
        return real(setup, **kwargs)

    monkeypatch.setattr(sim, "run_setup", spy)
    got = launch._rate_runs(plan, cases, launch._run_plan(plan))
    assert calls == [(17, "generic")]  # 17 + 17, not 32 + 2
    monkeypatch.setattr(sim, "run_setup", real)
    assert_columns_equal(got, launch_ratings(payload.vehicle, cases, payload.scenario, prepared=plan))
