"""Material files: the shipped thesis materials and the TOML format's validation.

The expected numbers are copied from the thesis text (Gregori 2010, ch. 6),
not from the data files.
"""

import pytest

from judderlab.errors import InputFileError, ModelError
from judderlab.friction import LinearFriction, PolynomialFriction, StribeckFriction, TableFriction
from judderlab.friction.materials import (
    describe_law,
    load_material,
    parse_law,
    shipped_material_paths,
    shipped_materials,
)

# (material, condition) -> (mu0 or None if assumed, gradient [s/m], section)
THESIS = {
    ("F6", "60C"): (None, 0.003, "§6.1"),
    ("F6", "150C"): (None, 0.005, "§6.1"),
    ("F6", "after-cooling-150C"): (None, -0.0008, "§6.5"),
    ("F6", "after-cooling-250C"): (None, -0.003, "§6.6"),
    ("F8", "60C"): (None, -0.013, "§6.2"),
    ("F8", "150C"): (None, 0.01, "§6.2"),
    ("F8", "250C"): (0.43, 0.013, "§6.2"),
    ("F9", "60C"): (None, -0.0008, "§6.3"),
    ("F9", "150C"): (0.53, 0.011, "§6.3"),
    ("F9", "after-cooling-250C"): (0.43, -0.003, "§6.10"),
}
# conditions the thesis describes without numbers
OMITTED = {("F6", "250C"), ("F8", "after-cooling-150C"), ("F8", "after-cooling-250C"),
           ("F9", "250C"), ("F9", "after-cooling-150C")}
ASSUMED_MU0 = 0.43


def test_shipped_files():
    names = [p.name for p in shipped_material_paths()]
    assert names == ["gregori2010_F6.toml", "gregori2010_F8.toml", "gregori2010_F9.toml"]


def test_shipped_materials_hold_exactly_the_thesis_numbers():
    found = {}
    for m in shipped_materials():
        assert "Gregori (2010)" in m.source
        for c in m.conditions:
            found[(m.name, c.name)] = c
        for name, reason in m.omitted:
            assert (m.name, name) in OMITTED
            assert "no" in reason and reason.startswith("§6.")
    assert set(found) == set(THESIS)
    for key, (mu0, gradient, section) in THESIS.items():
        c = found[key]
        assert isinstance(c.law, LinearFriction)
        assert c.law.gradient == gradient  # exactly the printed number
        assert c.law.mu0 == (ASSUMED_MU0 if mu0 is None else mu0)
        assert c.source.startswith(section)
        if mu0 is None:
            assert "assumed" in c.note
        assert c.after_cooling == key[1].startswith("after-cooling")
        assert c.temperature == float(key[1].split("-")[-1].rstrip("C"))
    assert {(m.name, n) for m in shipped_materials() for n, _ in m.omitted} == OMITTED


def test_material_lookup_errors():
    f6 = load_material(shipped_material_paths()[0])
    assert f6.law("60C") == LinearFriction(0.43, 0.003)
    with pytest.raises(ModelError, match="no numbers for condition '250C'"):
        f6.condition("250C")
    with pytest.raises(ModelError, match="known: 60C, 150C"):
        f6.condition("70C")


GOOD = """
name = "X1"
source = "lab report 42"
[conditions.hot]
law = "polynomial"
coefficients = [0.45, -0.02, 0.002]
[conditions.cold]
law = "linear"
mu0 = "0.4"
slope = "-2 s/km"
temperature = "140 degF"
[conditions.s]
law = "stribeck"
mu_coulomb = 0.4
mu_static = 0.45
stribeck_velocity = "500 mm/s"
[conditions.t]
law = "table"
speeds = ["0 m/s", 4, 8]
mu = [0.45, 0.43, 0.42]
[omitted.wet]
reason = "not measured"
"""


def test_all_law_kinds_and_units(tmp_path):
    path = tmp_path / "x1.toml"
    path.write_text(GOOD)
    m = load_material(path)
    assert m.name == "X1" and m.file == str(path)
    assert m.condition_names == ["hot", "cold", "s", "t"]
    assert m.law("hot") == PolynomialFriction((0.45, -0.02, 0.002))
    cold = m.condition("cold")
    assert cold.law.mu0 == 0.4 and cold.law.gradient == pytest.approx(-0.002)
    assert cold.temperature == pytest.approx(60.0)
    assert m.law("s") == StribeckFriction(0.4, 0.45, 0.5)
    assert m.law("t") == TableFriction((0.0, 4.0, 8.0), (0.45, 0.43, 0.42))
    assert m.omitted == (("wet", "not measured"),)


@pytest.mark.parametrize("text, field, message", [
    ("name = 'a'", "conditions", "required key 'conditions' is missing"),
    ("name = 'a'\n[conditions]", "conditions", "at least one condition"),
    ("name = 'a'\n[conditions.c]\nlaw = 'linear'\nmu0 = 0.4", "conditions.c.gradient",
     "required key 'gradient' is missing (or its alias 'slope')"),
    ("name = 'a'\n[conditions.c]\nlaw = 'cubic'\nmu0 = 0.4", "conditions.c", "one of linear, polynomial"),
    ("name = 'a'\n[conditions.c]\nlaw = 'linear'\nmu0 = 0.4\ngradient = '3 rpm'", "conditions.c.gradient",
     "expected a friction gradient"),
    ("name = 'a'\n[conditions.c]\nlaw = 'linear'\nmu0 = 0.4\ngradient = 0.1\ncolour = 'red'",
     "conditions.c.colour", "unknown key"),
    ("name = 'a'\n[conditions.c]\nlaw = 'table'\nspeeds = [2, 1]\nmu_values = [0.4, 0.4]", "conditions.c",
     "strictly increasing"),
    ("name = 'a'\n[conditions.c]\nlaw = 'stribeck'\nmu_coulomb = 0.4\nmu_static = 0.5\nstribeck_velocity = 0",
     "conditions.c", "must be > 0"),
    ("name = 'a'\n[conditions.c]\nlaw = 'linear'\nmu0 = 0.4\ngradient = 0.1\n[omitted.c]\nreason = 'x'",
     "omitted.c", "both given and omitted"),
    ("name = 'a'\n[conditions.'a b']\nlaw = 'linear'\nmu0 = 0.4\ngradient = 0.1", "conditions.a b",
     "condition names"),
    ("name = 'a'\nconditions = 3", "conditions", ""),
])
def test_bad_files_name_the_field(tmp_path, text, field, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ModelError) as info:
        load_material(path)
    err = info.value
    assert err.file == str(path)
    assert err.field == field
    assert message in err.message
    assert str(err).startswith(f"{path}: {field}")


def test_unreadable_files(tmp_path):
    with pytest.raises(InputFileError, match="no such material file"):
        load_material(tmp_path / "missing.toml")
    bad = tmp_path / "broken.toml"
    bad.write_text("name = \n")
    with pytest.raises(ModelError, match="not valid TOML"):
        load_material(bad)


@pytest.mark.parametrize("text, law", [
    ("linear(mu0=0.5, slope=-0.003)", LinearFriction(0.5, -0.003)),
    ("linear(0.5, -0.003)", LinearFriction(0.5, -0.003)),
    ('linear(mu0=0.5, gradient="-3 s/km")', LinearFriction(0.5, -0.003)),
    ("Polynomial(coefficients=[0.45, -0.02, 0.002])", PolynomialFriction((0.45, -0.02, 0.002))),
    ("stribeck(0.4, 0.45, 0.5)", StribeckFriction(0.4, 0.45, 0.5)),
    ("table(speeds=[0, 4], mu=[0.4, 0.42])", TableFriction((0.0, 4.0), (0.4, 0.42))),
])
def test_parse_law(text, law):
    assert parse_law(text) == law
    assert parse_law(describe_law(law)) == law  # the text form round-trips


@pytest.mark.parametrize("text, message", [
    ("linear(mu0=0.5)", "required key 'gradient' is missing (or its alias 'slope')"),
    ("lin(1)", "unknown friction law 'lin'"),
    ("linear(mu0=x, slope=1)", "must be numbers"),
    ("linear(0.5, -0.003, 3)", "at most 2 positional"),
    ("linear(mu0=0.5, gradient=1, slope=2)", "not both"),
    ("linear(mu0=0.5, mu0=0.4, slope=1)", "given twice"),
    ("1 +", "cannot read the friction law"),
    ("0.5", "expected a law"),
])
def test_parse_law_errors(text, message):
    with pytest.raises(ModelError) as info:
        parse_law(text)
    assert message in str(info.value)
    assert str(info.value).startswith("law: ")  # the library names its parameter; the CLI says --law
    with pytest.raises(ModelError, match="^--law: "):
        parse_law(text, field="--law")


# --- writing (issue 4: identified materials) ---------------------------------------------
@pytest.mark.parametrize("path", shipped_material_paths(), ids=lambda p: p.stem)
def test_write_then_load_gives_the_same_laws(tmp_path, path):
    from judderlab.friction.materials import write_material

    m = load_material(path)
    out = write_material(tmp_path / "m.toml", m)
    back = load_material(out)
    assert back.name == m.name and back.notes == m.notes and back.omitted == m.omitted
    assert back.condition_names == m.condition_names
    for a, b in zip(m.conditions, back.conditions):
        assert (b.law, b.temperature, b.after_cooling, b.source, b.note) == (
            a.law, a.temperature, a.after_cooling, a.source, a.note)


def test_write_every_law_and_provenance(tmp_path):
    from judderlab.friction.materials import Condition, Material, write_material

    laws = [LinearFriction(0.4123456789012345, -0.0131), PolynomialFriction((0.4, -0.012, 0.0008)),
            StribeckFriction(0.38, 0.46, 3.0, 2.0, 0.002), TableFriction((0.0, 2.0, 4.0), (0.42, 0.41, 0.40))]
    m = Material("X", tuple(Condition(f"c{k}", law) for k, law in enumerate(laws)) +
                 (Condition("after-cooling-250C", laws[0], temperature=250.0, after_cooling=True,
                            source='fit "quoted"\nsecond line'),))
    prov = {"tool": "judderlab identify", "files": [{"path": "a b.csv", "sha256": "00"}],
            "conditions": {"after-cooling-250C": {"n_engagements": 10, "slope_ci95": [-0.014, -0.012],
                                                  "r2": float("nan"), "skipped": None}}}
    path = write_material(tmp_path / "x.toml", m, prov)
    back = load_material(path)
    assert [c.law for c in back.conditions] == laws + [laws[0]]
    assert back.conditions[-1].source == 'fit "quoted"\nsecond line' and back.conditions[-1].after_cooling
    p = back.provenance
    assert p["files"] == [{"path": "a b.csv", "sha256": "00"}]
    cond = p["conditions"]["after-cooling-250C"]
    assert cond["n_engagements"] == 10 and cond["slope_ci95"] == [-0.014, -0.012] and "skipped" not in cond
    with pytest.raises(FileExistsError):
        write_material(path, m)
