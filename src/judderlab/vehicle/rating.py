"""Subjective judder rating from the longitudinal acceleration (Table 2 of the thesis).

ZF Sachs rates a launch's judder by the peak-to-peak longitudinal acceleration of the car
during clutch slip (after ABNT NBR 14375; thesis Table 2). The same function
serves simulated launches and measured recordings.

=========  ====  ====  ====  =====  ====  =====  ====  ====
F&S note   1     1.5   2     2.5    3     3.5    4     4.5
max m/s^2  0.4   0.7   1.0   1.4    2.0   2.7    3.5   4.5
min m/s^2  0.2   0.5   0.8   1.1    1.5   2.1    2.8   3.6
index      10    9     8     7-6    5     4-3    2     1
=========  ====  ====  ====  =====  ====  =====  ====  ====

Rules where the table is silent (stated here, tested in tests/unit/vehicle/test_rating.py):

* The printed bands leave gaps (0.4-0.5, 0.7-0.8, ... 3.5-3.6 m/s^2). An amplitude in a
  gap takes the note of the nearer band; the gap's midpoint itself goes to the worse
  note (the conservative side).
* The two cells with an index range split their band at its midpoint: note 2.5 is
  index 7 below 1.25 m/s^2 and 6 from it on; note 3.5 is index 4 below 2.4 m/s^2 and 3
  from it on.
* Below 0.2 m/s^2 the rating is note 1 / index 10 with ``within_table=False``; above
  4.5 m/s^2 it is note 4.5 / index 1 with ``within_table=False`` (the table's end).
* Verdict: notes 1-2.5 (index 10-6) acceptable, note 3 (index 5) borderline
  ("caso-limite"), notes 3.5-4.5 (index 4-1) not acceptable.
* Noticed by: index 10 no user, 9-8 an expert user, 7-6 a critical user, 5-3 most
  users, 2-1 every user (this row is partly garbled in the thesis, docs/thesis.md;
  this reading matches the text's "2.5 m/s^2: critical, noticed by most users").

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010, Table 2 and §8.2.
[2] ABNT NBR 14375, clutch judder evaluation.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = [
    "TABLE2_NOTES",
    "TABLE2_MAX",
    "TABLE2_MIN",
    "JudderRating",
    "judder_rating",
    "judder_note",
    "judder_index",
    "verdict_of_note",
]

TABLE2_NOTES = (1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5)
TABLE2_MAX = (0.4, 0.7, 1.0, 1.4, 2.0, 2.7, 3.5, 4.5)  # [m/s^2]
TABLE2_MIN = (0.2, 0.5, 0.8, 1.1, 1.5, 2.1, 2.8, 3.6)  # [m/s^2]
# Index per note; the cells "7-6" and "4-3" split their band at its midpoint.
_INDEX_LOW = (10, 9, 8, 7, 5, 4, 2, 1)
_INDEX_HIGH = (10, 9, 8, 6, 5, 3, 2, 1)
# Upper edges of the notes' amplitude ranges: the midpoints of the gaps between bands.
_UPPER = tuple(round((hi + lo) / 2.0, 9) for hi, lo in zip(TABLE2_MAX[:-1], TABLE2_MIN[1:]))
_BAND_MID = tuple(round((hi + lo) / 2.0, 9) for hi, lo in zip(TABLE2_MAX, TABLE2_MIN))

_NOTICED_BY = {10: "no user", 9: "an expert user", 8: "an expert user", 7: "a critical user",
               6: "a critical user", 5: "most users", 4: "most users", 3: "most users",
               2: "every user", 1: "every user"}


@dataclass(frozen=True)
class JudderRating:
    """The Table 2 rating of one peak-to-peak longitudinal acceleration.

    Attributes
    ----------
    amplitude_ms2 : float
        peak-to-peak longitudinal acceleration in the judder band. [m/s^2]
    note : float
        F&S note, 1 (best) to 4.5 (worst). [-]
    index : int
        rating index, 10 (best) to 1 (worst). [-]
    verdict : str
        ``acceptable``, ``borderline`` or ``not acceptable``.
    noticed_by : str
        who notices the judder (``no user`` ... ``every user``).
    within_table : bool
        False when the amplitude lies below 0.2 or above 4.5 m/s^2.
    """

    amplitude_ms2: float
    note: float
    index: int
    verdict: str
    noticed_by: str
    within_table: bool

    def to_dict(self) -> dict:
        return asdict(self)


def _band(amplitude: np.ndarray) -> np.ndarray:
    """Position 0..7 of each amplitude's note in Table 2 (gap midpoints to the worse note)."""
    return np.searchsorted(np.asarray(_UPPER), amplitude, side="right")


def judder_note(amplitude) -> np.ndarray:
    """F&S note (1 ... 4.5) of peak-to-peak accelerations [m/s^2]; NaN stays NaN."""
    a = np.asarray(amplitude, dtype=float)
    note = np.asarray(TABLE2_NOTES)[_band(np.where(np.isnan(a), 0.0, a))]
    return np.where(np.isnan(a), np.nan, note)


def judder_index(amplitude) -> np.ndarray:
    """Rating index (10 best ... 1 worst) of peak-to-peak accelerations [m/s^2]; -1 for NaN."""
    a = np.asarray(amplitude, dtype=float)
    clean = np.where(np.isnan(a), 0.0, a)
    band = _band(clean)
    high = clean >= np.asarray(_BAND_MID)[band]
    index = np.where(high, np.asarray(_INDEX_HIGH)[band], np.asarray(_INDEX_LOW)[band])
    return np.where(np.isnan(a), -1, index).astype(int)


def verdict_of_note(note: float) -> str:
    """``acceptable`` (note <= 2.5), ``borderline`` (3) or ``not acceptable`` (>= 3.5)."""
    if note <= 2.5:
        return "acceptable"
    if note <= 3.0:
        return "borderline"
    return "not acceptable"


def judder_rating(amplitude_ms2: float) -> JudderRating:
    """Rate one launch by its peak-to-peak longitudinal acceleration (Table 2).

    Parameters
    ----------
    amplitude_ms2 : float
        peak-to-peak longitudinal acceleration in the judder band, >= 0. [m/s^2]

    Returns
    -------
    JudderRating

    Raises
    ------
    ValueError
        when the amplitude is negative or not finite.

    Examples
    --------
    >>> judder_rating(2.5).verdict
    'not acceptable'
    >>> judder_rating(1.5).verdict
    'borderline'
    >>> judder_rating(0.3).index
    10
    """
    a = float(amplitude_ms2)
    if not math.isfinite(a) or a < 0:
        raise ValueError(f"expected a finite peak-to-peak acceleration >= 0 m/s^2, got {amplitude_ms2!r}")
    note = float(judder_note(a))
    index = int(judder_index(a))
    return JudderRating(amplitude_ms2=a, note=note, index=index, verdict=verdict_of_note(note),
                        noticed_by=_NOTICED_BY[index],
                        within_table=TABLE2_MIN[0] <= a <= TABLE2_MAX[-1])
