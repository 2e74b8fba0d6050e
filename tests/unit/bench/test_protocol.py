"""Engagement protocol: typed steps, the normal-force profile and the windows."""

import pytest

from judderlab.bench import EngagementProtocol, Open, Ramp, RingDown, Slip
from judderlab.drivetrain.signals import Table, evaluate
from judderlab.errors import ModelError


def test_default_protocol_and_windows():
    p = EngagementProtocol()
    assert p.duration == pytest.approx(4.31, abs=1e-12)
    w = p.windows()
    assert w.slip_start == pytest.approx(0.3)
    assert w.coupled == pytest.approx((0.4, 2.3))
    assert w.open_start == pytest.approx(2.3)
    assert w.open_end == pytest.approx(2.31)
    assert w.free == pytest.approx((2.36, 4.31))
    assert w.end == pytest.approx(4.31)


def test_normal_force_profile():
    force = EngagementProtocol().normal_force(1800.0)
    assert isinstance(force, Table)
    assert force.times == pytest.approx((0.0, 0.3, 2.3, 2.31))
    assert force.values == (0.0, 1800.0, 1800.0, 0.0)
    assert evaluate(force, 0.15) == pytest.approx(900.0)
    assert evaluate(force, 3.0) == 0.0  # open: the clutch is free


def test_ramp_force_overrides_the_bench_force():
    p = EngagementProtocol((Ramp(0.2, force=1500.0), Slip(1.5), Open(0.02), RingDown(1.0)))
    assert max(p.normal_force(1800.0).values) == 1500.0
    assert p.windows().coupled == pytest.approx((0.3, 1.7))


@pytest.mark.parametrize("steps", [
    (Slip(), Ramp(), Open(), RingDown()),
    (Ramp(), Slip(), RingDown()),
    (),
])
def test_steps_must_come_in_order(steps):
    with pytest.raises(ModelError, match="Ramp, Slip, Open, RingDown"):
        EngagementProtocol(steps)


@pytest.mark.parametrize("make", [lambda: Ramp(0.0), lambda: Slip(-1.0), lambda: Slip(1.0, settle=1.0),
                                  lambda: Open(float("inf")), lambda: RingDown(1.0, settle=-0.1),
                                  lambda: Ramp(0.3, force=0.0)])
def test_bad_steps(make):
    with pytest.raises(ModelError):
        make()
