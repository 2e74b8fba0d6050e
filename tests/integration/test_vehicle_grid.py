"""The judder-onset grid over mu' x driveline damping (the vehicle's Maucher Fig. 38), on the
rigid-tyre c180-thesis-sim, where the half-shaft damping varied here is the judder mode's only
damper (on the calibrated c180 the tyres carry most of it)."""

import numpy as np
import pytest

from judderlab.vehicle import c180_thesis_sim
from judderlab.vehicle.grid import judder_onset_grid

GRADIENTS = [-0.003, -0.0015, 0.0, 0.005]   # s/m
DAMPINGS = [1.0, 4.0, 16.0]                 # half-shaft damping, N m s/rad


@pytest.fixture(scope="module")
def grid():
    return judder_onset_grid(c180_thesis_sim(), GRADIENTS, DAMPINGS)


def test_grid_runs_as_one_batch(grid):
    assert grid.p2p_ms2.shape == (4, 3)
    assert grid.metadata["batch"] == 12
    assert np.all(grid.status == "ok")


def test_more_negative_gradient_more_judder(grid):
    # Maucher: a falling mu drives the oscillation; at every damping the amplitude grows
    # as mu' becomes more negative
    for j in range(len(DAMPINGS)):
        assert np.all(np.diff(grid.p2p_ms2[:, j]) < 0), grid.p2p_ms2[:, j]


def test_more_damping_less_judder_for_falling_mu(grid):
    for i, g in enumerate(GRADIENTS):
        if g < 0:
            assert np.all(np.diff(grid.p2p_ms2[i]) < 0), grid.p2p_ms2[i]


def test_rising_mu_never_judders(grid):
    # thesis §4.4, Fig. 39: a positive gradient never gives self-excited judder
    assert all(v == "acceptable" for v in grid.verdict[-1])


def test_onset_follows_the_linear_stability_boundary(grid):
    """Where the linearised first slipping mode is clearly unstable (zeta < -0.5 %) the
    launch judders unacceptably; where it is clearly damped (zeta > +0.5 %) it does not.
    The +-0.5 % band leaves the neutral members to the slip time: a barely growing mode
    needs longer than a launch to reach the limit."""
    zeta = grid.damping_ratio
    unstable = zeta < -0.005
    damped = zeta > 0.005
    assert unstable.any() and damped.any()
    assert all(v == "not acceptable" for v in grid.verdict[unstable])
    assert all(v == "acceptable" for v in grid.verdict[damped])


def test_records_csv_and_plot(grid, tmp_path):
    rec = grid.to_records()
    assert len(rec) == 12 and {"gradient_s_m", "half_shaft_damping_Nms", "accel_p2p_ms2", "verdict"} <= set(rec[0])
    text = grid.to_csv_text()
    assert text.count("\n") == 14  # metadata, header, 12 rows
    import matplotlib

    matplotlib.use("Agg")
    ax = grid.plot()
    ax.figure.savefig(tmp_path / "grid.png")
    assert (tmp_path / "grid.png").stat().st_size > 1000
