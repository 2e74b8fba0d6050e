"""One vocabulary for the project: every quantity and label the report shows, defined once.

The report's glossary section (:func:`judderlab.report.sections.glossary`), the tooltips
of its column heads (:func:`judderlab.report.html.table`) and ``docs/glossary.md`` use
these entries; a test checks that ``docs/glossary.md`` defines every term here.

Each entry: ``term`` (as printed), ``definition`` (plain words, with the unit), and
``source`` (the thesis section, equation, figure or table, or another reference of
:mod:`judderlab.report.references`). ``heads`` are the column-head fragments whose cell
gets the definition as a tooltip.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["GLOSSARY", "Term", "definition_for_head"]


@dataclass(frozen=True)
class Term:
    """A glossary entry (module docstring)."""

    term: str
    definition: str
    source: str
    heads: tuple = ()


GLOSSARY = (
    Term("R factor (R)",
         "Judder sensitivity of a friction law measured on the virtual judder bench: R = -(C_coupled - C_free), "
         "the damping the slipping clutch removes from the bench's torsion bar. [N·m·s/rad] R < 0.10: low judder "
         "sensitivity; 0.05 ≤ R < 0.10: marginal (the damping range of vehicle drivelines); R ≥ 0.10: "
         "judder-prone.", "thesis Eq. (5.8), §5.2, Figs. 63/71", ("bench R", "R [", "R median", "R 5-95")),
    Term("C_coupled, C_free",
         "Damping of the bench's bar oscillation with the clutch slipping (coupled window) and in the free "
         "ring-down after it (free window), fitted to the bar angle. [N·m·s/rad]", "thesis §5.2, Fig. 51",
         ("C_coupled", "C_free")),
    Term("C_maq (machine damping)",
         "The bench's own damping of the bar, escalated 0.033 → 0.363 N·m·s/rad when a law makes the bench "
         "diverge. [N·m·s/rad]", "thesis §5.2", ("machine damping", "C_maq")),
    Term("R_lin",
         "Linearised R factor, -i F_n r_m² dμ/dv at the bench's operating sliding speed: what R is when the "
         "clutch behaves as a linear damper. [N·m·s/rad]", "Maucher 1990; thesis §4.5", ("R_lin",)),
    Term("bench headroom",
         "0.10 - R: how far R lies below the bench threshold; > 0 passes. Not the stability margin. "
         "[N·m·s/rad]", "thesis §5.2", ("bench headroom",)),
    Term("μ'(v_op), friction gradient",
         "Slope dμ/dv of the friction coefficient against the sliding speed at the mean radius, at the operating "
         "sliding speed v_op; negative gradients feed judder. [s/m]", "thesis §4.5, Figs. 54-62",
         ("μ' at v_op", "gradient [", "gradient 95 % CI", "local gradient")),
    Term("μ'_crit (critical gradient)",
         "The friction gradient at which the judder mode of a driveline stops being damped: steeper (more "
         "negative) gradients make it grow. [s/m]", "Maucher 1990; thesis §4.5", ("μ'_crit",)),
    Term("c_eq (equivalent disc damping)",
         "The damping of the driveline's judder mode expressed at the clutch disc, c_eq = -i F_n r_m² μ'_crit: "
         "what a slipping clutch may remove before the mode grows; on the bench it is C_maq. [N·m·s/rad]",
         "Maucher 1990; thesis §4.5", ("c_eq",)),
    Term("d_clutch (clutch damping loss)",
         "What the slipping clutch removes at the operating point, d_clutch = -i F_n r_m² μ'(v_op). [N·m·s/rad]",
         "Maucher 1990", ("d_clutch",)),
    Term("stability margin",
         "c_eq - d_clutch = i F_n r_m² (μ'(v_op) - μ'_crit) of the linear analysis about the slipping state: "
         "> 0 the judder mode decays, < 0 it grows. [N·m·s/rad]", "Maucher 1990; thesis §4.5",
         ("stability margin",)),
    Term("i F_n r_m²",
         "Number of friction surfaces i times clamp load F_n [N] times the square of the mean friction radius "
         "r_m [m]: turns a friction gradient [s/m] into a damping [N·m·s/rad].", "thesis Eq. (3.12)", ()),
    Term("p2p accel. (peak-to-peak acceleration)",
         "The largest cycle peak-to-peak of the longitudinal vehicle acceleration, band-passed around the judder "
         "frequency, during the clutch's slip (the rating window). [m/s²]", "thesis §7, Table 2",
         ("p2p accel",)),
    Term("Table 2 note (F&S note)",
         "The ZF Sachs (Fichtel & Sachs) subjective judder note of a launch from its peak-to-peak acceleration: "
         "1-2.5 acceptable (up to 1.4 m/s²), 3 borderline, 3.5-4.5 not acceptable. [-]",
         "thesis Table 2, after ABNT NBR 14375", ("Table 2 note", "F&S note", "launch rating")),
    Term("Table 2 index",
         "The rating index of the same table, 10 (no judder) down to 1 (severe); it falls as the note rises. "
         "[-]", "thesis Table 2, after ABNT NBR 14375", ("Table 2 index", "index")),
    Term("judder frequency",
         "Frequency of the largest spectral peak of the band-passed acceleration in the rating window; the "
         "C180's judder mode is near 9-10 Hz. [Hz]", "thesis §7, Figs. 74-76", ("frequency [Hz]",)),
    Term("peak specific friction power",
         "The largest friction power of a launch divided by the friction area of the facings. [W/cm²] Shown "
         "without the Fig. 31 regime (fading, thermal destruction, wear): those limits are of the mean friction "
         "power over working and cooling time, not of one launch's peak.", "thesis §3.18, Fig. 31",
         ("peak power", "specific friction power")),
    Term("clutch energy",
         "Energy dissipated in the clutch during one launch's slip. [J]", "thesis §3.18", ("clutch energy",)),
    Term("cjme_critical",
         "Identification flag: the fitted friction gradient dμ/dv is below -0.005 s/m, the judder criterion of "
         "CJME 2023 (Chinese Journal of Mechanical Engineering); local_slope_negative: dμ/dv < 0 at the "
         "bench's v_op = 4.42 m/s.",
         "CJME 2023 (References)", ("flags",)),
    Term("μ0",
         "Friction coefficient of a linear law μ(v) = μ0 + gradient·v extrapolated to zero sliding speed. [-]",
         "thesis §6, Figs. 54-62", ("μ0",)),
    Term("R²",
         "Share of the variance of the measured μ explained by the fitted law. [-]", "least squares",
         ("R²",)),
    Term("E (Young's modulus)",
         "Elastic modulus of a facing or cushion material where a material file gives one. [Pa]",
         "thesis §3", ()),
    Term("after cooling",
         "A condition or launch measured after the clutch was heated and let cool (the thesis's 'após "
         "resfriamento'); its friction gradient differs from the same temperature reached by heating.",
         "thesis §6.7-§6.9", ("after cooling",)),
    Term("not simulated (no numbers in the thesis)",
         "A condition the thesis describes (e.g. F8 after cooling) without the numbers of a law: it cannot be "
         "benched, launched or analysed, and is listed as not predictable.", "thesis §6.7-§6.9",
         ()),
    Term("substituted law",
         "A programme stage whose plate temperature lies outside the material's conditions ran on the nearest "
         "condition's law; its result says nothing about the stage's own condition.", "judderlab programme",
         ("substituted law",)),
    Term("synthetic",
         "Data produced by a judderlab generator (dyno-synth, vehicle-synth) from a stated model, material and "
         "seed, not measured on a machine or a car.", "judderlab", ()),
    Term("n/m",
         "Not measurable: no value could be computed (the bench diverged, no launch was rated, ...).",
         "judderlab", ()),
)


def definition_for_head(head: str) -> str | None:
    """The definition shown as the tooltip of a column head, or None when no term matches."""
    for t in GLOSSARY:
        for fragment in t.heads:
            if fragment and (head == fragment or head.startswith(fragment)):
                return f"{t.term}: {t.definition} ({t.source})"
    return None
