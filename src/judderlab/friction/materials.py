"""Friction materials: a facing's friction law mu(v) per named test condition.

A *material* is a friction facing (lining) characterised on a wear dynamometer at a few
conditions (temperatures, and "after cooling" from a thermal load, thesis §5.3); each
*condition* holds one registered friction law (:mod:`judderlab.friction.registry`; static
laws of :mod:`judderlab.friction.laws` and the dynamic LuGre and Dahl laws). Materials are
data: TOML files, validated with pydantic, whose law keys are the registry's one schema,
the same as a model file's ``friction`` table. The thesis materials F6,
F8 and F9 ship in ``friction/data/``; :func:`load_material` finds them by name ("F8").

File format (every key but ``name`` and ``conditions`` is optional)::

    name = "F9"
    description = "commercial organic facing (name kept confidential in the source)"
    source = "Gregori (2010), MSc thesis, FEI, ch. 6"
    notes = ["free text", "..."]

    [conditions.60C]              # the condition name: letters, digits, '-', '_', '.'
    law = "linear"                # any registered law: linear | polynomial | stribeck | table | lugre | dahl
    mu0 = 0.43                    # [-]
    gradient = "-0.0008 s/m"      # a number is SI (s/m); alias: slope
    temperature = "60 degC"       # optional metadata (number: degC)
    after_cooling = false         # optional metadata
    source = "§6.3, Fig. 60"      # where the numbers come from
    note = "mu0 assumed, see notes"

    [conditions.hot]
    law = "polynomial"
    coefficients = [0.45, "-0.02 s/m", 0.002]  # c0 [-], c1 [s/m] (numbers or unit strings),
                                               # then plain numbers in SI: c2 [s^2/m^2], ...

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
the thesis (Eq. 4.1, §5.3). Unknown keys, missing keys, bad units and invalid laws raise
:class:`~judderlab.errors.ModelError` naming the file and the dotted field.

The friction-law text form (command line: ``--law``) is the law name with keyword
arguments, e.g. ``linear(mu0=0.5, gradient=-0.003)`` (alias ``slope``), ``polynomial(coefficients=[0.45,
-0.02, 0.002])``, ``stribeck(mu_coulomb=0.4, mu_static=0.45, stribeck_velocity=0.5)``,
``table(speeds=[0, 4, 8], mu_values=[0.45, 0.43, 0.42])``; see :func:`parse_law` (from
the registry, re-exported here with :func:`law_from_mapping`, :func:`describe_law` and
:func:`law_to_mapping`).
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from os import PathLike, fspath
from pathlib import Path
from typing import Annotated, Any, Union

from judderlab.errors import ModelError, UnitError
from judderlab.friction.laws import FrictionLaw
from judderlab.friction.registry import (  # the law text form and mappings live in the registry
    describe_law,
    law_from_mapping,
    law_model,
    law_names,
    law_spec,
    law_to_mapping,
    parse_law,
)
from judderlab.tomlfile import read_toml
from judderlab.units import to_si

__all__ = [
    "Condition",
    "Material",
    "load_material",
    "parse_material",
    "shipped_materials",
    "shipped_material_file",
    "shipped_material_paths",
    "shipped_material_names",
    "parse_law",
    "law_from_mapping",
    "describe_law",
    "law_to_mapping",
    "material_to_toml",
    "write_material",
    "LAW_NAMES",
]

_CONDITION_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]*")


def __getattr__(name):
    if name == "LAW_NAMES":  # the registered laws, at the time of asking
        return law_names()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
        measured after a thermal load and a cool-down (thesis §5.3).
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
# A condition is a law's keys (the registry's one schema, judderlab.friction.registry.law_model,
# the model file's too) plus the condition's metadata below. The models are built on first
# use (pydantic's import and the models' build are about 0.2 s of a command's start): a
# file of the common form is read by :func:`_plain_file` without them (the same values),
# any other goes through pydantic, which words the error.
def _temperature(value):
    if isinstance(value, bool):
        raise ValueError(f"expected a number, got {value!r}")
    try:
        return to_si(value, "temperature")
    except UnitError as exc:  # surfaces as a pydantic error with its location
        raise ValueError(exc.message) from None


_SCHEMA: dict = {}


def _schema():
    """(_Meta, _Omitted): the pydantic models of a condition's metadata and an omitted
    condition, built once."""
    if not _SCHEMA:
        from pydantic import BaseModel, BeforeValidator, ConfigDict

        class _Meta(BaseModel):  # the defaults are _META_DEFAULTS, which _plain_file gives too
            model_config = ConfigDict(extra="forbid")
            temperature: Annotated[float, BeforeValidator(_temperature)] | None = _META_DEFAULTS["temperature"]
            after_cooling: bool = _META_DEFAULTS["after_cooling"]
            source: str = _META_DEFAULTS["source"]
            note: str = _META_DEFAULTS["note"]

        class _Omitted(BaseModel):
            model_config = ConfigDict(extra="forbid")
            reason: str

        _SCHEMA.update(meta=_Meta, omitted=_Omitted)
    return _SCHEMA["meta"], _SCHEMA["omitted"]


_FILE_MODELS: dict = {}


def _material_file_model():
    """The pydantic model of a material file for the laws registered now (cached)."""
    from pydantic import BaseModel, ConfigDict, Field

    _Meta, _Omitted = _schema()  # noqa: N806
    names = law_names()
    key = tuple((n, law_model(n, _Meta)) for n in names)
    model = _FILE_MODELS.get(key)
    if model is None:
        conditions = Annotated[Union[tuple(m for _, m in key)], Field(discriminator="law")]

        class _MaterialFile(BaseModel):
            model_config = ConfigDict(extra="forbid")
            name: str = Field(min_length=1)
            description: str = ""
            source: str = ""
            notes: list[str] = []
            conditions: dict[str, conditions]
            omitted: dict[str, _Omitted] = {}
            provenance: dict[str, Any] = {}

        model = _FILE_MODELS[key] = _MaterialFile
    return model


class _Plain:
    """Attributes as the pydantic models give them (see :func:`_plain_file`)."""

    def __init__(self, **fields):
        self.__dict__.update(fields)


_FILE_KEYS = {"name", "description", "source", "notes", "conditions", "omitted", "provenance"}
_META_DEFAULTS = {"temperature": None, "after_cooling": False, "source": "", "note": ""}


def _plain_file(data):
    """The validated file of :func:`_material_file_model` without pydantic, for a file of
    the plain form (every value of the type its key takes, no alias given twice, no
    table law's one-per-entry check), else None (pydantic then reads it and words any
    error). The values are those pydantic gives: the same converters (the registry's,
    :func:`_temperature`), each result taken only when it is a float as pydantic's
    ``float`` would keep it, the same defaults."""
    from judderlab.friction.registry import REQUIRED, _converter

    if type(data) is not dict or not data.keys() <= _FILE_KEYS:
        return None
    name = data.get("name")
    notes = data.get("notes", [])
    conditions = data.get("conditions")
    omitted = data.get("omitted", {})
    provenance = data.get("provenance", {})
    text = [name, data.get("description", ""), data.get("source", "")]
    if not (all(type(x) is str for x in text) and name and type(notes) is list and all(type(x) is str for x in notes)
            and type(conditions) is dict and type(omitted) is dict and type(provenance) is dict
            and all(type(k) is str for d in (conditions, omitted, provenance) for k in d)):
        return None
    names = law_names()
    conds = {}
    try:
        for cname, c in conditions.items():
            if type(c) is not dict or type(c.get("law")) is not str or c["law"] not in names:
                return None
            spec = law_spec(c["law"])
            if any(p.same_length_as for p in spec.params):
                return None
            aliases = {a: p.name for p in spec.params for a in p.aliases}
            if any(a in c and target in c for a, target in aliases.items()):
                return None
            c = {aliases.get(k, k): v for k, v in c.items()}
            keys = {p.name for p in spec.params}
            if not set(c) <= keys | _META_DEFAULTS.keys() | {"law"}:
                return None
            values = {}
            for p in spec.params:
                if p.name in c:
                    v = _converter(p)(c[p.name])
                    if not (all(type(x) is float for x in v) if p.sequence else type(v) is float):
                        return None
                    values[p.name] = tuple(v) if p.sequence else v
                elif p.default is REQUIRED or p.sequence:
                    return None
                else:
                    values[p.name] = p.default
            meta = dict(_META_DEFAULTS)
            for k in _META_DEFAULTS:
                if k in c:
                    meta[k] = c[k]
            if "temperature" in c:
                meta["temperature"] = _temperature(c["temperature"])
                if type(meta["temperature"]) is not float:
                    return None
            if not (type(meta["after_cooling"]) is bool and type(meta["source"]) is str
                    and type(meta["note"]) is str):
                return None
            conds[cname] = _Plain(build=_builder(spec, values), **meta)
    except Exception:  # a converter's error: pydantic words it
        return None
    omits = {}
    for oname, o in omitted.items():
        if type(o) is not dict or set(o) != {"reason"} or type(o["reason"]) is not str:
            return None
        omits[oname] = _Plain(reason=o["reason"])
    return _Plain(name=name, description=text[1], source=text[2], notes=list(notes), conditions=conds,
                  omitted=omits, provenance=dict(provenance))


def _builder(spec, values):
    """The law of a condition's converted keys, as the registry's model's ``build()``."""
    def build():
        try:
            return spec.cls(**values)
        except ModelError as exc:  # the dynamic laws' own checks
            raise ValueError(exc.message) from None

    return build


# --- loading -----------------------------------------------------------------------------
def _field_of(loc) -> str:
    parts = [str(p) for p in loc]
    # drop pydantic's union-tag element: conditions.60C.linear.mu0 -> conditions.60C.mu0
    if len(parts) >= 3 and parts[0] == "conditions" and parts[2] in law_names():
        parts = parts[:2] + parts[3:]
    return ".".join(parts)


def _first_error(exc: ValidationError, file) -> ModelError:
    # an unknown key is usually the cause of a "missing" one (a typo): report it first
    err = sorted(exc.errors(), key=lambda e: e.get("type") != "extra_forbidden")[0]
    loc = err.get("loc", ())
    message = err.get("msg", "invalid value")
    kind = err.get("type", "")
    field = _field_of(loc)
    law = _condition_law(loc)
    if kind == "missing":
        key = str(loc[-1]) if loc else ""
        param = next((p for p in law.params if p.name == key), None) if law else None
        alias = f" (or its alias {param.aliases[0]!r})" if param is not None and param.aliases else ""
        message = f"required key {key!r} is missing{alias}"
    elif kind == "extra_forbidden":
        message = "unknown key"
        if law is not None:
            message += f" {str(loc[-1])!r}; expected one of: {', '.join(law.keys())}, or temperature, " \
                       "after_cooling, source, note"
    elif kind == "union_tag_invalid" or kind == "union_tag_not_found":
        message = f"expected 'law' to be one of {', '.join(law_names())}"
    elif kind == "invalid" and (err.get("ctx") or {}).get("bound") and law is not None:
        # a value out of a law's bounds is reported on the condition, as the law's own checks
        key = str(loc[-1])
        message = f"{law.name}.{key} {err['ctx']['bound']}"
        field = field.rsplit(".", 1)[0]
    message = message.removeprefix("Value error, ")
    return ModelError(message, file=file, field=field or None)


def _condition_law(loc):
    """The LawSpec of a condition's error location (conditions.<name>.<law>...), or None."""
    parts = [str(p) for p in loc]
    if len(parts) >= 3 and parts[0] == "conditions" and parts[2] in law_names():
        return law_spec(parts[2])
    return None


def parse_material(data: dict, *, file: str | PathLike[str] | None = None) -> Material:
    """Build a :class:`Material` from the parsed TOML mapping ``data``.

    Raises
    ------
    ModelError
        for an invalid description (naming ``file`` and the dotted field).
    """
    spec = _plain_file(data)
    if spec is None:
        from pydantic import ValidationError

        try:
            spec = _material_file_model().model_validate(data)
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
    material = Material(name=spec.name, conditions=tuple(conditions),
                        omitted=tuple((k, v.reason) for k, v in spec.omitted.items()),
                        description=spec.description, source=spec.source,
                        notes=tuple(spec.notes), file=None if file is None else fspath(file),
                        provenance=dict(spec.provenance))
    from judderlab.plausibility import check_material

    check_material(material, file=file)  # possible but implausible for a facing: a warning each
    return material


def _check_condition_name(name, file, table):
    if not _CONDITION_NAME.fullmatch(name):
        raise ModelError("condition names may hold letters, digits, '-', '_' and '.'",
                         file=file, field=f"{table}.{name}")


def load_material(name_or_path: str | PathLike[str]) -> Material:
    """A shipped material by name, or a material TOML file by path, read and validated.

    Parameters
    ----------
    name_or_path : str or path
        a shipped material's name as in :func:`shipped_material_names` (``"F8"``), its
        file's stem (``"gregori2010_F8"``), or the path of a material file. A name
        (str or path) without a path separator or ``.toml`` suffix is looked up among the
        shipped materials first.

    Raises
    ------
    InputFileError
        if the file cannot be read (for a name that is no shipped material and no file:
        the message lists the shipped names).
    ModelError
        for invalid TOML or an invalid material description.
    """
    text = fspath(name_or_path)
    if _could_be_a_name(text):
        found = shipped_material_file(text)
        if found is not None:
            return load_material(found)
        if not Path(text).exists():
            from judderlab.errors import InputFileError

            raise InputFileError(f"no shipped material called {text!r} and no such file; shipped: "
                                 f"{', '.join(shipped_material_names())}", file=text)
    path = Path(name_or_path)
    return parse_material(read_toml(path, "material"), file=path)


def _could_be_a_name(text) -> bool:
    """``text`` is written like a material's name, not a path: no separator, no ``.toml``."""
    return isinstance(text, str) and bool(text) and not any(c in text for c in "/\\") \
        and not text.lower().endswith(".toml")


def shipped_material_file(name: str) -> Path | None:
    """The file of the shipped material called ``name`` (``"F8"``, ``"gregori2010_F8"``, any
    case), or None when ``name`` is a path or no shipped material's name. A file of that
    name in the working folder is not looked at here: :func:`load_material` looks up names
    first, the command line files first."""
    if not _could_be_a_name(name):
        return None
    shipped = _shipped_by_name()
    return shipped.get(name) or shipped.get(name.lower())


def _shipped_by_name() -> dict:
    """{name: path} of the shipped materials: the file stem, the stem's last part after
    '_' (``F8``) and the lower-case forms of both."""
    out: dict = {}
    for p in shipped_material_paths():
        for key in (p.stem, p.stem.rsplit("_", 1)[-1]):
            out.setdefault(key, p)
            out.setdefault(key.lower(), p)
    return out


def shipped_material_names() -> list[str]:
    """Short names of the shipped materials (``["F6", "F8", "F9"]``), for :func:`load_material`."""
    return [p.stem.rsplit("_", 1)[-1] for p in shipped_material_paths()]


def shipped_material_paths() -> list[Path]:
    """Paths of the material files shipped with judderlab (``friction/data/*.toml``)."""
    root = resources.files("judderlab.friction") / "data"
    return sorted(Path(str(p)) for p in root.iterdir() if p.name.endswith(".toml"))


def shipped_materials() -> list[Material]:
    """The materials shipped with judderlab: the thesis's F6, F8 and F9 (thesis ch. 6)."""
    return [load_material(p) for p in shipped_material_paths()]


# --- writing -----------------------------------------------------------------------------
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
        comment lines put at the top (each prefixed with ``#`` and a space).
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
    judderlab.errors.OutputExistsError
        (a FileExistsError) ``path`` exists and ``overwrite`` is False.
    """
    from judderlab.atomic import write_text_atomic
    from judderlab.errors import OutputExistsError

    path = Path(path)
    text = material_to_toml(material, provenance, header=header)
    if path.exists() and not overwrite:
        raise OutputExistsError("exists; pass overwrite=True to replace it", file=path)
    return write_text_atomic(path, text)
