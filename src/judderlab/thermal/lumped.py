"""Lumped thermal model of a dry clutch: pressure plate and flywheel as two heat capacities.

Each body k (pressure plate p, flywheel f) is one temperature T_k with heat capacity
C_k = m_k c (uniform temperature: the Biot number h L / lambda of a 10-20 mm cast-iron
plate with h ~ 40 W/(m^2 K) and lambda ~ 50 W/(m K) is ~0.01) and Newton cooling to the
ambient T_a with time constant tau_k = C_k / (h_k A_k):

    C_k dT_k/dt = -(C_k / tau_k) (T_k - T_a) + s_k P(t),        s_p = share, s_f = 1 - share

P(t) the friction power of the slipping clutch. An engagement dissipates its energy E in
about 2 s, three orders of magnitude shorter than tau (~500-900 s), so it is taken as
an instantaneous heat pulse, and the two bodies are coupled only through the energy
split (the organic facing between them is a poor conductor). Then, exactly,

    T_k  ->  T_k + s_k E / C_k                                  (one engagement)
    T_k(t) = T_a + (T_k(0) - T_a) exp(-t / tau_k)                (a pause of length t)

Parameters (:class:`ClutchThermal`) are data: ``thermal/data/c180_clutch.toml`` gives
the C180 values of the thesis (ch. 7) and the reasoning for the rest.

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010 (§3.18 thermal limits, ch. 7 C180 data).
[2] F. P. Incropera et al., Fundamentals of Heat and Mass Transfer, ch. 5 (lumped
    capacitance method, Biot number).
[3] H. Blok, "The flash temperature concept", Wear 6 (1963) (heat partition).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, fields, replace
from importlib import resources
from pathlib import Path

import numpy as np

from judderlab.errors import InputFileError, ModelError
from judderlab.validate import check_number

__all__ = [
    "ClutchThermal",
    "ThermalState",
    "cooling_time",
    "heat_capacity",
    "load_thermal",
    "newton_cooling",
    "shipped_thermal",
    "steady_cycle_temperature",
    "temperature_rise",
    "thermal_from_mapping",
]


def heat_capacity(mass, specific_heat):
    """Heat capacity C = m c of a lumped body. [J/K]

    Parameters
    ----------
    mass : array_like
        [kg]
    specific_heat : array_like
        [J/(kg*K)]
    """
    return np.multiply(mass, specific_heat)


def temperature_rise(energy, capacity):
    """Temperature rise dT = E / C of a lumped body taking the heat E. [K]

    Parameters
    ----------
    energy : array_like
        heat taken by the body. [J]
    capacity : array_like
        its heat capacity. [J/K]
    """
    return np.divide(energy, capacity)


def newton_cooling(temperature, ambient, elapsed, time_constant):
    """Temperature after cooling for ``elapsed`` seconds, T_a + (T - T_a) exp(-t / tau).

    The closed-form solution of C dT/dt = -(C / tau) (T - T_a) (Newton cooling).

    Parameters
    ----------
    temperature : array_like
        at the start. [degC]
    ambient : float
        [degC]
    elapsed : array_like
        cooling time, >= 0. [s]
    time_constant : float
        tau = C / (h A). [s]

    Returns
    -------
    ndarray or float
        [degC]
    """
    return ambient + (np.asarray(temperature, dtype=float) - ambient) * np.exp(-np.asarray(elapsed, dtype=float)
                                                                               / time_constant)


def cooling_time(temperature, target, ambient, time_constant):
    """Time for a body to cool from ``temperature`` to ``target``. [s]

    t = tau ln((T - T_a) / (T_target - T_a)); 0 when already at or below the target,
    inf when the target is at or below the ambient (never reached).
    """
    T, target = float(temperature), float(target)
    if T <= target:
        return 0.0
    if target <= ambient:
        return math.inf
    return time_constant * math.log((T - ambient) / (target - ambient))


def steady_cycle_temperature(rise, ambient, period, time_constant):
    """Peak temperature of the periodic steady state: a rise every ``period`` seconds.

    T_peak = T_a + dT / (1 - exp(-period / tau)) just after each engagement; just before
    it, T_a + dT exp(-period / tau) / (1 - exp(-period / tau)). [degC]
    """
    q = math.exp(-float(period) / float(time_constant))
    return ambient + float(rise) / (1.0 - q) if q < 1.0 else math.inf


@dataclass(frozen=True)
class ThermalState:
    """Temperatures of pressure plate and flywheel, and the time. [degC], [s]"""

    plate: float
    flywheel: float
    time: float = 0.0


@dataclass(frozen=True)
class ClutchThermal:
    """Lumped thermal parameters (see the module docstring and ``c180_clutch.toml``).

    Attributes
    ----------
    plate_mass, flywheel_mass : float
        [kg]
    specific_heat : float
        [J/(kg*K)]
    plate_share : float
        share of the friction energy taken by the pressure plate, 0..1; the flywheel
        takes the rest. [-]
    plate_time_constant, flywheel_time_constant : float
        cooling time constants tau = C / (h A). [s]
    ambient : float
        [degC]
    """

    plate_mass: float = 3.7
    flywheel_mass: float = 8.16
    specific_heat: float = 480.0
    plate_share: float = 0.5
    plate_time_constant: float = 890.0
    flywheel_time_constant: float = 490.0
    ambient: float = 25.0

    def __post_init__(self):
        for name in ("plate_mass", "flywheel_mass", "specific_heat", "plate_time_constant",
                     "flywheel_time_constant"):
            check_number(getattr(self, name), name, positive=True, what="a finite value", field=f"thermal.{name}")
        if not (math.isfinite(self.plate_share) and 0.0 <= self.plate_share <= 1.0):
            raise ModelError(f"expected a share between 0 and 1, got {self.plate_share!r}",
                             field="thermal.plate_share")
        if not math.isfinite(self.ambient):
            raise ModelError(f"expected a finite temperature, got {self.ambient!r}", field="thermal.ambient")

    @property
    def plate_capacity(self) -> float:
        """C_p = m_p c. [J/K]"""
        return float(heat_capacity(self.plate_mass, self.specific_heat))

    @property
    def flywheel_capacity(self) -> float:
        """C_f = m_f c. [J/K]"""
        return float(heat_capacity(self.flywheel_mass, self.specific_heat))

    def initial(self, temperature: float | None = None) -> ThermalState:
        """Both bodies at ``temperature`` (default: the ambient)."""
        T = self.ambient if temperature is None else float(temperature)
        return ThermalState(T, T, 0.0)

    def heat(self, state: ThermalState, energy: float) -> ThermalState:
        """One engagement dissipating ``energy`` [J] (an instantaneous pulse, split by plate_share)."""
        return ThermalState(state.plate + self.plate_share * energy / self.plate_capacity,
                            state.flywheel + (1.0 - self.plate_share) * energy / self.flywheel_capacity,
                            state.time)

    def cool(self, state: ThermalState, seconds: float) -> ThermalState:
        """A pause of ``seconds`` [s] (closed-form Newton cooling of both bodies)."""
        if seconds <= 0:
            return state
        return ThermalState(float(newton_cooling(state.plate, self.ambient, seconds, self.plate_time_constant)),
                            float(newton_cooling(state.flywheel, self.ambient, seconds,
                                                 self.flywheel_time_constant)),
                            state.time + seconds)

    def plate_rise(self, energy):
        """Pressure-plate rise of one engagement, plate_share E / C_p. [K]"""
        return temperature_rise(self.plate_share * np.asarray(energy, dtype=float), self.plate_capacity)

    def with_(self, **changes) -> ClutchThermal:
        return replace(self, **changes)


_DIMENSIONS = {
    "plate_mass": "mass", "flywheel_mass": "mass", "specific_heat": None, "plate_share": "dimensionless",
    "plate_time_constant": "time", "flywheel_time_constant": "time", "ambient": "temperature",
}


def thermal_from_mapping(data: dict, *, file=None, base: ClutchThermal | None = None,
                         prefix: str = "thermal") -> ClutchThermal:
    """ClutchThermal from a mapping (numbers SI, or unit strings); keys not given keep ``base``.

    ``name`` and ``source`` are accepted and ignored; any other unknown key is a ModelError.
    """
    from judderlab.units import to_si

    values = {}
    for key, value in data.items():
        if key in ("name", "source", "note"):
            continue
        if key not in _DIMENSIONS:
            raise ModelError(f"unknown key; expected one of {', '.join(_DIMENSIONS)}", file=file,
                             field=f"{prefix}.{key}" if prefix else key)
        dim = _DIMENSIONS[key]
        if dim is None:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ModelError(f"expected a number in J/(kg*K), got {value!r}", file=file, field=f"{prefix}.{key}" if prefix else key)
            values[key] = float(value)
        else:
            values[key] = to_si(value, dim, field=f"{prefix}.{key}", file=file)
    base = ClutchThermal() if base is None else base
    try:
        return replace(base, **values)
    except ModelError as exc:
        raise ModelError(exc.message, file=file, field=exc.field) from None


def load_thermal(path) -> ClutchThermal:
    """Read thermal parameters from a TOML file (keys: the fields of ClutchThermal)."""
    path = Path(path)
    try:
        from judderlab.inputfile import read_input_bytes

        data = tomllib.loads(read_input_bytes(path, "thermal parameter", kind="toml").decode("utf-8"))
    except FileNotFoundError:
        raise InputFileError("no such thermal parameter file", file=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(f"cannot read: {exc}", file=path) from None
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"not valid TOML: {exc}", file=path) from None
    return thermal_from_mapping(data, file=path, prefix="")


def shipped_thermal() -> ClutchThermal:
    """The shipped C180 clutch parameters (``thermal/data/c180_clutch.toml``)."""
    path = Path(str(resources.files("judderlab.thermal") / "data" / "c180_clutch.toml"))
    return load_thermal(path)


assert {f.name for f in fields(ClutchThermal)} == set(_DIMENSIONS)
