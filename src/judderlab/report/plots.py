"""Figures of the report as PNG bytes (matplotlib on the Agg canvas, never pyplot).

matplotlib and numpy are imported inside the functions. Each ``*_png`` function returns
the PNG of the figure its ``*_figure`` function builds (:func:`figure_png`): drawn at
once, or - inside a :class:`FigureBatch`, as ``judderlab report`` runs - a
:class:`PendingPNG` that the batch's :class:`judderlab._figure.PlotWorker` draws in
another process, two at a time, once the sections are made (the worker imports
matplotlib while the report reads its inputs and makes them);
:func:`judderlab.report.html.image` places a pending figure as a marker that
:meth:`FigureBatch.resolve` replaces with the drawn image. Either way the same code
draws the same figure: the page is the same, byte for byte.
"""

from __future__ import annotations

import contextvars
import io
import math
import re
from dataclasses import dataclass

from judderlab._figure import PlotJob

__all__ = [
    "FigureBatch",
    "FigurePNG",
    "PendingPNG",
    "colorbar_labels",
    "drawing_version",
    "figure_png",
    "launch_figure",
    "launch_png",
    "laws_figure",
    "laws_png",
    "map_figure",
    "map_pngs",
    "mu_v_figure",
    "mu_v_png",
    "png_bytes",
    "programme_figure",
    "programme_png",
    "r_factor_figure",
    "r_factor_png",
    "trace_figure",
    "trace_png",
]

DPI = 90  # the smallest resolution a figure is rendered at
TARGET_WIDTH_PX = 1800  # rendered width: 1.5x the page's content width (about 1190 px at 1400 px)


def _figure(width, height):
    from judderlab._figure import new_figure

    return new_figure(figsize=(width, height), layout="constrained")


class FigurePNG(bytes):
    """PNG bytes of a figure the report drew, with the labels of its colour bars.

    ``colorbars`` : tuple of str, one per colour bar of the figure (its axis label, ""
    when it has none); :func:`judderlab.report.html.image` writes them into the page
    (``data-colorbars``) so that a test can refuse an unlabelled colour bar.
    """

    colorbars: tuple = ()


def colorbar_labels(fig) -> tuple:
    """The axis label of every colour bar of ``fig`` ("" for an unlabelled one)."""
    labels = []
    for ax in fig.axes:
        if getattr(ax, "_colorbar", None) is not None:
            labels.append(ax.get_ylabel() or ax.get_xlabel() or "")
    return tuple(labels)


def png_bytes(fig, dpi: float | None = None) -> FigurePNG:
    """The figure rendered as PNG (:class:`FigurePNG`: bytes with the colour bars' labels).

    ``dpi`` None: the resolution that makes the image :data:`TARGET_WIDTH_PX` wide (the
    page shows figures at the content width, so text stays sharp at 1.5x).
    """
    if dpi is None:
        dpi = max(DPI, TARGET_WIDTH_PX / float(fig.get_figwidth()))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    png = FigurePNG(buf.getvalue())
    png.colorbars = colorbar_labels(fig)
    return png


#: The batch the figures of the running report go to (None: drawn at once).
_BATCH: contextvars.ContextVar = contextvars.ContextVar("judderlab_report_figures", default=None)


def figure_png(draw, *args):
    """The PNG of the figure ``draw(*args)`` builds: :func:`png_bytes` of it now, or within
    a :class:`FigureBatch` a :class:`PendingPNG` the batch draws later (``draw`` a
    module-level function, ``args`` what the figure needs, picklable)."""
    batch = _BATCH.get()
    if batch is None:
        return png_bytes(draw(*args))
    return batch.add(draw, args)


def drawing_version() -> str | None:
    """The version of the matplotlib that draws the figures of the running
    :class:`FigureBatch` (the process that draws them imports it, not this one), or None
    when no batch runs or it has no figure."""
    batch = _BATCH.get()
    if batch is None or not batch._jobs:
        return None
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("matplotlib")
    except PackageNotFoundError:
        return "?"


class PendingPNG:
    """A figure of a :class:`FigureBatch` not drawn yet: what :func:`figure_png` returns
    in a batch. :func:`judderlab.report.html.image` places it as a marker; the drawn
    :class:`FigurePNG` is :meth:`FigureBatch.png` of it once the batch has finished."""

    __slots__ = ("batch", "index")

    def __init__(self, batch: FigureBatch, index: int):
        self.batch, self.index = batch, index

    def __repr__(self) -> str:
        return f"PendingPNG({self.index})"

    def marker(self, alt: str, full_width=None) -> str:
        """What stands in the page for ``image(self, alt, full_width=full_width)`` until
        :meth:`FigureBatch.resolve` replaces it."""
        return self.batch.place(self, alt, full_width)


@dataclass(frozen=True)
class _ReportFigureJob(PlotJob):
    """A :class:`judderlab._figure.PlotJob` that writes the report's PNG bytes
    (:func:`png_bytes`: its resolution, Pillow's default compression) and, beside them as
    ``<name>.colorbars.json``, the labels of the figure's colour bars."""

    def run(self) -> None:
        import json
        from pathlib import Path

        from judderlab.atomic import write_atomic, write_text_atomic

        png = png_bytes(self.draw(*self.args))
        path = Path(self.path)
        write_text_atomic(path.with_name(path.name + ".colorbars.json"), json.dumps(list(png.colorbars)), field=None)
        write_atomic(path, lambda tmp: Path(tmp).write_bytes(png), field=None)  # last: written, the labels are too


class FigureBatch:
    """The figures of one report, drawn by a :class:`judderlab._figure.PlotWorker`.

    Use as a context manager around the work whose figures it collects: it starts the
    worker (which imports matplotlib meanwhile) and a temporary folder in ``folder``
    (None: the system's) for the PNGs; in it :func:`figure_png` returns
    :class:`PendingPNG` s and :func:`judderlab.report.html.image` markers. :meth:`finish`
    hands every figure to the worker and waits for them (a figure the worker does not
    deliver is drawn here); :meth:`resolve` then puts the images in place of the
    markers. Leaving the context ends the worker and removes the folder. ``start=False``:
    no worker, every figure drawn here by :meth:`finish`.
    """

    def __init__(self, folder=None, *, start: bool = True):
        import secrets
        import tempfile

        from judderlab._figure import PlotWorker

        try:
            self._folder = tempfile.mkdtemp(prefix=".judderlab-report-figures-", dir=folder)
        except OSError:  # a folder that cannot be written to: the system's (DIR's own error comes later)
            self._folder = tempfile.mkdtemp(prefix="judderlab-report-figures-")
        self._worker = PlotWorker(start=start)
        self._marker = f"judderlab-figure-{secrets.token_hex(8)}"
        self._jobs: list[_ReportFigureJob] = []
        self._places: list[tuple] = []
        self._pngs: list[FigurePNG] | None = None
        self._token = None

    def __enter__(self) -> FigureBatch:
        self._token = _BATCH.set(self)
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def add(self, draw, args) -> PendingPNG:
        """A figure to draw: ``draw(*args)`` (see :func:`figure_png`)."""
        from pathlib import Path

        if self._pngs is not None:
            raise RuntimeError("the report's figures were drawn already")
        self._jobs.append(_ReportFigureJob(draw, tuple(args), Path(self._folder) / f"figure_{len(self._jobs)}.png"))
        return PendingPNG(self, len(self._jobs) - 1)

    def place(self, pending: PendingPNG, alt: str, full_width) -> str:
        """The marker that stands for ``image(pending, alt, full_width=full_width)`` in the page."""
        self._places.append((pending.index, alt, full_width))
        return f"<!--{self._marker} {len(self._places) - 1}-->"

    def finish(self) -> list[FigurePNG]:
        """Draw every figure added (by the worker, else here); the PNGs in the order added."""
        import json
        from pathlib import Path

        if self._pngs is None:
            if self._token is not None:  # the figures asked for from now on are drawn at once
                _BATCH.reset(self._token)
                self._token = None
            self._worker.submit(self._jobs)
            pngs = []
            for path in self._worker.finish():
                png = FigurePNG(Path(path).read_bytes())
                png.colorbars = tuple(json.loads(Path(path).with_name(path.name + ".colorbars.json").read_text()))
                pngs.append(png)
            self._pngs = pngs
        return self._pngs

    def png(self, value):
        """``value`` drawn: the :class:`FigurePNG` of a :class:`PendingPNG` of this batch
        (after :meth:`finish`), any other value as it is."""
        if isinstance(value, PendingPNG) and value.batch is self:
            return self.finish()[value.index]
        return value

    def resolve(self, text: str) -> str:
        """``text`` with every marker of this batch replaced by its image (after :meth:`finish`)."""
        from judderlab.report.html import image

        pngs = self.finish()

        def put(match):
            index, alt, full_width = self._places[int(match.group(1))]
            return image(pngs[index], alt, full_width=full_width)

        return re.sub(f"<!--{self._marker} ([0-9]+)-->", put, text)

    def close(self) -> None:
        """End the worker, remove the temporary folder (the PNGs drawn stay in memory)."""
        import shutil

        if self._token is not None:
            _BATCH.reset(self._token)
            self._token = None
        self._worker.close()
        shutil.rmtree(self._folder, ignore_errors=True)


def condition_sort_key(names):
    """Plain temperatures ascending, then after-cooling ones, then the rest (first-seen order)."""
    first_seen = {name: k for k, name in enumerate(dict.fromkeys(names))}
    pattern = re.compile(r"(after-cooling-)?(\d+(?:\.\d+)?)C")

    def key(name):
        m = pattern.fullmatch(name)
        if m is None:
            return (2, 0.0, first_seen.get(name, 0))
        return (1 if m.group(1) else 0, float(m.group(2)), first_seen.get(name, 0))

    return key


def r_factor_png(cases, threshold: float = 0.10, vehicle_range=(0.05, 0.10)) -> bytes:
    """The PNG of :func:`r_factor_figure` (:func:`figure_png`)."""
    return figure_png(r_factor_figure, cases, threshold, vehicle_range)


def r_factor_figure(cases, threshold: float = 0.10, vehicle_range=(0.05, 0.10)):
    """R per material and condition (bars), R_lin (crosses), the 0.10 N*m*s/rad line.

    Thesis Figs. 63/71; one panel per motor speed.

    Parameters
    ----------
    cases : list of dict  bench records (``material``, ``condition``, ``speed_rpm``,
        ``R_Nms``, ``R_lin_Nms``, ``flag``). [rpm], [N*m*s/rad]
    threshold : float  verdict line. [N*m*s/rad]
    vehicle_range : (float, float)  driveline damping of current vehicles (Albers). [N*m*s/rad]
    """
    speeds = list(dict.fromkeys(c["speed_rpm"] for c in cases))
    materials = list(dict.fromkeys(c["material"] for c in cases))
    names = [c["condition"] for c in cases]
    conditions = sorted(dict.fromkeys(names), key=condition_sort_key(names))
    fig = _figure(max(6.5, 1.25 * len(conditions) + 4.0), 3.4 * len(speeds))
    axes = fig.subplots(len(speeds), 1, squeeze=False)[:, 0]
    width = 0.8 / max(1, len(materials))
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"]
    for ax, speed in zip(axes, speeds):
        ax.axhspan(*vehicle_range, color="0.88", lw=0, label="vehicle driveline damping 0.05-0.10")
        ax.axhline(threshold, color="tab:red", ls="--", lw=1.2, label=f"R = {threshold:.2f} N*m*s/rad")
        ax.axhline(0.0, color="0.3", lw=0.6)
        for m_i, material in enumerate(materials):
            for c_i, cond in enumerate(conditions):
                match = [c for c in cases if c["material"] == material and c["condition"] == cond
                         and c["speed_rpm"] == speed]
                if not match:
                    continue
                c = match[0]
                x = c_i - 0.4 + width * (m_i + 0.5)
                r = c.get("R_Nms")
                if r is not None and math.isfinite(r):
                    ax.bar(x, r, width * 0.9, color=colors[m_i % len(colors)], label=material,
                           hatch="//" if c.get("flag") else None, edgecolor="k" if c.get("flag") else None)
                else:
                    ax.text(x, 0.0, "n/m", ha="center", va="bottom", fontsize=7)
                if c.get("R_lin_Nms") is not None:
                    ax.plot([x], [c["R_lin_Nms"]], marker="x", color="k", ms=5, ls="none",
                            label="R_lin (linearised)")
        ax.set_xticks(range(len(conditions)))
        ax.set_xticklabels(conditions, rotation=20, ha="right", fontsize=8)
        ax.set_ylabel("R [N*m*s/rad]")
        ax.set_title(f"R factor per material and condition, {speed:g} rpm", fontsize=9)
        handles, labels = ax.get_legend_handles_labels()
        unique = dict(zip(labels, handles))
        ax.legend(unique.values(), unique.keys(), fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def trace_png(trace, title: str = "") -> bytes:
    """The PNG of :func:`trace_figure` (:func:`figure_png`)."""
    return figure_png(trace_figure, trace, title)


def trace_figure(trace, title: str = ""):
    """Bar angle and disc speed against time, coupled then free, with the windows (Fig. 51)."""
    fig = _figure(8.0, 5.0)
    ax_angle, ax_speed = fig.subplots(2, 1, sharex=True)
    for ax in (ax_angle, ax_speed):
        ax.axvspan(*trace.coupled, color="tab:blue", alpha=0.10, lw=0, label="coupled window (slipping)")
        ax.axvspan(*trace.free, color="tab:green", alpha=0.10, lw=0, label="free window (ring-down)")
    ax_angle.plot(trace.t, trace.angle, color="tab:blue", lw=0.9)
    ax_angle.set_ylabel("bar angle [rad]")
    ax_speed.plot(trace.t, trace.speed, color="tab:red", lw=0.9)
    ax_speed.set_ylabel("disc speed [rad/s]")
    ax_speed.set_xlabel("t [s]")
    ax_angle.legend(loc="upper right", fontsize=7)
    ax_angle.set_title(title or f"{trace.material} {trace.condition} {trace.speed_rpm:g} rpm, "
                       f"C_maq {trace.damping:.3f} N*m*s/rad", fontsize=9)
    return fig


def mu_v_png(curves) -> bytes:
    """The PNG of :func:`mu_v_figure` (:func:`figure_png`)."""
    return figure_png(mu_v_figure, curves)


def mu_v_figure(curves):
    """mu(v) scatter and the pooled fitted law per condition (Figs. 54-62), identify's plot."""
    from judderlab.identify.plots import plot_conditions

    return plot_conditions(curves, ncols=3, max_points=4000)


def laws_png(conditions, title: str, v_max: float = 10.0) -> bytes:
    """The PNG of :func:`laws_figure` (:func:`figure_png`)."""
    return figure_png(laws_figure, conditions, title, v_max)


def laws_figure(conditions, title: str, v_max: float = 10.0):
    """Friction laws mu(v) per condition over 0..v_max, with the 95 % band where known.

    Parameters
    ----------
    conditions : list of (name, law, band) where law is a friction law (``law.mu(v)`` on
        arrays of v [m/s]) and band is None or (mu0_ci, slope_ci) of a linear law.
    title : str
    v_max : float  upper end of the speed axis. [m/s]
    """
    import numpy as np

    fig = _figure(6.5, 3.8)
    ax = fig.add_subplot()
    v = np.linspace(0.0, v_max, 200)
    for k, (name, law, band) in enumerate(conditions):
        mu = np.asarray(law.mu(v), dtype=float)
        line, = ax.plot(v, mu, lw=1.6, label=str(name))
        if band is not None:
            (m_lo, m_hi), (s_lo, s_hi) = band
            corners = np.array([m + s * v for m in (m_lo, m_hi) for s in (s_lo, s_hi)])
            ax.fill_between(v, corners.min(axis=0), corners.max(axis=0), color=line.get_color(), alpha=0.18, lw=0)
    ax.set_xlabel("sliding speed v at r_m [m/s]")
    ax.set_ylabel("friction coefficient μ [-]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def programme_png(stages, threshold: float = 0.10) -> bytes:
    """The PNG of :func:`programme_figure` (:func:`figure_png`)."""
    return figure_png(programme_figure, stages, threshold)


def programme_figure(stages, threshold: float = 0.10):
    """R median with the 25-75 % box and 5-95 % whiskers per programme stage, 0.10 line.

    stages : list of dict  stage records of ``judderlab programme`` (``stage``,
        ``R_median_Nms``, ``R_p25_Nms``, ``R_p75_Nms``, ``R_p05_Nms``, ``R_p95_Nms``). [N*m*s/rad]
    """
    fig = _figure(max(6.5, 0.55 * len(stages) + 3.0), 3.6)
    ax = fig.add_subplot()
    ax.axhline(threshold, color="tab:red", ls="--", lw=1.2, label=f"R = {threshold:.2f} N*m*s/rad")
    for i, st in enumerate(stages):
        med, p25, p75, p05, p95 = (st.get(k) for k in ("R_median_Nms", "R_p25_Nms", "R_p75_Nms", "R_p05_Nms",
                                                       "R_p95_Nms"))
        if med is None:
            continue
        if p05 is not None and p95 is not None:
            ax.plot([i, i], [p05, p95], color="0.4", lw=1.0)
        if p25 is not None and p75 is not None:
            ax.bar(i, p75 - p25, 0.6, bottom=p25, color="tab:blue", alpha=0.5)
        ax.plot([i - 0.3, i + 0.3], [med, med], color="k", lw=1.5)
    ax.set_xticks(range(len(stages)))
    ax.set_xticklabels([str(st.get("stage")) for st in stages], rotation=30, ha="right", fontsize=7)
    ax.set_ylabel("R [N*m*s/rad]")
    ax.set_title("R per programme stage: median, 25-75 % (box), 5-95 % (whiskers)", fontsize=9)
    ax.legend(fontsize=7)
    return fig


def launch_png(result, acceptable_p2p: float = 1.4) -> bytes:
    """The PNG of :func:`launch_figure` (:func:`figure_png`)."""
    return figure_png(launch_figure, result, acceptable_p2p)


def launch_figure(result, acceptable_p2p: float = 1.4):
    """Speeds and longitudinal acceleration of a launch (thesis Figs. 74-76) with the band
    of acceptable judder: |a_band| <= acceptable_p2p / 2 (Table 2 note 2.5). [m/s^2]"""
    from judderlab.vehicle.plots import plot_launch

    fig = _figure(8.0, 5.6)
    axes = fig.subplots(2, 1, sharex=True)
    plot_launch(result, axes=axes, acceptable_p2p=acceptable_p2p)  # draws the grey band
    return fig


def map_from_saved(directory, summary: dict):
    """A :class:`judderlab.analysis.maps.MapResult` rebuilt from a saved ``map.csv`` and ``map.json``.

    Parameters
    ----------
    directory : path of a ``judderlab map --out`` directory.
    summary : dict  its ``map.json`` (axes, metadata).

    Raises
    ------
    judderlab.errors.InputFileError
        when ``map.csv`` is missing, unreadable or not the grid ``map.json`` describes.
    """
    from pathlib import Path

    import numpy as np

    from judderlab.analysis.maps import MapAxis, MapResult
    from judderlab.errors import InputFileError
    from judderlab.inputfile import read_input_text

    path = Path(directory) / "map.csv"
    lines = [ln for ln in read_input_text(path, "map table", kind="csv").splitlines() if ln and not ln.startswith("#")]
    if len(lines) < 2:
        raise InputFileError("no grid points", file=path)
    head = lines[0].split(",")
    rows = [ln.split(",") for ln in lines[1:]]
    try:
        xs = np.array([float(r[0]) for r in rows])
        ys = np.array([float(r[1]) for r in rows])
        cols = {name: np.array([float(r[k]) for r in rows]) for k, name in enumerate(head[2:5], start=2)}
        status = np.array([r[5] for r in rows])
    except (ValueError, IndexError):
        raise InputFileError("not a judderlab map table (x, y, growth_sim, growth_linear, amplitude, status)",
                             file=path) from None
    xv, yv = np.unique(xs), np.unique(ys)
    if xv.size * yv.size != len(rows):
        raise InputFileError(f"{len(rows)} points are not a {xv.size} x {yv.size} grid", file=path)
    ix, iy = np.searchsorted(xv, xs), np.searchsorted(yv, ys)

    def grid(values, fill=np.nan):
        out = np.full((yv.size, xv.size), fill, dtype=values.dtype if values.dtype.kind == "U" else float)
        out[iy, ix] = values
        return out

    sx, sy = summary.get("x") or {}, summary.get("y") or {}
    meta = dict(summary.get("metadata") or {})
    column = str(meta.get("column") or "")
    return MapResult(MapAxis(str(sx.get("name", head[0])), str(sx.get("path", "")), xv, str(sx.get("unit") or "")),
                     MapAxis(str(sy.get("name", head[1])), str(sy.get("path", "")), yv, str(sy.get("unit") or "")),
                     grid(cols.get("growth_sim_per_s", np.full(len(rows), np.nan))),
                     grid(cols.get("amplitude", np.full(len(rows), np.nan))),
                     grid(cols.get("growth_linear_per_s", np.full(len(rows), np.nan))),
                     grid(status, ""), column, meta)


def map_pngs(result) -> tuple:
    """The judder map drawn for the report: (growth map PNG, amplitude map PNG).

    Growth: diverging palette centred on the neutral line on a saturating scale, the
    unstable corner most saturated (:meth:`judderlab.analysis.maps.MapResult.plot`);
    amplitude with its unit on the colour bar.
    """
    return tuple(figure_png(map_figure, result, quantity) for quantity in ("growth_sim", "amplitude"))


def map_figure(result, quantity: str = "growth_sim"):
    """One of the report's two map figures (:func:`map_pngs`): ``quantity`` "growth_sim"
    or "amplitude" of the :class:`judderlab.analysis.maps.MapResult` ``result``."""
    fig = _figure(7.5, 5.4)
    result.plot(ax=fig.add_subplot(), quantity=quantity)
    return fig
