"""Vehicle driveline parameters, the Mercedes-Benz C180 preset and the launch network.

The driveline of the thesis's vehicle model (thesis §5.5) with what a real
car adds: gear ratios, wheel radius, vehicle mass, road grade and rolling resistance,
relative (across-the-shaft) damping and an optional tyre compliance::

    engine J1 --clutch-- disc J2 --disc_damper K1,c1-- gearbox J3 =gear i_g= gearbox_out
      --prop_shaft K2,c2-- differential J4 =final_drive i_f= axle
      --half_shafts K3,c3-- vehicle J5 (= m r_w^2 + wheels)      [no tyre]
      --half_shafts-- wheels --tyre K_t,c_t-- vehicle (m r_w^2 + non-driven wheels)  [tyre]

``engine_torque`` (torque source), ``grade`` (torque source, -m g sin(alpha) r_w) and
``road`` (a brake on the vehicle node: rolling resistance c_rr m g cos(alpha) r_w as
Coulomb friction, plus the parking brake until it is released) act on the nodes; an
idle-speed controller adds ``engine_governor`` (a damper to ground, see
:mod:`judderlab.vehicle.scenario`). Component names are the result-column prefixes:
``engine.w``, ``disc.w``, ``gearbox.w``, ``vehicle.w``, ``clutch.tau``, ...

:class:`VehicleParameters` holds the plant in SI. :func:`c180` is the preset, with every
value the thesis does not give stated with its source or reasoning (data file
``judderlab/vehicle/data/c180.toml``, which :func:`load_vehicle` reads like any vehicle
file). The thesis's own 5-DOF equations (5.9-5.15) are the special case built by
:func:`judderlab.vehicle.thesis_model.gregori_network`.

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010, §5.5 and ch. 7.
[2] A. Albers, D. Herbst, clutch judder (cited in thesis ch. 4 and §4.3): first driveline mode of passenger
    cars 8-12 Hz.
"""

from __future__ import annotations

import functools
import math
import tomllib
from dataclasses import MISSING, dataclass, fields, replace
from importlib import resources
from os import PathLike
from pathlib import Path

from judderlab.errors import ModelError
from judderlab.units import GRAVITY  # standard gravity [m/s^2], kept importable from here

__all__ = [
    "GRAVITY",
    "VehicleParameters",
    "VEHICLE_PRESETS",
    "c180",
    "c180_thesis_sim",
    "load_launch",
    "load_vehicle",
    "parse_vehicle",
    "preset_file",
    "preset_path",
    "shaft_torsional_stiffness",
    "shipped_vehicles",
    "solid_disc_inertia",
    "vehicle_file",
    "vehicle_network",
    "vehicle_network_columns",
    "vehicle_preset",
]


def shaft_torsional_stiffness(diameter, length, shear_modulus, bore=0.0):
    """Torsional stiffness of a round shaft, K = G I_p / L with I_p = pi (d^4 - d_i^4) / 32.

    Parameters
    ----------
    diameter : float or array_like
        outer diameter d. [m]
    length : float or array_like
        free length L. [m]
    shear_modulus : float or array_like
        G (steel 80 GPa). [Pa]
    bore : float or array_like
        inner diameter d_i of a tube (0: solid shaft). [m]

    Returns
    -------
    float or ndarray
        K. [N*m/rad]
    """
    polar = math.pi * (diameter**4 - bore**4) / 32.0
    return shear_modulus * polar / length


def solid_disc_inertia(mass, diameter):
    """Moment of inertia of a uniform solid disc, J = m d^2 / 8 (= m r^2 / 2). [kg*m^2]"""
    return mass * diameter**2 / 8.0


# Field name -> unit dimension (judderlab.units.to_si) for the file reader.
_DIMENSIONS = {
    "engine_inertia": "inertia",
    "flywheel_mass": "mass",
    "flywheel_diameter": "length",
    "pressure_plate_inertia": "inertia",
    "disc_inertia": "inertia",
    "facing_outer_radius": "length",
    "facing_inner_radius": "length",
    "surfaces": "dimensionless",
    "clamp_load": "force",
    "disc_damper_stiffness": "rotational_stiffness",
    "disc_damper_damping": "rotational_damping",
    "gearbox_inertia": "inertia",
    "gearbox_output_inertia": "inertia",
    "gear_ratio": "dimensionless",
    "final_drive_ratio": "dimensionless",
    "prop_shaft_diameter": "length",
    "prop_shaft_bore": "length",
    "prop_shaft_length": "length",
    "prop_shaft_damping": "rotational_damping",
    "differential_inertia": "inertia",
    "axle_inertia": "inertia",
    "half_shaft_diameter": "length",
    "half_shaft_length": "length",
    "half_shaft_count": "dimensionless",
    "half_shaft_damping": "rotational_damping",
    "shear_modulus": "pressure",
    "wheel_radius": "length",
    "wheel_inertia": "inertia",
    "vehicle_mass": "mass",
    "rolling_resistance": "dimensionless",
    "grade": "dimensionless",
    "tyre_stiffness": "rotational_stiffness",
    "tyre_damping": "rotational_damping",
    "road_friction": "dimensionless",
    "driven_axle_load_share": "dimensionless",
    "centre_of_gravity_height": "length",
    "wheelbase": "length",
    "tread_inertia_share": "dimensionless",
}
_POSITIVE = {"engine_inertia", "flywheel_diameter", "disc_inertia", "facing_outer_radius", "surfaces",
             "clamp_load", "disc_damper_stiffness", "gearbox_inertia", "gearbox_output_inertia",
             "prop_shaft_diameter", "prop_shaft_length", "differential_inertia", "axle_inertia",
             "half_shaft_diameter", "half_shaft_length", "half_shaft_count", "shear_modulus",
             "wheel_radius", "wheel_inertia", "vehicle_mass", "road_friction", "driven_axle_load_share",
             "wheelbase"}
_NONZERO = {"gear_ratio", "final_drive_ratio"}
_INTEGER = {"surfaces", "half_shaft_count"}
_MAX_COUNT = 1_000  # bound of a whole-number count (judderlab.limits.MAX_COUNT["count"])
_MAGNITUDE_LIMIT = 1e12  # bound of any vehicle parameter in SI (a stiffness of 1e12 N*m/rad is already rigid)


@dataclass(frozen=True)
class VehicleParameters:
    """A passenger car's driveline for launch simulation, SI units.

    Attributes
    ----------
    name, description, source : str
        identification and where the numbers come from.
    engine_inertia : float
        crank train without flywheel (crankshaft, rods, pistons, pulley). [kg*m^2]
    flywheel_mass, flywheel_diameter : float
        flywheel, taken as a uniform solid disc. [kg], [m]
    pressure_plate_inertia : float
        clutch cover with pressure plate (turns with the engine). [kg*m^2]
    disc_inertia : float
        clutch disc J2. [kg*m^2]
    facing_outer_radius, facing_inner_radius : float
        friction facing radii; r_m by uniform wear (Eq. 3.14). [m]
    surfaces : int
        friction surfaces i. [-]
    clamp_load : float
        diaphragm-spring clamp load of the fully engaged clutch. [N]
    disc_damper_stiffness, disc_damper_damping : float
        torsional damper of the disc K1 and its equivalent viscous damping c1. [N*m/rad],
        [N*m*s/rad]
    gearbox_inertia : float
        gearbox input side (input shaft and the gears turning with it). [kg*m^2]
    gearbox_output_inertia : float
        gearbox output shaft and flange, at output speed. [kg*m^2]
    gear_ratio, final_drive_ratio : float
        i_g (input / output speed of the engaged gear) and the axle ratio i_f. [-]
    prop_shaft_diameter, prop_shaft_bore, prop_shaft_length : float
        propeller shaft as a tube (bore 0: solid). [m]
    prop_shaft_damping : float
        relative damping across the prop shaft c2. [N*m*s/rad]
    differential_inertia : float
        pinion, flange and the rear half of the prop shaft, at prop-shaft speed. [kg*m^2]
    axle_inertia : float
        crown wheel and differential cage, at wheel speed. [kg*m^2]
    half_shaft_diameter, half_shaft_length : float
        one (solid) half shaft. [m]
    half_shaft_count : int
        driven half shafts, in parallel. [-]
    half_shaft_damping : float
        relative damping across the half shafts (together) c3. [N*m*s/rad]
    shear_modulus : float
        G of the shaft steel. [Pa]
    wheel_radius : float
        dynamic rolling radius r_w. [m]
    wheel_inertia : float
        all four wheels (rim, tyre, brake disc) together, at wheel speed. [kg*m^2]
    vehicle_mass : float
        test mass (kerb + payload). [kg]
    rolling_resistance : float
        rolling-resistance coefficient c_rr. [-]
    grade : float
        road grade tan(alpha) (0.16 = 16 %), uphill positive. [-]
    tyre_stiffness, tyre_damping : float or None
        torsional compliance of the two driven tyres (sidewalls and belt, rim to tread)
        and its damping (None: rigid tyres, the thesis's model). [N*m/rad], [N*m*s/rad]
    tyre_road_contact : bool
        the driven tyres grip the road through a friction contact with an adhesion limit
        (``tyre_road``: wheel spin possible, see :func:`vehicle_network`); False: the
        driven wheels are rigidly tied to the vehicle (the thesis's model). [-]
    road_friction : float
        tyre-road adhesion coefficient mu_road (dry asphalt 0.8-1.0). [-]
    driven_axle : str
        ``rear`` or ``front``: the axle the half shafts drive (load transfer on the grade).
    driven_axle_load_share : float
        share of the weight on the driven axle, on the flat and at rest. [-]
    centre_of_gravity_height, wheelbase : float
        for the static load transfer on the grade, m g sin(alpha) h / L. [m]
    tread_inertia_share : float
        with tyre compliance: the tread and belt's share of the driven wheels' inertia
        (the rest is rim, hub and brake disc). [-]
    """

    name: str
    engine_inertia: float
    flywheel_mass: float
    flywheel_diameter: float
    pressure_plate_inertia: float
    disc_inertia: float
    facing_outer_radius: float
    facing_inner_radius: float
    clamp_load: float
    disc_damper_stiffness: float
    gearbox_inertia: float
    gearbox_output_inertia: float
    gear_ratio: float
    final_drive_ratio: float
    prop_shaft_diameter: float
    prop_shaft_length: float
    differential_inertia: float
    axle_inertia: float
    half_shaft_diameter: float
    half_shaft_length: float
    wheel_radius: float
    wheel_inertia: float
    vehicle_mass: float
    surfaces: int = 2
    disc_damper_damping: float = 0.0
    prop_shaft_bore: float = 0.0
    prop_shaft_damping: float = 0.0
    half_shaft_count: int = 2
    half_shaft_damping: float = 0.0
    shear_modulus: float = 80e9
    rolling_resistance: float = 0.012
    grade: float = 0.16
    tyre_stiffness: float | None = None
    tyre_damping: float | None = None
    tyre_road_contact: bool = True
    road_friction: float = 0.9
    driven_axle: str = "rear"
    driven_axle_load_share: float = 0.5
    centre_of_gravity_height: float = 0.55
    wheelbase: float = 2.69
    tread_inertia_share: float = 0.4
    description: str = ""
    source: str = ""

    def __post_init__(self):
        from judderlab.drivetrain.network import _finite

        for f in fields(self):
            if f.name not in _DIMENSIONS:
                continue
            value = getattr(self, f.name)
            if value is None and f.name.startswith("tyre_"):
                continue
            where = f"vehicle.{f.name}"
            x = _finite("vehicle", f.name, value, positive=f.name in _POSITIVE,
                        nonnegative=f.name not in _POSITIVE | _NONZERO)
            if f.name in _NONZERO and x == 0:
                raise ModelError("expected a non-zero ratio", field=where)
            if abs(x) > _MAGNITUDE_LIMIT:  # 1e308 N would overflow the modal analysis
                raise ModelError(f"expected a value within +-{_MAGNITUDE_LIMIT:g} (SI), got {x:g}: not a car's",
                                 field=where)
            if f.name in _INTEGER and x != int(x):
                raise ModelError(f"expected a whole number, got {x!r}", field=where)
            if f.name in _INTEGER and x > _MAX_COUNT:
                raise ModelError(f"expected a whole number <= {_MAX_COUNT:,}, got {x:g}", field=where)
        if not self.facing_outer_radius > self.facing_inner_radius:
            raise ModelError(f"expected facing_outer_radius > facing_inner_radius, got "
                             f"{self.facing_outer_radius!r} <= {self.facing_inner_radius!r}",
                             field="vehicle.facing_inner_radius")
        if not self.prop_shaft_bore < self.prop_shaft_diameter:
            raise ModelError(f"expected prop_shaft_bore < prop_shaft_diameter, got {self.prop_shaft_bore!r}",
                             field="vehicle.prop_shaft_bore")
        if (self.tyre_stiffness is None) != (self.tyre_damping is None) and self.tyre_stiffness is None:
            raise ModelError("tyre_damping needs tyre_stiffness", field="vehicle.tyre_damping")
        if self.tyre_stiffness is not None and not self.tyre_stiffness > 0:
            raise ModelError(f"expected a value > 0, got {self.tyre_stiffness!r}", field="vehicle.tyre_stiffness")
        if not isinstance(self.tyre_road_contact, bool):
            raise ModelError(f"expected true or false, got {self.tyre_road_contact!r}",
                             field="vehicle.tyre_road_contact")
        if self.driven_axle not in ("rear", "front"):
            raise ModelError(f"expected 'rear' or 'front', got {self.driven_axle!r}", field="vehicle.driven_axle")
        for name in ("driven_axle_load_share", "tread_inertia_share"):
            if not 0 < getattr(self, name) < 1:
                raise ModelError(f"expected a share between 0 and 1, got {getattr(self, name)!r}",
                                 field=f"vehicle.{name}")
        if self.tyre_road_contact and not self.driven_axle_load > 0:
            raise ModelError(f"the driven axle carries no load on this grade ({self.driven_axle_load:.4g} N); "
                             "check driven_axle_load_share, centre_of_gravity_height, wheelbase and grade",
                             field="vehicle.driven_axle_load_share")

    # --- derived quantities ---------------------------------------------------------------
    @property
    def flywheel_inertia(self) -> float:
        """Flywheel as a uniform solid disc, m d^2 / 8. [kg*m^2]"""
        return solid_disc_inertia(self.flywheel_mass, self.flywheel_diameter)

    @property
    def engine_side_inertia(self) -> float:
        """J1 = crank train + flywheel + pressure plate (thesis J1). [kg*m^2]"""
        return self.engine_inertia + self.flywheel_inertia + self.pressure_plate_inertia

    @property
    def mean_radius(self) -> float:
        """Mean friction radius by uniform wear, Eq. (3.14). [m]"""
        ra, ri = self.facing_outer_radius, self.facing_inner_radius
        return (2.0 / 3.0) * (ra**3 - ri**3) / (ra**2 - ri**2)

    @property
    def friction_area(self) -> float:
        """Area of one friction surface pi (r_a^2 - r_i^2). [m^2]"""
        return math.pi * (self.facing_outer_radius**2 - self.facing_inner_radius**2)

    @property
    def prop_shaft_stiffness(self) -> float:
        """K2 from the tube's dimensions. [N*m/rad]"""
        return shaft_torsional_stiffness(self.prop_shaft_diameter, self.prop_shaft_length,
                                         self.shear_modulus, self.prop_shaft_bore)

    @property
    def half_shaft_stiffness(self) -> float:
        """K3: the driven half shafts in parallel, solid. [N*m/rad]"""
        return self.half_shaft_count * shaft_torsional_stiffness(
            self.half_shaft_diameter, self.half_shaft_length, self.shear_modulus)

    @property
    def overall_ratio(self) -> float:
        """i_g * i_f, engine (disc) speed over wheel speed when locked. [-]"""
        return self.gear_ratio * self.final_drive_ratio

    @property
    def grade_angle(self) -> float:
        """alpha = atan(grade). [rad]"""
        return math.atan(self.grade)

    @property
    def vehicle_inertia(self) -> float:
        """Vehicle mass reflected to the wheel, m r_w^2 (wheels not included). [kg*m^2]"""
        return self.vehicle_mass * self.wheel_radius**2

    @property
    def grade_torque(self) -> float:
        """Torque of gravity on the grade at the wheels, m g sin(alpha) r_w (acts downhill). [N*m]"""
        return self.vehicle_mass * GRAVITY * math.sin(self.grade_angle) * self.wheel_radius

    @property
    def rolling_resistance_force(self) -> float:
        """c_rr m g cos(alpha). [N]"""
        return self.rolling_resistance * self.vehicle_mass * GRAVITY * math.cos(self.grade_angle)

    @property
    def hill_holding_torque(self) -> float:
        """Clutch torque that holds the car on the grade against gravity and rolling
        resistance, (m g sin(alpha) + c_rr m g cos(alpha)) r_w / (i_g i_f). [N*m]"""
        return (self.grade_torque + self.rolling_resistance_force * self.wheel_radius) / self.overall_ratio

    @property
    def driven_axle_load(self) -> float:
        """Normal load of the driven axle on the grade, at rest:
        m g (share cos(alpha) +- sin(alpha) h / L), + for a rear axle driving uphill. [N]"""
        sign = 1.0 if self.driven_axle == "rear" else -1.0
        a = self.grade_angle
        return self.vehicle_mass * GRAVITY * (self.driven_axle_load_share * math.cos(a)
                                              + sign * math.sin(a) * self.centre_of_gravity_height / self.wheelbase)

    @property
    def adhesion_torque(self) -> float:
        """Largest torque the driven tyres pass to the road, mu_road N_driven r_w. [N*m]"""
        return self.road_friction * self.driven_axle_load * self.wheel_radius

    @property
    def vehicle_node_inertia(self) -> float:
        """Inertia of the ``vehicle`` node of :func:`vehicle_network`: m r_w^2 plus the wheels
        not on the driveline side of the tyre (all four without contact and compliance,
        else the non-driven two). [kg*m^2]"""
        split = self.tyre_road_contact or self.tyre_stiffness is not None
        return self.vehicle_inertia + (0.5 if split else 1.0) * self.wheel_inertia

    @property
    def drive_column(self) -> str:
        """The result column of the torque that drives the ``vehicle`` node. [N*m]"""
        if self.tyre_road_contact:
            return "tyre_road.tau"
        return "tyre.tau" if self.tyre_stiffness is not None else "half_shafts.tau"

    def replace(self, **changes) -> VehicleParameters:
        """A copy with fields replaced (validated again)."""
        return replace(self, **changes)

    def _unchecked_replace(self, changes: dict) -> VehicleParameters:
        """:meth:`replace` without the validation, for many copies of values already
        validated (a Monte Carlo checks the extremes of its scattered values with
        :meth:`replace` once, then makes every launch's vehicle this way)."""
        new = object.__new__(type(self))  # copy.copy's shallow copy (the fields' __dict__), without its protocol
        state = new.__dict__
        state.update(self.__dict__)
        state.update(changes)
        return new

    def to_dict(self) -> dict:
        """The fields in SI (the keys of a vehicle file)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


# --- files ---------------------------------------------------------------------------------
_TEXT = {"name", "description", "source", "driven_axle"}
_BOOL = {"tyre_road_contact"}


_FIELD_NAMES = tuple(f.name for f in fields(VehicleParameters))


def parse_vehicle(data: dict, *, file: str | PathLike[str] | None = None) -> VehicleParameters:
    """Vehicle parameters from a parsed vehicle file (a dict).

    The file has one table ``[vehicle]`` whose keys are the fields of
    :class:`VehicleParameters`; quantities are plain SI numbers or unit strings
    (``"0.0054 kg*m^2"``, ``"60 mm"``, ``"16 %"``). A ``[notes]`` table (field -> text,
    the source or reasoning of each value) is allowed and kept out of the parameters, and
    so is a ``[launch]`` table (the scenario, read by :func:`load_launch`). Unknown keys
    are errors.
    """
    from judderlab.units import to_si

    unknown_top = sorted(set(data) - {"vehicle", "notes", "launch", "calibration"})
    if unknown_top:
        raise ModelError(f"unknown table(s) {unknown_top}; expected [vehicle] and optionally [notes], [launch], "
                         "[calibration]",
                         file=file, field=unknown_top[0])
    table = data.get("vehicle")
    if not isinstance(table, dict):
        raise ModelError("missing table [vehicle]", file=file, field="vehicle")
    known = {f.name for f in fields(VehicleParameters)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise ModelError(f"unknown key; expected one of: {', '.join(sorted(known))}", file=file,
                         field=f"vehicle.{unknown[0]}")
    values = {}
    for key, raw in table.items():
        if key in _TEXT:
            if not isinstance(raw, str):
                raise ModelError(f"expected text, got {raw!r}", file=file, field=f"vehicle.{key}")
            values[key] = raw
            continue
        if key in _BOOL:
            if not isinstance(raw, bool):
                raise ModelError(f"expected true or false, got {raw!r}", file=file, field=f"vehicle.{key}")
            values[key] = raw
            continue
        x = to_si(raw, _DIMENSIONS[key], field=f"vehicle.{key}", file=file)
        values[key] = round(x) if key in _INTEGER and x == int(x) else x
    required = [f.name for f in fields(VehicleParameters) if f.default is MISSING and f.name not in values]
    if required:
        raise ModelError(f"missing key(s): {', '.join(required)}", file=file, field=f"vehicle.{required[0]}")
    try:
        vehicle = VehicleParameters(**values)
    except ModelError as exc:
        raise ModelError(exc.message, file=file, field=exc.field) from None
    from judderlab.plausibility import check_vehicle

    check_vehicle(vehicle, file=file)  # possible but implausible for a car: a warning each, not an error
    return vehicle


def _read_vehicle_file(p: Path) -> dict:
    """The parsed TOML of a vehicle file; read errors as ModelError naming the file."""
    from judderlab.errors import InputFileError
    from judderlab.inputfile import read_input_bytes

    try:
        text = read_input_bytes(p, "vehicle", kind="toml").decode("utf-8-sig")
    except InputFileError as exc:
        raise ModelError(exc.message, file=p) from None
    except UnicodeDecodeError as exc:
        raise ModelError(f"not a UTF-8 text file ({exc.reason} at byte {exc.start}); "
                         "expected a vehicle TOML file", file=p) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"invalid TOML: {exc}", file=p) from None
    except RecursionError:
        raise ModelError("invalid TOML: nested too deeply", file=p) from None
    from judderlab.tomlfile import check_toml_integers

    check_toml_integers(data, p)
    return data


def load_vehicle(name_or_path: str | PathLike[str]) -> VehicleParameters:
    """A shipped vehicle preset by name (``"c180"``, ``"c180-thesis-sim"``; see
    :func:`shipped_vehicles`) or a vehicle TOML file by path (see :func:`parse_vehicle` and
    docs/vehicle.md).

    A ``str`` without a folder and without the ``.toml`` suffix is a preset name (case and
    surrounding blanks ignored); anything else (a :class:`~pathlib.Path`, ``"car.toml"``,
    ``"dir/car"``) is a file. An unknown name raises :class:`ModelError` listing the shipped ones.
    """
    p = vehicle_file(name_or_path)
    return parse_vehicle(_read_vehicle_file(p), file=p)


def load_launch(name_or_path: str | PathLike[str]):
    """(vehicle, scenario) of a shipped preset or a vehicle file (as :func:`load_vehicle`);
    scenario is None without a ``[launch]`` table (see
    :func:`judderlab.vehicle.scenario.parse_scenario` for its keys)."""
    from judderlab.vehicle.scenario import parse_scenario

    p = vehicle_file(name_or_path)
    data = _read_vehicle_file(p)
    vehicle = parse_vehicle(data, file=p)
    table = data.get("launch")
    if table is None:
        return vehicle, None
    if not isinstance(table, dict):
        raise ModelError("expected a table [launch]", file=p, field="launch")
    return vehicle, parse_scenario(table, file=p)


def c180() -> VehicleParameters:
    """Mercedes-Benz C180 (W202) with 1/3 payload in first gear on a 16 % grade,
    calibrated on the thesis's vehicle tests (ch. 8).

    The thesis gives the prop shaft (Ø60 x 1760 mm), the half shafts (Ø25 x 470 mm), the
    flywheel (8.16 kg, Ø307 mm), the pressure plate (0.036 kg m^2) and the disc
    (0.0054 kg m^2) (ch. 7); the driven tyres grip the road through a contact with an
    adhesion limit, and the tyres' damping is calibrated on the measured launches of
    ch. 8 (``judderlab calibrate``, data file
    ``judderlab/vehicle/data/gregori2010_vehicle_tests.toml``). Every other value is an
    assumption documented, with its reasoning, in the data file
    ``judderlab/vehicle/data/c180.toml`` and docs/vehicle.md. :func:`c180_thesis_sim` is
    the tuning that reproduces the thesis's simulated Figs. 74-76 instead.
    """
    return vehicle_preset("c180")


def c180_thesis_sim() -> VehicleParameters:
    """The C180 as the thesis simulated it (§5.5, ch. 7, Figs. 74-76): tyres rigidly tied
    to the road, half-shaft damping tuned so that mu = 0.43 - 0.0015 v judders at about
    5 m/s^2 (Fig. 76). Its judder mode has only 0.005 N*m*s/rad at the disc, ten times
    below real drivelines; use :func:`c180` for predictions of the car."""
    return vehicle_preset("c180-thesis-sim")


# --- the registry of shipped vehicles --------------------------------------------------------
_DATA = resources.files("judderlab.vehicle") / "data"


@functools.cache
def shipped_vehicles() -> dict[str, str]:
    """Shipped vehicle preset name -> its data file in ``judderlab/vehicle/data``.

    Found by scanning ``judderlab/vehicle/data/*.toml`` for vehicle files (a ``[vehicle]``
    table); the name is the table's ``name`` (lower case). Adding a preset is adding its
    file there. Other files of the folder (the vehicle-test campaign summary) are not presets.
    """
    found = {}
    for ref in sorted(_DATA.iterdir(), key=lambda r: r.name):
        if not ref.name.endswith(".toml"):
            continue
        table = tomllib.loads(ref.read_text(encoding="utf-8")).get("vehicle")
        if isinstance(table, dict) and isinstance(table.get("name"), str):
            name = table["name"].strip().lower()
            if name in found:  # a packaging error, not the user's
                raise RuntimeError(f"two shipped vehicle files are named {name!r}: {found[name]}, {ref.name}")
            found[name] = ref.name
    return found


def _preset_name(name_or_path) -> str | None:
    """The preset name ``name_or_path`` stands for, or None when it is a path."""
    if not isinstance(name_or_path, str):
        return None
    text = name_or_path.strip()
    if not text or "/" in text or "\\" in text or text.lower().endswith(".toml"):
        return None
    return text.lower()


def vehicle_file(name_or_path: str | PathLike[str]) -> Path:
    """The file of a shipped preset name (as :func:`load_vehicle` tells a name from a path)
    or the given path."""
    return Path(name_or_path) if _preset_name(name_or_path) is None else preset_path(name_or_path)


def preset_path(name: str) -> Path:
    """The data file of the shipped vehicle preset ``name``; ModelError (field ``preset``)
    listing the shipped names when there is none of that name."""
    key = _preset_name(name)
    presets = shipped_vehicles()
    if key not in presets:
        raise ModelError(f"unknown vehicle preset {name!r}; known: {', '.join(presets)}", field="preset")
    with resources.as_file(_DATA / presets[key]) as path:  # a real file: the package is not zipped
        return Path(path)


def vehicle_preset(name: str) -> VehicleParameters:
    """The shipped vehicle preset ``name`` (one of :func:`shipped_vehicles`); never a path."""
    p = preset_path(name)
    return parse_vehicle(_read_vehicle_file(p), file=p)


def preset_file(name: str) -> str:
    """The package-relative name of a vehicle preset's data file (for run records)."""
    return f"judderlab/vehicle/data/{shipped_vehicles()[str(name).strip().lower()]}"


def __getattr__(name):
    if name == "VEHICLE_PRESETS":  # the registry under its former name: preset name -> data file
        return shipped_vehicles()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# --- network ---------------------------------------------------------------------------------
def vehicle_network(vehicle: VehicleParameters, law, scenario=None):
    """The launch network of ``vehicle`` with clutch friction ``law`` and a launch scenario.

    Parameters
    ----------
    vehicle : VehicleParameters
    law : judderlab.friction.laws.FrictionLaw
        mu(v), v the sliding speed at the mean radius. [m/s]
    scenario : judderlab.vehicle.scenario.LaunchScenario, optional
        engine torque, pedal release and parking brake (default:
        ``LaunchScenario()``, the thesis's constant engine torque).

    Returns
    -------
    judderlab.drivetrain.Network
        components ``engine``, ``engine_torque`` (and ``engine_governor`` with an idle
        controller), ``clutch``, ``disc``, ``disc_damper``, ``gearbox``, ``gear``,
        ``gearbox_out``, ``prop_shaft``, ``differential``, ``final_drive``, ``axle``,
        ``half_shafts``, ``vehicle`` (and ``wheels``, ``tyre`` with tyre compliance),
        ``grade``, ``road``.

    Notes
    -----
    **Tyre-road contact** (``tyre_road_contact``, the default): the driven wheels
    (``wheels``, half the wheel inertia; with tyre compliance split into the rim
    ``wheels`` and the tread ``tread`` on the ``tyre`` spring-damper) grip the road
    through the clutch ``tyre_road`` (a = driven wheels or tread, b = vehicle) with the
    normal force of the driven axle N (:attr:`VehicleParameters.driven_axle_load`), the
    Coulomb coefficient mu_road at radius r_w and one surface: it sticks (rolling without
    slip) while the drive torque stays below mu_road N r_w, and slips (wheel spin, or
    the wheels skidding back) when it passes it, so the force the tyres pass, and with it
    the car's acceleration, is bounded. The tyres' longitudinal slip stiffness acts over
    a slip ratio (w r_w - v) / v that at launch speeds (v < 2 m/s) makes its damping,
    C_kappa r_w^2 / v, so large that the contact is effectively stuck below the adhesion
    limit: the slip of a gripping tyre is not modelled, its compliance is ``tyre``'s.

    Gears follow ``phi_a = ratio * phi_b``, so ``gear`` (a = gearbox, b = gearbox_out) has
    ratio i_g and ``final_drive`` (a = differential, b = axle) i_f. The vehicle inertia is
    m r_w^2 plus the wheels; the grade acts as the constant torque -m g sin(alpha) r_w
    and the rolling resistance as Coulomb friction of the ``road`` brake (force
    c_rr m g cos(alpha) at radius r_w, mu = 1, one surface), which also holds the car
    until the parking brake is released (:class:`~judderlab.vehicle.scenario.LaunchScenario`).
    """
    from judderlab.drivetrain import Damper, Gear, Inertia, Network, TorqueSource
    from judderlab.vehicle.scenario import LaunchScenario

    v = vehicle
    scenario = LaunchScenario() if scenario is None else scenario
    engine_torque, governor = scenario.engine_signals()
    comps = [
        Inertia("engine", v.engine_side_inertia, w0=scenario.engine.initial_speed),
        TorqueSource("engine_torque", "engine", engine_torque),
    ]
    if governor > 0:
        comps.append(Damper("engine_governor", "engine", governor))
    comps += [
        _clutch(v, law, scenario),
        Inertia("disc", v.disc_inertia),
        _disc_damper(v),
        Inertia("gearbox", v.gearbox_inertia),
        Gear("gear", "gearbox", "gearbox_out", v.gear_ratio),
        Inertia("gearbox_out", v.gearbox_output_inertia),
        _prop_shaft(v),
        Inertia("differential", v.differential_inertia),
        Gear("final_drive", "differential", "axle", v.final_drive_ratio),
        Inertia("axle", v.axle_inertia),
    ]
    comps += _wheel_end(v)
    comps += [
        _grade(v),
        _road(v, law, scenario),
    ]
    return Network(tuple(comps))


def _clutch(v, law, scenario):
    from judderlab.drivetrain import Clutch

    return Clutch("clutch", "engine", "disc", scenario.normal_force(v), law, v.mean_radius, surfaces=int(v.surfaces))


def _disc_damper(v):
    from judderlab.drivetrain import SpringDamper

    return SpringDamper("disc_damper", "disc", "gearbox", v.disc_damper_stiffness, v.disc_damper_damping)


def _prop_shaft(v):
    from judderlab.drivetrain import SpringDamper

    return SpringDamper("prop_shaft", "gearbox_out", "differential", v.prop_shaft_stiffness, v.prop_shaft_damping)


def _grade(v):
    from judderlab.drivetrain import Constant, TorqueSource

    return TorqueSource("grade", "vehicle", Constant(-v.grade_torque))


def _road(v, law, scenario):
    from judderlab.drivetrain import Brake
    from judderlab.friction.laws import LinearFriction

    return Brake("road", "vehicle", scenario.road_force(v, law), LinearFriction(1.0), v.wheel_radius, surfaces=1)


#: The vehicle parameters a launch network's variant (:func:`vehicle_network_variant`) may
#: change, with the components of :func:`vehicle_network` built from them ("*": the wheel
#: end, :func:`_wheel_end`, rebuilt whole).
VARIANT_PARAMETERS = {
    "clamp_load": ("clutch", "road"),
    "disc_damper_damping": ("disc_damper",),
    "prop_shaft_damping": ("prop_shaft",),
    "half_shaft_damping": ("*",),
    "tyre_damping": ("*",),
    "vehicle_mass": ("*", "grade", "road"),
}


def vehicle_network_variant(base_network, base_vehicle: VehicleParameters, base_law, vehicle: VehicleParameters,
                            law, scenario=None):
    """``vehicle_network(vehicle, law, scenario)`` built from ``base_network`` =
    ``vehicle_network(base_vehicle, base_law, scenario)``: the components that depend on
    what differs (the law, :data:`VARIANT_PARAMETERS`) built again by the same functions,
    the others ``base_network``'s own objects; equal to the network built whole, component
    by component, to the bit (the variants of a launch Monte Carlo: one structure, many
    values, compiled together by :func:`judderlab.drivetrain.network.compile_variants`).
    The network is not validated again (its structure is the validated base's; the batch
    compile checks the values are finite). None when another parameter differs (build
    the network whole then)."""
    from judderlab.drivetrain.network import _unchecked_network
    from judderlab.vehicle.scenario import LaunchScenario

    scenario = LaunchScenario() if scenario is None else scenario
    rebuild = set()
    if vehicle is not base_vehicle:
        for f in _FIELD_NAMES:
            if getattr(vehicle, f) != getattr(base_vehicle, f):
                parts = VARIANT_PARAMETERS.get(f)
                if parts is None:
                    return None
                rebuild.update(parts)
    if law is not base_law:
        rebuild.update(("clutch", "road"))
    if not rebuild:
        return base_network
    built = {}
    if "*" in rebuild:
        built.update((c.name, c) for c in _wheel_end(vehicle))
    for name, make in (("clutch", lambda: _clutch(vehicle, law, scenario)), ("disc_damper", lambda: _disc_damper(vehicle)),
                       ("prop_shaft", lambda: _prop_shaft(vehicle)), ("grade", lambda: _grade(vehicle)),
                       ("road", lambda: _road(vehicle, law, scenario))):
        if name in rebuild:
            built[name] = make()
    comps = [built.pop(c.name, c) for c in base_network.components]
    if built:  # the wheel end's components are not the base's (another tyre model): never here
        return None
    return _unchecked_network(comps)


def vehicle_network_columns(base_network, vehicles, laws, scenario=None, varied=()) -> dict | None:
    """The values of ``vehicle_network(vehicles[b], laws[b], scenario)`` for every b, where
    they may differ from ``base_network`` = ``vehicle_network(vehicles[0], laws[0],
    scenario)``, as the columns of :func:`judderlab.drivetrain.network.compile_columns`
    (component name -> field -> one value per launch, launch 0 included), without a
    network or component object per launch: a launch Monte Carlo chunk's set-up.

    ``varied``: the fields of :class:`VehicleParameters` in which the vehicles may differ
    from ``vehicles[0]`` (every other field the same: the caller's statement, e.g. the
    chunk's scattered parameters). The components :data:`VARIANT_PARAMETERS` names for
    them (and the clutch and the ``road`` brake when the laws differ) get their values
    by the same expressions as :func:`vehicle_network`'s components, from the same
    vehicle properties, evaluated once over all launches (:class:`_VehicleColumns`: the
    property's own code on the varied fields as arrays, where it is exact elementwise
    arithmetic; launch by launch otherwise) and as arrays where it is numpy's elementwise
    arithmetic (the clutch's normal force: the cushion-spring curve is the clamp load
    times the curve of 1 N, :func:`judderlab.vehicle.scenario.cushion_spring_force`; the
    parking brake's release from
    :meth:`~judderlab.vehicle.scenario.LaunchScenario.release_time`'s arithmetic over all
    launches, its ``numpy.interp`` by :func:`_interp_rows`, the laws' mu by
    :func:`_laws_mu`; on a road without grade, nothing to hold, the ``road`` brake's
    Constant rolling resistance), the laws' kernel parameters by
    :func:`_laws_kernel_parameters`: the same numbers as launch by launch, to the bit.

    None when the columns do not serve (build the networks then): a varied field outside
    :data:`VARIANT_PARAMETERS`, a law of another class, kernel code or parameter count
    than ``laws[0]``, a signal of another kind or length than the base's (the parking
    brake released at t = 0, or a given release time), a wheel end or clutch not as
    :func:`vehicle_network` builds it.
    """
    import numpy as np

    from judderlab.drivetrain.signals import Constant, Table
    from judderlab.vehicle._columns import _interp_rows, _laws_kernel_parameters, _laws_mu, _VehicleColumns
    from judderlab.vehicle.scenario import LaunchScenario

    scenario = LaunchScenario() if scenario is None else scenario
    B = len(vehicles)
    if B != len(laws) or not B or any(f not in VARIANT_PARAMETERS for f in varied):
        return None
    law0 = laws[0]
    parts = {p for f in varied for p in VARIANT_PARAMETERS[f]}
    if any(law is not law0 for law in laws):
        parts.update(("clutch", "road"))
    comps = {c.name: c for c in base_network.components}
    cols: dict = {}

    columns_of = _VehicleColumns(vehicles, varied)

    def per(get):  # [get(v) for v in vehicles], to the bit, as one array expression where it can be
        return columns_of.evaluate(get)

    if "clutch" in parts or "road" in parts:
        clutch = comps.get("clutch")
        if clutch is None or type(clutch.normal_force) is not Table:
            return None
        times, unit = scenario.pedal.force_table(1.0)  # clip(s)^n of every point: 1.0 * x is x
        if len(times) != len(clutch.normal_force.times):
            return None
        forces = per(lambda v: v.clamp_load)[:, None] * np.asarray(unit)[None, :]
    if "clutch" in parts:
        if not hasattr(law0, "_compiled"):
            return None
        kind0 = getattr(law0, "kind", None)
        if any(type(law) is not type(law0) or getattr(law, "kind", None) != kind0 for law in laws):
            return None
        pars = _laws_kernel_parameters(laws)
        if pars is None:
            return None
        cols["clutch"] = {"normal_force": ("table", np.repeat(np.asarray(times, dtype=float)[None, :], B, axis=0),
                                           forces),
                          "friction": pars}
    if "road" in parts:
        road = comps.get("road")
        brake = scenario.parking_brake
        need = per(lambda v: v.vehicle_mass * GRAVITY * math.sin(v.grade_angle))
        rolling = per(lambda v: v.rolling_resistance_force)
        if need.max() <= 0:  # nothing to hold (a flat road): the rolling resistance, a Constant
            if road is None or type(road.normal_force) is not Constant:
                return None
            cols["road"] = {"normal_force": ("constant", rolling)}
        else:
            if (road is None or type(road.normal_force) is not Table or len(road.normal_force.times) != 3
                    or brake.release is not None or need.min() <= 0):
                return None
            # LaunchScenario.release_time's arithmetic, every launch at once: the clutch's
            # capacity on the grid, the first point where it holds the car
            grid = np.linspace(times[0], scenario.pedal.part_b_end, 400)
            mu0 = _laws_mu(laws, per(lambda v: v.mean_radius * scenario.engine.initial_speed))
            capacity = _interp_rows(grid, np.asarray(times, dtype=float), forces)  # (B, 400), x-major
            np.multiply((per(lambda v: v.surfaces * v.mean_radius) * mu0)[:, None], capacity, out=capacity)
            enough = capacity >= per(lambda v: v.hill_holding_torque)[:, None]
            first = np.argmax(enough, axis=1)
            found = enough[np.arange(B), first]
            t_rel = np.where(found, grid[first], float(scenario.pedal.part_b_end))
            if not np.all(t_rel > 0):
                return None  # released at once: a two-point table (LaunchScenario.road_force)
            held = rolling + brake.hold_factor * need
            cols["road"] = {"normal_force": ("table", np.column_stack([np.zeros(B), t_rel, t_rel + brake.duration]),
                                             np.column_stack([held, held, rolling]))}
    if "disc_damper" in parts:
        cols["disc_damper"] = {"stiffness": per(lambda v: v.disc_damper_stiffness),
                               "damping": per(lambda v: v.disc_damper_damping)}
    if "prop_shaft" in parts:
        cols["prop_shaft"] = {"stiffness": per(lambda v: v.prop_shaft_stiffness),
                              "damping": per(lambda v: v.prop_shaft_damping)}
    if "grade" in parts:
        cols["grade"] = {"torque": ("constant", per(lambda v: -v.grade_torque))}
    if "*" in parts:  # _wheel_end's values
        v0 = vehicles[0]
        if any((v.tyre_stiffness is None) != (v0.tyre_stiffness is None) or v.tyre_road_contact != v0.tyre_road_contact
               for v in vehicles):
            return None
        contact, tyre = v0.tyre_road_contact, v0.tyre_stiffness is not None
        driven = per(lambda v: 0.5 * v.wheel_inertia)
        cols["half_shafts"] = {"stiffness": per(lambda v: v.half_shaft_stiffness),
                               "damping": per(lambda v: v.half_shaft_damping)}
        if tyre:
            tread = per(lambda v: v.tread_inertia_share * (0.5 * v.wheel_inertia)) if contact else np.zeros(B)
            cols["wheels"] = {"J": driven - tread}
            cols["tyre"] = {"stiffness": per(lambda v: v.tyre_stiffness),
                            "damping": per(lambda v: v.tyre_damping or 0.0)}
            if contact:
                cols["tread"] = {"J": tread}
        elif contact:
            cols["wheels"] = {"J": driven}
        if contact:
            contact_comp = comps.get("tyre_road")
            if contact_comp is None or type(contact_comp.normal_force) is not Constant:
                return None
            cols["tyre_road"] = {"normal_force": ("constant", per(lambda v: v.driven_axle_load))}
        cols["vehicle"] = {"J": per(lambda v: v.vehicle_node_inertia)}
    if any(name not in comps for name in cols):
        return None
    return cols


def _wheel_end(v: VehicleParameters) -> list:
    """Half shafts to the vehicle node: rigid, compliant (``tyre``), with or without the
    tyre-road contact (:func:`vehicle_network` Notes)."""
    from judderlab.drivetrain import Clutch, Constant, Inertia, SpringDamper
    from judderlab.friction.laws import LinearFriction

    driven = 0.5 * v.wheel_inertia
    comps = []
    if v.tyre_stiffness is None and not v.tyre_road_contact:
        return [SpringDamper("half_shafts", "axle", "vehicle", v.half_shaft_stiffness, v.half_shaft_damping),
                Inertia("vehicle", v.vehicle_node_inertia)]
    comps.append(SpringDamper("half_shafts", "axle", "wheels", v.half_shaft_stiffness, v.half_shaft_damping))
    contact_node = "wheels"
    if v.tyre_stiffness is not None:
        tread = v.tread_inertia_share * driven if v.tyre_road_contact else 0.0
        comps.append(Inertia("wheels", driven - tread))
        if v.tyre_road_contact:
            comps += [SpringDamper("tyre", "wheels", "tread", v.tyre_stiffness, v.tyre_damping or 0.0),
                      Inertia("tread", tread)]
            contact_node = "tread"
        else:
            comps.append(SpringDamper("tyre", "wheels", "vehicle", v.tyre_stiffness, v.tyre_damping or 0.0))
    else:
        comps.append(Inertia("wheels", driven))
    if v.tyre_road_contact:
        comps.append(Clutch("tyre_road", contact_node, "vehicle", Constant(v.driven_axle_load),
                            LinearFriction(v.road_friction), v.wheel_radius, surfaces=1))
    comps.append(Inertia("vehicle", v.vehicle_node_inertia))
    return comps
