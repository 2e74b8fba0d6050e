"""One registry of vehicle presets: judderlab.vehicle.load_vehicle(name or path)."""

import tomllib
from pathlib import Path

import pytest

from judderlab.errors import ModelError
from judderlab.vehicle import c180, c180_thesis_sim, load_vehicle, shipped_vehicles

DATA = Path(__file__).resolve().parents[3] / "src" / "judderlab" / "vehicle" / "data"


def test_c180_by_name_is_the_preset_and_its_data_file():
    v = load_vehicle("c180")
    assert v == c180()
    assert v == load_vehicle(DATA / "c180.toml")  # the same file read as a path
    # the thesis's numbers (ch. 7), as written in the data file: flywheel 8.16 kg, Ø307 mm,
    # pressure plate 0.036 kg m^2, disc 0.0054 kg m^2; exact to the last digit (SI conversion of mm)
    assert v.flywheel_mass == 8.16 and v.flywheel_diameter == pytest.approx(0.307, rel=1e-12)
    assert v.disc_inertia == 0.0054 and v.pressure_plate_inertia == 0.036
    assert v.name == "c180"


def test_names_ignore_case_and_blanks_and_the_thesis_tuning_is_there():
    assert load_vehicle(" C180-Thesis-Sim ") == c180_thesis_sim()
    assert load_vehicle("c180-thesis-sim").name == "c180-thesis-sim"


def test_the_registry_is_every_vehicle_file_in_the_data_folder():
    # read the folder independently of the registry: a vehicle file has a [vehicle] table with a name
    expected = {}
    for path in sorted(DATA.glob("*.toml")):
        table = tomllib.loads(path.read_text(encoding="utf-8")).get("vehicle")
        if isinstance(table, dict):
            expected[table["name"].lower()] = path.name
    assert shipped_vehicles() == expected == {"c180": "c180.toml", "c180-thesis-sim": "c180_thesis_sim.toml"}
    assert "gregori2010_vehicle_tests.toml" not in shipped_vehicles().values()  # a campaign summary


def test_an_unknown_name_lists_the_shipped_ones():
    with pytest.raises(ModelError) as err:
        load_vehicle("c200")
    assert err.value.field == "preset"
    assert err.value.message == "unknown vehicle preset 'c200'; known: c180, c180-thesis-sim"


def test_paths_are_files_not_names(tmp_path):
    # a Path, a name with a folder or with .toml is a file, even if a preset of that name exists
    with pytest.raises(ModelError) as err:
        load_vehicle(tmp_path / "c180")  # no such file: the file error, not the preset
    assert err.value.file == str(tmp_path / "c180") and "unknown vehicle preset" not in err.value.message
    copy = tmp_path / "car.toml"
    copy.write_text((DATA / "c180.toml").read_text(encoding="utf-8"), encoding="utf-8")
    assert load_vehicle(str(copy)) == c180()
    assert load_vehicle(copy) == c180()


def test_the_stability_and_map_presets_resolve_through_the_registries():
    from judderlab.analysis.presets import ANALYSIS_PRESETS
    from judderlab.cli.analysis import Preset
    from judderlab.vehicle.stability import analysis_preset

    for p in Preset:  # every --preset choice is a registry name: an analysis preset or a shipped vehicle
        assert p.value in ANALYSIS_PRESETS or p.value in shipped_vehicles()
        assert analysis_preset(p.value).name == p.value
    # every shipped vehicle is a stability preset, with the vehicle's own network
    sim = analysis_preset("c180-thesis-sim")
    assert sim.default_law == (0.43, -0.0015) and sim.options["time"] == pytest.approx(0.5, abs=1e-12)
