"""Result objects: frames, CSV round trip, summary."""

from __future__ import annotations

import json

import numpy as np
import pytest

from judderlab.drivetrain import Clutch, Constant, Inertia, Network, SpeedSource, simulate
from judderlab.friction import LinearFriction


@pytest.fixture(scope="module")
def result():
    net = Network([SpeedSource("motor", "motor", Constant(50.0)), Inertia("fly", 0.5),
                   Clutch("clutch", "motor", "fly", Constant(500.0), LinearFriction(0.3), 0.1)])
    return simulate(net, t_end=1.0, output_interval=1e-2, solver="batch")


def test_to_frame_holds_every_column_indexed_by_time(result):
    pd = pytest.importorskip("pandas")
    frame = result.to_frame()
    assert isinstance(frame, pd.DataFrame)
    assert frame.index.name == "t"
    assert list(frame.columns) == list(result.columns)
    np.testing.assert_array_equal(frame["fly.w"].to_numpy(), result["fly.w"])


def test_csv_round_trip_and_metadata(result, tmp_path):
    path = result.write_csv(tmp_path / "out" / "r.csv")
    lines = path.read_text().splitlines()
    meta = json.loads(lines[0][2:])
    assert meta["solver"] == "batch" and "judderlab" in meta  # results carry version and settings
    assert lines[1].startswith("# units: s,")
    header = lines[2].split(",")
    data = np.loadtxt(path, delimiter=",", comments="#", skiprows=3)
    np.testing.assert_array_equal(data[:, header.index("fly.w")], result["fly.w"])  # repr() round-trips exactly
    assert json.loads(json.dumps(result.summary()))["status"] == "ok"
