"""Programme files (TOML): the stages of a judder-bench programme, as data.

Format (every key except ``stages`` is optional; numbers are SI, or unit strings)::

    name = "thesis-like programme"
    source = "Gregori (2010), thesis §5.1"
    seed = 2010                       # seed of the friction-law scatter

    [bench]
    damping = "0.363 N*m*s/rad"       # fixed machine damping, or "escalate" (0.033 -> 0.363)
    dt = "1 ms"                       # kernel step
    output_interval = "10 ms"         # sampling of the bar angle the damping is measured on
    estimator = "fit"                 # or "log-decrement"
    chunk_size = 5000                 # engagements per task (never changes the numbers)

    [thermal]                         # overrides of judderlab/thermal/data/c180_clutch.toml
    plate_time_constant = "890 s"

    [facing]                          # the after-cooling rule (judderlab.friction.thermal_map)
    cooled_below = "100 degC"
    stress_margin = 10                # [K]
    range_margin = 10                 # [K] silent hold of the end conditions' laws
    initial_temperature = "25 degC"   # of both bodies at the start (default: the ambient)

    [scatter]                         # per-engagement scatter of the friction law: normal,
    mu0 = 0.01                        # standard deviations, independent, zero mean
    gradient = "0.001 s/m"

    [[stages]]
    name = "60C-500rpm"               # optional (default: "<temperature>C-<speed>rpm")
    speed = "500 rpm"                 # motor speed
    temperature = "60 degC"           # target pressure-plate temperature
    engagements = 4000
    pause = "1 s"                     # between the end of one engagement and the next
    tolerance = 5                     # [K] thermostat band, default 5 K
    cool_to = "50 degC"               # optional: after the stage, idle until the plate is at or below
    cool_for = "15 min"               # optional: after the stage (and cool_to), idle this long

Temperature *differences* (``tolerance``, ``stress_margin``) are numbers in kelvin or
strings such as ``"5 K"``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

from judderlab.errors import ModelError
from judderlab.tomlfile import read_toml
from judderlab.units import RAD_S_TO_RPM

__all__ = [
    "BenchSettings",
    "FacingRule",
    "Programme",
    "Scatter",
    "Stage",
    "default_programme",
    "default_programme_path",
    "load_programme",
    "parse_programme",
    "scale_engagements",
]


@dataclass(frozen=True)
class Stage:
    """One stage of a programme.

    Attributes
    ----------
    name : str
    speed : float
        motor speed. [rad/s]
    temperature : float
        target pressure-plate temperature. [degC]
    engagements : int
        measured engagements.
    pause : float
        time between the end of one engagement and the start of the next. [s]
    tolerance : float
        thermostat band: an engagement starts at a plate temperature within
        temperature +- tolerance (warm-up slips below, waiting above). [K]
    cool_to : float or None
        after the stage, idle until the plate is at or below this. [degC]
    cool_for : float
        after the stage (and cool_to), idle this long. [s]
    """

    name: str
    speed: float
    temperature: float
    engagements: int
    pause: float = 1.0
    tolerance: float = 5.0
    cool_to: float | None = None
    cool_for: float = 0.0

    @property
    def speed_rpm(self) -> float:
        """Motor speed [rpm] (rounded to 1e-9 rpm: '500 rpm' reads back as 500)."""
        return round(self.speed * RAD_S_TO_RPM, 9)


@dataclass(frozen=True)
class BenchSettings:
    """How each engagement is simulated (see :func:`judderlab.bench.run_bench`).

    Attributes
    ----------
    damping : float or None
        fixed machine damping [N*m*s/rad]; None = escalate 0.033 -> 0.363 N*m*s/rad.
    dt, output_interval : float
        kernel step and bar-angle sampling. [s]
    estimator : str
    chunk_size : int
        engagements per task.
    """

    damping: float | None = 0.363
    dt: float = 1e-3
    output_interval: float = 1e-2
    estimator: str = "fit"
    chunk_size: int = 5000


@dataclass(frozen=True)
class Scatter:
    """Per-engagement scatter of the friction law: independent normal distributions.

    mu0 : float
        standard deviation of the friction level (added to c0 / mu0 / mu_coulomb and
        mu_static / every table value). [-]
    gradient : float
        standard deviation of the gradient (added to the linear coefficient / the viscous
        term / as gradient * v to the table values). [s/m]
    """

    mu0: float = 0.0
    gradient: float = 0.0


@dataclass(frozen=True)
class FacingRule:
    """The after-cooling rule and the start temperature (see judderlab.friction.thermal_map).

    cooled_below [degC], stress_margin [K], range_margin [K], initial_temperature [degC]
    or None (ambient).
    """

    cooled_below: float = 100.0
    stress_margin: float = 10.0
    range_margin: float = 10.0
    initial_temperature: float | None = None


@dataclass(frozen=True)
class Programme:
    """A bench programme: stages and how to run them.

    thermal : dict
        overrides of the shipped thermal parameters (keys of ClutchThermal, SI values).
    """

    name: str
    stages: tuple
    bench: BenchSettings = BenchSettings()
    scatter: Scatter = Scatter()
    facing: FacingRule = FacingRule()
    thermal: dict = field(default_factory=dict)
    seed: int = 0
    source: str = ""
    description: str = ""
    file: str | None = None

    @property
    def engagements(self) -> int:
        return sum(s.engagements for s in self.stages)


# --- parsing ------------------------------------------------------------------------------
def _number(value, dimension, where, file):
    from judderlab.units import to_si

    if isinstance(value, bool):
        raise ModelError(f"expected a number, got {value!r}", file=file, field=where)
    return to_si(value, dimension, field=where, file=file)


_KELVIN = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(K|kelvin|delta_degC)?\s*")


def _difference(value, where, file):
    """A temperature difference [K]: a number, or '5 K'."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        out = float(value)
    else:
        m = _KELVIN.fullmatch(str(value))
        if not m:
            raise ModelError(f"expected a temperature difference in kelvin, e.g. 5 or '5 K', got {value!r}",
                             file=file, field=where)
        out = float(m.group(1))
    if not (math.isfinite(out) and out >= 0):
        raise ModelError(f"expected a temperature difference >= 0 K, got {value!r}", file=file, field=where)
    return out


def _positive_int(value, where, file, minimum=1):
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ModelError(f"expected a whole number >= {minimum}, got {value!r}", file=file, field=where)
    return int(value)


def _known_keys(mapping, allowed, file, prefix=""):
    """ModelError naming the first key of ``mapping`` not in ``allowed`` (field ``prefix.key``)."""
    for k in mapping:
        if k not in allowed:
            raise ModelError(f"unknown key; expected one of {', '.join(allowed)}", file=file,
                             field=f"{prefix}.{k}" if prefix else k)


def _table(data, key, file, allowed):
    table = data.get(key, {})
    if not isinstance(table, dict):
        raise ModelError("expected a table", file=file, field=key)
    _known_keys(table, allowed, file, key)
    return table


def _stage(spec, k, file):
    where = f"stages[{k}]"
    if not isinstance(spec, dict):
        raise ModelError("expected a table ([[stages]])", file=file, field=where)
    _known_keys(spec, ("name", "speed", "temperature", "engagements", "pause", "tolerance", "cool_to", "cool_for"),
                file, where)
    for key in ("speed", "temperature", "engagements"):
        if key not in spec:
            raise ModelError(f"required key {key!r} is missing", file=file, field=where)
    speed = _number(spec["speed"], "angular_velocity", f"{where}.speed", file)
    if not speed > 0:
        raise ModelError(f"expected a motor speed > 0, got {spec['speed']!r}", file=file, field=f"{where}.speed")
    temperature = _number(spec["temperature"], "temperature", f"{where}.temperature", file)
    pause = _number(spec.get("pause", 1.0), "time", f"{where}.pause", file)
    if pause < 0:
        raise ModelError(f"expected a pause >= 0 s, got {spec['pause']!r}", file=file, field=f"{where}.pause")
    cool_to = spec.get("cool_to")
    cool_to = None if cool_to is None else _number(cool_to, "temperature", f"{where}.cool_to", file)
    cool_for = _number(spec.get("cool_for", 0.0), "time", f"{where}.cool_for", file)
    if cool_for < 0:
        raise ModelError("expected a duration >= 0 s", file=file, field=f"{where}.cool_for")
    name = spec.get("name") or f"{temperature:g}C-{speed * RAD_S_TO_RPM:g}rpm"
    if not isinstance(name, str):
        raise ModelError(f"expected a string, got {name!r}", file=file, field=f"{where}.name")
    return Stage(name=name, speed=float(speed), temperature=float(temperature),
                 engagements=_positive_int(spec["engagements"], f"{where}.engagements", file),
                 pause=float(pause), tolerance=_difference(spec.get("tolerance", 5.0), f"{where}.tolerance", file),
                 cool_to=cool_to, cool_for=float(cool_for))


def parse_programme(data: dict, *, file=None) -> Programme:
    """A :class:`Programme` from a parsed TOML mapping (errors name ``file`` and the field)."""
    from judderlab.thermal.lumped import thermal_from_mapping

    _known_keys(data, ("name", "source", "description", "seed", "bench", "thermal", "facing", "scatter", "stages"),
                file)
    stages = data.get("stages")
    if not isinstance(stages, list) or not stages:
        raise ModelError("a programme needs at least one [[stages]] entry", file=file, field="stages")
    b = _table(data, "bench", file, ("damping", "dt", "output_interval", "estimator", "chunk_size"))
    damping = b.get("damping", 0.363)
    if isinstance(damping, str) and damping.strip() == "escalate":
        damping = None
    else:
        damping = _number(damping, "rotational_damping", "bench.damping", file)
        if damping < 0:
            raise ModelError("expected a damping >= 0 or 'escalate'", file=file, field="bench.damping")
    dt = _number(b.get("dt", 1e-3), "time", "bench.dt", file)
    oi = _number(b.get("output_interval", 1e-2), "time", "bench.output_interval", file)
    if not (0 < dt <= oi):
        raise ModelError(f"expected 0 < dt <= output_interval, got dt = {dt:g} s, output_interval = {oi:g} s",
                         file=file, field="bench.dt")
    estimator = b.get("estimator", "fit")
    if estimator not in ("fit", "log-decrement"):
        raise ModelError(f"expected 'fit' or 'log-decrement', got {estimator!r}", file=file, field="bench.estimator")
    bench = BenchSettings(damping=damping, dt=float(dt), output_interval=float(oi), estimator=estimator,
                          chunk_size=_positive_int(b.get("chunk_size", 5000), "bench.chunk_size", file))
    s = _table(data, "scatter", file, ("mu0", "gradient"))
    scatter = Scatter(mu0=_number(s.get("mu0", 0.0), "dimensionless", "scatter.mu0", file),
                      gradient=_number(s.get("gradient", 0.0), "friction_gradient", "scatter.gradient", file))
    if scatter.mu0 < 0 or scatter.gradient < 0:
        raise ModelError("standard deviations must be >= 0", file=file, field="scatter")
    f = _table(data, "facing", file, ("cooled_below", "stress_margin", "range_margin", "initial_temperature"))
    init = f.get("initial_temperature")
    facing = FacingRule(
        cooled_below=_number(f.get("cooled_below", 100.0), "temperature", "facing.cooled_below", file),
        stress_margin=_difference(f.get("stress_margin", 10.0), "facing.stress_margin", file),
        range_margin=_difference(f.get("range_margin", 10.0), "facing.range_margin", file),
        initial_temperature=None if init is None else _number(init, "temperature", "facing.initial_temperature",
                                                              file))
    thermal_table = data.get("thermal", {})
    if not isinstance(thermal_table, dict):
        raise ModelError("expected a table", file=file, field="thermal")
    base = thermal_from_mapping(thermal_table, file=file)  # validates the overrides
    thermal = {k: getattr(base, k) for k in thermal_table if k not in ("name", "source", "note")}
    seed = _positive_int(data.get("seed", 0), "seed", file, minimum=0)
    for key in ("name", "source", "description"):
        if not isinstance(data.get(key, ""), str):
            raise ModelError("expected a string", file=file, field=key)
    return Programme(name=data.get("name", "programme"), stages=tuple(_stage(st, k, file) for k, st in enumerate(stages)),
                     bench=bench, scatter=scatter, facing=facing, thermal=thermal, seed=seed,
                     source=data.get("source", ""), description=data.get("description", ""),
                     file=None if file is None else str(file))


def load_programme(path) -> Programme:
    """Read and validate a programme file (InputFileError / ModelError naming the file)."""
    path = Path(path)
    return parse_programme(read_toml(path, "programme"), file=path)


def default_programme_path() -> Path:
    """The shipped thesis-like programme (``programme/data/thesis_programme.toml``)."""
    return Path(str(resources.files("judderlab.programme") / "data" / "thesis_programme.toml"))


def default_programme() -> Programme:
    """The thesis-like default programme: 60,000 engagements at 200/500/800 rpm, ~60/150/250 degC."""
    return load_programme(default_programme_path())


def scale_engagements(programme: Programme, total: int) -> Programme:
    """The programme with ``total`` engagements shared out over its stages in proportion
    (largest remainders; every stage keeps at least one)."""
    if isinstance(total, bool) or not isinstance(total, int) or total < len(programme.stages):
        raise ModelError(f"expected at least one engagement per stage ({len(programme.stages)}), got {total!r}",
                         field="--engagements")
    counts = [s.engagements for s in programme.stages]
    whole = sum(counts)
    exact = [total * c / whole for c in counts]
    base = [max(1, math.floor(x)) for x in exact]
    rest = total - sum(base)
    order = sorted(range(len(counts)), key=lambda k: exact[k] - math.floor(exact[k]), reverse=True)
    k = 0
    while rest != 0:
        j = order[k % len(order)]
        if rest > 0:
            base[j] += 1
            rest -= 1
        elif base[j] > 1:
            base[j] -= 1
            rest += 1
        k += 1
    stages = tuple(replace(s, engagements=n) for s, n in zip(programme.stages, base))
    return replace(programme, stages=stages)
