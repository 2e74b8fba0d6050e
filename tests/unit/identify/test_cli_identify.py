"""`judderlab dyno-synth` and `judderlab identify` in-process (judderlab.cli.main)."""

import json

import numpy as np
import pytest

from judderlab.cli import main
from judderlab.friction.materials import load_material, shipped_material_paths

F8 = next(p for p in shipped_material_paths() if p.stem == "gregori2010_F8")


@pytest.fixture(scope="module")
def f8_record(tmp_path_factory):
    path = tmp_path_factory.mktemp("synth") / "F8.tdms"
    assert main(["dyno-synth", "--material", str(F8), "--engagements", "6", "--out", str(path), "--seed", "5"]) == 0
    return path


def test_dyno_synth_writes_labelled_record(f8_record):
    from judderlab.io import read

    rec, meta = read(f8_record)
    assert set(np.unique(rec.condition)) == {"60C", "150C", "250C"}
    assert rec.normal_force is not None and rec.temperature is not None
    assert meta["sample_rate"] == pytest.approx(50.0)


def test_identify_json_and_material(f8_record, tmp_path, capsys):
    out = tmp_path / "F8_id.toml"
    capsys.readouterr()
    assert main(["identify", str(f8_record), "--out", str(out), "--json"]) == 0
    records = json.loads(capsys.readouterr().out)  # stdout is pure JSON
    by = {r["condition"]: r for r in records}
    # truth from the shipped file; 6 engagements, 2 % noise: SE(mu') ~ 9e-5 s/m, so +-0.0005
    # is > 5 SE; the interval is checked to hold the truth
    truth = {c.name: c.law for c in load_material(F8).conditions}
    assert set(by) == set(truth)
    for name, rec in by.items():
        assert rec["n_engagements"] == 6 and rec["model"] == "linear"
        assert rec["slope"] == pytest.approx(truth[name].gradient, abs=5e-4)
        assert rec["mu0"] == pytest.approx(truth[name].mu0, abs=5e-3)
        lo, hi = rec["slope_ci95"]
        assert lo < rec["slope"] < hi
        assert 0.9 < rec["r2"] <= 1
    assert by["60C"]["cjme_critical"] and not by["150C"]["cjme_critical"]
    mat = load_material(out)
    assert mat.name == "F8_id" and mat.condition_names == ["60C", "150C", "250C"]
    assert mat.law("60C").gradient == pytest.approx(by["60C"]["slope"], abs=0)
    prov = mat.provenance
    assert prov["files"][0]["path"] == str(f8_record) and len(prov["files"][0]["sha256"]) == 64
    assert prov["conditions"]["60C"]["n_engagements"] == 6
    assert prov["conditions"]["60C"]["slope_ci95"] == pytest.approx(by["60C"]["slope_ci95"])
    assert "bootstrap over engagements" in prov["interval_method"]


@pytest.mark.parametrize("suffix", [".csv", ".mf4"])
def test_other_formats_round_trip(tmp_path, suffix, capsys):
    pytest.importorskip("asammdf") if suffix == ".mf4" else None
    rec = tmp_path / f"r{suffix}"
    assert main(["dyno-synth", "--material", str(F8), "--condition", "250C", "--engagements", "3",
                 "--out", str(rec)]) == 0
    capsys.readouterr()
    assert main(["identify", str(rec), "--out", str(tmp_path / "m.toml"), "--json"]) == 0
    (only,) = json.loads(capsys.readouterr().out)
    assert only["condition"] == "250C" and only["slope"] == pytest.approx(0.013, abs=5e-4)


def test_grouping_by_temperature_without_label(tmp_path, capsys):
    # no condition channel: engagements at ~60 degC (heat capacity large: < 1 K drift)
    from judderlab.dyno import synthesize_engagements
    from judderlab.friction import LinearFriction
    from judderlab.io import Record, write

    s = synthesize_engagements(LinearFriction(0.42, -0.006), 4, torque_noise=0.02, seed=2,
                               start_temperature=62.0, heat_capacity=1e6)
    path = write(tmp_path / "t.csv", Record(time=s.time, motor_speed=s.motor_speed, disc_speed=s.disc_speed,
                                           torque=s.torque, temperature=s.temperature))
    assert main(["identify", str(path), "--out", str(tmp_path / "m.toml"), "--json"]) == 0
    (only,) = json.loads(capsys.readouterr().out)
    # nominal 1800 N used (no force channel), ramp excluded by time
    assert only["condition"] == "60C" and only["slope"] == pytest.approx(-0.006, abs=5e-4)
    assert load_material(tmp_path / "m.toml").provenance["grouping"] == "temperature"


def test_errors_exit_2(f8_record, tmp_path, capsys):
    out = tmp_path / "m.toml"
    # never overwrite an input
    assert main(["identify", str(f8_record), "--out", str(f8_record)]) == 2
    same = tmp_path / "in.toml"
    same.write_text("x")
    assert main(["identify", str(f8_record), "--out", str(same), "--channel-map", str(same)]) == 2
    assert "never overwrites an input" in capsys.readouterr().err
    # missing file, unknown suffix, missing channel
    assert main(["identify", str(tmp_path / "nope.csv"), "--out", str(out)]) == 2
    bad = tmp_path / "x.dat"
    bad.write_text("1,2\n")
    assert main(["identify", str(bad), "--out", str(out)]) == 2
    assert "unknown record format" in capsys.readouterr().err
    csv = tmp_path / "nt.csv"
    csv.write_text("time,motor_speed,disc_speed\n0,1,0\n0.02,1,0\n")
    assert main(["identify", str(csv), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "nt.csv" in err and "torque" in err
    # existing output needs --overwrite
    out.write_text("")
    assert main(["identify", str(f8_record), "--out", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    # dyno-synth: unknown condition, bad suffix, material as output
    assert main(["dyno-synth", "--material", str(F8), "--condition", "999C", "--engagements", "2",
                 "--out", str(tmp_path / "a.csv")]) == 2
    assert "999C" in capsys.readouterr().err
    assert main(["dyno-synth", "--material", str(F8), "--engagements", "2", "--out", str(tmp_path / "a.xyz")]) == 2
    assert main(["dyno-synth", "--material", str(F8), "--engagements", "2", "--out", str(F8)]) == 2


def test_help_shows_examples(capsys):
    assert main(["identify", "--help"]) == 0
    assert "judderlab identify F8.tdms --out F8_identified.toml" in capsys.readouterr().out
    assert main(["dyno-synth", "--help"]) == 0
    assert "--engagements" in capsys.readouterr().out


def test_nan_run_skips_the_engagement_and_reports_it(tmp_path, capsys):
    from judderlab.identify.pipeline import synthesize_material_record
    from judderlab.io import Record, write

    rec, truths = synthesize_material_record(load_material(F8), ["60C"], 4, seed=1)
    torque = rec.torque.copy()
    t1 = truths["60C"].truth[1].start_time
    k = int(np.searchsorted(rec.time, t1 + 0.6))
    torque[k:k + 3] = np.nan  # a NaN run inside the second engagement's slip
    fields = {n: getattr(rec, n) for n in rec.channels}
    fields["torque"] = torque
    path = write(tmp_path / "nan.csv", Record(**fields))
    capsys.readouterr()
    assert main(["identify", str(path), "--out", str(tmp_path / "m.toml"), "--json"]) == 0
    cap = capsys.readouterr()
    (only,) = json.loads(cap.out)
    assert only["n_engagements"] == 3
    import re

    (when,) = re.findall(r"engagement at t = ([0-9.]+) s skipped: non-finite samples", cap.err)
    assert float(when) == pytest.approx(t1 + 0.15, abs=0.15)  # closing is found within the 0.3 s ramp


def test_polynomial_truth_identified_as_polynomial(tmp_path, capsys):
    # F6 at 250 degC shape (thesis ch. 6): negative linear, positive quadratic term
    mat = tmp_path / "poly.toml"
    mat.write_text('name = "P"\n[conditions.250C]\nlaw = "polynomial"\ncoefficients = [0.40, -0.012, 0.0008]\n'
                   '[conditions.60C]\nlaw = "linear"\nmu0 = 0.42\ngradient = -0.003\n')
    rec = tmp_path / "p.tdms"
    assert main(["dyno-synth", "--material", str(mat), "--engagements", "10", "--out", str(rec), "--seed", "3"]) == 0
    capsys.readouterr()
    out = tmp_path / "p_id.toml"
    assert main(["identify", str(rec), "--out", str(out), "--json"]) == 0
    by = {r["condition"]: r for r in json.loads(capsys.readouterr().out)}
    assert by["250C"]["model"] == "polynomial" and by["60C"]["model"] == "linear"
    # local slope at v_op = 4.42 m/s: -0.012 + 2 * 0.0008 * 4.42 = -0.00492 s/m
    lo, hi = by["250C"]["local_slope_ci95"]
    assert lo <= -0.012 + 2 * 0.0008 * by["250C"]["local_speed"] <= hi
    law = load_material(out).law("250C")
    for got, want, tol in zip(law.coefficients, (0.40, -0.012, 0.0008), (5e-3, 1e-3, 1e-4)):
        assert got == pytest.approx(want, abs=tol)


def test_channel_map_file(tmp_path, capsys):
    # native names and units (rpm, "Nm", kN, K) via --channel-map
    from judderlab.identify.pipeline import synthesize_material_record

    rec, _ = synthesize_material_record(load_material(F8), ["150C"], 3, seed=4)
    rpm = 60.0 / (2.0 * np.pi)
    rows = np.column_stack([rec.time, rec.motor_speed * rpm, rec.disc_speed * rpm, rec.torque,
                            rec.normal_force / 1000.0, rec.temperature + 273.15])
    csv = tmp_path / "native.csv"
    np.savetxt(csv, rows, delimiter=",", header="Zeit,n_mot,n_disc,M_Welle,F_ax,T_pp", comments="", fmt="%.17g")
    cmap = tmp_path / "kdk24.toml"
    cmap.write_text('[channels]\nZeit = "time"\nn_mot = "motor_speed"\nn_disc = "disc_speed"\n'
                    'M_Welle = "torque"\nF_ax = "normal_force"\nT_pp = "temperature"\n'
                    '[units]\nZeit = "s"\nn_mot = "rpm"\nn_disc = "rpm"\nM_Welle = "Nm"\nF_ax = "kN"\nT_pp = "K"\n'
                    '[dynamometer]\nouter_radius = "100 mm"\ninner_radius = "67 mm"\nnormal_force = "1800 N"\n'
                    '[grouping]\nband = 40\n')
    assert main(["identify", str(csv), "--channel-map", str(cmap), "--out", str(tmp_path / "m.toml"),
                 "--json"]) == 0
    (only,) = json.loads(capsys.readouterr().out)
    # no label channel: grouped by temperature (150 degC start, drift < 40 K over 3 engagements)
    assert only["condition"] == "150C" and only["slope"] == pytest.approx(0.01, abs=5e-4)
    cmap.write_text("[channel]\n")
    assert main(["identify", str(csv), "--channel-map", str(cmap), "--out", str(tmp_path / "m2.toml")]) == 2
    assert "unknown table" in capsys.readouterr().err


def test_conditions_pooled_over_records(tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.tdms"
    for path, n, seed in ((a, 2, 1), (b, 3, 2)):
        assert main(["dyno-synth", "--material", str(F8), "--condition", "60C", "--engagements", str(n),
                     "--out", str(path), "--seed", str(seed)]) == 0
    capsys.readouterr()
    out = tmp_path / "m.toml"
    assert main(["identify", str(a), str(b), "--out", str(out), "--json"]) == 0
    (only,) = json.loads(capsys.readouterr().out)
    assert only["n_engagements"] == 5
    prov = load_material(out).provenance
    assert [f["path"] for f in prov["files"]] == [str(a), str(b)]
    assert prov["conditions"]["60C"]["engagements_per_file"] == [2, 3]


def test_identify_writes_the_engagement_table_and_the_mu_v_plot(f8_record, tmp_path, capsys):
    import csv

    out = tmp_path / "F8_id.toml"
    capsys.readouterr()
    assert main(["identify", str(f8_record), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    # the printed table heads dmu/dv in the glossary's word with its unit (docs/glossary.md: gradient)
    for head in ("mu0 [-]", "gradient [s/m]", "gradient 95 % CI [s/m]", "local gradient at v_op [s/m]"):
        assert head in printed, head
    assert "slope" not in printed.split("60C")[0]  # no heading says slope (the flags below may)
    table = tmp_path / "F8_id_engagements.csv"
    plot = tmp_path / "F8_id_mu_v.png"
    rows = list(csv.DictReader(table.open()))
    assert len(rows) == 18  # 6 engagements x 3 conditions, all complete
    assert {r["condition"] for r in rows} == {"60C", "150C", "250C"}
    assert all(r["status"] == "complete" for r in rows)
    # the 60C engagements were made with mu' = -0.013 s/m (2 % torque noise): each
    # engagement's own slope lies within 0.001 s/m of it
    assert all(abs(float(r["slope_s_m"]) + 0.013) < 1e-3 for r in rows if r["condition"] == "60C")
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # a second run without --overwrite refuses, and leaves the files as they were
    before = table.read_bytes()
    capsys.readouterr()
    assert main(["identify", str(f8_record), "--out", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert table.read_bytes() == before


def test_one_record_in_two_formats_exits_2_and_writes_nothing(f8_record, tmp_path, capsys):
    # the same samples as a TDMS and a CSV file: not the same bytes (which the command
    # refuses before reading), but the same engagements, which would be counted twice
    from judderlab.io import read, write

    copy = write(tmp_path / "copy.csv", read(f8_record)[0])
    out = tmp_path / "m.toml"
    assert main(["identify", str(f8_record), str(copy), "--out", str(out)]) == 2
    assert capsys.readouterr().err.strip().endswith(
        f"error: {copy}: records[1]: the same samples as records[0] ({f8_record}): its engagements would be "
        "counted twice; give each record once")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["copy.csv"]
