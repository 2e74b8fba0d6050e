"""Friction identification from wear-dynamometer records, and the synthetic records to test it on.

The pipelines behind ``judderlab identify`` and ``judderlab dyno-synth``
(the command-line package only parses their arguments and prints), callable from a
notebook::

    from judderlab.identify.pipeline import IdentifyOptions, identify_records
    result = identify_records(["F8.tdms"], IdentifyOptions(seed=1))
    result.material("F8")          # a judderlab.friction.materials.Material

    # records already loaded: what judderlab.io.read returns, a Record, or a DataFrame
    # whose columns are named like a CSV header (``time``, ``torque [N*m]``, ...)
    result = identify_records([judderlab.io.read("F8.tdms"), frame])

identify (:func:`identify_records`, :func:`write_reports`)
    read each record (CSV / TDMS / MDF4 / MAT by suffix, :func:`judderlab.io.read`), segment
    it and compute the mu(v) points of every complete engagement
    (:func:`~judderlab.identify.analyse_record`; incomplete engagements and those
    touching NaN/inf runs are reported and skipped), group the engagements into
    conditions (:mod:`judderlab.identify.grouping`: by the recorded label, else by
    temperature band and after-cooling phase), merge equal conditions over the records,
    choose linear vs 2nd-degree polynomial per condition
    (:func:`~judderlab.identify.select_model`, F-test at alpha = 5 %), fit the pooled
    law and bootstrap it over engagements
    (:func:`~judderlab.identify.uncertainty.bootstrap_condition`), and write a material
    file (:func:`~judderlab.friction.materials.write_material`) with a ``[provenance]``
    table: source files (path, format, SHA-256, engagements used, skipped), the fit
    method and, per condition, engagement count, coefficients, 95 % intervals, R^2,
    residual spread, F-test p value and the judder flags.

dyno-synth (:func:`synthesize_material_record`)
    for each condition of a material, ``N`` engagements on the KDK24 preset
    (:func:`~judderlab.dyno.synthesize_engagements`) with the condition's law and
    realistic imperfections (defaults, **[assumption]** where the thesis gives no
    figure): torque-sensor noise 2 % of the nominal clamp torque, speed pick-up
    quantisation 0.1 rpm, clamp load 1800 N with a 100 N standard deviation per
    engagement (the thesis's 1800 ± 200 N read as ± 2 sd), pressure-plate temperature
    starting at the condition's temperature (60 °C for after-cooling conditions) and
    drifting with the dissipated energy; 50 Hz. The conditions follow each other in one
    record, each labelled in the ``condition`` channel.

The channel map file (``--channel-map MAP.toml``), every table optional::

    [channels]              # native name = canonical name (judderlab.io.channels)
    "M_Welle" = "torque"
    [units]                 # CSV only: native name = unit
    "M_Welle" = "Nm"
    [dynamometer]           # facing and load when not recorded; KDK24 defaults (thesis §5.3)
    outer_radius = "100 mm"
    inner_radius = "67 mm"
    surfaces = 2
    normal_force = "1800 N" # used only when the record has no normal-force channel
    [grouping]              # used only when the record has no condition channel
    targets = [60, 150, 250]   # [degC]
    band = 15                  # [K]
    after_cooling = true
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path

from judderlab.errors import IdentificationError, InputFileError, ModelError
from judderlab.provenance import sha256_of

__all__ = ["IdentifyOptions", "IdentifiedCondition", "IdentifyResult", "JSON_KEYS", "SYNTH_DEFAULTS",
           "condition_curves", "identify_records", "load_channel_map", "report_paths", "synthesize_material_record",
           "write_reports"]

JSON_KEYS = ("condition", "n_engagements", "n_points", "model", "mu0", "slope", "mu0_ci95", "slope_ci95",
             "coefficients", "r2", "residual_std", "f_test_p_value", "local_speed", "local_slope",
             "local_slope_ci95", "cjme_critical", "cjme_certain", "local_slope_negative",
             "local_slope_critical", "temperature", "after_cooling")

_NAME_OK = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]*")


@dataclass(frozen=True)
class IdentifyOptions:
    """Options of an identification run (channel map file, command line).

    Attributes
    ----------
    channel_map : dict  native -> canonical.
    units : dict  native -> unit (CSV).
    outer_radius, inner_radius : float  facing radii. [m] (0.100, 0.067)
    surfaces : int  friction surfaces. [-] (2)
    normal_force : float  clamp load used when none is recorded. [N] (1800)
    targets : tuple  temperature targets. [degC] (60, 150, 250)
    band : float  band half-width. [K] (15)
    after_cooling : bool
    model : str  ``"auto"`` (F-test), ``"linear"`` or ``"polynomial"``.
    alpha : float  F-test level. [-] (0.05)
    n_resamples : int  bootstrap resamples. (2000)
    seed : int  bootstrap seed. (0)

    The radii, the clamp load and the targets take plain SI numbers (m, N, degC) or values
    with their unit (``normal_force="1.8 kN"``, ``outer_radius="100 mm"``, a pint quantity);
    they are stored as floats in SI (:func:`judderlab.quantity.as_si`).
    """

    channel_map: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    outer_radius: float = 0.100
    inner_radius: float = 0.067
    surfaces: int = 2
    normal_force: float = 1800.0
    targets: tuple = (60.0, 150.0, 250.0)
    band: float = 15.0
    after_cooling: bool = True
    model: str = "auto"
    alpha: float = 0.05
    n_resamples: int = 2000
    seed: int = 0

    def __post_init__(self):
        from judderlab.quantity import as_si_list, coerce_fields, is_quantity

        coerce_fields(self, {"outer_radius": "length", "inner_radius": "length", "normal_force": "force"})
        if any(isinstance(t, str) or is_quantity(t) for t in self.targets) or is_quantity(self.targets):
            object.__setattr__(self, "targets", tuple(as_si_list(self.targets, "temperature", "targets")))


def load_channel_map(path, **overrides) -> IdentifyOptions:
    """Read a channel map file (module docstring) into :class:`IdentifyOptions`."""
    from judderlab.units import to_si

    path = Path(path)
    from judderlab.tomlfile import read_toml

    data = read_toml(path, "channel map")
    unknown = set(data) - {"channels", "units", "dynamometer", "grouping"}
    if unknown:
        raise ModelError(f"unknown table(s) {', '.join(sorted(unknown))}; expected channels, units, "
                         "dynamometer, grouping", file=path)
    kw: dict = {}
    for table in ("channels", "units"):
        value = data.get(table, {})
        if not isinstance(value, dict) or not all(isinstance(v, str) for v in value.values()):
            raise ModelError("expected a table of name = \"text\" entries", file=path, field=table)
        kw["channel_map" if table == "channels" else "units"] = dict(value)
    dims = {"outer_radius": "length", "inner_radius": "length", "normal_force": "force"}
    for key, value in data.get("dynamometer", {}).items():
        if key in dims:
            kw[key] = to_si(value, dims[key], field=f"dynamometer.{key}")
        elif key == "surfaces":
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ModelError(f"expected a whole number >= 1, got {value!r}", file=path,
                                 field="dynamometer.surfaces")
            kw[key] = value
        else:
            raise ModelError("unknown key", file=path, field=f"dynamometer.{key}")
    for key, value in data.get("grouping", {}).items():
        if key == "targets":
            kw[key] = tuple(float(to_si(v, "temperature", field="grouping.targets")) for v in value)
        elif key == "band":
            kw[key] = float(value)
        elif key == "after_cooling":
            kw[key] = bool(value)
        else:
            raise ModelError("unknown key", file=path, field=f"grouping.{key}")
    kw.update({k: v for k, v in overrides.items() if v is not None})
    return IdentifyOptions(**kw)


@dataclass(frozen=True)
class IdentifiedCondition:
    """One identified condition.

    Attributes
    ----------
    name : str
    uncertainty : ConditionUncertainty  pooled fit, intervals, flags.
    choice : ModelChoice or None  F-test (None when the model was imposed).
    engagements_per_file : tuple of int  aligned with IdentifyResult.files.
    temperature : float or None  nominal temperature. [degC]
    after_cooling : bool
    """

    name: str
    uncertainty: object
    choice: object
    engagements_per_file: tuple
    temperature: float | None
    after_cooling: bool

    def to_record(self) -> dict:
        """One JSON record (keys :data:`JSON_KEYS`); NaN as None."""
        u = self.uncertainty
        rec = {"condition": self.name, "n_engagements": u.n_engagements, "n_points": u.n_points,
               "model": u.model, "mu0": u.mu0, "slope": u.slope, "mu0_ci95": list(u.mu0_ci95),
               "slope_ci95": list(u.slope_ci95), "coefficients": list(u.coefficients), "r2": u.r2,
               "residual_std": u.residual_std,
               "f_test_p_value": None if self.choice is None else float(self.choice.p_value),
               "local_speed": u.local_speed, "local_slope": u.local_slope,
               "local_slope_ci95": list(u.local_slope_ci95), "cjme_critical": u.cjme_critical,
               "cjme_certain": u.cjme_certain, "local_slope_negative": u.local_slope_negative,
               "local_slope_critical": u.local_slope_critical, "temperature": self.temperature,
               "after_cooling": self.after_cooling}
        return _no_nan(rec)


# the units of the condition records' numeric fields (IdentifyResult.to_frame)
IDENTIFY_UNITS = {"mu0": "", "slope": "s/m", "mu0_ci95": "", "slope_ci95": "s/m", "local_speed": "m/s",
                  "local_slope": "s/m", "local_slope_ci95": "s/m", "temperature": "degC", "r2": "",
                  "residual_std": "", "f_test_p_value": "", "n_engagements": "", "n_points": ""}
_OTHER_KEYS = ("condition", "model", "cjme_critical", "cjme_certain", "local_slope_negative",
               "local_slope_critical", "after_cooling")


@dataclass(frozen=True)
class IdentifyResult:
    """Result of :func:`identify_records`.

    Attributes
    ----------
    conditions : tuple of IdentifiedCondition
    files : tuple of dict  path, format, sha256, n_engagements, n_incomplete per record
        (an in-memory record: path ``records[i]`` or its metadata's file, format ``Record``,
        ``DataFrame`` or its metadata's, the SHA-256 of its channels' values and
        ``sha256_of = "channels"`` saying so).
    skipped : tuple of str  messages: incomplete, unassigned or too-small conditions.
    grouping_rules : tuple of str  the rule used per file (``"label"``/``"temperature"``).
    options : IdentifyOptions
    """

    conditions: tuple
    files: tuple
    skipped: tuple
    grouping_rules: tuple
    options: IdentifyOptions
    analyses: tuple = ()  # (path, RecordAnalysis, condition name or None per complete engagement)
    points: tuple = ()  # (condition name, tuple of MuPoints) per identified condition

    def to_records(self) -> list:
        return [c.to_record() for c in self.conditions]

    def to_frame(self):
        """One row per identified condition (the keys of :meth:`to_records`; intervals and
        coefficients as text), ``df.attrs["units"]`` the unit of each column
        (slope in s/m, speeds in m/s, temperature in degC)."""
        from judderlab.frame import records_frame

        rows = [{k: (", ".join(f"{x:.6g}" for x in v) if isinstance(v, list) else v) for k, v in rec.items()}
                for rec in self.to_records()]
        return records_frame(rows, None if rows else ["condition"], units=IDENTIFY_UNITS)

    def column(self, name: str):
        """Field ``name`` of every condition as a numpy array (``result.slope``, ``result.mu0``)."""
        from judderlab.frame import column

        return column([c.to_record() for c in self.conditions], name, tuple(IDENTIFY_UNITS) + _OTHER_KEYS)

    def __getattr__(self, name):
        if name.startswith("_") or name not in IDENTIFY_UNITS and name not in _OTHER_KEYS:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        return self.column(name)

    def material(self, name: str):
        """The identified material (:class:`~judderlab.friction.materials.Material`)."""
        from judderlab.friction import LinearFriction, PolynomialFriction
        from judderlab.friction.materials import Condition, Material

        conds = []
        for c in self.conditions:
            u = c.uncertainty
            law = LinearFriction(u.mu0, u.slope) if u.model == "linear" else PolynomialFriction(u.coefficients)
            flags = [k for k in ("cjme_critical", "local_slope_negative") if getattr(u, k)]
            conds.append(Condition(
                c.name, law, temperature=c.temperature, after_cooling=c.after_cooling,
                source=f"judderlab identify: pooled {u.model}_lstsq over {u.n_engagements} engagements",
                note=(f"gradient {u.slope:.5g} s/m, 95 % CI [{u.slope_ci95[0]:.5g}, {u.slope_ci95[1]:.5g}]; "
                      f"R2 {u.r2:.4g}" + (f"; flags: {', '.join(flags)}" if flags else ""))))
        files = ", ".join(Path(f["path"]).name for f in self.files)
        return Material(name=name, conditions=tuple(conds),
                        description=f"Friction material identified from wear-dynamometer records ({files}).",
                        source=f"judderlab identify on {len(self.files)} record(s): {files}")

    def provenance(self) -> dict:
        from judderlab import __version__

        o = self.options
        return _no_nan({
            "tool": f"judderlab {__version__} identify",
            "files": [dict(f) for f in self.files],
            "grouping": ", ".join(sorted(set(self.grouping_rules))),
            "grouping_rule": ("by the recorded condition label; else by start temperature within "
                              f"± {o.band:g} K of {', '.join(f'{t:g}' for t in o.targets)} °C"
                              + (", after-cooling phases from the temperature history" if o.after_cooling else "")
                              + " (judderlab.identify.grouping)"),
            "fit_method": ("pooled ordinary least squares of mu(v) over the slipping samples of all "
                           "engagements of a condition; model " + (
                               f"chosen by the nested F-test at alpha = {o.alpha:g} (linear vs "
                               "2nd-degree polynomial)" if o.model == "auto" else f"imposed: {o.model}")),
            "interval_method": (f"bootstrap over engagements, {o.n_resamples} resamples, seed {o.seed}: "
                                "estimate ± t(0.975, n-1) sqrt(n/(n-1)) sd_boot"),
            "mean_radius": _mean_radius(o),
            "normal_force_nominal": o.normal_force,
            "skipped": list(self.skipped),
            "conditions": {c.name: {**{k: v for k, v in c.to_record().items() if k != "condition"},
                                    "engagements_per_file": list(c.engagements_per_file)}
                           for c in self.conditions},
        })


def _no_nan(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _no_nan(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_no_nan(v) for v in obj]
    return obj


def _mean_radius(o) -> float:
    from judderlab.drivetrain import mean_radius_uniform_wear

    return float(mean_radius_uniform_wear(o.outer_radius, o.inner_radius))


def _condition_name(label: str, file, seen: dict | None = None) -> str:
    """The condition name of a recorded label (letters, digits, ``_.-``; others become ``-``).

    ``seen`` maps the names given so far to their labels: two different labels that become
    one name (``hot a`` and ``hot-a``) would merge two conditions silently and are refused.
    """
    name = re.sub(r"[^A-Za-z0-9_.\-]+", "-", label.strip()).strip("-")
    if not name or not _NAME_OK.fullmatch(name):
        raise InputFileError(f"condition label {label!r} cannot be turned into a condition name (letters A-Z, "
                             "digits, '_', '.', '-'); relabel the engagements", file=file, channel="condition")
    if seen is not None:
        first = seen.setdefault(name, label)
        if first != label:
            raise InputFileError(f"the condition labels {first!r} and {label!r} both become the condition name "
                                 f"{name!r}; two conditions would be merged silently: relabel one", file=file,
                                 channel="condition")
    return name


def identify_records(records, options: IdentifyOptions | None = None, *, progress=None) -> IdentifyResult:
    """Identify mu(v) per condition from one or more records (module docstring).

    Parameters
    ----------
    records : sequence of (path, Record, (Record, dict) or pandas.DataFrame), or one of them
        Each item one wear-dynamometer record:

        * a file path (``str`` or path-like): read by its suffix (.csv, .tdms, .mf4, .mat;
          :func:`judderlab.io.read`) with ``options.channel_map`` and, for CSV,
          ``options.units``;
        * a :class:`judderlab.io.Record`, or the ``(Record, metadata)`` pair
          :func:`judderlab.io.read` returns (named by ``metadata["file"]``): used as it is
          (canonical channels in SI), its time checked as a reader checks a file's (finite,
          strictly increasing);
        * a pandas DataFrame, one row per sample, its columns named like a CSV header:
          canonical names or their aliases (:data:`judderlab.io.DEFAULT_ALIASES`), or
          mapped by ``options.channel_map``; a unit in brackets (``torque [N*m]``), in
          ``df.attrs["units"]`` or ``options.units``, else the one the name states
          (``speed_rpm``), else SI (warned). A named index (``time``) counts as a column;
          a timedelta or datetime time is read in seconds (a datetime's from its first sample).

        In-memory records are named ``records[i]`` (a read pair: its file) in messages and
        in :attr:`IdentifyResult.files` (format ``"Record"``, ``"DataFrame"`` or the pair's,
        the SHA-256 of their channels' values in place of a file's, marked
        ``sha256_of = "channels"``). A missing label (None, NaN) of a DataFrame's
        ``condition`` column is no label, as an empty CSV cell.
    options : IdentifyOptions, optional
    progress : callable, optional  ``progress(done, total)`` over the records read, then the
        conditions bootstrapped (a progress bar).

    Returns
    -------
    IdentifyResult

    Raises
    ------
    ModelError
        no record, or an item that is none of the above (``records[i]: expected ..., got
        ...``); a dict, bytes or array in place of the sequence (``records: ...``); one
        record given twice (the same time, speed and torque samples as an earlier item: its
        engagements would be counted twice, the intervals too narrow).
    InputFileError
        an unreadable record (the file or ``records[i]`` and the channel named).
    IdentificationError
        no condition with at least 2 complete engagements.
    """
    import numpy as np

    from judderlab.identify import analyse_record, select_model
    from judderlab.identify.grouping import (
        condition_metadata,
        engagement_labels,
        group_engagements,
    )
    from judderlab.identify.uncertainty import bootstrap_condition

    from judderlab.io import REQUIRED

    o = IdentifyOptions() if options is None else options
    items = _record_items(records)
    files, skipped, rules, analyses = [], [], [], []
    pooled: dict = {}  # condition -> list of (file index, MuPoints)
    label_of: dict = {}  # condition name -> the recorded label it came from (over all records)
    seen: dict = {}  # SHA-256 of a record's samples -> its index
    for i, item in enumerate(items):
        path, fmt, rec, digest = _load_record(item, i, o)
        # one record given twice (a file and what was read from it, a Record and its pair, a
        # table of some of its channels): the same samples of the channels that make the
        # engagements; they would be counted twice and the intervals come out too narrow
        first = seen.setdefault(_record_sha256(rec, REQUIRED), i)
        if first != i:
            known = files[first]["path"]
            raise ModelError(f"the same samples as records[{first}]"
                             + (f" ({known})" if known != f"records[{first}]" else "")
                             + ": its engagements would be counted twice; give each record once",
                             file=path if isinstance(item, (str, PathLike)) else None, field=f"records[{i}]")
        force = rec.normal_force if rec.normal_force is not None else o.normal_force
        try:
            ana = analyse_record(rec.time, rec.motor_speed, rec.disc_speed, rec.torque, normal_force=force,
                                 outer_radius=o.outer_radius, inner_radius=o.inner_radius, surfaces=o.surfaces,
                                 temperature=rec.temperature)
        except IdentificationError as exc:
            raise IdentificationError(f"{path}: {exc}") from None
        engs = ana.segmentation.engagements
        for inc in ana.segmentation.incomplete:
            skipped.append(f"{path}: engagement at t = {inc.start_time:.2f} s skipped: {inc.reason}")
        if rec.condition is not None:
            grouping = group_engagements(labels=engagement_labels(rec.condition, [e.start for e in engs]))
        elif rec.temperature is not None:
            grouping = group_engagements([s.start_temperature for s in ana.stats], targets=o.targets,
                                         band=o.band, after_cooling=o.after_cooling)
        else:
            raise InputFileError("no condition label and no temperature channel: cannot group the "
                                 "engagements into conditions; found channels "
                                 f"{', '.join(rec.channels)}", file=path)
        rules.append(grouping.rule)
        names = [None] * len(engs)
        for label, members in grouping.groups.items():
            for k in members:
                names[k] = _condition_name(label, path, label_of)
        analyses.append((path, ana, tuple(names)))
        for k, reason in grouping.unassigned:
            skipped.append(f"{path}: engagement at t = {engs[k].start_time:.2f} s not assigned: {reason}")
        for label, members in grouping.groups.items():
            name = _condition_name(label, path)
            for k in members:
                if ana.points[k].v.size < 3:
                    skipped.append(f"{path}: engagement at t = {engs[k].start_time:.2f} s skipped: "
                                   f"{ana.points[k].v.size} slipping samples after the ramp")
                    continue
                pooled.setdefault(name, []).append((i, ana.points[k]))
        entry = {"path": str(path), "format": fmt, "sha256": digest}
        if not isinstance(item, (str, PathLike)):
            # a record in memory (even a read pair, which names its file): the digest is of the
            # samples used, not of a file, and says so; a reader comparing it to the file's would
            # otherwise take an unchanged file for a changed one
            entry["sha256_of"] = "channels"
        files.append({**entry, "n_engagements": len(engs), "n_incomplete": len(ana.segmentation.incomplete),
                      "grouping": grouping.rule})
        if progress is not None:
            progress(i + 1, len(items) + len(pooled))

    conditions = []
    for done, (name, members) in enumerate(pooled.items(), start=len(files) + 1):
        if progress is not None:
            progress(done, len(files) + len(pooled))
        pts = [p for _, p in members]
        if len(pts) < 2:
            skipped.append(f"condition {name}: only {len(pts)} complete engagement(s); needs 2 for the "
                           "bootstrap, not identified")
            continue
        choice = None
        model = o.model
        if model == "auto":
            choice = select_model(np.concatenate([p.v for p in pts]), np.concatenate([p.mu for p in pts]),
                                  alpha=o.alpha)
            model = choice.model
        unc = bootstrap_condition(pts, model=model, n_resamples=o.n_resamples, seed=o.seed)
        per_file = tuple(sum(1 for i, _ in members if i == j) for j in range(len(files)))
        temperature, after = condition_metadata(name)
        conditions.append(IdentifiedCondition(name, unc, choice, per_file, temperature, after))
    if not conditions:
        raise IdentificationError("no condition with at least 2 complete engagements in "
                                  f"{', '.join(f['path'] for f in files)}"
                                  + (f" ({skipped[0]}{' ...' if len(skipped) > 1 else ''})" if skipped else ""))
    kept = {c.name for c in conditions}
    points = tuple((name, tuple(p for _, p in members)) for name, members in pooled.items() if name in kept)
    return IdentifyResult(tuple(conditions), tuple(files), tuple(skipped), tuple(rules), o, tuple(analyses), points)


_EXPECTED = ("a record file path, a judderlab.io.Record, the (Record, metadata) pair of judderlab.io.read "
             "or a pandas DataFrame")


def _is_frame(item) -> bool:
    import sys

    pandas = sys.modules.get("pandas")  # not imported: the item cannot be a DataFrame
    return pandas is not None and isinstance(item, pandas.DataFrame)


def _is_item(item) -> bool:
    from judderlab.io import Record

    return isinstance(item, (str, PathLike, Record)) or _is_frame(item) or _is_pair(item)


def _record_items(records) -> list:
    """``records`` as a list of items, each checked before any is read; one path, Record,
    pair or DataFrame is a list of one."""
    from collections.abc import Mapping

    if _is_item(records):
        return [records]
    # a dict would give its keys, bytes their byte values, an array or Series its rows or
    # numbers: none is a list of records, and each would fail later on a misleading item
    hint = "; pass list(records.values())" if isinstance(records, Mapping) else ""
    if hint or isinstance(records, (bytes, bytearray)) or hasattr(records, "dtype"):
        raise ModelError(f"expected a sequence of records ({_EXPECTED} each), got {_what(records)}{hint}",
                         field="records")
    try:
        items = list(records)
    except TypeError:
        raise ModelError(f"expected a sequence of records ({_EXPECTED} each), got {_what(records)}",
                         field="records") from None
    if not items:
        raise ModelError(f"expected at least one record ({_EXPECTED}), got none", field="records")
    for i, item in enumerate(items):
        if not _is_item(item):
            raise ModelError(f"expected {_EXPECTED}, got {_what(item)}", field=f"records[{i}]")
    return items


def _is_pair(item) -> bool:
    from judderlab.io import Record

    return isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], Record) and isinstance(item[1], dict)


def _what(item) -> str:
    text = repr(item)
    return f"{type(item).__name__} {text if len(text) <= 60 else text[:57] + '...'}"


def _load_record(item, i: int, o: IdentifyOptions):
    """``(name, format, Record, sha256)`` of item ``i`` of :func:`identify_records`'s records."""
    from judderlab.io import Record, format_of, read

    if isinstance(item, (str, PathLike)):
        path = Path(item)
        try:
            fmt = format_of(path)
        except ValueError as exc:
            raise InputFileError(str(exc).split(": ", 1)[-1], file=path) from None
        extra = {"units": o.units} if (fmt == "csv" and o.units) else {}
        rec, _ = read(path, o.channel_map or None, **extra)
        return path, fmt, rec, sha256_of(path)
    if isinstance(item, Record) or _is_pair(item):
        from judderlab.io import REQUIRED

        rec, meta = (item, {}) if isinstance(item, Record) else item
        name = meta.get("file") or f"records[{i}]"
        missing = [c for c in REQUIRED if getattr(rec, c) is None]
        if missing:
            raise InputFileError(f"required channel not in the record (channels: {', '.join(rec.channels)})",
                                 file=name, channel=missing[0])
        from judderlab.io.record import check_time

        # what every reader checks of a file's time: finite, strictly increasing (a Record
        # built by hand is not read, and the segmentation does not check it)
        check_time(rec.time, file=name, native="time")
        return name, meta.get("format") or "Record", rec, _record_sha256(rec)
    if _is_frame(item):
        from judderlab.identify._frame import FrameSource

        rec, _ = FrameSource(item, f"records[{i}]", o.channel_map or None, o.units).read()
        return f"records[{i}]", "DataFrame", rec, _record_sha256(rec)
    raise AssertionError(f"records[{i}]: not an item")  # _record_items checked every item


def _record_sha256(record, channels=None) -> str:
    """SHA-256 of a record's channels, or of ``channels`` of them (names, then values:
    float64 little-endian, labels UTF-8)."""
    import hashlib

    import numpy as np

    h = hashlib.sha256()
    for name in record.channels if channels is None else channels:
        values = getattr(record, name)
        h.update(name.encode() + b"\0")
        if values.dtype.kind == "U":
            h.update("\0".join(values.tolist()).encode("utf-8") + b"\0")
        else:
            h.update(np.ascontiguousarray(values, dtype="<f8").tobytes())
    return h.hexdigest()


def _record_file(item):
    """The file an item of :func:`identify_records` came from (a path, or a read pair's
    ``metadata["file"]``), or None for a record built in memory."""
    if isinstance(item, (str, PathLike)):
        return Path(item)
    if _is_pair(item) and item[1].get("file"):
        return Path(item[1]["file"])
    return None


def report_paths(out: Path, records) -> dict:
    """Where ``judderlab identify`` writes beside MATERIAL.toml: per-engagement CSVs, the mu(v) plot.

    ``records`` as given to :func:`identify_records`; a record built in memory is named
    ``record<i>`` (its position, from 1). Records of one name (compared without case) get
    their position too, so no two records share a CSV."""
    out = Path(out)
    records = _record_items(records)
    single = len(records) == 1
    stems = [f.stem if (f := _record_file(r)) is not None else f"record{k + 1}" for k, r in enumerate(records)]
    # records of the same name from different folders get their position too (day1/run.csv,
    # day2/run.csv); names compared without case (one file on Windows and macOS), and a tag
    # that another record's name already is (a/F8, b/F8 -> F8_2 beside F8_2.csv) lengthened
    folded = [stem.casefold() for stem in stems]
    tags, used = [], set()
    for k, stem in enumerate(stems):
        tag = stem if folded.count(folded[k]) == 1 else f"{stem}_{k + 1}"
        while tag.casefold() in used or (tag != stem and tag.casefold() in folded):
            tag = f"{tag}_{k + 1}"
        used.add(tag.casefold())
        tags.append(tag)
    csvs = [out.with_name(f"{out.stem}_engagements.csv" if single else f"{out.stem}_engagements_{tag}.csv")
            for tag in tags]
    return {"csv": csvs, "plot": out.with_name(f"{out.stem}_mu_v.png")}


def condition_curves(result: IdentifyResult) -> list:
    """The mu(v) points, fitted law and 95 % intervals of every condition, for the plots."""
    from judderlab.identify.plots import ConditionCurve

    by_name = dict(result.points)
    curves = []
    for c in result.conditions:
        u = c.uncertainty
        params = ({"mu0": u.mu0, "gradient": u.slope} if u.model == "linear"
                  else {"coefficients": list(u.coefficients)})
        curves.append(ConditionCurve(c.name, by_name.get(c.name, ()), params, mu0_ci=tuple(u.mu0_ci95),
                                     slope_ci=tuple(u.slope_ci95), r2=u.r2))
    return curves


def write_reports(result: IdentifyResult, out: Path, records, *, overwrite: bool, extra=(), worker=None) -> list:
    """Per-engagement CSV per record and the mu(v) plot per condition (thesis Figs. 54-62).

    ``records`` as given to :func:`identify_records` (:func:`report_paths` names the files;
    a ModelError when their number is not the result's); no output may be one of the record
    files. ``extra``: ``(path, text)`` of more files written with them (``judderlab identify``'s
    material file), checked as the reports are.

    The files are written as one (:func:`judderlab.atomic.write_files_atomic`): every target is
    checked before any is written (FileExistsError for an input record or, without
    ``overwrite``, an existing file; OutputError for a directory, device or FIFO), and a failure
    in any leaves none written and every existing file as it was. Returns the reports' paths
    (the CSVs, then the plot if any condition was fitted), not those of ``extra``. ``worker``
    (a :class:`judderlab._figure.PlotWorker`) draws the plot meanwhile
    (:func:`judderlab.identify.plots.curves_writer`).
    """
    from judderlab.atomic import write_files_atomic
    from judderlab.identify.export import check_report_target, engagements_to_csv_text
    from judderlab.identify.plots import curves_writer

    items = _record_items(records)
    if len(items) != len(result.analyses):
        raise ModelError(f"expected the {len(result.analyses)} record(s) the result was identified from, got "
                         f"{len(items)}", field="records")
    paths = report_paths(out, items)
    records = [f for f in map(_record_file, items) if f is not None]
    files = [(check_report_target(path, records, overwrite), _text_writer(text)) for path, text in extra]
    curves = condition_curves(result)  # the plot first, so that a worker draws it while the CSVs are made
    plot = [curves_writer(curves, paths["plot"], overwrite=overwrite, inputs=records, worker=worker)] if curves else []
    try:
        reports = []
        for (path, ana, names), csv_path in zip(result.analyses, paths["csv"]):
            text = engagements_to_csv_text(ana, conditions=names)
            reports.append((check_report_target(csv_path, records, overwrite), _text_writer(text)))
        reports += plot
        written = write_files_atomic([*files, *reports], overwrite=overwrite)
    except BaseException:  # the worker ended before the plot's temporary folder is removed (it would write it again)
        if worker is not None and plot:
            worker.close()
        raise
    return written[len(files):]


def _text_writer(text: str):
    """``write(tmp)`` writing ``text`` as UTF-8 with the line ends as given."""

    def write(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)

    return write


# --- dyno-synth ----------------------------------------------------------------------------
SYNTH_DEFAULTS = {"torque_noise": 0.02, "speed_resolution": 0.1 * 2.0 * math.pi / 60.0,
                  "normal_force_scatter": 100.0}


def synthesize_material_record(material, conditions=None, n_engagements: int = 10, *, seed: int = 0,
                               sample_rate: float = 50.0, gap: float = 5.0, progress=None):
    """One record of ``n_engagements`` per condition of ``material``, conditions in file order.

    ``progress(done, total)``, if given, is called after each condition (a progress bar).

    Returns
    -------
    record : judderlab.io.Record  with the ``condition`` label channel.
    truths : dict  condition -> SyntheticRecord (with its truth).
    """
    import numpy as np

    from judderlab.dyno import synthesize_engagements
    from judderlab.io import Record

    names = list(conditions) if conditions else material.condition_names
    seeds = np.random.SeedSequence(seed).spawn(len(names))
    parts, truths, t0 = [], {}, 0.0
    for name, ss in zip(names, seeds):
        cond = material.condition(name)
        start = 60.0 if (cond.after_cooling or cond.temperature is None) else float(cond.temperature)
        try:
            rec = synthesize_engagements(cond.law, int(n_engagements), seed=int(ss.generate_state(1)[0]),
                                         sample_rate=sample_rate, start_temperature=start, **SYNTH_DEFAULTS)
        except ModelError as exc:
            raise ModelError(f"condition {name}: {exc.message}", file=material.file, field=exc.field) from None
        truths[name] = rec
        parts.append((t0 + rec.time, rec, name))
        t0 = t0 + rec.time[-1] + gap
        if progress is not None:
            progress(len(parts), len(names))
    cat = lambda attr: np.concatenate([getattr(r, attr) for _, r, _ in parts])  # noqa: E731
    record = Record(time=np.concatenate([t for t, _, _ in parts]), motor_speed=cat("motor_speed"),
                    disc_speed=cat("disc_speed"), torque=cat("torque"), normal_force=cat("normal_force"),
                    temperature=cat("temperature"),
                    condition=np.concatenate([np.full(r.time.size, n) for _, r, n in parts]))
    return record, truths
