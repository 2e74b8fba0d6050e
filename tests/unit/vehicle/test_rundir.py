"""write_launch_dir: the run folder of `judderlab launch --out`, written from a notebook."""

import json

import pytest

from judderlab.errors import OutputError
from judderlab.friction.laws import LinearFriction
from judderlab.report.inputs import classify
from judderlab.vehicle import load_vehicle, simulate_launches
from judderlab.vehicle.launch import LaunchCase
from judderlab.vehicle.rundir import write_launch_dir


def test_a_launch_folder_the_report_reads(tmp_path):
    results = simulate_launches(load_vehicle("c180"), [LaunchCase(LinearFriction(0.43, -0.0015), label="law")])
    out = tmp_path / "launch-out"
    written = write_launch_dir(out, results)
    assert sorted(p.relative_to(out).as_posix() for p in written) == [
        "launches.json", "plots/01_law.png", "run.json", "series/01_law.csv"]
    assert classify(out) == "run-dir:judderlab launch"
    info = json.loads((out / "run.json").read_text())
    assert info["preset"] == "c180" and info["cases"] == [{"label": "law", "law": results[0].law}]
    assert json.loads((out / "launches.json").read_text()) == json.loads(json.dumps(
        [r.to_dict() for r in results], default=lambda v: v.tolist()))
    with pytest.raises(OutputError) as err:  # a finished run is replaced only with overwrite
        write_launch_dir(out, results)
    assert err.value.field == "out"
