"""launch_ratings (launch-mc's columns) against simulate_launches' LaunchResults.

Same batches and the same per-launch arithmetic, so equal to the bit (tolerance 0): rated
launches, diverged ones (a steeply falling mu and a weak clutch let the constant-torque
engine run away) and unrated ones (a scenario too short for the car to move).
"""

import numpy as np
import pytest

from judderlab.friction.laws import LinearFriction
from judderlab.vehicle.launch import LaunchCase, LaunchScenario, launch_ratings, simulate_launches
from judderlab.vehicle.preset import c180


def _columns_of_results(results):
    amp = np.array([np.nan if (r.status != "ok" or r.rating is None) else float(r.rating.amplitude_ms2)
                    for r in results])
    window = np.array([(np.nan, np.nan) if r.judder is None else r.judder.window_s for r in results], dtype=float)
    return {"amplitude_ms2": amp, "status": np.array([r.status for r in results]),
            "rating_window_start_s": window[:, 0], "rating_window_end_s": window[:, 1],
            "window_rule": np.array(["" if r.judder is None else r.judder.window_rule for r in results])}


@pytest.mark.parametrize("scenario", [None, LaunchScenario(t_end=0.05)])
def test_ratings_equal_the_launch_results_to_the_bit(scenario):
    laws = [LinearFriction(0.43, -0.0015), LinearFriction(0.43, -0.03), LinearFriction(0.43, 0.01),
            LinearFriction(0.3, -0.01)]
    vehicles = [c180(), c180().replace(half_shaft_damping=2.0)]
    cases = list(laws) + [LaunchCase(laws[0], vehicle=v) for v in vehicles]
    expected = _columns_of_results(simulate_launches(c180(), cases, scenario))
    got = launch_ratings(c180(), cases, scenario)
    assert set(got) == set(expected)
    for key, value in expected.items():
        np.testing.assert_array_equal(got[key], value, err_msg=key)
    if scenario is None:  # the set holds rated and diverged launches
        assert np.isfinite(got["amplitude_ms2"]).any() and (got["status"] == "diverged").any()
    else:  # finished, never moved: unrated
        assert (got["status"] == "ok").all() and np.isnan(got["amplitude_ms2"]).all()
