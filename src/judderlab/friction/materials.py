"""Friction materials: a facing's friction law mu(v) per named test condition.

A *material* is a friction facing (lining) characterised on a wear dynamometer at a few
conditions (temperatures, and "after cooling" from a thermal load, digest §6); each
*condition* holds one friction law of :mod:`judderlab.friction.laws`. Materials are data:
TOML files, validated with pydantic, whose law keys equal the law's keyword arguments
(style guide §4). The thesis materials F6, F8 and F9 ship in ``friction/data/``.

File format (every key but ``name`` and ``conditions`` is optional)::

    name = "F9"
    description = "commercial organic facing (name kept confidential in the source)"
    source = "Gregori (2010), MSc thesis, FEI, ch. 6"
    notes = ["free text", "..."]

    [conditions.60C]              # the condition name: letters, digits, '-', '_', '.'
    law = "linear"                # linear | polynomial | stribeck | table
    mu0 = 0.43                    # [-]
    gradient = "-0.0008 s/m"      # a number is SI (s/m); alias: slope
    temperature = "60 degC"       # optional metadata (number: degC)
    after_cooling = false         # optional metadata
    source = "§6.3, Fig. 60"      # where the numbers come from
    note = "mu0 assumed, see notes"

    [conditions.hot]
    law = "polynomial"
    coefficients = [0.45, -0.02, 0.002]      # c0 [-], c1 [s/m], c2 [s^2/m^2], ...

    [conditions.stribeck]
    law = "stribeck"
    mu_coulomb = 0.40
    mu_static = 0.45
    stribeck_velocity = "0.5 m/s"
    exponent = 2.0                # optional
    viscous = "0.002 s/m"         # optional

    [conditions.measured]
    law = "table"
    speeds = [0.0, 2.0, 4.0, 6.0]            # [m/s], strictly increasing
    mu_values = [0.42, 0.41, 0.40, 0.41]     # alias: mu

    [omitted.250C]                # a condition the source describes without numbers
    reason = "only a figure; no coefficients in the text"

    [provenance]                  # optional, free-form: how the numbers were obtained
    tool = "judderlab identify"   # (written by :func:`write_material`, kept by the loader
    files = ["run3.tdms"]         #  as Material.provenance, never interpreted)

Sliding speeds v are at the mean friction radius [m/s] and gradients in [s/m], as in
the thesis (digest §2). Unknown keys, missing keys, bad units and invalid laws raise
:class:`~judderlab.errors.ModelError` naming the file and the dotted field.

The friction-law text form (command line: ``--law``) is the law name with keyword
arguments, e.g. ``linear(mu0=0.5, slope=-0.003)``, ``polynomial(coefficients=[0.45,
-0.02, 0.002])``, ``stribeck(mu_coulomb=0.4, mu_static=0.45, stribeck_velocity=0.5)``,
``table(speeds=[0, 4, 8], mu_values=[0.45, 0.43, 0.42])``; see :func:`parse_law`.
"""

from __future__ import annotations

import ast
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from os import PathLike, fspath
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

from judderlab.errors import ModelError, UnitError
from judderlab.friction.laws import (
    FrictionLaw,
    LinearFriction,
    PolynomialFriction,
    StribeckFriction,
    TableFriction,
)
from judderlab.tomlfile import read_toml
from judderlab.units import to_si

__all__ = [
    "Condition",
    "Material",
    "load_material",
    "parse_material",
    "shipped_materials",
    "shipped_material_paths",
    "parse_law",
    "law_from_mapping",
    "describe_law",
    "law_to_mapping",
    "material_to_toml",
    "write_material",
    "LAW_NAMES",
]

LAW_NAMES = ("linear", "polynomial", "stribeck", "table")
_CONDITION_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]*")


# --- public data classes -------------------------------------------------------------------
@dataclass(frozen=True)
class Condition:
    """One test condition of a material.

    Attributes
    ----------
    name : str
        e.g. ``"60C"``, ``"after-cooling-250C"``.
    law : FrictionLaw
        mu(v), v the sliding speed at the mean radius [m/s].
    temperature : float or None
        nominal facing temperature of the condition. [degC]
    after_cooling : bool
        measured after a thermal load and a cool-down (digest §6).
    source : str
        where the numbers come from (section, figure).
    note : str
        assumptions and remarks.
    """

    name: str
    law: FrictionLaw
    temperature: float | None = None
    after_cooling: bool = False
    source: str = ""
    note: str = ""


@dataclass(frozen=True)
class Material:
    """A friction material: named conditions, each with a friction law.

    Attributes
    ----------
    name : str
    conditions : tuple of Condition
        in file order.
    omitted : tuple of (str, str)
        (condition name, reason) for conditions the source describes without numbers.
    description, source : str
    notes : tuple of str
    file : str or None
        the file the material was read from.
    provenance : dict
        the file's optional ``[provenance]`` table (source records, engagement counts,
        fit method, intervals; see :func:`write_material`), as read.
    """

    name: str
    conditions: tuple
    omitted: tuple = ()
    description: str = ""
    source: str = ""
    notes: tuple = ()
    file: str | None = None
    provenance: dict = field(default_factory=dict)

    @property
    def condition_names(self) -> list[str]:
        return [c.name for c in self.conditions]

    def condition(self, name: str) -> Condition:
        """The condition called ``name``; ModelError (listing the known ones) if absent."""
        for c in self.conditions:
            if c.name == name:
                return c
        omitted = dict(self.omitted)
        if name in omitted:
            raise ModelError(f"material {self.name!r} has no numbers for condition {name!r}: "
                             f"{omitted[name]}", file=self.file, field=f"omitted.{name}")
        raise ModelError(f"material {self.name!r} has no condition {name!r}; known: "
                         f"{', '.join(self.condition_names) or '(none)'}", file=self.file)

    def law(self, name: str) -> FrictionLaw:
        """The friction law of condition ``name``."""
        return self.condition(name).law


# --- pydantic schema ---------------------------------------------------------------------
def _si(dimension):
    def convert(value):
        if isinstance(value, bool):
            raise ValueError(f"expected a number, got {value!r}")
        try:
            return to_si(value, dimension)
        except UnitError as exc:  # surfaces as a pydantic error with its location
            raise ValueError(exc.message) from None
    return BeforeValidator(convert)


def _si_list(dimension):
    def convert(values):
        if not isinstance(values, (list, tuple)):
            raise ValueError(f"expected a list, got {values!r}")
        out = []
        for i, value in enumerate(values):
            if isinstance(value, bool):
                raise ValueError(f"[{i}]: expected a number, got {value!r}")
            try:
                out.append(to_si(value, dimension))
            except UnitError as exc:
                raise ValueError(f"[{i}]: {exc.message}") from None
        return out
    return BeforeValidator(convert)


_Dimensionless = Annotated[float, _si("dimensionless")]
_Gradient = Annotated[float, _si("friction_gradient")]
_Speed = Annotated[float, _si("linear_velocity")]
_Temperature = Annotated[float, _si("temperature")]


class _Meta(BaseModel):
    model_config = ConfigDict(extra="forbid")
    temperature: _Temperature | None = None
    after_cooling: bool = False
    source: str = ""
    note: str = ""


class _Linear(_Meta):
    law: Literal["linear"]
    mu0: _Dimensionless
    gradient: _Gradient

    @model_validator(mode="before")
    @classmethod
    def _alias(cls, data):
        if isinstance(data, dict) and "slope" in data:
            if "gradient" in data:
                raise ValueError("give either 'gradient' or its alias 'slope', not both")
            data = {("gradient" if k == "slope" else k): v for k, v in data.items()}
        return data

    def build(self):
        return LinearFriction(self.mu0, self.gradient)


class _Polynomial(_Meta):
    law: Literal["polynomial"]
    coefficients: Annotated[list[float], _si_list("dimensionless")] = Field(min_length=1)

    def build(self):
        return PolynomialFriction(tuple(self.coefficients))


class _Stribeck(_Meta):
    law: Literal["stribeck"]
    mu_coulomb: _Dimensionless
    mu_static: _Dimensionless
    stribeck_velocity: _Speed
    exponent: _Dimensionless = 2.0
    viscous: _Gradient = 0.0

    def build(self):
        return StribeckFriction(self.mu_coulomb, self.mu_static, self.stribeck_velocity,
                                self.exponent, self.viscous)


class _Table(_Meta):
    law: Literal["table"]
    speeds: Annotated[list[float], _si_list("linear_velocity")] = Field(min_length=1)
    mu_values: Annotated[list[float], _si_list("dimensionless")] = Field(min_length=1)

    @model_validator(mode="before")
    @classmethod
    def _alias(cls, data):
        if isinstance(data, dict) and "mu" in data:
            if "mu_values" in data:
                raise ValueError("give either 'mu_values' or its alias 'mu', not both")
            data = {("mu_values" if k == "mu" else k): v for k, v in data.items()}
        return data

    def build(self):
        return TableFriction(tuple(self.speeds), tuple(self.mu_values))


_ConditionSpec = Annotated[Union[_Linear, _Polynomial, _Stribeck, _Table], Field(discriminator="law")]


class _Omitted(BaseModel):
    model_config = ConfigDict(extra="forbid")
    reason: str


class _MaterialFile(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1)
    description: str = ""
    source: str = ""
    notes: list[str] = []
    conditions: dict[str, _ConditionSpec]
    omitted: dict[str, _Omitted] = {}
    provenance: dict[str, Any] = {}


# --- loading -----------------------------------------------------------------------------
def _field_of(loc) -> str:
    parts = [str(p) for p in loc]
    # drop pydantic's union-tag element: conditions.60C.linear.mu0 -> conditions.60C.mu0
    if len(parts) >= 3 and parts[0] == "conditions" and parts[2] in LAW_NAMES:
        parts = parts[:2] + parts[3:]
    return ".".join(parts)


def _first_error(exc: ValidationError, file) -> ModelError:
    err = exc.errors()[0]
    loc = err.get("loc", ())
    message = err.get("msg", "invalid value")
    kind = err.get("type", "")
    if kind == "missing":
        key = str(loc[-1]) if loc else ""
        alias = {"gradient": "slope", "mu_values": "mu"}.get(key)
        message = f"required key {key!r} is missing" + (f" (or its alias {alias!r})" if alias else "")
    elif kind == "extra_forbidden":
        message = "unknown key"
    elif kind == "union_tag_invalid" or kind == "union_tag_not_found":
        message = f"expected 'law' to be one of {', '.join(LAW_NAMES)}"
    message = message.removeprefix("Value error, ")
    return ModelError(message, file=file, field=_field_of(loc) or None)


def parse_material(data: dict, *, file: str | PathLike[str] | None = None) -> Material:
    """Build a :class:`Material` from the parsed TOML mapping ``data``.

    Raises
    ------
    ModelError
        for an invalid description (naming ``file`` and the dotted field).
    """
    try:
        spec = _MaterialFile.model_validate(data)
    except ValidationError as exc:
        raise _first_error(exc, file) from None
    conditions = []
    for name, cond in spec.conditions.items():
        _check_condition_name(name, file, "conditions")
        try:
            law = cond.build()
        except ValueError as exc:
            raise ModelError(str(exc), file=file, field=f"conditions.{name}") from None
        conditions.append(Condition(name=name, law=law, temperature=cond.temperature,
                                    after_cooling=cond.after_cooling, source=cond.source,
                                    note=cond.note))
    for name in spec.omitted:
        _check_condition_name(name, file, "omitted")
        if name in spec.conditions:
            raise ModelError("a condition cannot be both given and omitted", file=file,
                             field=f"omitted.{name}")
    if not conditions:
        raise ModelError("a material needs at least one condition with a friction law",
                         file=file, field="conditions")
    return Material(name=spec.name, conditions=tuple(conditions),
                    omitted=tuple((k, v.reason) for k, v in spec.omitted.items()),
                    description=spec.description, source=spec.source,
                    notes=tuple(spec.notes), file=None if file is None else fspath(file),
                    provenance=dict(spec.provenance))


def _check_condition_name(name, file, table):
    if not _CONDITION_NAME.fullmatch(name):
        raise ModelError("condition names may hold letters, digits, '-', '_' and '.'",
                         file=file, field=f"{table}.{name}")


def load_material(path: str | PathLike[str]) -> Material:
    """Read and validate a material TOML file.

    Raises
    ------
    InputFileError
        if the file cannot be read.
    ModelError
        for invalid TOML or an invalid material description.
    """
    path = Path(path)
    return parse_material(read_toml(path, "material"), file=path)


def shipped_material_paths() -> list[Path]:
    """Paths of the material files shipped with judderlab (``friction/data/*.toml``)."""
    root = resources.files("judderlab.friction") / "data"
    return sorted(Path(str(p)) for p in root.iterdir() if p.name.endswith(".toml"))


def shipped_materials() -> list[Material]:
    """The materials shipped with judderlab: the thesis's F6, F8 and F9 (digest §7)."""
    return [load_material(p) for p in shipped_material_paths()]


# --- law text form -----------------------------------------------------------------------
_POSITIONAL = {
    "linear": ("mu0", "gradient"),
    "polynomial": ("coefficients",),
    "stribeck": ("mu_coulomb", "mu_static", "stribeck_velocity", "exponent", "viscous"),
    "table": ("speeds", "mu_values"),
}
_SPECS = {"linear": _Linear, "polynomial": _Polynomial, "stribeck": _Stribeck, "table": _Table}


def law_from_mapping(mapping: dict, *, file=None, field: str | None = None) -> FrictionLaw:
    """A friction law from ``{"law": "linear", "mu0": 0.5, "gradient": -0.003}``.

    Keys equal the law's keyword arguments (aliases: ``slope`` for ``gradient``, ``mu``
    for ``mu_values``); values are numbers (SI) or unit strings.
    """
    data = dict(mapping)
    name = data.get("law")
    if name not in _SPECS:
        raise ModelError(f"expected 'law' to be one of {', '.join(LAW_NAMES)}, got {name!r}",
                         file=file, field=field)
    try:
        spec = _SPECS[name].model_validate(data)
        return spec.build()
    except ValidationError as exc:
        err = _first_error(exc, file)
        where = ".".join(p for p in (field, err.field) if p)
        raise ModelError(err.message, file=file, field=where or None) from None
    except ValueError as exc:
        raise ModelError(str(exc), file=file, field=field) from None


def parse_law(text: str) -> FrictionLaw:
    """A friction law from its text form, e.g. ``"linear(mu0=0.5, slope=-0.003)"``.

    Arguments are Python literals (numbers, strings with units such as ``"-0.003 s/m"``,
    lists); positional arguments follow the law's parameter order.

    Raises
    ------
    ModelError
        for anything that is not a known law with valid arguments.
    """
    where = "--law"
    try:
        node = ast.parse(text.strip(), mode="eval").body
    except SyntaxError:
        raise ModelError(f"cannot read the friction law {text!r}; expected e.g. "
                         "'linear(mu0=0.5, slope=-0.003)'", field=where) from None
    if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)):
        raise ModelError(f"expected a law such as 'linear(mu0=0.5, slope=-0.003)', got {text!r}",
                         field=where)
    name = node.func.id.lower()
    if name in _DYNAMIC_POSITIONAL:
        return _parse_dynamic_law(text, name, node, where)
    if name not in _POSITIONAL:
        raise ModelError(f"unknown friction law {node.func.id!r}; known: {', '.join((*LAW_NAMES, *_DYNAMIC_POSITIONAL))}",
                         field=where)
    if len(node.args) > len(_POSITIONAL[name]):
        raise ModelError(f"{name}() takes at most {len(_POSITIONAL[name])} positional arguments",
                         field=where)
    mapping: dict[str, Any] = {"law": name}
    def literal(arg):
        try:
            return ast.literal_eval(arg)
        except (ValueError, SyntaxError, TypeError):
            raise ModelError(f"cannot read the arguments of {text!r}: they must be numbers, "
                             "quoted unit strings such as \"-0.003 s/m\", or lists of them",
                             field=where) from None

    for key, arg in zip(_POSITIONAL[name], node.args):
        mapping[key] = literal(arg)
    for kw in node.keywords:
        if kw.arg is None:
            raise ModelError(f"'**' is not allowed in {text!r}", field=where)
        if kw.arg in mapping:
            raise ModelError(f"argument {kw.arg!r} given twice in {text!r}", field=where)
        mapping[kw.arg] = literal(kw.value)
    law = law_from_mapping(mapping, field=where)
    at_rest = float(law.mu(0.0))
    if not at_rest > 0:  # nan fails too
        raise ModelError(f"{text!r} gives mu(0 m/s) = {at_rest:g}; a friction coefficient must stay > 0",
                         field=where)
    return law


# dynamic laws (LuGre, Dahl) in the --law text form; the keys and units of a model file's
# friction table (docs/model-format.md), read by the model file's own schema
_DYNAMIC_POSITIONAL = {
    "lugre": ("sigma0", "sigma1", "sigma2", "coulomb", "static", "stribeck_velocity"),
    "dahl": ("stiffness", "coulomb", "exponent"),
}


def _parse_dynamic_law(text, name, node, where):
    """``lugre(sigma0=1e5, sigma1="316 s/m", coulomb=1.0, static=1.5, stribeck_velocity="1 mm/s")``
    or ``dahl(stiffness=500, coulomb=0.35)``: a LuGre or Dahl law in friction-coefficient
    form (thesis Eqs. 3.11, 3.9), as in a model file's ``friction = { law = "lugre", ... }``."""
    from pydantic import ValidationError

    from judderlab.drivetrain import modelfile

    keys = _DYNAMIC_POSITIONAL[name]
    if len(node.args) > len(keys):
        raise ModelError(f"{name}() takes at most {len(keys)} positional arguments", field=where)
    mapping: dict[str, Any] = {"law": name}
    try:
        for key, arg in zip(keys, node.args):
            mapping[key] = ast.literal_eval(arg)
        for kw in node.keywords:
            if kw.arg is None or kw.arg in mapping:
                raise ModelError(f"argument {kw.arg!r} given twice or '**' in {text!r}", field=where)
            mapping[kw.arg] = ast.literal_eval(kw.value)
    except (ValueError, SyntaxError, TypeError):
        raise ModelError(f"cannot read the arguments of {text!r}: they must be numbers or quoted unit strings",
                         field=where) from None
    spec = modelfile._LuGreLaw if name == "lugre" else modelfile._DahlLaw
    try:
        return spec.model_validate(mapping).build()
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err.get("loc", ()))
        raise ModelError(f"{name}(): {loc}: {err.get('msg', 'invalid')}", field=where) from None
    except (ValueError, ModelError) as exc:
        raise ModelError(f"{name}(): {exc}", field=where) from None


def describe_law(law: FrictionLaw) -> str:
    """Short text of a law, in the form :func:`parse_law` reads."""
    if isinstance(law, LinearFriction):
        return f"linear(mu0={_num(law.mu0)}, gradient={_num(law.gradient)})"
    if isinstance(law, PolynomialFriction):
        return f"polynomial(coefficients=[{', '.join(_num(c) for c in law.coefficients)}])"
    if isinstance(law, StribeckFriction):
        return (f"stribeck(mu_coulomb={_num(law.mu_coulomb)}, mu_static={_num(law.mu_static)}, "
                f"stribeck_velocity={_num(law.stribeck_velocity)}, exponent={_num(law.exponent)}, "
                f"viscous={_num(law.viscous)})")
    if isinstance(law, TableFriction):
        return (f"table(speeds=[{', '.join(_num(v) for v in law.speeds)}], "
                f"mu_values=[{', '.join(_num(v) for v in law.mu_values)}])")
    return repr(law)


def _num(x: float) -> str:
    return f"{x:.6g}" if math.isfinite(x) else repr(x)


# --- writing -----------------------------------------------------------------------------
def law_to_mapping(law: FrictionLaw) -> dict:
    """The file keys of a law (inverse of :func:`law_from_mapping`); numbers in SI."""
    if isinstance(law, LinearFriction):
        return {"law": "linear", "mu0": float(law.mu0), "gradient": float(law.gradient)}
    if isinstance(law, PolynomialFriction):
        return {"law": "polynomial", "coefficients": [float(c) for c in law.coefficients]}
    if isinstance(law, StribeckFriction):
        return {"law": "stribeck", "mu_coulomb": float(law.mu_coulomb), "mu_static": float(law.mu_static),
                "stribeck_velocity": float(law.stribeck_velocity), "exponent": float(law.exponent),
                "viscous": float(law.viscous)}
    if isinstance(law, TableFriction):
        return {"law": "table", "speeds": [float(v) for v in law.speeds],
                "mu_values": [float(m) for m in law.mu_values]}
    raise ModelError(f"cannot write a {type(law).__name__} to a material file; known laws: "
                     f"{', '.join(LAW_NAMES)}")


_BARE_KEY = re.compile(r"[A-Za-z0-9_\-]+")


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else _toml_str(key)


def _toml_str(text: str) -> str:
    out = []
    for ch in str(text):
        if ch in "\\\"":
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float) or (hasattr(value, "dtype") and hasattr(value, "item")):
        value = float(value)
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)  # shortest exact decimal: an exact round trip
    if isinstance(value, str):
        return _toml_str(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value if v is not None) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(str(k))} = {_toml_value(v)}" for k, v in value.items()
                               if v is not None) + "}"
    raise ModelError(f"cannot write a {type(value).__name__} value to TOML: {value!r}")


def _toml_table(lines: list, prefix: str, table: dict) -> None:
    """Scalars and lists of ``table`` under ``[prefix]``, then its sub-tables."""
    simple = {k: v for k, v in table.items() if v is not None and not isinstance(v, dict)}
    nested = {k: v for k, v in table.items() if isinstance(v, dict)}
    if simple or not nested:
        lines.append(f"[{prefix}]")
        lines.extend(f"{_toml_key(str(k))} = {_toml_value(v)}" for k, v in simple.items())
        lines.append("")
    for k, v in nested.items():
        _toml_table(lines, f"{prefix}.{_toml_key(str(k))}", v)


def material_to_toml(material: Material, provenance: dict | None = None, *, header: str = "") -> str:
    """The text of a material file that :func:`load_material` reads back to the same laws.

    Parameters
    ----------
    material : Material
    provenance : dict, optional
        written as the ``[provenance]`` table (nested dicts become sub-tables; None
        values are left out, TOML having no null); default ``material.provenance``.
    header : str
        comment lines put at the top (each prefixed with ``# ``).
    """
    provenance = dict(material.provenance if provenance is None else provenance)
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    if lines:
        lines.append("")
    lines.append(f"name = {_toml_str(material.name)}")
    for key in ("description", "source"):
        if getattr(material, key):
            lines.append(f"{key} = {_toml_str(getattr(material, key))}")
    if material.notes:
        lines.append("notes = [")
        lines.extend(f"    {_toml_str(n)}," for n in material.notes)
        lines.append("]")
    lines.append("")
    for cond in material.conditions:
        _check_condition_name(cond.name, None, "conditions")
        table = law_to_mapping(cond.law)
        if cond.temperature is not None:
            table["temperature"] = float(cond.temperature)
        if cond.after_cooling:
            table["after_cooling"] = True
        if cond.source:
            table["source"] = cond.source
        if cond.note:
            table["note"] = cond.note
        _toml_table(lines, f"conditions.{_toml_key(cond.name)}", table)
    for name, reason in material.omitted:
        _toml_table(lines, f"omitted.{_toml_key(name)}", {"reason": reason})
    if provenance:
        _toml_table(lines, "provenance", provenance)
    text = "\n".join(lines).rstrip() + "\n"
    parse_material(tomllib.loads(text))  # never write a file the loader would refuse
    return text


def write_material(path: str | PathLike[str], material: Material, provenance: dict | None = None, *,
                   overwrite: bool = False, header: str = "") -> Path:
    """Write ``material`` as a TOML material file (atomic; see :func:`material_to_toml`).

    Numbers are written in SI with the shortest exact decimal, so :func:`load_material`
    gives back the same laws bit for bit.

    Raises
    ------
    FileExistsError
        ``path`` exists and ``overwrite`` is False.
    """
    from judderlab.atomic import write_text_atomic

    path = Path(path)
    text = material_to_toml(material, provenance, header=header)
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path} exists; pass overwrite=True to replace it")
    return write_text_atomic(path, text)
