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
