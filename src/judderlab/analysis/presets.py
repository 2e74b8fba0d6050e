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
``c180``     the Mercedes-Benz C180 launch (:mod:`judderlab.vehicle.preset`);
             default law mu = 0.43 - 0.0015 v (strong judder, thesis ch. 7, Fig. 75).
             Its maps measure the disc-damper torque over 0.5-1.3 s of the launch (the
             clutch slipping in the held part B, the car rolling, before lock-up) and
             linearise as :func:`analysis_options` says.

For maps the clamp load is ``Product(Constant(F_n), Table((0, t_ramp), (0, 1)))`` -
ramped in ``t_ramp`` then held - so that F_n is one scalar parameter of the batch.
"""

from __future__ import annotations

from dataclasses import dataclass

from judderlab.errors import ModelError
from judderlab.units import RPM

__all__ = ["PRESETS", "MapPreset", "default_law", "map_preset", "preset_network"]

PRESETS = ("bench", "maucher", "c180")
RAMP = 0.3  # clamp-load ramp of the map networks [s] (the bench protocol's, docs/bench.md)


def default_law(preset: str):
    from judderlab.friction.laws import LinearFriction

    return LinearFriction(0.43, -0.0015) if preset == "c180" else LinearFriction(0.5, -0.003)


def _c180_network(law):
    try:
        from judderlab.vehicle.preset import c180, vehicle_network
    except ImportError:
        raise ModelError("the c180 preset needs judderlab.vehicle.preset, which is not "
                         "installed in this version", field="--preset") from None
    return vehicle_network(c180(), law)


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


def analysis_options(preset: str) -> dict:
    """Keyword arguments of :func:`~judderlab.analysis.stability.critical_slope` for a preset.

    bench, maucher: the clutch ``clutch`` at full clamp load (the default time).
    c180: the clutch during the held part B of the pedal release (t = part B end +
    0.35 s = 0.5 s, the car already rolling), with the ``road`` brake "slipping" - the
    car moves and its Coulomb rolling resistance (mu' = 0) adds no damping; left at its
    default the road brake would be "stuck" (the car at rest at t = 0) and pin the
    vehicle inertia to ground.
    """
    if preset == "c180":
        from judderlab.vehicle.scenario import LaunchScenario

        return {"clutch": "clutch", "time": LaunchScenario().pedal.part_b_end + 0.35,
                "clutch_states": {"road": "slipping", "tyre_road": "stuck"}}
    return {"clutch": "clutch"}


def preset_network(preset: str, law=None):
    """The network of a preset (module docstring) with ``law`` (default :func:`default_law`)."""
    law = default_law(preset) if law is None else law
    if preset == "bench":
        from judderlab.bench.preset import bench_network

        return bench_network(law)
    if preset == "maucher":
        from judderlab.drivetrain import Table

        return maucher_network(law, normal_force=Table((0.0, RAMP), (0.0, 1500.0)))
    if preset == "c180":
        return _c180_network(law)
    raise ModelError(f"unknown preset {preset!r}; expected one of {', '.join(PRESETS)}", field="--preset")


def map_preset(preset: str, law=None) -> MapPreset:
    """The map set-up of a preset: the network with a linear law and a scalar clamp load.

    ``law`` must be linear (mu0 + slope v) so that ``slope`` is an axis; default
    :func:`default_law`. The bench preset also takes a dynamic law (LuGre, Dahl): its
    map runs on the batch kernel's dynamic-law scheme and has the law's parameters as
    axes (``sigma0``, ``sigma1``, ... for LuGre) instead of ``slope``.
    """
    from judderlab.friction.dynamic import is_dynamic
    from judderlab.friction.laws import LinearFriction

    law = default_law(preset) if law is None else law
    dynamic = is_dynamic(law)
    if not isinstance(law, LinearFriction) and not (dynamic and preset == "bench"):
        raise ModelError("maps vary the friction gradient of a linear law mu0 + slope v (the bench preset also "
                         f"takes a dynamic law, LuGre or Dahl); got a {getattr(law, 'kind', type(law).__name__)} law",
                         field="--law")
    if preset == "bench":
        from judderlab.bench.preset import (
            BenchParameters,
            bench_network,
            natural_frequency,
        )

        p = BenchParameters()
        net = bench_network(law, p, normal_force=_held_force(p.normal_force))
        axes = {"damping": ("brake.damping", "N m s/rad"), "slope": ("clutch.friction.gradient", "s/m"),
                "force": ("clutch.normal_force.terms.0.value", "N"), "stiffness": ("bar.stiffness", "N m/rad"),
                "inertia": ("disc.J", "kg m^2"), "speed": ("motor.speed.value", "rad/s")}
        if dynamic:  # no gradient to vary; the law's own parameters instead
            del axes["slope"]
            names = ("sigma0", "sigma1", "sigma2", "coulomb", "static") if law.kind == "lugre" else ("coulomb",)
            units = {"sigma0": "1/m", "sigma1": "s/m", "sigma2": "s/m"}
            axes.update({k: (f"clutch.friction.{k}", units.get(k, "-")) for k in names})
        return MapPreset("bench", net, axes, "disc.phi", natural_frequency(p), (RAMP + 0.1, RAMP + 2.0))
    if preset == "maucher":
        net = maucher_network(law, normal_force=_held_force(1500.0))
        from judderlab.analysis.linear import linear_modes

        f1 = linear_modes(net, time=RAMP)[0].frequency_hz
        axes = {"damping": ("driveline.damping", "N m s/rad"), "slope": ("clutch.friction.gradient", "s/m"),
                "force": ("clutch.normal_force.terms.0.value", "N"),
                "damper_stiffness": ("damper.stiffness", "N m/rad"), "disc_inertia": ("disc.J", "kg m^2"),
                "damper_damping": ("damper.damping", "N m s/rad"),
                "stiffness": ("driveline.stiffness", "N m/rad"), "inertia": ("gearbox.J", "kg m^2"),
                "speed": ("motor.speed.value", "rad/s")}
        return MapPreset("maucher", net, axes, "gearbox.phi", f1, (RAMP + 0.2, RAMP + 2.5))
    if preset == "c180":
        from judderlab.analysis.stability import critical_slope

        net = _c180_network(law)
        opts = analysis_options("c180")
        f1 = critical_slope(net, **opts).modes
        osc = [m for m in f1 if m.damped_frequency_hz > 0]
        axes = {"slope": ("clutch.friction.gradient", "s/m"),
                "damper_stiffness": ("disc_damper.stiffness", "N m/rad"),
                "damper_damping": ("disc_damper.damping", "N m s/rad"), "disc_inertia": ("disc.J", "kg m^2"),
                "damping": ("prop_shaft.damping", "N m s/rad"), "stiffness": ("prop_shaft.stiffness", "N m/rad"),
                "gearbox_inertia": ("gearbox.J", "kg m^2"), "half_shaft_damping": ("half_shafts.damping", "N m s/rad")}
        # the launch: clutch slipping in the held part B, the car rolling, before lock-up
        return MapPreset("c180", net, axes, "disc_damper.tau", osc[0].frequency_hz if osc else 10.0, (0.5, 1.3),
                         time=opts["time"], clutch_states=opts["clutch_states"])
    raise ModelError(f"unknown preset {preset!r}; expected one of {', '.join(PRESETS)}", field="--preset")
