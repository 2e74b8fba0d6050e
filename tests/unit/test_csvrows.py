"""_csvrows.repr_rows: the time series' CSV rows column by column are the row-by-row text
they replace (every value by repr of its float), on floats of every size, non-finite
values, integers and flags, and they read back to the same floats."""

import numpy as np

from judderlab._csvrows import repr_rows


def test_rows_are_the_row_by_row_text():
    rng = np.random.default_rng(11)
    n = 500
    cols = [np.arange(n) * 1e-3, rng.normal(size=n) * 10.0 ** rng.integers(-300, 300, size=n),
            rng.integers(-5, 5, size=n), rng.random(n) < 0.3, np.full(n, -0.0)]
    cols[1][[0, 7, 9]] = [np.nan, np.inf, -np.inf]
    data = np.column_stack(cols)
    assert repr_rows(cols) == [",".join(repr(float(x)) for x in row) for row in data]
    back = np.array([[float(x) for x in line.split(",")] for line in repr_rows(cols)])
    np.testing.assert_array_equal(back, data.astype(float))
    assert repr_rows([np.zeros(0), np.zeros(0)]) == []


def test_cells_are_the_value_by_value_rule():
    """cells(column) of a float column with non-finite values, flags, integers and an object
    column of labels, None and numbers: the row-by-row rule (flag 1/0, float by repr or empty
    if not finite, anything else as it is)."""
    import math

    from judderlab._csvrows import cells

    def rule(v):
        if isinstance(v, bool):
            return int(v)
        if isinstance(v, float):
            return repr(v) if math.isfinite(v) else ""
        return v

    rng = np.random.default_rng(5)
    floats = rng.normal(size=50) * 10.0 ** rng.integers(-30, 30, size=50)
    floats[[1, 2, 3]] = [np.nan, np.inf, -np.inf]
    objects = np.array(["60C", None, 1.5, float("nan"), True, 3, "a,b"], dtype=object)
    for column in (floats, rng.random(20) < 0.5, rng.integers(-9, 9, size=20), objects):
        assert cells(column) == [rule(v) for v in column.tolist()]
