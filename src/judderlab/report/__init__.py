"""The HTML report: one self-contained file a friction lab can hand over.

``judderlab report [INPUTS ...] --out DIR`` writes ``DIR/report.html``: inline CSS, images
as base64 PNG data URIs, no scripts, no fonts or anything else fetched from the network.

The report is a list of :class:`~judderlab.report.model.Section` objects, each either
*present* (with its HTML) or *absent* with a note saying what input it would need
("not computed: no vehicle file given"). Each section is a plain function of the
gathered results (:class:`~judderlab.report.model.ReportData`) in
:mod:`judderlab.report.sections`; :func:`build_report` gathers the inputs, computes what
is missing (bench runs of given materials, identification of given records) and renders.

Modules
-------
model      Section, ReportData and the input/trace records the sections read.
inputs     classify the inputs; read saved bench runs and their traces.
loaders    saved programme, map, rate and launch directories; vehicle files and launches.
build      gather (read + identify + bench + launch + stability margins), build_report, write_report.
sections   one function per section, results -> Section.
verdict    the verdict per material and condition (bench R, launch, stability margin) and why they disagree.
plots      the figures (matplotlib on the Agg canvas, never pyplot), as PNG bytes.
html       page assembly, escaping, the stylesheet, data URIs.
references the literature the laws and criteria come from.
"""

from __future__ import annotations

__all__ = ["ReportData", "Section", "build_report", "write_report"]


def __getattr__(name):  # heavy modules imported on first use only
    if name in ("build_report", "write_report"):
        from judderlab.report import build

        return getattr(build, name)
    if name in ("Section", "ReportData"):
        from judderlab.report import model

        return getattr(model, name)
    raise AttributeError(name)


def __dir__():
    return sorted(set(globals()) | set(__all__))
