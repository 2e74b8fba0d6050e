"""The friction-law registry: one schema for model and material files, the text form, codes, dispatch."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from judderlab.drivetrain.modelfile import parse_model
from judderlab.errors import InputFileError, ModelError
from judderlab.friction import (
    DahlFriction,
    LinearFriction,
    LuGreFriction,
    Param,
    PolynomialFriction,
    kernel_codes,
    law_spec,
    load_material,
    parse_law,
    register_law,
    registered_laws,
)
from judderlab.friction.materials import parse_material
from judderlab.friction.registry import dispatch_source

LAWS = {
    "linear": ({"mu0": 0.45, "slope": "-0.02 s/m"}, LinearFriction(0.45, -0.02)),
    "polynomial": ({"coefficients": [0.45, "-0.02 s/m", 0.0003]}, PolynomialFriction((0.45, -0.02, 0.0003))),
    "lugre": ({"sigma0": 1e5, "sigma1": "316 s/m", "coulomb": 0.3, "static": 0.4, "stribeck_velocity": "1 mm/s"},
              LuGreFriction(1e5, 316.0, 0.0, 0.3, 0.4, 0.001)),
    "dahl": ({"stiffness": 500, "coulomb": 0.35}, DahlFriction(500.0, 0.35)),
}


def _model(friction):
    return {"simulation": {"t_end": 1.0}, "components": {
        "motor": {"type": "speed_source", "speed": 10.0}, "disc": {"type": "inertia", "J": 0.1},
        "c": {"type": "clutch", "a": "motor", "b": "disc", "normal_force": 100.0, "friction": friction,
              "mean_radius": 0.1}}}


def _material(condition):
    return {"name": "X", "conditions": {"c": condition}}


@pytest.mark.parametrize("name", list(LAWS))
def test_model_and_material_files_read_the_same_keys(name):
    """Same keys, units and aliases in both files: slope for gradient, a unit string as c1,
    the dynamic laws in a material file."""
    keys, law = LAWS[name]
    table = {"law": name, **keys}
    assert parse_model(_model(table)).network.component("c").friction == law
    assert parse_material(_material(table)).law("c") == law


def test_unknown_key_is_named_with_the_allowed_keys():
    with pytest.raises(ModelError) as info:
        parse_law("linear(mu0=0.43, slop=-0.0015)")
    assert "unknown key 'slop'; expected one of: mu0, gradient (alias slope)" in str(info.value)
    with pytest.raises(ModelError) as info:
        parse_material(_material({"law": "linear", "mu0": 0.43, "slop": -0.0015}))
    assert info.value.field == "conditions.c.slop" and "unknown key 'slop'" in info.value.message
    with pytest.raises(ModelError) as info:
        parse_model(_model({"law": "linear", "mu0": 0.43, "slop": -0.0015}))
    assert info.value.field == "components.c.friction.slop" and "unknown key" in info.value.message


def test_gradient_is_required_in_both_files():
    for parse, data, field in ((parse_model, _model({"law": "linear", "mu0": 0.4}), "components.c.friction.gradient"),
                               (parse_material, _material({"law": "linear", "mu0": 0.4}), "conditions.c.gradient")):
        with pytest.raises(ModelError) as info:
            parse(data)
        assert info.value.field == field


def test_load_material_by_shipped_name():
    assert load_material("F8").name == "F8"
    assert load_material("gregori2010_F6").name == "F6"
    with pytest.raises(InputFileError, match="no shipped material called 'F7'.*shipped: F6, F8, F9"):
        load_material("F7")


def test_codes_are_assigned_in_order_and_dispatched():
    codes = kernel_codes()
    assert [codes[n] for n in ("linear", "polynomial", "stribeck", "table", "lugre", "dahl")] == list(range(6))
    assert sorted(codes.values()) == list(range(len(codes)))  # one code per registered law
    source = dispatch_source()
    for spec in registered_laws():
        assert (f"if code == {spec.code}:" in source) == (not spec.dynamic)


def test_registration_checks_its_declaration():
    @dataclass(frozen=True)
    class Half:
        a: float
        b: float

    with pytest.raises(ValueError, match="must be the params"):
        register_law(Half, name="half", kernel=lambda p, v: (p[0], 0.0), params=(Param("a", "dimensionless"),))
    with pytest.raises(ValueError, match="registered already"):
        register_law(Half, name="linear", kernel=lambda p, v: (p[0], 0.0),
                     params=(Param("a", "dimensionless"), Param("b", "dimensionless")))
    with pytest.raises(ValueError, match="needs its kernel evaluation"):
        register_law(Half, name="half", params=(Param("a", "dimensionless"), Param("b", "dimensionless")))
    with pytest.raises(ModelError, match="unknown friction law 'half'"):
        law_spec("half")


LUGRE_MATERIAL = """name = "LG"
[conditions.60C]
law = "lugre"
sigma0 = 1e4
sigma2 = "0.01 s/m"
coulomb = 0.40
static = 0.45
stribeck_velocity = "0.5 m/s"
temperature = 60
[conditions.150C]
law = "lugre"
sigma0 = 1e4
sigma2 = "0.01 s/m"
coulomb = 0.38
static = 0.44
stribeck_velocity = "0.5 m/s"
temperature = 150
[conditions.250C]
law = "lugre"
sigma0 = 1e4
sigma2 = "0.012 s/m"
coulomb = 0.36
static = 0.43
stribeck_velocity = "0.4 m/s"
temperature = 250
"""


def test_programme_runs_a_lugre_material(tmp_path):
    """A material of dynamic laws runs through the programme (thermal map, scatter, bench):
    each stage's R against the thesis's linearisation R_lin = -i F_n r_m^2 mu_ss'(v_op) of
    the laws' steady state. The bristles (sigma0 = 1e4 1/m) relax at sigma0 v / g ~ 1e5 1/s,
    far above the bar's 53 rad/s, so the clutch acts as its steady-state curve: the lag is
    ~5e-4 of the torque swing, the curve's curvature over the swing second order; 1 %."""
    from judderlab.programme.runner import run_programme

    path = tmp_path / "lg.toml"
    path.write_text(LUGRE_MATERIAL)
    result = run_programme(load_material(path), engagements=15)
    stages = [s.to_record() for s in result.stages]
    assert stages and all(math.isfinite(s["R_median_Nms"]) for s in stages)
    for s in stages:
        assert s["R_median_Nms"] == pytest.approx(s["R_lin_median_Nms"], rel=1e-2), s["stage"]


def test_a_law_registered_for_a_while_can_be_removed():
    import dataclasses

    from judderlab.friction import Param, law_names, register_law, unregister_law
    from judderlab.friction.registry import _version

    @dataclasses.dataclass(frozen=True)
    class _Flat:
        mu: float

    before, version = law_names(), _version()
    spec = register_law(_Flat, name="flat_for_a_while", kernel=lambda p, v: (p[0], 0.0),
                        params=(Param("mu", "dimensionless"),))
    assert law_names() == before + ("flat_for_a_while",) and spec.code == len(before)
    unregister_law("flat_for_a_while")
    assert law_names() == before and _version() > version  # the kernels for the shipped set again
    with pytest.raises(ValueError, match="built-in"):
        unregister_law("linear")
    with pytest.raises(ModelError, match="unknown friction law 'flat_for_a_while'"):
        unregister_law("flat_for_a_while")
