"""launch-mc's chunk set-up built once per structure: the launches' networks as variants of
one network (:func:`judderlab.vehicle.preset.vehicle_network_variant`) and compiled together
(:func:`judderlab.drivetrain.network.compile_variants`), against building and compiling every
launch's network whole.

Both are exact rewritings of the same arithmetic, so the comparison is equality: components
equal field by field (dataclass equality, floats compared exactly) and compiled floats equal
to the bit (``tobytes``). The members are scattered as launch-mc scatters them (law level and
gradient, clamp load, every damping, mass), on the C180 (tyre compliance and tyre-road
contact) and on the thesis's rigid driveline, with the constant-torque engine and with the
idle controller.
"""

import numpy as np
import pytest

from judderlab.drivetrain import simulate_batch
from judderlab.drivetrain.network import compile_network, compile_variants
from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction
from judderlab.programme import montecarlo as mc
from judderlab.programme.schedule import scatter_law
from judderlab.vehicle.launch import LaunchCase, LaunchScenario, _resolve, prepare_launches
from judderlab.vehicle.preset import c180, c180_thesis_sim, vehicle_network, vehicle_network_variant
from judderlab.vehicle.scenario import IdleController


def _payload(vehicle, scenario, n, seed=3):
    law = LinearFriction(0.43, -0.0015)
    scatter = mc.LaunchScatter()
    names = tuple(name for name, _ in scatter.relative if getattr(vehicle, name) is not None)
    sigma = np.array([s for name, s in scatter.relative if getattr(vehicle, name) is not None])
    z = np.random.default_rng(seed).standard_normal((n, 2 + len(names)))
    return mc._LaunchChunk(law, vehicle, scenario, None, 0.01 * z[:, 0], 0.001 * z[:, 1], names,
                           np.exp(z[:, 2:] * sigma))


def _stacked_whole(nets):
    compiled = [compile_network(n) for n in nets]
    return {k: np.stack([c.floats[k] for c in compiled], axis=-1) for k in compiled[0].floats}


VEHICLES = [("c180", c180, LaunchScenario()),
            ("thesis", c180_thesis_sim, LaunchScenario()),
            ("c180-idle", c180, LaunchScenario(engine=IdleController()))]


@pytest.mark.parametrize("name, make, scenario", VEHICLES, ids=[v[0] for v in VEHICLES])
def test_chunk_networks_equal_whole_builds(name, make, scenario):
    vehicle = make()
    payload = _payload(vehicle, scenario, 40)
    cases = mc._chunk_cases(payload)
    resolved = _resolve(vehicle, cases, scenario)  # the launch-by-launch path (launch-mc's: test_launch_columns)
    base_objects = {id(c) for c in resolved[0][2].components}
    shared = 0
    for k, (case, (veh, sc, net)) in enumerate(zip(cases, resolved)):
        # the launch's vehicle: the base with the scattered values, as replace() validates it
        changes = {n: getattr(vehicle, n) * float(payload.factors[k, j]) for j, n in enumerate(payload.names)}
        assert veh == vehicle.replace(**changes)
        law = scatter_law(payload.law, float(payload.d_mu0[k]), float(payload.d_gradient[k]))
        assert case.law == law
        assert net.components == vehicle_network(veh, law, sc).components
        shared += sum(id(c) in base_objects for c in net.components) if k else 0
    assert shared > 0  # the variants share the components nothing scattered touches
    nets = [r[2] for r in resolved]
    c0, floats, B = compile_variants(nets)
    whole = _stacked_whole([vehicle_network(v, c.law, s) for c, (v, s, _) in zip(cases, resolved)])
    assert B == len(nets) and set(floats) == set(whole)
    for key in whole:
        assert floats[key].tobytes() == whole[key].tobytes(), key
    assert c0.topology_key() == compile_network(nets[0]).topology_key()


def test_variant_of_an_unsupported_parameter_is_none():
    vehicle = c180()
    law = LinearFriction(0.43, -0.0015)
    net = vehicle_network(vehicle, law)
    other = vehicle.replace(gear_ratio=3.5)  # a gear ratio changes the clusters' factors
    assert vehicle_network_variant(net, vehicle, law, other, law) is None
    assert vehicle_network_variant(net, vehicle, law, vehicle, law) is net
    # _resolve builds such a case whole
    resolved = _resolve(vehicle, [LaunchCase(law), LaunchCase(law, vehicle=other)], LaunchScenario())
    assert resolved[1][2].components == vehicle_network(other, law).components


def test_compile_variants_compiles_other_differences_whole():
    vehicle = c180()
    law = LinearFriction(0.43, -0.0015)
    base = vehicle_network(vehicle, law)
    nets = [base, vehicle_network(vehicle.replace(gear_ratio=3.5, vehicle_mass=1400.0), LinearFriction(0.4, 0.001)),
            vehicle_network(vehicle.replace(half_shaft_damping=3.0), law)]
    _, floats, _ = compile_variants(nets)
    whole = _stacked_whole(nets)
    for key in whole:
        assert floats[key].tobytes() == whole[key].tobytes(), key
    # a gear ratio of the second member: compiled whole (its cluster factors differ)
    assert floats["sp_ra"][1, 1] != floats["sp_ra"][1, 0]


def test_compile_variants_refuses_another_topology():
    vehicle = c180()
    law = LinearFriction(0.43, -0.0015)
    other = LaunchScenario(engine=IdleController())  # a governor damper more
    with pytest.raises(ModelError, match="member 1 has a different topology"):
        compile_variants([vehicle_network(vehicle, law), vehicle_network(vehicle, law, other)])


def test_compile_variants_refuses_a_non_finite_value():
    from dataclasses import replace

    from judderlab.drivetrain.network import _unchecked_network

    vehicle = c180()
    base = vehicle_network(vehicle, LinearFriction(0.43, -0.0015))
    comps = list(base.components)
    i = next(j for j, c in enumerate(comps) if c.name == "prop_shaft")
    comps[i] = replace(comps[i], damping=0.5)
    object.__setattr__(comps[i], "damping", float("inf"))  # what an unchecked variant could carry
    with pytest.raises(ModelError, match="batch member 1: a non-finite parameter"):
        compile_variants([base, _unchecked_network(comps)])


def test_batch_of_variants_runs_as_batch_of_whole_networks():
    """The engine's numbers from the variants' floats equal those of whole networks (the same
    floats reach the same kernel): final states to the bit, events equal."""
    vehicle = c180()
    sc = LaunchScenario(t_end=0.4, output_interval=1e-3)
    payload = _payload(vehicle, sc, 6, seed=11)
    cases = mc._chunk_cases(payload)
    resolved = _resolve(vehicle, cases, sc)
    whole = [vehicle_network(v, c.law, s) for c, (v, s, _) in zip(cases, resolved)]
    kw = dict(t_end=sc.t_end, output_interval=sc.output_interval, outputs=["gearbox.w"], kernel="generic")
    a = simulate_batch([r[2] for r in resolved], **kw)
    b = simulate_batch(whole, **kw)
    assert a.final.tobytes() == b.final.tobytes()
    assert a.status == b.status
    assert [list(a.events[i]) for i in range(len(whole))] == [list(b.events[i]) for i in range(len(whole))]


def test_prepare_launches_checks_the_first_variant_against_a_whole_build(monkeypatch):
    """A variant that differed from the network built whole would switch every case of the
    batch to whole builds (never a wrong network)."""
    from judderlab.drivetrain.network import _unchecked_network
    from judderlab.vehicle import preset

    vehicle = c180()
    laws = [LinearFriction(0.43, -0.0015), LinearFriction(0.44, -0.0015), LinearFriction(0.45, -0.0015)]

    def wrong(base_network, *args, **kwargs):
        return _unchecked_network(base_network.components)  # the law not replaced

    monkeypatch.setattr(preset, "vehicle_network_variant", wrong)
    resolved = prepare_launches(vehicle, laws)
    for law, (_, _, net) in zip(laws, resolved):
        assert net.components == vehicle_network(vehicle, law).components


def test_the_kernel_choice_weighs_the_whole_run(monkeypatch):
    """simulate_batch's run_members: "auto" weighs the run's members x steps (a Monte Carlo's
    chunks are each below the on-disk threshold, the run is not); without it, the batch's."""
    import importlib

    S = importlib.import_module("judderlab.drivetrain.simulate")  # noqa: N806
    seen = []
    real = S._kernel_run

    def spy(kernel, work, *args):
        seen.append(work)
        return real(kernel, work, *args)

    monkeypatch.setattr(S, "_kernel_run", spy)
    sc = LaunchScenario(t_end=0.05, output_interval=1e-3)
    nets = [vehicle_network(c180(), LinearFriction(0.43, -0.0015), sc)]
    kw = dict(t_end=sc.t_end, output_interval=sc.output_interval, outputs=["gearbox.w"], kernel="generic")
    b = simulate_batch(nets, **kw)
    steps = round(sc.t_end / b.metadata["dt"])
    simulate_batch(nets, run_members=1000, **kw)
    assert seen == [1 * steps, 1000 * steps]


@pytest.mark.parametrize("workers", [None, 1])
def test_launch_mc_chunks_carry_the_run_size(monkeypatch, workers):
    """Every chunk of vehicle_monte_carlo tells the engine the run's launch count, in-process
    (the pipeline's engine thread) and through compute_launch_chunk (a Dask worker; here
    compute_launch_chunk is called as a worker calls it)."""
    from judderlab.vehicle import launch

    got = []
    real = launch._run_plan

    def spy(*args, run_members=None, **kwargs):
        got.append(run_members)
        return real(*args, run_members=run_members, **kwargs)

    monkeypatch.setattr(launch, "_run_plan", spy)
    sc = LaunchScenario(t_end=0.05, output_interval=1e-3)
    law = LinearFriction(0.43, -0.0015)
    if workers is None:
        mc.vehicle_monte_carlo(law, 5, scenario=sc, chunk_size=2)
    else:
        from judderlab.scaleout import backend

        monkeypatch.setattr(backend, "_run_dask", lambda client, function, payloads, todo, keys, kwargs, finished: [
            finished(i, function(payloads[i], **kwargs)) for i in todo])
        monkeypatch.setattr(backend, "dask_client", _NoClient)
        mc.vehicle_monte_carlo(law, 5, scenario=sc, chunk_size=2, workers=workers)
    assert got == [5, 5, 5]


class _NoClient:
    """Stands in for a Dask client (the tasks run in the test's process)."""

    def __init__(self, *args, **kwargs):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False
