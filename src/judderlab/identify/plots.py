"""Plots of mu against sliding speed with the fitted law, per condition (thesis Figs. 54-62).

Each panel shows the mu(v) points of a condition's engagements as a scatter and the
pooled fitted law as a line over the speed range of the points; the legend gives the
law (mu0 and slope for the linear law, the coefficients for a polynomial), the 95 %
intervals when given, R^2 and the number of engagements.

matplotlib is imported inside the functions and figures are built on the Agg canvas
(``matplotlib.figure.Figure`` + ``FigureCanvasAgg``), never through ``pyplot``: no
global figure state, no display needed, nothing changes the caller's backend.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from judderlab.atomic import write_atomic

__all__ = ["ConditionCurve", "curves_writer", "plot_condition", "plot_conditions", "save_figure", "law_label"]


@dataclass(frozen=True)
class ConditionCurve:
    """What one panel shows.

    Attributes
    ----------
    condition : str  the condition's name (panel title).
    points : sequence  one entry per engagement: MuPoints, or (v [m/s], mu [-]) pairs.
    params : dict  the pooled fit, keyword arguments of the law (``mu0``, ``gradient``
        [s/m] of the linear law, or ``coefficients`` of the polynomial, increasing power).
    mu0_ci, slope_ci : (float, float) or None  95 % intervals of mu0 [-] and mu' [s/m].
    r2 : float or None  coefficient of determination of the pooled fit. [-]
    """

    condition: str
    points: Sequence
    params: dict
    mu0_ci: tuple | None = None
    slope_ci: tuple | None = None
    r2: float | None = None


def _pairs(points):
    out = []
    for p in points:
        v, mu = (p.v, p.mu) if hasattr(p, "v") else (p[0], p[1])
        out.append((np.asarray(v, dtype=float).ravel(), np.asarray(mu, dtype=float).ravel()))
    return out


def _evaluate(params, v):
    if "coefficients" in params:
        return np.polynomial.polynomial.polyval(v, np.asarray(params["coefficients"], dtype=float))
    return float(params["mu0"]) + float(params["gradient"]) * v


_POWERS = {1: "", 2: "²", 3: "³"}


def _signed(x, digits):
    return f"{'−' if x < 0 else '+'} {abs(x):.{digits}f}"


def law_label(params, *, mu0_ci=None, slope_ci=None, r2=None) -> str:
    """Legend text of a fitted law, e.g. ``μ = 0.430 − 0.0030 v`` with intervals below.

    Parameters
    ----------
    params : dict  ``mu0``/``gradient`` or ``coefficients`` (see :class:`ConditionCurve`).
    mu0_ci, slope_ci : (float, float), optional  95 % intervals. [-], [s/m]
    r2 : float, optional  [-]
    """
    if "coefficients" in params:
        c = [float(x) for x in params["coefficients"]]
        terms = [f"{c[0]:.3f}"] + [f"{_signed(ck, 4)} v" + _POWERS.get(k, f"^{k}") for k, ck in enumerate(c) if k]
        lines = ["μ = " + " ".join(terms)]
    else:
        lines = [f"μ = {float(params['mu0']):.3f} {_signed(float(params['gradient']), 4)} v"]
    if mu0_ci is not None:
        lines.append(f"μ0 95 % [{mu0_ci[0]:.3f}, {mu0_ci[1]:.3f}]")
    if slope_ci is not None:
        lines.append(f"μ' 95 % [{slope_ci[0]:+.4f}, {slope_ci[1]:+.4f}] s/m")
    if r2 is not None and math.isfinite(r2):
        lines.append(f"R² = {r2:.3f}")
    return "\n".join(lines)


def _new_axes(figsize=(6.0, 4.2)):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def plot_condition(points, params, *, condition: str | None = None, mu0_ci=None, slope_ci=None, r2=None,
                   ax=None, max_points: int = 20000, seed: int = 0):
    """mu against v of one condition: the points and the pooled fitted law.

    Parameters
    ----------
    points : sequence
        one entry per engagement: MuPoints or (v, mu) pairs. [m/s], [-]
    params : dict
        the fitted law (``mu0``/``gradient`` [-, s/m], or ``coefficients``).
    condition : str, optional
        panel title.
    mu0_ci, slope_ci : (float, float), optional
        95 % intervals shown in the legend. [-], [s/m]
    r2 : float, optional
        R^2 shown in the legend. [-]
    ax : matplotlib Axes, optional
        draw here; default a new Figure (Agg canvas) with one Axes.
    max_points : int
        at most this many points are drawn, a seeded random subset when there are more
        (the fitted line is not affected; the legend counts all points).
    seed : int
        seed of that subset.

    Returns
    -------
    matplotlib.axes.Axes  (its ``.figure`` is the Figure)
    """
    if ax is None:
        _, ax = _new_axes()
    pairs = _pairs(points)
    v = np.concatenate([p[0] for p in pairs]) if pairs else np.empty(0)
    mu = np.concatenate([p[1] for p in pairs]) if pairs else np.empty(0)
    ok = np.isfinite(v) & np.isfinite(mu)
    v, mu = v[ok], mu[ok]
    n_all = v.size
    if n_all > max_points:
        keep = np.sort(np.random.default_rng(seed).choice(n_all, size=max_points, replace=False))
        v_plot, mu_plot = v[keep], mu[keep]
    else:
        v_plot, mu_plot = v, mu
    ax.scatter(v_plot, mu_plot, s=4, alpha=0.35, color="tab:blue", linewidths=0, rasterized=True,
               label=f"{len(pairs)} engagements, {n_all:,} points")
    lo, hi = (float(v.min()), float(v.max())) if n_all else (0.0, 1.0)
    grid = np.linspace(lo, hi, 200)
    ax.plot(grid, _evaluate(params, grid), color="tab:red", lw=2.0,
            label=law_label(params, mu0_ci=mu0_ci, slope_ci=slope_ci, r2=r2))
    ax.set_xlabel("sliding speed v at r_m [m/s]")
    ax.set_ylabel("friction coefficient μ [-]")
    if condition is not None:
        ax.set_title(str(condition))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small", framealpha=0.85)
    return ax


def plot_conditions(curves: Sequence[ConditionCurve], *, ncols: int = 3, max_points: int = 20000,
                    share_y: bool = True):
    """One panel per condition (:func:`plot_condition`) in a grid.

    Parameters
    ----------
    curves : sequence of ConditionCurve
    ncols : int  panels per row.
    max_points : int  per panel, see :func:`plot_condition`.
    share_y : bool  one mu axis for all panels (compare the levels across conditions).

    Returns
    -------
    matplotlib.figure.Figure  with the panels in ``fig.axes`` in the order of ``curves``
    (unused grid cells removed).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    curves = list(curves)
    if not curves:
        raise ValueError("no conditions to plot")
    ncols = max(1, min(int(ncols), len(curves)))
    nrows = math.ceil(len(curves) / ncols)
    fig = Figure(figsize=(5.2 * ncols, 4.0 * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharey=share_y).ravel()
    for ax, curve in zip(axes, curves):
        plot_condition(curve.points, curve.params, condition=curve.condition, mu0_ci=curve.mu0_ci,
                       slope_ci=curve.slope_ci, r2=curve.r2, ax=ax, max_points=max_points)
    for ax in axes[len(curves):]:
        ax.remove()
    return fig


def save_figure(figure, path: str | PathLike[str], *, dpi: float = 150, overwrite: bool = False,
                inputs: Sequence[str | PathLike[str]] = ()) -> Path:
    """Save a Figure (or the figure of an Axes) atomically; the format is the suffix of ``path``.

    Parameters
    ----------
    figure : matplotlib Figure or Axes
    path : path  e.g. ``mu_v.png``, ``.pdf``, ``.svg``.
    dpi : float  resolution of raster output. [1/inch]
    overwrite : bool  replace an existing ``path``.
    inputs : sequence of path  the input records; never written over, even with ``overwrite``.

    Raises
    ------
    judderlab.errors.OutputExistsError
        (a FileExistsError) ``path`` is an input, or exists and ``overwrite`` is false.
    ValueError
        ``path`` has no suffix to name the format.
    """
    path, write = figure_writer(figure, path, dpi=dpi, overwrite=overwrite, inputs=inputs)
    return write_atomic(path, write)


def curves_writer(curves, path, *, dpi: float = 150, overwrite: bool = False, inputs=(), worker=None) -> tuple:
    """``(path, write)`` of :func:`figure_writer` for :func:`plot_conditions` of ``curves``.

    A PNG (``path`` ending in ``.png``) is a :class:`judderlab._figure.PlotJob` written by
    :func:`judderlab._figure.save_png` into a temporary folder of the system's, which
    ``write(tmp)`` copies to ``tmp``: ``worker`` (a :class:`judderlab._figure.PlotWorker`,
    started before the identification) draws it from now on, beside the caller's other
    work, and ``write`` waits for it (or draws it, where the worker did not deliver);
    without a worker ``write`` draws it. The same file either way. Another format is drawn
    here, at once."""
    if Path(path).suffix.lower() != ".png":
        return figure_writer(plot_conditions(curves), path, dpi=dpi, overwrite=overwrite, inputs=inputs)
    import shutil
    import tempfile
    import weakref

    from judderlab._figure import PlotJob, PlotWorker
    from judderlab.identify.export import check_report_target

    path = check_report_target(Path(path), inputs, overwrite)
    folder = tempfile.mkdtemp(prefix="judderlab-identify-")
    worker = worker if worker is not None else PlotWorker(start=False)
    worker.submit([PlotJob(plot_conditions, (list(curves),), Path(folder) / "mu_v.png", dpi=dpi)])

    def write(tmp):
        drawn, = worker.finish()
        _copy_png(drawn, tmp)

    weakref.finalize(write, shutil.rmtree, folder, ignore_errors=True)  # once written, or not at all
    return path, write


def _copy_png(drawn, tmp) -> None:
    """Copy the PNG drawn into the temporary folder to the output's temporary ``tmp``."""
    import shutil

    shutil.copyfile(drawn, tmp)


def figure_writer(figure, path, *, dpi: float = 150, overwrite: bool = False, inputs=()) -> tuple:
    """``(path, write)``: the checks of :func:`save_figure` made, ``write(tmp)`` saves the figure
    to ``tmp`` in the format of ``path``'s suffix (for :func:`judderlab.atomic.write_files_atomic`)."""
    from judderlab.identify.export import check_report_target

    path = Path(path)
    fig = getattr(figure, "figure", figure) if not hasattr(figure, "savefig") else figure
    fmt = path.suffix.lower().lstrip(".")
    if not fmt:
        raise ValueError(f"{path}: no suffix to name the image format (e.g. .png)")
    path = check_report_target(path, inputs, overwrite)
    return path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=dpi)
