"""Plausible ranges of a clutch drivetrain's values: implausible ones are warned, not refused.

A value that is physically impossible (a negative friction coefficient, a friction radius
of 95 m, a stiffness without an angle in its unit) is refused where the file is read, with
exit status 2. A value that is possible but far from any clutch or car (a friction
coefficient of 1.5, a mean radius of 0.8 m, a disc of 500 kg*m^2) may be a typing or
unit slip, or an unusual machine the user means: it runs, with a
:class:`~judderlab.errors.JudderlabWarning` on stderr naming the file, the field, the value
and the plausible range with its reason.

The ranges are in :data:`PLAUSIBLE`, one row per kind of value:

=====================  =================  =====================================================
kind                   plausible          reason
=====================  =================  =====================================================
friction radius        0.01 - 1.0 m       the thesis's bench disc r_m = 84.5 mm (§5); car
                                          clutches 0.07-0.12 m, a heavy truck's 430 mm facing
                                          about 0.19 m; 1 m is the unit radius of textbook
                                          models (force equal to torque)
friction coefficient   at most 1.0        organic facings 0.20-0.45, sintered 0.40 (thesis
                                          §3); no dry facing reaches 1.0 (static laws over
                                          0-30 m/s slip; dynamic laws by their Coulomb level)
friction surfaces      1 - 24             a single-plate dry clutch has 2 (the thesis's i);
                                          multi-plate wet clutches about 20
clamp load             100 N - 100 kN     the bench's 1800 N (§5); car clutches 3-8 kN,
                                          truck clutches about 40 kN
inertia                1e-5 - 1e4 kg*m^2  the disc 0.0054 kg*m^2 (ch. 7), the dynamometer's
                                          2.0 kg*m^2 (§6); a 40 t truck's mass at a 0.5 m
                                          wheel 1e4 kg*m^2
rotational stiffness   1 - 1e8 N*m/rad    the bench's torsion bar 100 N*m/rad (§5); a 25 mm
                                          half shaft about 6.5e3; gear meshes about 1e7
rotational damping     0 - 1e4 N*m*s/rad  the bench's machine damper 0.066-0.231 (§5,
                                          Figs. 49-51); driveline dampers 0.1-100
gear ratio             0.05 - 50 (|i|)    a car's first gear times final drive about 13-20
vehicle mass           100 - 60,000 kg    a car 1,000-2,500 kg; a 40 t truck
wheel radius           0.15 - 1.0 m       car tyres 0.28-0.35 m; truck tyres about 0.5 m
road friction          at most 1.5        tyre on dry asphalt about 1.0-1.2
=====================  =================  =====================================================

Only the standard library is imported at module level.
"""

from __future__ import annotations

import math
import warnings
from typing import NamedTuple

__all__ = ["PLAUSIBLE", "Plausible", "check_law", "check_material", "check_network", "check_value", "check_vehicle"]


class Plausible(NamedTuple):
    """A plausible range: ``low`` <= value <= ``high`` (magnitude for gear ratios), in ``unit``."""

    low: float
    high: float
    unit: str
    reason: str


PLAUSIBLE = {
    "friction radius": Plausible(
        0.01, 1.0, "m", "the thesis's bench disc has r_m = 84.5 mm, car clutches 0.07-0.12 m, a heavy truck's "
        "430 mm facing about 0.19 m, textbook models 1 m (force equal to torque)"),
    "friction coefficient": Plausible(
        0.0, 1.0, "", "organic facings give 0.20-0.45 and sintered ones 0.40 (thesis ch. 3); no dry clutch "
        "facing reaches 1.0"),
    "friction surfaces": Plausible(
        1, 24, "", "a single-plate dry clutch has 2 friction surfaces, multi-plate wet clutches about 20"),
    "clamp load": Plausible(
        100.0, 1e5, "N", "the thesis's bench clamps with 1800 N, car clutches with 3-8 kN, truck clutches "
        "with about 40 kN"),
    "inertia": Plausible(
        1e-5, 1e4, "kg*m^2", "a clutch disc has about 0.005 kg*m^2, the thesis's dynamometer 2.0 kg*m^2, a "
        "40 t truck's mass at a 0.5 m wheel 1e4 kg*m^2"),
    "rotational stiffness": Plausible(
        1.0, 1e8, "N*m/rad", "the thesis's torsion bar has 100 N*m/rad, a 25 mm half shaft about 6.5e3, "
        "gear meshes about 1e7"),
    "rotational damping": Plausible(
        0.0, 1e4, "N*m*s/rad", "the thesis's bench damper has 0.066-0.231 N*m*s/rad, driveline dampers "
        "0.1-100"),
    "gear ratio": Plausible(0.05, 50.0, "", "a car's first gear times its final drive is about 13-20"),
    "vehicle mass": Plausible(100.0, 60_000.0, "kg", "a car has 1,000-2,500 kg, a 40 t truck 40,000 kg"),
    "wheel radius": Plausible(0.15, 1.0, "m", "car tyres have 0.28-0.35 m, truck tyres about 0.5 m"),
    "road friction": Plausible(0.0, 1.5, "", "a tyre on dry asphalt reaches about 1.0-1.2"),
    "facing temperature": Plausible(
        -40.0, 450.0, "degC", "the thesis measures facings at 60-250 degC (Table 2); organic facings fade "
        "above about 300 degC and char beyond 400 degC"),
}
"""Plausible ranges of a clutch drivetrain's values, by kind, with their reasons."""

SLIP_SPEEDS = (0.0, 30.0)
"""Sliding speeds over which a friction law's coefficient is checked [m/s]: up to a launch at
about 3,500 rpm on an 84.5 mm radius."""

_VEHICLE_KINDS = {
    "facing_outer_radius": "friction radius", "facing_inner_radius": "friction radius",
    "surfaces": "friction surfaces", "clamp_load": "clamp load",
    "engine_inertia": "inertia", "pressure_plate_inertia": "inertia", "disc_inertia": "inertia",
    "gearbox_inertia": "inertia", "gearbox_output_inertia": "inertia", "differential_inertia": "inertia",
    "axle_inertia": "inertia", "wheel_inertia": "inertia",
    "disc_damper_stiffness": "rotational stiffness", "tyre_stiffness": "rotational stiffness",
    "disc_damper_damping": "rotational damping", "prop_shaft_damping": "rotational damping",
    "half_shaft_damping": "rotational damping", "tyre_damping": "rotational damping",
    "gear_ratio": "gear ratio", "final_drive_ratio": "gear ratio",
    "vehicle_mass": "vehicle mass", "wheel_radius": "wheel radius", "road_friction": "road friction",
}
"""Vehicle-file fields checked, with their kind in :data:`PLAUSIBLE`."""


def _where(file, field) -> str:
    return ": ".join(str(x) for x in (file, field) if x)


def check_value(kind: str, value, *, file=None, field: str | None = None, label: str | None = None) -> bool:
    """Warn (:class:`~judderlab.errors.JudderlabWarning`) when ``value`` is outside its plausible range.

    Parameters
    ----------
    kind : str
        A key of :data:`PLAUSIBLE`.
    value : float
        In SI (the unit of the row). A gear ratio is checked by its magnitude; a value that
        is not a finite number is left to the validation that refuses it.
    file, field
        Where the value came from, named in the warning.
    label : str, optional
        What the value is, in the warning (default: the last part of ``field``).

    Returns
    -------
    bool
        True if the value is plausible (or not a number), False if warned.
    """
    from judderlab.errors import JudderlabWarning

    row = PLAUSIBLE[kind]
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        return True
    if not math.isfinite(x):
        return True
    x_checked = abs(x) if kind == "gear ratio" else x
    if row.low <= x_checked <= row.high:
        return True
    unit = f" {row.unit}" if row.unit else ""
    where = _where(file, field)
    warnings.warn(
        f"{where + ': ' if where else ''}{label or (field.rsplit('.', 1)[-1] if field else kind)} = {x:g}{unit} "
        "is implausible "
        f"for a clutch drivetrain (plausible {kind}: {row.low:g} to {row.high:g}{unit}; {row.reason}); running it "
        "anyway: check the value and its unit", JudderlabWarning, stacklevel=3)
    return False


def _mu_max(law) -> float | None:
    """The largest friction coefficient of ``law`` over :data:`SLIP_SPEEDS`, or None.

    A dynamic law (LuGre, Dahl) by its Coulomb level: its steady state adds a viscous
    term (LuGre's sigma2 v) that is not a facing's coefficient.
    """
    import numpy as np

    if type(law).__module__.endswith("friction.dynamic") and hasattr(law, "coulomb"):
        return float(law.coulomb)
    try:
        mu = np.asarray(law.mu(np.linspace(*SLIP_SPEEDS, 61)), dtype=float)
    except Exception:  # a law without a static coefficient (or one that cannot say): not checked
        return None
    mu = mu[np.isfinite(mu)]
    return float(mu.max()) if mu.size else None


def check_law(law, *, file=None, field: str | None = "law") -> bool:
    """Warn when the largest friction coefficient of ``law`` over :data:`SLIP_SPEEDS` is implausible.

    Returns
    -------
    bool
        True if plausible (or the law cannot say), False if warned.
    """
    mu = _mu_max(law)
    if mu is None:
        return True
    return check_value("friction coefficient", mu, file=file, field=field,
                       label=f"the largest friction coefficient over {SLIP_SPEEDS[0]:g}-{SLIP_SPEEDS[1]:g} m/s slip")


def check_material(material, *, file=None) -> int:
    """Warn about every implausible condition of a material: its law's coefficient over
    :data:`SLIP_SPEEDS` and its nominal temperature, named ``conditions.<name>``.

    Returns
    -------
    int
        The number of warnings given.
    """
    warned = 0
    for c in getattr(material, "conditions", ()):
        warned += not check_law(c.law, file=file, field=f"conditions.{c.name}")
        if c.temperature is not None:
            warned += not check_value("facing temperature", c.temperature, file=file,
                                      field=f"conditions.{c.name}.temperature")
    return warned


def check_network(network, *, file=None, prefix: str = "components.") -> int:
    """Warn about every implausible value of a model file's network.

    Inertias (``J``), spring-dampers and dampers (``stiffness``, ``damping``), gears
    (``ratio``), clutches and brakes (``mean_radius``, ``surfaces``, the friction law's
    coefficient over :data:`SLIP_SPEEDS`). Fields are named as in the model file,
    ``components.<name>.<key>``.

    Returns
    -------
    int
        The number of warnings given.
    """
    # by the component classes' names (from the classes' MRO, so subclasses count): the
    # drivetrain imports the friction laws, whose parser warns through this module
    def kind(c, *names):
        return any(k.__name__ in names and k.__module__ == "judderlab.drivetrain.components"
                   for k in type(c).__mro__)

    warned = 0

    def check(kind, value, name, key, label=None):
        nonlocal warned
        warned += not check_value(kind, value, file=file, field=f"{prefix}{name}.{key}", label=label)

    for c in getattr(network, "components", ()):
        if kind(c, "Inertia"):
            check("inertia", c.J, c.name, "J")
        elif kind(c, "SpringDamper"):
            if c.stiffness > 0:  # a pure damper written as a spring-damper has none
                check("rotational stiffness", c.stiffness, c.name, "stiffness")
            check("rotational damping", c.damping, c.name, "damping")
        elif kind(c, "Damper"):
            check("rotational damping", c.damping, c.name, "damping")
        elif kind(c, "Gear"):
            check("gear ratio", c.ratio, c.name, "ratio")
        elif kind(c, "Clutch", "Brake"):
            # given as mean_radius, or from outer_radius and inner_radius by Eq. (3.14)
            check("friction radius", c.mean_radius, c.name, "mean_radius", label="the mean friction radius r_m")
            check("friction surfaces", c.surfaces, c.name, "surfaces")
            mu = _mu_max(c.friction)
            if mu is not None:
                check("friction coefficient", mu, c.name, "friction",
                      label=f"the largest friction coefficient over {SLIP_SPEEDS[0]:g}-{SLIP_SPEEDS[1]:g} m/s slip")
    return warned


def check_vehicle(vehicle, *, file=None, prefix: str = "vehicle.") -> int:
    """Warn about every implausible field of a vehicle (the fields of :data:`_VEHICLE_KINDS`).

    Returns
    -------
    int
        The number of warnings given.
    """
    warned = 0
    for key, kind in _VEHICLE_KINDS.items():
        value = getattr(vehicle, key, None)
        if value is None:
            continue
        warned += not check_value(kind, value, file=file, field=prefix + key)
    return warned
