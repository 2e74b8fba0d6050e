"""Measured launches as data: one record per launch, from a campaign-summary file or a
rated recording.

A **campaign-summary file** is what a vehicle test report gives when the recordings are
not at hand: per launch the material, its condition or facing temperature, and the
judder amplitude as a number ("about 2.5 m/s^2"), a bound ("< 0.5", "> 2") or
``"none"`` (no judder felt). The thesis's own vehicle tests (ch. 8 and its Annex) ship
in this form as ``judderlab/vehicle/data/gregori2010_vehicle_tests.toml``
(:func:`thesis_vehicle_tests`)::

    [campaign]
    name = "..."                 # optional, with description, source, vehicle (a preset name)
    calibration = 2.25           # facing / housing temperature (thesis ch. 8), default 2.25
    uncertainty = 0.2            # relative 1-sigma of an "about" amplitude, default 0.2

    [[launch]]
    label = "F6 after cooling"
    material = "F6"              # a material name (shipped, or given with --material)
    condition = "after-cooling-250C"   # or facing_temperature / housing_temperature
    accel_p2p = "2.5 m/s^2"      # "none", "< 0.5 m/s^2", "> 2 m/s^2", or a number in m/s^2
    frequency = "10 Hz"          # optional
    uncertainty = 0.2            # optional, overrides the campaign's
    source = "ch. 8 ..."         # where the value is printed
    note = "..."                 # optional

``"none"`` means no judder was felt: an amplitude below :data:`NONE_BELOW_MS2`
(1.0 m/s^2: passengers feel judder above about 1 m/s^2, thesis §2.1 after Albers &
Herbst; Table 2 note 2, "noticed by an expert user", ends there).

:func:`measured_from_rated` turns the rated launches of recordings
(:func:`judderlab.launches.campaign.rate_recording`) into the same records, so that
``judderlab calibrate`` takes either.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from importlib import resources
from os import PathLike
from pathlib import Path

from judderlab.errors import ModelError

__all__ = [
    "NONE_BELOW_MS2",
    "CampaignSummary",
    "MeasuredLaunch",
    "load_summary",
    "measured_from_rated",
    "parse_amplitude",
    "thesis_vehicle_tests",
]

NONE_BELOW_MS2 = 1.0
"""Upper bound of an amplitude reported as "none" (no judder felt). [m/s^2]"""
DEFAULT_UNCERTAINTY = 0.2
"""Relative 1-sigma uncertainty of an amplitude read as "about X" off a plot. [-]"""
RECORDING_UNCERTAINTY = 0.05
"""Relative 1-sigma uncertainty of an amplitude rated from a recording (the sensor noise
and the cycle-to-cycle scatter of the largest cycle, a few per cent). [-]"""
DEFAULT_CALIBRATION = 2.25
"""Facing (pressure-plate) / housing temperature, the thesis's calibration (ch. 8). [-]"""


@dataclass(frozen=True)
class MeasuredLaunch:
    """One measured launch: what the car did and what friction it slipped on.

    Attributes
    ----------
    label : str
    material : str
        material name (its file gives the law).
    p2p_ms2 : float or None
        the amplitude measured ("about"), largest cycle peak-to-peak in the judder band. [m/s^2]
    below_ms2, above_ms2 : float or None
        bounds: the amplitude was below / above this. [m/s^2]
    frequency_hz : float or None
        judder frequency, when measured. [Hz]
    condition : str or None
        the material condition whose law applies (e.g. ``after-cooling-250C``).
    facing_temperature_c, housing_temperature_c : float or None
        facing (pressure plate) and clutch-housing temperature. [degC]
    after_cooling : bool
        the launch followed a cooling pause after thermal stress.
    stress_temperature_c : float or None
        with ``after_cooling`` and no ``condition``: the highest facing temperature
        before the cooling. [degC]
    uncertainty : float
        relative 1-sigma uncertainty of ``p2p_ms2`` (and the softness of a bound). [-]
    source, note : str
    """

    label: str
    material: str
    p2p_ms2: float | None = None
    below_ms2: float | None = None
    above_ms2: float | None = None
    frequency_hz: float | None = None
    condition: str | None = None
    facing_temperature_c: float | None = None
    housing_temperature_c: float | None = None
    after_cooling: bool = False
    stress_temperature_c: float | None = None
    uncertainty: float = DEFAULT_UNCERTAINTY
    source: str = ""
    note: str = ""

    @property
    def amplitude_text(self) -> str:
        """The amplitude as reported: "2.5", "< 1", "> 2" [m/s^2]."""
        if self.p2p_ms2 is not None:
            return f"{self.p2p_ms2:.3g}"
        if self.below_ms2 is not None and self.above_ms2 is not None:
            return f"{self.above_ms2:.3g}-{self.below_ms2:.3g}"
        if self.below_ms2 is not None:
            return f"< {self.below_ms2:.3g}"
        if self.above_ms2 is not None:
            return f"> {self.above_ms2:.3g}"
        return "-"

    def to_dict(self) -> dict:
        from dataclasses import asdict

        return asdict(self)


@dataclass(frozen=True)
class CampaignSummary:
    """A campaign-summary file's contents (module docstring)."""

    launches: tuple
    name: str = ""
    description: str = ""
    source: str = ""
    vehicle: str | None = None
    calibration: float = DEFAULT_CALIBRATION
    file: str | None = None


_AMPLITUDE = re.compile(r"^\s*(<|>|<=|>=|~|about|ca\.?)?\s*(.+?)\s*$", re.IGNORECASE)


def parse_amplitude(raw, *, field: str = "accel_p2p", file=None) -> tuple[float | None, float | None, float | None]:
    """(value, below, above) of an amplitude entry [m/s^2]: a number (m/s^2), a unit
    string, ``"none"`` (below :data:`NONE_BELOW_MS2`), ``"< X"`` or ``"> X"``."""
    from judderlab.units import to_si

    if isinstance(raw, bool) or raw is None:
        raise ModelError(f"expected an amplitude (m/s^2, 'none', '< X', '> X'), got {raw!r}", file=file, field=field)
    if isinstance(raw, (int, float)):
        x = to_si(raw, "acceleration", field=field, file=file)
        kind = None
    elif isinstance(raw, str):
        text = raw.strip()
        if text.lower() == "none":
            return None, NONE_BELOW_MS2, None
        m = _AMPLITUDE.match(text)
        kind = (m.group(1) or "").lower() if m else ""
        number = m.group(2) if m else text
        x = to_si(number if re.search(r"[a-zA-Z]", number) else float(_number(number, field, file)),
                  "acceleration", field=field, file=file)
    else:
        raise ModelError(f"expected an amplitude (m/s^2, 'none', '< X', '> X'), got {raw!r}", file=file, field=field)
    if not (math.isfinite(x) and x >= 0):
        raise ModelError(f"expected an amplitude >= 0, got {raw!r}", file=file, field=field)
    if kind in ("<", "<="):
        return None, x, None
    if kind in (">", ">="):
        return None, None, x
    return x, None, None


def _number(text, field, file):
    try:
        return float(text)
    except ValueError:
        raise ModelError(f"expected an amplitude (a number in m/s^2, a unit string, 'none', '< X' or '> X'), "
                         f"got {text!r}", file=file, field=field) from None


_LAUNCH_KEYS = {"label", "material", "condition", "facing_temperature", "housing_temperature", "after_cooling",
                "stress_temperature", "accel_p2p", "frequency", "uncertainty", "source", "note"}
_CAMPAIGN_KEYS = {"name", "description", "source", "vehicle", "calibration", "uncertainty"}


def parse_summary(data: dict, *, file=None) -> CampaignSummary:
    """A :class:`CampaignSummary` from a parsed summary file (module docstring)."""
    from judderlab.units import to_si

    unknown = sorted(set(data) - {"campaign", "launch"})
    if unknown:
        raise ModelError("unknown table; expected [campaign] and [[launch]]", file=file, field=unknown[0])
    head = data.get("campaign", {})
    if not isinstance(head, dict):
        raise ModelError("expected a table [campaign]", file=file, field="campaign")
    bad = sorted(set(head) - _CAMPAIGN_KEYS)
    if bad:
        raise ModelError(f"unknown key; expected one of: {', '.join(sorted(_CAMPAIGN_KEYS))}", file=file,
                         field=f"campaign.{bad[0]}")
    calibration = _positive(head.get("calibration", DEFAULT_CALIBRATION), "campaign.calibration", file)
    sigma = _positive(head.get("uncertainty", DEFAULT_UNCERTAINTY), "campaign.uncertainty", file)
    rows = data.get("launch")
    if not isinstance(rows, list) or not rows:
        raise ModelError("expected at least one [[launch]] table", file=file, field="launch")
    out = []
    for k, row in enumerate(rows):
        where = f"launch[{k}]"
        if not isinstance(row, dict):
            raise ModelError("expected a table", file=file, field=where)
        bad = sorted(set(row) - _LAUNCH_KEYS)
        if bad:
            raise ModelError(f"unknown key; expected one of: {', '.join(sorted(_LAUNCH_KEYS))}", file=file,
                             field=f"{where}.{bad[0]}")
        for key in ("material", "accel_p2p"):
            if key not in row:
                raise ModelError("missing key", file=file, field=f"{where}.{key}")
        text = {key: row.get(key, "") for key in ("label", "material", "condition", "source", "note")}
        for key, value in text.items():
            if not isinstance(value, str):
                raise ModelError(f"expected text, got {value!r}", file=file, field=f"{where}.{key}")
        value, below, above = parse_amplitude(row["accel_p2p"], field=f"{where}.accel_p2p", file=file)
        temps = {key: (None if key not in row else
                       to_si(row[key], "temperature", field=f"{where}.{key}", file=file))
                 for key in ("facing_temperature", "housing_temperature", "stress_temperature")}
        if temps["facing_temperature"] is None and temps["housing_temperature"] is not None:
            temps["facing_temperature"] = calibration * temps["housing_temperature"]
        after = row.get("after_cooling", False)
        if not isinstance(after, bool):
            raise ModelError(f"expected true or false, got {after!r}", file=file, field=f"{where}.after_cooling")
        condition = text["condition"] or None
        if condition is None and temps["facing_temperature"] is None:
            raise ModelError("give the condition, the facing_temperature or the housing_temperature",
                             file=file, field=f"{where}.condition")
        if after and condition is None and temps["stress_temperature"] is None:
            raise ModelError("an after-cooling launch needs its condition or stress_temperature", file=file,
                             field=f"{where}.stress_temperature")
        freq = None if "frequency" not in row else to_si(row["frequency"], "frequency", field=f"{where}.frequency",
                                                          file=file)
        out.append(MeasuredLaunch(
            label=text["label"] or f"launch{k + 1}", material=text["material"], p2p_ms2=value, below_ms2=below,
            above_ms2=above, frequency_hz=freq, condition=condition,
            facing_temperature_c=temps["facing_temperature"], housing_temperature_c=temps["housing_temperature"],
            after_cooling=after or bool(condition and condition.startswith("after-cooling")),
            stress_temperature_c=temps["stress_temperature"],
            uncertainty=_positive(row.get("uncertainty", sigma), f"{where}.uncertainty", file),
            source=text["source"], note=text["note"]))
    for key in ("name", "description", "source", "vehicle"):
        if key in head and not isinstance(head[key], str):
            raise ModelError(f"expected text, got {head[key]!r}", file=file, field=f"campaign.{key}")
    return CampaignSummary(launches=tuple(out), name=head.get("name", ""), description=head.get("description", ""),
                           source=head.get("source", ""), vehicle=head.get("vehicle"), calibration=calibration,
                           file=None if file is None else str(file))


def _positive(raw, field, file) -> float:
    if isinstance(raw, bool) or not isinstance(raw, (int, float)) or not (math.isfinite(raw) and raw > 0):
        raise ModelError(f"expected a number > 0, got {raw!r}", file=file, field=field)
    return float(raw)


def load_summary(path: str | PathLike[str]) -> CampaignSummary:
    """Read a campaign-summary TOML file (module docstring)."""
    from judderlab.tomlfile import read_toml

    p = Path(path)
    return parse_summary(read_toml(p, what="campaign-summary"), file=p)


def thesis_vehicle_tests() -> CampaignSummary:
    """The thesis's vehicle tests (ch. 8, Annex) as a campaign summary (shipped data)."""
    ref = resources.files("judderlab.vehicle") / "data" / "gregori2010_vehicle_tests.toml"
    with resources.as_file(ref) as path:
        summary = load_summary(path)
    from dataclasses import replace

    return replace(summary, file="judderlab/vehicle/data/gregori2010_vehicle_tests.toml")


def measured_from_rated(rated, material, *, uncertainty: float = RECORDING_UNCERTAINTY) -> list[MeasuredLaunch]:
    """Measured launches of rated recordings (:class:`~judderlab.launches.campaign.RatedRecording`,
    one or a sequence, in the order driven), rated launches only.

    Parameters
    ----------
    rated : RatedRecording or sequence of them
    material : Material
        the facings the launches were driven on.
    uncertainty : float
        relative 1-sigma of each rated amplitude. [-]

    Notes
    -----
    The facing temperature is the rating's. Which launches follow the material's
    after-cooling law is decided along the whole temperature history of the campaign by
    :func:`judderlab.friction.thermal_map.facing_states`, the rule ``judderlab vehicle-synth``
    drives its facings by (a facing stressed at X and then cooled below 100 degC follows
    the after-cooling law of X until it is heated again); such launches name that
    condition. Launches without a facing temperature are left out.
    """
    import numpy as np

    from judderlab.friction.thermal_map import facing_states, friction_map

    recordings = list(rated) if isinstance(rated, (list, tuple)) else [rated]
    launches = [(rec, launch) for rec in recordings for launch in rec.launches if launch.face_temp_c is not None]
    if not launches:
        return []
    fmap = friction_map(material)
    faces = np.array([launch.face_temp_c for _, launch in launches], dtype=float)
    applies, _ = facing_states(faces, fmap.stress_temperatures, cooled_below=fmap.cooled_below,
                               stress_margin=fmap.stress_margin)
    out = []
    for (rec, launch), state in zip(launches, applies.tolist()):
        if not (launch.rated and launch.accel_p2p_ms2 is not None):
            continue
        condition = fmap.after_cooling[state][1] if state >= 0 else None
        out.append(MeasuredLaunch(
            label=f"{Path(rec.file).name}#{launch.number}", material=material.name, p2p_ms2=launch.accel_p2p_ms2,
            frequency_hz=launch.frequency_hz, condition=condition, facing_temperature_c=launch.face_temp_c,
            housing_temperature_c=launch.housing_temp_c, after_cooling=condition is not None,
            uncertainty=uncertainty, source=f"rated from {rec.file}"))
    return out
