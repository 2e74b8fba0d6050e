"""launch-mc's chunk set up as arrays (issue 17): the launches' values as columns
(:func:`judderlab.vehicle.preset.vehicle_network_columns`) compiled into one batch
(:func:`judderlab.drivetrain.network.compile_columns`) and their modes from the same columns
(``launch._modes_columns``), against the launch-by-launch path they replace (a network per
launch, ``launch._plan``: ``vehicle_network_variant``, ``compile_variants``, ``_modes_hz``),
which stays the oracle.

The columns path does the same floating-point operations on the same numbers, so every
comparison is exact (``tobytes``; NaN equal to NaN): compiled floats, step, layout,
recorded rows and modes to the bit, and the ratings of the engine's runs equal column by
column. The launches are scattered as launch-mc scatters them (law level and gradient,
clamp load, every damping, the mass), wider than its defaults so that some launches
diverge or never lock up, on the C180 (tyre compliance and tyre-road contact), the thesis's
rigid driveline, with the idle controller, with a Stribeck and with a LuGre law, on a flat road.
"""

from dataclasses import replace

import numpy as np
import pytest

from judderlab.drivetrain import Clutch, Constant, Damper, Inertia, Network, SpringDamper, Table, TorqueSource
from judderlab.drivetrain.network import compile_columns, compile_network, compile_variants
from judderlab.errors import ModelError
from judderlab.friction.dynamic import LuGreFriction
from judderlab.friction.laws import LinearFriction, StribeckFriction
from judderlab.programme import montecarlo as mc
from judderlab.vehicle import launch, preset
from judderlab.vehicle.launch import LaunchCase, LaunchScenario, launch_ratings
from judderlab.vehicle.preset import c180, c180_thesis_sim, vehicle_network_columns
from judderlab.vehicle.scenario import IdleController, ParkingBrake

SHORT = LaunchScenario(t_end=1.2)  # the car moves, some launches lock up; a fraction of the run time
LINEAR = LinearFriction(0.43, -0.0015)


def _payload(vehicle, scenario, n, law=LINEAR, names=None, seed=3):
    scatter = mc.LaunchScatter(mu0=0.05, gradient=0.01)  # wide: rated, diverged and never-moving launches
    relative = [(k, s) for k, s in scatter.relative if getattr(vehicle, k) is not None
                and (names is None or k in names)]
    z = np.random.default_rng(seed).standard_normal((n, 2 + len(relative)))
    factors = np.exp(z[:, 2:] * np.array([s for _, s in relative])) if relative else np.zeros((n, 0))
    return mc._LaunchChunk(law, vehicle, scenario, None, scatter.mu0 * z[:, 0], scatter.gradient * z[:, 1],
                           tuple(k for k, _ in relative), factors, n)


def _same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def assert_plans_equal(got, expected):
    assert len(got.groups) == len(expected.groups) == 1
    (m1, s1), (m2, s2) = got.groups[0], expected.groups[0]
    assert m1 == m2
    assert s1.compiled.topology_key() == s2.compiled.topology_key()
    assert set(s1.floats) == set(s2.floats)
    for key in s2.floats:
        assert _same_bits(s1.floats[key], s2.floats[key]), key
    for name in ("B", "dt", "n_sub", "n_out", "n_steps", "ndof", "nkin", "ncl", "kin_angles", "energy", "t_end",
                 "output_interval"):
        assert getattr(s1, name) == getattr(s2, name), name
    assert _same_bits(s1.rec, s2.rec)
    assert set(s1.ext) == set(s2.ext) and all(_same_bits(s1.ext[k], s2.ext[k]) for k in s2.ext)
    assert _same_bits(got.modes, expected.modes)
    assert got.rating and expected.rating and got.dt == expected.dt


def assert_columns_equal(got, expected):
    assert set(got) == set(expected)
    for key, value in expected.items():
        a, b = np.asarray(got[key]), np.asarray(value)
        assert (a.tobytes() == b.tobytes()) if a.dtype.kind == "f" else np.array_equal(a, b), key


CHUNKS = [("c180", c180, LaunchScenario(), LINEAR, None),
          ("thesis", c180_thesis_sim, LaunchScenario(), LINEAR, None),
          ("c180-idle", c180, LaunchScenario(engine=IdleController()), LINEAR, None),
          ("stribeck", c180, LaunchScenario(), StribeckFriction(0.40, 0.46, 1.5), None),
          ("lugre", c180, LaunchScenario(), LuGreFriction(1e3, 0.0, 0.05, 0.40, 0.43, 6.0), None),
          ("clamp-load-only", c180, LaunchScenario(), LINEAR, ("clamp_load",)),
          ("mass-only", c180, LaunchScenario(), LINEAR, ("vehicle_mass",)),
          ("laws-only", c180, LaunchScenario(), LINEAR, ()),
          # a flat road: the road brake's normal force a Constant (nothing to hold), a given
          # release time then unused
          ("flat", lambda: c180().replace(grade=0.0), LaunchScenario(), LINEAR, None),
          ("flat-given-release", lambda: c180().replace(grade=0.0),
           LaunchScenario(parking_brake=ParkingBrake(release=0.1)), LINEAR, None),
          ("flat-rigid-lugre", lambda: c180_thesis_sim().replace(grade=0.0), LaunchScenario(),
           LuGreFriction(1e3, 0.0, 0.05, 0.40, 0.43, 6.0), None)]


@pytest.mark.parametrize("name, make, scenario, law, names", CHUNKS, ids=[c[0] for c in CHUNKS])
def test_columns_plan_equals_the_launch_by_launch_plan(name, make, scenario, law, names):
    vehicle = make()
    payload = _payload(vehicle, scenario, 30, law=law, names=names)
    cases = mc._chunk_cases(payload)
    got = launch._plan_columns(vehicle, cases, scenario, None, payload.names)
    assert got is not None
    assert all(net is None for _, _, net in got.resolved[1:])  # no network per launch
    expected = launch._plan(vehicle, cases, scenario, None, rating=True)
    assert_plans_equal(got, expected)
    assert np.isfinite(got.modes).all()


def _chunk_and_launch_zero(n):
    """A C180 chunk of n launches: (payload, cases, their vehicles, their laws, launch 0's network)."""
    payload = _payload(c180(), LaunchScenario(), n)
    cases = mc._chunk_cases(payload)
    vehicles, laws = [c.vehicle for c in cases], [c.law for c in cases]
    return payload, cases, vehicles, laws, preset.vehicle_network(vehicles[0], laws[0])


def test_columns_of_launch_zero_equal_its_network_compiled():
    """vehicle_network_columns' values of launch 0 are those of the network it is given."""
    payload, cases, vehicles, laws, net0 = _chunk_and_launch_zero(5)
    columns = vehicle_network_columns(net0, vehicles, laws, LaunchScenario(), payload.names)
    assert set(columns) == {"clutch", "road", "disc_damper", "prop_shaft", "grade", "half_shafts", "wheels",
                            "tyre", "tread", "tyre_road", "vehicle"}
    c0, floats, B = compile_columns(net0, columns, len(cases))
    for key, value in compile_network(net0).floats.items():
        assert _same_bits(floats[key][..., 0], value), key


def test_launch_mc_chunks_are_set_up_as_columns_and_rate_as_launch_by_launch():
    """The chunk launch-mc computes (set up as columns) against launch_ratings on its cases set
    up launch by launch; and the columns plan's ratings with the modes after the runs (its
    networks built then) against the same, with a launch that runs away (diverged)."""
    payload = _payload(c180(), LaunchScenario(), 10)
    cases, plan = mc._prepare_chunk(payload)
    assert plan.resolved[1][2] is None  # the columns path
    oracle = launch_ratings(payload.vehicle, cases, payload.scenario,
                            prepared=launch.prepare_launches(payload.vehicle, cases, payload.scenario))
    assert_columns_equal(mc.compute_launch_chunk(payload), mc._compact(dict(oracle)))
    cases = cases + [LaunchCase(LinearFriction(0.43, -0.03), vehicle=cases[0].vehicle, label="away")]
    plan = launch._prepare_ratings(payload.vehicle, cases, payload.scenario, varied=payload.names)
    assert plan.resolved[1][2] is None
    oracle = launch_ratings(payload.vehicle, cases, payload.scenario,
                            prepared=launch.prepare_launches(payload.vehicle, cases, payload.scenario))
    assert_columns_equal(launch_ratings(payload.vehicle, cases, payload.scenario, prepared=plan), oracle)
    plan.modes = None  # as when the modes ahead failed: the rated launches' after the runs
    late = launch._rate_runs(plan, cases, launch._run_plan(plan))
    assert_columns_equal(late, oracle)
    rated = np.isfinite(oracle["amplitude_ms2"])
    assert rated.any() and (oracle["status"] != "ok").any()  # the set is not trivially equal


def test_a_columns_plan_of_other_settings_is_set_up_again():
    payload = _payload(c180(), SHORT, 3)
    cases, plan = mc._prepare_chunk(payload)
    assert plan.resolved[1][2] is None
    other = launch_ratings(payload.vehicle, cases, payload.scenario, dt=2.5e-4, prepared=plan)
    assert_columns_equal(other, launch_ratings(payload.vehicle, cases, payload.scenario, dt=2.5e-4))


def test_columns_do_not_serve_and_the_chunk_is_set_up_launch_by_launch():
    payload, cases, vehicles, laws, net0 = _chunk_and_launch_zero(4)
    vehicle = payload.vehicle
    # a varied field no variant rebuilds
    assert vehicle_network_columns(net0, vehicles, laws, None, ("wheel_radius",)) is None
    # laws of another class
    mixed = laws[:-1] + [StribeckFriction(0.40, 0.46, 1.5)]
    assert vehicle_network_columns(net0, vehicles, mixed, None, payload.names) is None
    # the parking brake released at a given time (the road table is not the release search's)
    given = LaunchScenario(parking_brake=ParkingBrake(release=0.1))
    net_given = preset.vehicle_network(vehicles[0], laws[0], given)
    assert vehicle_network_columns(net_given, vehicles, laws, given, payload.names) is None
    assert launch._plan_columns(vehicle, cases, given, None, payload.names) is None
    fallback = launch._prepare_ratings(vehicle, cases, given, varied=payload.names)
    assert fallback.resolved[1][2] is not None  # set up launch by launch
    assert_plans_equal(fallback, launch._plan(vehicle, cases, given, None, rating=True))
    # a case with its own scenario
    own = [replace(cases[1], scenario=LaunchScenario())] + cases[1:]
    assert launch._plan_columns(vehicle, own, LaunchScenario(), None, payload.names) is None


def test_columns_that_differ_from_the_whole_build_are_refused(monkeypatch):
    """A column left out (the vehicle mass's inertia not written) is caught by the check of the
    last launch against its network built whole: the chunk is then set up launch by launch."""
    vehicle = c180()
    payload = _payload(vehicle, LaunchScenario(), 4, names=("vehicle_mass",))
    cases = mc._chunk_cases(payload)
    real = preset.vehicle_network_columns

    def short(*args, **kwargs):
        cols = real(*args, **kwargs)
        cols.pop("vehicle")
        return cols

    monkeypatch.setattr(preset, "vehicle_network_columns", short)
    assert launch._plan_columns(vehicle, cases, LaunchScenario(), None, payload.names) is None
    plan = launch._prepare_ratings(vehicle, cases, LaunchScenario(), varied=payload.names)
    assert_plans_equal(plan, launch._plan(vehicle, cases, LaunchScenario(), None, rating=True))


# --- compile_columns on a small network ---------------------------------------------------------
def _net(J=2.0, k=500.0, c=0.3, gov=0.05, torque=5.0, times=(0.0, 0.1, 0.4), force=(0.0, 800.0, 1000.0),
         law=LinearFriction(0.4, -0.01)):
    return Network((Inertia("a", 1.0, w0=50.0), TorqueSource("drive", "a", Constant(torque)),
                    Damper("gov", "a", gov), Clutch("cl", "a", "b", Table(times, force), law, 0.1, surfaces=2),
                    Inertia("b", J), SpringDamper("shaft", "b", "c", k, c), Inertia("c", 3.0)))


def test_compile_columns_equals_compile_variants_of_the_networks():
    rng = np.random.default_rng(2)
    B = 6
    J, k, c, gov, torque = (x * rng.uniform(0.5, 1.5, B) for x in (2.0, 500.0, 0.3, 0.05, 5.0))
    t1 = rng.uniform(0.05, 0.2, B)
    times = np.column_stack([np.zeros(B), t1, t1 + 0.3])
    force = np.column_stack([np.zeros(B), rng.uniform(700, 900, B), rng.uniform(1000, 1200, B)])
    laws = [LinearFriction(0.4 + 0.01 * z, -0.01 + 0.001 * z) for z in rng.standard_normal(B)]
    nets = [_net(J[b], k[b], c[b], gov[b], torque[b], tuple(times[b]), tuple(force[b]), laws[b]) for b in range(B)]
    columns = {"b": {"J": J}, "shaft": {"stiffness": k, "damping": c}, "gov": {"damping": gov},
               "drive": {"torque": ("constant", torque)},
               "cl": {"normal_force": ("table", times, force), "friction": [law._compiled()[1] for law in laws]}}
    c0, floats, n = compile_columns(nets[0], columns, B)
    e0, expected, _ = compile_variants(nets)
    assert n == B and c0.topology_key() == e0.topology_key() and set(floats) == set(expected)
    for key in expected:
        assert _same_bits(floats[key], expected[key]), key


@pytest.mark.parametrize("columns, message", [
    ({"nowhere": {"J": [1.0, 2.0]}}, "no component"),
    ({"b": {"stiffness": [1.0, 2.0]}}, "not a value a column may give"),
    ({"b": {"J": [1.0, 2.0, 3.0]}}, "expected (2,) values"),
    ({"drive": {"torque": ("table", np.zeros((2, 3)), np.zeros((2, 3)))}}, "the base's kind of signal"),
    ({"cl": {"normal_force": ("table", np.zeros((2, 2)), np.zeros((2, 2)))}}, "expected (2, 3) values"),
    ({"shaft": {"damping": [0.3, float("nan")]}}, "batch member 1: a non-finite parameter"),
    ({"b": {"J": [1.0, -1.0]}}, "batch member 1: an inertia <= 0"),
])
def test_compile_columns_refuses_what_it_cannot_write(columns, message):
    with pytest.raises(ModelError, match=message.replace("(", r"\(").replace(")", r"\)")):
        compile_columns(_net(), columns, 2)
