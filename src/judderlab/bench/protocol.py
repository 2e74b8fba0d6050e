"""The engagement protocol of the judder bench as typed steps, apart from the plant and the solver.

One bench engagement (thesis §4.5, §5.1, §5.4): the clutch closes on the bar
while the motor turns, slips for about two seconds - the friction characteristic either
damps or feeds the bar's oscillation - then opens and the bar rings down on the machine
damping alone. The damping is measured in both phases and R = -(C_coupled - C_free).

Default steps and why:

=============================  ====================================================
``Ramp(duration=0.3)``         normal force 0 -> F_n in 0.3 s. Short enough to leave
                               the bar ringing (about 12 % of the equilibrium angle,
                               ~0.17 rad, ~9 rad/s at the thesis parameters) - the
                               excitation whose decay or growth is measured - and long
                               enough that the disc does not catch the motor during the
                               ramp even at 200 rpm (its speed peaks near
                               2 theta_eq / duration ~ 9 rad/s < 21 rad/s). A ramp of a
                               whole number of bar periods (0.1176 s) would leave no
                               ring at all; 0.3 s is 2.55 periods, close to the largest
                               residual ring.
``Slip(duration=2.0,           the thesis's "slip of about two seconds" (§5.1); the
settle=0.1)``                  coupled window starts one bar period (0.1 s) after the
                               ramp so that only the slipping clutch's free response
                               is measured.
``Open(duration=0.01)``        normal force F_n -> 0 in 10 ms (a twelfth of a period),
                               releasing the bar from its equilibrium angle.
``RingDown(duration=2.0,       the free ring-down (about 17 cycles); the free window
settle=0.05)``                 skips the first 50 ms after the clutch is free.
=============================  ====================================================

The normal-force profile is a :class:`~judderlab.drivetrain.Table` signal
(0, 0) - (t_ramp, F_n) - (t_ramp + t_slip, F_n) - (... + t_open, 0); a clutch whose normal
force is <= 0 is free.
"""

from __future__ import annotations

from dataclasses import dataclass

from judderlab.errors import ModelError
from judderlab.validate import check_number

__all__ = ["Ramp", "Slip", "Open", "RingDown", "EngagementProtocol", "Windows"]


def _positive(name, value, *, allow_zero=False):
    check_number(value, name, positive=not allow_zero, nonnegative=allow_zero,
                 what="a finite value" if allow_zero else "a finite duration", unit="s", field=f"protocol.{name}")


@dataclass(frozen=True)
class Ramp:
    """Close the clutch: normal force from 0 to ``force`` in ``duration``. [s], [N]

    ``force`` None means the bench's normal force (``BenchParameters.normal_force``).
    """

    duration: float = 0.3
    force: float | None = None

    def __post_init__(self):
        _positive("Ramp.duration", self.duration)
        if self.force is not None:
            _positive("Ramp.force", self.force)


@dataclass(frozen=True)
class Slip:
    """Hold the normal force while the clutch slips for ``duration``. [s]

    The coupled measurement window is [start + settle, end]. [s]
    """

    duration: float = 2.0
    settle: float = 0.1

    def __post_init__(self):
        _positive("Slip.duration", self.duration)
        _positive("Slip.settle", self.settle, allow_zero=True)
        if self.settle >= self.duration:
            raise ModelError(f"settle {self.settle!r} s leaves no slip window of {self.duration!r} s",
                             field="protocol.Slip.settle")


@dataclass(frozen=True)
class Open:
    """Open the clutch: normal force to 0 in ``duration``. [s]"""

    duration: float = 0.01

    def __post_init__(self):
        _positive("Open.duration", self.duration)


@dataclass(frozen=True)
class RingDown:
    """Let the bar ring down freely for ``duration``; free window [start + settle, end]. [s]"""

    duration: float = 2.0
    settle: float = 0.05

    def __post_init__(self):
        _positive("RingDown.duration", self.duration)
        _positive("RingDown.settle", self.settle, allow_zero=True)
        if self.settle >= self.duration:
            raise ModelError(f"settle {self.settle!r} s leaves no ring-down window of {self.duration!r} s",
                             field="protocol.RingDown.settle")


_ORDER = (Ramp, Slip, Open, RingDown)


@dataclass(frozen=True)
class Windows:
    """Time windows of one engagement. [s]

    coupled: (start, end) of the slip measurement; free: (start, end) of the ring-down
    measurement; slip_start: end of the ramp; open_start, open_end: the opening.
    """

    coupled: tuple
    free: tuple
    slip_start: float
    open_start: float
    open_end: float
    end: float


@dataclass(frozen=True)
class EngagementProtocol:
    """One bench engagement: ``Ramp``, ``Slip``, ``Open``, ``RingDown``, in this order.

    Example: ``EngagementProtocol((Ramp(0.3), Slip(2.0), Open(0.01), RingDown(1.5)))``.
    """

    steps: tuple = (Ramp(), Slip(), Open(), RingDown())

    def __post_init__(self):
        steps = tuple(self.steps)
        object.__setattr__(self, "steps", steps)
        kinds = tuple(type(s) for s in steps)
        if kinds != _ORDER:
            got = ", ".join(type(s).__name__ for s in steps) or "(none)"
            raise ModelError(f"expected the steps Ramp, Slip, Open, RingDown in this order, got {got}",
                             field="protocol.steps")

    @property
    def ramp(self) -> Ramp:
        return self.steps[0]

    @property
    def slip(self) -> Slip:
        return self.steps[1]

    @property
    def open(self) -> Open:
        return self.steps[2]

    @property
    def ring_down(self) -> RingDown:
        return self.steps[3]

    @property
    def duration(self) -> float:
        """Length of the whole engagement. [s]"""
        return float(sum(s.duration for s in self.steps))

    def windows(self) -> Windows:
        """The measurement windows and switching times. [s]"""
        t_slip = self.ramp.duration
        t_open = t_slip + self.slip.duration
        t_free = t_open + self.open.duration
        t_end = t_free + self.ring_down.duration
        return Windows(coupled=(t_slip + self.slip.settle, t_open),
                       free=(t_free + self.ring_down.settle, t_end),
                       slip_start=t_slip, open_start=t_open, open_end=t_free, end=t_end)

    def normal_force(self, force: float):
        """The normal-force profile F_n(t) as a Table signal. [N]

        force : the bench's normal force, used unless ``Ramp.force`` is set. [N]
        """
        from judderlab.drivetrain import Table

        peak = float(self.ramp.force if self.ramp.force is not None else force)
        _positive("normal force", peak)
        w = self.windows()
        return Table((0.0, w.slip_start, w.open_start, w.open_end), (0.0, peak, peak, 0.0))
