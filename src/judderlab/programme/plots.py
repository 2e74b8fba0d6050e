"""Plots of a bench programme (matplotlib is imported inside the functions only).

* :func:`plot_stages` - R per stage (median, 25-75 % box, 5-95 % whiskers) with the
  0.10 N*m*s/rad threshold, and the share of judder-prone engagements with its 95 %
  interval (the probability of judder per stage);
* :func:`plot_history` - plate temperature and R of every engagement along the programme.
"""

from __future__ import annotations

import numpy as np

from judderlab.bench.r_factor import R_THRESHOLD as _THRESHOLD

__all__ = ["history_figure", "plot_history", "plot_stages", "stages_figure"]

#: The engagement columns :func:`plot_history` draws (all a run folder's plot worker is given).
HISTORY_KEYS = ("plate_degC", "flywheel_degC", "R_Nms", "verdict")


def plot_stages(result, axes=None):
    """R distribution and P(judder) per stage. Returns the pair of Axes."""
    if axes is None:  # a pyplot figure, shown by plt.show() or a notebook (stages_figure: one without)
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(2, 1, sharex=True, figsize=_stages_figsize(result), constrained_layout=True)
    ax_r, ax_p = axes
    x = np.arange(len(result.stages))
    for i, s in enumerate(result.stages):
        ax_r.plot([i, i], [s.R_p05_Nms, s.R_p95_Nms], color="0.4", lw=1.0)
        ax_r.bar(i, s.R_p75_Nms - s.R_p25_Nms, 0.6, bottom=s.R_p25_Nms, color="tab:blue", alpha=0.5)
        ax_r.plot([i - 0.3, i + 0.3], [s.R_median_Nms] * 2, color="k", lw=1.5)
    ax_r.axhline(_THRESHOLD, color="tab:red", ls="--", lw=1.2, label="R = 0.10 N*m*s/rad")
    ax_r.axhspan(0.05, 0.10, color="tab:orange", alpha=0.12, lw=0, label="vehicle driveline damping 0.05-0.10")
    ax_r.set_ylabel("R [N*m*s/rad]")
    ax_r.legend(fontsize=7, loc="best")
    ax_r.set_title(f"{result.material}: {result.metadata.get('programme', '')}, "
                   f"{result.metadata.get('engagements', len(result)):,} engagements", fontsize=9)
    share = np.array([s.share_judder_prone for s in result.stages])
    lo = np.array([s.share_judder_prone_low95 for s in result.stages])
    hi = np.array([s.share_judder_prone_high95 for s in result.stages])
    ax_p.bar(x, 100 * share, 0.6, color="tab:red", alpha=0.6)
    ax_p.errorbar(x, 100 * share, yerr=[100 * (share - lo), 100 * (hi - share)], fmt="none", ecolor="k", lw=1)
    ax_p.set_ylabel("P(judder) [%]")
    ax_p.set_xticks(x)
    ax_p.set_xticklabels([s.stage for s in result.stages], rotation=35, ha="right", fontsize=7)
    return axes


#: Size of the history figure [in].
HISTORY_FIGSIZE = (9, 5.5)


def _stages_figsize(result) -> tuple:
    """The stage figure's size [in]: wider with more stages."""
    return (max(7.0, 0.55 * len(result.stages) + 3.0), 6.0)


def stages_figure(result):
    """The figure a programme run folder saves of its stages: :func:`plot_stages` on a
    figure of its own (Agg canvas, no pyplot; :class:`judderlab._figure.PlotWorker` draws it)."""
    from judderlab._figure import new_figure

    fig = new_figure(figsize=_stages_figsize(result), layout="constrained")
    plot_stages(result, axes=fig.subplots(2, 1, sharex=True))
    return fig


def history_figure(result, max_points: int = 20000):
    """The figure a programme run folder saves of its engagements: :func:`plot_history` on a
    figure of its own (Agg canvas, no pyplot); ``result`` needs only :data:`HISTORY_KEYS`."""
    from judderlab._figure import new_figure

    fig = new_figure(figsize=HISTORY_FIGSIZE, layout="constrained")
    plot_history(result, axes=fig.subplots(2, 1, sharex=True), max_points=max_points)
    return fig


def plot_history(result, axes=None, max_points: int = 20000):
    """Plate temperature [degC] and R [N*m*s/rad] of every engagement against its index."""
    if axes is None:  # a pyplot figure, shown by plt.show() or a notebook (history_figure: one without)
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(2, 1, sharex=True, figsize=HISTORY_FIGSIZE, constrained_layout=True)
    e = result.engagements
    n = e["R_Nms"].size
    step = max(1, n // max_points)
    k = np.arange(0, n, step)
    axes[0].plot(k, e["plate_degC"][k], ".", ms=1.5, color="tab:red", label="pressure plate")
    axes[0].plot(k, e["flywheel_degC"][k], ".", ms=1.5, color="tab:gray", label="flywheel")
    axes[0].set_ylabel("temperature [degC]")
    axes[0].legend(fontsize=7, markerscale=6)
    prone = e["verdict"][k] == 1
    axes[1].plot(k[~prone], e["R_Nms"][k][~prone], ".", ms=1.5, color="tab:blue", label="low sensitivity")
    axes[1].plot(k[prone], e["R_Nms"][k][prone], ".", ms=1.5, color="tab:red", label="judder-prone")
    axes[1].axhline(_THRESHOLD, color="tab:red", ls="--", lw=1.0)
    axes[1].set_ylabel("R [N*m*s/rad]")
    axes[1].set_xlabel("engagement")
    axes[1].legend(fontsize=7, markerscale=6)
    return axes
