"""engagements.csv's cells, written column by column (EngagementCsvWriter.write), are the
cells of the row-by-row rule they replace: the stage by name, flags 1/0, numbers by repr
(the shortest text reading back to the same float), empty where not finite, labels as they
are - compared on a block with every kind of value, and read back."""

import csv
import io
import math

import numpy as np

from judderlab.programme.result import ENGAGEMENT_KEYS, EngagementCsvWriter


def _row_by_row(columns, stage_names):
    """The rule as it was written before, one cell at a time."""
    rows = []
    for row in zip(*(np.asarray(columns[c]).tolist() for c in ENGAGEMENT_KEYS)):
        out = []
        for c, v in zip(ENGAGEMENT_KEYS, row):
            if c == "stage":
                out.append(stage_names[v])
            elif isinstance(v, bool):
                out.append(int(v))
            elif isinstance(v, float):
                out.append(repr(v) if math.isfinite(v) else "")
            else:
                out.append(v)
        rows.append(out)
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    return buf.getvalue()


def test_cells_column_by_column_are_the_row_by_row_ones():
    rng = np.random.default_rng(7)
    n = 257
    stages = ["run-in 60C", "fade, 250C", 'quoted "x"']
    floats = rng.normal(size=n) * 10.0 ** rng.integers(-20, 20, size=n)
    floats[[3, 50, 200]] = [np.nan, np.inf, -np.inf]
    cols = {}
    for c in ENGAGEMENT_KEYS:
        cols[c] = floats.copy()
        rng.shuffle(floats)
    cols["stage"] = rng.integers(0, 3, size=n)
    cols["verdict"] = rng.integers(-1, 2, size=n)
    cols["level"] = rng.integers(0, 11, size=n)
    for c in ("after_cooling", "clamped", "converged"):
        cols[c] = rng.random(n) < 0.5
    labels = np.array(["60C", "60C..150C", "after-cooling-250C", None, "a,b"], dtype=object)
    cols["condition"] = labels[rng.integers(0, 5, size=n)]
    buf = io.StringIO()
    EngagementCsvWriter(buf, stages).write(cols)
    text = buf.getvalue()
    header, body = text.split("\n", 1)
    assert header == ",".join(ENGAGEMENT_KEYS)
    assert body == _row_by_row(cols, stages)
    back = list(csv.reader(io.StringIO(body)))
    k = ENGAGEMENT_KEYS.index("R_Nms")  # every number reads back to the same float
    read = np.array([float(r[k]) if r[k] else np.nan for r in back])
    np.testing.assert_array_equal(read, np.where(np.isfinite(cols["R_Nms"]), cols["R_Nms"], np.nan))
    assert [r[ENGAGEMENT_KEYS.index("stage")] for r in back] == [stages[i] for i in cols["stage"].tolist()]
