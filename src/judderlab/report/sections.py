"""The report's sections, each a plain function ``ReportData -> Section``.

A section is *present* when its inputs were given (with its HTML, every text escaped)
and otherwise *absent* with a note naming the missing input ("not computed: no vehicle
file given"). :func:`all_sections` returns them in page order (:data:`SECTION_KEYS`).
"""

from __future__ import annotations

import importlib.util
import platform
import sys
from pathlib import Path

from judderlab.report.html import VERDICT_CLASS, esc, fmt, image, table
from judderlab.report.model import SECTION_KEYS, ReportData, Section

__all__ = [
    "SECTION_FUNCTIONS",
    "all_sections",
    "bench_trace",
    "friction",
    "glossary",
    "measured",
    "programme",
    "provenance",
    "r_factor",
    "references",
    "stability",
    "stage_class",
    "summary",
    "vehicle",
    "verdict",
    "verdict_class",
]

R_THRESHOLD = 0.10  # [N*m*s/rad], thesis §5.2 (judderlab.bench.r_factor.R_THRESHOLD)


def _exists(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:
        return False


def verdict_class(case: dict) -> str:
    """The colour class of a record's ``verdict`` (:data:`~judderlab.report.html.VERDICT_CLASS`;
    ``"na"`` for a text it does not know), a marginal low-sensitivity bench case
    (``marginal``: 0.05 <= R < 0.10 N*m*s/rad) amber. The report's summary rows and the
    ``--xlsx`` sheets' verdict cells are coloured by it."""
    if case.get("verdict") == "low judder sensitivity" and case.get("marginal"):
        return "warn"
    return VERDICT_CLASS.get(case.get("verdict"), "na")


_BENCH_TEXT = {"pass": "low judder sensitivity", "marginal": "marginal", "fail": "judder-prone"}


NOT_SIMULATED = "not simulated (no numbers in the thesis)"


def _bench_cells(b, verdict: str = "") -> list:
    from judderlab.report.verdict import bench_level

    if b is None:
        return ["n/m", "not simulated" if verdict == "not predictable" else "not benched"]
    level = bench_level(b)
    text = _BENCH_TEXT[level] if level else f"not measurable{f' ({b.flag})' if b.flag else ''}"
    return [fmt(b.R_Nms, 3, signed=True) if b.R_Nms is not None else "n/m", text]


def _launch_cells(x) -> list:
    if x is None:
        return ["—", "no launch"]
    if x.status not in ("ok", ""):
        return ["n/m", f"{x.status} ({x.vehicle})"]
    rating = (f"Table 2 note {fmt(x.rating_note, 1)}, {x.verdict}" if x.verdict else "not rated")
    return [fmt(x.accel_p2p_ms2, 2), f"{rating} ({x.vehicle})"]


def _stability_cells(s, verdict: str = "") -> list:
    if s is None:
        return ["—", "not simulated" if verdict == "not predictable" else "not analysed"]
    state = "stable" if s.stable else "judders" if s.stable is False else "n/m"
    return [fmt(s.margin_Nms, 4, signed=True) if s.margin_Nms is not None else "n/m", f"{state} ({s.vehicle})"]


def _vehicle_dampings(materials) -> str:
    """One line per vehicle: the equivalent disc damping of its judder mode (range over the laws)."""
    found = {}
    for m in materials:
        for c in m.conditions:
            for vehicle, value, how in (
                    (c.stability.vehicle if c.stability else None,
                     c.stability.equivalent_disc_damping_Nms if c.stability else None, "linear analysis"),
                    (c.launch.vehicle if c.launch else None,
                     c.launch.equivalent_disc_damping_Nms if c.launch else None, "launches")):
                if vehicle is not None and value is not None:
                    found.setdefault((vehicle, how), []).append(value)
    parts = []
    for (vehicle, how), values in found.items():
        lo, hi = fmt(min(values), 4), fmt(max(values), 4)
        parts.append(f"{vehicle} ({how}): c_eq = {lo if lo == hi else f'{lo}-{hi}'} N·m·s/rad")
    return "; ".join(parts)


def verdict(data: ReportData) -> Section:
    """One verdict per material and per condition: bench R, launch, stability margin side by side.

    The rules and the wording of the disagreements are :mod:`judderlab.report.verdict`'s.
    """
    title = "Verdict per material and condition"
    from judderlab.report.verdict import verdicts_from_data

    materials = verdicts_from_data(data)
    if not materials:
        return Section.absent("verdict", title, "not computed: no bench result, simulated launch, stability "
                              "analysis or material file given")
    body = table(["material", "verdict", "worst bench R [N*m*s/rad]", "worst launch p2p accel. [m/s²]",
                  "smallest stability margin [N*m*s/rad]", "why"],
                 [[m.material, m.verdict, *_material_numbers(m), m.reason] for m in materials],
                 row_classes=[VERDICT_CLASS.get(m.verdict, "na") for m in materials], numeric=(2, 3, 4),
                 classes=["key", "verdict", "key", "key", "key", "why"])
    rows, classes = [], []
    for m in materials:
        for c in m.conditions:
            rows.append([c.material, c.condition, *_bench_cells(c.bench, c.verdict), *_launch_cells(c.launch),
                         *_stability_cells(c.stability, c.verdict), c.verdict, " ".join(c.reasons)])
            classes.append(VERDICT_CLASS.get(c.verdict, "na"))
    body += "<h3>Per condition</h3>"
    dampings = _vehicle_dampings(materials)
    if dampings:
        body += (f'<p class="small">Equivalent disc damping c_eq of the judder mode: {esc(dampings)} '
                 "(bench threshold 0.10 N·m·s/rad, vehicle drivelines 0.05-0.10 N·m·s/rad).</p>")
    body += table(
        ["material", "condition", "bench R [N*m*s/rad]", "bench", "launch p2p accel. [m/s²]",
         "launch rating (Table 2)", "stability margin [N*m*s/rad]", "linear analysis", "verdict", "why"],
        rows, row_classes=classes, numeric=(2, 4, 6),
        classes=["key", "key", None, "key", None, None, None, "key", "verdict", "why"])
    body += ('<p class="small">Verdict of a condition: "passes" when every source that judged it passes; '
             '"judder-prone" when a source fails it and none passes; "marginal" when the sources disagree or '
             'the bench puts R in 0.05-0.10 N*m*s/rad; "not measurable" when no source could judge it; '
             f'"not predictable" when the thesis describes the condition without numbers ({NOT_SIMULATED}). A material '
             "takes the worst verdict of its conditions. Sources: the bench R factor R = -(C_coupled - C_free) "
             f"(thesis Eq. 5.8; R &lt; {R_THRESHOLD:.2f} N·m·s/rad low judder sensitivity, §5.2) at the worst "
             "bench speed (every speed in the summary below); the simulated launch's largest peak-to-peak "
             "acceleration in the judder band rated by thesis Table 2 (the ZF Sachs subjective rating: note 1-2.5 "
             "acceptable, 3 borderline, 3.5-4.5 not acceptable; the worst launch when several); the linear "
             "stability of the vehicle driveline. Every term is defined in the Glossary section; hover a column "
             "head for its definition.</p>")
    body += ('<p class="small">Terms: <b>bench headroom</b> = 0.10 - R (summary table); <b>stability margin</b> '
             "= c_eq - d_clutch = i F_n r_m² (μ'(v_op) - μ'_crit), &gt; 0 stable, &lt; 0 the judder mode grows "
             "(stability table); <b>c_eq</b>, the equivalent disc damping = -i F_n r_m² μ'_crit, the damping of "
             "the vehicle's judder mode expressed at the clutch disc; <b>d_clutch</b> = -i F_n r_m² μ'(v_op), "
             "the damping the slipping clutch removes. The bench threshold 0.10 N*m*s/rad stands for a "
             "driveline damping of 0.05-0.10 N*m*s/rad (thesis §5.2, §4.5): a vehicle with c_eq below that "
             "judders at a smaller negative gradient than the bench tolerates.</p>")
    launched = any(c.launch is not None for m in materials for c in m.conditions)
    note = "" if launched or not data.vehicle else (
        "The simulated launches given name no material condition (launched with --law), so no launch is "
        "matched to a condition.")
    if data.measured:
        note = (note + " " if note else "") + ("Measured launches (rate) are not in this table: their "
                                               "recordings name no material or condition.")
    return Section.present("verdict", title, body, note)


def _material_numbers(m) -> list:
    """Worst bench R, worst launch p2p acceleration (with its rating), smallest C180 stability margin."""
    rs = [c.bench.R_Nms for c in m.conditions if c.bench is not None and c.bench.R_Nms is not None]
    launches = [c.launch for c in m.conditions if c.launch is not None and c.launch.accel_p2p_ms2 is not None]
    margins = [c.stability.margin_Nms for c in m.conditions
               if c.stability is not None and c.stability.margin_Nms is not None]
    worst = max(launches, key=lambda x: x.accel_p2p_ms2) if launches else None
    launch = "—" if worst is None else (
        f"{fmt(worst.accel_p2p_ms2, 2)}" + (f" (note {fmt(worst.rating_note, 1)}, {worst.verdict})"
                                            if worst.verdict else ""))
    return [fmt(max(rs), 3, signed=True) if rs else "n/m", launch,
            fmt(min(margins), 3, signed=True) if margins else "—"]


def summary(data: ReportData) -> Section:
    """Material x condition x speed with R, R_lin, verdict and margin, coloured by verdict."""
    title = "Summary: R factor per material, condition and speed"
    if not data.bench_cases:
        return Section.absent("summary", title, "not computed: no material file, dynamometer record or "
                              "bench run directory given")
    from judderlab.report.plots import condition_sort_key

    names = [c["condition"] for c in data.bench_cases]
    key = condition_sort_key(names)
    cases = sorted(data.bench_cases, key=lambda c: (c["material"], key(c["condition"]), c["speed_rpm"]))
    rows, classes = [], []
    for c in cases:
        verdict = c.get("verdict", "") + (" (marginal)" if c.get("marginal") else "")
        if c.get("flag"):
            verdict += f"; {c['flag']}"
        rows.append([c["material"], c["condition"], f"{c['speed_rpm']:g}", fmt(c.get("R_Nms")),
                     fmt(c.get("R_lin_Nms")), verdict, fmt(c.get("margin_Nms"), signed=True),
                     fmt(c.get("damping_Nms"), 3), c.get("source", "")])
        classes.append(verdict_class(c))
    body = table(["material", "condition", "speed [rpm]", "R [N*m*s/rad]", "R_lin [N*m*s/rad]", "verdict",
                  "bench headroom 0.10 - R [N*m*s/rad]", "machine damping [N*m*s/rad]", "from"], rows,
                 row_classes=classes, numeric=(2, 3, 4, 6, 7), classes=[None] * 5 + ["verdict", "margin", None, None])
    n_bad = sum(1 for c in cases if c.get("verdict") != "low judder sensitivity")
    body += ('<p class="legend small"><span style="background:#d9f2dd">low judder sensitivity</span>'
             '<span style="background:#fbeccb">marginal: 0.05 &le; R &lt; 0.10</span>'
             '<span style="background:#f8d3d0">judder-prone</span>'
             '<span style="background:#e5e7eb">not measurable</span></p>')
    from judderlab.numfmt import plural

    body += (f"<p>{esc(plural(len(cases), 'case'))}, {esc(n_bad)} judder-prone or not measurable. "
             f"R = -(C_coupled - C_free), thesis Eq. (5.8); R &lt; {R_THRESHOLD:.2f} N*m*s/rad: low judder "
             "sensitivity (§5.2); bench headroom = 0.10 - R, how far R lies below that threshold (not the "
             "stability margin of the stability section); R_lin = -i F_n r_m² dμ/dv at the operating sliding "
             "speed (Maucher).</p>")
    if data.omitted:
        body += f"<h3>Conditions {NOT_SIMULATED}</h3>" + table(
            ["material", "condition", "reason"], [list(t) for t in data.omitted])
    return Section.present("summary", title, body)


def r_factor(data: ReportData) -> Section:
    """R per material and condition with the 0.10 N*m*s/rad line (thesis Figs. 63/71)."""
    title = "R factor per material and condition (thesis Figs. 63/71: R per material and temperature)"
    if not data.bench_cases:
        return Section.absent("r-factor", title, "not computed: no material file, dynamometer record or "
                              "bench run directory given")
    from judderlab.report.plots import r_factor_png

    body = image(r_factor_png(data.bench_cases), "R factor per material and condition")
    body += ('<p class="small">Bars: R measured on the virtual bench; crosses: R_lin; dashed line: '
             '0.10 N*m*s/rad; grey band: 0.05-0.10 N*m*s/rad, the damping of vehicle drivelines '
             '(Albers &amp; Herbst); hatched: diverged or did not converge at the design limit.</p>')
    return Section.present("r-factor", title, body)


def _ci(pair, digits=5):
    if not pair or pair[0] is None:
        return "n/m"
    return f"[{fmt(pair[0], digits, signed=True)}, {fmt(pair[1], digits, signed=True)}]"


def friction(data: ReportData) -> Section:
    """mu(v) scatter and fitted laws per condition with intervals (thesis Figs. 54-62)."""
    title = "Friction laws μ(v) per condition (thesis Figs. 54-62: measured μ(v) per temperature)"
    plain = [m for m in data.materials if m.name not in {i.name for i in data.identified}]
    if not data.identified and not plain:
        return Section.absent("friction", title, "not computed: no dynamometer record, identified material "
                              "file or material file given")
    from judderlab.report.plots import laws_png, mu_v_png

    parts = []
    for ident in data.identified:
        parts.append(f"<h3>{esc(ident.name)} <span class='small'>identified from {esc(ident.source)}</span></h3>")
        rows = []
        for c in ident.conditions:
            flags = ", ".join(k for k in ("cjme_critical", "local_slope_negative") if c.get(k))
            rows.append([c.get("condition"), c.get("n_engagements"), c.get("model"), fmt(c.get("mu0")),
                         _ci(c.get("mu0_ci95"), 4), fmt(c.get("slope"), 5, signed=True), _ci(c.get("slope_ci95")),
                         fmt(c.get("r2"), 3), fmt(c.get("local_slope"), 5, signed=True), flags])
        parts.append(table(["condition", "engagements", "model", "μ0 [-]", "μ0 95 % CI [-]", "gradient [s/m]",
                            "gradient 95 % CI [s/m]", "R²", "local gradient at v_op [s/m]", "flags"], rows,
                           numeric=(1, 3, 5, 7, 8)))
        if ident.curves:
            parts.append(image(mu_v_png(ident.curves), f"mu(v) of {ident.name}"))
        elif ident.figure_png:
            parts.append(image(ident.figure_png, f"mu(v) of {ident.name}"))
            parts.append('<p class="small">μ(v) plot as written by <code>judderlab identify</code> beside '
                         'the material file.</p>')
        else:
            parts.append(_laws_figure(laws_png, ident.name, data, intervals=ident.conditions))
    for m in plain:
        parts.append(f"<h3>{esc(m.name)} <span class='small'>laws as stated in the material file, no measured "
                     "points or intervals</span></h3>")
        parts.append(_laws_figure(laws_png, m.name, data))
        if m.source:
            parts.append(f'<p class="small">Source: {esc(m.source)}</p>')
    note = ("Intervals: 95 %, bootstrap over engagements (judderlab identify). Flags: cjme_critical = fitted "
            "gradient < -0.005 s/m, the friction-gradient judder criterion of CJME 2023 (References); "
            "local_slope_negative = dμ/dv < 0 at the bench speed v_op = 4.42 m/s. Thesis Figs. 54-62 show the "
            "measured μ(v) of F6, F8 and F9 per temperature and after cooling.")
    return Section.present("friction", title, "".join(parts), note)


def _laws_figure(laws_png, name, data, intervals=None):
    material = next((m for m in data.materials if m.name == name), None)
    if material is None:
        return ""
    bands = {}
    for c in intervals or ():
        if c.get("model") == "linear" and c.get("mu0_ci95") and c.get("slope_ci95"):
            bands[c["condition"]] = (tuple(c["mu0_ci95"]), tuple(c["slope_ci95"]))
    conds = [(c.name, c.law, bands.get(c.name)) for c in material.conditions]
    if not conds:
        return ""
    return image(laws_png(conds, f"{name}: μ(v) per condition"), f"friction laws of {name}")


def bench_trace(data: ReportData) -> Section:
    """A bench time trace, coupled and free (thesis Fig. 51): most and least judder-prone case."""
    title = "Bench engagement, coupled then free (thesis Fig. 51: bar angle of one bench test)"
    if not data.bench_traces:
        why = ("the bench run directories given hold no traces/" if data.bench_cases else
               "no material file, dynamometer record or bench run directory given")
        return Section.absent("bench-trace", title, f"not computed: {why}")
    from judderlab.report.plots import trace_png

    by_key = {(c["material"], c["condition"], float(c["speed_rpm"])): c for c in data.bench_cases}
    parts = []
    for tr in data.bench_traces:
        c = by_key.get((tr.material, tr.condition, tr.speed_rpm), {})
        head = (f"{tr.material} {tr.condition} {fmt(tr.speed_rpm, 0)} rpm: R = {fmt(c.get('R_Nms'), 3)} N·m·s/rad "
                f"({c.get('verdict', 'n/m')}), C_coupled {fmt(c.get('C_coupled_Nms'), 3)} N·m·s/rad, "
                f"C_free {fmt(c.get('C_free_Nms'), 3)} N·m·s/rad")
        parts.append(f"<h3>{esc(head)}</h3>")
        parts.append(image(trace_png(tr), f"bench trace {tr.material} {tr.condition}"))
    note = ("The most and the least judder-prone case. Blue: coupled window (clutch slipping, "
            "damping C_coupled); green: free ring-down (C_free).")
    return Section.present("bench-trace", title, "".join(parts), note)


def vehicle(data: ReportData) -> Section:
    """Vehicle launches: speeds and acceleration with the rating band (Figs. 74-76), modes."""
    title = "Vehicle launches (thesis Figs. 74-76: C180 launch speeds and acceleration)"
    if not data.vehicle:
        if not _exists("judderlab.vehicle.launch"):
            why = "the vehicle launch simulation is not part of this judderlab version"
        elif data.vehicle_files:
            why = "no benched friction law to launch the vehicle with (give material files or a bench run)"
        else:
            why = ("no vehicle file (e.g. src/judderlab/vehicle/data/c180.toml) or launch run directory "
                   "(judderlab launch --out DIR) given")
        return Section.absent("vehicle", title, f"not computed: {why}")
    from judderlab.numfmt import numbers_in_text
    from judderlab.report.plots import launch_png

    parts = []
    for run in data.vehicle:
        parts.append(f"<h3>{esc(_name_of(run.get('vehicle')))} <span class='small'>{esc(_name_of(run['directory']))}"
                     "</span></h3>")
        rows, classes = [], []
        for x in run["launches"]:
            rows.append([numbers_in_text(x.get("label") or ""), numbers_in_text(x.get("law") or ""), x.get("status"),
                         fmt(x.get("lockup_time_s"), 2),
                         x.get("stick_count"), fmt(x.get("accel_p2p_ms2"), 2), fmt(x.get("judder_frequency_hz"), 1),
                         fmt(x.get("rating_note"), 1), x.get("rating_index") if x.get("rating_index") is not None
                         else "n/m", x.get("verdict") or "not rated", fmt(x.get("dissipated_energy_J"), 0),
                         fmt(x.get("peak_specific_power_W_cm2"), 1)])  # no Fig. 31 regime: glossary
            classes.append(VERDICT_CLASS.get(x.get("verdict"), "na"))
        parts.append(table(["launch", "friction law", "status", "lock-up [s]", "sticks", "p2p accel. [m/s²]",
                            "frequency [Hz]", "Table 2 note", "Table 2 index", "verdict", "clutch energy [J]",
                            "peak specific friction power [W/cm²]"], rows, row_classes=classes,
                           numeric=(3, 4, 5, 6, 7, 8, 10, 11),
                           classes=[None] * 9 + ["verdict", None, None]))
        for r in run.get("results") or ():
            parts.append(image(launch_png(r), f"launch {r.label}"))
        for name, png in (run.get("plots") or {}).items():
            parts.append(image(png, f"{name} from judderlab launch"))
        for label, modes in run.get("modes") or ():
            parts.append(f"<h3>Driveline modes, {esc(numbers_in_text(label))}</h3>")
            parts.append(table(["phase", "natural frequency [Hz]", "damped frequency [Hz]", "damping ratio [-]",
                                "growth rate [1/s]"],
                               [[m["phase"], fmt(m["frequency_hz"], 2), fmt(m["damped_frequency_hz"], 2),
                                 fmt(m["damping_ratio"], 4, signed=True), fmt(m["growth_rate_per_s"], 3, signed=True)]
                                for m in modes], numeric=(1, 2, 3, 4)))
    note = ("Launches saved by judderlab launch, or of a given vehicle file with the most and the least "
            "judder-prone benched law; rating: Table 2 "
            "(ZF Sachs after ABNT NBR 14375) of the largest peak-to-peak acceleration in the judder band during "
            "slip; grey band in the acceleration plots: p-p up to 1.4 m/s² (±0.7 m/s² about the mean), note 2.5, "
            "the acceptable limit. A negative damping ratio is a growing mode. Peak specific friction power: the "
            "largest friction power per facing area; the fading / thermal-destruction / wear limits of thesis "
            "Fig. 31 are of the mean power over working and cooling time and are not applied to one launch.")
    return Section.present("vehicle", title, "".join(parts), note)


def measured(data: ReportData) -> Section:
    """Measured launches: amplitude against temperature and the Table 2 rating of each."""
    title = "Measured launches: judder amplitude and rating"
    if not data.measured:
        return Section.absent("measured", title, "not computed: no launch rating directory "
                              "(judderlab rate RECORDING --out DIR) given")
    parts = []
    for run in data.measured:
        parts.append(f"<h3>{esc(_name_of(run['directory']))}</h3>")
        for syn in run.get("synthetic") or ():
            parts.append(f'<p class="synthetic"><b>Synthetic campaign, not a car.</b> {esc(_synthetic_text(syn))}</p>')
        rows, classes = [], []
        for x in run["launches"]:
            rows.append([Path(str(x.get("file", ""))).name, x.get("number"), fmt(x.get("t_start_s"), 1),
                         fmt(x.get("housing_temp_c"), 0), fmt(x.get("face_temp_c"), 0),
                         fmt(x.get("after_cooling")), fmt(x.get("accel_p2p_ms2"), 2), fmt(x.get("frequency_hz"), 1),
                         fmt(x.get("rating_note"), 1), x.get("rating_index") if x.get("rating_index") not in
                         (None, -1) else "n/m", x.get("verdict") or "not rated", x.get("problem") or ""])
            classes.append(VERDICT_CLASS.get(x.get("verdict"), "na") if x.get("rated", True) else "na")
        parts.append(table(["recording", "launch", "start [s]", "housing [°C]", "face [°C]", "after cooling",
                            "p2p accel. [m/s²]", "frequency [Hz]", "Table 2 note", "Table 2 index", "verdict",
                            "problem"],
                           rows, row_classes=classes, numeric=(1, 2, 3, 4, 6, 7, 8, 9),
                           classes=[None] * 10 + ["verdict", None]))
        for name, png in run["plots"].items():
            parts.append(image(png, f"{name} from judderlab rate"))
        calib = (run.get("settings") or {}).get("calibration")
        parts.append(f'<p class="small">Face temperature = {esc(fmt(calib, 2))} × housing temperature '
                     "(thesis calibration, C180); rating: Table 2 (ZF Sachs after ABNT NBR 14375) of the largest "
                     "peak-to-peak longitudinal acceleration in the judder band during slip: notes 1-2.5 "
                     "acceptable, 3 borderline, 3.5-4.5 not acceptable.</p>")
    note = ""
    if any(run.get("synthetic") for run in data.measured):
        note = ("The launches below were generated by judderlab vehicle-synth (synthetic recordings of a simulated "
                "car), not measured: they show how judderlab rate reads a campaign, not how a material behaves "
                "in a vehicle.")
    return Section.present("measured", title, "".join(parts), note)


def _synthetic_text(syn: dict) -> str:
    """'recording X: generated by judderlab vehicle-synth (model), material F6 (file), vehicle c180, seed 0'."""
    parts = [f"{_name_of(syn.get('recording'))}: generated by {syn.get('generator') or 'a judderlab generator'}"]
    if syn.get("model"):
        parts[0] += f" ({syn['model']})"
    if syn.get("material"):
        parts.append(f"material {syn['material']}")
    if syn.get("vehicle"):
        parts.append(f"vehicle {syn['vehicle']}")
    if syn.get("seed") is not None:
        parts.append(f"seed {syn['seed']}")
    if syn.get("truth"):
        parts.append(f"truth file {_name_of(syn['truth'])}")
    return ", ".join(parts) + "."


def _name_of(value) -> str:
    """A heading from a name: a dict's ``name`` or its ``path``'s file name, a path's text; never a dict."""
    if isinstance(value, dict):
        for key in ("name", "label", "path", "file", "preset"):
            if value.get(key):
                return str(value[key])
        return "unnamed"
    return "" if value is None else str(value)


def stability(data: ReportData) -> Section:
    """Linear stability margin per material and condition (bench and C180), and judder maps."""
    title = "Stability margin and judder map"
    if not data.stability and not data.maps:
        why = ("the stability analysis (judderlab.analysis) is not part of this judderlab version"
               if not _exists("judderlab.analysis.stability") else
               "no material file, dynamometer record or bench run given (the margins are computed from "
               "their friction laws) and no judder map directory (judderlab map --out) given")
        return Section.absent("stability", title, f"not computed: {why}")
    parts = []
    if data.stability:
        from judderlab.report.plots import condition_sort_key

        key = condition_sort_key([r["condition"] for r in data.stability])
        from judderlab.report.verdict import StabilityEvidence

        rows, classes = [], []
        for r in sorted(data.stability, key=lambda r: (r["material"], key(r["condition"]))):
            b, v = r.get("bench") or {}, r.get("c180") or {}
            c_eq = StabilityEvidence.from_record(v, "c180").equivalent_disc_damping_Nms
            rows.append([r["material"], r["condition"], fmt(v.get("operating_slope_s_per_m"), 5, signed=True),
                         fmt(b.get("margin_Nms"), signed=True), fmt(v.get("critical_slope_s_per_m"), 6, signed=True),
                         fmt(c_eq), fmt(v.get("margin_Nms"), signed=True),
                         "stable" if v.get("stable") else "judders" if v.get("stable") is False else "n/m",
                         v.get("message") or b.get("message") or ""])
            classes.append("ok" if v.get("stable") else "bad" if v.get("stable") is False else "na")
        header = ["material", "condition", "μ' at v_op, C180 [s/m]",
                  "stability margin, bench at C_maq 0.033 [N*m*s/rad]", "μ'_crit, C180 [s/m]",
                  "c_eq, C180 [N*m*s/rad]", "stability margin, C180 [N*m*s/rad]", "C180 driveline", "note"]
        cell_classes = [None] * 7 + ["verdict", None]
        if not any(row[-1] for row in rows):  # a column empty in every row says nothing
            header, cell_classes, rows = header[:-1], cell_classes[:-1], [row[:-1] for row in rows]
        parts.append(table(header, rows, row_classes=classes, numeric=(2, 3, 4, 5, 6), classes=cell_classes))
        parts.append(f'<p class="small">{esc(_linearisation_text(data.stability))}</p>')
        parts.append('<p class="small">Linear analysis about the slipping state (judderlab.analysis.'
                     "critical_slope): the slipping clutch acts as the damper i F_n r_m² μ'(v_op); stability margin = "
                     "i F_n r_m² (μ' − μ'_crit) = c_eq − d_clutch, &gt; 0 stable, &lt; 0 judders (Maucher's "
                     "simplified model); c_eq = −i F_n r_m² μ'_crit, the equivalent disc damping of the judder mode "
                     "(on the bench it is C_maq). "
                     "C180: the Mercedes-Benz C180 launch preset (thesis ch. 7, assumed values as documented in "
                     "judderlab.vehicle).</p>")
    for m in data.maps:
        summ = m["summary"]
        x, y = summ.get("x", {}), summ.get("y", {})
        from judderlab.numfmt import short

        parts.append(f"<h3>Judder map {esc(_name_of(m['directory']))}</h3>")
        parts.append(table(["axis", "name", "range", "points"], [
            [a, d.get("name"), f"{short(d.get('min'))} … {short(d.get('max'))} {d.get('unit') or ''}".strip(),
             d.get("count")] for a, d in (("x", x), ("y", y))]))
        parts.append(f"<p>{esc(summ.get('points'))} points, {esc(summ.get('unstable_sim'))} growing in the "
                     f"simulation, {esc(summ.get('unstable_linear'))} by the linear analysis; verdicts agree on "
                     f"{esc(fmt(100 * (summ.get('verdict_agreement') or 0), 1))} %.</p>")
        parts.append(image(m["png"], "judder map"))
        if m.get("amplitude_png"):
            parts.append(image(m["amplitude_png"], "judder map: oscillation amplitude"))
        parts.append('<p class="small">Colour: the simulated growth of the judder oscillation on a saturating, '
                     "diverging scale centred on zero (the neutral line, dashed: the linear stability boundary); "
                     "red grows (judder), blue decays; the most unstable corner (least damping, most negative "
                     "gradient) is the most saturated red. The amplitude map shows the oscillation amplitude "
                     "at the end of the simulation, with its unit on the colour bar.</p>")
    return Section.present("stability", title, "".join(parts))


def _linearisation_text(rows) -> str:
    """Where the linear analysis was made: time, sliding speed and the clutch state, per preset."""
    from judderlab.numfmt import short

    parts = []
    for preset, name in (("bench", "bench"), ("c180", "C180")):
        recs = [r.get(preset) for r in rows if isinstance(r.get(preset), dict)]
        times = sorted({x.get("time_s") for x in recs if x.get("time_s") is not None})
        speeds = sorted({x.get("sliding_speed_m_per_s") for x in recs if x.get("sliding_speed_m_per_s") is not None})
        if not recs:
            continue
        when = f"t = {short(times[0])} s" if len(times) == 1 else (
            f"t = {short(times[0])}-{short(times[-1])} s" if times else "the end of the clamp-load ramp")
        speed = (f", sliding speed v_op = {short(speeds[0])} m/s" if len(speeds) == 1 else
                 f", sliding speed v_op = {short(speeds[0])}-{short(speeds[-1])} m/s" if speeds else "")
        parts.append(f"{name}: linearised at {when} (clamp load at its maximum), clutch assumed slipping{speed}")
    if not parts:
        return ""
    return ("Linearisation state: " + "; ".join(parts) + ". The report does not simulate the presets to check "
            "the assumption; a clutch that has locked at that time has no friction gradient to judge "
            "(judderlab stability checks it and warns).")


def programme(data: ReportData) -> Section:
    """The bench programme: per stage the share of judder-prone engagements and the R spread."""
    title = "Bench programme"
    if not data.programme:
        return Section.absent("programme", title, "not computed: no bench programme run directory "
                              "(judderlab programme --out) given")
    from judderlab.report.plots import programme_png

    parts = []
    for prog in data.programme:
        run = prog.get("run", {})
        parts.append(f"<h3>{esc(_name_of(run.get('material')) or 'programme')} <span class='small'>"
                     f"{esc(_name_of(prog['directory']))}</span></h3>")
        rows, classes = [], []
        for st in prog["stages"]:
            rows.append([st.get("stage"), fmt(st.get("speed_rpm"), 0), fmt(st.get("target_degC"), 0),
                         st.get("engagements"), st.get("judder_prone"),
                         _share_text(st),
                         fmt(st.get("R_median_Nms")), f"[{fmt(st.get('R_p05_Nms'))}, {fmt(st.get('R_p95_Nms'))}]",
                         fmt(st.get("plate_median_degC"), 0), st.get("conditions") or "", _substituted(st)])
            classes.append(stage_class(st))
        parts.append(table(["stage", "speed [rpm]", "target [°C]", "engagements", "judder-prone",
                            "share judder-prone [95 % CI]", "R median [N*m*s/rad]", "R 5-95 %",
                            "plate median [°C]", "laws used (engagements)", "substituted law"], rows,
                           row_classes=classes, numeric=(1, 2, 3, 4, 6, 8),
                           classes=[None] * 5 + ["verdict", None, None, None, None, None]))
        warnings = [w for w in run.get("warnings") or () if w]
        if warnings:
            parts.append('<p class="small">Warnings of the run: ' + esc("; ".join(map(str, warnings))) + "</p>")
        parts.append(image(programme_png(prog["stages"]), "R per programme stage"))
    return Section.present("programme", title, "".join(parts),
                           "Judder-prone: R ≥ 0.10 N·m·s/rad; intervals: Wilson 95 % of the share. Amber: a "
                           "stage that ran (partly) on a substituted law - the nearest condition's, because the "
                           "material file gives no law at that temperature; its result says nothing about the "
                           "stage's own condition.")


def stage_class(stage: dict) -> str:
    """The colour class of a programme stage (a :data:`~judderlab.report.html.VERDICT_CLASS`
    value): ``"bad"`` with judder-prone engagements, else ``"warn"`` when some ran on a
    substituted law (``clamped``), else ``"ok"``. The report's stage rows and the
    ``programme --xlsx`` sheet's ``judder_prone`` cells are coloured by it."""
    return "bad" if stage.get("judder_prone") else "warn" if stage.get("clamped") else "ok"


def _share_text(stage: dict) -> str:
    """'12.5 % [5.5, 26.1]': the judder-prone share with its Wilson 95 % interval, in percent."""
    share = stage.get("share_judder_prone")
    if share is None:
        return "n/m"
    low, high = (100 * (stage.get(k) or 0) for k in ("share_judder_prone_low95", "share_judder_prone_high95"))
    return f"{fmt(100 * share, 1)} % [{fmt(low, 1)}, {fmt(high, 1)}]"


def _substituted(stage: dict) -> str:
    """'N of M engagements: nearest condition's law' for a stage run outside its material's conditions."""
    n = stage.get("clamped") or 0
    if not n:
        return ""
    return (f"{n} of {stage.get('engagements')} engagements outside the material's conditions: the nearest "
            "condition's law was used")


def provenance(data: ReportData) -> Section:
    """Version, date, command, parameters and the input files with their SHA-256."""
    from judderlab import __version__

    rows = [["judderlab", __version__], ["report written (UTC)", data.created],
            ["command", data.command or "(library call)"],
            ["Python", f"{platform.python_implementation()} {sys.version.split()[0]}"]]
    if data.host_details:  # the host (kernel build ...) only when asked: report --provenance full
        rows.append(["platform", platform.platform()])
    from judderlab.report.plots import drawing_version

    for name in ("numpy", "scipy", "numba", "matplotlib"):
        mod = sys.modules.get(name)
        if mod is not None:
            rows.append([name, getattr(mod, "__version__", "?")])
        elif name == "matplotlib" and drawing_version() is not None:  # the figures are drawn by another process
            rows.append([name, drawing_version()])
    body = table(["item", "value"], rows)
    body += "<h3>Parameters</h3>" + table(["parameter", "value"],
                                          [[k, _value_text(v, k)] for k, v in data.parameters.items()])
    in_rows = []
    for i in data.inputs:
        in_rows.append([i.path, i.kind, i.sha256 or "(directory)"])
        for rel, sha in i.members:
            in_rows.append([f"  {Path(i.path) / rel}", "read from the directory", sha])
    body += "<h3>Inputs</h3>" + (table(["path", "read as", "SHA-256"], in_rows) if in_rows
                                 else "<p>No inputs were given.</p>")
    for run in data.runs:
        files = run.get("material_files") or []
        what = [[f.get("path"), f.get("sha256")] for f in files if isinstance(f, dict)]
        extra = {k: v for k, v in run.items() if k not in ("material_files", "directory")}
        body += f"<h3>Run {esc(run.get('directory'))}</h3>" + table(
            ["item", "value"], [[k, _value_text(v, k)] for k, v in extra.items()])
        if what:
            body += table(["input file of that run", "SHA-256"], what)
    for m in data.materials:
        files = (m.provenance or {}).get("files") or []
        if files:
            body += f"<h3>Records behind {esc(m.name)}</h3>" + table(
                ["record", "format", "SHA-256", "engagements"],
                [[f.get("path"), f.get("format"), _record_digest(f), f.get("n_engagements")]
                 for f in files if isinstance(f, dict)])
    if data.notes:
        body += ('<h3>Notes</h3><p class="small">Information gathered while reading the inputs (skipped '
                 "engagements, how a file was read); errors stop the report instead.</p><ul>"
                 + "".join(f"<li>{esc(n)}</li>" for n in data.notes) + "</ul>")
    return Section.present("provenance", "Provenance", body)


def _record_digest(entry: dict):
    """A provenance record's SHA-256 as shown: a record identified in memory (``sha256_of =
    "channels"``, judderlab.identify.identify_records) has the digest of its samples, not of
    a file, and is labelled so."""
    digest = entry.get("sha256")
    return f"{digest} (of the channels' values)" if digest and entry.get("sha256_of") == "channels" else digest


def _value_text(value, key: str = "") -> str:
    """Provenance values as text for people: lists joined, tables as ``name value; ...``
    (never JSON), numbers with their key's unit and 4 significant digits, None as a dash
    (:func:`judderlab.numfmt.value_text`)."""
    from judderlab.numfmt import value_text

    return value_text(value, key)


def glossary(data: ReportData) -> Section:
    """Every term and quantity the report uses, defined once, with its unit and source."""
    from judderlab.report.glossary import GLOSSARY

    items = "".join(f"<dt>{esc(t.term)}</dt><dd>{esc(t.definition)} <span class='small'>Source: "
                    f"{esc(t.source)}.</span></dd>" for t in GLOSSARY)
    return Section.present("glossary", "Glossary", f'<dl class="glossary">{items}</dl>',
                           "One name per quantity: the tables use these names; a column head with a dotted "
                           "underline shows its definition on hover (docs/glossary.md holds the same vocabulary).")


def references(data: ReportData) -> Section:
    """The references of the laws and criteria used."""
    from judderlab.report.references import REFERENCES, USED_FOR

    items = "".join(f"<li><p>{esc(text)}</p><p class='small'>Used for: {esc(USED_FOR[key])}</p></li>"
                    for key, text in REFERENCES.items())
    return Section.present("references", "References", f"<ol>{items}</ol>")


SECTION_FUNCTIONS = {
    "verdict": verdict, "summary": summary, "r-factor": r_factor, "friction": friction, "bench-trace": bench_trace,
    "vehicle": vehicle, "measured": measured, "stability": stability, "programme": programme,
    "glossary": glossary, "provenance": provenance, "references": references,
}
assert tuple(SECTION_FUNCTIONS) == SECTION_KEYS


def all_sections(data: ReportData) -> list[Section]:
    """Every section in page order."""
    return [SECTION_FUNCTIONS[key](data) for key in SECTION_KEYS]
