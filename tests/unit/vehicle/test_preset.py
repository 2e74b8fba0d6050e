"""The c180 preset, vehicle files and the launch network."""

import math

import numpy as np
import pytest

from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction
from judderlab.vehicle import c180, load_vehicle, vehicle_network
from judderlab.vehicle.modes import driveline_modes, first_slipping_mode
from judderlab.vehicle.preset import shaft_torsional_stiffness, solid_disc_inertia


def test_thesis_values_are_kept():
    v = c180()
    # digest §8: flywheel 8.16 kg Ø307 mm, pressure plate 0.036, disc 0.0054 kg m^2, shafts
    assert v.flywheel_mass == 8.16 and v.flywheel_diameter == pytest.approx(0.307)
    assert v.pressure_plate_inertia == pytest.approx(0.036) and v.disc_inertia == pytest.approx(0.0054)
    assert (v.prop_shaft_diameter, v.prop_shaft_length) == pytest.approx((0.060, 1.760))
    assert (v.half_shaft_diameter, v.half_shaft_length) == pytest.approx((0.025, 0.470))
    assert v.grade == pytest.approx(0.16)
    assert v.shear_modulus == pytest.approx(80e9)


def test_shaft_stiffness_closed_form():
    # solid Ø25 x 470 mm steel: G pi d^4 / (32 L), computed by hand: 6527.6 N m/rad
    assert shaft_torsional_stiffness(0.025, 0.47, 80e9) == pytest.approx(80e9 * math.pi * 0.025**4 / 32 / 0.47)
    assert 80e9 * math.pi * 0.025**4 / 32 / 0.47 == pytest.approx(6527.6, abs=0.1)
    v = c180()
    assert v.half_shaft_stiffness == pytest.approx(2 * 6527.58, rel=1e-5)
    # a tube is softer than the solid shaft of the same outer diameter
    assert v.prop_shaft_stiffness < shaft_torsional_stiffness(0.06, 1.76, 80e9)
    assert solid_disc_inertia(8.16, 0.307) == pytest.approx(0.5 * 8.16 * 0.1535**2)


def _hand_built_slipping_frequencies(v):
    """Undamped natural frequencies of the slipping driveline (engine decoupled), built by
    hand from the parameters: coordinates disc, gearbox input, differential (pinion),
    vehicle (wheel) angles."""
    ig, i_f = v.gear_ratio, v.final_drive_ratio
    M = np.diag([v.disc_inertia,
                 v.gearbox_inertia + v.gearbox_output_inertia / ig**2,
                 v.differential_inertia + v.axle_inertia / i_f**2,
                 v.vehicle_inertia + v.wheel_inertia])
    K = np.zeros((4, 4))
    for k, g in ((v.disc_damper_stiffness, [-1, 1, 0, 0]),
                 (v.prop_shaft_stiffness, [0, -1 / ig, 1, 0]),
                 (v.half_shaft_stiffness, [0, 0, -1 / i_f, 1])):
        g = np.asarray(g, dtype=float)
        K += k * np.outer(g, g)
    lam = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return np.sort(np.sqrt(np.clip(lam, 0, None))) / (2 * np.pi)


def test_first_slipping_mode_in_the_passenger_car_band():
    v = c180()
    f_hand = _hand_built_slipping_frequencies(v)
    assert f_hand[0] == pytest.approx(0.0, abs=1e-6)  # the driveline's rigid rotation
    # Albers & Herbst: 8-12 Hz for passenger cars (digest §1)
    assert 8.0 <= f_hand[1] <= 12.0
    mode = first_slipping_mode(v)
    # the linearised engine's |lambda| / 2 pi vs the undamped hand-built value: the
    # driveline's damping (zeta ~ 0.3 %) shifts |lambda| by far less than 1e-3
    assert mode.frequency_hz == pytest.approx(f_hand[1], rel=1e-3)
    slipping = [m.frequency_hz for m in driveline_modes(v, phases=("slipping",))]
    np.testing.assert_allclose(slipping, f_hand[1:], rtol=1e-3)


def test_locked_mode_is_lower_than_the_slipping_mode():
    # engine inertia joins the disc: the first mode drops (the shuffle mode of the car)
    modes = driveline_modes(c180())
    locked = [m for m in modes if m.phase == "locked"]
    slipping = [m for m in modes if m.phase == "slipping"]
    assert locked[0].frequency_hz < slipping[0].frequency_hz / 2


def test_falling_mu_removes_damping_from_the_judder_mode():
    v = c180()
    rising = first_slipping_mode(v, LinearFriction(0.43, 0.013))
    falling = first_slipping_mode(v, LinearFriction(0.43, -0.0015))
    coulomb = first_slipping_mode(v, LinearFriction(0.43, 0.0))
    assert rising.damping_ratio > coulomb.damping_ratio > 0 > falling.damping_ratio


def test_tyre_compliance_lowers_the_judder_mode():
    v = c180()
    soft = v.replace(tyre_stiffness=8000.0, tyre_damping=5.0)
    assert first_slipping_mode(soft).frequency_hz < first_slipping_mode(v).frequency_hz
    names = [c.name for c in vehicle_network(soft, LinearFriction(0.43)).components]
    assert "tyre" in names and "wheels" in names


def test_network_component_names():
    names = [c.name for c in vehicle_network(c180(), LinearFriction(0.43)).components]
    for expected in ("engine", "clutch", "disc", "disc_damper", "gearbox", "gear", "prop_shaft",
                     "differential", "final_drive", "half_shafts", "vehicle", "grade", "road"):
        assert expected in names


VEHICLE_FILE = """
[vehicle]
name = "test-car"
engine_inertia = "0.04 kg*m^2"
flywheel_mass = "8.16 kg"
flywheel_diameter = "307 mm"
pressure_plate_inertia = "0.036 kg*m^2"
disc_inertia = "0.0054 kg*m^2"
facing_outer_radius = "100 mm"
facing_inner_radius = "67 mm"
clamp_load = "4.3 kN"
disc_damper_stiffness = "17.5 N*m/deg"
gearbox_inertia = "0.008 kg*m^2"
gearbox_output_inertia = "0.003 kg*m^2"
gear_ratio = 3.91
final_drive_ratio = 3.46
prop_shaft_diameter = "60 mm"
prop_shaft_length = "1.76 m"
differential_inertia = "0.01 kg*m^2"
axle_inertia = "0.05 kg*m^2"
half_shaft_diameter = "25 mm"
half_shaft_length = "470 mm"
wheel_radius = "307 mm"
wheel_inertia = "3.6 kg*m^2"
vehicle_mass = "1.435 t"
grade = "10 %"
"""


def test_vehicle_file_with_unit_strings(tmp_path):
    path = tmp_path / "car.toml"
    path.write_text(VEHICLE_FILE)
    v = load_vehicle(path)
    assert v.name == "test-car"
    assert v.clamp_load == pytest.approx(4300.0)
    assert v.disc_damper_stiffness == pytest.approx(17.5 * 180 / math.pi)
    assert v.vehicle_mass == pytest.approx(1435.0)
    assert v.grade == pytest.approx(0.10)
    assert v.prop_shaft_bore == 0.0  # default: solid


@pytest.mark.parametrize("edit, field", [
    (('vehicle_mass = "1.435 t"', 'vehicle_mass = "1435 rpm"'), "vehicle.vehicle_mass"),
    (('grade = "10 %"', 'grade = "10 %"\ncolour = "red"'), "vehicle.colour"),
    (('vehicle_mass = "1.435 t"', 'vehicle_mass = "-5 kg"'), "vehicle.vehicle_mass"),
    (('gear_ratio = 3.91\n', ''), "vehicle.gear_ratio"),
])
def test_vehicle_file_errors_name_file_and_field(tmp_path, edit, field):
    path = tmp_path / "car.toml"
    path.write_text(VEHICLE_FILE.replace(*edit))
    with pytest.raises(ModelError) as err:
        load_vehicle(path)
    assert err.value.field == field
    assert str(path) in str(err.value)


def test_c180_data_file_loads_like_any_vehicle_file(tmp_path):
    from importlib import resources

    text = (resources.files("judderlab.vehicle") / "data" / "c180.toml").read_text()
    path = tmp_path / "copy.toml"
    path.write_text(text)
    assert load_vehicle(path) == c180()


def test_example_vehicle_file_is_the_preset():
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "examples" / "vehicles" / "c180_launch.toml"
    assert load_vehicle(path).replace(name="c180") == c180()
