"""Parameter maps: judder growth over two parameters, batched simulation beside the linear analysis.

Maucher's parameter studies (thesis §4.4, Figs. 38-40): the oscillation over driveline
damping x friction gradient (Fig. 38), normal force x gradient (Fig. 39) and disc
damper stiffness x disc inertia (Fig. 40). Every grid point is one member of one batch
on the engine's kernel (the bench preset's on the bench's fused kernel, which keeps per
point only the sums the growth rate needs: :func:`~judderlab.analysis.timedomain.fused_plan`);
its growth rate sigma = d ln A / dt and final amplitude A come from
:mod:`judderlab.analysis.timedomain`. Beside it, each point is linearised
(:mod:`judderlab.analysis.linear`) and the largest Re(lambda) recorded, so the two
stability boundaries (sigma = 0 and Re(lambda) = 0) can be drawn on one heat map.

Axes are given as ``name=start:stop:count`` (``damping=0.01:0.4:50``); names are the
preset's (see :mod:`judderlab.analysis.presets`) or any dotted parameter path
(``bar.stiffness=80:120:5``). Values may carry units: ``force=500N:3000N:40``.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field

import numpy as np

from judderlab.errors import JudderlabError, ModelError

__all__ = ["MapAxis", "MapResult", "linear_growth", "map_figure", "parameter_map", "parse_axis"]


@dataclass(frozen=True)
class MapAxis:
    """One map axis: ``name`` (label), ``path`` (dotted parameter path), ``values``, ``unit``."""

    name: str
    path: str
    values: np.ndarray = field(compare=False)
    unit: str = ""


_AXIS = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*=\s*([^:]+):([^:]+):\s*(\d+)\s*$")


def _number(text, where):
    text = text.strip()
    try:
        return float(text)
    except ValueError:
        pass
    from judderlab.units import to_si

    m = re.match(r"^([-+0-9.eE]+)\s*(.*)$", text)
    if not m:
        raise ModelError(f"cannot read {text!r} as a number", field=where)
    for dimension in ("force", "rotational_damping", "rotational_stiffness", "inertia", "angular_velocity",
                      "friction_gradient"):
        try:
            return float(to_si(text, dimension, field=where))
        except JudderlabError:
            pass  # not this dimension: try the next
    raise ModelError(f"cannot read {text!r}: unknown unit", field=where)


#: Other names of preset axes. The presets call the axis of dmu/dv ``gradient`` (the
#: glossary's word); ``slope``, its name before, is still read, and an axes mapping of
#: one's own that calls it ``slope`` is found under ``gradient`` too.
AXIS_ALIASES = {"slope": "gradient", "gradient": "slope"}


def parse_axis(text: str, axes: dict, where: str = "x") -> MapAxis:
    """``"damping=0.01:0.4:50"`` -> MapAxis (50 values from 0.01 to 0.4, ends included).

    ``axes`` maps the preset's names to (path, unit); other names are taken as dotted
    parameter paths. ``slope`` is read as ``gradient`` (:data:`AXIS_ALIASES`); the axis
    keeps the name it was given.
    """
    m = _AXIS.match(text)
    if not m:
        raise ModelError(f"expected NAME=START:STOP:COUNT (e.g. damping=0.01:0.4:50), got {text!r}", field=where)
    name, a, b, n = m.group(1), m.group(2), m.group(3), int(m.group(4))
    if n < 2:
        raise ModelError(f"expected at least 2 values, got {n}", field=where)
    start, stop = _number(a, where), _number(b, where)
    if not (math.isfinite(start) and math.isfinite(stop) and start < stop):
        raise ModelError(f"expected finite START < STOP, got {a.strip()}:{b.strip()} in {text!r}", field=where)
    path, unit = axes.get(name, axes.get(AXIS_ALIASES.get(name, ""), (name, "")))
    if "." not in path:
        raise ModelError(f"unknown axis {name!r}; known: {', '.join(sorted(axes))} or a dotted parameter path",
                         field=where)
    if (path.endswith((".J", ".stiffness")) or path.startswith("clutch.normal_force")) and not min(start, stop) > 0:
        # an inertia, a spring or the clamp load of the slipping clutch is positive
        raise ModelError(f"{name} ({path}) must stay > 0{' ' + unit if unit else ''}, got {a.strip()} .. {b.strip()}",
                         field=where)
    return MapAxis(name, path, np.linspace(start, stop, n), unit)


@dataclass
class MapResult:
    """A parameter map. Arrays are shaped (len(y), len(x)).

    growth_sim : growth rate of the simulated oscillation, Eq. (1) of timedomain. [1/s]
    amplitude : amplitude of the last period of the window. [unit of ``column``]
    growth_linear : largest Re(lambda) over the oscillating modes of the linearised network. [1/s]
    status : per point "ok", "stick-slip", "diverged" or "tie-up".
    metadata : version, preset, inputs, timings.
    """

    x: MapAxis
    y: MapAxis
    growth_sim: np.ndarray
    amplitude: np.ndarray
    growth_linear: np.ndarray
    status: np.ndarray
    column: str
    metadata: dict

    def rows(self):
        X, Y = np.meshgrid(self.x.values, self.y.values)
        for idx in np.ndindex(X.shape):
            yield (float(X[idx]), float(Y[idx]), float(self.growth_sim[idx]), float(self.growth_linear[idx]),
                   float(self.amplitude[idx]), str(self.status[idx]))

    def to_csv_text(self) -> str:
        inputs = json.dumps({k: v for k, v in self.metadata.items() if k != "timing"}, default=str)
        head = [f"# judderlab {self.metadata.get('judderlab', '')} parameter map; {inputs}",
                f"{self.x.name},{self.y.name},growth_sim_per_s,growth_linear_per_s,amplitude,status"]
        lines = [f"{x:.10g},{y:.10g},{g:.8g},{gl:.8g},{a:.8g},{s}" for x, y, g, gl, a, s in self.rows()]
        return "\n".join(head + lines) + "\n"

    def summary(self) -> dict:
        st, counts = np.unique(self.status, return_counts=True)
        agree = np.sign(self.growth_sim) == np.sign(self.growth_linear)
        return {
            "x": {"name": self.x.name, "path": self.x.path, "unit": self.x.unit,
                  "min": float(self.x.values[0]), "max": float(self.x.values[-1]), "count": int(self.x.values.size)},
            "y": {"name": self.y.name, "path": self.y.path, "unit": self.y.unit,
                  "min": float(self.y.values[0]), "max": float(self.y.values[-1]), "count": int(self.y.values.size)},
            "points": int(self.growth_sim.size),
            "unstable_sim": int(np.sum(self.growth_sim > 0)),
            "unstable_linear": int(np.sum(self.growth_linear > 0)),
            "verdict_agreement": float(np.mean(agree)),
            "status_counts": {str(k): int(v) for k, v in zip(st, counts)},
            "metadata": self.metadata,
        }

    def plot_measure(self, quantity: str = "growth_sim") -> np.ndarray:
        """The values the map colours: ``quantity`` with stick-slip points saturated.

        Once stick-slip sets in the simulated oscillation stops growing (its growth rate
        saturates near zero although the point judders most), so for ``growth_sim`` a
        stick-slip or diverged point takes the larger of its simulated and its linear
        growth rate (the growth before saturation), which rises monotonically into the
        unstable corner. [1/s]; ``amplitude``: unchanged. [unit of ``column``]
        """
        z = {"growth_sim": self.growth_sim, "growth_linear": self.growth_linear,
             "amplitude": self.amplitude}[quantity]
        z = np.where(np.isfinite(z), z, np.nan).astype(float)
        if quantity == "growth_sim":
            saturated = np.isin(self.status, ("stick-slip", "diverged"))
            lin = np.where(np.isfinite(self.growth_linear), self.growth_linear, np.nan)
            finite_max = np.nanmax(np.abs(z)) if np.any(np.isfinite(z)) else 1.0
            boost = np.where(np.isfinite(lin), np.fmax(z, lin), finite_max)
            z = np.where(saturated, np.fmax(boost, np.where(np.isfinite(z), z, 0.0)), z)
        return z

    def column_unit(self) -> str:
        """Unit of the oscillating column (``disc.phi`` rad, ``.w``/``.w_rel`` rad/s, ``.v`` m/s)."""
        suffix = self.column.rsplit(".", 1)[-1]
        return {"phi": "rad", "w": "rad/s", "w_rel": "rad/s", "v": "m/s", "torque": "N·m"}.get(suffix, "")

    def plot(self, ax=None, quantity: str = "growth_sim"):
        """Heat map of ``quantity`` ("growth_sim", "growth_linear" or "amplitude") with both
        stability boundaries (sigma = 0 solid, Re(lambda) = 0 dashed).

        Growth maps: a diverging palette (blue decays, red grows) centred on zero, the
        neutral line, on a saturating scale (``tanh(sigma / s)``, ``s`` a quarter of the
        largest rate) so that weak growth is visible and the most unstable corner is the
        most saturated red; stick-slip points are coloured by :meth:`plot_measure` and
        marked. Every colour bar carries its unit.
        """
        from matplotlib.colors import FuncNorm

        if ax is None:  # a pyplot figure, shown by plt.show() or a notebook (map_figure: one without)
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=MAP_FIGSIZE)
        zf = self.plot_measure(quantity)
        X, Y = self.x.values, self.y.values
        if quantity == "amplitude":
            mesh = _cells(ax, X, Y, zf, cmap="magma")
            unit = self.column_unit()
            label = f"oscillation amplitude of {self.column} [{unit or 'unit of the column'}]"
        else:
            lim = float(np.nanmax(np.abs(zf))) if np.any(np.isfinite(zf)) else 1.0
            lim = lim if lim > 0 else 1.0
            scale = lim / 4.0

            def forward(v):
                return np.tanh(np.asarray(v, dtype=float) / scale)

            def inverse(u):
                return scale * np.arctanh(np.clip(np.asarray(u, dtype=float), -0.999999, 0.999999))

            norm = FuncNorm((forward, inverse), vmin=-lim, vmax=lim)
            mesh = _cells(ax, X, Y, zf, cmap="RdBu_r", norm=norm)
            label = ("growth rate σ [1/s] (saturating scale; stick-slip: linear growth)" if quantity == "growth_sim"
                     else "linear growth rate Re(λ) [1/s] (saturating scale)")
        bar = ax.figure.colorbar(mesh, ax=ax, label=label)
        if quantity != "amplitude":
            from judderlab.numfmt import short

            ticks = [v for v in (-lim, -scale, 0.0, scale, lim)]
            bar.set_ticks(ticks, labels=[short(v, 2) for v in ticks])
        handles = []
        saturated = np.isin(self.status, ("stick-slip", "diverged"))
        if quantity != "amplitude" and saturated.any():
            XX, YY = np.meshgrid(X, Y)
            pts = ax.scatter(XX[saturated], YY[saturated], marker="x", s=14, color="k", lw=0.7)
            handles.append((pts, "stick-slip (judders)"))
        for data, style, text in ((self.growth_sim, "-", "boundary, simulation"),
                                  (self.growth_linear, "--", "boundary, linear analysis")):
            d = np.where(np.isfinite(data), data, np.nanmax(np.where(np.isfinite(data), data, 0)) + 1)
            if np.nanmin(d) < 0 < np.nanmax(d):
                cs = ax.contour(X, Y, d, levels=[0.0], colors="k", linestyles=style, linewidths=1.6)
                handles.append((cs.legend_elements()[0][0], text))
        if handles:
            ax.legend([h for h, _ in handles], [t for _, t in handles], loc="best", fontsize=9, framealpha=0.85)
        ax.set_xlabel(f"{self.x.name} [{self.x.unit}]" if self.x.unit else self.x.name)
        ax.set_ylabel(f"{self.y.name} [{self.y.unit}]" if self.y.unit else self.y.name)
        what = ("oscillation amplitude at the window's end" if quantity == "amplitude" else
                "simulated growth (red grows, blue decays)" if quantity == "growth_sim" else
                "linear growth (red grows, blue decays)")
        # y: where matplotlib's automatic placement puts it (no tick labels above the map),
        # without its search for them (a tenth of the drawing's time)
        ax.set_title(f"judder map ({self.metadata.get('preset', 'network')}): {what}", y=1.0)
        return ax

    def write(self, out_dir, stem: str = "map", *, amplitude: bool = False, worker=None) -> list:
        """Write ``<stem>.csv``, ``<stem>.json`` and ``<stem>.png`` (the growth map) to
        ``out_dir`` atomically, with ``amplitude`` also ``<stem>_amplitude.png``.

        ``worker`` (a :class:`judderlab._figure.PlotWorker`, started before the map was
        computed) draws the PNGs while the CSV and the JSON are written; without it they
        are drawn here. On any failure (a file that cannot be written, Ctrl-C) the worker
        is ended before the error leaves, so that it writes nothing into ``out`` after.
        Returns the paths written, the PNGs last.
        """
        from pathlib import Path

        from judderlab._figure import PlotJob, drawing
        from judderlab.atomic import write_text_atomic

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        jobs = [PlotJob(map_figure, (self, "growth_sim"), out / f"{stem}.png")]
        if amplitude:
            jobs.append(PlotJob(map_figure, (self, "amplitude"), out / f"{stem}_amplitude.png"))
        with drawing(jobs, worker) as plots:
            csv_path, json_path = out / f"{stem}.csv", out / f"{stem}.json"
            write_text_atomic(csv_path, self.to_csv_text())
            write_text_atomic(json_path, json.dumps(self.summary(), indent=2, default=str) + "\n")
            return [csv_path, json_path] + plots.finish()


#: Size of a map's figure [in] (825 x 594 pixels at judderlab._figure.DPI).
MAP_FIGSIZE = (7.5, 5.4)

#: Where the map's axes and colour bar sit in its figure (fractions of its width and
#: height): what ``tight_layout`` gives the shipped presets' maps, with room for the
#: longest of their tick labels (c180's gradient axis, -0.0020), fixed so that no layout
#: pass lays out every text once more before the drawing does (0.09 s of 0.28 s per map).
MAP_MARGINS = {"left": 0.14, "right": 0.955, "bottom": 0.11, "top": 0.93}


def map_figure(result: MapResult, quantity: str = "growth_sim"):
    """The figure :meth:`MapResult.write` saves: :meth:`MapResult.plot` of ``quantity`` on a
    figure of its own (Agg canvas, no pyplot, :data:`MAP_MARGINS`; laid out by
    ``tight_layout`` after all where its texts do not fit them, :func:`judderlab._figure.fixed_margins`)."""
    from judderlab._figure import DPI, fixed_margins, new_figure

    fig = new_figure(figsize=MAP_FIGSIZE, dpi=DPI)
    fixed_margins(fig, MAP_MARGINS, "tight")
    result.plot(ax=fig.add_subplot(), quantity=quantity)
    return fig


def _uniform(v) -> bool:
    d = np.diff(np.asarray(v, dtype=float))
    return d.size > 0 and bool(np.all(d > 0)) and np.allclose(d, d[0], rtol=1e-9, atol=0.0)


def _cells(ax, X, Y, z, **style):
    """One coloured cell per grid point, centred on it: an image when both axes are
    evenly spaced (one raster, drawn and laid out in a fraction of the time of 10^4 mesh
    cells, each of which matplotlib turns into a path), else a mesh (``shading="nearest"``).
    Returns the mappable (for the colour bar)."""
    if _uniform(X) and _uniform(Y):
        hx, hy = 0.5 * (X[1] - X[0]), 0.5 * (Y[1] - Y[0])
        return ax.imshow(z, origin="lower", aspect="auto", interpolation="nearest",
                         extent=(X[0] - hx, X[-1] + hx, Y[0] - hy, Y[-1] + hy), **style)
    return ax.pcolormesh(X, Y, z, shading="nearest", **style)


def linear_growth(network, members: dict, *, time: float, clutch_states=None, reference_hz: float | None = None):
    """Largest Re(lambda) over the oscillating modes of the linearised network, per parameter set. [1/s]

    The judder criterion of :func:`~judderlab.analysis.stability.critical_slope`: real
    eigenvalues (e.g. the slow slip-speed drift of a torque-driven engine) are left out;
    -inf where nothing oscillates.

    Parameters
    ----------
    members : dict
        path -> (B,) values, as for ``simulate_batch``.
    reference_hz : float, optional
        also return, per member, the undamped frequency [Hz] of the
        oscillating mode nearest (in log frequency) to this one - the judder mode followed
        across the map (NaN where none oscillates).
    """
    from judderlab.analysis.linear import linearize, modes_of
    from judderlab.analysis.stability import max_growth_rate
    from judderlab.drivetrain.network import with_parameters

    fast = _linear_growth_by_gradient(network, members, time=time, clutch_states=clutch_states,
                                      reference_hz=reference_hz)
    if fast is not None:
        return fast
    B = next(iter(members.values())).size
    out = np.empty(B)
    freq = np.full(B, np.nan)
    for b in range(B):
        net = with_parameters(network, {k: float(v[b]) for k, v in members.items()})
        model = linearize(net, clutch_states=clutch_states, time=time)
        out[b] = max_growth_rate(model, oscillatory=True)
        if reference_hz is not None:
            osc = [m for m in modes_of(model) if m.damped_frequency_hz > 0]
            if osc:
                freq[b] = min(osc, key=lambda m: abs(math.log(m.frequency_hz / reference_hz))).frequency_hz
    return (out, freq) if reference_hz is not None else out


#: Agreement of the gradient-batched linear growth with the point-by-point linearisation,
#: checked on every group's first and last point [1/s]: the two assemble the damping
#: matrix in another order (round-off, ~1e-13 1/s on the thesis presets); beyond this the
#: map falls back to linearising every point.
GRADIENT_BATCH_TOL = 1e-9


def _linear_growth_by_gradient(network, members, *, time, clutch_states, reference_hz):
    """:func:`linear_growth` when one axis is the gradient of a slipping clutch's linear law:
    the network linearised once per value of the other parameters, the gradient put into
    the damping matrix (``LinearModel.damping_with_slope``: Eq. (1) of
    :mod:`judderlab.analysis.linear`, c = i F_n r_m^2 mu', exact for a linear law whose
    operating point does not depend on mu'), the eigenvalues of all points in one batched
    call. None where this does not apply or does not reproduce the point-by-point values
    (GRADIENT_BATCH_TOL on each group's ends): the caller then linearises every point."""
    from judderlab.analysis.linear import linearize, modes_of
    from judderlab.analysis.stability import max_growth_rate
    from judderlab.drivetrain.network import with_parameters
    from judderlab.friction.laws import LinearFriction

    clutches = {c.name: c for c in getattr(network, "clutches", ())}
    grad_path = next((k for k in members if k.endswith(".friction.gradient") and k.count(".") == 2
                      and k.split(".")[0] in clutches
                      and type(clutches[k.split(".")[0]].friction) is LinearFriction), None)
    if grad_path is None:
        return None
    clutch = grad_path.split(".")[0]
    others = [k for k in members if k != grad_path]
    slopes = np.asarray(members[grad_path], dtype=float)
    B = slopes.size
    if B < 64:  # a few points: as cheap point by point
        return None
    keys = np.stack([np.asarray(members[k], dtype=float) for k in others], axis=1) if others else np.zeros((B, 0))
    _, group = np.unique(keys, axis=0, return_inverse=True)
    group = np.asarray(group).reshape(-1)
    states = []
    A = None
    for g in range(int(group.max()) + 1):
        idx = np.flatnonzero(group == g)
        params = {k: float(keys[idx[0], j]) for j, k in enumerate(others)}
        params[grad_path] = float(slopes[idx[0]])
        try:
            model = linearize(with_parameters(network, params), clutch_states=clutch_states, time=time)
        except JudderlabError:
            return None
        if clutch not in model.clutch_vectors or model.n_dof == 0:
            return None
        # A(s) = A + (F s - c) dA: the clutch's damper c g g^T of damping_with_slope, in M^-1
        base = model.state_matrix()
        n = model.n_dof
        g_vec = model.clutch_vectors[clutch]
        dA = np.zeros_like(base)
        dA[n:, n:] = -np.diag(1.0 / np.diag(model.M)) @ np.outer(g_vec, g_vec)
        if A is None:
            A = np.empty((B,) + base.shape)
        elif base.shape != A.shape[1:]:
            return None
        delta = model.clutch_factor[clutch] * slopes[idx] - model.clutch_damping[clutch]
        A[idx] = base[None] + delta[:, None, None] * dA[None]
        states.append((idx, params))
    lam = np.linalg.eigvals(A)  # (B, 2n), one LAPACK call per point inside numpy
    mag = np.abs(lam)
    tol = 1e-6 * np.maximum(mag.max(axis=1), 1.0)  # analysis.linear.eigenvalues: rigid-body ones out
    live = mag > tol[:, None]
    osc = live & (np.abs(lam.imag) > 1e-9 * mag)  # max_growth_rate(oscillatory=True)
    growth = np.where(osc.any(axis=1), np.where(osc, lam.real, -np.inf).max(axis=1), -np.inf)
    freq = np.full(B, np.nan)
    if reference_hz is not None:  # modes_of: the pair's Im > 0 member, real ones have no damped frequency
        mode = live & ~(lam.imag < -tol[:, None] * 1e-3) & ~(np.abs(lam.imag) <= 1e-12 * mag) & (lam.imag > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            f = mag / (2.0 * math.pi)
            dist = np.where(mode, np.abs(np.log(f / reference_hz)), np.inf)
        has = mode.any(axis=1)
        pick = np.argmin(dist, axis=1)
        freq = np.where(has, f[np.arange(B), pick], np.nan)
    # the point-by-point values at the first and last point of the first and last group
    for idx, params in (states[0], states[-1]):
        for b in {int(idx[0]), int(idx[-1])}:
            net = with_parameters(network, {**params, grad_path: float(slopes[b])})
            model = linearize(net, clutch_states=clutch_states, time=time)
            ref = max_growth_rate(model, oscillatory=True)
            if not (ref == growth[b] or abs(ref - growth[b]) <= GRADIENT_BATCH_TOL):
                return None
            if reference_hz is not None:
                osc_modes = [m for m in modes_of(model) if m.damped_frequency_hz > 0]
                ref_f = (min(osc_modes, key=lambda m: abs(math.log(m.frequency_hz / reference_hz))).frequency_hz
                         if osc_modes else math.nan)
                if not (ref_f == freq[b] or abs(ref_f - freq[b]) <= GRADIENT_BATCH_TOL * max(1.0, abs(ref_f))):
                    return None
    return (growth, freq) if reference_hz is not None else growth


def parameter_map(preset, x: MapAxis, y: MapAxis, *, linear: bool = True, dt: float | None = None,
                  output_interval: float = 2e-3, progress=None) -> MapResult:
    """Growth-rate map over ``x`` and ``y`` by batched simulation and linear analysis.

    Parameters
    ----------
    preset : MapPreset
        the network, its oscillating column, mode frequency and window
        (:func:`judderlab.analysis.presets.map_preset`).
    x, y : MapAxis
        the two parameters.
    linear : bool
        also linearise every point (about 0.5 ms per point); the growth of each
        simulated point is then measured over periods of its own judder mode (the
        oscillating mode nearest in frequency to the preset's), else over periods of
        the preset's mode.
    dt : float, optional
        kernel step [s] (default: the engine's, at most 1 ms).
    output_interval : float
        sampling of the analysed column [s]; 2 ms keeps > 40 samples per period of a
        12 Hz mode.
    """
    import time as _time

    from judderlab import __version__
    from judderlab.analysis.timedomain import simulate_growth

    if x.path == y.path:
        raise ModelError(f"both axes vary {x.path}", field="y")
    X, Y = np.meshgrid(x.values, y.values)
    members = {x.path: X.ravel(), y.path: Y.ravel()}
    period = 1.0 / preset.frequency_hz
    if linear:
        t0 = _time.perf_counter()
        t_lin_at = preset.window[0] if preset.time is None else preset.time
        gl, freq = linear_growth(preset.network, members, time=t_lin_at, clutch_states=preset.clutch_states,
                                 reference_hz=preset.frequency_hz)
        t_lin = _time.perf_counter() - t0
        # segment each member's signal by the period of its own judder mode
        period = np.where(np.isfinite(freq) & (freq > 0), 1.0 / np.where(freq > 0, freq, 1.0), period)
    else:
        gl, t_lin = np.full(X.size, np.nan), 0.0
    t0 = _time.perf_counter()
    est = simulate_growth(preset.network, members, column=preset.column, period=period,
                          window=preset.window, output_interval=output_interval, dt=dt, clutch=preset.clutch,
                          progress=progress)
    t_sim = _time.perf_counter() - t0
    shape = X.shape
    meta = {"judderlab": __version__, "preset": preset.name, "column": preset.column,
            "window_s": list(preset.window), "mode_frequency_hz": preset.frequency_hz,
            "x": f"{x.name} ({x.path})", "y": f"{y.name} ({y.path})", "output_interval_s": output_interval,
            "timing": {"simulation_s": t_sim, "linear_s": t_lin}}
    return MapResult(x=x, y=y, growth_sim=est.growth.reshape(shape), amplitude=est.amplitude.reshape(shape),
                     growth_linear=gl.reshape(shape), status=np.asarray(est.status, dtype=object).reshape(shape),
                     column=preset.column, metadata=meta)
