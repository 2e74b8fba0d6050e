"""The c180 preset, vehicle files and the launch network."""

import math

import numpy as np
import pytest

from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction
from judderlab.vehicle import c180, c180_thesis_sim, load_vehicle, vehicle_network
from judderlab.vehicle.modes import driveline_modes, first_slipping_mode
from judderlab.vehicle.preset import shaft_torsional_stiffness, solid_disc_inertia


def test_thesis_values_are_kept():
    v = c180()
    # thesis ch. 7: flywheel 8.16 kg Ø307 mm, pressure plate 0.036, disc 0.0054 kg m^2, shafts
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
    # the hand-built model has rigid tyres tied to the road: the thesis's model, c180-thesis-sim
    v = c180_thesis_sim()
    f_hand = _hand_built_slipping_frequencies(v)
    assert f_hand[0] == pytest.approx(0.0, abs=1e-6)  # the driveline's rigid rotation
    # Albers & Herbst: 8-12 Hz for passenger cars (thesis §4.3)
    assert 8.0 <= f_hand[1] <= 12.0
    mode = first_slipping_mode(v)
    # the linearised engine's |lambda| / 2 pi vs the undamped hand-built value: the
    # driveline's damping (zeta ~ 0.3 %) shifts |lambda| by far less than 1e-3
    assert mode.frequency_hz == pytest.approx(f_hand[1], rel=1e-3)
    slipping = [m.frequency_hz for m in driveline_modes(v, phases=("slipping",))]
    np.testing.assert_allclose(slipping, f_hand[1:], rtol=1e-3)


def test_locked_mode_is_lower_than_the_slipping_mode():
    # engine inertia joins the disc: the first mode drops (the shuffle mode of the car)
    modes = driveline_modes(c180_thesis_sim())
    locked = [m for m in modes if m.phase == "locked"]
    slipping = [m for m in modes if m.phase == "slipping"]
    assert locked[0].frequency_hz < slipping[0].frequency_hz / 2


def test_falling_mu_removes_damping_from_the_judder_mode():
    v = c180_thesis_sim()
    rising = first_slipping_mode(v, LinearFriction(0.43, 0.013))
    falling = first_slipping_mode(v, LinearFriction(0.43, -0.0015))
    coulomb = first_slipping_mode(v, LinearFriction(0.43, 0.0))
    assert rising.damping_ratio > coulomb.damping_ratio > 0 > falling.damping_ratio


def test_tyre_compliance_lowers_the_judder_mode():
    v = c180_thesis_sim()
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


def test_presets_by_name():
    from judderlab.vehicle.preset import VEHICLE_PRESETS, vehicle_preset

    assert set(VEHICLE_PRESETS) == {"c180", "c180-thesis-sim"}
    assert vehicle_preset("C180 ") == c180()
    sim = vehicle_preset("c180-thesis-sim")
    assert sim == c180_thesis_sim() and sim.name == "c180-thesis-sim"
    # the thesis-simulation tuning has no tyre and no adhesion limit; the car has both
    assert not sim.tyre_road_contact and sim.tyre_stiffness is None
    assert c180().tyre_road_contact and c180().tyre_stiffness is not None
    with pytest.raises(ModelError, match="unknown vehicle preset"):
        vehicle_preset("c200")


def test_driven_axle_load_and_adhesion_limit_by_hand():
    v = c180()
    a = math.atan(0.16)
    # rear axle driving uphill: m g (share cos a + sin a h / L)
    load = 1435 * 9.80665 * (0.5 * math.cos(a) + math.sin(a) * 0.55 / 2.69)
    assert v.driven_axle_load == pytest.approx(load, rel=1e-12)
    assert v.adhesion_torque == pytest.approx(0.9 * load * 0.307, rel=1e-12)
    # a front-driven car loses load on the driven axle uphill
    assert v.replace(driven_axle="front").driven_axle_load < load
    with pytest.raises(ModelError, match="rear' or 'front"):
        v.replace(driven_axle="left")
    with pytest.raises(ModelError, match="no load"):
        v.replace(driven_axle="front", driven_axle_load_share=0.02)


def test_tyre_road_contact_in_the_network():
    from judderlab.drivetrain.components import Clutch

    net = vehicle_network(c180(), LinearFriction(0.43))
    contact = next(c for c in net.components if c.name == "tyre_road")
    assert isinstance(contact, Clutch) and (contact.a, contact.b) == ("tread", "vehicle")
    assert contact.surfaces == 1 and contact.mean_radius == pytest.approx(c180().wheel_radius)
    names = [c.name for c in net.components]
    assert {"wheels", "tyre", "tread", "tyre_road"} <= set(names)
    rigid = vehicle_network(c180().replace(tyre_stiffness=None, tyre_damping=None), LinearFriction(0.43))
    contact = next(c for c in rigid.components if c.name == "tyre_road")
    assert (contact.a, contact.b) == ("wheels", "vehicle")
    off = [c.name for c in vehicle_network(c180_thesis_sim(), LinearFriction(0.43)).components]
    assert "tyre_road" not in off and "wheels" not in off


def test_equivalent_disc_damping_of_the_judder_mode():
    """c_eq = -i F r_m^2 mu'_crit: a falling law slightly steeper than -c_eq / (i F r_m^2)
    destabilises the judder mode, slightly flatter does not (linear model)."""
    from judderlab.vehicle.modes import equivalent_disc_damping
    from judderlab.vehicle.scenario import LaunchScenario

    v = c180()
    c_eq = equivalent_disc_damping(v)
    mode = first_slipping_mode(v)
    assert mode.equivalent_disc_damping_Nms == pytest.approx(c_eq, rel=1e-12)
    # the range of vehicle drivelines (thesis §4.5, Albers: 0.05-0.10 N m s/rad), widened
    # to 0.03-0.15 for a calibrated value
    assert 0.03 <= c_eq <= 0.15
    force = LaunchScenario().pedal.part_b_level * v.clamp_load
    crit = -c_eq / (v.surfaces * force * v.mean_radius**2)
    assert first_slipping_mode(v, LinearFriction(0.43, 0.9 * crit)).damping_ratio > 0
    assert first_slipping_mode(v, LinearFriction(0.43, 1.1 * crit)).damping_ratio < 0
    # the thesis-simulation tuning is ten times below real drivelines (docs/vehicle.md)
    assert equivalent_disc_damping(c180_thesis_sim()) == pytest.approx(0.0048, rel=0.02)
