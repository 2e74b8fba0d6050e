"""The idle-governor example vehicle file: the thesis materials' strongest gradients on the C180.

With the thesis's constant engine torque, F8 at 60 degC (mu' = -0.013 s/m) lets the engine run
away (reported as diverged, with the reason); with an idle governor and a throttle map the
same launch completes and judders. Checked against independent expectations: the linear
analysis says the first slipping mode is unstable for mu' = -0.013 and stable for +0.013
(docs/stability.md), so the first must be rated not acceptable and the second acceptable;
the judder frequency must sit within 10 % of the first slipping mode (the launch's
operating point differs from the linearisation point by the slip and clamp load, hence
not the 5 % of the modal test at the nominal point).
"""

from pathlib import Path

import pytest

from judderlab.friction.laws import LinearFriction
from judderlab.vehicle import c180
from judderlab.vehicle.launch import simulate_launch, simulate_launches
from judderlab.vehicle.preset import load_launch

EXAMPLE = Path(__file__).parents[2] / "examples" / "vehicles" / "c180_idle_launch.toml"


def test_f8_conditions_on_the_idle_governor_example():
    vehicle, scenario = load_launch(EXAMPLE)
    assert type(scenario.engine).__name__ == "IdleController"
    cold, hot = simulate_launches(vehicle, [LinearFriction(0.43, -0.013), LinearFriction(0.43, 0.013)], scenario)
    assert cold.status == "ok" and hot.status == "ok"
    assert cold.lockup_time_s is not None and hot.lockup_time_s is not None
    assert cold.rating.verdict == "not acceptable"
    assert hot.rating.verdict == "acceptable"
    assert cold.judder.frequency_hz == pytest.approx(cold.mode_hz, rel=0.10)


def test_constant_torque_runaway_is_reported_with_its_reason():
    r = simulate_launch(c180(), LinearFriction(0.43, -0.013))
    assert r.status == "diverged" and r.rating is None
    assert "engine ran away" in r.message and "idle" in r.message
