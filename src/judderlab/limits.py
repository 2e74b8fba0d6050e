"""The one work and memory estimator: a job is sized before it starts, and refused when too big.

A model file with ``t_end = "1e6 s"`` and ``output_interval = "1 ns"``, a 10,000 x 10,000
map or ``programme --engagements 1000000000000`` would otherwise run for hours or ask for
terabytes before failing with a traceback. Each check here computes a cheap estimate
from the job's sizes alone, compares it with a stated default limit and raises
:class:`~judderlab.errors.WorkLimitError` (exit status 2) with the estimate, the limit
and the option that raises it.

Limits (defaults, each raised by the option named):

=========================  ===================================  ===================  ==============
job                        estimate                             default limit        option
=========================  ===================================  ===================  ==============
simulate                   state-steps = steps x states         2e9 (minutes)        --max-work
                           output values = samples x columns    1e8 (0.8 GB)         --max-work
simulate_batch (library)   state-steps x members                2e9                  max_work=
                           recorded values x members            2e8 (1.6 GB)         max_work=
map                        grid points = nx x ny                40,000 (200 x 200)   --max-points
programme                  engagements                          10,000,000           --max-engagements
programme                  state-steps = n x steps/eng. x 6     1e12                 --max-engagements
launch-mc                  launches                             1,000,000            --max-launches
=========================  ===================================  ===================  ==============

Counts inside input files are bounded where they are read (:data:`MAX_COUNT`): a
polynomial of at most 64 coefficients, a table signal of at most 1,000,000 points, a
whole-number count such as ``half_shaft_count`` at most 1,000.

Only the standard library is imported here.
"""

from __future__ import annotations

import math
import re

from judderlab.errors import WorkLimitError

__all__ = ["MAX_COUNT", "check_count", "check_engagements", "check_launches", "check_map_grid",
           "check_simulation", "estimate_simulation"]

SIMULATION_WORK_LIMIT = 2e9
"""State-steps (integration steps x state variables) of one ``simulate`` run. [-]"""
SIMULATION_OUTPUT_LIMIT = 1e8
"""Output values (samples x columns) of one ``simulate`` run: 0.8 GB as float64. [-]"""
BATCH_OUTPUT_LIMIT = 2e8
"""Recorded output values (samples x recorded columns x members) of one ``simulate_batch``
call: 1.6 GB as float64. The largest map the command line allows (200 x 200 points of the
maucher preset: 1,401 samples x 2 columns x 40,000 = 1.1e8) fits. [-]"""
MAP_POINT_LIMIT = 40_000
"""Grid points of one ``map``. [-]"""
ENGAGEMENT_LIMIT = 10_000_000
"""Engagements of one ``programme`` run (the thesis's programme has 60,000). [-]"""
PROGRAMME_WORK_LIMIT = 1e12
"""State-steps of one ``programme`` run. [-]"""
LAUNCH_LIMIT = 1_000_000
"""Launches of one ``launch-mc`` run. [-]"""

MAX_COUNT = {
    "polynomial coefficients": 64,
    "table points": 1_000_000,
    "count": 1_000,
}
"""Bounds of counts read from input files."""

_ENGAGEMENT_S = 3.0  # slip (2 s) and ring-down of one bench engagement [s]
_BENCH_STATES = 6  # state variables of the bench network (3 inertias x angle, speed)


def _fmt(x: float) -> str:
    if not math.isfinite(x):
        return "unbounded"
    return f"{x:,.0f}" if x < 1e7 else f"{x:.3g}"


def _about(x: float) -> str:
    return f"about {_fmt(x)}" if math.isfinite(x) else "an unbounded number of"


def estimate_simulation(*, t_end: float, output_interval: float, states: int, columns: int,
                        dt: float | None = None, members: int = 1) -> dict:
    """Work and memory of a simulation job, before it runs.

    Parameters
    ----------
    t_end : float
        Run length. [s]
    output_interval : float
        Spacing of the output samples. [s]
    states : int
        State variables of one network (two per inertia, plus friction states). [-]
    columns : int
        Output columns of one network. [-]
    dt : float, optional
        Fixed step [s]; default min(1 ms, ``output_interval``), the batch kernel's default
        and a lower bound of the adaptive solver's steps (it stops at every sample).
    members : int
        Networks in the batch. [-]

    Returns
    -------
    dict
        ``steps``, ``samples`` (per member), ``work`` (state-steps, all members),
        ``output_values`` (all members) and ``output_bytes`` (float64). Non-finite or
        absurd inputs give ``inf``.
    """
    step = min(1e-3, output_interval) if dt is None else dt
    with_inf = not (math.isfinite(t_end) and math.isfinite(step) and step > 0 and output_interval > 0)
    steps = math.inf if with_inf else t_end / step
    samples = math.inf if with_inf else t_end / output_interval + 1
    work = steps * max(states, 1) * max(members, 1)
    values = samples * max(columns, 1) * max(members, 1)
    return {"steps": steps, "samples": samples, "work": work, "output_values": values,
            "output_bytes": 8.0 * values}


def check_simulation(network, *, t_end: float, output_interval: float, solver: str = "reference",
                     limit: float | None = None, file=None, members: int = 1, dt: float | None = None,
                     states: int | None = None, columns: int | None = None,
                     option: str = "--max-work N", fields: str = "simulation.",
                     output_limit: float | None = None) -> dict:
    """Refuse a simulation whose estimate (:func:`estimate_simulation`) is above its limit.

    The command line calls it with the model file's network before ``simulate`` starts;
    :func:`judderlab.drivetrain.simulate` and :func:`~judderlab.drivetrain.simulate_batch`
    call it too (``option="max_work=N"``, ``fields=""``), so a library caller is bounded
    by the same limits, with the batch's exact step, state count and recorded columns.

    Parameters
    ----------
    network : judderlab.drivetrain.network.Network
        The network (its inertias and clutches give the state and column counts unless
        ``states`` and ``columns`` are given).
    t_end, output_interval : float
        [s]
    solver : str
        Named in the message only.
    limit : float, optional
        Raised limit of the work (state-steps); the output limit is raised in proportion.
        Default :data:`SIMULATION_WORK_LIMIT`.
    file : path, optional
        The model file, named in the message.
    members : int
        Batch size; work and output are those of all members together.
    dt : float, optional
        Fixed step [s] (default: see :func:`estimate_simulation`).
    states, columns : int, optional
        State variables and recorded output columns of one member (default: counted from
        ``network``).
    option : str
        How the limit is raised, named in the message: the command-line option, or the
        Python keyword for a library caller.
    fields : str
        Prefix of the field named in the error (``"simulation."`` for a model file's
        ``[simulation]`` table, ``""`` for a Python parameter).
    output_limit : float, optional
        Default limit of the output values (default :data:`SIMULATION_OUTPUT_LIMIT`; the
        batch passes :data:`BATCH_OUTPUT_LIMIT`), raised with ``limit`` in proportion.

    Returns
    -------
    dict
        The estimate.

    Raises
    ------
    WorkLimitError
        The work or the output is above the limit.
    """
    inertias = len(getattr(network, "inertias", ()) or ())
    components = len(getattr(network, "components", ()) or ()) or inertias
    if states is None:
        states = 2 * max(inertias, 1) + len(getattr(network, "clutches", ()) or ())
    if columns is None:
        columns = 1 + 3 * max(components, 1)
    est = estimate_simulation(t_end=t_end, output_interval=output_interval, states=states, columns=columns,
                              dt=dt, members=members)
    work_limit = SIMULATION_WORK_LIMIT if limit is None else float(limit)
    output_limit = (SIMULATION_OUTPUT_LIMIT if output_limit is None else float(output_limit)) * (
        work_limit / SIMULATION_WORK_LIMIT)
    step = min(1e-3, output_interval) if dt is None else dt
    fine = not output_interval >= 1e-3  # the output interval sets the step
    batch = f" x {members:,} members" if members > 1 else ""
    if not est["work"] <= work_limit:
        if dt is not None and not dt >= 0.1 * min(1e-3, output_interval):
            # a step far below the default: given so, or set by a very stiff network
            field, hint = "dt", "increase dt (the stiffest mode sets it when dt is not given)"
        elif fine:
            field, hint = "output_interval", "increase output_interval"
        else:
            field, hint = "t_end", "shorten t_end"
        raise WorkLimitError(
            f"the run needs {_about(est['work'])} state-steps ({_fmt(est['steps'])} steps of {step:g} s x "
            f"{states} states{batch}, t_end = {t_end:g} s, output every {output_interval:g} s, {solver} solver), "
            f"above the limit of {_fmt(work_limit)}; {hint}{', or shorten t_end' if hint != 'shorten t_end' else ''}"
            f"{', use fewer members' if members > 1 else ''}, or raise the limit with {option}",
            file=file, field=fields + field)
    if not est["output_values"] <= output_limit:
        raise WorkLimitError(
            f"the run would write {_about(est['output_values'])} values "
            f"({_fmt(est['samples'])} samples x {columns} columns{batch}, {est['output_bytes'] / 2**30:.3g} GiB), "
            f"above the limit of {_fmt(output_limit)}; increase output_interval"
            f"{', record fewer outputs or use fewer members' if members > 1 else ''}, or raise the limit with "
            f"{option}", file=file, field=fields + "output_interval")
    return est


_COUNT = re.compile(r":\s*([+-]?\d[\d_]*(?:\.\d*)?(?:[eE][+-]?\d+)?)\s*$")


def check_map_grid(x: str, y: str, *, limit: int | None = None) -> int:
    """Refuse a map whose grid (``--x`` count x ``--y`` count) is above the limit.

    Parameters
    ----------
    x, y : str
        The axes as given, ``NAME=START:STOP:COUNT`` (a text that does not parse is left to
        the axis parser).
    limit : int, optional
        Default :data:`MAP_POINT_LIMIT`.

    Returns
    -------
    int
        Grid points (0 when an axis does not parse).
    """
    counts = []
    for text in (x, y):
        m = _COUNT.search(str(text))
        if m is None:
            return 0
        try:
            counts.append(float(m.group(1)))
        except ValueError:
            return 0
    points = counts[0] * counts[1]
    bound = MAP_POINT_LIMIT if limit is None else int(limit)
    if not points <= bound:
        raise WorkLimitError(
            f"a {_fmt(counts[0])} x {_fmt(counts[1])} map has {points:,.0f} grid points (each a simulation and "
            f"a linearisation, about {points * 2e4 * 8 / 2**30:.3g} GiB of traces at once), above the limit of "
            f"{bound:,}; use fewer points, or raise the limit with --max-points N", field="--x/--y")
    return int(points)


def check_engagements(engagements: int, *, dt: float = 1e-3, limit: int | None = None) -> None:
    """Refuse a bench programme of more engagements (or state-steps) than the limit.

    Parameters
    ----------
    engagements : int
        Total engagements. [-]
    dt : float
        Kernel step of the programme's bench. [s]
    limit : int, optional
        Engagement limit (default :data:`ENGAGEMENT_LIMIT`); the state-step limit
        :data:`PROGRAMME_WORK_LIMIT` is raised in proportion.
    """
    bound = ENGAGEMENT_LIMIT if limit is None else int(limit)
    if not engagements <= bound:
        raise WorkLimitError(
            f"{engagements:,} engagements is above the limit of {bound:,} (the thesis's programme has 60,000); "
            "raise it with --max-engagements N", field="--engagements")
    work = engagements * (_ENGAGEMENT_S / dt if dt > 0 and math.isfinite(dt) else math.inf) * _BENCH_STATES
    work_bound = PROGRAMME_WORK_LIMIT * bound / ENGAGEMENT_LIMIT
    if not work <= work_bound:
        raise WorkLimitError(
            f"{engagements:,} engagements at a step of {dt:g} s need {_about(work)} state-steps, above the "
            f"limit of {_fmt(work_bound)}; use a larger bench dt, fewer engagements, or raise the limit with "
            "--max-engagements N", field="bench.dt")


def check_launches(launches: int, *, limit: int | None = None) -> None:
    """Refuse a launch Monte Carlo of more launches than the limit (default :data:`LAUNCH_LIMIT`)."""
    bound = LAUNCH_LIMIT if limit is None else int(limit)
    if not launches <= bound:
        raise WorkLimitError(f"{launches:,} launches is above the limit of {bound:,}; raise it with "
                             "--max-launches N", field="--launches")


def check_count(value, what: str, *, field: str | None = None, file=None) -> None:
    """Refuse a count read from an input file above its bound in :data:`MAX_COUNT`.

    Parameters
    ----------
    value : int or float
        The count (a length or a whole-number parameter).
    what : str
        A key of :data:`MAX_COUNT`.
    field, file
        Where the count came from, for the message.
    """
    from judderlab.errors import ModelError

    bound = MAX_COUNT[what]
    try:
        ok = float(value) <= bound
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ModelError(f"{_fmt(float(value)) if isinstance(value, (int, float)) else value!r} {what} is above "
                         f"the bound of {bound:,}", file=file, field=field)
