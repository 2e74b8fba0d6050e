"""Campaign plots: amplitude against temperature, and one launch's trace (matplotlib, Agg).

matplotlib is imported inside the functions; each returns its axes and creates a figure
only when no ``ax`` is given.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from judderlab.units import RAD_S_TO_RPM

__all__ = ["VERDICT_COLOURS", "PlotView", "amplitude_temperature_figure", "launch_trace_figure",
           "plot_amplitude_temperature", "plot_launch_trace", "plot_view"]

VERDICT_COLOURS = {"acceptable": "tab:green", "borderline": "tab:orange", "not acceptable": "tab:red"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


#: Size of the amplitude-against-temperature figure [in].
AMPLITUDE_FIGSIZE = (8.5, 4.5)

#: Size of a launch's trace figure [in].
TRACE_FIGSIZE = (8, 6)

#: Where the amplitude figure's axes sit (fractions of the figure): what the constrained
#: layout gives the demo's C180 campaign and the four-launch test campaign (left 0.061 to
#: 0.066 for tick labels of 2-3 characters; room here for 4, e.g. 12.5), the legend right of
#: the axes; fixed, so that no layout pass lays out every text once more (0.13 s of 0.45 s).
AMPLITUDE_MARGINS = {"left": 0.075, "right": 0.75, "bottom": 0.105, "top": 0.94}

#: Where the trace figure's two axes sit: what the constrained layout gives rated and
#: unrated launches of the same campaigns (left 0.087 for speed ticks of 4 digits, top
#: 0.9625-0.964 under the title, the panels 0.022 of the figure apart), fixed likewise.
TRACE_MARGINS = {"left": 0.09, "right": 0.99, "bottom": 0.08, "top": 0.96, "hspace": 0.06}


def plot_amplitude_temperature(rated, ax=None):
    """Peak-to-peak acceleration against face temperature for every rated launch.

    Colour: Table 2 verdict; hollow squares: after-cooling launches; shaded: the
    borderline band (note 3, 1.45-2.05 m/s^2, gap midpoints of Table 2) between
    acceptable below and not acceptable above. Launches without a temperature are
    listed in the title count but not drawn.
    """
    if ax is None:  # a pyplot figure, shown by plt.show() or a notebook (amplitude_temperature_figure: one without)
        _, ax = _pyplot().subplots(figsize=AMPLITUDE_FIGSIZE, constrained_layout=True)
    ax.axhspan(1.45, 2.05, color="tab:orange", alpha=0.12, lw=0)
    ax.axhline(1.45, color="tab:orange", lw=0.8, ls="--")
    ax.axhline(2.05, color="tab:red", lw=0.8, ls="--")
    drawn = 0
    missing = 0
    for r in rated:
        for x in r.launches:
            if not x.rated:
                continue
            if x.face_temp_c is None:
                missing += 1
                continue
            colour = VERDICT_COLOURS.get(x.verdict, "grey")
            if x.after_cooling:
                ax.scatter([x.face_temp_c], [x.accel_p2p_ms2], s=60, marker="s", facecolors="none",
                           edgecolors=colour, linewidths=1.5, zorder=3)
            else:
                ax.scatter([x.face_temp_c], [x.accel_p2p_ms2], s=30, color=colour, zorder=3)
            drawn += 1
    for verdict, colour in VERDICT_COLOURS.items():
        ax.scatter([], [], color=colour, s=30, label=verdict)
    ax.scatter([], [], marker="s", facecolors="none", edgecolors="black", label="after cooling")
    ax.set_xlabel("estimated facing temperature [°C] (calibration x housing temperature)")
    ax.set_ylabel("peak-to-peak acceleration in the judder band [m/s²]")
    from judderlab.numfmt import plural

    title = f"judder amplitude against temperature ({plural(drawn, 'launch')}"
    title += f", {missing} without temperature)" if missing else ")"
    ax.set_title(title)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.scatter([], [], marker="s", color="tab:orange", alpha=0.25, label="borderline band (note 3)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9, borderaxespad=0.0)
    return ax


def plot_launch_trace(rated, number: int, ax=None):
    """One launch: raw and band-passed acceleration with the slip window, and the speeds.

    Returns the two axes ``(acceleration, speeds)``. The slip window (start to lock-up) is
    shaded; the band-passed acceleration is drawn over the span it was measured on, offset
    by the static part so both curves share the axis.
    """
    from judderlab.numfmt import fixed, short

    x = rated.launches[number - 1]
    record = rated.record
    if ax is None:  # a pyplot figure, shown by plt.show() or a notebook (launch_trace_figure: one without)
        _, (ax_a, ax_w) = _pyplot().subplots(2, 1, figsize=TRACE_FIGSIZE, sharex=True, constrained_layout=True)
    else:
        ax_a, ax_w = ax
    t = record.time
    t1 = x.t_lockup_s if x.t_lockup_s is not None else x.t_start_s + 2.0
    view = (t >= x.t_start_s - 1.0) & (t <= t1 + 1.5)
    tv = t[view]
    accel = record.longitudinal_acceleration
    ax_a.plot(tv, accel[view], color="0.6", lw=0.7, label="raw acceleration")
    if x.rated and x.band_hz is not None:
        ts, y = _band_passed(rated, x)
        inside = ts >= x.t_start_s
        ax_a.plot(ts[inside], y[inside] + (x.static_accel_ms2 or 0.0), color="tab:blue", lw=1.0,
                  label=f"band-passed {fixed(x.band_hz[0], 1)}-{fixed(x.band_hz[1], 1)} Hz (+ static)")
        static = x.static_accel_ms2 or 0.0
        ax_a.axhspan(static - 0.7, static + 0.7, color="0.85", lw=0, zorder=0,
                     label="acceptable judder: p-p ≤ 1.4 m/s² (Table 2 note 2.5)")
    ax_a.axvspan(x.t_start_s, t1, color="tab:orange", alpha=0.12, lw=0, label="slip")
    ax_a.set_ylabel("longitudinal acceleration [m/s²]")
    if x.rated:
        ax_a.set_title(f"{rated.file}: launch {x.number}, p2p {fixed(x.accel_p2p_ms2, 2)} m/s², "
                       f"{fixed(x.frequency_hz, 1)} Hz, Table 2 note {short(x.rating_note)} ({x.verdict})",
                       fontsize=9)
    else:
        ax_a.set_title(f"{rated.file}: launch {x.number}, not rated: {x.problem}", fontsize=8)
    ax_a.legend(loc="upper right", fontsize=8)
    ax_a.grid(True, alpha=0.3)
    r = rated.detection.gear_ratio
    ax_w.plot(tv, record.engine_speed[view] * RAD_S_TO_RPM, label="engine")
    ax_w.plot(tv, r * record.gearbox_speed[view] * RAD_S_TO_RPM, label=f"gearbox x {short(r, 3)} (engine side)")
    ax_w.axvspan(x.t_start_s, t1, color="tab:orange", alpha=0.12, lw=0)
    ax_w.set_xlabel("time [s]")
    ax_w.set_ylabel("speed [rpm]")
    ax_w.legend(loc="lower right", fontsize=8)
    ax_w.grid(True, alpha=0.3)
    return ax_a, ax_w


def _band_passed(rated, x):
    """``(t, a)``: the band-passed acceleration of launch ``x`` over its slip window (with the
    pad) [s], [m/s^2], as :func:`plot_launch_trace` draws it; a :class:`PlotView`'s own
    when it holds it (computed where the launches were rated, so that the process drawing
    the plot does not import scipy.signal for it)."""
    bands = getattr(rated, "bands", None)
    if bands is not None and x.number in bands:
        return bands[x.number]
    from judderlab.vehicle.judder_metrics import band_pass

    t, accel = rated.record.time, rated.record.longitudinal_acceleration
    slip = (t >= x.t_start_s - rated.settings.pad_s) & (t <= x.t_lockup_s)
    good = slip & np.isfinite(accel)
    return t[good], band_pass(accel[good], rated.detection.sample_rate_hz, tuple(x.band_hz))


@dataclass(frozen=True)
class PlotView:
    """What the plots draw of a :class:`judderlab.launches.campaign.RatedRecording`: its
    file, launches, detection and settings, and of its record (``None``: none) only the
    four channels the trace draws over the samples it draws, and the band-passed
    acceleration of the launch it shows (``bands``: launch number -> ``(t, a)``): all a
    plot worker is given, not the whole recording."""

    file: str
    launches: tuple
    detection: object
    settings: object
    record: SimpleNamespace | None = None
    bands: dict | None = None


def plot_view(rated, number: int | None = None) -> PlotView:
    """:class:`PlotView` of ``rated`` for :func:`plot_amplitude_temperature` (``number``
    None: no record) or for :func:`plot_launch_trace` of launch ``number``: the record's
    samples in the widest of the trace's windows (shown, slip with its pad, lock-up), so
    that every window selects the same samples as on the whole record, and the launch's
    band-passed acceleration computed here on the whole record (the same figure)."""
    if number is None:
        return PlotView(rated.file, tuple(rated.launches), rated.detection, rated.settings)
    x = rated.launches[number - 1]
    t1 = x.t_lockup_s if x.t_lockup_s is not None else x.t_start_s + 2.0
    lo = x.t_start_s - max(1.0, rated.settings.pad_s)
    hi = max(t1 + 1.5, x.t_lockup_s if x.t_lockup_s is not None else -np.inf)
    record = rated.record
    t = np.asarray(record.time)
    keep = (t >= lo) & (t <= hi)
    channels = {name: np.asarray(getattr(record, name))[keep]
                for name in ("time", "longitudinal_acceleration", "engine_speed", "gearbox_speed")}
    bands = {number: _band_passed(rated, x)} if x.rated and x.band_hz is not None else None
    return PlotView(rated.file, tuple(rated.launches), rated.detection, rated.settings, SimpleNamespace(**channels),
                    bands)


def amplitude_temperature_figure(rated, layout: str | None = None):
    """:func:`plot_amplitude_temperature` of ``rated`` (RatedRecordings or :class:`PlotView` s)
    on a figure of its own (Agg canvas, no pyplot, :data:`AMPLITUDE_MARGINS`; ``layout``
    "constrained": laid out as the notebook's plot, the same pixels)."""
    from judderlab._figure import fixed_margins, new_figure

    fig = new_figure(figsize=AMPLITUDE_FIGSIZE, layout=layout)
    if layout is None:
        fixed_margins(fig, AMPLITUDE_MARGINS, "constrained")
    plot_amplitude_temperature(rated, ax=fig.add_subplot())
    return fig


def launch_trace_figure(rated, number: int, layout: str | None = None):
    """:func:`plot_launch_trace` of launch ``number`` of ``rated`` (a RatedRecording or its
    :func:`plot_view`) on a figure of its own (Agg canvas, no pyplot, :data:`TRACE_MARGINS`;
    ``layout`` "constrained": laid out as the notebook's plot, the same pixels)."""
    from judderlab._figure import fixed_margins, new_figure

    fig = new_figure(figsize=TRACE_FIGSIZE, layout=layout)
    if layout is None:
        fixed_margins(fig, TRACE_MARGINS, "constrained")
    plot_launch_trace(rated, number, ax=fig.subplots(2, 1, sharex=True))
    return fig
