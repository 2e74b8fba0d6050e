"""Plots of the virtual bench (matplotlib is imported inside the functions only).

* :func:`plot_engagement` - bar angle and speed of one engagement, coupled then free,
  with the measurement windows (thesis Fig. 51).
* :func:`plot_r_factor` - R per material and condition with the 0.10 N*m*s/rad line and
  the 0.05-0.10 N*m*s/rad damping range of vehicle drivelines (thesis Figs. 63 and 71);
  one panel per motor speed, R_lin as markers.
"""

from __future__ import annotations

import math

__all__ = ["engagement_figure", "plot_engagement", "plot_r_factor", "r_factor_figure"]

#: Size of an engagement's figure (Fig. 51) [in].
ENGAGEMENT_FIGSIZE = (8, 5.5)

#: Where the engagement figure's two axes sit in it (fractions of its width and height):
#: what the constrained layout gives the shipped materials' engagements (left 0.085-0.091,
#: right 0.995, bottom 0.087, top 0.925, 0.024 between the rows), a little wider on the
#: left for longer tick labels, fixed so that no layout pass lays out every text once more
#: before the drawing does (0.17 of 0.36 s per figure).
ENGAGEMENT_MARGINS = {"left": 0.095, "right": 0.985, "bottom": 0.087, "top": 0.925, "hspace": 0.06}


def plot_engagement(trace, axes=None, case=None):
    """Bar angle [rad] and disc speed [rad/s] against time [s] (thesis Fig. 51).

    Parameters
    ----------
    trace : EngagementTrace
    axes : pair of matplotlib Axes, optional
        created (one figure, two rows) if omitted.
    case : CaseResult, optional
        adds R and the coupled/free damping to the title.

    Returns
    -------
    pair of Axes
    """
    if axes is None:  # a pyplot figure, shown by plt.show() or a notebook (engagement_figure: one without)
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 1, sharex=True, figsize=ENGAGEMENT_FIGSIZE, constrained_layout=True)
    ax_angle, ax_speed = axes
    w = trace.windows
    for ax in axes:
        ax.axvspan(w.coupled[0], trace.coupled_stop, color="tab:blue", alpha=0.10, lw=0,
                   label="coupled window (slipping)")
        ax.axvspan(w.free[0], w.free[1], color="tab:green", alpha=0.10, lw=0, label="free window (ring-down)")
        ax.axvline(w.slip_start, color="0.5", lw=0.8, ls=":")
        ax.axvline(w.open_start, color="0.5", lw=0.8, ls=":")
    ax_angle.plot(trace.t, trace.angle, color="tab:blue", lw=1.0)
    ax_angle.set_ylabel("bar angle [rad]")
    ax_speed.plot(trace.t, trace.speed, color="tab:red", lw=1.0, label="disc speed")
    ax_speed.set_ylabel("bar speed [rad/s]")
    ax_speed.set_xlabel("t [s]")
    ax_angle.legend(loc="upper right", fontsize=8)
    title = trace.label
    if case is not None and math.isfinite(case.R):
        from judderlab.numfmt import fixed

        title += (f"\nC_coupled {fixed(case.C_coupled, 3)} N·m·s/rad, C_free {fixed(case.C_free, 3)} N·m·s/rad, "
                  f"R = {fixed(case.R, 3)} N·m·s/rad ({case.verdict})")
    ax_angle.set_title(title, fontsize=9)
    return axes


def plot_r_factor(result, ax=None, threshold=None):
    """R per material and condition (bars) with R_lin (markers) and the verdict line.

    Parameters
    ----------
    result : BenchResult
    ax : Axes or sequence of Axes, optional
        one per motor speed; created if omitted.
    threshold : float, optional
        the verdict line [N*m*s/rad]; 0.10 by default.

    Returns
    -------
    list of Axes
    """
    import matplotlib
    import numpy as np

    from judderlab.bench.r_factor import R_THRESHOLD, VEHICLE_DAMPING_RANGE

    threshold = R_THRESHOLD if threshold is None else threshold
    cases = list(result.cases)
    speeds = list(dict.fromkeys(c.speed_rpm for c in cases))
    materials = list(dict.fromkeys(c.material for c in cases))
    conditions = sorted(dict.fromkeys(c.condition for c in cases), key=_condition_order(cases))
    if ax is None:  # a pyplot figure, shown by plt.show() or a notebook (r_factor_figure: one without)
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(len(speeds), 1, squeeze=False, constrained_layout=True,
                                 figsize=_r_factor_figsize(cases))
        axes = list(axes[:, 0])
    else:
        axes = list(np.atleast_1d(ax))
    width = 0.8 / max(1, len(materials))
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax_s, speed in zip(axes, speeds):
        ax_s.axhspan(*VEHICLE_DAMPING_RANGE, color="0.85", lw=0, label="vehicle driveline damping 0.05-0.10")
        ax_s.axhline(threshold, color="tab:red", ls="--", lw=1.2, label=f"R = {threshold:.2f} N*m*s/rad")
        ax_s.axhline(0.0, color="0.3", lw=0.6)
        for m_i, material in enumerate(materials):
            for c_i, cond in enumerate(conditions):
                match = [c for c in cases if c.material == material and c.condition == cond and c.speed_rpm == speed]
                if not match:
                    continue
                c = match[0]
                x = c_i - 0.4 + width * (m_i + 0.5)
                if math.isfinite(c.R):
                    ax_s.bar(x, c.R, width * 0.9, color=colors[m_i % len(colors)],
                             hatch="//" if c.flag else None, edgecolor="k" if c.flag else None,
                             label=material)
                else:
                    ax_s.text(x, 0.0, "n/m", ha="center", va="bottom", fontsize=7)
                ax_s.plot([x], [c.R_lin], marker="x", color="k", ms=5, ls="none", label="R_lin (linearised)")
        ax_s.set_xticks(range(len(conditions)))
        ax_s.set_xticklabels(conditions, rotation=20, ha="right", fontsize=8)
        ax_s.set_ylabel("R [N*m*s/rad]")
        ax_s.set_title(f"R factor per material and condition, {speed:g} rpm", fontsize=9)
        handles, labels = ax_s.get_legend_handles_labels()
        unique = dict(zip(labels, handles))  # one entry per material
        if any(c.flag for c in cases if c.speed_rpm == speed):
            from matplotlib.patches import Patch

            unique["hatched: diverged / did not converge"] = Patch(facecolor="white", edgecolor="k", hatch="//")
        ax_s.legend(unique.values(), unique.keys(), fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return axes


def engagement_figure(trace, case=None):
    """The figure a bench run folder saves for one engagement: :func:`plot_engagement` on a
    figure of its own (Agg canvas, no pyplot, :data:`ENGAGEMENT_MARGINS`;
    :class:`judderlab._figure.PlotWorker` draws it)."""
    from judderlab._figure import fixed_margins, new_figure

    fig = new_figure(figsize=ENGAGEMENT_FIGSIZE)
    fixed_margins(fig, ENGAGEMENT_MARGINS, "constrained")
    plot_engagement(trace, axes=fig.subplots(2, 1, sharex=True), case=case)
    return fig


def r_factor_figure(cases):
    """The figure a bench run folder saves of its cases (a sequence of
    :class:`~judderlab.bench.result.CaseResult`): :func:`plot_r_factor` on a figure of its
    own (Agg canvas, no pyplot), one panel per motor speed."""
    from types import SimpleNamespace

    from judderlab._figure import new_figure

    cases = list(cases)
    speeds = list(dict.fromkeys(c.speed_rpm for c in cases))
    fig = new_figure(figsize=_r_factor_figsize(cases), layout="constrained")
    axes = fig.subplots(len(speeds), 1, squeeze=False)
    plot_r_factor(SimpleNamespace(cases=cases), ax=list(axes[:, 0]))
    return fig


def _r_factor_figsize(cases) -> tuple:
    """The R-factor figure's size [in]: wider with more conditions, taller with more speeds."""
    conditions = set(c.condition for c in cases)
    speeds = set(c.speed_rpm for c in cases)
    return (max(6, 1.3 * len(conditions) + 3.5), 3.6 * len(speeds))


def _condition_order(cases):
    """Sort key: plain temperatures first (ascending), then after-cooling ones, then the rest."""
    import re

    first_seen = {name: k for k, name in enumerate(dict.fromkeys(c.condition for c in cases))}
    pattern = re.compile(r"(after-cooling-)?(\d+(?:\.\d+)?)C")

    def key(name):
        m = pattern.fullmatch(name)
        if m is None:
            return (2, 0.0, first_seen[name])
        return (1 if m.group(1) else 0, float(m.group(2)), first_seen[name])

    return key
