"""The rows of a time series' CSV file: each value as ``repr`` gives it, column by column.

The CSV files of judderlab's time series (:meth:`judderlab.drivetrain.SimulationResult.to_csv_text`,
the launch's series, the bench's engagement traces) hold every number as the shortest text
that reads back to the same float (``repr``). :func:`repr_rows` makes those rows from the
columns: one ``repr`` per value over each column's Python floats and one join per row,
the text of the row-by-row ``",".join(repr(float(x)) for x in row)`` it replaces, without
the Python per value (a 5 s launch at 1 ms, 15 columns: 0.03 s rather than 0.1 s).
"""

from __future__ import annotations

import numpy as np

__all__ = ["repr_rows"]


def repr_rows(columns) -> list[str]:
    """The comma-separated rows of ``columns`` (equal-length 1-D arrays; integers and flags
    are written as floats, ``2.0``), each value by ``repr``."""
    texts = [list(map(repr, np.asarray(c, dtype=float).ravel().tolist())) for c in columns]
    return list(map(",".join, zip(*texts)))
