"""Figures of the report as PNG bytes (matplotlib on the Agg canvas, never pyplot).

matplotlib and numpy are imported inside the functions; each function builds a
``matplotlib.figure.Figure``, draws, and returns ``png_bytes(fig)``.
"""

from __future__ import annotations

import io
import math
import re

__all__ = [
    "FigurePNG",
    "colorbar_labels",
    "launch_png",
    "map_pngs",
    "laws_png",
    "mu_v_png",
    "png_bytes",
    "programme_png",
    "r_factor_png",
    "trace_png",
]

DPI = 90  # the smallest resolution a figure is rendered at
TARGET_WIDTH_PX = 1800  # rendered width: 1.5x the page's content width (about 1190 px at 1400 px)


def _figure(width, height):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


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
    return png_bytes(fig)


def trace_png(trace, title: str = "") -> bytes:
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
    return png_bytes(fig)


def mu_v_png(curves) -> bytes:
    """mu(v) scatter and the pooled fitted law per condition (Figs. 54-62), identify's plot."""
    from judderlab.identify.plots import plot_conditions

    fig = plot_conditions(curves, ncols=3, max_points=4000)
    return png_bytes(fig)


def laws_png(conditions, title: str, v_max: float = 10.0) -> bytes:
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
    return png_bytes(fig)


def programme_png(stages, threshold: float = 0.10) -> bytes:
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
    return png_bytes(fig)


def launch_png(result, acceptable_p2p: float = 1.4) -> bytes:
    """Speeds and longitudinal acceleration of a launch (thesis Figs. 74-76) with the band
    of acceptable judder: |a_band| <= acceptable_p2p / 2 (Table 2 note 2.5). [m/s^2]"""
    from judderlab.vehicle.plots import plot_launch

    fig = _figure(8.0, 5.6)
    axes = fig.subplots(2, 1, sharex=True)
    plot_launch(result, axes=axes, acceptable_p2p=acceptable_p2p)  # draws the grey band
    return png_bytes(fig)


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
    out = []
    for quantity in ("growth_sim", "amplitude"):
        fig = _figure(7.5, 5.4)
        result.plot(ax=fig.add_subplot(), quantity=quantity)
        out.append(png_bytes(fig))
    return tuple(out)
