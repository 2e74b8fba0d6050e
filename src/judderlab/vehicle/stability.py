"""The shipped vehicles as presets of the stability analysis and the maps.

A vehicle (a shipped preset name such as ``"c180"``, or a vehicle file; one registry:
:func:`judderlab.vehicle.load_vehicle`) becomes an
:class:`~judderlab.analysis.presets.AnalysisPreset`: its launch network
(:func:`judderlab.vehicle.preset.vehicle_network`), the default law mu = 0.43 - 0.0015 v
(strong judder, thesis ch. 7, Fig. 75), the linearisation in the held part B of the pedal
release (:func:`launch_analysis_options`) and maps of the disc-damper torque over
0.5-1.3 s of the launch (the clutch slipping in part B, the car rolling, before lock-up).

:func:`analysis_preset` looks a name up among the analysis presets
(:data:`judderlab.analysis.presets.ANALYSIS_PRESETS`: ``bench``, ``maucher``) first, then
among the vehicles; :func:`preset_network`, :func:`analysis_options`, :func:`map_preset`
and :func:`default_law` take either. This module sits above :mod:`judderlab.analysis`
(which does not import the vehicle package).
"""

from __future__ import annotations

from judderlab.analysis.presets import ANALYSIS_PRESETS, AnalysisPreset, MapPreset
from judderlab.analysis import presets as _analysis

__all__ = ["LAUNCH_DEFAULT_LAW", "analysis_options", "analysis_preset", "default_law", "launch_analysis_options",
           "map_preset", "preset_network", "vehicle_analysis_preset"]

LAUNCH_DEFAULT_LAW = (0.43, -0.0015)
"""(mu0, gradient) of a vehicle preset's default law [-, s/m]: strong judder (thesis ch. 7, Fig. 75)."""


def launch_analysis_options(scenario=None) -> dict:
    """Keyword arguments of :func:`~judderlab.analysis.stability.critical_slope` for a launch.

    The clutch during the held part B of the pedal release (t = part B end + 0.35 s =
    0.5 s for the default scenario, the car already rolling), with the ``road`` brake
    "slipping" - the car moves and its Coulomb rolling resistance (mu' = 0) adds no
    damping; left at its default the road brake would be "stuck" (the car at rest at
    t = 0) and pin the vehicle inertia to ground.
    """
    from judderlab.vehicle.scenario import LaunchScenario

    scenario = LaunchScenario() if scenario is None else scenario
    return {"clutch": "clutch", "time": scenario.pedal.part_b_end + 0.35,
            "clutch_states": {"road": "slipping", "tyre_road": "stuck"}}


def vehicle_analysis_preset(name_or_path) -> AnalysisPreset:
    """The analysis preset of a vehicle (a shipped preset name or a vehicle file)."""
    from judderlab.vehicle.preset import load_vehicle, vehicle_network

    vehicle = load_vehicle(name_or_path)
    label = str(name_or_path).strip().lower() if isinstance(name_or_path, str) else vehicle.name
    options = launch_analysis_options()

    def network(law):
        return vehicle_network(vehicle, law)

    def launch_map(law) -> MapPreset:
        from judderlab.analysis.stability import critical_slope

        net = network(law)
        osc = [m for m in critical_slope(net, **options).modes if m.damped_frequency_hz > 0]
        axes = {"gradient": ("clutch.friction.gradient", "s/m"),
                "damper_stiffness": ("disc_damper.stiffness", "N m/rad"),
                "damper_damping": ("disc_damper.damping", "N m s/rad"), "disc_inertia": ("disc.J", "kg m^2"),
                "damping": ("prop_shaft.damping", "N m s/rad"), "stiffness": ("prop_shaft.stiffness", "N m/rad"),
                "gearbox_inertia": ("gearbox.J", "kg m^2"),
                "half_shaft_damping": ("half_shafts.damping", "N m s/rad")}
        # the launch: clutch slipping in the held part B, the car rolling, before lock-up
        return MapPreset(label, net, axes, "disc_damper.tau", osc[0].frequency_hz if osc else 10.0, (0.5, 1.3),
                         time=options["time"], clutch_states=options["clutch_states"])

    return AnalysisPreset(label, LAUNCH_DEFAULT_LAW, network, launch_map, options=options)


def analysis_preset(preset) -> AnalysisPreset:
    """An analysis preset by name (``bench``, ``maucher``), else a vehicle (``c180``, a file)."""
    if isinstance(preset, AnalysisPreset):
        return preset
    if isinstance(preset, str) and preset in ANALYSIS_PRESETS:
        return ANALYSIS_PRESETS[preset]
    return vehicle_analysis_preset(preset)


def default_law(preset):
    """The linear law the preset runs with when none is given."""
    return _analysis.default_law(analysis_preset(preset))


def analysis_options(preset) -> dict:
    """Keyword arguments of :func:`~judderlab.analysis.stability.critical_slope` for the preset."""
    return _analysis.analysis_options(analysis_preset(preset))


def preset_network(preset, law=None):
    """The network of the preset with ``law`` (default :func:`default_law`)."""
    return _analysis.preset_network(analysis_preset(preset), law)


def map_preset(preset, law=None) -> MapPreset:
    """The map set-up of the preset (:func:`judderlab.analysis.presets.map_preset`)."""
    return _analysis.map_preset(analysis_preset(preset), law)
