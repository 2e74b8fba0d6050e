"""Measured launches predicted by the vehicle model: which friction law each launch
slipped on, and the simulated amplitude and frequency.

Shared by ``judderlab calibrate`` (:mod:`judderlab.vehicle.calibrate`) and the validation
table of docs/vehicle.md (:mod:`judderlab.vehicle.validation`).

**Which law.** A measured launch (:class:`judderlab.launches.summary.MeasuredLaunch`)
names its material and either the material condition whose law applies (e.g.
``after-cooling-250C``) or its facing temperature. A facing temperature takes the
material's mu(v, T) map (:func:`judderlab.friction.thermal_map.friction_map`: linear
in T between conditions); an after-cooling launch with a stress temperature takes the
after-cooling law of the highest stress condition it reached (within the map's stress
margin). A launch is **not predictable** - and says why - when the material has no
numbers for the condition (the thesis describes it only in words: the material file's
``[omitted]`` table) or when its facing temperature lies more than the map's range
margin (10 K) outside the conditions' temperatures: the model does not extrapolate.

**What is predicted.** Each predictable launch is simulated on
:func:`judderlab.vehicle.launch.simulate_launches` (one batch for every launch and every
vehicle variant asked for at once); the prediction is the launch's largest-cycle
peak-to-peak in the judder band, its frequency and the Table 2 rating, over the rating
window of :mod:`judderlab.vehicle.judder_metrics` (the same as ``judderlab rate``).
A launch that does not finish (the engine runs away, speeds diverge) predicts
:data:`DIVERGED_P2P_MS2`: more than Table 2's worst band.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from judderlab.errors import ModelError

__all__ = ["DIVERGED_P2P_MS2", "LawChoice", "Prediction", "choose_laws", "materials_by_name", "predict_launches"]

DIVERGED_P2P_MS2 = 10.0
"""Amplitude a launch that did not finish stands for: more than Table 2's worst band
(note 4.5, 3.6-4.5 m/s^2) and about what the tyres' adhesion limit bounds a launch to
(thesis Table 2; docs/vehicle.md). [m/s^2]"""


@dataclass(frozen=True)
class LawChoice:
    """The friction law of one measured launch, or why there is none.

    law : FrictionLaw or None; condition : str (the condition or "A..B" blend);
    predictable : bool; reason : str (why not predictable, else "").
    """

    law: object | None
    condition: str
    predictable: bool
    reason: str = ""


@dataclass(frozen=True)
class Prediction:
    """One simulated launch: amplitude [m/s^2], frequency [Hz], Table 2 note and verdict,
    and the engine's status (``ok``, ``diverged``, ...)."""

    p2p_ms2: float | None
    frequency_hz: float | None
    rating_note: float | None
    verdict: str | None
    status: str

    @property
    def p2p_for_fit(self) -> float:
        """The amplitude a fit compares: :data:`DIVERGED_P2P_MS2` for a run that did not
        finish, a floor of 1e-3 m/s^2 (far below any felt judder) so logarithms stay finite. [m/s^2]"""
        if self.status != "ok":
            return DIVERGED_P2P_MS2
        return max(self.p2p_ms2 or 0.0, 1e-3)


def materials_by_name(paths=()) -> dict:
    """Material name -> Material: the files ``paths`` first, then the shipped materials
    (``F6``, ``F8``, ``F9``) not already named."""
    from judderlab.friction.materials import load_material, shipped_material_paths

    out = {}
    for p in paths:
        m = load_material(p)
        out.setdefault(m.name, m)
    for p in shipped_material_paths():
        m = load_material(p)
        out.setdefault(m.name, m)
    return out


def choose_laws(measured, materials: dict) -> list[LawChoice]:
    """The friction law of each measured launch (module docstring)."""
    from judderlab.friction.thermal_map import ExtrapolationWarning, friction_map

    out = []
    maps: dict = {}
    for k, m in enumerate(measured):
        mat = materials.get(m.material)
        if mat is None:
            raise ModelError(f"unknown material {m.material!r}; known: {', '.join(sorted(materials))} "
                             "(give its file with --material)", field=f"launch[{k}].material")
        omitted = dict(mat.omitted)
        if m.condition is not None:
            if m.condition in mat.condition_names:
                out.append(LawChoice(mat.law(m.condition), m.condition, True))
            elif m.condition in omitted:
                out.append(LawChoice(None, m.condition, False,
                                     f"{mat.name} {m.condition}: the thesis gives no numbers ({omitted[m.condition]})"))
            else:
                raise ModelError(f"material {mat.name!r} has no condition {m.condition!r}; known: "
                                 f"{', '.join(mat.condition_names)}", field=f"launch[{k}].condition")
            continue
        fmap = maps.get(mat.name) or maps.setdefault(mat.name, friction_map(mat))
        T = float(m.facing_temperature_c)
        if m.after_cooling:
            stress = m.stress_temperature_c if m.stress_temperature_c is not None else T
            reached = [(x, name, law) for x, name, law in fmap.after_cooling if stress >= x - fmap.stress_margin]
            if reached:
                _, name, law = reached[-1]
                out.append(LawChoice(law, name, True))
                continue
            out.append(LawChoice(None, "after cooling", False,
                                 f"{mat.name}: no after-cooling condition with numbers at or below "
                                 f"{stress:.0f} degC of thermal stress"))
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            law, label, clamped = fmap.law_at(T)
        if clamped:
            lo, hi = fmap.range
            gaps = [name for name in omitted if not name.startswith("after-cooling")]
            why = f"; the thesis gives no numbers for {', '.join(gaps)}" if gaps else ""
            out.append(LawChoice(None, f"{T:.0f} degC", False,
                                 f"{mat.name} at {T:.0f} degC: outside its conditions {lo:.0f}..{hi:.0f} degC "
                                 f"by more than {fmap.range_margin:g} K (no extrapolation){why}"))
            continue
        out.append(LawChoice(law, label, True))
    return out


def predict_launches(vehicles, laws, scenario=None, *, progress=None) -> list[list[Prediction]]:
    """Simulate every law on every vehicle in one batch.

    Parameters
    ----------
    vehicles : sequence of VehicleParameters
        vehicle variants (e.g. the parameter sets of a fit's Jacobian).
    laws : sequence of FrictionLaw
        one per launch.
    scenario : LaunchScenario, optional
        default ``LaunchScenario()``; run for at least 5 s, as ``judderlab vehicle-synth``
        runs the launches of a vehicle test (a slipping after-cooling launch locks up only
        after about 3.3 s).
    progress : callable(done, total), optional

    Returns
    -------
    list (per vehicle) of list (per law) of Prediction
    """
    from judderlab.vehicle.launch import LaunchCase, simulate_launches
    from judderlab.vehicle.scenario import campaign_scenario

    scenario = campaign_scenario(scenario)  # the rule vehicle-synth runs a vehicle test's launches by
    vehicles, laws = list(vehicles), list(laws)
    if not vehicles or not laws:
        return [[] for _ in vehicles]
    cases = [LaunchCase(law, vehicle=v, label=f"v{i}_l{j}") for i, v in enumerate(vehicles) for j, law in enumerate(laws)]
    results = simulate_launches(vehicles[0], cases, scenario, progress=progress)
    out = []
    for i in range(len(vehicles)):
        row = []
        for r in results[i * len(laws):(i + 1) * len(laws)]:
            freq = None if r.judder is None else r.judder.frequency_hz
            row.append(Prediction(
                p2p_ms2=r.accel_p2p_ms2,
                frequency_hz=None if freq is None or not math.isfinite(freq) else float(freq),
                rating_note=None if r.rating is None else r.rating.note,
                verdict=None if r.rating is None else r.rating.verdict, status=r.status))
        out.append(row)
    return out
