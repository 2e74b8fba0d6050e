"""Networks the stability analysis and the maps run on, with their map axes.

``bench``    the judder bench (:func:`judderlab.bench.preset.bench_network`), thesis
             parameters (thesis §5.2, §5.4); default law mu = 0.50 - 0.003 v (Figs. 49/50).
``maucher``  Maucher's simplified driveline (thesis §4.4, Eq. 4.2) with a torsional disc
             damper: motor (prescribed speed) --clutch--> disc J_d --damper spring
             K_d--> gearbox J --driveline K, C--> vehicle (infinite inertia, ground).
             Values are assumptions of a compact car reflected to the gearbox input,
             chosen so that the first mode lies in the 8-12 Hz of Albers & Herbst
             (thesis §4.3): J_d = 0.0054 kg m^2 (the C180 disc, thesis ch. 7), K_d = 600
             N m/rad with 0.15 N m s/rad (the hysteresis of real disc dampers as a
             viscous equivalent), J = 0.05 kg m^2, K = 300 N m/rad, C = 0.08 N m s/rad (inside
             the 0.05-0.10 N m s of real drivelines), 1500 N, r_m = 0.0845 m, i = 2,
             motor 1000 rpm.
The shipped vehicles (``c180``, ...: :func:`judderlab.vehicle.load_vehicle`) are presets of
the same kind, built one layer up by :func:`judderlab.vehicle.stability.analysis_preset`
(this package does not import the vehicle package): their launch network, default law
mu = 0.43 - 0.0015 v (strong judder, thesis ch. 7, Fig. 75), linearisation in the held
part B of the pedal release, and maps of the disc-damper torque over 0.5-1.3 s of the
launch.

For maps the clamp load is ``Product(Constant(F_n), Table((0, t_ramp), (0, 1)))`` -
ramped in ``t_ramp`` then held - so that F_n is one scalar parameter of the batch.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from judderlab.errors import ModelError
from judderlab.units import RPM

__all__ = ["ANALYSIS_PRESETS", "PRESETS", "AnalysisPreset", "MapPreset", "analysis_options", "default_law",
           "maucher_network", "map_preset", "preset_network"]

RAMP = 0.3  # clamp-load ramp of the map networks [s] (the bench protocol's, docs/bench.md)


@dataclass(frozen=True)
class MapPreset:
    """A network for maps: its axes (name -> (dotted path, unit)), column, period, window.

    network : the base Network (linear friction law, scalar clamp load)
    axes : dict name -> (parameter path, unit label)
    column : the oscillating result column whose growth is measured
    frequency_hz : expected frequency of the judder mode (segments of one period) [Hz]
    window : (start, end) analysed time window [s]
    clutch : name of the slipping clutch
    time : linearisation time [s] (None: the window's start)
    clutch_states : clutch states of the linearisation (None: the defaults)
    """

    name: str
    network: object
    axes: dict
    column: str
    frequency_hz: float
    window: tuple
    clutch: str = "clutch"
    time: float | None = None
    clutch_states: dict | None = None


@dataclass(frozen=True)
class AnalysisPreset:
    """A named network of the stability analysis and the maps (one entry of the registry).

    name : the preset's name (``--preset`` of ``stability`` and ``map``)
    default_law : (mu0, gradient) of the linear law used when none is given [-, s/m]
    network : law -> Network
    map : law -> :class:`MapPreset` (the law is linear, or dynamic when ``dynamic_laws``)
    options : keyword arguments of :func:`~judderlab.analysis.stability.critical_slope`
    dynamic_laws : its map also takes a dynamic law (LuGre, Dahl)
    """

    name: str
    default_law: tuple
    network: Callable
    map: Callable
    options: dict = field(default_factory=lambda: {"clutch": "clutch"})
    dynamic_laws: bool = False


def _held_force(force):
    from judderlab.drivetrain import Constant, Product, Table

    return Product((Constant(float(force)), Table((0.0, RAMP), (0.0, 1.0))))


def maucher_network(friction, *, disc_inertia=0.0054, damper_stiffness=600.0, damper_damping=0.15, inertia=0.05,
                    stiffness=300.0, damping=0.08, normal_force=1500.0, mean_radius=0.0845,
                    surfaces=2, motor_speed=1000.0 * RPM):
    """Maucher's two-mass driveline (module docstring); SI units as in the keywords.

    Components: ``motor``, ``clutch`` (motor -> disc), ``disc``, ``damper`` (disc ->
    gearbox, torsional damper springs), ``gearbox``, ``driveline`` (gearbox -> ground,
    stiffness and damping of Eq. 4.2). The normal force may be a number or a Signal [N].
    """
    from judderlab.drivetrain import (
        Clutch,
        Constant,
        Inertia,
        Network,
        SpeedSource,
        SpringDamper,
    )

    return Network((
        SpeedSource("motor", "motor", Constant(float(motor_speed))),
        Clutch("clutch", "motor", "disc", normal_force, friction, float(mean_radius), int(surfaces)),
        Inertia("disc", float(disc_inertia)),
        SpringDamper("damper", "disc", "gearbox", stiffness=float(damper_stiffness),
                     damping=float(damper_damping)),
        Inertia("gearbox", float(inertia)),
        SpringDamper("driveline", "gearbox", "ground", stiffness=float(stiffness), damping=float(damping)),
    ))


def _bench_network(law):
    from judderlab.bench.preset import bench_network

    return bench_network(law)


def _bench_map(law) -> MapPreset:
    from judderlab.bench.preset import BenchParameters, bench_network, natural_frequency
    from judderlab.friction.dynamic import is_dynamic

    p = BenchParameters()
    net = bench_network(law, p, normal_force=_held_force(p.normal_force))
    axes = {"damping": ("brake.damping", "N m s/rad"), "gradient": ("clutch.friction.gradient", "s/m"),
            "force": ("clutch.normal_force.terms.0.value", "N"), "stiffness": ("bar.stiffness", "N m/rad"),
            "inertia": ("disc.J", "kg m^2"), "speed": ("motor.speed.value", "rad/s")}
    if is_dynamic(law):  # no gradient to vary; the law's own parameters instead
        del axes["gradient"]
        names = ("sigma0", "sigma1", "sigma2", "coulomb", "static") if law.kind == "lugre" else ("coulomb",)
        units = {"sigma0": "1/m", "sigma1": "s/m", "sigma2": "s/m"}
        axes.update({k: (f"clutch.friction.{k}", units.get(k, "-")) for k in names})
    return MapPreset("bench", net, axes, "disc.phi", natural_frequency(p), (RAMP + 0.1, RAMP + 2.0))


def _maucher_network(law):
    from judderlab.drivetrain import Table

    return maucher_network(law, normal_force=Table((0.0, RAMP), (0.0, 1500.0)))


def _maucher_map(law) -> MapPreset:
    from judderlab.analysis.linear import linear_modes

    net = maucher_network(law, normal_force=_held_force(1500.0))
    f1 = linear_modes(net, time=RAMP)[0].frequency_hz
    axes = {"damping": ("driveline.damping", "N m s/rad"), "gradient": ("clutch.friction.gradient", "s/m"),
            "force": ("clutch.normal_force.terms.0.value", "N"),
            "damper_stiffness": ("damper.stiffness", "N m/rad"), "disc_inertia": ("disc.J", "kg m^2"),
            "damper_damping": ("damper.damping", "N m s/rad"),
            "stiffness": ("driveline.stiffness", "N m/rad"), "inertia": ("gearbox.J", "kg m^2"),
            "speed": ("motor.speed.value", "rad/s")}
    return MapPreset("maucher", net, axes, "gearbox.phi", f1, (RAMP + 0.2, RAMP + 2.5))


ANALYSIS_PRESETS: dict[str, AnalysisPreset] = {
    "bench": AnalysisPreset("bench", (0.5, -0.003), _bench_network, _bench_map, dynamic_laws=True),
    "maucher": AnalysisPreset("maucher", (0.5, -0.003), _maucher_network, _maucher_map),
}
"""The analysis-level presets by name (module docstring); a new one is one more entry."""

PRESETS = tuple(ANALYSIS_PRESETS)


def _preset(preset) -> AnalysisPreset:
    if isinstance(preset, AnalysisPreset):
        return preset
    if preset not in ANALYSIS_PRESETS:
        raise ModelError(f"unknown preset {preset!r}; expected one of {', '.join(PRESETS)} (a shipped vehicle: "
                         "judderlab.vehicle.stability)", field="preset")
    return ANALYSIS_PRESETS[preset]


def default_law(preset):
    """The linear law a preset (a name or an :class:`AnalysisPreset`) runs with when none is given."""
    from judderlab.friction.laws import LinearFriction

    return LinearFriction(*_preset(preset).default_law)


def analysis_options(preset) -> dict:
    """Keyword arguments of :func:`~judderlab.analysis.stability.critical_slope` for a preset:
    bench, maucher: the clutch ``clutch`` at full clamp load (the default time)."""
    return dict(_preset(preset).options)


def preset_network(preset, law=None):
    """The network of a preset (a name or an :class:`AnalysisPreset`) with ``law`` (default
    :func:`default_law`)."""
    entry = _preset(preset)
    return entry.network(default_law(entry) if law is None else law)


def map_preset(preset, law=None) -> MapPreset:
    """The map set-up of a preset: the network with a linear law and a scalar clamp load.

    ``law`` must be linear (mu0 + gradient v) so that ``gradient`` is an axis; default
    :func:`default_law`. The bench preset also takes a dynamic law (LuGre, Dahl): its
    map runs on the batch kernel's dynamic-law scheme and has the law's parameters as
    axes (``sigma0``, ``sigma1``, ... for LuGre) instead of ``gradient``.
    """
    from judderlab.friction.dynamic import is_dynamic
    from judderlab.friction.laws import LinearFriction

    entry = _preset(preset)
    law = default_law(entry) if law is None else law
    if not isinstance(law, LinearFriction) and not (is_dynamic(law) and entry.dynamic_laws):
        raise ModelError("maps vary the friction gradient of a linear law mu0 + gradient v (the bench preset also "
                         f"takes a dynamic law, LuGre or Dahl); got a {getattr(law, 'kind', type(law).__name__)} law",
                         field="law")
    return entry.map(law)
