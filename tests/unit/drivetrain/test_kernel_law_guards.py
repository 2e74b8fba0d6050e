"""Friction-law guards of the kernels: mu clamped at zero (with a warning), unknown kinds refused."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from judderlab.bench import RPM, BenchParameters, EngagementProtocol
from judderlab.bench.fast import simulate_engagements
from judderlab.drivetrain import Clutch, Inertia, Network, SpeedSource, simulate, simulate_batch
from judderlab.drivetrain.signals import Constant
from judderlab.errors import ModelError
from judderlab.friction import LinearFriction, PolynomialFriction


def _slipping(law):
    """A motor at 20 rad/s drives a free disc through a clutch (r_m = 0.1 m, 100 N)."""
    return Network((SpeedSource("motor", "motor", Constant(20.0)), Inertia("disc", 0.05),
                    Clutch("c", "motor", "disc", 100.0, law, 0.1, surfaces=1)))


@pytest.mark.parametrize("law", [LinearFriction(0.1, -0.1), PolynomialFriction((0.1, -0.1))],
                         ids=["linear", "polynomial"])
def test_negative_mu_is_clamped_at_zero_with_a_warning(law):
    """mu = 0.1 - 0.1 v is negative beyond v = 1 m/s (w_rel = 10 rad/s); the disc starts at
    rest, v = 2 m/s: without the clamp the clutch would push the disc backwards (mu = -0.1)."""
    res = simulate(_slipping(law), t_end=0.5, output_interval=1e-3, solver="batch")
    assert res.status == "ok"
    assert any("clamped at 0" in w and "clutch c" in w for w in res.warnings), res.warnings
    # the clutch never drives the wrong way: its power on the slip is never negative,
    # and the disc never turns backwards (it stays at rest while mu would be < 0)
    assert np.all(-res["c.tau"] * res["c.w_rel"] >= 0.0)
    assert np.all(res["disc.w"] >= 0.0)
    np.testing.assert_array_equal(res["c.tau"][res["c.v"] > 1.0 + 1e-9], 0.0)


def test_a_law_that_stays_positive_gives_no_warning():
    res = simulate(_slipping(LinearFriction(0.3, -0.01)), t_end=0.2, output_interval=1e-3, solver="batch")
    assert res.warnings == []


def test_fused_bench_kernel_clamps_too():
    """The bench's fused kernel: a law negative at the bench's sliding speeds (~4 m/s at
    500 rpm) gives no torque there and a warning per member."""
    laws = [LinearFriction(0.1, -0.05), LinearFriction(0.45, -0.003)]
    ew = simulate_engagements(laws, np.full(2, 500 * RPM), np.full(2, 0.2), BenchParameters(), EngagementProtocol(),
                              dt=1e-3, output_interval=1e-2)
    assert ew.mu_min[0] < 0 <= ew.mu_min[1]
    assert "clamped at 0" in ew.warnings[0][0] and ew.warnings[1] == []
    # no torque while mu would be negative: the bar stays at rest (mu < 0 from the start)
    np.testing.assert_array_equal(ew.angle_coupled[0], 0.0)


@dataclass(frozen=True)
class _Unknown:
    """A law the kernels do not implement (compiled with the table's code)."""

    mu0: float = 0.4
    kind = "mylaw"

    def mu(self, v):
        return self.mu0 + 0 * np.asarray(v, dtype=float)

    def dmu_dv(self, v):
        return 0 * np.asarray(v, dtype=float)

    def _compiled(self):
        return 3, [1.0, 0.0, self.mu0]


@dataclass(frozen=True)
class _Mislabelled(_Unknown):
    """A known kind whose compiled code is not the kernel's for it."""

    kind = "linear"


@pytest.mark.parametrize("law, kind", [(_Unknown(), "mylaw"), (_Mislabelled(), "linear")])
def test_unknown_law_kind_fails_naming_it(law, kind):
    net = _slipping(law)
    for call in (lambda: simulate_batch([net], t_end=0.1), lambda: simulate(net, t_end=0.1, solver="batch")):
        with pytest.raises(ModelError, match=f"friction law kind '{kind}'") as info:
            call()
        assert info.value.field == "c"
