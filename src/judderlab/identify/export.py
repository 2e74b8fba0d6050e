"""Per-engagement CSV of an identification: one row per engagement, complete or not.

Columns (units in the name, SI except the specific power, which is in the thesis's
W/cm^2, thesis §3.18, Fig. 31):

============================== ==========================================================
``engagement``                 position in record order over all closings (complete and
                               incomplete), from 0
``status``                     ``complete`` or ``incomplete``
``reason``                     why an engagement is incomplete (the segmenter's reason),
                               or why a complete one has no fit (``fit: ...``); empty
                               otherwise
``condition``                  condition label, empty if not known
``start_sample``               index of the closing sample in the record
``start_time_s``               closing time [s]
``slip_time_s``                lock-up minus closing time [s]
``start_temperature_degC``     pressure-plate temperature at closing [degC]
``peak_temperature_degC``      highest temperature to lock-up [degC]
``dissipated_energy_J``        integral of T |delta omega| dt [J]
``peak_specific_power_W_cm2``  peak friction power per friction area [W/cm^2]
``regime``                     ``wear`` / ``thermal destruction`` / ``fading`` of the peak
``n_points``                   mu(v) points of the engagement
``mu0``                        per-engagement linear fit mu = mu0 + slope v [-]
``slope_s_m``                  its gradient mu' [s/m]
``r2``                         its coefficient of determination [-]
============================== ==========================================================

Floats are written with ``repr`` (shortest round-trip form), so reading the file back
gives the very same float64 values; a value that is not known (statistics of an
incomplete engagement, a failed fit) is an empty field, a computed NaN (no
temperature channel) is ``nan``.  Files are written atomically
(:func:`judderlab.atomic.write_text_atomic`) and never over one of the input records.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from os import PathLike
from pathlib import Path

from judderlab.atomic import write_text_atomic
from judderlab.errors import IdentificationError
from judderlab.identify.fit import fit_linear_lstsq

__all__ = ["ENGAGEMENT_COLUMNS", "engagement_rows", "engagements_to_csv_text", "write_engagements_csv"]

ENGAGEMENT_COLUMNS = (
    "engagement", "status", "reason", "condition", "start_sample", "start_time_s", "slip_time_s",
    "start_temperature_degC", "peak_temperature_degC", "dissipated_energy_J", "peak_specific_power_W_cm2",
    "regime", "n_points", "mu0", "slope_s_m", "r2",
)


def _labels(analysis, conditions, sample_conditions):
    """Condition label per complete engagement and a lookup for incomplete ones."""
    engagements = analysis.segmentation.engagements
    if conditions is not None and sample_conditions is not None:
        raise IdentificationError("give conditions (one per engagement) or sample_conditions (one per "
                                  "sample), not both")
    if conditions is not None:
        conditions = list(conditions)
        if len(conditions) != len(engagements):
            raise IdentificationError(f"conditions: expected one label per complete engagement "
                                      f"({len(engagements)}), got {len(conditions)}")
        return [None if c is None else str(c) for c in conditions], (lambda sample: None)
    if sample_conditions is not None:
        def at(sample):
            label = str(sample_conditions[sample])
            return label or None

        return [at(e.start) for e in engagements], at
    return [None] * len(engagements), (lambda sample: None)


def engagement_rows(analysis, *, conditions: Sequence[str | None] | None = None, sample_conditions=None,
                    fits: Sequence[tuple] | None = None) -> list[dict]:
    """The rows of the per-engagement table, in record order, as dicts keyed by
    :data:`ENGAGEMENT_COLUMNS`; unknown values are None.

    Parameters
    ----------
    analysis : RecordAnalysis
        from :func:`~judderlab.identify.analyse_record`.
    conditions : sequence of str or None, optional
        one condition label per complete engagement (aligned with
        ``analysis.segmentation.engagements``); incomplete ones get none.
    sample_conditions : array_like of str, optional
        one label per record sample (``Record.condition``); every engagement, complete
        or not, gets the label of its closing sample. Not together with ``conditions``.
    fits : sequence of (params, report), optional
        linear fits aligned with the complete engagements (``params`` with ``mu0`` and
        ``gradient``; None for an engagement without a fit). Default: computed here with
        :func:`~judderlab.identify.fit_linear_lstsq`, a failed fit giving empty fit
        columns and its message in ``reason``.

    Returns
    -------
    list of dict
    """
    seg = analysis.segmentation
    complete = seg.engagements
    if len(analysis.points) != len(complete) or len(analysis.stats) != len(complete):
        raise IdentificationError("analysis: points and stats are not aligned with the engagements")
    if fits is not None:
        fits = list(fits)
        if len(fits) != len(complete):
            raise IdentificationError(f"fits: expected one per complete engagement ({len(complete)}), "
                                      f"got {len(fits)}")
    labels, label_at = _labels(analysis, conditions, sample_conditions)

    rows = []
    for k, (e, pts, st) in enumerate(zip(complete, analysis.points, analysis.stats)):
        reason = None
        if fits is not None:
            fit = fits[k]
        else:
            try:
                fit = fit_linear_lstsq(pts.v, pts.mu)
            except IdentificationError as exc:
                fit, reason = None, f"fit: {exc}"
        if fit is None:
            mu0 = slope = r2 = None
            if reason is None:
                reason = "fit: not given"
        else:
            params, report = fit
            mu0, slope, r2 = float(params["mu0"]), float(params["gradient"]), float(report.r2)
        rows.append(dict(status="complete", reason=reason, condition=labels[k], start_sample=int(e.start),
                         start_time_s=float(st.start_time), slip_time_s=float(st.slip_time),
                         start_temperature_degC=float(st.start_temperature),
                         peak_temperature_degC=float(st.peak_temperature),
                         dissipated_energy_J=float(st.dissipated_energy),
                         peak_specific_power_W_cm2=float(st.peak_specific_power), regime=st.regime,
                         n_points=len(pts), mu0=mu0, slope_s_m=slope, r2=r2))
    for inc in seg.incomplete:
        row = dict.fromkeys(ENGAGEMENT_COLUMNS)
        row.update(status="incomplete", reason=inc.reason, condition=label_at(inc.start),
                   start_sample=int(inc.start), start_time_s=float(inc.start_time))
        rows.append(row)
    rows.sort(key=lambda r: r["start_sample"])
    for index, row in enumerate(rows):
        row["engagement"] = index
    return [{c: row.get(c) for c in ENGAGEMENT_COLUMNS} for row in rows]


def _field(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def engagements_to_csv_text(analysis, *, conditions: Sequence[str | None] | None = None,
                            sample_conditions=None, fits: Sequence[tuple] | None = None) -> str:
    """The per-engagement table as CSV text (header line, one row per engagement).

    Parameters are those of :func:`engagement_rows`; the columns are described in the
    module docstring. Line ends are ``\\n``; text fields are quoted only when needed.
    """
    rows = engagement_rows(analysis, conditions=conditions, sample_conditions=sample_conditions, fits=fits)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(ENGAGEMENT_COLUMNS)
    for row in rows:
        writer.writerow([_field(row[c]) for c in ENGAGEMENT_COLUMNS])
    return buffer.getvalue()


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and a.samefile(b)
    except OSError:
        return False


def check_report_target(path, inputs: Sequence[str | PathLike[str]] = (), overwrite: bool = False) -> Path:
    """``path`` as a Path, if a report may be written there: OutputExistsError (an OutputError
    and a FileExistsError) when it is one of the input records ``inputs`` (never written over,
    even with ``overwrite``) or exists and ``overwrite`` is false."""
    from judderlab.errors import OutputExistsError

    path = Path(path)
    for source in inputs:
        source = Path(source)
        if _same_file(path, source) or path.resolve() == source.resolve():
            raise OutputExistsError(f"is an input record ({source}); judderlab never overwrites an input",
                                    file=path)
    if (path.exists() or path.is_symlink()) and not overwrite:
        raise OutputExistsError("exists; not overwriting (pass overwrite=True)", file=path)
    return path


def write_engagements_csv(path: str | PathLike[str], analysis, *, conditions: Sequence[str | None] | None = None,
                          sample_conditions=None, fits: Sequence[tuple] | None = None,
                          inputs: Sequence[str | PathLike[str]] = (), overwrite: bool = False) -> Path:
    """Write the per-engagement CSV atomically.

    Parameters
    ----------
    path : path
        the CSV to write.
    analysis, conditions, sample_conditions, fits :
        see :func:`engagement_rows`.
    inputs : sequence of path
        the records the analysis came from; ``path`` may never be one of them, even
        with ``overwrite``.
    overwrite : bool
        replace an existing ``path`` (that is not an input).

    Returns
    -------
    Path

    Raises
    ------
    judderlab.errors.OutputExistsError
        (a FileExistsError) ``path`` is one of ``inputs``, or exists and ``overwrite`` is false.
    """
    path = check_report_target(path, inputs, overwrite)
    text = engagements_to_csv_text(analysis, conditions=conditions, sample_conditions=sample_conditions, fits=fits)
    return write_text_atomic(path, text)
