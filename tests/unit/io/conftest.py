"""Fixtures for the record readers: a small seeded record with every canonical channel."""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.io import Record


def make_record(n: int = 200, rate: float = 50.0, seed: int = 4) -> Record:
    """An engagement-like record: motor at 1500 rpm, disc speeding up, noisy torque.

    Values are deliberately not round numbers (noise, 1/3 steps) so that a reader that
    loses digits fails the exact round trip.
    """
    rng = np.random.default_rng(seed)
    time = np.arange(n) / rate
    motor = np.full(n, 1500 * 2 * np.pi / 60) + rng.normal(0, 0.01, n)
    disc = np.minimum(motor, time * 40.0 / 3.0)
    torque = 135.0 + rng.normal(0, 2.7, n)
    return Record(
        time=time,
        motor_speed=motor,
        disc_speed=disc,
        torque=torque,
        normal_force=1800.0 + rng.normal(0, 50.0, n),
        temperature=150.0 + time / 7.0,
        condition=np.where(time < time[n // 2], "150C", "after cooling, 150C"),
    )


@pytest.fixture
def record() -> Record:
    return make_record()


def assert_same(read: Record, written: Record, atol: float = 0.0) -> None:
    """Every channel of ``written`` equal in ``read`` (exactly when atol == 0)."""
    assert read.channels == written.channels
    for name in written.channels:
        got, want = getattr(read, name), getattr(written, name)
        if name == "condition":
            np.testing.assert_array_equal(got, want)
        else:
            np.testing.assert_allclose(got, want, rtol=0, atol=atol, err_msg=name)


@pytest.fixture(name="make_record")
def _make_record_fixture():
    return make_record


@pytest.fixture(name="assert_same")
def _assert_same_fixture():
    return assert_same
