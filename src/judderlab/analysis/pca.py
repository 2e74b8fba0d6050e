"""Principal-component analysis of R values per material, condition and source (Fig. 64).

The thesis compares the judder bench with the simulation by a PCA (thesis §6.4, Fig. 64:
factor 1 explains 74.83 %, and bench and simulation group per material). Here an
*observation* is one (material, source) pair - e.g. ("F8", "bench") from a user's CSV of
measurements, ("F8", "simulation") from the virtual bench - and a *variable* is one
condition (60C, 150C, after-cooling-250C, ...) whose value is the R factor [N m s/rad].
Variables are standardised (zero mean, unit variance over the observations) and

    Z = U S V^T,  scores = U S,  loadings = V,  explained_k = S_k^2 / sum S^2      (1)

Conditions missing for any observation are left out (named in the result); at least two
observations and two conditions must remain.

CSV input (:func:`read_r_values_csv`): columns ``material``, ``condition``, ``R_Nms``
and optionally ``source`` (default: the file stem); ``#`` lines are comments. Repeated
(material, condition, source) rows are averaged.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from judderlab.errors import InputFileError, ModelError

__all__ = ["PCAResult", "RValue", "pca_r_values", "read_r_values_csv", "virtual_bench_r_values"]


@dataclass(frozen=True)
class RValue:
    """One R value: material, condition, source labels and R [N m s/rad]."""

    material: str
    condition: str
    source: str
    R: float


def read_r_values_csv(path, *, source: str | None = None) -> list[RValue]:
    """R values from a CSV of bench measurements (module docstring for the columns)."""
    path = Path(path)
    try:
        from judderlab.inputfile import read_input_bytes

        text = read_input_bytes(path, "R-value CSV", kind="json").decode("utf-8-sig")
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror}", file=path) from None
    except UnicodeDecodeError as exc:
        raise InputFileError(f"not a UTF-8 text file ({exc.reason} at byte {exc.start}); "
                             "expected a CSV of R values", file=path) from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.DictReader(lines)
    header = [h.strip() for h in (reader.fieldnames or [])]
    for col in ("material", "condition", "R_Nms"):
        if col not in header:
            raise InputFileError(f"column not found (columns: {', '.join(header) or 'none'})", file=path,
                                 channel=col)
    out = []
    for k, row in enumerate(reader, start=2):
        row = {(key or "").strip(): (val or "").strip() for key, val in row.items()}
        try:
            r = float(row["R_Nms"])
        except ValueError:
            raise InputFileError(f"row {k}: expected a number in N m s/rad, got {row['R_Nms']!r}", file=path,
                                 channel="R_Nms") from None
        if not math.isfinite(r):
            raise InputFileError(f"row {k}: R must be finite, got {row['R_Nms']!r}", file=path, channel="R_Nms")
        src = row.get("source") or source or path.stem
        out.append(RValue(row["material"], row["condition"], src, r))
    if not out:
        raise InputFileError("no data rows", file=path)
    return out


def virtual_bench_r_values(materials=None, *, conditions=None, source: str = "simulation") -> list[RValue]:
    """R values of the virtual bench (:func:`judderlab.bench.run.run_bench`) at 500 rpm.

    materials : list of Material, default the shipped thesis materials F6, F8, F9.
    Cases whose R could not be measured (NaN) are left out.
    """
    from judderlab.bench.run import cases_from_materials, run_bench
    from judderlab.friction.materials import shipped_materials

    mats = shipped_materials() if materials is None else list(materials)
    result = run_bench(cases_from_materials(mats, conditions=conditions), traces=False)
    return [RValue(c.material, c.condition, source, float(c.R)) for c in result.cases if math.isfinite(c.R)]


@dataclass
class PCAResult:
    """Eq. (1). observations: (material, source) labels; variables: conditions.

    scores (n_obs, k), loadings (n_var, k), explained_variance_ratio (k,), data (n_obs,
    n_var) the R values [N m s/rad] before standardisation, dropped: conditions left out.
    """

    observations: list
    variables: list
    data: np.ndarray
    scores: np.ndarray
    loadings: np.ndarray
    explained_variance_ratio: np.ndarray
    dropped: list = field(default_factory=list)

    def to_frame(self):
        import pandas as pd

        cols = {f"PC{k + 1}": self.scores[:, k] for k in range(self.scores.shape[1])}
        return pd.DataFrame({"material": [m for m, _ in self.observations],
                             "source": [s for _, s in self.observations], **cols})

    def summary(self) -> dict:
        return {"observations": [f"{m} ({s})" for m, s in self.observations], "variables": self.variables,
                "explained_variance_ratio": self.explained_variance_ratio.tolist(), "dropped": self.dropped}

    def record(self, inputs=()) -> dict:
        """The ``pca.json`` record: version, :meth:`summary`, scores and loadings on PC1-PC2,
        the input files."""
        from judderlab import __version__

        return {"judderlab": __version__, **self.summary(),
                "scores": {f"{m} ({src})": [float(x) for x in row[:2]]
                           for (m, src), row in zip(self.observations, self.scores)},
                "loadings": {v: [float(x) for x in row[:2]] for v, row in zip(self.variables, self.loadings)},
                "inputs": [str(p) for p in inputs]}

    def write(self, out, *, record: dict | None = None, inputs=(), overwrite: bool = False, worker=None) -> list:
        """Write the folder of ``judderlab pca --out DIR`` (``pca.json`` = ``record``, default
        :meth:`record`; ``scores.csv``; the biplot ``pca.png``), built beside ``out`` and
        committed whole; ``inputs`` must not lie inside it. Returns the paths written.

        ``worker`` (a :class:`judderlab._figure.PlotWorker`, started before the R values
        were computed) draws the biplot while the tables are written; without it it is
        drawn here. On any failure the worker is ended before the error leaves."""
        import json
        from pathlib import Path

        from judderlab._figure import PlotJob, drawing
        from judderlab.atomic import output_directory, write_text_atomic

        out = Path(out)
        record = self.record(inputs) if record is None else record
        with output_directory(out, overwrite=overwrite, inputs=inputs, field="out") as stage:
            with drawing([PlotJob(pca_figure, (self,), stage / "pca.png")], worker) as plotter:
                written = [write_text_atomic(stage / "pca.json", json.dumps(record, indent=2) + "\n", field="out")]
                k = min(2, self.scores.shape[1])
                rows = ["material,source," + ",".join(f"PC{i + 1}" for i in range(k))]
                rows += [f"{m},{src}," + ",".join(repr(float(x)) for x in row[:k])
                         for (m, src), row in zip(self.observations, self.scores)]
                written.append(write_text_atomic(stage / "scores.csv", "\n".join(rows) + "\n", field="out"))
                written += plotter.finish()
            written = [out / Path(p).relative_to(stage) for p in written]
        return written

    def plot(self, ax=None):
        """Biplot of PC1 x PC2: observations as points (marker per source, colour per
        material), the conditions' loadings as arrows."""
        import matplotlib

        if ax is None:  # a pyplot figure, shown by plt.show() or a notebook (pca_figure: one without)
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=PCA_FIGSIZE)
        mats = sorted({m for m, _ in self.observations})
        srcs = sorted({s for _, s in self.observations})
        markers = "osD^v<>P*X"
        colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
        pc2 = self.scores[:, 1] if self.scores.shape[1] > 1 else np.zeros(len(self.observations))
        for i, (m, s) in enumerate(self.observations):
            ax.scatter(self.scores[i, 0], pc2[i], marker=markers[srcs.index(s) % len(markers)],
                       color=colours[mats.index(m) % len(colours)], s=50)
            ax.annotate(f"{m} ({s})", (self.scores[i, 0], pc2[i]), fontsize=8, xytext=(4, 4),
                        textcoords="offset points")
        scale = float(np.max(np.abs(self.scores[:, :2]))) if self.scores.size else 1.0
        for j, v in enumerate(self.variables):
            lx = self.loadings[j, 0] * scale
            ly = (self.loadings[j, 1] if self.loadings.shape[1] > 1 else 0.0) * scale
            ax.annotate("", (lx, ly), (0, 0), arrowprops={"arrowstyle": "->", "color": "0.4"})
            ax.text(lx, ly, v, fontsize=8, color="0.3")
        ev = self.explained_variance_ratio
        ax.set_xlabel(f"PC1 ({100 * ev[0]:.1f} %)")
        ax.set_ylabel(f"PC2 ({100 * ev[1]:.1f} %)" if ev.size > 1 else "PC2")
        ax.axhline(0, color="0.8", lw=0.8)
        ax.axvline(0, color="0.8", lw=0.8)
        ax.set_title("PCA of R values per material and source (thesis Fig. 64)")
        return ax


#: Size of the biplot [in].
PCA_FIGSIZE = (6.5, 5.5)


def pca_figure(result: PCAResult):
    """The figure :meth:`PCAResult.write` saves: :meth:`PCAResult.plot` on a figure of its
    own (Agg canvas, no pyplot), ``tight_layout`` as before (the same pixels)."""
    from judderlab._figure import new_figure

    fig = new_figure(figsize=PCA_FIGSIZE)
    result.plot(ax=fig.add_subplot())
    fig.tight_layout()
    return fig


def pca_r_values(values) -> PCAResult:
    """Eq. (1) over R values from any number of sources.

    values : iterable of RValue (e.g. ``read_r_values_csv(...) + virtual_bench_r_values()``).
    """
    groups: dict = {}
    for v in values:
        groups.setdefault(((v.material, v.source), v.condition), []).append(v.R)
    obs = sorted({k[0] for k in groups})
    conds = sorted({k[1] for k in groups})
    keep = [c for c in conds if all((o, c) in groups for o in obs)]
    dropped = [c for c in conds if c not in keep]
    if len(obs) < 2 or len(keep) < 2:
        raise ModelError(f"a PCA needs >= 2 (material, source) observations and >= 2 conditions present in all; "
                         f"got {len(obs)} observations and {len(keep)} common conditions (dropped: {dropped})",
                         field="values")
    X = np.array([[float(np.mean(groups[(o, c)])) for c in keep] for o in obs])
    sd = X.std(axis=0, ddof=1)
    sd[sd == 0] = 1.0  # a constant condition carries no information; keep it at zero
    Z = (X - X.mean(axis=0)) / sd
    U, S, Vt = np.linalg.svd(Z, full_matrices=False)
    # sign convention: the largest loading of each component is positive
    signs = np.sign(Vt[np.arange(Vt.shape[0]), np.argmax(np.abs(Vt), axis=1)])
    signs[signs == 0] = 1.0
    U, Vt = U * signs, Vt * signs[:, None]
    var = S**2
    ratio = var / var.sum() if var.sum() > 0 else np.zeros_like(var)
    return PCAResult(observations=list(obs), variables=keep, data=X, scores=U * S, loadings=Vt.T,
                     explained_variance_ratio=ratio, dropped=dropped)
