"""Bad input on every subcommand: exit status 2, a message naming what is wrong, no traceback,
no output written and no input changed (the project brief, "Bad input gets a clear error").

Each case is (argv, expected exit status, fragment the message must contain). The argv
words are file names inside one directory of inputs built once per module (``inputs``);
outputs are always named ``out*`` and must not exist afterwards. Every case fails before
any simulation, except the unreachable scheduler (the 10 s connection timeout of
judderlab.scaleout.backend).
"""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import pytest

import judderlab
from judderlab.cli import main

PACKAGE = Path(judderlab.__file__).parent
REPO = PACKAGE.parents[1]
F8 = PACKAGE / "friction" / "data" / "gregori2010_F8.toml"
PROGRAMME = PACKAGE / "programme" / "data" / "thesis_programme.toml"
MODEL = REPO / "examples" / "wear_dyno_engagement.toml"
VEHICLE = REPO / "examples" / "vehicles" / "c180_launch.toml"
LAW = "linear(mu0=0.43, slope=-0.0015)"


def _replace(text: str, old: str, new: str) -> str:
    assert old in text, old  # the fixture must really change the file
    return text.replace(old, new, 1)


def _csv(rows, header, units) -> str:
    return "\n".join([",".join(header), ",".join(units)] + [",".join(map(str, r)) for r in rows]) + "\n"


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad_input")
    (d / "empty.toml").write_text("")
    (d / "empty.csv").write_text("")
    garbage = bytes(range(256)) * 8  # not UTF-8, no known magic header
    for suffix in ("csv", "tdms", "mf4", "toml", "bin"):
        (d / f"garbage.{suffix}").write_bytes(garbage)
    (d / "syntax.toml").write_text('name = "X"\n[conditions.60C\nlaw = "linear"\n')
    (d / "nocond.toml").write_text('name = "X"\nsource = "test"\n')
    (d / "emptycond.toml").write_text('name = "X"\nsource = "test"\n[conditions]\n')

    f8 = F8.read_text(encoding="utf-8")
    shutil.copy(F8, d / "F8.toml")
    (d / "wrongunit.toml").write_text(_replace(f8, 'gradient = "-0.013 s/m"', 'gradient = "500 N"'))
    (d / "negmu.toml").write_text(_replace(f8, "mu0 = 0.43", "mu0 = -0.43"))
    # mu(v) = 0.43 - 0.2 v falls below zero at the bench's 500 rpm (4.4 m/s): the programme's
    # warm-up would never heat the plate (it looped forever before the check)
    (d / "steep.toml").write_text(_replace(f8, 'gradient = "-0.013 s/m"', 'gradient = "-0.2 s/m"'))
    (d / "unknownkey.toml").write_text(_replace(f8, 'name = "F8"', 'name = "F8"\nbogus_key = 3'))

    model = MODEL.read_text(encoding="utf-8")
    shutil.copy(MODEL, d / "model.toml")
    (d / "model_unit.toml").write_text(_replace(model, 'speed = "1500 rpm"', 'speed = "500 N"'))
    (d / "model_neg.toml").write_text(_replace(model, 'J = "2.0 kg*m^2"', 'J = "-2.0 kg*m^2"'))
    (d / "model_zero.toml").write_text(_replace(model, 'J = "2.0 kg*m^2"', 'J = "0 kg*m^2"'))
    (d / "model_unknown.toml").write_text(_replace(model, 'type = "inertia"', 'type = "inertia"\nbogus = 1'))
    (d / "model_negt.toml").write_text(_replace(model, 't_end = "5 s"', 't_end = "-5 s"'))

    vehicle = VEHICLE.read_text(encoding="utf-8")
    (d / "veh_unit.toml").write_text(_replace(vehicle, 'clamp_load = "4300 N"', 'clamp_load = "500 rpm"'))
    (d / "veh_neg.toml").write_text(_replace(vehicle, 'clamp_load = "4300 N"', 'clamp_load = "-4300 N"'))
    (d / "veh_zero.toml").write_text(_replace(vehicle, 'vehicle_mass = "1435 kg"', 'vehicle_mass = "0 kg"'))

    programme = PROGRAMME.read_text(encoding="utf-8")
    (d / "prog_zero.toml").write_text(_replace(programme, "engagements = 4000", "engagements = 0"))
    (d / "prog_unit.toml").write_text(_replace(programme, 'speed = "200 rpm"', 'speed = "200 N"'))
    (d / "prog_unknown.toml").write_text(_replace(programme, "seed = 2010", "seed = 2010\nbogus = 1"))

    # a dynamometer record of two engagements, and broken copies of it
    assert main(["-q", "dyno-synth", "--material", str(F8), "--condition", "60C", "-n", "2",
                 "--out", str(d / "rec.csv")]) == 0
    lines = (d / "rec.csv").read_text().splitlines()
    header = lines[0].split(",")
    rows = [ln.split(",") for ln in lines[2:]]
    units = lines[1].split(",")
    k = header.index("torque")
    (d / "rec_notorque.csv").write_text(_csv([r[:k] + r[k + 1:] for r in rows], header[:k] + header[k + 1:],
                                             units[:k] + units[k + 1:]))
    s = header.index("disc_speed")  # a speed named in m/s: refused naming the column, not read as a time in s
    (d / "rec_mps.csv").write_text(_csv(rows, header[:s] + ["disc_speed_m_s"] + header[s + 1:], units))
    nan_rows = [list(r) for r in rows]
    for r in nan_rows[100:110]:  # inside the first engagement
        r[k] = "nan"
    (d / "rec_nan.csv").write_text(_csv(nan_rows, header, units))
    back = [list(r) for r in rows]
    back[50], back[51] = back[51], back[50]
    (d / "rec_time.csv").write_text(_csv(back, header, units))
    (d / "rec_header.csv").write_text(_csv([], header, units))
    (d / "map_missing.toml").write_text('[channels]\n"M_Welle" = "torque"\n')
    (d / "map_canonical.toml").write_text('[channels]\n"torque" = "nosuch"\n')

    # a vehicle recording: the loader checks channels and time before any launch is found
    vheader = ["time", "engine_speed", "gearbox_speed", "longitudinal_acceleration", "housing_temperature"]
    vunits = ["s", "rad/s", "rad/s", "m/s^2", "degC"]
    vrows = [[f"{0.001 * i:.3f}", 100.0, 0.0, 0.0, 60.0] for i in range(200)]
    (d / "veh.csv").write_text(_csv(vrows, vheader, vunits))
    (d / "veh_nogearbox.csv").write_text(_csv([r[:2] + r[3:] for r in vrows], vheader[:2] + vheader[3:],
                                              vunits[:2] + vunits[3:]))
    vback = [list(r) for r in vrows]
    vback[50], vback[51] = vback[51], vback[50]
    (d / "veh_time.csv").write_text(_csv(vback, vheader, vunits))
    (d / "vmap_missing.toml").write_text('[channels]\n"n_mot" = "engine_speed"\n')

    # campaign-summary files for calibrate
    row = '[[launch]]\nmaterial = "F9"\ncondition = "after-cooling-250C"\naccel_p2p = "2 m/s^2"\n'
    (d / "summary.toml").write_text(row)
    (d / "summary_amp.toml").write_text(row.replace('"2 m/s^2"', '"lots"'))
    (d / "summary_unit.toml").write_text(row.replace('"2 m/s^2"', '"2 N"'))
    (d / "summary_mat.toml").write_text(row.replace('"F9"', '"F99"'))
    (d / "summary_cond.toml").write_text(row.replace('"after-cooling-250C"', '"nosuch"'))
    (d / "summary_key.toml").write_text(row + 'colour = "red"\n')
    (d / "summary_unpred.toml").write_text(row.replace('"F9"', '"F8"'))
    return d


def _digests(d: Path) -> dict:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in d.iterdir() if p.is_file()}


CASES = [
    # simulate
    (["simulate", "nosuch.toml", "--out", "out.csv"], 2, "'nosuch.toml' does not exist"),
    (["simulate", ".", "--out", "out.csv"], 2, "is a directory"),
    (["simulate", "empty.toml", "--out", "out.csv"], 2, "empty.toml: simulation: missing required key"),
    (["simulate", "garbage.toml", "--out", "out.csv"], 2, "garbage.toml: not a UTF-8 text file"),
    (["simulate", "syntax.toml", "--out", "out.csv"], 2, "syntax.toml: invalid TOML"),
    (["simulate", "model_unit.toml", "--out", "out.csv"], 2,
     "components.motor.speed: expected an angular velocity [rad/s], e.g. '500 rpm', got '500 N'"),
    (["simulate", "model_neg.toml", "--out", "out.csv"], 2, "components.flywheel.J: expected a moment of inertia > 0"),
    (["simulate", "model_zero.toml", "--out", "out.csv"], 2, "components.flywheel.J: expected a moment of inertia > 0"),
    (["simulate", "model_unknown.toml", "--out", "out.csv"], 2, "components.flywheel.bogus: unknown key"),
    (["simulate", "model_negt.toml", "--out", "out.csv"], 2, "simulation.t_end: expected a time > 0 s"),
    (["simulate", "F8.toml", "--out", "out.csv"], 2, "F8.toml: name: unknown key"),
    (["simulate", "model.toml", "--out", "model.toml"], 2, "is the model file; judderlab never overwrites an input"),
    (["simulate", "model.toml", "--out", "out.csv", "--solver", "nosuch"], 2, "'nosuch' is not one of"),
    # bench: material files, laws, speeds
    (["bench", "empty.toml"], 2, "empty.toml: name: required key 'name' is missing"),
    (["bench", "garbage.toml"], 2, "garbage.toml: cannot read the material file"),
    (["bench", "syntax.toml"], 2, "syntax.toml: not valid TOML"),
    (["bench", "wrongunit.toml"], 2,
     "wrongunit.toml: conditions.60C.gradient: expected a friction gradient [s/m], e.g. '0.02 s/m', got '500 N'"),
    (["bench", "negmu.toml"], 2, "negmu.toml: conditions.60C: the friction coefficient must stay > 0"),
    (["bench", "unknownkey.toml"], 2, "unknownkey.toml: bogus_key: unknown key"),
    (["bench", "nocond.toml"], 2, "nocond.toml: conditions: required key 'conditions' is missing"),
    (["bench", "emptycond.toml"], 2, "emptycond.toml: conditions: a material needs at least one condition"),
    (["bench", "--law", "linear(0.4"], 2, "--law: cannot read the friction law 'linear(0.4'"),
    (["bench", "--law", "cubic(1)"], 2, "--law: unknown friction law 'cubic'; known: linear"),
    (["bench", "--law", "linear(mu0=-0.5, slope=0)"], 2, "--law: 'linear(mu0=-0.5, slope=0)' gives mu(0 m/s) = -0.5"),
    (["bench", "--law", "polynomial(coefficients=[0.4, -0.2])"], 2,
     "--law: polynomial(coefficients=[0.4, -0.2]): the friction coefficient must stay > 0"),
    (["bench", "--law", LAW, "--speed", "500"], 2, "--speed: give the motor speed with its unit"),
    (["bench", "--law", LAW, "--speed", "500N"], 2, "--speed: expected an angular velocity [rad/s]"),
    (["bench", "--law", LAW, "--speed", "-500rpm"], 2, "--speed: expected a motor speed > 0, e.g. '500rpm', got '-500rpm'"),
    (["bench", "--law", LAW, "--speed", "0rpm"], 2, "--speed: expected a motor speed > 0"),
    (["bench", "--law", LAW, "--damping", "-1"], 2, "--damping: expected a machine damping >= 0"),
    (["bench", "F8.toml", "--condition", "nosuch"], 2, "--condition: no material has the condition(s) nosuch"),
    (["bench", "F8.toml", "--out", "F8.toml"], 2, "--out: F8.toml exists and is not a directory"),
    # identify and dyno-synth
    (["identify", "empty.csv", "--out", "out.toml"], 2, "empty.csv: empty file: no header line"),
    (["identify", "garbage.csv", "--out", "out.toml"], 2, "garbage.csv: not a UTF-8 text file"),
    (["identify", "garbage.tdms", "--out", "out.toml"], 2, "garbage.tdms: not a readable TDMS file"),
    (["identify", "garbage.mf4", "--out", "out.toml"], 2, "garbage.mf4: not a readable MDF file"),
    (["identify", "garbage.bin", "--out", "out.toml"], 2, "garbage.bin: unknown record format '.bin'"),
    (["identify", "rec_header.csv", "--out", "out.toml"], 2, "rec_header.csv: time: empty file: no data samples"),
    (["identify", "rec_notorque.csv", "--out", "out.toml"], 2, "rec_notorque.csv: torque: required channel not found"),
    (["identify", "rec_mps.csv", "--out", "out.toml"], 2,
     ("rec_mps.csv: disc_speed: required channel not found",
      "'disc_speed_m_s' starts with the alias 'disc_speed', but its unit 'm s' is a velocity, not an angular")),
    (["identify", "rec_nan.csv", "--out", "out.toml"], 2, "skipped: non-finite samples"),
    (["identify", "rec_time.csv", "--out", "out.toml"], 2, "rec_time.csv: time: time goes backwards at sample 51"),
    (["identify", "rec.csv", "--out", "rec.csv"], 2, "--out: the material file must end in .toml"),
    (["identify", "rec.csv", "--out", "F8.toml"], 2, "--out: F8.toml exists; pass --overwrite to replace it"),
    (["identify", "rec.csv", "--channel-map", "map_missing.toml", "--out", "map_missing.toml", "--overwrite"], 2,
     "map_missing.toml is an input file; judderlab never overwrites an input"),
    (["identify", "rec.csv", "--channel-map", "map_missing.toml", "--out", "out.toml"], 2,
     "rec.csv: M_Welle: channel in the channel map (for 'torque') not found"),
    (["identify", "rec.csv", "--channel-map", "map_canonical.toml", "--out", "out.toml"], 2,
     "channel map names unknown canonical channel 'nosuch'"),
    (["identify", "rec.csv", "--channel-map", "syntax.toml", "--out", "out.toml"], 2, "syntax.toml: not valid TOML"),
    (["identify", "rec.csv", "--out", "out.toml", "--seed", "-1"], 2, "Invalid value for '--seed'"),
    (["dyno-synth", "--material", "F8.toml", "-n", "0", "--out", "out.csv"], 2, "Invalid value for '--engagements'"),
    (["dyno-synth", "--material", "F8.toml", "-n", "2", "--out", "F8.toml"], 2, "--out: unknown record format '.toml'"),
    (["dyno-synth", "--material", "F8.toml", "-n", "2", "--out", "rec.csv"], 2, "--out: rec.csv exists; pass --overwrite"),
    (["dyno-synth", "--material", "F8.toml", "-n", "2", "--out", "out.csv", "--condition", "nosuch"], 2,
     "F8.toml: material 'F8' has no condition 'nosuch'; known: 60C, 150C, 250C"),
    (["dyno-synth", "--material", "emptycond.toml", "-n", "2", "--out", "out.csv"], 2,
     "emptycond.toml: conditions: a material needs at least one condition"),
    (["dyno-synth", "--material", "negmu.toml", "-n", "2", "--out", "out.csv"], 2,
     "negmu.toml: friction: condition 60C: a friction law falls to mu"),
    (["dyno-synth", "--material", "F8.toml", "-n", "1", "--out", "out.csv", "--seed", "-1"], 2,
     "Invalid value for '--seed'"),
    # stability, map, pca
    (["stability", "--preset", "nosuch"], 2, "'nosuch' is not one of 'bench', 'maucher', 'c180'"),
    (["stability", "--preset", "bench", "--law", "cubic(1)"], 2, "--law: unknown friction law 'cubic'"),
    (["stability", "--preset", "bench", "--law", "linear(mu0=-0.5, slope=0)"], 2, "a friction coefficient must stay > 0"),
    (["stability", "--preset", "bench", "--law", LAW, "--clutch", "nosuch"], 2,
     "clutch: no clutch named 'nosuch'; the network's clutches: clutch"),
    (["stability", "garbage.toml"], 2, "garbage.toml: not a UTF-8 text file"),
    (["stability", "model_neg.toml"], 2, "components.flywheel.J: expected a moment of inertia > 0"),
    (["map", "--preset", "bench", "--x", "damping=1:0:5", "--y", "slope=-0.02:0.02:3"], 2,
     "--x: expected finite START < STOP, got 1:0"),
    (["map", "--preset", "bench", "--x", "damping=0.1:0.1:5", "--y", "slope=-0.02:0.02:3"], 2,
     "--x: expected finite START < STOP"),
    (["map", "--preset", "bench", "--x", "nosuch=0:1:5", "--y", "slope=-0.02:0.02:3"], 2, "--x: unknown axis 'nosuch'"),
    (["map", "--preset", "bench", "--x", "damping=0.01:0.4:0", "--y", "slope=-0.02:0.02:3"], 2,
     "--x: expected at least 2 values, got 0"),
    (["map", "--preset", "bench", "--x", "damping=0.01:0.4:3", "--y", "slope=-0.02:0.02:1"], 2,
     "--y: expected at least 2 values, got 1"),
    (["map", "--preset", "bench", "--x", "damping=a:b:3", "--y", "slope=-0.02:0.02:3"], 2, "--x: cannot read 'a'"),
    (["map", "--preset", "bench", "--x", "damping=-1:0.4:3", "--y", "slope=-0.02:0.02:3"], 2,
     "brake.damping: expected a value >= 0"),
    (["map", "--preset", "bench", "--x", "force=-100:100:3", "--y", "slope=-0.02:0.02:3"], 2,
     "--x: force (clutch.normal_force.terms.0.value) must stay > 0 N"),
    (["map", "--preset", "bench", "--x", "stiffness=0:100:3", "--y", "slope=-0.02:0.02:3"], 2,
     "--x: stiffness (bar.stiffness) must stay > 0"),
    (["map", "--preset", "bench", "--x", "damping=0.01:0.4:3", "--y", "slope=-0.02:0.02:3", "--out", "rec.csv"], 2,
     "--out: rec.csv exists and is not a directory"),
    (["pca", "garbage.csv"], 2, "garbage.csv: not a UTF-8 text file"),
    (["pca", "rec.csv"], 2, "rec.csv: material: column not found"),
    (["pca", "--material", "nocond.toml"], 2, "nocond.toml: conditions: required key"),
    (["pca", "--no-simulation"], 2, "no R values"),
    # programme
    (["programme", "garbage.toml", "-n", "10"], 2, "garbage.toml: cannot read the material file"),
    (["programme", "F8.toml", "--programme", "empty.toml", "-n", "10"], 2,
     "empty.toml: stages: a programme needs at least one [[stages]] entry"),
    (["programme", "F8.toml", "--programme", "prog_zero.toml", "-n", "30"], 2,
     "prog_zero.toml: stages[0].engagements: expected a whole number >= 1, got 0"),
    (["programme", "F8.toml", "--programme", "prog_unit.toml", "-n", "30"], 2,
     "prog_unit.toml: stages[0].speed: expected an angular velocity [rad/s]"),
    (["programme", "F8.toml", "--programme", "prog_unknown.toml", "-n", "30"], 2, "prog_unknown.toml: bogus: unknown key"),
    (["programme", "steep.toml", "-n", "30"], 2,
     "steep.toml: conditions.60C: the law of condition 60C gives mu(4.42 m/s) = -0.455 at the 500 rpm"),
    (["programme", "F8.toml", "-n", "0"], 2, "Invalid value for '--engagements'"),
    (["programme", "F8.toml", "-n", "30", "--seed", "-1"], 2, "Invalid value for '--seed'"),
    (["programme", "F8.toml", "-n", "30", "--workers", "0"], 2, "Invalid value for '--workers'"),
    (["programme", "F8.toml", "-n", "30", "--out", "F8.toml"], 2, "--out: F8.toml exists and is not a directory"),
    (["programme", "F8.toml", "-n", "30", "--scheduler", "nonsense"], 2,
     "--scheduler: expected a scheduler address such as tcp://127.0.0.1:8786"),
    # launch-mc, launch, modes
    (["launch-mc", "--launches", "0"], 2, "Invalid value for '--launches'"),
    (["launch-mc", "--launches", "-1"], 2, "Invalid value for '--launches'"),
    (["launch-mc", "--launches", "5", "--seed", "-1"], 2, "Invalid value for '--seed'"),
    (["launch-mc", "--launches", "5", "--workers", "0"], 2, "Invalid value for '--workers'"),
    (["launch-mc", "--launches", "5", "--law", "linear(0.4"], 2, "--law: cannot read the friction law"),
    (["launch-mc", "--launches", "5", "--law", "linear(mu0=-0.43, slope=0)"], 2, "a friction coefficient must stay > 0"),
    (["launch-mc", "F8.toml", "--launches", "5", "--condition", "nosuch"], 2,
     "F8.toml: material 'F8' has no condition 'nosuch'"),
    (["launch-mc", "F8.toml", "--launches", "5", "--temperature", "500N"], 2,
     "--temperature: expected a temperature [degC]"),
    (["launch-mc", "--launches", "5", "--law", LAW, "--out", "rec.csv"], 2, "--out: rec.csv exists and is not a directory"),
    (["launch-mc", "F8.toml", "--launches", "5", "--temperature", "-300 degC"], 2,
     "--temperature: expected a temperature above absolute zero (-273.15 degC), got '-300 degC'"),
    (["launch", "garbage.toml"], 2, "garbage.toml: not a UTF-8 text file"),
    (["launch", "empty.toml"], 2, "empty.toml: vehicle: missing table [vehicle]"),
    (["launch", "F8.toml"], 2, "F8.toml: conditions: unknown table(s)"),
    (["launch", "veh_unit.toml", "--law", LAW], 2,
     "veh_unit.toml: vehicle.clamp_load: expected a force [N], e.g. '1800 N', got '500 rpm'"),
    (["launch", "veh_neg.toml", "--law", LAW], 2, "veh_neg.toml: vehicle.clamp_load: expected a value > 0"),
    (["launch", "veh_zero.toml", "--law", LAW], 2, "veh_zero.toml: vehicle.vehicle_mass: expected a value > 0"),
    (["launch", "--preset", "nosuch"], 2, "--preset: unknown vehicle preset 'nosuch'; known: c180"),
    (["launch", "--preset", "c180", "--law", "linear(mu0=-0.43, slope=0)"], 2, "a friction coefficient must stay > 0"),
    (["launch", "--preset", "c180", "--material", "F8.toml", "--condition", "nosuch"], 2,
     "F8.toml: material 'F8' has no condition 'nosuch'"),
    (["launch", "--preset", "c180", "--law", LAW, "--out", "F8.toml"], 2, "--out: F8.toml exists and is not a directory"),
    (["modes", "--preset", "c180", "--law", "cubic(1)"], 2, "--law: unknown friction law 'cubic'"),
    (["modes", "--preset", "c180", "--law", "linear(mu0=0, slope=0)"], 2, "gives mu(0 m/s) = 0"),
    (["modes", "veh_unit.toml"], 2, "veh_unit.toml: vehicle.clamp_load: expected a force [N]"),
    # rate and vehicle-synth
    (["rate", "empty.csv"], 2, "empty.csv: empty file: no header line"),
    (["rate", "garbage.tdms"], 2, "garbage.tdms: not a readable TDMS file"),
    (["rate", "veh_nogearbox.csv"], 2, "veh_nogearbox.csv: gearbox_speed: required channel not found"),
    (["rate", "veh_time.csv"], 2, "veh_time.csv: time: time goes backwards at sample 51"),
    (["rate", "veh.csv", "--channel-map", "vmap_missing.toml"], 2,
     "veh.csv: n_mot: channel in the channel map (for 'engine_speed') not found"),
    (["rate", "veh.csv", "--calibration", "0"], 2, "--calibration: expected a positive calibration factor"),
    (["rate", "veh.csv", "--gear-ratio", "-3"], 2, "--gear-ratio: expected a positive gear ratio"),
    (["rate", "veh.csv", "--mode", "11N"], 2, "--mode: expected a frequency [Hz]"),
    (["rate", "veh.csv", "--mode", "-11Hz"], 2, "--mode: expected a driveline mode frequency > 0 Hz"),
    (["rate", "veh.csv", "--cooling-pause", "-10min"], 2, "--cooling-pause: expected a pause >= 0 s"),
    (["rate", "veh.csv", "--cooling-drop", "-5"], 2, "--cooling-drop: expected a housing-temperature drop >= 0 K"),
    (["rate", "veh.csv", "--out", "veh.csv"], 2, "--out: veh.csv exists and is not a directory"),
    (["vehicle-synth", "-n", "0", "--out", "out.csv"], 2, "Invalid value for '--launches'"),
    (["vehicle-synth", "-n", "2", "--out", "veh.csv"], 2, "--out: veh.csv exists; not overwriting"),
    (["vehicle-synth", "-n", "2", "--out", "out.toml"], 2, "unknown record format '.toml'"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--material", "nocond.toml"], 2,
     "nocond.toml: conditions: required key"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--after-cooling", "-1"], 2, "Invalid value for '--after-cooling'"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--calibration", "0"], 2,
     "--calibration: expected a positive calibration factor"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--first-temp", "nan"], 2,
     "--first-temp: expected a finite housing temperature"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--first-temp", "-400"], 2,
     "--first-temp: expected a finite housing temperature above absolute zero"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--seed", "-1"], 2, "Invalid value for '--seed'"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--model", "nosuch"], 2, "--model: expected 'vehicle' or 'signal'"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--vehicle", "nosuch.toml"], 2,
     ("Invalid value for '--vehicle'", "'nosuch.toml' does not exist")),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--vehicle", "syntax.toml"], 2,
     "syntax.toml: invalid TOML: Expected ']' at the end of a table declaration (at line 2"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--vehicle", "empty.toml"], 2,
     "empty.toml: vehicle: missing table [vehicle]"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--vehicle", "veh_unit.toml"], 2,
     "veh_unit.toml: vehicle.clamp_load: expected a force [N], e.g. '1800 N', got '500 rpm'"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--vehicle", "veh_zero.toml"], 2,
     "veh_zero.toml: vehicle.vehicle_mass: expected a value > 0"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--preset", "nosuch"], 2,
     "--preset: unknown vehicle preset 'nosuch'"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--vehicle", "veh_neg.toml", "--preset", "c180"], 2,
     "--preset: give a vehicle file or --preset, not both"),
    (["vehicle-synth", "-n", "2", "--out", "out.csv", "--model", "signal", "--preset", "c180"], 2,
     "--preset: --vehicle and --preset apply to --model vehicle"),
    (["launch-mc", "--law", LAW, "-n", "2", "--vehicle", "nosuch.toml"], 2,
     ("Invalid value for '--vehicle'", "'nosuch.toml' does not exist")),
    (["launch-mc", "--law", LAW, "-n", "2", "--vehicle", "syntax.toml"], 2, "syntax.toml: invalid TOML"),
    (["launch-mc", "--law", LAW, "-n", "2", "--vehicle", "veh_neg.toml"], 2,
     "veh_neg.toml: vehicle.clamp_load: expected a value > 0"),
    (["launch-mc", "--law", LAW, "-n", "2", "--vehicle", "F8.toml"], 2, "F8.toml: conditions: unknown table(s)"),
    (["launch-mc", "--law", LAW, "-n", "2", "--preset", "nosuch"], 2, "--preset: unknown vehicle preset 'nosuch'"),
    # calibrate
    (["calibrate", "--summary", "summary.toml", "--out", "out.toml"], 2, "--parameter: give at least one --parameter"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "tyre_damping", "--out", "out.toml"], 2,
     "--parameter: expected NAME=LO:HI, got 'tyre_damping'"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "colour=1:2", "--out", "out.toml"], 2,
     "--parameter: unknown vehicle field 'colour'"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "tyre_damping=500:50", "--out", "out.toml"], 2,
     "--parameter tyre_damping: expected LO < HI"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "clamp_load=3 m:5 m", "--out", "out.toml"], 2,
     "--parameter clamp_load: expected a force [N], e.g. '1800 N', got '3 m'"),
    (["calibrate", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "REC: no measured launch: give recordings"),
    (["calibrate", "veh.csv", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "--material: recordings need the material they were driven with"),
    (["calibrate", "--summary", "summary_amp.toml", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "summary_amp.toml: launch[0].accel_p2p: cannot read 'lots'"),
    (["calibrate", "--summary", "summary_unit.toml", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "summary_unit.toml: launch[0].accel_p2p: expected an acceleration [m/s^2], e.g. '9.81 m/s^2', got '2 N'"),
    (["calibrate", "--summary", "summary_mat.toml", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "launch[0].material: unknown material 'F99'"),
    (["calibrate", "--summary", "summary_cond.toml", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "launch[0].condition: material 'F9' has no condition 'nosuch'"),
    (["calibrate", "--summary", "summary_key.toml", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "summary_key.toml: launch[0].colour: unknown key"),
    (["calibrate", "--summary", "summary_unpred.toml", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "launches: none of the measured launches can be predicted"),
    (["calibrate", "--summary", "garbage.toml", "--parameter", "tyre_damping=50:500", "--out", "out.toml"], 2,
     "garbage.toml: cannot read the campaign-summary file"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "tyre_damping=50:500", "--out", "summary.toml"], 2,
     "--out: summary.toml is an input file; judderlab never overwrites an input"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "tyre_damping=50:500", "--out", "F8.toml"], 2,
     "--out: F8.toml exists; give --overwrite to replace it"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "tyre_damping=50:500", "--out", "out.csv"], 2,
     "--out: expected a .toml vehicle file name"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "tyre_damping=50:500", "--vehicle", "veh_neg.toml",
      "--out", "out.toml"], 2, "veh_neg.toml: vehicle.clamp_load: expected a value > 0"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "tyre_damping=50:500", "--preset", "nosuch",
      "--out", "out.toml"], 2, "--preset: unknown vehicle preset 'nosuch'"),
    (["calibrate", "--summary", "summary.toml", "--parameter", "tyre_damping=50:500",
      "--preset", "c180-thesis-sim", "--out", "out.toml"], 2,
     "--parameter: the vehicle has no value for 'tyre_damping' to start from"),
    # report
    (["report", "nosuch.toml", "--out", "out"], 2, "'nosuch.toml' does not exist"),
    (["report", "empty.toml", "--out", "out"], 2, "empty.toml: a TOML input must be a material file"),
    (["report", "garbage.toml", "--out", "out"], 2, "garbage.toml: cannot read"),
    (["report", "garbage.bin", "--out", "out"], 2, "garbage.bin: unknown input kind '.bin'"),
    (["report", "rec_notorque.csv", "--out", "out"], 2, "rec_notorque.csv: torque: required channel not found"),
    (["report", "F8.toml", "--out", "F8.toml"], 2, "--out: F8.toml is an input; judderlab never overwrites an input"),
    (["report", "F8.toml", "--speed", "500", "--out", "out"], 2, "--speed: give the motor speed with its unit"),
    (["report", "F8.toml", "--speed", "-5rpm", "--out", "out"], 2, "--speed: expected a motor speed > 0"),
    (["report", "F8.toml", "--damping", "abc", "--out", "out"], 2, "--damping: cannot read 'abc'"),
    (["report", "F8.toml", "--seed", "-1", "--out", "out"], 2, "Invalid value for '--seed'"),
]


def _id(case):
    argv = case[0]
    return " ".join(argv)[:80]


@pytest.mark.parametrize("argv, status, fragment", CASES, ids=[_id(c) for c in CASES])
def test_bad_input_exits_with_a_clear_message(inputs, monkeypatch, capsys, argv, status, fragment):
    monkeypatch.chdir(inputs)
    before = _digests(inputs)
    assert main(argv) == status
    err = capsys.readouterr().err
    for part in (fragment if isinstance(fragment, tuple) else (fragment,)):  # click's capitalisation varies
        assert part in err
    assert "Traceback" not in err
    # ours: "error: ..." (after any progress line; a model file's further problems follow,
    # indented "also ..."); or click's usage error, whose last line is "Error: ..."
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert any(ln.startswith("error: ") for ln in lines) or lines[-1].startswith("Error: "), err
    assert _digests(inputs) == before  # no input overwritten, nothing added beside them
    assert not [p.name for p in inputs.iterdir() if p.name.startswith("out")]  # no output, not even a partial one


def test_unreachable_scheduler_fails_fast_with_a_message(inputs, monkeypatch, capsys):
    # nobody listens on port 1; the client gives up after its connection timeout (10 s
    # shipped; 2 s here, the same mechanism)
    import time

    from judderlab.scaleout import backend

    monkeypatch.setattr(backend, "CONNECT_TIMEOUT_S", 2.0)
    monkeypatch.chdir(inputs)
    t0 = time.perf_counter()
    assert main(["launch-mc", "--law", LAW, "--launches", "5", "--scheduler", "tcp://127.0.0.1:1",
                 "--out", "out"]) == 2
    elapsed = time.perf_counter() - t0
    err = capsys.readouterr().err
    assert "--scheduler: cannot connect to the Dask scheduler tcp://127.0.0.1:1" in err
    assert elapsed < 22.0  # 2 s timeout plus the import of distributed on a loaded machine
    assert not (inputs / "out").exists()


def test_launch_mc_with_no_rated_launch_prints_no_nan_table(inputs, monkeypatch, capsys):
    # F8 at 60 degC (gradient -0.013 s/m) runs the constant-torque engine away in every launch
    # (docs/vehicle.md): every share is undefined, and the table must say so, not print "nan %"
    monkeypatch.chdir(inputs)
    assert main(["-q", "launch-mc", "F8.toml", "--condition", "60C", "--launches", "3"]) == 0
    out = capsys.readouterr().out
    assert "none of the 3 launches was rated (3 diverged)" in out
    assert "nan" not in out.lower()


def test_a_shipped_material_name_stands_for_its_file(capsys):
    """`judderlab bench F8` is `judderlab bench <the shipped F8 file>` (same output); a name that
    is no file and no shipped material is a usage error listing the shipped names."""
    from judderlab.cli import main
    from judderlab.friction.materials import shipped_material_paths

    f8 = next(p for p in shipped_material_paths() if p.stem.endswith("F8"))
    assert main(["bench", str(f8), "--condition", "60C", "--json"]) == 0
    by_path = capsys.readouterr().out
    assert main(["bench", "f8", "--condition", "60C", "--json"]) == 0
    assert capsys.readouterr().out == by_path
    assert main(["bench", "F7", "--json"]) == 2
    err = capsys.readouterr().err
    assert "'F7' does not exist and no shipped material has that name (shipped: F6, F8, F9)" in err


@pytest.mark.parametrize("argv, native", [
    (["identify", "rec.csv", "--out", "out.toml"], "torque"),
    (["report", "rec.csv", "--out", "out"], "torque"),
    (["rate", "veh.csv"], "housing_temperature"),
], ids=["identify", "report", "rate"])
def test_a_reader_giving_a_channel_of_the_wrong_shape_exits_2_naming_the_file(inputs, monkeypatch, capsys,
                                                                              argv, native):
    # a format reader handing Record a 2-D channel (as a multi-column MDF4 signal could): Record
    # raised a plain ValueError, an internal error (exit status 3); now the input's error, exit 2
    import numpy as np

    from judderlab.io.csv import _CsvSource

    blocks = _CsvSource.raw_blocks

    def two_columns(self, block_rows):
        for block in blocks(self, block_rows):
            yield {**block, native: np.stack([block[native], block[native]], axis=1)}

    monkeypatch.setattr(_CsvSource, "raw_blocks", two_columns)
    monkeypatch.chdir(inputs)
    before = _digests(inputs)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"error: {argv[1]}: {native}: expected a 1-D array (one value per sample), got shape (" in err
    assert "Traceback" not in err and "internal error" not in err
    assert _digests(inputs) == before
    assert not [p.name for p in inputs.iterdir() if p.name.startswith("out")]


def test_an_output_that_appears_while_the_command_runs_exits_2_naming_it(tmp_path, monkeypatch, capsys):
    # vehicle-synth checks --out first, then synthesises; a file written there meanwhile (another
    # run) met the writer's bare FileExistsError, reported as an operating-system failure: its text
    # lower-cased ("pass overwrite=true") and, with --debug, a traceback
    from judderlab.launches import synth

    made = synth.synthetic_launch_record

    def racing(*args, **kwargs):
        (tmp_path / "out.csv").write_text("another run's\n")
        return made(*args, **kwargs)

    monkeypatch.setattr(synth, "synthetic_launch_record", racing)
    monkeypatch.chdir(tmp_path)
    assert main(["-q", "--debug", "vehicle-synth", "-n", "2", "--model", "signal", "--out", "out.csv"]) == 2
    err = capsys.readouterr().err
    assert "error: out.csv exists; not overwriting (pass overwrite=True)" in err
    assert "Traceback" not in err and "internal error" not in err
    assert (tmp_path / "out.csv").read_text() == "another run's\n"  # never written over
