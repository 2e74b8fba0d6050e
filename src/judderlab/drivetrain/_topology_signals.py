"""The signals' functions of a generated kernel (:mod:`judderlab.drivetrain._topology`).

``_jlt_uniform`` (which table ops have the same breakpoints for every member) and
``_jlt_signals`` (every non-constant signal at a time, for members b0 <= b < b1: each
signal's ops written out with literal parameter offsets, a table's segment by bisection,
once for all members where they share its breakpoints). A mixin of the generator
``_topology._Gen``: its methods read the topology (``self.t``) and write through the
emitter ``e`` (``_topology._Src``: ``e(indent, line)``).
"""

from __future__ import annotations

__all__ = ["SignalsSource"]

# signal op codes (must match _kernel.py and signals.py)
_OP_CONST, _OP_STEP, _OP_RAMP, _OP_SINE, _OP_TABLE, _OP_ADD, _OP_MUL = 0, 1, 2, 3, 4, 5, 6


class SignalsSource:
    """The generator's signal functions (see the module docstring)."""

    def signal_ops(self) -> list:
        """(signal, its ops as (code, parameter offset)) of every signal, in order."""
        return [(sidx, self.t.sig_ops[first:first + n_ops]) for sidx, (first, n_ops) in enumerate(self.t.sig_bounds)]

    def constants(self) -> dict:
        """{signal: its parameter offset} of every constant signal (one constant op: its row
        holds par[p, b] at every time, its slope 0; the signal functions skip it)."""
        return {sidx: ops[0][1] for sidx, ops in self.signal_ops() if len(ops) == 1 and ops[0][0] == _OP_CONST}

    def tables(self) -> list:
        """(signal, parameter offset) of every table op of the non-constant signals, in order."""
        const = self.constants()
        return [(sidx, p) for sidx, ops in self.signal_ops() if sidx not in const
                for code, p in ops if code == _OP_TABLE]

    def uniform_function(self, e):
        """``_jlt_uniform``: per table op, whether every member has the same breakpoints (the
        count and the times; the values may differ), so that :func:`_jlt_signals` finds the
        segment once per call rather than once per member."""
        tabs = self.tables()
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, "def _jlt_uniform(par, nb):")
        e(1, '"""1 where a table op\'s breakpoints are the same for every member (see _topology)."""')
        e(1, f"tu = np.zeros({max(len(tabs), 1)}, dtype=np.int64)")
        for j, (_, p) in enumerate(tabs):
            e(1, "if nb > 0:")
            e(2, f"tu[{j}] = 1")
            e(2, "for b in range(nb):")
            e(3, f"if par[{p}, b] != par[{p}, 0]:")
            e(4, f"tu[{j}] = 0")
            e(2, f"if tu[{j}] == 1:")
            e(3, f"for i in range(int(par[{p}, 0])):")
            e(4, "for b in range(nb):")
            e(5, f"if par[{p + 1} + i, b] != par[{p + 1} + i, 0]:")
            e(6, f"tu[{j}] = 0")
        e(1, "return tu")
        e(0, "")
        e(0, "")

    def signals_function(self, e):
        """``_jlt_signals``: :func:`_jl_signals` (everything=False) for this signal program:
        each non-constant signal's ops written out with literal parameter offsets, a
        composite's stack in locals; a table's segment found by bisection (the breakpoints
        are strictly increasing and ``_jl_on`` is monotonic in them, so it is the segment
        the generic linear scan finds), once for all members where their breakpoints are
        the same (``tu``, :func:`_jlt_uniform`), the same arithmetic."""
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, "def _jlt_signals(t, par, val, der, left, tu, b0, b1):")
        e(1, '"""_jl_signals(t, ..., everything=False) of this signal program, members b0 <= b < b1."""')
        body = False
        tabs = self.tables()
        const = self.constants()
        for sidx, ops in self.signal_ops():
            if sidx in const:
                continue
            body = True
            for j, (s_, p) in enumerate(tabs):
                if s_ == sidx:
                    self.table_case(e, 1, j, p)
            ind = 1
            if len(ops) == 1 and ops[0][0] == _OP_TABLE:  # a table alone, its case known: no branch per member
                self.uniform_table(e, 1, sidx, tabs.index((sidx, ops[0][1])), ops[0][1])
                e(1, "else:")
                ind = 2
            e(ind, f"for b in range(b0, b1):  # signal {sidx}")
            sp = 0
            for code, p in ops:
                v, d = f"v{sp}", f"d{sp}"
                if code == _OP_ADD:
                    e(ind + 1, f"v{sp - 2} += v{sp - 1}")
                    e(ind + 1, f"d{sp - 2} += d{sp - 1}")
                    sp -= 1
                    continue
                if code == _OP_MUL:
                    e(ind + 1, f"d{sp - 2} = d{sp - 2} * v{sp - 1} + v{sp - 2} * d{sp - 1}")
                    e(ind + 1, f"v{sp - 2} *= v{sp - 1}")
                    sp -= 1
                    continue
                self.primitive(e, ind + 1, code, p, v, d, tabs.index((sidx, p)) if code == _OP_TABLE else -1)
                sp += 1
            e(ind + 1, f"val[{sidx}, b] = v0")
            e(ind + 1, f"der[{sidx}, b] = d0")
        if not body:
            e(1, "return")
        e(0, "")
        e(0, "")

    @staticmethod
    def table_case(e, ind: int, j: int, p: int):
        """Table op j's case at t for every member when their breakpoints are the same (tu[j]):
        tc{j} 0 before the first point (or a single point), 1 past the last, 2 inside
        segment tk{j} (the per-member test of :meth:`primitive`, made on member b0); -1
        when they differ."""
        e(ind, f"tc{j} = -1")
        e(ind, f"tk{j} = 0")
        e(ind, f"if tu[{j}] == 1 and b1 > b0:")
        e(ind + 1, f"n = int(par[{p}, b0])")
        e(ind + 1, f"if n == 1 or not _jl_on(t, par[{p + 1}, b0], left):")
        e(ind + 2, f"tc{j} = 0")
        e(ind + 1, f"elif _jl_on(t, par[{p + 1} + n - 1, b0], left):")
        e(ind + 2, f"tc{j} = 1")
        e(ind + 1, "else:")
        e(ind + 2, f"tc{j} = 2")
        SignalsSource.bisection(e, ind + 2, f"tk{j}", str(p + 1), "b0")

    @staticmethod
    def bisection(e, ind: int, k: str, x0: str, member: str):
        """The segment of a table with ``n`` breakpoints from row ``x0`` of member ``member``
        that holds t: ``k`` (on at x_k, from k = 0) raised by bisection while the point past
        it is on (the breakpoints strictly increase and ``_jl_on`` is monotonic in them)."""
        e(ind, "hi = n - 1")
        e(ind, f"while hi - {k} > 1:")
        e(ind + 1, f"mid = ({k} + hi) // 2")
        e(ind + 1, f"if _jl_on(t, par[{x0} + mid, {member}], left):")
        e(ind + 2, f"{k} = mid")
        e(ind + 1, "else:")
        e(ind + 2, "hi = mid")

    @staticmethod
    def uniform_table(e, ind: int, sidx: int, j: int, p: int):
        """Signal ``sidx``, table op j alone, where its case is the same for every member
        (:meth:`table_case`): a loop with no branch, which the compiler vectorises. The
        arithmetic of :meth:`primitive`'s table to the bit: the segment's breakpoints, the
        same for every member, are read once, the slope still divided member by member."""
        e(ind, f"if tc{j} == 2:")
        e(ind + 1, f"ya = {p + 1} + int(par[{p}, b0]) + tk{j}")
        e(ind + 1, f"xa = par[{p + 1} + tk{j}, b0]")
        e(ind + 1, f"dx = par[{p + 1} + tk{j} + 1, b0] - xa")
        e(ind + 1, "ta = t - xa")
        e(ind + 1, f"for b in range(b0, b1):  # signal {sidx}, inside segment tk{j}")
        e(ind + 2, "slope = (par[ya + 1, b] - par[ya, b]) / dx")
        e(ind + 2, f"val[{sidx}, b] = par[ya, b] + slope * ta")
        e(ind + 2, f"der[{sidx}, b] = slope")
        e(ind, f"elif tc{j} >= 0:")
        e(ind + 1, f"ya = {p + 1} + int(par[{p}, b0]) + (0 if tc{j} == 0 else int(par[{p}, b0]) - 1)")
        e(ind + 1, f"for b in range(b0, b1):  # signal {sidx}, before the first point or past the last")
        e(ind + 2, f"val[{sidx}, b] = par[ya, b]")
        e(ind + 2, f"der[{sidx}, b] = 0.0")

    @staticmethod
    def primitive(e, ind: int, code: int, p: int, v: str, d: str, j: int = -1):
        """One primitive op of _jl_signals into locals v, d (the same comparisons and arithmetic);
        a table (op j of :meth:`tables`) takes its case from :meth:`table_case` where it is known."""
        if code == _OP_CONST:
            e(ind, f"{v} = par[{p}, b]")
            e(ind, f"{d} = 0.0")
        elif code == _OP_STEP:
            e(ind, f"{v} = par[{p + 1}, b] + (par[{p}, b] if _jl_on(t, par[{p + 2}, b], left) else 0.0)")
            e(ind, f"{d} = 0.0")
        elif code == _OP_RAMP:
            e(ind, f"if not _jl_on(t, par[{p + 3}, b], left):")
            e(ind + 1, f"{v} = par[{p + 2}, b]")
            e(ind + 1, f"{d} = 0.0")
            e(ind, f"elif not _jl_on(t, par[{p + 3}, b] + par[{p + 1}, b], left):")
            e(ind + 1, f"x = min(max((t - par[{p + 3}, b]) / par[{p + 1}, b], 0.0), 1.0)")
            e(ind + 1, f"{v} = par[{p + 2}, b] + par[{p}, b] * x")
            e(ind + 1, f"{d} = par[{p}, b] / par[{p + 1}, b]")
            e(ind, "else:")
            e(ind + 1, f"{v} = par[{p + 2}, b] + par[{p}, b]")
            e(ind + 1, f"{d} = 0.0")
        elif code == _OP_SINE:
            e(ind, f"if _jl_on(t, par[{p + 4}, b], left):")
            e(ind + 1, f"om = 2.0 * math.pi * par[{p + 1}, b]")
            e(ind + 1, f"arg = om * (t - par[{p + 4}, b]) + par[{p + 2}, b]")
            e(ind + 1, f"{v} = par[{p + 3}, b] + par[{p}, b] * math.sin(arg)")
            e(ind + 1, f"{d} = par[{p}, b] * om * math.cos(arg)")
            e(ind, "else:")
            e(ind + 1, f"{v} = par[{p + 3}, b]")
            e(ind + 1, f"{d} = 0.0")
        elif code == _OP_TABLE:
            e(ind, f"n = int(par[{p}, b])")
            e(ind, f"x0 = {p + 1}")
            e(ind, f"y0 = {p + 1} + n")
            e(ind, f"if tc{j} == 0 or (tc{j} < 0 and (n == 1 or not _jl_on(t, par[x0, b], left))):")
            e(ind + 1, f"{v} = par[y0, b]")
            e(ind + 1, f"{d} = 0.0")
            e(ind, f"elif tc{j} == 1 or (tc{j} < 0 and _jl_on(t, par[x0 + n - 1, b], left)):")
            e(ind + 1, f"{v} = par[y0 + n - 1, b]")
            e(ind + 1, f"{d} = 0.0")
            e(ind, "else:")
            e(ind + 1, f"k = tk{j}  # on at x_k, not at x_hi")
            e(ind + 1, f"if tc{j} < 0:")
            SignalsSource.bisection(e, ind + 2, "k", "x0", "b")
            e(ind + 1, "slope = (par[y0 + k + 1, b] - par[y0 + k, b]) / (par[x0 + k + 1, b] - par[x0 + k, b])")
            e(ind + 1, f"{v} = par[y0 + k, b] + slope * (t - par[x0 + k, b])")
            e(ind + 1, f"{d} = slope")
        else:
            raise ValueError(f"unknown signal op code {code}")
