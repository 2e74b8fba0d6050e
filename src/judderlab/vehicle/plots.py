"""Plots of vehicle launches (matplotlib imported inside the functions only).

* :func:`plot_launch` - engine, gearbox and wheel speeds and the longitudinal
  acceleration over a launch (thesis Figs. 74-76);
* :func:`plot_judder_grid` - peak-to-peak acceleration over friction gradient and
  driveline damping with the Table 2 verdict bands (the vehicle counterpart of
  Maucher's Fig. 38).
"""

from __future__ import annotations

import numpy as np

from judderlab.units import RAD_S_TO_RPM

__all__ = ["launch_figure", "plot_judder_grid", "plot_launch", "plot_view"]

#: The series :func:`plot_launch` draws (all a run folder's plot worker is given).
LAUNCH_PLOT_SERIES = ("engine_speed", "gearbox_speed", "wheel_speed", "acceleration", "acceleration_band")

ACCEPTABLE_P2P_MS2 = 1.4  # [m/s^2] thesis Table 2: note 2.5, the last acceptable band

#: Size of a launch's figure [in].
LAUNCH_FIGSIZE = (8, 6)

#: Where the launch figure's two axes sit in it (fractions of its width and height): what
#: ``tight_layout`` gives C180 launches with a rated two-line title (left 0.101-0.112,
#: right 0.981, bottom 0.098, top 0.912, 0.04 between the rows), fixed so that no layout
#: pass lays out every text once more before the drawing does.
LAUNCH_MARGINS = {"left": 0.115, "right": 0.981, "bottom": 0.098, "top": 0.912, "hspace": 0.1}


def plot_launch(result, axes=None, acceptable_p2p: float = ACCEPTABLE_P2P_MS2):
    """Two stacked axes: speeds [rpm] and acceleration [m/s^2] over time [s].

    The wheel speed is drawn multiplied by the overall ratio stored in the result's
    metadata (as the gearbox input would turn with the clutch locked), so that lock-up
    shows as the curves meeting. The acceleration axes carry the grey band of acceptable
    judder, ``|a_band| <= acceptable_p2p / 2`` about zero for the band-passed
    acceleration (thesis Table 2, note 2.5). Returns the axes.

    Parameters
    ----------
    result : LaunchResult
    axes : pair of matplotlib Axes, optional
    acceptable_p2p : float  the acceptable peak-to-peak acceleration. [m/s^2]
    """
    from judderlab.numfmt import fixed, numbers_in_text, short

    if axes is None:  # a pyplot figure, shown by plt.show() or a notebook (launch_figure: one without)
        import matplotlib.pyplot as plt

        _fig, axes = plt.subplots(2, 1, sharex=True, figsize=LAUNCH_FIGSIZE)
    ax_w, ax_a = axes
    t = result.t
    ax_w.plot(t, result["engine_speed"] * RAD_S_TO_RPM, label="engine")
    ax_w.plot(t, result["gearbox_speed"] * RAD_S_TO_RPM, label="gearbox input")
    ratio = result.metadata.get("overall_ratio")
    if ratio:
        ax_w.plot(t, result["wheel_speed"] * ratio * RAD_S_TO_RPM, "--", lw=0.8, label=f"wheels x {ratio:.2f}")
    if result.lockup_time_s is not None:
        for ax in axes:
            ax.axvline(result.lockup_time_s, color="0.5", lw=0.8, ls=":")
    ax_w.set_ylabel("speed [rpm]")
    ax_w.legend(loc="best", fontsize="small")
    ax_a.axhspan(-acceptable_p2p / 2, acceptable_p2p / 2, color="0.85", lw=0, zorder=0,
                 label=f"acceptable judder: p-p ≤ {short(acceptable_p2p)} m/s² (Table 2 note 2.5)")
    ax_a.plot(t, result["acceleration"], lw=0.8, label="longitudinal acceleration")
    if result.judder is not None:
        lo, hi = result.judder.band_hz
        ax_a.plot(t, result["acceleration_band"], lw=0.8, label=f"band-passed {fixed(lo, 1)}-{fixed(hi, 1)} Hz")
    ax_a.set_xlabel("t [s]")
    ax_a.set_ylabel("acceleration [m/s²]")
    ax_a.legend(loc="best", fontsize="small")
    title = f"{result.vehicle_name}: {numbers_in_text(result.law)}"
    if result.rating is not None:
        title += (f"\n{fixed(result.accel_p2p_ms2, 2)} m/s² p-p at {fixed(result.judder.frequency_hz, 1)} Hz: "
                  f"Table 2 note {short(result.rating.note)}, index {result.rating.index}, {result.rating.verdict}")
    ax_w.set_title(title, fontsize="medium")
    return axes


def plot_view(result):
    """``result`` (a :class:`~judderlab.vehicle.launch.LaunchResult`) with only the series
    :func:`plot_launch` draws (:data:`LAUNCH_PLOT_SERIES`) and no events: what a plot worker
    is sent (a C180 launch: 0.17 MB pickled rather than 0.42 MB)."""
    from dataclasses import replace

    return replace(result, series={k: v for k, v in result.series.items() if k in LAUNCH_PLOT_SERIES},
                   events=[])


def launch_figure(result):
    """The figure a launch run folder saves: :func:`plot_launch` on a figure of its own
    (Agg canvas, no pyplot, :data:`LAUNCH_MARGINS`; :class:`judderlab._figure.PlotWorker`
    draws it)."""
    from judderlab._figure import fixed_margins, new_figure

    fig = new_figure(figsize=LAUNCH_FIGSIZE)
    fixed_margins(fig, LAUNCH_MARGINS, "tight")
    plot_launch(result, axes=fig.subplots(2, 1, sharex=True))
    return fig


def plot_judder_grid(grid, ax=None):
    """Peak-to-peak acceleration [m/s^2] over friction gradient [s/m] (x) and half-shaft
    damping [N*m*s/rad] (y), contoured at the Table 2 verdict limits. Returns the axes."""
    import matplotlib.pyplot as plt

    from judderlab.numfmt import short

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 5))
    x, y = np.meshgrid(grid.gradients, grid.dampings, indexing="ij")
    z = np.where(np.isfinite(grid.p2p_ms2), grid.p2p_ms2, np.nan)
    # colours clipped above Table 2's last band (4.5 m/s^2) so the onset region shows
    mesh = ax.pcolormesh(x, y, z, shading="nearest", cmap="magma_r", vmin=0.0, vmax=6.0)
    plt.colorbar(mesh, ax=ax, label="peak-to-peak acceleration [m/s²] (clipped at 6)", extend="max")
    finite = z[np.isfinite(z)]
    if finite.size and finite.max() > grid.acceptable_limit_ms2 > finite.min():
        cs = ax.contour(x, y, z, levels=[grid.acceptable_limit_ms2], colors="c", linewidths=1.5)
        ax.clabel(cs, fmt={grid.acceptable_limit_ms2: "Table 2: acceptable limit"}, fontsize="small")
    zeta = grid.damping_ratio
    if np.nanmax(zeta) > 0 > np.nanmin(zeta):
        cs = ax.contour(x, y, zeta, levels=[0.0], colors="k", linestyles="--", linewidths=1.0)
        ax.clabel(cs, fmt={0.0: "linear: first mode neutral"}, fontsize="small")
    d = np.asarray(grid.dampings, dtype=float)
    if d.size > 2 and d.min() > 0 and d.max() / d.min() > 10:
        ax.set_yscale("log")
    ax.set_xlabel("friction gradient μ' [s/m]")
    ax.set_ylabel("half-shaft damping [N·m·s/rad]")
    ax.set_title(f"{grid.vehicle_name}: judder onset (μ0 = {short(grid.mu0)})", fontsize="medium")
    return ax
