"""The rating pass's filter segment step from the time grid's step counts (issue 17:
``_rating_kernel._step_counts`` / ``_counted_median``, made once per batch) against the
selection over each segment's steps it replaces (``rate_rows(..., counted=False)``, numba's
``np.median``), and the two-section filter with its coefficients in locals against the
loop over the sections (``scipy.signal.sosfilt``'s arithmetic).

Order statistics are exact, so the comparison is equality to the bit (``tobytes``): the
median steps, and every output of ``rate_rows`` on launch batches and on synthetic traces
over grids of several intervals; a grid with more distinct steps than are counted takes
the selection (then the same code runs both ways, which the test states, not relies on).
"""

import numpy as np
import pytest

from judderlab.friction.laws import LinearFriction
from judderlab.programme import montecarlo as mc
from judderlab.vehicle import judder_metrics as jm
from judderlab.vehicle import launch
from judderlab.vehicle._rating_kernel import (
    _MAX_STEPS,
    _butter_bandpass_sos,
    _counted_median,
    _sosfilt_inplace,
    _sosfilt_zi,
    _step_counts,
    accel_rows,
    rate_rows,
)
from judderlab.vehicle.launch import LaunchScenario
from judderlab.vehicle.preset import c180


def _rate(t, accel, gearbox, n_valid, eligible, lockup, mode, counted):
    B = accel.shape[0]
    out = [np.empty(B), np.empty(B), np.empty(B), np.empty(B, dtype=np.int64)]
    rate_rows(t, accel, gearbox, n_valid, eligible, lockup, mode, jm.RATING_REST_SPEED, jm.RATING_REST_S,
              jm.RATING_MOTION_ACCEL, jm.RATING_LOCKUP_MARGIN_S, 1.0, 2.0, *out, counted)
    return out


def _assert_same(a, b):
    for x, y in zip(a, b):
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes()


@pytest.mark.parametrize("dt", [1e-3, 5e-4, 1e-4, 3e-3])
def test_counted_median_equals_the_median_of_every_run_of_steps(dt):
    t = np.arange(int(round(3.5 / dt)) + 1) * dt
    vals, counts = _step_counts(t)
    assert 0 < vals.size <= _MAX_STEPS and counts.shape == (vals.size, t.size)
    d = np.diff(t)
    rng = np.random.default_rng(7)
    for j0, j1 in [(0, d.size), (0, 1), (0, 2), (d.size - 1, d.size)] + [
            tuple(sorted(rng.integers(0, d.size + 1, 2))) for _ in range(300)]:
        if j1 > j0:
            assert _counted_median(vals, counts, j0, j1) == np.median(d[j0:j1])
    assert np.isnan(_counted_median(vals, counts, 5, 5))


def test_a_grid_of_many_steps_is_not_counted():
    t = np.cumsum(np.random.default_rng(1).uniform(0.9e-3, 1.1e-3, 500))
    vals, _ = _step_counts(t)
    assert vals.size == 0  # rate_rows then selects over each segment's steps
    t[10] = np.nan
    assert _step_counts(t)[0].size == 0


def _synthetic(t, B, seed):
    """Launch-like traces: the gearbox starts turning at a take-up, the acceleration steps up
    at the car's motion start and carries a 9-14 Hz oscillation until a lock-up."""
    rng = np.random.default_rng(seed)
    take = rng.uniform(0.1, 0.6, B)
    move = take + rng.uniform(0.05, 0.4, B)
    lock = move + rng.uniform(0.3, 2.0, B)
    f = rng.uniform(9.0, 14.0, B)
    tt = t[None, :]
    accel = (np.where(tt > move[:, None], 1.5, 0.0) + np.where((tt > move[:, None]) & (tt < lock[:, None]),
             rng.uniform(0.2, 3.0, B)[:, None] * np.sin(2 * np.pi * f[:, None] * tt), 0.0)
             + 1e-3 * rng.standard_normal((B, t.size)))
    gearbox = np.where(tt > take[:, None], 10.0 * (tt - take[:, None]), 0.0)
    lockup = np.where(rng.uniform(size=B) < 0.8, lock, np.nan)
    n_valid = np.where(rng.uniform(size=B) < 0.9, t.size, rng.integers(4, t.size, B)).astype(np.int64)
    return accel, gearbox, n_valid, np.ones(B, dtype=bool), lockup, f


@pytest.mark.parametrize("dt", [1e-3, 5e-4, 2e-3])
def test_rate_rows_by_counts_equals_by_selection_on_synthetic_traces(dt):
    t = np.arange(int(round(3.0 / dt)) + 1) * dt
    accel, gearbox, n_valid, eligible, lockup, mode = _synthetic(t, 60, seed=int(dt * 1e5))
    counted = _rate(t, accel, gearbox, n_valid, eligible, lockup, mode, True)
    selected = _rate(t, accel, gearbox, n_valid, eligible, lockup, mode, False)
    _assert_same(counted, selected)
    assert np.isfinite(counted[0]).sum() > 30  # most are rated: the segments' steps were used


def test_rate_rows_by_counts_equals_by_selection_on_a_launch_batch():
    rng = np.random.default_rng(2)
    payload = mc._LaunchChunk(LinearFriction(0.43, -0.0015), c180(), LaunchScenario(), None,
                              0.01 * rng.standard_normal(12), 0.001 * rng.standard_normal(12), (), np.zeros((12, 0)),
                              12)
    cases, plan = mc._prepare_chunk(payload)
    (members, batch), = launch._run_plan(plan)
    vehicles = [plan.resolved[k][0] for k in members]
    accel = np.empty((len(members), batch.t.size))
    accel_rows(batch.column(vehicles[0].drive_column), batch.column("road.tau"),
               np.array([v.wheel_radius for v in vehicles]), np.array([v.grade_torque for v in vehicles]),
               np.array([v.vehicle_node_inertia for v in vehicles]), accel)
    moved, lockup = launch._moved_and_lockup(batch.events)
    eligible = (np.array(batch.status) == "ok") & moved
    args = (np.ascontiguousarray(batch.t), accel, np.ascontiguousarray(batch.column("gearbox.w")),
            np.asarray(batch.n_valid, dtype=np.int64), eligible, lockup, plan.modes)
    counted, selected = _rate(*args, True), _rate(*args, False)
    _assert_same(counted, selected)
    assert np.isfinite(counted[0]).all()


def test_two_section_filter_in_locals_equals_the_loop_over_sections():
    sos = np.empty((2, 6))
    _butter_bandpass_sos(7.0, 14.0, 1000.0, sos)
    zi = np.empty((2, 2))
    _sosfilt_zi(sos, zi)
    x = np.random.default_rng(4).standard_normal(3000)
    expected = x.copy()
    z = zi * x[0]
    for i in range(expected.size):  # sosfilt's direct form II transposed, section by section
        cur = expected[i]
        for s in range(2):
            new = sos[s, 0] * cur + z[s, 0]
            z[s, 0] = sos[s, 1] * cur - sos[s, 4] * new + z[s, 1]
            z[s, 1] = sos[s, 2] * cur - sos[s, 5] * new
            cur = new
        expected[i] = cur
    got = x.copy()
    _sosfilt_inplace(sos, got, zi, got[0])
    assert got.tobytes() == expected.tobytes()


def test_columns_read_from_the_engine_chunks_equal_the_batch_columns():
    """launch._batch_column against BatchResult.column for every column of a batch of several
    engine chunks (node factors of the gear clusters, the clutches' |w_rel| r_m), and
    launch._batch_accel against accel_rows on the batch's columns: to the bit."""
    from judderlab.drivetrain import simulate_batch
    from judderlab.drivetrain.result import _column_spec
    from judderlab.vehicle.preset import vehicle_network

    vehicle = c180()
    laws = [LinearFriction(0.43 + 0.01 * k, -0.0015) for k in range(5)]
    nets = [vehicle_network(vehicle.replace(vehicle_mass=1300.0 + 40 * k), law) for k, law in enumerate(laws)]
    batch = simulate_batch(nets, t_end=0.6, output_interval=1e-3, chunk_size=2, kernel="generic")
    assert len(batch.chunks) == 3
    names = [s[0] for s in _column_spec(batch.compiled)]
    assert any(s[3] is not None and s[3][0] == "node_r" for s in _column_spec(batch.compiled))
    for name in names:
        try:
            expected = batch.column(name)
        except KeyError:  # not recorded
            continue
        got = launch._batch_column(batch, name)
        assert got.dtype == expected.dtype and got.tobytes() == expected.tobytes(), name
    vehicles = [vehicle.replace(vehicle_mass=1300.0 + 40 * k) for k in range(5)]
    expected = batch.column(vehicle.drive_column)
    accel_rows(expected, batch.column("road.tau"), np.array([v.wheel_radius for v in vehicles]),
               np.array([v.grade_torque for v in vehicles]), np.array([v.vehicle_node_inertia for v in vehicles]),
               expected)
    assert launch._batch_accel(batch, vehicles).tobytes() == expected.tobytes()
    assert np.abs(expected).max() > 0.1  # the car accelerates: not a trivially equal zero block


def test_a_batch_of_fewer_members_than_steps_is_not_counted():
    """The counts (distinct steps x samples) are made only where the grid has no more distinct
    steps than the batch has members, so they are never larger than the block of
    accelerations (a batch of one launch over 10^7 samples would count 28 steps, 2.2 GB); a
    smaller batch selects over each segment's steps, the same bits."""
    t = np.arange(3001) * 1e-3
    k = _step_counts(t)[0].size
    assert 2 < k <= _MAX_STEPS
    assert _step_counts(t, k)[0].size == k and _step_counts(t, k - 1)[0].size == 0
    accel, gearbox, n_valid, eligible, lockup, mode = _synthetic(t, k - 1, seed=11)
    _assert_same(_rate(t, accel, gearbox, n_valid, eligible, lockup, mode, True),
                 _rate(t, accel, gearbox, n_valid, eligible, lockup, mode, False))
