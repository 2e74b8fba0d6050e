"""launch_ratings (launch-mc's columns, rated across the batch) against simulate_launches'
LaunchResults (rated launch by launch).

The same batches on the engine (the rating's three columns and no energies recorded: the
kernel's states are the same to the bit), so the statuses, rating windows and rules are
equal to the bit, and so is the judder band's centre (:func:`_modes_hz`, the same
linearisation and LAPACK call per launch). So are the amplitudes: a launch rated alone
band-passes its trace with the batch pass's compiled filter
(:func:`judderlab.vehicle.judder_metrics.band_pass` of order 2 is ``_rating_kernel._band_pass``).
That filter against scipy's design and ``sosfiltfilt`` (the band-pass before, still the
one of other orders): the Butterworth sections in closed form within 1e-14 of
``scipy.signal.butter``'s, ``sosfilt_zi``'s 2 x 2 systems and the detrending line in
closed form, the filtered trace within 1e-11 of its largest value (round-off amplified by
the recursion; the amplitudes of launch-mc -n 1000 moved by at most 1.2e-13 relative).
Rated launches, diverged ones (a steeply falling mu and a weak clutch let the
constant-torque engine run away) and unrated ones (a scenario too short for the car to
move) are covered.
"""

import numpy as np
import pytest

from judderlab.friction.laws import LinearFriction
from judderlab.vehicle.launch import (
    LaunchCase,
    LaunchScenario,
    _mode_hz,
    _modes_hz,
    launch_ratings,
    simulate_launches,
)
from judderlab.vehicle.preset import c180, vehicle_network

AMPLITUDE_RTOL = 0.0  # the same compiled band-pass on the same trace: equal to the bit


def _columns_of_results(results):
    amp = np.array([np.nan if (r.status != "ok" or r.rating is None) else float(r.rating.amplitude_ms2)
                    for r in results])
    window = np.array([(np.nan, np.nan) if r.judder is None else r.judder.window_s for r in results], dtype=float)
    return {"amplitude_ms2": amp, "status": np.array([r.status for r in results]),
            "rating_window_start_s": window[:, 0], "rating_window_end_s": window[:, 1],
            "window_rule": np.array(["" if r.judder is None else r.judder.window_rule for r in results])}


def assert_same_ratings(got, expected):
    assert set(got) == set(expected)
    for key in ("status", "rating_window_start_s", "rating_window_end_s", "window_rule"):
        np.testing.assert_array_equal(got[key], expected[key], err_msg=key)
    np.testing.assert_array_equal(np.isnan(got["amplitude_ms2"]), np.isnan(expected["amplitude_ms2"]))
    np.testing.assert_allclose(got["amplitude_ms2"], expected["amplitude_ms2"], rtol=AMPLITUDE_RTOL, atol=0)


@pytest.mark.parametrize("scenario", [None, LaunchScenario(t_end=0.05)])
def test_ratings_equal_the_launch_results(scenario):
    laws = [LinearFriction(0.43, -0.0015), LinearFriction(0.43, -0.03), LinearFriction(0.43, 0.01),
            LinearFriction(0.3, -0.01)]
    vehicles = [c180(), c180().replace(half_shaft_damping=2.0)]
    cases = list(laws) + [LaunchCase(laws[0], vehicle=v) for v in vehicles]
    expected = _columns_of_results(simulate_launches(c180(), cases, scenario))
    got = launch_ratings(c180(), cases, scenario)
    assert_same_ratings(got, expected)
    if scenario is None:  # the set holds rated and diverged launches
        assert np.isfinite(got["amplitude_ms2"]).any() and (got["status"] == "diverged").any()
    else:  # finished, never moved: unrated
        assert (got["status"] == "ok").all() and np.isnan(got["amplitude_ms2"]).all()


def test_batched_modes_equal_the_per_launch_linearisation_to_the_bit():
    rng = np.random.default_rng(3)
    base = c180()
    resolved, laws = [], []
    for k in range(7):
        law = LinearFriction(0.43 + 0.01 * rng.standard_normal(), -0.0015 + 0.001 * rng.standard_normal())
        veh = base.replace(vehicle_mass=base.vehicle_mass * np.exp(0.05 * rng.standard_normal()),
                           half_shaft_damping=base.half_shaft_damping * np.exp(0.3 * rng.standard_normal()),
                           clamp_load=base.clamp_load * np.exp(0.05 * rng.standard_normal()),
                           # one launch of another gear: another structure, linearised alone
                           gear_ratio=base.gear_ratio * (1.5 if k == 4 else 1.0))
        resolved.append((veh, LaunchScenario(), vehicle_network(veh, law, LaunchScenario())))
        laws.append(law)
    got = _modes_hz(resolved, laws)
    expected = np.array([_mode_hz(v, law, sc, net) for (v, sc, net), law in zip(resolved, laws)])
    np.testing.assert_array_equal(got, expected)
    assert len(set(got.tolist())) == 7  # every launch has its own band


def test_band_pass_design_is_scipys():
    from scipy import signal

    from judderlab.vehicle._rating_kernel import _band_pass, _butter_bandpass_sos
    from judderlab.vehicle.judder_metrics import band_pass

    x = np.cumsum(np.random.default_rng(1).standard_normal(3000)) + np.sin(np.arange(3000) * 2 * np.pi * 0.01)
    for lo, hi, fs in [(6.7, 13.4, 1000.0), (3.0, 6.0, 999.9999999), (20.0, 40.0, 1000.0)]:
        sos = np.empty((2, 6))
        _butter_bandpass_sos(lo, hi, fs, sos)
        # 1e-14 relative: the same formulas in another order (the pairing of zpk2sos kept)
        np.testing.assert_allclose(sos, signal.butter(2, [lo, hi], btype="bandpass", fs=fs, output="sos"),
                                   rtol=1e-14, atol=0)
        # scipy's band-pass: np.polyfit's line removed, sosfiltfilt with odd padding
        n = np.arange(x.size, dtype=float)
        slope, intercept = np.polyfit(n, x, 1)
        padlen = min(x.size - 1, 3 * int(np.ceil(fs / lo)))
        y = signal.sosfiltfilt(signal.butter(2, [lo, hi], btype="bandpass", fs=fs, output="sos"),
                               x - (slope * n + intercept), padlen=padlen)
        # 1e-11 of the largest value: round-off of the closed-form detrend and initial states,
        # amplified by the recursion (poles within 0.1 of the unit circle)
        np.testing.assert_allclose(_band_pass(x, fs, lo, hi), y, rtol=0, atol=1e-11 * np.abs(y).max())
        # the ratings' band-pass is the compiled one; other orders are scipy's
        np.testing.assert_array_equal(band_pass(x, fs, (lo, hi)), _band_pass(x, fs, lo, hi))
        sos3 = signal.butter(3, [lo, hi], btype="bandpass", fs=fs, output="sos")
        np.testing.assert_array_equal(band_pass(x, fs, (lo, hi), order=3),
                                      signal.sosfiltfilt(sos3, x - (slope * n + intercept), padlen=padlen))


def test_band_pass_of_any_1d_trace_runs_the_cached_compiled_filter():
    """A read-only, strided or integer trace is band-passed by the compiled filter's one
    cached specialisation (a writable C-contiguous float64 array): a read-only array is
    another numba type, so passing it through would compile a new specialisation at run
    time (seconds, and again in every process where the cache cannot be written). The
    output equals the writable trace's to the bit; a 2-D array keeps the scipy path's
    error (np.polyfit's TypeError) instead of a numba typing error."""
    from judderlab.vehicle._rating_kernel import _band_pass
    from judderlab.vehicle.judder_metrics import band_pass

    x = np.cumsum(np.random.default_rng(2).standard_normal(800))
    ref = band_pass(x, 1000.0, (8.0, 14.0))
    known = set(_band_pass.signatures)
    frozen = x.copy()
    frozen.setflags(write=False)
    strided = np.repeat(x, 2)[::2]
    np.testing.assert_array_equal(band_pass(frozen, 1000.0, (8.0, 14.0)), ref)
    np.testing.assert_array_equal(band_pass(strided, 1000.0, (8.0, 14.0)), ref)
    xi = np.arange(300) % 7
    np.testing.assert_array_equal(band_pass(xi, 1000.0, (8.0, 14.0)), band_pass(xi.astype(float), 1000.0, (8.0, 14.0)))
    assert set(_band_pass.signatures) == known
    assert not frozen.flags.writeable  # the caller's array untouched
    with pytest.raises(TypeError):
        band_pass(np.vstack([x, x]), 1000.0, (8.0, 14.0))
