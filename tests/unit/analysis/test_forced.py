"""Forced judder (normal force +-5 % of 1500 N at the slip frequency, mu' = 0) on the bench.

With mu' = 0 the slipping bench is exactly linear, so the batched simulation's
steady-state amplitude must equal the linear forced response Eq. (2) of
judderlab.analysis.forced - which is itself checked against the one-DOF closed form
T_a / sqrt((K - J W^2)^2 + (C W)^2). Tolerances: 1e-4 relative between simulation and
Eq. (2) (RK4 at 1 ms and a residual free transient of exp(-C t_settle / 2J) < 1e-7 of
the start; the least-squares harmonic fit over 2 s), 1e-12 between Eq. (2) and the
closed form (both are direct linear algebra).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.analysis.forced import bench_pulsation_sweep
from judderlab.bench.preset import BenchParameters


def test_pulsation_resonance_matches_linear_forced_response():
    p = BenchParameters()
    rpm = np.array([350.0, 450.0, 500.0, 510.0, 520.0, 560.0, 650.0])
    C = np.array([0.3, 0.6])
    res = bench_pulsation_sweep(rpm * math.pi / 30, C, normal_force=1500.0, pulsation=0.05)
    assert (res.status == "ok").all()
    np.testing.assert_allclose(res.amplitude_sim, res.amplitude_linear, rtol=1e-4)
    W = rpm * math.pi / 30
    T_a = p.surfaces * 0.05 * 1500.0 * p.mean_radius * 0.5
    closed = T_a / np.sqrt((p.stiffness - p.inertia * W**2) ** 2 + (C[:, None] * W) ** 2)
    np.testing.assert_allclose(res.amplitude_linear, closed, rtol=1e-12)
    # resonance where the slip speed matches sqrt(K/J) = 53.45 rad/s (510 rpm), and the
    # amplitude there set by the damping alone, T_a / (C W): twice the damping, half the
    # amplitude (to 1 %: K - J W^2 = 0.16 N m/rad at 510 rpm against C W = 16-32)
    assert rpm[np.argmax(res.amplitude_sim[0])] == 510.0
    k = int(np.flatnonzero(rpm == 510.0)[0])
    assert res.amplitude_sim[0, k] / res.amplitude_sim[1, k] == pytest.approx(2.0, rel=0.01)
    ax = res.plot()  # Fig. 41: one curve per damping, simulation as dots
    assert len(ax.lines) == 2 * C.size
