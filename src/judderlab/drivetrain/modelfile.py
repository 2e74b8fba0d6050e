"""Model files: a drivetrain network, its inputs and its run length, in TOML.

The format is described in ``docs/model-format.md``; in short::

    [model]
    name = "wear-dyno"
    [simulation]
    t_end = "5 s"
    output_interval = "1 ms"
    [components.flywheel]
    type = "inertia"
    J = "2.0 kg*m^2"
    ...

Every quantity is a plain number (already SI) or a unit string converted with
:func:`judderlab.units.to_si` in the dimension of the field it fills. A signal (normal
force, torque, speed) is a number or a table ``{type = "ramp", ...}``; a friction law is a
number (Coulomb) or a table ``{law = "linear", ...}``. The file is validated by pydantic
models (unknown keys are errors, components are a discriminated union on ``type``), then
by :class:`~judderlab.drivetrain.network.Network` and its compilation, so that every
problem surfaces here, as a :class:`~judderlab.errors.ModelError` naming the file and
the dotted field, before anything is simulated.
"""

import functools
import tomllib
from dataclasses import dataclass
from os import PathLike, fspath
from pathlib import Path
from typing import Annotated, Any, Callable, Literal, Union

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    PlainValidator,
    StrictInt,
    StrictStr,
    StringConstraints,
    Tag,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from judderlab.drivetrain import components as cp
from judderlab.drivetrain import signals as sg
from judderlab.drivetrain.network import Network, compile_network
from judderlab.errors import ModelError, UnitError
from judderlab.friction import laws
from judderlab.units import DIMENSIONS, to_si

__all__ = ["Model", "load_model", "parse_model"]


@dataclass(frozen=True)
class Model:
    """A validated model file.

    Attributes
    ----------
    network : Network
        the drivetrain network.
    t_end : float
        end time of the simulation. [s]
    output_interval : float
        spacing of the output time series. [s]
    source_path : Path or None
        the file the model was read from.
    name, description : str
        from the ``[model]`` table; the name defaults to the file's stem.
    """

    network: Network
    t_end: float
    output_interval: float
    source_path: Path | None
    name: str
    description: str


def load_model(path: str | PathLike[str]) -> Model:
    """Read and validate a TOML model file.

    Raises
    ------
    ModelError
        naming the file (and the dotted field, where there is one) for a missing or
        unreadable file, a TOML syntax error (with its line), and every invalid entry.
    """
    from judderlab.errors import InputFileError
    from judderlab.inputfile import read_input_bytes

    try:
        raw = read_input_bytes(path, "model", kind="toml")  # regular files only, size-bounded
    except InputFileError as exc:
        raise ModelError("model file not found" if exc.message.startswith("no such") else exc.message,
                         file=path) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ModelError("not a UTF-8 text file", file=path) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"invalid TOML: {exc}", file=path) from None
    except RecursionError:
        raise ModelError("invalid TOML: nested too deeply", file=path) from None
    from judderlab.tomlfile import check_toml_integers

    check_toml_integers(data, path)
    try:
        return parse_model(data, file=path)
    except RecursionError:
        raise ModelError("nested too deeply (signals within signals)", file=path) from None


def parse_model(data: dict, file: str | PathLike[str] | None = None) -> Model:
    """Validate the parsed contents of a model file (a dict as :mod:`tomllib` returns).

    ``file`` is only used in error messages and as :attr:`Model.source_path`.
    """
    try:
        spec = _ModelFile.model_validate(data)
    except ValidationError as exc:
        raise _model_error(exc, file) from None
    try:
        network = Network(tuple(item.build(name) for name, item in spec.components.items()))
        compile_network(network)  # gear loops and over-constrained clusters surface here
    except ModelError as exc:
        field = "components" if exc.field is None else f"components.{exc.field}"
        raise type(exc)(exc.message, file=file, field=field) from exc
    from judderlab.plausibility import check_network

    check_network(network, file=file)  # possible but implausible for a clutch: a warning each, not an error
    source = None if file is None else Path(fspath(file))
    return Model(network=network, t_end=spec.simulation.t_end,
                 output_interval=spec.simulation.output_interval, source_path=source,
                 name=spec.model.name or (source.stem if source else "model"),
                 description=spec.model.description)


# --- quantities ---------------------------------------------------------------------------

def _invalid(message: str) -> PydanticCustomError:
    return PydanticCustomError("invalid", "{message}", {"message": message})


def _quantity(dimension: str, *, gt: float | None = None, ge: float | None = None,
              nonzero: bool = False):
    """A float field read with :func:`to_si` in ``dimension``, with optional bounds."""
    spec = DIMENSIONS[dimension]
    unit = "" if dimension == "dimensionless" else f" {spec.unit}"
    label = ("an " if spec.label[0] in "aeiou" else "a ") + spec.label

    def convert(value: Any) -> float:
        try:
            number = to_si(value, dimension)
        except UnitError as exc:
            raise _invalid(exc.message) from None
        if gt is not None and not number > gt:
            raise _invalid(f"expected {label} > {gt:g}{unit}, got {value!r}")
        if ge is not None and not number >= ge:
            raise _invalid(f"expected {label} >= {ge:g}{unit}, got {value!r}")
        if nonzero and number == 0:
            raise _invalid(f"expected a non-zero {spec.label}, got {value!r}")
        return number

    return Annotated[float, BeforeValidator(convert)]


_Dimensionless = _quantity("dimensionless")
_Time = _quantity("time")
_Angle = _quantity("angle")
_Speed = _quantity("angular_velocity")
_Gradient = _quantity("friction_gradient")
_NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_-]*$"
_Name = Annotated[StrictStr, StringConstraints(pattern=_NAME_PATTERN)]


def _strictly_increasing(values: list[float], what: str) -> list[float]:
    if any(b <= a for a, b in zip(values, values[1:])):
        raise _invalid(f"{what} must be strictly increasing, got {values!r}")
    return values


def _same_length(values: list, info: ValidationInfo, other: str) -> list:
    reference = info.data.get(other)
    if reference is not None and len(values) != len(reference):
        raise _invalid(f"expected {len(reference)} entries, one per entry of {other}, "
                       f"got {len(values)}")
    return values


class _Spec(BaseModel):
    """Base of every table in a model file: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True)


# --- tagged unions ----------------------------------------------------------------------------
# Each member of a union is tagged "<key>=<value>" (e.g. "type=ramp"); a plain number is
# tagged "=number". The tags appear in pydantic's error locations and are dropped again
# when the dotted field is written (see _field_name).

_TAGS: dict[str, type[_Spec] | None] = {}


def _tagged(key: str, kind: str, members: dict[str, type[_Spec]], *, build: bool,
            number: Callable[[float], Any] | None = None, number_type: Any = None):
    """A union of ``members`` chosen by the ``key`` entry of a table.

    With ``build``, a member validates to ``member.build()`` (a judderlab signal or law);
    otherwise it stays a spec (components, which need their name to build). If ``number``
    is given, a plain number or unit string (read as ``number_type``) is accepted too and
    validates to ``number(x)``.
    """
    choices = []
    for value, cls in members.items():
        tag = f"{key}={value}"
        _TAGS[tag] = cls
        extra = (AfterValidator(cls.build),) if build else ()
        choices.append(Annotated[cls, *extra, Tag(tag)])  # the tag must be outermost
    if number is not None:
        _TAGS["=number"] = None
        choices.append(Annotated[number_type, AfterValidator(number), Tag("=number")])

    def discriminate(value: Any) -> str | None:
        if isinstance(value, dict):
            return f"{key}={value[key]}" if isinstance(value.get(key), str) else None
        return "=number" if number is not None else None

    expected = ", ".join(members)
    shape = f"a table with {key} = one of: {expected}"
    if number is not None:
        shape = f"a number, a unit string or {shape}"
    return Annotated[Union[tuple(choices)], Discriminator(
        discriminate, custom_error_type="tag", custom_error_message=f"expected {shape}",
        custom_error_context={"kind": kind, "key": key, "expected": expected, "shape": shape})]


# --- signals ----------------------------------------------------------------------------------

MAX_TABLE_POINTS = 100_000
"""Most points of a table signal in a model file (a 1e6-point table ran for minutes)."""


@functools.cache
def _signal(dimension: str):
    """The field type of a signal of ``dimension``; it validates to a judderlab signal."""
    Value = _quantity(dimension)  # noqa: N806 (a type)

    class Constant(_Spec):
        type: Literal["constant"]
        value: Value

        def build(self):
            return sg.Constant(self.value)

    class Step(_Spec):
        type: Literal["step"]
        height: Value
        offset: Value = 0.0
        start: _Time = 0.0

        def build(self):
            return sg.Step(self.height, self.offset, self.start)

    class Ramp(_Spec):
        type: Literal["ramp"]
        height: Value
        duration: _quantity("time", gt=0)
        offset: Value = 0.0
        start: _Time = 0.0

        def build(self):
            return sg.Ramp(self.height, self.duration, self.offset, self.start)

    class Sine(_Spec):
        type: Literal["sine"]
        amplitude: Value
        frequency: _quantity("frequency", ge=0)
        phase: _Angle = 0.0
        offset: Value = 0.0
        start: _Time = 0.0

        def build(self):
            return sg.Sine(self.amplitude, self.frequency, self.phase, self.offset, self.start)

    class Table(_Spec):
        type: Literal["table"]
        times: Annotated[list[_Time], Field(min_length=1, max_length=MAX_TABLE_POINTS)]
        values: Annotated[list[Value], Field(max_length=MAX_TABLE_POINTS)]

        @field_validator("times")
        @classmethod
        def _increasing(cls, times):
            return _strictly_increasing(times, "times")

        @field_validator("values")
        @classmethod
        def _one_per_time(cls, values, info: ValidationInfo):
            return _same_length(values, info, "times")

        def build(self):
            return sg.Table(tuple(self.times), tuple(self.values))

    class Sum(_Spec):
        type: Literal["sum"]
        terms: Annotated[list["Signal"], Field(min_length=1)]

        def build(self):
            return sg.Sum(tuple(self.terms))

    class Product(_Spec):
        type: Literal["product"]
        signal: "Signal"
        factors: Annotated[list["Factor"], Field(min_length=1)]

        def build(self):
            return sg.Product((self.signal, *self.factors))

    Signal = _tagged(  # noqa: N806 (a type)
        "type", "signal type",
        {"constant": Constant, "step": Step, "ramp": Ramp, "sine": Sine, "table": Table,
         "sum": Sum, "product": Product},
        build=True, number=sg.Constant, number_type=Value)
    factor = Signal if dimension == "dimensionless" else _signal("dimensionless")
    for cls in (Sum, Product):
        cls.model_rebuild(_types_namespace={"Signal": Signal, "Factor": factor})
    return Signal


# --- friction laws ----------------------------------------------------------------------------
# One schema for a law's keys, shared with material files: the friction-law registry's
# (judderlab.friction.registry.law_model), rebuilt when a law is registered.

_FRICTION_ADAPTERS: dict = {}


def _friction_adapter():
    """A TypeAdapter of the friction union (a number or a table of a registered law)."""
    from pydantic import TypeAdapter

    from judderlab.friction import registry

    names = registry.law_names()
    key = tuple((n, registry.law_model(n, _Spec)) for n in names)
    adapter = _FRICTION_ADAPTERS.get(key)
    if adapter is None:
        union = _tagged("law", "friction law", dict(key), build=True, number=_coulomb,
                        number_type=_quantity("dimensionless", gt=0))
        adapter = _FRICTION_ADAPTERS[key] = TypeAdapter(union)
    return adapter


def _friction(value: Any):
    return _friction_adapter().validate_python(value)  # errors nest under the field's location


MAX_FRICTION_RADIUS = 10.0
"""Largest friction radius of a clutch or brake in a model file. [m]"""


def _coulomb(mu: float) -> laws.LinearFriction:
    return laws.LinearFriction(mu, 0.0)


_Friction = Annotated[Any, PlainValidator(_friction)]
# a plain-number friction is a Coulomb coefficient: > 0 (friction = -5.0 gave a clutch energy of -15.5 MJ)


# --- components -------------------------------------------------------------------------------

class _InertiaSpec(_Spec):
    type: Literal["inertia"]
    J: _quantity("inertia", gt=0)
    phi0: _Angle = 0.0
    w0: _Speed = 0.0

    def build(self, name):
        return cp.Inertia(name, self.J, self.phi0, self.w0)


class _FixedSpec(_Spec):
    type: Literal["fixed"]

    def build(self, name):
        return cp.Fixed(name)


class _SpringDamperSpec(_Spec):
    type: Literal["spring_damper"]
    a: _Name
    b: _Name
    stiffness: _quantity("rotational_stiffness", ge=0) = 0.0
    damping: _quantity("rotational_damping", ge=0) = 0.0
    phi_rel0: _Angle = 0.0

    def build(self, name):
        return cp.SpringDamper(name, self.a, self.b, self.stiffness, self.damping, self.phi_rel0)


class _DamperSpec(_Spec):
    type: Literal["damper"]
    node: _Name
    damping: _quantity("rotational_damping", ge=0)

    def build(self, name):
        return cp.Damper(name, self.node, self.damping)


class _GearSpec(_Spec):
    type: Literal["gear"]
    a: _Name
    b: _Name
    ratio: _quantity("dimensionless", nonzero=True)

    def build(self, name):
        return cp.Gear(name, self.a, self.b, self.ratio)


class _FrictionElementSpec(_Spec):
    """Keys shared by clutches and brakes."""

    normal_force: _signal("force")
    friction: _Friction
    # Absent radii stay None (defaults are not validated; TOML has no null to write).
    mean_radius: _quantity("length", gt=0) = None
    outer_radius: _quantity("length", gt=0) = None
    # a friction radius above MAX_FRICTION_RADIUS is not a clutch or a brake (95, read as metres,
    # ran and "diverged" with exit 0): refused in _one_radius
    inner_radius: _quantity("length", ge=0) = None
    surfaces: Annotated[StrictInt, Field(ge=1)] = 2
    peak: _quantity("dimensionless", ge=1) = 1.0

    @field_validator("inner_radius")
    @classmethod
    def _inside_outer(cls, inner: float, info: ValidationInfo) -> float:
        outer = info.data.get("outer_radius")
        if outer is not None and not inner < outer:
            raise _invalid(f"expected an inner radius below the outer radius "
                           f"({outer:g} m), got {inner:g} m")
        return inner

    @model_validator(mode="after")
    def _one_radius(self):
        facing = (self.outer_radius, self.inner_radius)
        if self.mean_radius is None and None in facing:
            raise _invalid("give mean_radius, or outer_radius and inner_radius of the facing")
        if self.mean_radius is not None and facing != (None, None):
            raise _invalid("give either mean_radius or outer_radius and inner_radius, not both")
        for key in ("mean_radius", "outer_radius"):
            r = getattr(self, key)
            if r is not None and r > MAX_FRICTION_RADIUS:
                raise _invalid(f"{key} = {r:g} m is not a clutch's or a brake's (at most {MAX_FRICTION_RADIUS:g} m); "
                               "give the unit, e.g. '95 mm'")
        return self

    @property
    def radius(self) -> float:
        """Mean friction radius r_m [m], Eq. (3.14) if given by the facing radii."""
        if self.mean_radius is not None:
            return self.mean_radius
        return float(cp.mean_radius_uniform_wear(self.outer_radius, self.inner_radius))


class _ClutchSpec(_FrictionElementSpec):
    type: Literal["clutch"]
    a: _Name
    b: _Name

    def build(self, name):
        return cp.Clutch(name, self.a, self.b, self.normal_force, self.friction, self.radius,
                         self.surfaces, self.peak)


class _BrakeSpec(_FrictionElementSpec):
    type: Literal["brake"]
    node: _Name

    def build(self, name):
        return cp.Brake(name, self.node, self.normal_force, self.friction, self.radius,
                        self.surfaces, self.peak)


class _TorqueSourceSpec(_Spec):
    type: Literal["torque_source"]
    node: _Name
    torque: _signal("torque")

    def build(self, name):
        return cp.TorqueSource(name, self.node, self.torque)


class _SpeedSourceSpec(_Spec):
    type: Literal["speed_source"]
    node: _Name = None  # absent: the node is named after the source
    speed: _signal("angular_velocity")
    phi0: _Angle = 0.0

    def build(self, name):
        return cp.SpeedSource(name, self.node or name, self.speed, self.phi0)


_Component = _tagged("type", "component type", {
    "inertia": _InertiaSpec, "fixed": _FixedSpec, "spring_damper": _SpringDamperSpec,
    "damper": _DamperSpec, "gear": _GearSpec, "clutch": _ClutchSpec, "brake": _BrakeSpec,
    "torque_source": _TorqueSourceSpec, "speed_source": _SpeedSourceSpec,
}, build=False)


# --- the file ---------------------------------------------------------------------------------

class _ModelSection(_Spec):
    name: StrictStr = None  # absent: the file's stem
    description: StrictStr = ""


class _SimulationSection(_Spec):
    t_end: _quantity("time", gt=0)
    output_interval: _quantity("time", gt=0) = 1e-3

    @field_validator("output_interval")
    @classmethod
    def _within_run(cls, interval: float, info: ValidationInfo) -> float:
        t_end = info.data.get("t_end")
        if t_end is not None and interval > t_end:
            raise _invalid(f"expected an output interval no longer than t_end ({t_end:g} s), "
                           f"got {interval:g} s")
        return interval


class _ModelFile(_Spec):
    model: _ModelSection = _ModelSection()
    simulation: _SimulationSection
    components: dict[_Name, _Component]


_SECTIONS = {(): _ModelFile, ("model",): _ModelSection, ("simulation",): _SimulationSection}


# --- pydantic errors -> ModelError ------------------------------------------------------------

def _field_name(parts) -> str:
    text = ""
    for part in parts:
        text += f"[{part}]" if isinstance(part, int) else f".{part}" if text else str(part)
    return text


class _Shown:
    """A value as quoted in a message: its repr, cut at 80 characters."""

    def __init__(self, value):
        self.value = value

    def __repr__(self) -> str:
        text = repr(self.value)
        return text if len(text) <= 80 else text[:77] + "..."

    def __contains__(self, key):
        return key in self.value

    def __getitem__(self, key):
        return self.value[key]


def _describe(error: dict) -> tuple[str, str]:
    """(dotted field, message) for one pydantic error."""
    loc, kind = error["loc"], error["type"]
    ctx, given = error.get("ctx") or {}, error.get("input")
    if kind == "too_long":
        return _field_name([p for p in loc if p not in _TAGS and p != "[key]"]), (
            f"expected at most {ctx.get('max_length', '?'):,} entries, got {len(given):,}"
            if hasattr(given, "__len__") else error["msg"])
    given = _Shown(given)  # a value quoted in a message is cut at 80 characters (a 200,000-entry list ...)
    parts = [p for p in loc if p not in _TAGS and p != "[key]"]
    if kind == "tag":
        key = ctx["key"]
        if not isinstance(given.value, dict):
            message = f"expected {ctx['shape']}, got {given!r}"
        elif key not in given:
            parts.append(key)
            message = f"missing required key; expected one of: {ctx['expected']}"
        else:
            parts.append(key)
            message = f"unknown {ctx['kind']} {given[key]!r}; expected one of: {ctx['expected']}"
    elif kind == "missing":
        message = "missing required key"
    elif kind == "extra_forbidden":
        owner = _TAGS.get(loc[-2]) if len(loc) > 1 and loc[-2] in _TAGS else \
            _SECTIONS.get(tuple(loc[:-1]), _ModelFile)
        keys = sorted(k for k in owner.model_fields if k not in ("type", "law"))
        message = f"unknown key; expected one of: {', '.join(keys)}"
    elif kind in ("invalid", "value_error"):
        message = str(ctx["error"]) if kind == "value_error" else error["msg"]
    elif kind == "string_pattern_mismatch":
        message = f"expected a name of letters, digits, '_' and '-' (not starting with a " \
                  f"digit or '-'), got {given!r}"
    elif kind == "string_type":
        message = f"expected a string, got {given!r}"
    elif kind.startswith("int_"):
        message = f"expected a whole number, got {given!r}"
    elif kind == "greater_than_equal":
        message = f"expected a whole number >= {ctx['ge']}, got {given!r}"
    elif kind in ("list_type", "too_short"):
        message = f"expected a non-empty list, got {given!r}"
    elif kind in ("dict_type", "model_type", "model_attributes_type"):
        message = f"expected a table, got {given!r}"
    else:  # pragma: no cover - a kind not met in practice; pydantic's text is clear enough
        message = f"{error['msg']}, got {given!r}"
    return _field_name(parts), message


def _model_error(exc: ValidationError, file) -> ModelError:
    # An unknown key is usually the cause of a "missing" one (a typo): report it first.
    errors = sorted(exc.errors(include_url=False), key=lambda e: e["type"] != "extra_forbidden")
    described = [_describe(e) for e in errors]
    field, message = described[0]
    for other_field, other in described[1:6]:
        message += f"\n  also {other_field or 'file'}: {other}"
    if len(described) > 6:
        message += f"\n  ... and {len(described) - 6} more"
    return ModelError(message, file=file, field=field or None)
