"""Engagement segmentation: clutch closing (torque rising above a threshold) to
synchronisation (motor and disc speeds equal).

Rule (documented, tested):

1. A *closing* is a sample where the torque rises above ``torque_threshold`` after at
   least one finite sample at or below it and stays above for at least
   ``min_samples`` samples (shorter runs are sensor-noise spikes, not closings); it
   starts one candidate engagement.
2. Its *lock-up* is the first sample from the closing on with |omega_motor - omega_disc|
   <= ``sync_tolerance``. It must come before the torque has stayed below the threshold
   for more than ``open_samples`` samples (the clutch opened) and before the record ends.
3. Otherwise, or when the record starts above the threshold, or when a sample inside the
   engagement is not finite, the candidate is reported as an
   :class:`IncompleteEngagement` with its reason, never dropped silently.
4. A rise of the torque while the speeds are already synchronised (a load on a locked
   clutch, not a slip) is not an engagement and is not reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from judderlab.errors import IdentificationError

__all__ = ["Engagement", "IncompleteEngagement", "Segmentation", "segment_engagements"]


@dataclass(frozen=True)
class Engagement:
    """One complete engagement: sample indices into the record.

    Attributes
    ----------
    start : int
        first sample with the torque above the threshold (closing).
    lock : int
        first synchronised sample (lock-up); the slip is ``start .. lock - 1``.
    start_time, lock_time : float
        times of those samples. [s]
    """

    start: int
    lock: int
    start_time: float
    lock_time: float

    @property
    def slip_time(self) -> float:
        """lock_time - start_time, resolved to one sample period. [s]"""
        return self.lock_time - self.start_time


@dataclass(frozen=True)
class IncompleteEngagement:
    """A closing that did not end in a usable engagement.

    Attributes
    ----------
    start, stop : int
        first and last sample looked at.
    start_time : float  [s]
    reason : str
        ``"record ends before lock-up"``, ``"clutch opened before lock-up"``,
        ``"record starts during an engagement"`` or ``"non-finite samples"``.
    """

    start: int
    stop: int
    start_time: float
    reason: str


@dataclass(frozen=True)
class Segmentation:
    """The engagements found and the incomplete ones, both in record order."""

    engagements: tuple
    incomplete: tuple
    torque_threshold: float
    sync_tolerance: float

    def __len__(self):
        return len(self.engagements)

    def __iter__(self):
        return iter(self.engagements)


def _as_1d(name, x, n=None):
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or (n is not None and a.size != n):
        raise IdentificationError(f"{name}: expected a 1-D array of {n or 'n'} samples, got shape {a.shape}")
    return a


def segment_engagements(
    time,
    motor_speed,
    disc_speed,
    torque,
    *,
    torque_threshold: float | None = None,
    sync_tolerance: float | None = None,
    open_samples: int = 2,
    min_samples: int = 3,
) -> Segmentation:
    """Find the engagements of a record.

    Parameters
    ----------
    time : array_like (n,)
        sample times, increasing. [s]
    motor_speed, disc_speed : array_like (n,)
        speeds of the driving (motor) and driven (disc / flywheel) side. [rad/s]
    torque : array_like (n,)
        clutch torque, positive while the motor drags the disc. [N*m]
    torque_threshold : float, optional
        closing threshold. [N*m] Default: 10 % of the 99th percentile of |torque| over
        the finite samples (above sensor noise, below any slipping torque).
    sync_tolerance : float, optional
        |omega_motor - omega_disc| counted as synchronised. [rad/s] Default: 1 % of the
        median |motor speed| over the samples above the threshold (1.6 rad/s at 1500 rpm,
        i.e. a sliding speed of 0.13 m/s on the KDK24).
    open_samples : int
        samples below the threshold tolerated before lock-up (the lock-up sample itself
        may already read zero torque). [-]
    min_samples : int
        samples the torque must stay above the threshold for a closing (3: 60 ms at
        50 Hz; a lone noise spike above the threshold is not a closing). [-]

    Returns
    -------
    Segmentation
    """
    t = _as_1d("time", time)
    n = t.size
    wm, wd, tq = (_as_1d(name, x, n) for name, x in
                  (("motor_speed", motor_speed), ("disc_speed", disc_speed), ("torque", torque)))
    if n < 3:
        raise IdentificationError(f"record too short for segmentation: {n} samples")
    finite = np.isfinite(t) & np.isfinite(wm) & np.isfinite(wd) & np.isfinite(tq)
    if torque_threshold is None:
        if not finite.any():
            raise IdentificationError("no finite samples in the record")
        torque_threshold = 0.1 * float(np.percentile(np.abs(tq[finite]), 99))
    if not torque_threshold > 0:
        raise IdentificationError(f"torque threshold must be > 0 N*m, got {torque_threshold!r} "
                                  "(a record without torque?)")
    above = np.where(np.isfinite(tq), tq, -np.inf) > torque_threshold
    if sync_tolerance is None:
        sel = above & finite
        sync_tolerance = 0.01 * float(np.median(np.abs(wm[sel]))) if sel.any() else 0.0
        if not sync_tolerance > 0:
            sync_tolerance = 1e-3
    slip = np.abs(wm - wd)

    # a rise needs a finite sample at or below the threshold before it (a NaN inside an
    # engagement does not start a new one)
    rises = np.flatnonzero(above[1:] & ~above[:-1] & np.isfinite(tq[:-1])) + 1
    if min_samples > 1:
        # a run cut by the record's end counts with the samples it has
        rises = rises[np.array([bool(np.all(above[r:r + min_samples])) for r in rises], dtype=bool)]
    engagements, incomplete = [], []
    if above[0]:
        stop = int(rises[0]) - 1 if rises.size else n - 1
        incomplete.append(IncompleteEngagement(0, stop, float(t[0]), "record starts during an engagement"))
    for j, s in enumerate(rises):
        s = int(s)
        nxt = int(rises[j + 1]) if j + 1 < rises.size else n
        lock, below, reason = None, 0, None
        for k in range(s, nxt):
            if not finite[k]:
                reason = "non-finite samples"
                break
            if slip[k] <= sync_tolerance:
                lock = k
                break
            below = below + 1 if not above[k] else 0
            if below > open_samples:
                reason = "clutch opened before lock-up"
                break
        if lock is not None and lock > s:
            engagements.append(Engagement(s, lock, float(t[s]), float(t[lock])))
            continue
        if lock is not None:  # synchronised already at closing: nothing slipped
            continue
        if reason is None:
            reason = "record ends before lock-up" if nxt == n else "clutch opened before lock-up"
        incomplete.append(IncompleteEngagement(s, min(k, n - 1), float(t[s]), reason))
    return Segmentation(tuple(engagements), tuple(incomplete), float(torque_threshold), float(sync_tolerance))
