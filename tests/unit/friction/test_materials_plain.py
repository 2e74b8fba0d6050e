"""A material file read without pydantic (friction.materials._plain_file) gives what pydantic gives.

The reference is the pydantic schema itself (the same parse_material with the plain
reader switched off): every shipped file and a set of edits of F6 (each key's types,
units, aliases, defaults, the other law kinds, errors) must come out equal - the same
Material with the same value types, or the same error text. The comparison is exact
(repr of the results and of the errors).
"""

import copy
import subprocess
import sys
import warnings

import pytest

import judderlab.friction.materials as materials
from judderlab.tomlfile import read_toml

C = "60C"


def _outcome(data, plain):
    """repr of parse_material's Material (and its laws' and temperatures' types), or of its error."""
    saved = materials._plain_file
    if not plain:
        materials._plain_file = lambda data: None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # implausible edits warn alike on both paths
            m = materials.parse_material(copy.deepcopy(data), file="x.toml")
        return repr(m), [(type(c.law), type(c.temperature), [type(v) for v in vars(c.law).values()])
                         for c in m.conditions]
    except Exception as exc:  # noqa: BLE001 - the error itself is compared
        return type(exc).__name__, str(exc)
    finally:
        materials._plain_file = saved


def _edit(fn):
    data = read_toml(materials.shipped_material_file("F6"), "material")
    fn(data)
    return data


def _law(**keys):
    return lambda d: (d["conditions"][C].clear(), d["conditions"][C].update(keys))


EDITS = {
    "as shipped": lambda d: None,
    "int mu0": lambda d: d["conditions"][C].update(mu0=1),
    "bool mu0": lambda d: d["conditions"][C].update(mu0=True),
    "str mu0": lambda d: d["conditions"][C].update(mu0="0.4"),
    "nan mu0": lambda d: d["conditions"][C].update(mu0=float("nan")),
    "huge mu0": lambda d: d["conditions"][C].update(mu0=1e30),
    "no mu0": lambda d: d["conditions"][C].pop("mu0"),
    "alias and key": lambda d: d["conditions"][C].update(slope=0.001),
    "alias": lambda d: (d["conditions"][C].pop("gradient"), d["conditions"][C].update(slope="0.001 s/m")),
    "wrong unit": lambda d: d["conditions"][C].update(gradient="3 degC"),
    "unknown key": lambda d: d["conditions"][C].update(bogus=3),
    "int temperature": lambda d: d["conditions"][C].update(temperature=60),
    "kelvin": lambda d: d["conditions"][C].update(temperature="333 K"),
    "bool temperature": lambda d: d["conditions"][C].update(temperature=True),
    "str after_cooling": lambda d: d["conditions"][C].update(after_cooling="yes"),
    "int after_cooling": lambda d: d["conditions"][C].update(after_cooling=1),
    "int source": lambda d: d["conditions"][C].update(source=3),
    "polynomial": _law(law="polynomial", coefficients=[0.4, "0.001 s/m", 2]),
    "table": _law(law="table", speeds=[0, 1, 2], mu_values=[0.4, 0.41, 0.42]),
    "table alias": _law(law="table", speeds=[0, 1, 2], mu=[0.4, 0.41, 0.42]),
    "stribeck": _law(law="stribeck", mu_coulomb=0.4, mu_static=0.45, stribeck_velocity="0.5 m/s"),
    "stribeck bound": _law(law="stribeck", mu_coulomb=0.4, mu_static=0.45, stribeck_velocity=0),
    "unknown law": lambda d: d["conditions"][C].update(law="nope"),
    "no law": lambda d: d["conditions"][C].pop("law"),
    "bad name": lambda d: d["conditions"].update({"bad name!": dict(d["conditions"][C])}),
    "given and omitted": lambda d: d["omitted"].update({C: {"reason": "x"}}),
    "omitted extra key": lambda d: d["omitted"].update({"x": {"reason": "x", "y": 1}}),
    "omitted no reason": lambda d: d["omitted"].update({"x": {}}),
    "empty name": lambda d: d.update(name=""),
    "notes not a list": lambda d: d.update(notes="x"),
    "int note": lambda d: d.update(notes=["x", 3]),
    "unknown top key": lambda d: d.update(extra=1),
    "no conditions": lambda d: d.pop("conditions"),
    "empty conditions": lambda d: d.update(conditions={}),
    "conditions a list": lambda d: d.update(conditions=[]),
    "provenance": lambda d: d.update(provenance={"tool": "x", "n": [1, 2]}),
}


@pytest.mark.parametrize("name", list(EDITS))
def test_plain_reader_equals_pydantic(name):
    data = _edit(EDITS[name])
    assert _outcome(data, plain=True) == _outcome(data, plain=False)


def test_plain_reader_takes_the_common_files():
    """The shipped files and the plain edits take the plain path (else this saves nothing)."""
    for name in ("F6", "F8", "F9"):
        assert materials._plain_file(read_toml(materials.shipped_material_file(name), "material")) is not None
    for name in ("int mu0", "alias", "kelvin", "polynomial", "stribeck", "provenance"):
        assert materials._plain_file(_edit(EDITS[name])) is not None, name


def test_loading_a_shipped_material_does_not_import_pydantic():
    code = ("import sys; from judderlab.friction.materials import load_material; load_material('F6'); "
            "print('pydantic' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
