"""Condition grouping: which engagements of a record belong to which test condition.

The thesis measures each facing at about 60, 150 and 250 °C and *after cooling* from
150 and 250 °C (thermal stress, then cool-down; thesis §5.3 and the ch. 6 introduction). A record either carries a
condition label channel, or the condition has to be recognised from the temperature.

Rule (documented, tested; :func:`group_engagements`):

1. **Labels.** When a label is recorded (one per engagement: the label at its closing
   sample, see :func:`engagement_labels`), engagements are grouped by label; an empty
   label leaves the engagement unassigned. Temperatures are not looked at.
2. **Temperature bands.** Otherwise each engagement is judged on its start temperature
   T (pressure plate at closing) against the targets (60, 150, 250 °C by default): it
   is in the band of target t when |T - t| <= ``band`` (± 15 K by default; bands must
   not overlap, i.e. targets at least 2 * band apart). Condition name ``"<t>C"``
   (``"60C"``, ``"150C"``, ``"250C"``, the names of the shipped material files).
3. **After cooling.** Engagements are read in record order. An engagement whose start
   temperature reaches the band of a target hotter than the lowest one
   (T >= t - band) is a *hot phase* of the hottest such target, the most recent hot
   phase is remembered. An engagement whose start temperature is back at or below the
   lowest band (T <= t_lowest + band) after a hot phase of target t_h is
   ``"after-cooling-<t_h>C"`` (the thesis's "after cooling from 150/250 °C"), even if
   colder than the lowest band. Before any hot phase it is ``"<t_lowest>C"`` if in that
   band. ``after_cooling=False`` switches this off (rule 2 only).
4. Anything else (between bands, or colder than the lowest band before any hot phase,
   or a non-finite temperature) is **unassigned**, reported with its reason, never
   dropped silently and never fitted.

Engagements during the cool-down that fall in an intermediate band (e.g. 150 °C on the
way down from 250 °C) count as that band's condition: the start temperature is all the
rule sees. Record a label channel when the programme says otherwise.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from judderlab.errors import IdentificationError

__all__ = ["DEFAULT_TARGETS", "DEFAULT_BAND", "Grouping", "condition_metadata", "engagement_labels",
           "group_engagements"]

DEFAULT_TARGETS = (60.0, 150.0, 250.0)  # [degC] thesis §5.3
DEFAULT_BAND = 15.0  # [K] half-width of a temperature band **[assumption]**, the thesis says "about"

_AFTER = re.compile(r"after[-_ ]?cooling[-_ ]?(?:from[-_ ]?)?(-?\d+(?:\.\d+)?)\s*(?:C|degC|°C)?$", re.I)
_TEMP = re.compile(r"(-?\d+(?:\.\d+)?)\s*(?:C|degC|°C)$", re.I)


@dataclass(frozen=True)
class Grouping:
    """Engagements per condition.

    Attributes
    ----------
    labels : tuple of (str or None)
        condition of each engagement, in record order (None: unassigned).
    groups : dict
        condition name -> tuple of engagement indices, in order of first appearance.
    unassigned : tuple of (int, str)
        (engagement index, reason).
    rule : str
        ``"label"`` or ``"temperature"``.
    targets : tuple of float  temperature targets used. [degC]
    band : float  half-width of the bands. [K]
    """

    labels: tuple
    groups: dict
    unassigned: tuple
    rule: str
    targets: tuple
    band: float

    def counts(self) -> dict:
        """condition name -> number of engagements."""
        return {k: len(v) for k, v in self.groups.items()}


def _name(t: float) -> str:
    return f"{t:g}C"


def condition_metadata(name: str) -> tuple:
    """(nominal temperature [degC] or None, after_cooling) read from a condition name.

    ``"60C"`` -> (60.0, False); ``"after-cooling-250C"`` -> (250.0, True) (the
    temperature of the thermal load the facing cooled down from); anything else ->
    (None, False).
    """
    m = _AFTER.match(name.strip())
    if m:
        return float(m.group(1)), True
    m = _TEMP.fullmatch(name.strip())
    if m:
        return float(m.group(1)), False
    return None, False


def engagement_labels(condition, starts) -> list:
    """The label of each engagement: the condition channel at its closing sample.

    Parameters
    ----------
    condition : array_like of str (n,)  label channel (Record.condition).
    starts : sequence of int  closing sample index of each engagement.

    Returns
    -------
    list of str or None  (None for an empty label).
    """
    cond = np.asarray(condition, dtype=str)
    out = []
    for s in starts:
        label = str(cond[int(s)]).strip()
        out.append(label or None)
    return out


def group_engagements(start_temperatures=None, *, labels=None, targets=DEFAULT_TARGETS,
                      band: float = DEFAULT_BAND, after_cooling: bool = True) -> Grouping:
    """Group engagements into conditions by label, else by temperature band (module rule).

    Parameters
    ----------
    start_temperatures : array_like (m,), optional
        pressure-plate temperature at each engagement's closing, in record order. [degC]
    labels : sequence of (str or None) (m,), optional
        recorded condition label per engagement; when given, rule 1 applies.
    targets : sequence of float
        condition temperatures. [degC] (60, 150, 250)
    band : float
        half-width of each band. [K] (15)
    after_cooling : bool
        recognise after-cooling phases (rule 3).

    Returns
    -------
    Grouping

    Raises
    ------
    IdentificationError
        neither labels nor temperatures, overlapping bands, band <= 0.
    """
    targets = tuple(sorted(float(t) for t in targets))
    if labels is not None:
        labels = [None if (lab is None or not str(lab).strip()) else str(lab).strip() for lab in labels]
        unassigned = [(k, "no condition label") for k, lab in enumerate(labels) if lab is None]
        return _grouping(labels, unassigned, "label", targets, float(band))
    if start_temperatures is None:
        raise IdentificationError("condition grouping needs a condition label or the temperature of each "
                                  "engagement; the record has neither")
    if not (math.isfinite(band) and band > 0):
        raise IdentificationError(f"temperature band must be > 0 K, got {band!r}")
    if not targets:
        raise IdentificationError("no temperature targets given")
    gaps = np.diff(targets)
    if gaps.size and gaps.min() <= 2 * band:
        raise IdentificationError(f"temperature bands of ± {band:g} K overlap for targets "
                                  f"{', '.join(f'{t:g}' for t in targets)} °C")
    temps = np.asarray(start_temperatures, dtype=float).ravel()
    low = targets[0]
    hot_targets = targets[1:]
    last_hot = None
    labels, unassigned = [], []
    for k, temp in enumerate(temps):
        if not math.isfinite(temp):
            labels.append(None)
            unassigned.append((k, "non-finite start temperature"))
            continue
        in_band = [t for t in targets if abs(temp - t) <= band]
        reached = [t for t in hot_targets if temp >= t - band]
        if reached:
            last_hot = max(reached)
        if in_band and in_band[0] != low:
            labels.append(_name(in_band[0]))
        elif after_cooling and last_hot is not None and temp <= low + band:
            labels.append(f"after-cooling-{_name(last_hot)}")
        elif in_band:
            labels.append(_name(low))
        else:
            labels.append(None)
            where = ", ".join(f"{t:g} ± {band:g}" for t in targets)
            unassigned.append((k, f"start temperature {temp:.1f} °C is in no band ({where} °C)"))
    return _grouping(labels, unassigned, "temperature", targets, float(band))


def _grouping(labels, unassigned, rule, targets, band) -> Grouping:
    groups: dict = {}
    for k, lab in enumerate(labels):
        if lab is not None:
            groups.setdefault(lab, []).append(k)
    return Grouping(tuple(labels), {k: tuple(v) for k, v in groups.items()}, tuple(unassigned), rule,
                    targets, band)
