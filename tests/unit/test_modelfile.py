"""Tests for judderlab.drivetrain.modelfile: TOML model files to validated networks.

Expected SI values are written out from the unit definitions (1 rpm = 2 pi/60 rad/s,
1 mm = 1e-3 m, ...); rel=1e-12 allows only floating-point rounding in the conversion.
"""

import copy
import dataclasses
import math
import tomllib
from pathlib import Path

import pytest

from judderlab.drivetrain import (
    Brake,
    Clutch,
    Constant,
    Damper,
    Fixed,
    Gear,
    Inertia,
    Product,
    Ramp,
    Sine,
    SpeedSource,
    SpringDamper,
    Step,
    Sum,
    Table,
    TorqueSource,
    mean_radius_uniform_wear,
)
from judderlab.drivetrain.modelfile import Model, load_model, parse_model
from judderlab.errors import ModelError
from judderlab.friction import LinearFriction, PolynomialFriction, StribeckFriction, TableFriction

EXAMPLES_DIR = Path(__file__).parents[2] / "examples"
EXAMPLES = sorted(EXAMPLES_DIR.glob("*.toml"))
RPM = 2 * math.pi / 60

# A small valid model every test below starts from and changes one thing in.
BASE = {
    "model": {"name": "base", "description": "motor -> clutch -> flywheel"},
    "simulation": {"t_end": "1 s", "output_interval": "1 ms"},
    "components": {
        "motor": {"type": "speed_source", "speed": "1500 rpm"},
        "flywheel": {"type": "inertia", "J": "2.0 kg*m^2"},
        "clutch": {
            "type": "clutch", "a": "motor", "b": "flywheel", "mean_radius": "84.5 mm",
            "normal_force": {"type": "ramp", "height": "1800 N", "duration": "50 ms"},
            "friction": {"law": "linear", "mu0": 0.3, "gradient": "-0.003 s/m"},
        },
    },
}


def with_change(change):
    data = copy.deepcopy(BASE)
    change(data)
    return data


def components_with(**extra):
    return with_change(lambda d: d["components"].update(extra))


def clutch_with(**keys):
    return with_change(lambda d: d["components"]["clutch"].update(keys))


def parse_component(spec, name="x"):
    """Parse BASE plus one component and return it as built."""
    return parse_model(components_with(**{name: spec})).network.component(name)


# --- the examples ---------------------------------------------------------------------------

def test_there_are_examples():
    assert {p.name for p in EXAMPLES} >= {"wear_dyno_engagement.toml", "judder_bench.toml",
                                          "three_clutches.toml", "gear_train.toml"}


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_every_example_loads(path):
    model = load_model(path)
    assert isinstance(model, Model)
    assert model.source_path == path
    assert model.t_end > 0 and 0 < model.output_interval <= model.t_end
    assert model.name and model.description


def test_wear_dyno_example_has_the_thesis_parameters():
    model = load_model(EXAMPLES_DIR / "wear_dyno_engagement.toml")
    net = model.network
    assert net.component("motor") == SpeedSource("motor", "motor", Constant(1500 * RPM))
    assert net.component("flywheel") == Inertia("flywheel", 2.0)
    clutch = net.component("clutch")
    assert (clutch.a, clutch.b, clutch.surfaces, clutch.peak) == ("motor", "flywheel", 2, 1.0)
    assert clutch.mean_radius == pytest.approx(mean_radius_uniform_wear(0.100, 0.067), rel=1e-12)
    assert clutch.normal_force == Ramp(1800.0, 0.05)
    assert clutch.friction == LinearFriction(0.35, 0.0)
    assert (model.t_end, model.output_interval) == (5.0, 0.001)


def test_judder_bench_example_has_the_thesis_parameters():
    net = load_model(EXAMPLES_DIR / "judder_bench.toml").network
    clutch = net.component("clutch")
    assert clutch.mean_radius == pytest.approx(0.0845, rel=1e-12)
    assert clutch.friction == LinearFriction(0.50, -0.003)
    assert clutch.normal_force == Table((0.0, 0.1, 2.1, 2.11), (0.0, 1800.0, 1800.0, 0.0))
    assert net.component("disc").J == pytest.approx(0.035, rel=1e-12)
    assert net.component("bar") == SpringDamper("bar", "disc", "ground", 100.0, 0.0, 0.0)
    assert net.component("machine_damper").damping == pytest.approx(0.066, rel=1e-12)
    assert net.component("motor").speed.value == pytest.approx(500 * RPM, rel=1e-12)


# --- values and units -----------------------------------------------------------------------

@pytest.mark.parametrize(
    ("where", "text", "expected"),
    [
        (("motor", "speed"), "1500 rpm", 157.07963267948966),
        (("motor", "speed"), "25 rev/s", 50 * math.pi),
        (("motor", "speed"), 157.0, 157.0),
        (("flywheel", "J"), "2000 g*m^2", 2.0),
        (("clutch", "mean_radius"), "84.5 mm", 0.0845),
        (("clutch", "mean_radius"), "8.45 cm", 0.0845),
        (("clutch", "peak"), "120 %", 1.2),
    ],
)
def test_unit_strings_are_converted_exactly(where, text, expected):
    name, key = where
    data = with_change(lambda d: d["components"][name].update({key: text}))
    component = parse_model(data).network.component(name)
    value = getattr(component, key)
    value = value.value if isinstance(value, Constant) else value
    assert value == pytest.approx(expected, rel=1e-12)


def test_times_convert_and_default():
    model = parse_model(with_change(lambda d: d.update(simulation={"t_end": "2500 ms"})))
    assert (model.t_end, model.output_interval) == (2.5, 0.001)


def test_name_defaults_to_the_file_stem(tmp_path):
    assert parse_model(with_change(lambda d: d.pop("model")), file=tmp_path / "rig.toml").name == "rig"
    assert parse_model(with_change(lambda d: d.pop("model"))).name == "model"


def test_model_is_frozen():
    model = parse_model(BASE)
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.t_end = 3.0


# --- signals ----------------------------------------------------------------------------------

@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ("1.8 kN", Constant(1800.0)),
        (1800, Constant(1800.0)),
        ({"type": "constant", "value": "1800 N"}, Constant(1800.0)),
        ({"type": "step", "height": "1 kN", "offset": "100 N", "start": "20 ms"},
         Step(1000.0, 100.0, 0.02)),
        ({"type": "ramp", "height": "1800 N", "duration": "0.1 s", "start": "1 s"},
         Ramp(1800.0, 0.1, 0.0, 1.0)),
        ({"type": "sine", "amplitude": "90 N", "frequency": "9 Hz", "phase": "90 deg",
          "offset": "1800 N"}, Sine(90.0, 9.0, math.pi / 2, 1800.0)),
        ({"type": "table", "times": ["0 s", "100 ms", 2.1], "values": [0, "1.8 kN", "1800 N"]},
         Table((0.0, 0.1, 2.1), (0.0, 1800.0, 1800.0))),
        ({"type": "sum", "terms": ["1 kN", {"type": "step", "height": "-1 kN", "start": "2 s"}]},
         Sum((Constant(1000.0), Step(-1000.0, 0.0, 2.0)))),
        ({"type": "product", "signal": {"type": "ramp", "height": "1800 N", "duration": 0.1},
          "factors": [{"type": "sine", "offset": 1, "amplitude": "5 %", "frequency": "20 Hz"}]},
         Product((Ramp(1800.0, 0.1), Sine(0.05, 20.0, 0.0, 1.0)))),
    ],
    ids=["unit-string", "number", "constant", "step", "ramp", "sine", "table", "sum", "product"],
)
def test_signals(spec, expected):
    clutch = parse_model(clutch_with(normal_force=spec)).network.component("clutch")
    assert clutch.normal_force == expected


def test_signal_units_follow_the_driven_quantity():
    torque = {"type": "sine", "amplitude": "10 N*m", "frequency": "5 Hz", "offset": "0.1 kN*m"}
    source = parse_component({"type": "torque_source", "node": "flywheel", "torque": torque})
    assert source.torque == Sine(10.0, 5.0, 0.0, 100.0)
    speed = {"type": "ramp", "height": "600 rpm", "duration": "1 s"}
    assert parse_component({"type": "speed_source", "speed": speed, "node": "spare"},
                           name="drive").speed == Ramp(600 * RPM, 1.0)


# --- friction laws ----------------------------------------------------------------------------

@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        (0.35, LinearFriction(0.35, 0.0)),
        ("50 %", LinearFriction(0.5, 0.0)),
        ({"law": "linear", "mu0": 0.5, "gradient": "-0.003 s/m"}, LinearFriction(0.5, -0.003)),
        ({"law": "polynomial", "coefficients": [0.4, "-0.01 s/m", 0.002]},
         PolynomialFriction((0.4, -0.01, 0.002))),
        ({"law": "stribeck", "mu_coulomb": 0.3, "mu_static": 0.4, "stribeck_velocity": "50 cm/s",
          "exponent": 1.5, "viscous": "0.001 s/m"}, StribeckFriction(0.3, 0.4, 0.5, 1.5, 0.001)),
        ({"law": "table", "speeds": ["0 m/s", "1 m/s", 5], "mu_values": [0.4, 0.38, 0.36]},
         TableFriction((0.0, 1.0, 5.0), (0.4, 0.38, 0.36))),
    ],
    ids=["number", "percent", "linear", "polynomial", "stribeck", "table"],
)
def test_friction_laws(spec, expected):
    assert parse_model(clutch_with(friction=spec)).network.component("clutch").friction == expected


# --- components -------------------------------------------------------------------------------

@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ({"type": "spring_damper", "a": "flywheel", "b": "ground", "stiffness": "100 N*m/rad",
          "damping": "0.5 N*m*s/rad", "phi_rel0": "-90 deg"},
         SpringDamper("x", "flywheel", "ground", 100.0, 0.5, -math.pi / 2)),
        ({"type": "damper", "node": "flywheel", "damping": "0.066 N*m*s/rad"},
         Damper("x", "flywheel", 0.066)),
        ({"type": "torque_source", "node": "flywheel", "torque": "-20 N*m"},
         TorqueSource("x", "flywheel", Constant(-20.0))),
        ({"type": "brake", "node": "flywheel", "normal_force": "1 kN", "friction": 0.4,
          "outer_radius": "100 mm", "inner_radius": "67 mm", "surfaces": 4, "peak": 1.2},
         Brake("x", "flywheel", Constant(1000.0), LinearFriction(0.4),
               mean_radius_uniform_wear(0.1, 0.067), 4, 1.2)),
    ],
    ids=["spring_damper", "damper", "torque_source", "brake"],
)
def test_components(spec, expected):
    assert parse_component(spec) == expected


def test_inertia_with_initial_conditions():
    data = components_with(
        x={"type": "inertia", "J": "0.5 kg*m^2", "phi0": "180 deg", "w0": "60 rpm"},
        x_spring={"type": "spring_damper", "a": "x", "b": "ground", "stiffness": 1.0})
    assert parse_model(data).network.component("x") == Inertia("x", 0.5, math.pi, 2 * math.pi)


def test_fixed_gear_and_named_speed_source_node():
    data = components_with(
        drive={"type": "speed_source", "node": "shaft", "speed": "100 rad/s", "phi0": "1 rad"},
        wheel={"type": "inertia", "J": 1.0},
        mesh={"type": "gear", "a": "flywheel", "b": "wheel", "ratio": "350 %"},
        stand={"type": "fixed"},
        shaft_spring={"type": "spring_damper", "a": "shaft", "b": "stand", "stiffness": 1.0},
    )
    net = parse_model(data).network
    assert net.component("drive") == SpeedSource("drive", "shaft", Constant(100.0), 1.0)
    assert net.component("mesh") == Gear("mesh", "flywheel", "wheel", 3.5)
    assert net.component("stand") == Fixed("stand")


def test_clutch_defaults_and_facing_radii():
    data = with_change(lambda d: d["components"]["clutch"].pop("mean_radius"))
    data["components"]["clutch"].update(outer_radius="100 mm", inner_radius="67 mm")
    clutch = parse_model(data).network.component("clutch")
    assert isinstance(clutch, Clutch)
    assert (clutch.surfaces, clutch.peak) == (2, 1.0)
    assert clutch.mean_radius == pytest.approx((2 / 3) * (0.1**3 - 0.067**3) / (0.1**2 - 0.067**2),
                                               rel=1e-12)


# --- errors -----------------------------------------------------------------------------------

def drop(*path):
    def change(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]
    return change


def put(*path, value):
    def change(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return change


BAD = [
    # (change, field, substring of the message)
    (put("components", "clutch", "type", value="clutchy"), "components.clutch.type",
     "unknown component type 'clutchy'; expected one of: inertia, fixed"),
    (drop("components", "clutch", "type"), "components.clutch.type", "missing required key"),
    (put("components", "spare", value=5), "components.spare", "expected a table with type ="),
    (put("components", "clutch", "colour", value="red"), "components.clutch.colour",
     "unknown key; expected one of: a, b, friction"),
    (put("components", "clutch", "normal_force", "hieght", value=1),
     "components.clutch.normal_force.hieght", "unknown key; expected one of: duration, height"),
    (put("simulaton", value={}), "simulaton", "unknown key; expected one of: components, model"),
    (drop("components", "clutch", "normal_force", "height"),
     "components.clutch.normal_force.height", "missing required key"),
    (drop("simulation"), "simulation", "missing required key"),
    (drop("components", "flywheel", "J"), "components.flywheel.J", "missing required key"),
    (put("components", "motor", "speed", value="500 N"), "components.motor.speed",
     "expected an angular velocity [rad/s], e.g. '500 rpm', got '500 N'"),
    (put("components", "clutch", "normal_force", "height", value="500 rpm"),
     "components.clutch.normal_force.height", "expected a force [N]"),
    (put("components", "motor", "speed", value="9 Hz"), "components.motor.speed", "ambiguous"),
    (put("components", "clutch", "normal_force", value={"type": "sine", "amplitude": 1,
                                                        "frequency": "50 rad/s"}),
     "components.clutch.normal_force.frequency", "expected a frequency in Hz"),
    (put("components", "flywheel", "J", value=math.nan), "components.flywheel.J",
     "expected a finite moment of inertia, got nan"),
    (put("components", "flywheel", "J", value="-2 kg*m^2"), "components.flywheel.J",
     "expected a moment of inertia > 0 kg*m^2, got '-2 kg*m^2'"),
    (put("components", "bar", value={"type": "spring_damper", "a": "flywheel", "b": "ground",
                                     "stiffness": -100}),
     "components.bar.stiffness", "expected a rotational stiffness >= 0 N*m/rad"),
    (put("components", "clutch", "normal_force", value={"type": "table", "times": [0, 1, 0.5],
                                                        "values": [0, 1, 2]}),
     "components.clutch.normal_force.times", "must be strictly increasing"),
    (put("components", "clutch", "normal_force", value={"type": "table", "times": [0, 1],
                                                        "values": [0, 1, 2]}),
     "components.clutch.normal_force.values", "expected 2 entries"),
    (put("components", "clutch", "friction", value={"law": "table", "speeds": [0, 2, 1],
                                                    "mu_values": [0.4, 0.4, 0.4]}),
     "components.clutch.friction.speeds", "must be strictly increasing"),
    (put("components", "clutch", "normal_force", value={"type": "ramp", "height": 1,
                                                        "duration": "0 s"}),
     "components.clutch.normal_force.duration", "expected a time > 0 s"),
    (put("components", "clutch", "normal_force", value={"type": "sum", "terms": [
        1, {"type": "ramp", "height": "1 N*m", "duration": 1}]}),
     "components.clutch.normal_force.terms[1].height", "expected a force"),
    (put("components", "clutch", "normal_force", value={"type": "pulse"}),
     "components.clutch.normal_force.type", "unknown signal type 'pulse'"),
    (put("components", "clutch", "friction", value={"law": "karnopp"}),
     "components.clutch.friction.law", "unknown friction law 'karnopp'"),
    (put("components", "clutch", "friction", value={"mu0": 0.3}),
     "components.clutch.friction.law", "missing required key"),
    (put("components", "clutch", "friction", value={"law": "stribeck", "mu_coulomb": 0.3,
                                                    "mu_static": 0.4, "stribeck_velocity": 0}),
     "components.clutch.friction.stribeck_velocity", "expected a velocity > 0 m/s"),
    (put("components", "clutch", "friction", value={"law": "polynomial",
                                                    "coefficients": [0.3, "1 m"]}),
     "components.clutch.friction.coefficients", "entry 1: expected a friction gradient"),
    (put("components", "clutch", "outer_radius", value="100 mm"), "components.clutch",
     "give either mean_radius or outer_radius and inner_radius, not both"),
    (drop("components", "clutch", "mean_radius"), "components.clutch",
     "give mean_radius, or outer_radius and inner_radius"),
    (put("components", "clutch", "surfaces", value=1.5), "components.clutch.surfaces",
     "expected a whole number"),
    (put("components", "clutch", "surfaces", value=0), "components.clutch.surfaces",
     "expected a whole number >= 1"),
    (put("components", "clutch", "peak", value=0.9), "components.clutch.peak",
     "expected a dimensionless number >= 1"),
    (put("components", "clutch", "a", value=3), "components.clutch.a", "expected a string"),
    (put("components", "bad.name", value={"type": "fixed"}), "components.bad.name",
     "expected a name of letters"),
    (put("simulation", "output_interval", value="2 s"), "simulation.output_interval",
     "no longer than t_end"),
    (put("simulation", "t_end", value=0), "simulation.t_end", "expected a time > 0 s"),
    # found by the network
    (put("components", "clutch", "b", value="flywhee"), "components.clutch.b",
     "unknown node 'flywhee' (known nodes: flywheel, ground, motor)"),
    (put("components", "spare", value={"type": "inertia", "J": 1}), "components",
     "network is disconnected"),
    (put("components", "motor2", value={"type": "speed_source", "node": "motor", "speed": 1}),
     "components.motor2.node", "over-constrained"),
    (put("components", "ground", value={"type": "fixed"}), "components.ground", "reserved"),
    (put("components", value={}), "components", "network has no inertia"),
    # found by the compilation
    (put("components", "lock", value={"type": "clutch", "a": "motor", "b": "ground",
                                      "mean_radius": 0.1, "normal_force": 1, "friction": 0.3}),
     "components.lock", "it can never move"),
    (put("components", "mesh", value={"type": "gear", "a": "flywheel", "b": "motor", "ratio": 2}),
     "components.clutch", "can never move"),
]


@pytest.mark.parametrize(("change", "field", "text"), BAD, ids=[f for _, f, _ in BAD])
def test_bad_models_name_the_file_and_field(change, field, text):
    with pytest.raises(ModelError) as info:
        parse_model(with_change(change), file="rig.toml")
    err = info.value
    assert (err.file, err.field) == ("rig.toml", field)
    assert text in err.message
    assert str(err).startswith(f"rig.toml: {field}: ")
    assert "pydantic" not in str(err) and "validation error" not in str(err).lower()


def test_several_problems_are_all_listed_unknown_keys_first():
    data = with_change(lambda d: d.update(simulaton=d.pop("simulation")))
    data["components"]["flywheel"]["J"] = -1
    with pytest.raises(ModelError) as info:
        parse_model(data)
    assert info.value.field == "simulaton"
    assert "also simulation: missing required key" in info.value.message
    assert "also components.flywheel.J: expected a moment of inertia > 0" in info.value.message


def test_not_a_table():
    with pytest.raises(ModelError, match="expected a table"):
        parse_model([1, 2])


# --- reading files ----------------------------------------------------------------------------

def test_load_model_reads_toml(tmp_path):
    path = tmp_path / "rig.toml"
    path.write_text('[simulation]\nt_end = "1 s"\n[components.motor]\ntype = "speed_source"\n'
                    'speed = "500 rpm"\n[components.J]\ntype = "inertia"\nJ = 1.0\n'
                    '[components.c]\ntype = "clutch"\na = "motor"\nb = "J"\nmean_radius = 0.1\n'
                    'normal_force = 100\nfriction = 0.3\n')
    model = load_model(path)
    assert model.name == "rig" and model.description == "" and model.source_path == path
    assert model.network.component("motor").speed.value == pytest.approx(500 * RPM, rel=1e-12)


def test_toml_syntax_error_names_the_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text('[simulation]\nt_end = "1 s"\n[components.J]\nJ = 2 kg\n')
    with pytest.raises(ModelError) as info:
        load_model(path)
    assert info.value.file == str(path)
    assert "invalid TOML" in str(info.value) and "line 4" in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(ModelError, match="model file not found") as info:
        load_model(tmp_path / "nowhere.toml")
    assert info.value.file == str(tmp_path / "nowhere.toml")


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes('[model]\nname = "Gr\xf6\xdfe"\n'.encode("latin-1"))
    with pytest.raises(ModelError, match="UTF-8"):
        load_model(path)


def test_examples_are_valid_toml():
    for path in EXAMPLES:
        with open(path, "rb") as fh:
            assert "components" in tomllib.load(fh)
