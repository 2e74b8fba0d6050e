"""Per-engagement CSV: written, read back with csv and numpy, values exact."""

import csv
import math

import numpy as np
import pytest

from judderlab.dyno import synthesize_engagements
from judderlab.errors import IdentificationError
from judderlab.friction import LinearFriction
from judderlab.identify import analyse_record, fit_linear_lstsq
from judderlab.identify.export import (
    ENGAGEMENT_COLUMNS,
    engagement_rows,
    engagements_to_csv_text,
    write_engagements_csv,
)


@pytest.fixture(scope="module")
def analysis():
    # 4 engagements, the last cut half-way through its slip: 3 complete + 1 incomplete
    rec = synthesize_engagements(LinearFriction(0.43, -0.003), 4, torque_noise=0.02, seed=3,
                                 start_temperature=150.0, cut_last=True)
    p = rec.parameters
    result = analyse_record(rec.time, rec.motor_speed, rec.disc_speed, rec.torque, normal_force=rec.normal_force,
                            outer_radius=p.outer_radius, inner_radius=p.inner_radius, surfaces=p.surfaces,
                            temperature=rec.temperature)
    assert len(result.segmentation.engagements) == 3 and len(result.segmentation.incomplete) == 1
    return result


def _expected(analysis):
    """(row index -> values) computed directly from the analysis, complete engagements."""
    out = []
    for e, pts, st in zip(analysis.segmentation.engagements, analysis.points, analysis.stats):
        params, report = fit_linear_lstsq(pts.v, pts.mu)
        out.append(dict(start_sample=e.start, start_time_s=st.start_time, slip_time_s=st.slip_time,
                        start_temperature_degC=st.start_temperature, peak_temperature_degC=st.peak_temperature,
                        dissipated_energy_J=st.dissipated_energy,
                        peak_specific_power_W_cm2=st.peak_specific_power, regime=st.regime, n_points=len(pts),
                        mu0=params["mu0"], slope_s_m=params["gradient"], r2=report.r2))
    return out


def test_write_and_read_back_exact(tmp_path, analysis):
    labels = ["150C"] * 3
    path = write_engagements_csv(tmp_path / "engagements.csv", analysis, conditions=labels)
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0].keys()) == ENGAGEMENT_COLUMNS
    assert [r["status"] for r in rows] == ["complete"] * 3 + ["incomplete"]
    assert [int(r["engagement"]) for r in rows] == [0, 1, 2, 3]
    assert rows[3]["reason"] == "record ends before lock-up"
    assert rows[3]["slip_time_s"] == "" and rows[3]["mu0"] == "" and rows[3]["condition"] == ""
    for row, want in zip(rows[:3], _expected(analysis)):
        assert row["condition"] == "150C" and row["reason"] == ""
        assert int(row["start_sample"]) == want["start_sample"]
        assert int(row["n_points"]) == want["n_points"]
        assert row["regime"] == want["regime"]
        for name in ("start_time_s", "slip_time_s", "start_temperature_degC", "peak_temperature_degC",
                     "dissipated_energy_J", "peak_specific_power_W_cm2", "mu0", "slope_s_m", "r2"):
            # repr floats: the exact float64 comes back (no tolerance)
            assert float(row[name]) == want[name], name

    # the same numbers through numpy (empty fields -> nan)
    table = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    want = _expected(analysis)
    np.testing.assert_array_equal(table["mu0"][:3], [w["mu0"] for w in want])
    np.testing.assert_array_equal(table["dissipated_energy_J"][:3], [w["dissipated_energy_J"] for w in want])
    assert math.isnan(table["mu0"][3])


def test_sanity_of_values(analysis):
    rows = engagement_rows(analysis)
    done = [r for r in rows if r["status"] == "complete"]
    # truth mu = 0.43 - 0.003 v; per-engagement fit of ~100 points with 2 % noise: loose, stated bounds
    assert all(abs(r["slope_s_m"] + 0.003) < 0.002 for r in done), [r["slope_s_m"] for r in done]
    assert all(abs(r["mu0"] - 0.43) < 0.02 for r in done)
    # J omega^2 / 2 = 24.7 kJ dissipated per engagement (prescribed motor speed), 2 % for sampling at 50 Hz
    assert all(r["dissipated_energy_J"] == pytest.approx(24674.0, rel=0.02) for r in done)
    assert all(r["peak_temperature_degC"] >= r["start_temperature_degC"] for r in done)


def test_sample_conditions_label_incomplete_too(analysis):
    n = int(analysis.segmentation.incomplete[0].stop) + 1
    labels = np.array(["60C"] * n)
    rows = engagement_rows(analysis, sample_conditions=labels)
    assert [r["condition"] for r in rows] == ["60C"] * 4


def test_given_fits_and_missing_fit(analysis):
    pts = analysis.points
    fits = [fit_linear_lstsq(p.v, p.mu) for p in pts]
    fits[1] = None
    rows = engagement_rows(analysis, fits=fits)
    assert rows[1]["mu0"] is None and rows[1]["reason"] == "fit: not given"
    assert rows[0]["mu0"] == fits[0][0]["mu0"]
    text = engagements_to_csv_text(analysis, fits=fits)
    assert text.splitlines()[0] == ",".join(ENGAGEMENT_COLUMNS)
    assert len(text.splitlines()) == 5


def test_never_overwrites_an_input(tmp_path, analysis):
    source = tmp_path / "record.tdms"
    source.write_bytes(b"not touched")
    with pytest.raises(FileExistsError, match="input record"):
        write_engagements_csv(source, analysis, inputs=[source], overwrite=True)
    assert source.read_bytes() == b"not touched"
    out = write_engagements_csv(tmp_path / "e.csv", analysis)
    with pytest.raises(FileExistsError, match="exists"):
        write_engagements_csv(out, analysis)
    write_engagements_csv(out, analysis, overwrite=True)
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_argument_errors(analysis):
    with pytest.raises(IdentificationError, match="one label per complete engagement"):
        engagement_rows(analysis, conditions=["a"])
    with pytest.raises(IdentificationError, match="not both"):
        engagement_rows(analysis, conditions=["a"] * 3, sample_conditions=["a"])
    with pytest.raises(IdentificationError, match="one per complete engagement"):
        engagement_rows(analysis, fits=[])
