"""The tile moves of the generated kernels (:mod:`judderlab.drivetrain._tilecopy`) against numpy.

Each intrinsic is a copy (or a conversion of small integers to float64, exact), so every
comparison is exact (``np.array_equal``, no tolerance): on C-contiguous arrays (the one
``memcpy``/vector-load path), on strided views (column slices, row steps, reversed rows)
and Fortran-ordered arrays (the value-by-value path through the strides), at tiles at the
start, in the middle and at the end of a row and at several buffer offsets. The buffer
and the rows around the tile are filled with a sentinel and checked unchanged: a move
must write its TILE values and nothing else. Wrong argument types are refused when the
caller is compiled (numba's TypingError), not read as other memory.
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError

from judderlab.drivetrain._tilecopy import tile_get, tile_get_mode, tile_get_ok, tile_put
from judderlab.drivetrain._topology_tiles import TILE

SENTINEL = -7.25
ROWS, COLS = 5, 4 * TILE + 3


@njit(cache=False)
def _get(buf, off, rows, r, first):
    tile_get(buf, off, rows, r, first)


@njit(cache=False)
def _put(buf, off, rows, r, first):
    tile_put(buf, off, rows, r, first)


@njit(cache=False)
def _get_mode(buf, off, modes, c, first):
    tile_get_mode(buf, off, modes, c, first)


@njit(cache=False)
def _get_ok(buf, off, status, first):
    tile_get_ok(buf, off, status, first)


def _views(base):
    """``name -> (view of base, how to take the same view of another array)``: the layouts
    numba types as "C", "F" and "A"."""
    takes = {
        "C": lambda a: a,
        "column-slice": lambda a: a[:, 3:],
        "row-step": lambda a: a[::2],
        "reversed": lambda a: a[::-1, ::-1],
        "fortran": np.asfortranarray,
        "fortran-column-slice": lambda a: np.asfortranarray(a)[:, 1:-1],
    }
    return {name: (take(base), take) for name, take in takes.items()}


LAYOUTS = ["C", "column-slice", "row-step", "reversed", "fortran", "fortran-column-slice"]


def _firsts(cols):
    return sorted(f for f in {0, 1, 5, (cols - TILE) // 2, cols - TILE} if f <= cols - TILE)  # whole tiles


def _offsets(size):
    return sorted({0, 3, TILE, size - TILE})


def test_the_views_have_the_layouts_meant():
    from numba import typeof

    views = _views(np.zeros((ROWS, COLS)))
    assert {name: typeof(v).layout for name, (v, _) in views.items()} == {
        "C": "C", "column-slice": "A", "row-step": "A", "reversed": "A", "fortran": "F", "fortran-column-slice": "F"}


@pytest.mark.parametrize("layout", LAYOUTS)
def test_tile_get_copies_a_row_tile_into_the_buffer(layout):
    base = np.random.default_rng(1).standard_normal((ROWS, COLS))
    rows = _views(base)[layout][0]
    size = 3 * TILE + 2
    for r in range(rows.shape[0]):
        for first in _firsts(rows.shape[1]):
            for off in _offsets(size):
                buf = np.full(size, SENTINEL)
                _get(buf, off, rows, r, first)
                expected = np.full(size, SENTINEL)
                expected[off:off + TILE] = rows[r, first:first + TILE]
                assert np.array_equal(buf, expected), (layout, r, first, off)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_tile_put_copies_the_buffer_into_a_row_tile_and_nothing_else(layout):
    size = 3 * TILE + 2
    buf = np.random.default_rng(2).standard_normal(size)
    base = np.full((ROWS, COLS), SENTINEL)
    take = _views(base)[layout][1]
    for r in range(take(base).shape[0]):
        for first in _firsts(take(base).shape[1]):
            for off in _offsets(size):
                got_base, expected_base = base.copy(), base.copy()
                got, expected = take(got_base), take(expected_base)  # views of them (a new array if Fortran)
                _put(buf, off, got, r, first)
                expected[r, first:first + TILE] = buf[off:off + TILE]
                assert np.array_equal(got, expected), (layout, r, first, off)
                assert np.array_equal(got_base, expected_base), (layout, r, first, off)  # outside the view too


@pytest.mark.parametrize("layout", LAYOUTS)
def test_tile_get_mode_converts_a_clutchs_modes_to_floats(layout):
    base = np.random.default_rng(3).integers(-1, 3, size=(ROWS, COLS), dtype=np.int64)  # the modes -1, 0, 1, 2
    modes = _views(base)[layout][0]
    size = 3 * TILE + 2
    for c in range(modes.shape[0]):
        for first in _firsts(modes.shape[1]):
            for off in _offsets(size):
                buf = np.full(size, SENTINEL)
                _get_mode(buf, off, modes, c, first)
                expected = np.full(size, SENTINEL)
                expected[off:off + TILE] = modes[c, first:first + TILE]
                assert np.array_equal(buf, expected), (layout, c, first, off)


@pytest.mark.parametrize("layout", ["C", "step", "reversed", "column-of-2-D"])
def test_tile_get_ok_is_one_where_the_status_is_zero(layout):
    values = np.random.default_rng(4).choice(np.array([0, 0, 1, -1, 2, 2**40, -(2**40)], dtype=np.int64), 5 * TILE)
    status = {"C": values, "step": values[::3], "reversed": values[::-1],
              "column-of-2-D": values.reshape(-1, 4)[:, 1]}[layout]
    assert status.size >= TILE and set(status[:TILE].tolist()) >= {0}  # some zeros among the first tile
    size = 3 * TILE + 2
    for first in _firsts(status.shape[0]):
        for off in _offsets(size):
            buf = np.full(size, SENTINEL)
            _get_ok(buf, off, status, first)
            expected = np.full(size, SENTINEL)
            expected[off:off + TILE] = np.where(status[first:first + TILE] == 0, 1.0, 0.0)
            assert np.array_equal(buf, expected), (layout, first, off)


@pytest.mark.parametrize("call, args", [
    (_get, (np.zeros(TILE, np.float32), 0, np.zeros((2, TILE)), 0, 0)),  # buffer not float64
    (_get, (np.zeros(2 * TILE)[::2], 0, np.zeros((2, TILE)), 0, 0)),  # buffer not contiguous
    (_get, (np.zeros((1, TILE)), 0, np.zeros((2, TILE)), 0, 0)),  # buffer not 1-D
    (_get, (np.zeros(TILE), 0, np.zeros((2, TILE), np.float32), 0, 0)),  # rows not float64
    (_get, (np.zeros(TILE), 0, np.zeros(TILE), 0, 0)),  # rows not 2-D
    (_put, (np.zeros(TILE), 0, np.zeros((2, TILE), np.int64), 0, 0)),
    (_put, (np.zeros(TILE), 0, np.zeros((2, 2, TILE)), 0, 0)),
    (_get_mode, (np.zeros(TILE), 0, np.zeros((2, TILE), np.int32), 0, 0)),  # modes not int64
    (_get_mode, (np.zeros(TILE), 0, np.zeros((2, TILE)), 0, 0)),  # modes float
    (_get_mode, (np.zeros(TILE), 0, np.zeros(TILE, np.int64), 0, 0)),  # modes not 2-D
    (_get_mode, (np.zeros(TILE, np.float32), 0, np.zeros((2, TILE), np.int64), 0, 0)),
    (_get_ok, (np.zeros(TILE), 0, np.zeros((2, TILE), np.int64), 0)),  # status not 1-D
    (_get_ok, (np.zeros(TILE), 0, np.zeros(TILE, np.int32), 0)),  # status not int64
], ids=["get-buf-f32", "get-buf-strided", "get-buf-2D", "get-rows-f32", "get-rows-1D", "put-rows-int",
        "put-rows-3D", "mode-int32", "mode-float", "mode-1D", "mode-buf-f32", "ok-2D", "ok-int32"])
def test_a_wrong_dtype_or_ndim_is_refused_when_compiled(call, args):
    with pytest.raises(TypingError, match=r"(tile_get|tile_put)\w*: the \w+ must be a"):
        call(*args)
