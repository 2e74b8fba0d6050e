"""Monte Carlo on the vehicle: launches over scattered friction and vehicle parameters.

Each launch of :func:`vehicle_monte_carlo` is a C180 launch (``judderlab.vehicle``: the
thesis's hill start, thesis §5.5 and §8.2) with its own friction law and vehicle parameters,
drawn from stated distributions around a nominal law and vehicle; the result is the
distribution of the peak-to-peak longitudinal acceleration in the judder band and the
share of launches above each band of thesis Table 2, each with a 95 % Wilson interval.

Distributions (:class:`LaunchScatter`), independent:

* friction: mu0 and the gradient each normal, zero mean, with the given standard
  deviations (added as d_mu0 + d_gradient v to the law; see
  :func:`judderlab.programme.schedule.scatter_law`);
* vehicle: each named parameter of :class:`~judderlab.vehicle.preset.VehicleParameters`
  multiplied by a log-normal factor exp(sigma z), z standard normal (median 1, always
  positive; sigma ~ the relative standard deviation for small sigma).

The defaults: mu0 0.01 and gradient 0.001 s/m (the bench programme's, see
docs/programme.md); clamp load 5 % (a diaphragm spring specified like the dynamometer's,
1800 +- 200 N, §5.3: +-11 % taken as a +-2 sigma band), the disc-damper,
prop-shaft, half-shaft and tyre damping 30 % each (damping is the least known driveline
parameter: 0.05-0.10 N m s spread in current vehicles, thesis §4.5 after Albers; a
parameter the vehicle has no value for, such as the tyre damping of rigid tyres, is not
scattered), the vehicle mass 5 % (payload). All are assumptions to be replaced by measured spreads.

Random draws are made up front, one numpy Generator seeded by ``seed``, so the launches are
the same whatever the chunking or backend; the launches then run in chunks (tasks) on
:func:`judderlab.vehicle.launch.launch_ratings` (the batches of ``simulate_launches``, rated
across the batch as columns), in-process or on Dask (:mod:`judderlab.scaleout`), with resume
from ``out/chunks`` (each chunk saved as it finishes). In-process, the chunks run as a
pipeline (:class:`_Ahead`): a chunk's set-up (its launch networks, their compile and every
launch's mode) two chunks ahead and the engine's runs of this chunk and the next while a
chunk is rated, their kernel calls on one pool of a thread per core, so that the cores stay
busy with the engine (both about 1.97 of the time in the steady state, from about 1.7 with
one chunk's run at a time, whose two halves ended apart). The same
chunking gives the same bits on every backend; another chunking agrees to ~1e-14 relative
(the launch batch kernel's arithmetic depends on the batch composition in the last bits).

Set-up and engine (C180, 7,000 steps of 0.5 ms per launch; 2-core machine, CPU time):
a chunk is set up as arrays, not as a network per launch: the first launch's network is
built whole and every launch's values (the clamp load's normal-force table, the law's
parameters and the parking brake's release, the dampings, the mass's inertia, grade and
axle load) are columns (:func:`judderlab.vehicle.preset.vehicle_network_columns`) written
into the batch's floats (:func:`judderlab.drivetrain.network.compile_columns`) and read by
the batched eigenproblem of the modes; the same floats and modes to the bit as building
each launch's network (one network and its variants,
:func:`judderlab.vehicle.preset.vehicle_network_variant`, compiled together by
:func:`judderlab.drivetrain.network.compile_variants`: the path of any other batch of
launches, and the oracle the tests compare with), checked per chunk against the first and
the last launch's networks compiled. The values are computed across the chunk's launches,
not launch by launch: the vehicle properties once over all of them (their own code on the
varied fields as arrays, :class:`judderlab.vehicle._columns._VehicleColumns`), the parking
brake's release and the slipping clutches' slopes as arrays, the eigenvalues alone
(``numpy.linalg.eigvals``), every number the same to the bit. Per launch (CPU, launch-mc's
set-up, engine and rating run one after the other in-process, 10 chunks of 256, a shared
machine): the set-up about 0.05-0.065 ms on the set-up thread (about 0.016 of it LAPACK's
eigenvalues; 0.10-0.14 launch by launch, a network per launch 0.55-0.69), the rating about
0.095 ms on the caller's thread (nearly all of it compiled: the acceleration and the
gearbox speed out of the engine's chunks about 0.025 and 0.018, the rating pass about 0.052),
both beside the engine's run; the engine's thread about 0.02 ms of Python around the
kernel. The engine is
the kernel generated for the launch network's topology (:mod:`judderlab.drivetrain._topology`;
about 240 against 1,170 ns of CPU per launch-step) whenever it is already compiled on disk
(a run of 150 launches or more: the run's launches count, not a chunk's,
``simulate_batch``'s ``run_members``), and on a first run from about 15,000 launches, where
its compile (about 48 s of CPU once per topology, then cached on disk by numba) costs less
than what it saves (about 6 ms per launch). A first ``launch-mc -n 10000`` on a machine
without the compiled kernel therefore runs generic (about 9 ms of CPU per launch), and,
run from the command line, compiles the generated kernel in a background process at the
lowest priority meanwhile and after it (:mod:`judderlab._compile_later`); every later run
of 150 launches or more then runs generated (about 2.5 ms in all), as does any run after
a larger one or after a ``kernel="generated"`` batch of the same topology. The two
kernels' ratings agree but not to the bit: the generated one solves the stuck clutches' constraint torques with
inverses made once per run, so the amplitudes differ by round-off (at most 1.1e-12
relative over 2,000 launches, seed 0: every note, status and rating window the same); a
note could differ between the two only for an amplitude within that of a band edge.

Every launch is counted, none is dropped. A launch whose simulation does not finish
(status not ``ok``: ``diverged``, e.g. an engine run away or a diverging stick-slip, or
another stop of the engine) is **diverged**; one that finished but could not be measured
(the car never moved, or its rating window is too short) is **unrated**. The result's
``shares`` partition the ``n`` launches: one row per Table 2 note (the launches rated at
that note) plus ``diverged`` and ``unrated``; their counts add up to ``n`` exactly and
their shares (count / n) to 1. The shares above each band (``bands``) are given over the
rated launches (with a 95 % Wilson interval) and, as an upper bound, with the diverged
and unrated ones counted as above every band (``share_above_upper``). Each launch is
rated in the rating window of every launch rating
(:func:`judderlab.vehicle.judder_metrics.rating_window`), stated per launch as
``rating_window_start_s`` / ``rating_window_end_s`` with its ``window_rule``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from judderlab.errors import ModelError
from judderlab.programme._ahead import Ahead
from judderlab.validate import check_number

__all__ = ["LaunchScatter", "MonteCarloResult", "compute_launch_chunk", "vehicle_monte_carlo"]

_DEFAULT_RELATIVE = (("clamp_load", 0.05), ("disc_damper_damping", 0.3), ("prop_shaft_damping", 0.3),
                     ("half_shaft_damping", 0.3), ("tyre_damping", 0.3), ("vehicle_mass", 0.05))


@dataclass(frozen=True)
class LaunchScatter:
    """Scatter of a launch Monte Carlo (see the module docstring).

    mu0 : float
        standard deviation of the friction level. [-]
    gradient : float
        standard deviation of the friction gradient. [s/m]
    relative : tuple of (str, float)
        vehicle parameters and the sigma of their log-normal factor. [-]
    """

    mu0: float = 0.01
    gradient: float = 0.001
    relative: tuple = _DEFAULT_RELATIVE


@dataclass
class MonteCarloResult:
    """Result of :func:`vehicle_monte_carlo`.

    Attributes
    ----------
    launches : dict of ndarray
        per launch: ``amplitude_ms2`` (peak-to-peak in the judder band, NaN if not rated)
        [m/s^2], ``note`` (Table 2), ``rated``, ``diverged``, ``unrated`` (bool),
        ``status`` (engine status), ``rating_window_start_s``, ``rating_window_end_s``
        (the rating window, NaN if none) [s], ``window_rule``,
        ``d_mu0``, ``d_gradient`` [-, s/m] and one ``factor_<parameter>`` per scattered
        vehicle parameter [-].
    shares : list of dict
        the partition of all launches: one row per Table 2 note (``class`` ``note 1`` ...
        ``note 4.5``, with ``note``, ``min_ms2``, ``max_ms2``) and the rows ``diverged``
        and ``unrated``; each with ``launches`` (count) and ``share`` (count / n). The
        counts add up to n exactly.
    bands : list of dict
        per Table 2 band: ``note``, ``max_ms2``, ``above`` (launches above the band's
        maximum), ``share_above`` over the rated launches with ``low95``/``high95``,
        ``share_above_upper`` (diverged and unrated launches counted as above).
    notes : dict
        share of rated launches at each note.
    verdicts : dict
        share of rated launches acceptable / borderline / not acceptable.
    metadata : dict
        with ``launches`` (n), ``rated``, ``diverged``, ``unrated`` (counts adding up to
        n), ``not_rated`` (diverged + unrated), ``statuses``, ``window_rule``.
    """

    launches: dict
    bands: list
    notes: dict
    verdicts: dict
    metadata: dict = field(default_factory=dict)
    shares: list = field(default_factory=list)

    def summary(self) -> dict:
        from judderlab.programme.result import _json_ready

        return _json_ready({"metadata": self.metadata, "shares": self.shares, "bands": self.bands,
                            "notes": self.notes, "verdicts": self.verdicts})

    @property
    def verdict(self) -> np.ndarray:
        """Table 2 verdict per launch (``acceptable``, ``borderline``, ``not acceptable``;
        ``not measurable`` for a diverged or unrated launch), an object array."""
        from judderlab.vehicle.rating import verdict_of_note

        rated = np.asarray(self.launches["rated"], dtype=bool)
        notes = np.asarray(self.launches["note"], dtype=float)
        return np.array([verdict_of_note(float(n)) if r else "not measurable" for r, n in
                         zip(rated.tolist(), notes.tolist())], dtype=object)

    def to_frame(self):
        """The per-launch table as a pandas DataFrame: one row per launch, the columns of
        :attr:`launches` and ``verdict``; ``df.attrs["units"]`` the unit of each column."""
        import pandas as pd

        from judderlab.frame import units_of

        frame = pd.DataFrame({k: np.asarray(v) for k, v in self.launches.items()})
        frame["verdict"] = self.verdict
        frame.attrs["units"] = {**units_of(frame.columns), "d_gradient": "s/m"}
        return frame

    def __getattr__(self, name):
        # the per-launch columns as arrays (result.amplitude_ms2, result.note)
        launches = self.__dict__.get("launches") or {}
        if not name.startswith("_") and name in launches:
            return np.asarray(launches[name])
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def launches_csv_text(self) -> str:
        """The per-launch table as CSV (empty field for NaN, 0/1 for flags)."""
        import io

        buf = io.StringIO()
        self.write_launches_csv(buf)
        return buf.getvalue()

    def write_launches_csv(self, fh, block: int = 10_000) -> None:
        """:meth:`launches_csv_text` written to the text file ``fh`` ``block`` rows at a
        time (the memory a table of a million launches takes as rows, not as one text)."""
        import csv

        from judderlab._csvrows import cells

        cols = list(self.launches)
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(cols)
        n = len(self.launches[cols[0]]) if cols else 0
        for a in range(0, n, block):
            w.writerows(zip(*(cells(np.asarray(self.launches[c][a:a + block])) for c in cols)))

    def write(self, out, *, inputs=()) -> list:
        """Write the run folder of ``judderlab launch-mc --out DIR`` (``bands.json`` = the
        summary, ``run.json`` = the metadata, ``launches.csv``), built beside ``out`` with its
        finished ``chunks/`` carried over and committed whole; returns the paths written."""
        import json
        from pathlib import Path

        from judderlab.atomic import output_directory, write_atomic, write_text_atomic

        def launches_csv(tmp):
            with open(tmp, "w", encoding="utf-8", newline="") as fh:
                self.write_launches_csv(fh)

        out = Path(out)
        summary = self.summary()
        with output_directory(out, overwrite=True, inputs=inputs, keep=("chunks",), resumable=True,
                              field="out") as stage:
            written = [write_text_atomic(stage / "bands.json", json.dumps(summary, indent=2) + "\n", field="out"),
                       write_text_atomic(stage / "run.json", json.dumps(summary["metadata"], indent=2) + "\n",
                                         field="out"),
                       write_atomic(stage / "launches.csv", launches_csv, field="out")]
            written = [out / Path(p).relative_to(stage) for p in written]
        return written


@dataclass(frozen=True)
class _LaunchChunk:
    law: object
    vehicle: object
    scenario: object
    dt: float | None
    d_mu0: np.ndarray
    d_gradient: np.ndarray
    names: tuple
    factors: np.ndarray  # (n, len(names))
    run_launches: int = 0  # launches of the whole run (the engine's kernel choice; not in the key)

    def key(self):
        from judderlab import __version__
        from judderlab.scaleout import payload_key

        return payload_key("launch-chunk-3", __version__, repr(self.law), repr(self.vehicle), repr(self.scenario),
                           self.dt, self.d_mu0, self.d_gradient, self.names, self.factors)


def _chunk_cases(payload: _LaunchChunk) -> list:
    """The chunk's launches: the scattered law and vehicle of each."""
    from judderlab.programme.schedule import scatter_law
    from judderlab.vehicle.launch import LaunchCase

    base = payload.vehicle
    n = payload.d_mu0.size
    values = {name: [getattr(base, name) * float(f) for f in payload.factors[:, j].tolist()]
              for j, name in enumerate(payload.names)}
    # the values the launch variants rebuild (clamp load, dampings, mass) are each bounded on
    # their own: validated at the chunk's extremes, then copied; any other scattered value
    # may enter a check that couples fields (facing radii, shaft bore, axle loads), so
    # those launches' vehicles are validated one by one
    from judderlab.vehicle.preset import VARIANT_PARAMETERS

    bounded = all(name in VARIANT_PARAMETERS for name in values)
    if n and values and bounded:
        for pick in (min, max):
            base.replace(**{name: pick(v) for name, v in values.items()})
    names = tuple(values)
    rows = list(zip(*values.values())) if values else [()] * n  # launch k's values, in names' order
    law0 = payload.law
    cases = []
    for k, (dm, dg, row) in enumerate(zip(payload.d_mu0.tolist(), payload.d_gradient.tolist(), rows, strict=True)):
        veh = (base if not values else base._unchecked_replace(dict(zip(names, row))) if bounded
               else base.replace(**dict(zip(names, row))))
        cases.append(LaunchCase(scatter_law(law0, dm, dg), veh, None, f"mc{k}"))
    return cases


def _prepare_chunk(payload: _LaunchChunk):
    """(cases, their set-up) of a chunk: the launch networks, the batches compiled and every
    launch's mode (``judderlab.vehicle.launch._prepare_ratings``, all but the kernel and the
    rating), for :func:`judderlab.vehicle.launch.launch_ratings`' ``prepared``."""
    from judderlab.vehicle.launch import _prepare_ratings
    from judderlab.vehicle.preset import VARIANT_PARAMETERS

    cases = _chunk_cases(payload)
    # the launches differ in the scattered values only: the chunk set up as arrays where they
    # are values a launch network's variant rebuilds (launch._plan_columns), the same numbers
    varied = payload.names if all(n in VARIANT_PARAMETERS for n in payload.names) else None
    return cases, _prepare_ratings(payload.vehicle, cases, payload.scenario, dt=payload.dt, varied=varied)


def compute_launch_chunk(payload: _LaunchChunk, prepared=None) -> dict:
    """Simulate one chunk of launches; per-launch arrays (see MonteCarloResult.launches).
    ``prepared``: :func:`_prepare_chunk` of the payload, when built ahead."""
    from judderlab.vehicle.launch import launch_ratings

    cases, networks = _prepare_chunk(payload) if prepared is None else prepared
    # the ratings as columns (simulate_launches' LaunchResults' numbers, none built)
    return _compact(launch_ratings(payload.vehicle, cases, payload.scenario, dt=payload.dt, prepared=networks,
                                   run_members=payload.run_launches))


def _run_chunk(payload: _LaunchChunk, setup, cancel=None, pool=None):
    """The engine's runs of a chunk (``judderlab.vehicle.launch._run_plan``) from the future of
    its :func:`_prepare_chunk`: (cases, plan, runs); ``cancel``: an event that stops them,
    ``pool``: the executor of their kernel calls (:func:`judderlab.drivetrain.simulate.run_setup`)."""
    from judderlab.drivetrain.simulate import check_cancel
    from judderlab.vehicle.launch import _run_plan

    cases, plan = setup.result()
    check_cancel(cancel)  # given up while this waited for its set-up
    return cases, plan, list(_run_plan(plan, run_members=payload.run_launches, cancel=cancel, pool=pool))


def _compact(out: dict) -> dict:
    """A chunk's :func:`judderlab.vehicle.launch.launch_ratings` columns as the chunk keeps them."""
    # compact per launch (a chunk is held until the run ends): the window's rule as its
    # index in _window_rules() (-1: none), the status in 16 characters
    rules = _window_rules()
    text = out.pop("window_rule")
    code = np.full(text.size, -1, dtype=np.int8)
    for i, r in enumerate(rules):
        code[text == r] = i
    if np.any((code < 0) & (text != "")):
        raise AssertionError(f"a window rule not among the launch ratings' rules: {text[(code < 0) & (text != '')][0]}")
    out["window_rule_code"] = code
    out["status"] = out["status"].astype("U16")
    return out


def _window_rules() -> tuple:
    """The rules a launch's rating window can follow, in words (code 0..3)."""
    from judderlab.vehicle.judder_metrics import window_rule

    return tuple(window_rule(moved=m, locked=k) for m, k in ((True, True), (True, False), (False, True),
                                                              (False, False)))


class _Ahead(Ahead):
    """In-process runs as a pipeline of three stages, so that the cores are busy with the
    engine all along: chunk i+2's set-up (:func:`_prepare_chunk`: networks, compile, modes;
    Python holding the GIL; one thread) and chunk i+1's engine run (two driver threads, so
    that two chunks' runs are under way at once; their kernel calls, which release the GIL,
    on one pool of a thread per core in the order submitted) while chunk i is rated (the
    caller's thread). A core that ends its share of a chunk goes on with the next chunk's
    calls. The numbers are those of
    :func:`compute_launch_chunk` (the same functions on the same inputs; only when they run
    differs). ``todo``: the chunk indices to be computed (the others are reused from the
    chunk store and never set up ahead); a chunk asked for without its stages ahead is
    computed when asked. (The scheduling: :class:`~judderlab.programme._ahead.Ahead`'s,
    two stages.)"""

    def __init__(self, payloads, todo=None):
        from concurrent.futures import ThreadPoolExecutor

        import threading

        from judderlab._cores import cores

        setup_pool = ThreadPoolExecutor(1, thread_name_prefix="launch-setup")
        # two chunks' engine runs at once, their kernel calls on one pool of a thread per core
        # (in the order submitted: a chunk's calls of one topology at a time), so that a core
        # that ends its share of a chunk goes on with the next chunk's rather than waiting for
        # the other core and for the chunk's Python between two runs
        engine_pool = ThreadPoolExecutor(2, thread_name_prefix="launch-engine")
        kernel_pool = ThreadPoolExecutor(cores(), thread_name_prefix="launch-kernel")
        self.cancel = threading.Event()  # set by close(): the engine run stops at its next kernel call

        def setup(payload, _):
            return setup_pool.submit(_prepare_chunk, payload)

        def engine(payload, prepared):
            return engine_pool.submit(_run_chunk, payload, prepared, self.cancel, kernel_pool)

        super().__init__(payloads, todo, stages=(setup, engine), executors=(engine_pool, kernel_pool, setup_pool))

    def close(self):
        """Stop the running engine run at its next kernel call (Ctrl-C with a long chunk
        ends within one call of at most 512 launches, not the whole chunk), then
        :meth:`Ahead.close`."""
        self.cancel.set()
        super().close()

    def __call__(self, payload):
        cases, plan, runs = super().__call__(payload)  # the next chunk's engine run, the one after's set-up started
        from judderlab.vehicle.launch import _rate_runs

        return _compact(_rate_runs(plan, cases, runs))


def _partition_rows(note, diverged, unrated) -> list:
    """The launches partitioned: one row per Table 2 note, then diverged and unrated."""
    from judderlab.vehicle.rating import TABLE2_MAX, TABLE2_MIN, TABLE2_NOTES

    n = note.size
    rows = [{"class": f"note {x:g}", "note": x, "min_ms2": lo, "max_ms2": hi, "launches": int(np.sum(note == x))}
            for x, lo, hi in zip(TABLE2_NOTES, TABLE2_MIN, TABLE2_MAX)]
    rows += [{"class": "diverged", "launches": int(diverged.sum())}, {"class": "unrated", "launches": int(unrated.sum())}]
    total = sum(r["launches"] for r in rows)
    if total != n:  # a rated launch without a Table 2 note would be lost here: never
        raise AssertionError(f"the launch classes hold {total} launches, not {n}")
    for r in rows:
        r["share"] = r["launches"] / n if n else math.nan
    return rows


def _share_rows(amplitude, rated):
    from judderlab.programme.result import wilson_interval
    from judderlab.vehicle.rating import TABLE2_MAX, TABLE2_NOTES

    n_rated = int(rated.sum())
    n = amplitude.size
    rows = []
    for note, top in zip(TABLE2_NOTES, TABLE2_MAX):
        above = int(np.sum(rated & (amplitude > top)))
        lo, hi = wilson_interval(above, n_rated)
        rows.append({"note": note, "max_ms2": top, "above": above,
                     "share_above": above / n_rated if n_rated else math.nan, "low95": lo, "high95": hi,
                     "share_above_upper": (above + n - n_rated) / n if n else math.nan})
    return rows


def vehicle_monte_carlo(law, launches: int, *, vehicle=None, scenario=None, scatter: LaunchScatter | None = None,
                        seed: int = 0, chunk_size: int = 256, dt: float | None = None, scheduler=None,
                        workers=None, client=None, out=None, progress=None) -> MonteCarloResult:
    """Launches over scattered friction and vehicle parameters; shares above the Table 2 bands.

    Parameters
    ----------
    law : FrictionLaw
        the nominal friction law.
    launches : int
        number of launches.
    vehicle : VehicleParameters, optional
        the nominal vehicle (default: :func:`judderlab.vehicle.preset.c180`).
    scenario : LaunchScenario, optional
    scatter : LaunchScatter, optional
    seed : int
    chunk_size : int
        launches per task (never changes the numbers). The default 256 gives each of two
        cores 128 launches per kernel call, eight whole tiles of the generated kernel, over
        which its per-step costs spread (-n 10000: 7.3 s against 10.8 s at 100 launches
        per task, peak RSS 277 against 238 MB; BENCHMARKS.md).
    dt : float, optional
        kernel step [s] (the launch batch's default otherwise).
    scheduler, workers, client, out, progress :
        see :func:`judderlab.scaleout.run_tasks` (``out``: finished chunks in ``out/chunks``).

    Returns
    -------
    MonteCarloResult
    """
    import time
    from pathlib import Path

    from judderlab.scaleout import ChunkStore, chunk_bounds, run_tasks
    from judderlab.vehicle.launch import LaunchScenario
    from judderlab.vehicle.preset import c180
    from judderlab.vehicle.judder_metrics import RATING_WINDOW_RULE
    from judderlab.vehicle.rating import TABLE2_NOTES, judder_note, verdict_of_note

    t0 = time.perf_counter()
    launches = check_number(launches, "launches", integer=True, minimum=1, what="a number of launches")
    vehicle = c180() if vehicle is None else vehicle
    scenario = LaunchScenario() if scenario is None else scenario
    scatter = LaunchScatter() if scatter is None else scatter
    from dataclasses import fields, is_dataclass

    own = {f.name for f in fields(vehicle)} if is_dataclass(vehicle) else None
    for name, sigma in scatter.relative:
        if not hasattr(vehicle, name):
            raise ModelError(f"the vehicle has no parameter {name!r}", field=f"scatter.relative.{name}")
        value = getattr(vehicle, name)
        if own is not None and name not in own:  # a property (mean_radius): derived from the parameters
            raise ModelError(f"{name!r} is derived from the vehicle's parameters, not one of them: scatter "
                             "the parameters it follows from", field=f"scatter.relative.{name}")
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ModelError(f"the vehicle parameter {name!r} is not a number ({value!r}); only numbers scatter",
                             field=f"scatter.relative.{name}")
    # a parameter the vehicle has no value for (tyre_damping of a car on rigid tyres) is not scattered
    scatter = replace(scatter, relative=tuple((n, s) for n, s in scatter.relative if getattr(vehicle, n) is not None))
    names = tuple(name for name, _ in scatter.relative)
    for name, sigma in scatter.relative:
        check_number(sigma, "sigma", nonnegative=True, what="a sigma", field=f"scatter.relative.{name}")
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    z = rng.standard_normal((launches, 2 + len(names)))
    d_mu0 = scatter.mu0 * z[:, 0]
    d_gradient = scatter.gradient * z[:, 1]
    sig = np.array([s for _, s in scatter.relative], dtype=float)
    factors = np.exp(z[:, 2:] * sig) if names else np.zeros((launches, 0))
    bounds = chunk_bounds(launches, int(chunk_size))
    payloads = [_LaunchChunk(law, vehicle, scenario, dt, d_mu0[a:b].copy(), d_gradient[a:b].copy(), names,
                             factors[a:b].copy(), launches) for a, b in bounds]
    keys = [p.key() for p in payloads]
    store = ChunkStore(Path(out) / "chunks", prefix="launches") if out is not None else None
    todo = [i for i, k in enumerate(keys) if store is None or not store.has(k)]
    ahead = _Ahead(payloads, todo) if scheduler is None and workers is None and client is None else None
    try:
        results, info = run_tasks(ahead or compute_launch_chunk, payloads, keys=keys, store=store,
                                  scheduler=scheduler, workers=workers, client=client, progress=progress)
    finally:
        if ahead is not None:
            ahead.close()
    amp = np.concatenate([r["amplitude_ms2"] for r in results])
    status = np.concatenate([r["status"] for r in results])
    rated = np.isfinite(amp)
    diverged = status != "ok"
    unrated = ~rated & ~diverged
    note = judder_note(amp)
    notes = {f"{n:g}": float(np.mean(note[rated] == n)) if rated.any() else math.nan for n in TABLE2_NOTES}
    verdict = np.array([verdict_of_note(x) if np.isfinite(x) else "" for x in note])
    verdicts = {v: float(np.mean(verdict[rated] == v)) if rated.any() else math.nan
                for v in ("acceptable", "borderline", "not acceptable")}
    data = {"amplitude_ms2": amp, "note": note, "rated": rated, "diverged": diverged, "unrated": unrated,
            "status": status,
            "rating_window_start_s": np.concatenate([r["rating_window_start_s"] for r in results]),
            "rating_window_end_s": np.concatenate([r["rating_window_end_s"] for r in results]),
            # the rules' texts shared by reference (an object array), not copied per launch
            "window_rule": np.array(list(_window_rules()) + [""], dtype=object)[
                np.concatenate([r["window_rule_code"] for r in results]).astype(np.int64)],
            "d_mu0": d_mu0, "d_gradient": d_gradient}
    for j, name in enumerate(names):
        data[f"factor_{name}"] = factors[:, j]
    from judderlab import __version__
    from judderlab.friction.materials import describe_law

    meta = dict(judderlab=__version__, law=describe_law(law), vehicle=vehicle.name, launches=launches, seed=seed,
                scatter=dict(mu0_std=scatter.mu0, gradient_std_s_m=scatter.gradient,
                             lognormal_sigma=dict(scatter.relative)),
                rated=int(rated.sum()), diverged=int(diverged.sum()), unrated=int(unrated.sum()),
                not_rated=int((~rated).sum()), window_rule=RATING_WINDOW_RULE,
                statuses={str(s): int(c) for s, c in zip(*np.unique(status, return_counts=True))},
                amplitude_median_ms2=float(np.median(amp[rated])) if rated.any() else math.nan,
                amplitude_p95_ms2=float(np.percentile(amp[rated], 95)) if rated.any() else math.nan,
                chunks=len(payloads), chunks_computed=info["computed"], chunks_reused=info["reused"],
                backend=info["backend"], seconds_total=time.perf_counter() - t0)
    return MonteCarloResult(launches=data, bands=_share_rows(amp, rated), notes=notes, verdicts=verdicts,
                            metadata=meta, shares=_partition_rows(np.where(rated, note, np.nan), diverged, unrated))
