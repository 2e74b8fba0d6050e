"""The launch Monte Carlo, rated across each batch, against the same launches rated one by
one (LaunchResults of simulate_launches, the per-launch path).

Every launch is rebuilt from the Monte Carlo's own columns (the scatter draws) as
``compute_launch_chunk`` builds it and simulated in the same batches (the chunks: a batch's
step is chosen over its members, so the same batches give the same kernel bits). Statuses,
rating windows, notes and verdicts are equal; the amplitudes agree to 1e-10 relative (the
batch pass's closed-form band-pass design and detrend change the round-off only, measured
up to 1.2e-13 over 1,000 launches; see tests/unit/vehicle/test_launch_ratings.py).
"""

import numpy as np
import pytest

from judderlab.friction.laws import LinearFriction
from judderlab.programme.montecarlo import vehicle_monte_carlo
from judderlab.programme.schedule import scatter_law
from judderlab.vehicle.launch import LaunchCase, simulate_launches
from judderlab.vehicle.preset import c180
from judderlab.vehicle.rating import judder_note

LAW = LinearFriction(0.43, -0.0015)  # the launch-mc benchmark's law


@pytest.mark.parametrize("seed", [0, 7])
def test_monte_carlo_equals_the_launches_rated_one_by_one(seed):
    n, chunk = 8, 4
    mc = vehicle_monte_carlo(LAW, n, seed=seed, chunk_size=chunk)
    col = mc.launches
    base = c180()
    names = [k[len("factor_"):] for k in col if k.startswith("factor_")]
    cases = []
    for k in range(n):
        law = scatter_law(LAW, float(col["d_mu0"][k]), float(col["d_gradient"][k]))
        veh = base.replace(**{name: getattr(base, name) * float(col[f"factor_{name}"][k]) for name in names})
        cases.append(LaunchCase(law, vehicle=veh, label=f"mc{k}"))
    results = []
    for a in range(0, n, chunk):
        results += simulate_launches(base, cases[a:a + chunk])
    status = np.array([r.status for r in results])
    amp = np.array([r.rating.amplitude_ms2 if r.rating is not None else np.nan for r in results])
    start = np.array([r.judder.window_s[0] if r.judder is not None else np.nan for r in results])
    end = np.array([r.judder.window_s[1] if r.judder is not None else np.nan for r in results])
    np.testing.assert_array_equal(col["status"], status)
    np.testing.assert_array_equal(col["rating_window_start_s"], start)
    np.testing.assert_array_equal(col["rating_window_end_s"], end)
    np.testing.assert_array_equal(np.isnan(col["amplitude_ms2"]), np.isnan(amp))
    np.testing.assert_allclose(col["amplitude_ms2"], amp, rtol=1e-10, atol=0)
    np.testing.assert_array_equal(col["note"], judder_note(amp))
    verdicts = np.array([r.rating.verdict if r.rating is not None else "not measurable" for r in results])
    np.testing.assert_array_equal(mc.verdict, verdicts)
    assert np.isfinite(amp).sum() >= n // 2  # mostly rated launches: the comparison compares numbers
