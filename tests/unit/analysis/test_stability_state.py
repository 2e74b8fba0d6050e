"""Issue 18: ``judderlab stability`` says where it linearised and warns when the clutch is not slipping there.

The wear-dynamometer example's clutch slips from the start and locks after about 2 s
(the motor side runs down to the disc's speed); its clamp load is at its maximum from
t = 0.05 s, the default linearisation time. At 1 s it slips, at 3 s it is stuck.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from judderlab.cli import main

MODEL = Path(__file__).resolve().parents[3] / "examples" / "wear_dyno_engagement.toml"


@pytest.mark.parametrize("time_s, state, warned", [(1.0, "slipping", False), (3.0, "stuck", True)])
def test_stability_names_the_clutch_state_at_the_linearisation_time(time_s, state, warned, capsys):
    assert main(["stability", str(MODEL), "--time", str(time_s), "--json"]) == 0
    captured = capsys.readouterr()
    lin = json.loads(captured.out)["linearisation"]
    assert lin["time_s"] == time_s and lin["assumed_state"] == "slipping"
    assert lin["simulated_state"] == state
    assert bool(lin["warning"]) is warned
    assert ("warning: clutch 'clutch' is stuck at t = 3 s" in captured.err) is warned


def test_stability_table_states_the_linearisation(capsys):
    assert main(["stability", str(MODEL), "--time", "3"]) == 0
    captured = capsys.readouterr()
    assert "clutch assumed slipping (simulated: stuck)" in captured.out
    assert "give --time SECONDS during the slip" in captured.err



# (preset or example, whether its reference runs take seconds: then in the slow suite)
_NETWORKS = [("preset bench", False), ("preset maucher", True), ("preset c180", True),
             ("preset c180-thesis-sim", True), ("wear_dyno_engagement.toml", False), ("judder_bench.toml", False),
             ("opening_clutch.toml", False), ("three_clutches.toml", True), ("breakaway_chain.toml", True),
             ("gear_train.toml", False), ("lugre_stick_slip.toml", False)]


def _network(label):
    from judderlab.drivetrain.modelfile import load_model
    from judderlab.vehicle.stability import preset_network

    if label.startswith("preset "):
        return preset_network(label.split(" ", 1)[1])
    return load_model(MODEL.parent / label).network


@pytest.mark.parametrize("label", [pytest.param(n, marks=pytest.mark.slow) if slow else n for n, slow in _NETWORKS])
def test_the_batch_kernel_gives_the_reference_solvers_clutch_states(label):
    """clutch_state_at runs the batch kernel (no scipy integrators to import: stability
    0.75 s rather than 1.0 s; c180 at 3 s 0.05 s rather than 12.6 s). At times in the slip,
    at lock-up and after it (0.05 .. 3 s), every clutch's and brake's state is the
    reference solver's (DOP853, every mode switch located) on every shipped preset and
    example: slipping, stuck and open all occur among them."""
    from judderlab.analysis.stability import clutch_state_at

    network = _network(label)
    names = [c.name for c in network.components if type(c).__name__ in ("Clutch", "Brake")]
    assert names
    for time_s in (0.05, 0.3, 1.0, 2.0, 3.0):
        for name in names:
            batch = clutch_state_at(network, name, time_s)
            reference = clutch_state_at(network, name, time_s, solver="reference")
            assert batch.state == reference.state != "unknown", (label, name, time_s, batch, reference)


def test_a_run_with_more_mode_switches_than_its_log_holds_reads_the_state_from_its_mode_column():
    """Fig. 49's stick-slip bench switches 83-85 times in its first 5 s. With a log of 10
    events the last stored switch is not the last one: the state is then the mode column's
    at the end of the run, the state the whole log gives (slipping, stuck, slipping again
    around 5.02 s); at 5.02 s also the reference solver's."""
    from judderlab.analysis.stability import clutch_state_at
    from judderlab.drivetrain import Clutch, Constant, Damper, Inertia, Network, Ramp, SpeedSource, SpringDamper
    from judderlab.friction import LinearFriction

    net = Network([SpeedSource("motor", "motor", Constant(52.36)), Inertia("disc", 0.035),
                   SpringDamper("bar", "disc", "ground", stiffness=100.0), Damper("brake", "disc", 0.033),
                   Clutch("clutch", "motor", "disc", Ramp(1800.0, 0.05), LinearFriction(0.5, -0.01), 0.0845, 2)])
    states = []
    for time_s in (5.01, 5.02, 5.05):
        short = clutch_state_at(net, "clutch", time_s, max_events=10)
        whole = clutch_state_at(net, "clutch", time_s)
        assert short.events == 10 and whole.events > 80
        assert short.state == whole.state, (time_s, short, whole)
        states.append(short.state)
    assert states == ["slipping", "stuck", "slipping"]
    assert clutch_state_at(net, "clutch", 5.02, solver="reference").state == "stuck"
