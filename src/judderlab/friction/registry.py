"""The friction-law registry: every law declared once, everything else derived from it.

A law is registered with :func:`register_law`: its frozen dataclass, its Python function
of the sliding speed returning (mu, dmu/dv) (as in :mod:`judderlab.friction.laws`), its
parameters (:class:`Param`: name, dimension and unit, default, aliases, bounds, in
positional order) and, for the batched kernels, its numba evaluation: a function of
``(p, v)`` returning (mu, dmu/dv), ``p`` the law's kernel parameters
(:meth:`LawSpec.kernel_params`) as a 1-D array and v >= 0 the sliding speed [m/s].

From that one declaration the registry gives:

* the kernel code (assigned here in registration order, never written by hand) and the
  law's ``_compiled()`` method (code, kernel parameters);
* one pydantic schema of the law's keys (:func:`law_model`), used by the model file
  (:mod:`judderlab.drivetrain.modelfile`) and the material file
  (:mod:`judderlab.friction.materials`) alike: same keys, same units, same aliases;
* :func:`law_from_mapping`, :func:`parse_law` (the ``linear(mu0=0.43, gradient=-0.0015)``
  text form), :func:`describe_law` and :func:`law_to_mapping`;
* :func:`scatter_law` for the programme (a law plus d_mu0 + d_gradient v);
* both kernels' law dispatch, generated as Python source from the registered codes
  (:func:`dispatch_source`) and loaded as a module file keyed by its hash
  (:func:`law_dispatch`, see :mod:`judderlab._codegen`), so numba caches it and a code
  the kernels do not know cannot occur.

Vocabulary (docs/glossary.md): ``gradient`` is dmu/dv [s/m] everywhere; ``slope`` is
accepted as its alias wherever a law is read.

Dynamic laws (LuGre, Dahl; :mod:`judderlab.friction.dynamic`) are registered too, with
``dynamic=True``: they carry a state, so their kernel evaluation is the engine kernel's
bristle update (``_jl_dyn_mu``, ``_jl_zstep``), not a function of v alone.
"""

from __future__ import annotations

import ast
import dataclasses
import hashlib
import inspect
import math
import threading
from dataclasses import dataclass
from typing import Any, Callable

from judderlab.errors import ModelError, UnitError

__all__ = [
    "REQUIRED",
    "Param",
    "LawSpec",
    "register_law",
    "registered_laws",
    "law_spec",
    "spec_of",
    "law_names",
    "kernel_codes",
    "law_model",
    "law_from_mapping",
    "parse_law",
    "describe_law",
    "law_to_mapping",
    "scatter_law",
    "dispatch_source",
    "law_dispatch",
    "kernel_module",
]


class _Required:
    def __repr__(self):
        return "REQUIRED"


#: Default of a parameter that every file and text form must give.
REQUIRED = _Required()


@dataclass(frozen=True)
class Param:
    """One parameter of a friction law.

    Attributes
    ----------
    name : str
        the dataclass field, the file key and the keyword of the text form.
    dimension : str or None
        a :data:`judderlab.units.DIMENSIONS` key: numbers are SI, strings carry a unit
        (``"-0.02 s/m"``); None: a plain number in SI units ``unit`` (no unit strings).
    default : object
        :data:`REQUIRED`, or the value a file may leave out.
    unit : str
        the SI unit shown in messages and docs (default: the dimension's).
    aliases : tuple of str
        other keys accepted for it (``slope`` for ``gradient``).
    gt, ge : float or None
        bounds of every value.
    sequence : bool
        a list of values (a polynomial's coefficients, a table's speeds).
    entries : tuple of str
        for a sequence: the dimensions of its leading entries (polynomial: c0 [-],
        c1 [s/m]); later entries are plain SI numbers. Empty: every entry is ``dimension``.
    increasing : bool
        a sequence that must increase strictly.
    same_length_as : str or None
        a sequence with one entry per entry of that parameter.
    doc : str
        one line for the docs.
    """

    name: str
    dimension: str | None
    default: Any = REQUIRED
    unit: str = ""
    aliases: tuple = ()
    gt: float | None = None
    ge: float | None = None
    sequence: bool = False
    entries: tuple = ()
    increasing: bool = False
    same_length_as: str | None = None
    doc: str = ""

    @property
    def si_unit(self) -> str:
        if self.unit or self.dimension is None:
            return self.unit
        from judderlab.units import DIMENSIONS

        unit = DIMENSIONS[self.dimension].unit
        return "-" if self.dimension == "dimensionless" else unit


@dataclass(frozen=True)
class LawSpec:
    """A registered friction law (see :func:`register_law`)."""

    name: str
    cls: type
    params: tuple
    code: int
    function: Callable | None = None
    kernel: Callable | None = None
    dynamic: bool = False
    scatter: Callable | None = None
    doc: str = ""

    def values(self, law) -> dict:
        """The law's parameters as {name: float or list of float}."""
        out = {}
        for p in self.params:
            val = getattr(law, p.name)
            out[p.name] = [float(x) for x in val] if p.sequence else float(val)
        return out

    def kernel_params(self, law) -> list:
        """The kernel's parameter vector: scalars in order; with sequences, their (first)
        length first, then the scalars, then every sequence in order."""
        values = self.values(law)
        scalars = [values[p.name] for p in self.params if not p.sequence]
        seqs = [values[p.name] for p in self.params if p.sequence]
        if not seqs:
            return scalars
        return [float(len(seqs[0])), *scalars, *(x for s in seqs for x in s)]

    def keys(self) -> list[str]:
        """The file keys, with aliases: ``["mu0", "gradient (alias slope)"]``."""
        return [p.name + (f" (alias {', '.join(p.aliases)})" if p.aliases else "") for p in self.params]


_LOCK = threading.RLock()
_LAWS: dict[str, LawSpec] = {}
_BY_CLASS: dict[type, LawSpec] = {}
_VERSION = [0]


def register_law(cls, *, params, function=None, kernel=None, dynamic=False, scatter=None, name=None,
                 doc="") -> LawSpec:
    """Register the friction law ``cls`` (a frozen dataclass); returns its :class:`LawSpec`.

    Parameters
    ----------
    cls : type
        frozen dataclass whose fields are the ``params`` (same names); its ``kind``
        class attribute is the law's name (set here if missing).
    params : sequence of Param
        in positional order (the text form's positional arguments).
    function : callable(v, **params) -> (mu, dmu_dv), optional
        the law on numpy arrays; gives the class ``mu`` and ``dmu_dv`` if it has none.
    kernel : callable(p, v) -> (mu, dmu_dv), optional
        the numba evaluation (a plain function or an ``@njit`` one); ``p`` is
        :meth:`LawSpec.kernel_params` as a float array. Static laws need it to run on
        the batched kernels.
    dynamic : bool
        a law with a state (LuGre, Dahl); evaluated by the engine kernel's state update.
    scatter : callable(law, d_mu0, d_gradient) -> law, optional
        the law plus d_mu0 + d_gradient * v, for programmes (:func:`scatter_law`).
    name : str, optional
        default ``cls.kind``.

    Raises
    ------
    ValueError
        a name already registered for another class, or fields that differ from ``params``.
    """
    name = name or getattr(cls, "kind", None)
    if not (isinstance(name, str) and name.isidentifier() and name == name.lower()):
        raise ValueError(f"a friction law needs a lower-case identifier as its name, got {name!r}")
    params = tuple(params)
    fields = [f.name for f in dataclasses.fields(cls)]
    if fields != [p.name for p in params]:
        raise ValueError(f"{cls.__name__}: its fields {fields} must be the params {[p.name for p in params]} "
                         "in the same order")
    if not dynamic and kernel is None:
        raise ValueError(f"{name}: a static law needs its kernel evaluation (kernel=)")
    with _LOCK:
        old = _LAWS.get(name)
        if old is not None and (old.cls.__module__, old.cls.__qualname__) != (cls.__module__, cls.__qualname__):
            raise ValueError(f"a friction law called {name!r} is registered already ({old.cls.__qualname__})")
        code = old.code if old is not None else max((s.code for s in _LAWS.values()), default=-1) + 1
        spec = LawSpec(name=name, cls=cls, params=params, code=code, function=function, kernel=kernel,
                       dynamic=dynamic, scatter=scatter, doc=doc or (cls.__doc__ or "").strip().split("\n")[0])
        if old is not None:
            _BY_CLASS.pop(old.cls, None)
        _LAWS[name] = spec
        _BY_CLASS[cls] = spec
        _VERSION[0] += 1
    cls.kind = name
    cls._compiled = _compiled
    if function is not None:
        if "mu" not in cls.__dict__:
            cls.mu = lambda self, v: function(v, **spec_of(self).values(self))[0]
        if "dmu_dv" not in cls.__dict__:
            cls.dmu_dv = lambda self, v: function(v, **spec_of(self).values(self))[1]
    return spec


def unregister_law(name: str) -> None:
    """Remove the law ``name`` from the registry (a law a test or a session registered for
    a while); the kernels compiled for the laws left are used again. Built-in laws stay."""
    with _LOCK:
        spec = _LAWS.get(name)
        if spec is None:
            raise ModelError(f"unknown friction law {name!r}; known: {', '.join(law_names())}")
        if spec.cls.__module__.startswith("judderlab.friction."):
            raise ValueError(f"{name!r} is a built-in friction law and stays registered")
        del _LAWS[name]
        _BY_CLASS.pop(spec.cls, None)
        _VERSION[0] += 1


def _compiled(self):
    """Kernel code (assigned by :mod:`judderlab.friction.registry`) and kernel parameters."""
    spec = spec_of(self)
    return spec.code, spec.kernel_params(self)


def registered_laws() -> tuple:
    """Every registered :class:`LawSpec`, in code order."""
    _builtins()
    return tuple(sorted(_LAWS.values(), key=lambda s: s.code))


def law_names() -> tuple:
    """Names of the registered laws, in code order."""
    return tuple(s.name for s in registered_laws())


def kernel_codes() -> dict:
    """{law name: kernel code} of every registered law."""
    return {s.name: s.code for s in registered_laws()}


def law_spec(name: str) -> LawSpec:
    """The :class:`LawSpec` called ``name``; ModelError listing the known ones."""
    _builtins()
    try:
        return _LAWS[name]
    except (KeyError, TypeError):
        raise ModelError(f"unknown friction law {name!r}; known: {', '.join(law_names())}") from None


def spec_of(law, *, exact: bool = False) -> LawSpec | None:
    """The :class:`LawSpec` of a law object, or None: of its class or, unless ``exact``,
    of the nearest registered base class (a subclass describes, writes and scatters as
    its parent; the fused bench kernel asks for the exact class)."""
    _builtins()
    if exact:
        return _BY_CLASS.get(type(law))
    for cls in type(law).__mro__:
        spec = _BY_CLASS.get(cls)
        if spec is not None:
            return spec
    return None


def _builtins():
    """Nothing to do: the built-in laws register themselves when their modules are imported,
    and ``judderlab.friction`` (imported before this module, its package) imports them:
    judderlab.friction.laws first (codes 0-3), then judderlab.friction.dynamic."""


def _version() -> int:
    _builtins()
    return _VERSION[0]


# --- one schema: pydantic models of a law's keys -------------------------------------------------
def _invalid(message, **context):
    from pydantic_core import PydanticCustomError

    return PydanticCustomError("invalid", "{message}", {"message": message, **context})


def _number(value, dimension, *, what=None):
    """``value`` in SI: a number, or a unit string in ``dimension`` (None: plain numbers only)."""
    from judderlab.units import to_si

    if isinstance(value, bool):
        raise _invalid(f"expected a number, got {value!r}")
    if dimension is None:
        if isinstance(value, (int, float)) and math.isfinite(value):
            return float(value)
        if hasattr(value, "dtype") and hasattr(value, "item") and not isinstance(value.item(), bool):
            return _number(value.item(), None, what=what)
        raise _invalid(f"expected a plain number in SI units{f' {what}' if what else ''}, got {value!r}")
    try:
        return to_si(value, dimension)
    except UnitError as exc:
        raise _invalid(exc.message) from None


def _bounded(p: Param, number, given):
    """``number`` if within p's bounds, else an error worded as the model file's quantities
    ("expected a velocity > 0 m/s, got 0"); its context keeps the short form for files
    that report bounds on the law ("stribeck_velocity must be > 0 m/s")."""
    for op, bound, ok in ((">", p.gt, lambda: number > p.gt), (">=", p.ge, lambda: number >= p.ge)):
        if bound is not None and not ok():
            unit = "" if p.si_unit in ("", "-") else f" {p.si_unit}"
            if p.dimension is None:
                text = f"expected a plain number {op} {bound:g} in SI units{unit}, got {given!r}"
            else:
                from judderlab.units import DIMENSIONS

                label = DIMENSIONS[p.dimension].label
                label = ("an " if label[0] in "aeiou" else "a ") + label
                text = f"expected {label} {op} {bound:g}{unit}, got {given!r}"
            raise _invalid(text, bound=f"must be {op} {bound:g}{unit}, got {given!r}")
    return number


def _converter(p: Param):
    if not p.sequence:
        return lambda value: _bounded(p, _number(value, p.dimension, what=p.si_unit), value)

    def convert(values):
        if not isinstance(values, (list, tuple)):
            raise _invalid(f"expected a list, got {values!r:.80}")
        if not values:
            raise _invalid("expected a non-empty list")
        out = []
        for k, value in enumerate(values):
            dim = p.entries[k] if k < len(p.entries) else (None if p.entries else p.dimension)
            try:
                if dim is None and p.entries:
                    what = f"(s/m)^{k}" if p.name == "coefficients" else p.si_unit
                    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                        raise _invalid(f"give c{k} as a plain number in SI units {what}, got {value!r}")
                    number = float(value)
                else:
                    number = _number(value, dim, what=p.si_unit)
                out.append(_bounded(p, number, value))
            except Exception as exc:  # PydanticCustomError: prefix the entry
                message = getattr(exc, "message", None)
                text = message() if callable(message) else str(exc)
                raise _invalid(f"entry {k}: {text}") from None
        if p.increasing and any(b <= a for a, b in zip(out, out[1:])):
            raise _invalid(f"{p.name} must be strictly increasing, got {values!r:.80}",
                           bound="must be strictly increasing")
        return out

    return convert


_MODELS: dict = {}


def law_model(name: str, base):
    """The pydantic model of law ``name``'s keys on top of ``base`` (a BaseModel with
    ``extra="forbid"``); its ``build()`` gives the law object. Cached per base."""
    spec = law_spec(name)
    key = (name, base, spec.cls, _version())
    with _LOCK:
        model = _MODELS.get(key)
        if model is None:
            model = _MODELS[key] = _make_model(spec, base)
    return model


def _make_model(spec: LawSpec, base):
    from typing import Annotated, Literal

    from pydantic import BeforeValidator, ValidationInfo, create_model, field_validator, model_validator

    fields: dict[str, Any] = {"law": (Literal[spec.name], ...)}
    validators = {}
    for p in spec.params:
        typ = Annotated[list[float] if p.sequence else float, BeforeValidator(_converter(p))]
        fields[p.name] = (typ, ... if p.default is REQUIRED else p.default)
        if p.same_length_as:
            other = p.same_length_as

            def one_per(cls, values, info: ValidationInfo, _other=other):
                reference = info.data.get(_other)
                if reference is not None and len(values) != len(reference):
                    raise _invalid(f"expected {len(reference)} entries, one per entry of {_other}, "
                                   f"got {len(values)}")
                return values

            validators[f"_one_per_{p.name}"] = field_validator(p.name)(classmethod(one_per))
    aliases = {a: p.name for p in spec.params for a in p.aliases}
    if aliases:
        def alias(cls, data):
            if isinstance(data, dict) and any(a in data for a in aliases):
                for a, target in aliases.items():
                    if a in data and target in data:
                        raise ValueError(f"give either {target!r} or its alias {a!r}, not both")
                data = {aliases.get(k, k): v for k, v in data.items()}
            return data

        validators["_aliases"] = model_validator(mode="before")(classmethod(alias))

    def build(self):
        kwargs = {p.name: (tuple(getattr(self, p.name)) if p.sequence else getattr(self, p.name))
                  for p in spec.params}
        try:
            return spec.cls(**kwargs)
        except ModelError as exc:  # the dynamic laws' own checks
            raise ValueError(exc.message) from None

    model = create_model(f"{spec.cls.__name__}Keys_{base.__name__}", __base__=base, __validators__=validators,
                         **fields)
    model.build = build
    model.__doc__ = f"The keys of a {spec.name} friction law."
    return model


def _first_law_error(exc, name) -> tuple[str, str]:
    """(dotted field, message) of the first error of a law model (unknown keys first)."""
    spec = law_spec(name)
    errors = sorted(exc.errors(include_url=False), key=lambda e: e["type"] != "extra_forbidden")
    err = errors[0]
    loc = [str(x) for x in err.get("loc", ())]
    kind = err.get("type", "")
    message = err.get("msg", "invalid value")
    if kind == "missing":
        key = loc[-1] if loc else ""
        p = next((q for q in spec.params if q.name == key), None)
        alias = f" (or its alias {p.aliases[0]!r})" if p is not None and p.aliases else ""
        message = f"required key {key!r} is missing{alias}"
    elif kind == "extra_forbidden":
        message = f"unknown key {loc[-1]!r}; expected one of: {', '.join(spec.keys())}"
    message = message.removeprefix("Value error, ")
    return ".".join(loc), message


# --- mappings and the text form --------------------------------------------------------------
def _plain_base():
    from pydantic import BaseModel, ConfigDict

    global _PLAIN
    if _PLAIN is None:
        class _LawKeys(BaseModel):
            model_config = ConfigDict(extra="forbid")

        _PLAIN = _LawKeys
    return _PLAIN


_PLAIN = None


def law_from_mapping(mapping: dict, *, file=None, field: str | None = None):
    """A friction law from ``{"law": "linear", "mu0": 0.5, "gradient": -0.003}``.

    Keys equal the law's parameters (aliases: ``slope`` for ``gradient``, ``mu`` for
    ``mu_values``); values are numbers (SI) or unit strings, as in a model or material
    file.

    Raises
    ------
    ModelError
        naming ``file`` and ``field`` (plus the key) for an unknown law, an unknown or
        missing key, or an invalid value.
    """
    from pydantic import ValidationError

    data = dict(mapping)
    name = data.get("law")
    if not isinstance(name, str) or name not in _LAWS_now():
        raise ModelError(f"expected 'law' to be one of {', '.join(law_names())}, got {name!r}",
                         file=file, field=field)
    try:
        return law_model(name, _plain_base()).model_validate(data).build()
    except ValidationError as exc:
        key, message = _first_law_error(exc, name)
        where = ".".join(p for p in (field, key) if p)
        raise ModelError(message, file=file, field=where or None) from None
    except ValueError as exc:
        raise ModelError(str(exc), file=file, field=field) from None


def _LAWS_now():
    _builtins()
    return _LAWS


def parse_law(text: str, *, field: str = "law", check: bool = True):
    """A friction law from its text form, e.g. ``"linear(mu0=0.5, gradient=-0.003)"``.

    The law's name with keyword arguments (its file keys, aliases included) or
    positional ones (in the law's parameter order); arguments are Python literals:
    numbers (SI), unit strings such as ``"-0.003 s/m"``, lists of them. Dynamic laws
    read the same way: ``lugre(sigma0=1e5, sigma1="316 s/m", coulomb=1.0, static=1.5,
    stribeck_velocity="1 mm/s")``, ``dahl(stiffness=500, coulomb=0.35)``.

    With ``check`` (the default) a law whose coefficient is implausible for a clutch
    facing is warned about (:func:`judderlab.plausibility.check_law`); readers of laws
    that were checked when they ran (a report reading a run folder) pass False.

    Raises
    ------
    ModelError
        for anything that is not a registered law with valid arguments (an unknown key
        is named, with the keys the law takes); ``field`` names the input.
    """
    where = field
    try:
        node = ast.parse(str(text).strip(), mode="eval").body
    except SyntaxError:
        raise ModelError(f"cannot read the friction law {text!r}; expected e.g. "
                         "'linear(mu0=0.5, gradient=-0.003)'", field=where) from None
    if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)):
        raise ModelError(f"expected a law such as 'linear(mu0=0.5, gradient=-0.003)', got {text!r}",
                         field=where)
    name = node.func.id.lower()
    if name not in _LAWS_now():
        raise ModelError(f"unknown friction law {node.func.id!r}; known: {', '.join(law_names())}",
                         field=where)
    spec = _LAWS[name]
    positional = [p.name for p in spec.params]
    if len(node.args) > len(positional):
        raise ModelError(f"{name}() takes at most {len(positional)} positional arguments", field=where)

    def literal(arg):
        try:
            return ast.literal_eval(arg)
        except (ValueError, SyntaxError, TypeError):
            raise ModelError(f"cannot read the arguments of {text!r}: they must be numbers, "
                             "quoted unit strings such as \"-0.003 s/m\", or lists of them",
                             field=where) from None

    mapping: dict[str, Any] = {"law": name}
    for key, arg in zip(positional, node.args):
        mapping[key] = literal(arg)
    for kw in node.keywords:
        if kw.arg is None:
            raise ModelError(f"'**' is not allowed in {text!r}", field=where)
        if kw.arg in mapping:
            raise ModelError(f"argument {kw.arg!r} given twice in {text!r}", field=where)
        mapping[kw.arg] = literal(kw.value)
    try:
        law = law_from_mapping(mapping, field=where)
    except ModelError as exc:
        # the text form has no dotted keys: "--law: gradient: ..." reads as "name(): key: ..."
        key = (exc.field or "")[len(where) + 1:] if (exc.field or "").startswith(where + ".") else ""
        if exc.message.startswith(f"unknown key {key!r}"):
            key = ""  # the message names it
        raise ModelError(f"{name}(): {key + ': ' if key else ''}{exc.message}", field=where) from None
    if not spec.dynamic:
        at_rest = float(law.mu(0.0))
        if not at_rest > 0:  # nan fails too
            raise ModelError(f"{text!r} gives mu(0 m/s) = {at_rest:g}; a friction coefficient must stay > 0",
                             field=where)
    if check:
        from judderlab.plausibility import check_law

        check_law(law, field=where)
    return law


def _num(x: float) -> str:
    return f"{x:.6g}" if math.isfinite(x) else repr(x)


def describe_law(law) -> str:
    """Short text of a law, in the form :func:`parse_law` reads (6 significant digits)."""
    spec = spec_of(law)
    if spec is None:
        return repr(law)
    parts = []
    for key, val in spec.values(law).items():
        parts.append(f"{key}=[{', '.join(_num(x) for x in val)}]" if isinstance(val, list) else f"{key}={_num(val)}")
    return f"{spec.name}({', '.join(parts)})"


def law_to_mapping(law) -> dict:
    """The file keys of a law (inverse of :func:`law_from_mapping`); numbers in SI."""
    spec = spec_of(law)
    if spec is None:
        raise ModelError(f"cannot write a {type(law).__name__} to a material file; known laws: "
                         f"{', '.join(law_names())}")
    return {"law": spec.name, **spec.values(law)}


def scatter_law(law, d_mu0: float, d_gradient: float):
    """The law plus d_mu0 + d_gradient * v (the per-engagement scatter of a programme).

    Each law declares how (its ``scatter``). Every draw gives a law of one structure (a
    batch of launches compiles as one topology): zero scatter returns ``law`` itself when
    its scatter keeps the kernel's parameter count, else the law as the scatter writes it
    - a constant polynomial ``(c0,)`` becomes ``(c0, 0.0)``, as a non-zero draw makes it
    ``(c0 + d_mu0, d_gradient)``.

    Raises
    ------
    ModelError
        a law that declares no scatter, or cannot take this one.
    """
    spec = spec_of(law)
    if d_mu0 == 0.0 and d_gradient == 0.0:
        if spec is None or spec.scatter is None:
            return law
        same = spec.scatter(law, 0.0, 0.0)
        return law if len(spec.kernel_params(same)) == len(spec.kernel_params(law)) else same
    if spec is None or spec.scatter is None:
        raise ModelError(f"cannot scatter a {type(law).__name__}")
    return spec.scatter(law, d_mu0, d_gradient)


# --- the kernels' law dispatch, generated ------------------------------------------------------
def _source_hash(fn) -> str:
    py = getattr(fn, "py_func", fn)
    try:
        text = inspect.getsource(py)
    except (OSError, TypeError):
        text = repr(getattr(py, "__code__", py).co_code if hasattr(py, "__code__") else py)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def dispatch_source() -> str:
    """Python source of the law dispatch for the registered laws.

    ``law_mu(code, p, v)``: the friction coefficient [-] of the static law with kernel code
    ``code`` and kernel parameters ``p`` (1-D) at sliding speed v [m/s]; an if-chain over
    the registered codes, each calling the law's own numba evaluation (inlined, so the
    kernels compile it as if written in place). ``CODES`` maps names to codes and
    ``DYNAMIC`` lists the dynamic laws' codes.
    """
    lines = ["# Generated by judderlab.friction.registry.dispatch_source(): the friction-law",
             "# dispatch of the batched kernels. Do not edit; it is rewritten from the registry.",
             "import math", "", "import numpy as np", "from numba import njit", "", "from judderlab._codegen import as_inline", ""]
    static = [s for s in registered_laws() if not s.dynamic]
    for s in static:
        fn = s.kernel
        py = getattr(fn, "py_func", fn)
        lines.append(f"from {py.__module__} import {py.__qualname__} as _py_{s.name}  # {_source_hash(fn)}")
    lines.append("")
    for s in static:
        lines.append(f"_k_{s.name} = as_inline(_py_{s.name})")
    codes = ", ".join(f"{s.name!r}: {s.code}" for s in registered_laws())
    dynamic = tuple(s.code for s in registered_laws() if s.dynamic)
    lines += ["", f"CODES = {{{codes}}}", f"DYNAMIC = {dynamic!r}", "", "",
              "@njit(nogil=True, inline=\"always\")",
              "def law_mu(code, p, v):",
              "    \"\"\"mu [-] of the static law ``code`` with kernel parameters p at v [m/s].\"\"\""]
    for s in static:
        lines += [f"    if code == {s.code}:  # {s.name}", f"        return _k_{s.name}(p, v)[0]"]
    lines += ["    return math.nan  # a dynamic law's code: evaluated by its state update", ""]
    return "\n".join(lines)


_DISPATCH: dict = {}


def law_dispatch():
    """The generated dispatch module for the laws registered now (written once per set of
    laws into judderlab's cache directory, then imported; see :mod:`judderlab._codegen`)."""
    from judderlab._codegen import load_generated

    version = _version()
    mod = _DISPATCH.get(version)
    if mod is None:
        mod = _DISPATCH[version] = load_generated("laws", dispatch_source())
    return mod


def kernel_module(template: str):
    """The kernel module ``template`` (e.g. ``"judderlab.drivetrain._kernel"``) for the laws
    registered now: its source with this registry's dispatch, as a generated module file
    (numba's cache stays valid: a new set of laws gives a new file)."""
    from judderlab._codegen import instantiate

    return instantiate(template, key=law_dispatch().__name__)
