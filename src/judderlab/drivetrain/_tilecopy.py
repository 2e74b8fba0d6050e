"""A tile's row copied in one move (numba intrinsics of the generated kernels).

The generated step across the members (:mod:`judderlab.drivetrain._topology_tiles`)
copies a tile of :data:`~judderlab.drivetrain._topology_tiles.TILE` members' values of
each row of the kernel's (rows, B) arrays into its buffer X and the results back from Y.
Written as a loop over the tile's members, each such copy is compiled to one scalar load
and store per value: the compiler cannot tell that X and the row do not overlap, so it
neither vectorises the loop nor merges the unrolled moves. A row's tile is contiguous in
both arrays, so it is one ``memcpy`` of a constant size, which the compiler expands into
a few vector moves (about 2.6 times faster on this machine's AVX2 registers).

:func:`tile_get` and :func:`tile_put` do that for float64 rows (the kernel's arrays are
C-contiguous; rows of another layout, a strided view, are copied value by value through
their strides). The caller keeps the tile in bounds: a whole tile, ``first + TILE <= B``.
:func:`tile_get_mode` and :func:`tile_get_ok` fill a row of X with a clutch's modes as
floats and with the members' running indicator (1.0 where the status is 0), from the
kernel's int64 arrays, as vector loads, compares and conversions (a loop would convert
one value at a time for the same reason).
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.core.errors import TypingError
from llvmlite import ir
from numba.extending import intrinsic

from judderlab.drivetrain._topology_tiles import TILE

__all__ = ["tile_get", "tile_get_mode", "tile_get_ok", "tile_put"]

# A digest of this module's source is written into every generated kernel's text that uses
# these copies (judderlab.drivetrain._topology), so that a change here gives the kernels new
# names, and so new disk caches, rather than stale ones.


def _check(name, buf, rows):
    if not (isinstance(buf, types.Array) and buf.ndim == 1 and buf.layout == "C" and buf.dtype == types.float64):
        raise TypingError(f"{name}: the buffer must be a C-contiguous 1-D float64 array, not {buf}")
    if not (isinstance(rows, types.Array) and rows.ndim == 2 and rows.dtype == types.float64):
        raise TypingError(f"{name}: the rows must be a 2-D float64 array, not {rows}")


def _copy(context, builder, sig, args, into_buffer: bool):
    """The move of :func:`tile_get` (``into_buffer``) or :func:`tile_put`: one memcpy of
    TILE values for C-contiguous rows, else value by value through the strides."""
    buf_v, off, rows_v, r, first = args
    bty, oty, aty, rty, fty = sig.args
    buf = context.make_array(bty)(context, builder, value=buf_v)
    rows = context.make_array(aty)(context, builder, value=rows_v)
    off = context.cast(builder, off, oty, types.intp)
    r = context.cast(builder, r, rty, types.intp)
    first = context.cast(builder, first, fty, types.intp)
    intp = context.get_value_type(types.intp)
    bptr = builder.gep(buf.data, [off])
    shape = cgutils.unpack_tuple(builder, rows.shape, 2)
    if aty.layout == "C":
        rptr = builder.gep(rows.data, [builder.add(builder.mul(r, shape[1]), first)])
        dst, src = (bptr, rptr) if into_buffer else (rptr, bptr)
        cgutils.raw_memcpy(builder, dst, src, intp(TILE), 8)
        return context.get_dummy_value()
    strides = cgutils.unpack_tuple(builder, rows.strides, 2)
    with cgutils.for_range(builder, intp(TILE)) as loop:
        col = builder.add(first, loop.index)
        rptr = cgutils.get_item_pointer2(context, builder, rows.data, shape, strides, aty.layout, [r, col])
        eptr = builder.gep(bptr, [loop.index])
        if into_buffer:
            builder.store(builder.load(rptr), eptr)
        else:
            builder.store(builder.load(eptr), rptr)
    return context.get_dummy_value()


@intrinsic
def tile_get(typingctx, buf, off, rows, r, first):
    """``buf[off:off + TILE] = rows[r, first:first + TILE]`` as one move."""
    _check("tile_get", buf, rows)

    def codegen(context, builder, sig, args):
        return _copy(context, builder, sig, args, True)

    return types.void(buf, off, rows, r, first), codegen


@intrinsic
def tile_put(typingctx, buf, off, rows, r, first):
    """``rows[r, first:first + TILE] = buf[off:off + TILE]`` as one move."""
    _check("tile_put", buf, rows)

    def codegen(context, builder, sig, args):
        return _copy(context, builder, sig, args, False)

    return types.void(buf, off, rows, r, first), codegen


def _int_row(context, builder, aty, ary_v, r, rty, first, fty):
    """The TILE int64 values of ``rows[r, first:first + TILE]`` (r None: ``rows[first:...]``
    of a 1-D array) as one LLVM vector: a vector load for C-contiguous arrays, else
    gathered value by value through the strides."""
    ary = context.make_array(aty)(context, builder, value=ary_v)
    first = context.cast(builder, first, fty, types.intp)
    shape = cgutils.unpack_tuple(builder, ary.shape, aty.ndim)
    idx = [first] if r is None else [context.cast(builder, r, rty, types.intp), first]
    vty = ir.VectorType(ir.IntType(64), TILE)
    if aty.layout == "C":
        ptr = cgutils.get_item_pointer2(context, builder, ary.data, shape, None, "C", idx)
        vec = builder.load(builder.bitcast(ptr, vty.as_pointer()), align=8)
        return vec
    strides = cgutils.unpack_tuple(builder, ary.strides, aty.ndim)
    vec = ir.Constant(vty, None)
    for l in range(TILE):
        at = idx[:-1] + [builder.add(idx[-1], ir.Constant(idx[-1].type, l))]
        ptr = cgutils.get_item_pointer2(context, builder, ary.data, shape, strides, aty.layout, at)
        vec = builder.insert_element(vec, builder.load(ptr), ir.Constant(ir.IntType(32), l))
    return vec


def _store_row(context, builder, bty, buf_v, off, oty, vec):
    buf = context.make_array(bty)(context, builder, value=buf_v)
    off = context.cast(builder, off, oty, types.intp)
    ptr = builder.gep(buf.data, [off])
    builder.store(vec, builder.bitcast(ptr, vec.type.as_pointer()), align=8)


def _check_int(name, buf, ints, ndim):
    if not (isinstance(buf, types.Array) and buf.ndim == 1 and buf.layout == "C" and buf.dtype == types.float64):
        raise TypingError(f"{name}: the buffer must be a C-contiguous 1-D float64 array, not {buf}")
    if not (isinstance(ints, types.Array) and ints.ndim == ndim and ints.dtype == types.int64):
        raise TypingError(f"{name}: the values must be a {ndim}-D int64 array, not {ints}")


@intrinsic
def tile_get_mode(typingctx, buf, off, modes, c, first):
    """``buf[off + l] = float(modes[c, first + l])`` for the TILE members l (the modes are
    -1, 0, 1, 2: converted through int32, exactly)."""
    _check_int("tile_get_mode", buf, modes, 2)

    def codegen(context, builder, sig, args):
        bty, oty, aty, cty, fty = sig.args
        vec = _int_row(context, builder, aty, args[2], args[3], cty, args[4], fty)
        small = builder.trunc(vec, ir.VectorType(ir.IntType(32), TILE))
        _store_row(context, builder, bty, args[0], args[1], oty,
                   builder.sitofp(small, ir.VectorType(ir.DoubleType(), TILE)))
        return context.get_dummy_value()

    return types.void(buf, off, modes, c, first), codegen


@intrinsic
def tile_get_ok(typingctx, buf, off, status, first):
    """``buf[off + l] = 1.0 if status[first + l] == 0 else 0.0`` for the TILE members l."""
    _check_int("tile_get_ok", buf, status, 1)

    def codegen(context, builder, sig, args):
        bty, oty, aty, fty = sig.args
        vec = _int_row(context, builder, aty, args[2], None, None, args[3], fty)
        zero = ir.Constant(vec.type, [0] * TILE)
        ok = builder.icmp_signed("==", vec, zero)
        dty = ir.VectorType(ir.DoubleType(), TILE)
        val = builder.select(ok, ir.Constant(dty, [1.0] * TILE), ir.Constant(dty, [0.0] * TILE))
        _store_row(context, builder, bty, args[0], args[1], oty, val)
        return context.get_dummy_value()

    return types.void(buf, off, status, first), codegen
