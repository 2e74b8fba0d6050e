"""The evaluation and step across the members of a generated kernel
(:mod:`judderlab.drivetrain._topology`), when every clutch is on the linear law.

By tiles of :data:`TILE` members: a tile's state, forces, modes and signals copied into
one buffer X row by row, its constants one row of the packed ``PV``, the stage-1
evaluation with the switch tests (``_jlt_evtile``, called by ``_jlt_ev``) or the four RK4
stages (``_jlt_tile``, called by ``_jlt_rk4``) written out for each member with nothing
that branches, the results copied back from a buffer Y; the stuck clutches' constraint
torques x = A^-1 r with the member's stuck set's inverse chosen branch-free. A mixin of
the generator ``_topology._Gen``: its methods use the generator's evaluation,
accumulation and switch tests and write through the emitter ``e`` (``_topology._Src``:
``e(indent, line)``).
"""

from __future__ import annotations

import re

__all__ = ["TILE", "TilesSource"]

#: Members a step across the members takes at once (:meth:`TilesSource.rk4v_function`):
#: four of the machine's 4-wide vector registers of doubles.
TILE = 16


class TilesSource:
    """The generator's functions across the members (see the module docstring)."""

    def current_inverse(self, e, ind: int, tie: bool = False):
        """The step across the members: the inverse constraint matrix of member b's stuck set
        as locals ci_{c}{d} over all clutch pairs (zero outside the set; zero for every pair
        when the member's run has ended, which the generic step leaves unconstrained), chosen
        branch-free from the packed inverses of :meth:`pack_inverses`; ``tie``: and ``tie``
        > 0 when the set's matrix is singular (the clutches tie the member up)."""
        row = len(self.params())
        # the set's indicator as a product of per-clutch ones (a chain of tests of mask
        # would be compiled to a switch, which keeps the loop scalar)
        for c in range(self.ncl):
            e(ind, f"st_{c} = 1.0 if m_{c} == 0 else 0.0")
        terms = {(c, d): [] for c in range(self.ncl) for d in range(self.ncl)}
        ties = []
        for sub in self.subsets():
            e(ind, f"in_{self.sname(sub)} = okb * " + " * ".join(
                f"st_{c}" if c in sub else f"(1.0 - st_{c})" for c in range(self.ncl)))
            for i, c in enumerate(sub):
                for j, d in enumerate(sub):
                    terms[c, d].append(f"in_{self.sname(sub)} * Pt[{row * TILE} + l]")
                    row += 1
            ties.append(f"in_{self.sname(sub)} * Pt[{row * TILE} + l]")
            row += 1
        for (c, d), ts in terms.items():
            e(ind, f"ci_{c}{d} = " + " + ".join(ts))
        if tie:
            e(ind, "tie = " + " + ".join(ties))

    def stuck_across(self, e, ind: int, st: str):
        """The stuck clutches' constraint torques, branch-free: x = A^-1 r with member b's
        :meth:`current_inverse` (r the clutches' relative accelerations without them, as in
        :meth:`stuck`); x is zero for a clutch not stuck, so every clutch gets its x added
        (a stuck clutch's own torque is zero before: its sign is)."""
        t = self.t
        for c in range(self.ncl):
            e(ind, f"r_{c} = -(crb_{c} * {self.acc(t.cl_b[c], st)} - cra_{c} * {self.acc(t.cl_a[c], st)})")
        for c in range(self.ncl):
            e(ind, f"x_{c} = " + " + ".join(f"ci_{c}{d} * r_{d}" for d in range(self.ncl)))
        for c in range(self.ncl):
            e(ind, f"tau_{c} = tau_{c} + x_{c}")
            e(ind, f"f_{t.cl_b[c]} += crb_{c} * x_{c}")
            e(ind, f"f_{t.cl_a[c]} -= cra_{c} * x_{c}")

    def tile_rows(self) -> tuple:
        """The rows of the step's tile buffers: X (read) as (local name, source expression
        for member b) and Y (written) as (destination expression, local name)."""
        t = self.t
        nE = self.ncl + 2
        x = []
        for r in range(self.ground):
            if r < self.nq:
                x.append((f"q0_{r}", f"Q[{r}, b]"))
            x.append((f"w0_{r}", f"W[{r}, b]"))
        x += [(f"f_{d}", f"F[{d}, b]") for d in range(t.ndof)]
        if t.energy:
            x += [(f"e0_{r}", f"E[{r}, b]") for r in range(nE)]
            x += [(f"ke_{r}", f"dE[{r}, b]") for r in range(nE)]
        x += [(f"m_{c}", f"float(modes[{c}, b])") for c in range(self.ncl)]
        x.append(("okb", "1.0 if status[b] == 0 else 0.0"))
        # the signals the evaluation reads (values), and the prescribed speeds' (slopes too)
        const = self.constant_signals()
        read = sorted((set(t.tq_sig) | set(t.cl_sig) | set(t.kin_sig)) - set(const))
        for arr in ("sigh", "sigl"):
            x += [(f"{arr}_{i}", f"{arr}[{i}, b]") for i in read]
            x += [(f"d{arr}_{i}", f"d{arr}[{i}, b]") for i in sorted(set(t.kin_sig) - set(const))]
        y = [(f"oQ[{r}, b]", f"oq_{r}") for r in range(self.nq)]
        y += [(f"oW[{d}, b]", f"ow_{d}") for d in range(t.ndof)]
        if t.energy:
            y += [(f"oE[{r}, b]", f"oe_{r}") for r in range(nE)]
        return x, y

    def tile_head(self, e, signature: str, doc: str, xi: dict, signals: tuple, tie: bool = False):
        """A tile function's head: its definition, the loop over the tile's members and, per
        member, its constants from the packed tile, its values from X (but the signals, with
        the ``signals`` prefixes: read where used), the clutches' slip signs and the stuck
        set's inverse (:meth:`current_inverse`)."""
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, f"def {signature}:")
        e(1, f'"""{doc}"""')
        e(1, f"for l in range({TILE}):")
        for i, (name, _) in enumerate(self.params()):
            e(2, f"{name} = Pt[{i * TILE} + l]")
        for name, k in xi.items():
            if not name.startswith(signals):
                e(2, f"{name} = X[{k * TILE} + l]")
        for c in range(self.ncl):
            e(2, f"sg_{c} = (1.0 if m_{c} == 1.0 else 0.0) - (1.0 if m_{c} == -1.0 else 0.0)")
        if self.ncl:
            self.current_inverse(e, 2, tie=tie)

    @staticmethod
    def tile_loop(e, rows: list, call: str, outs: list, special=()):
        """The loop over a call's tiles: each tile's X filled from the kernel's arrays (``rows``:
        (name, source for member b)), the tile function called and its members' results
        written back from Y (``outs``: (destination for member b, Y's row); ``special``:
        (indent, line) of a last loop over the members, b = first + l). Of a whole tile, a
        row that is a plain copy (``A[r, b]``), a clutch's modes as floats or the running
        indicator is one move of the tile's values (:mod:`judderlab.drivetrain._tilecopy`),
        any other row a loop over the tile's members; a short last tile's spare lanes get its last member and its
        results are copied back member by member."""
        def plain(expr):
            m = re.fullmatch(r"(\w+)\[(\d+), b\]", expr)
            return m.groups() if m else None

        e(1, f"for tile in range(-(-b1 // {TILE})):")
        e(2, f"first = tile * {TILE}")
        e(2, f"if first + {TILE} <= b1:")
        for k, (_, src) in enumerate(rows):
            if plain(src):
                arr, r = plain(src)
                e(3, f"tile_get(X, {k * TILE}, {arr}, {r}, first)")
                continue
            mode = re.fullmatch(r"float\(modes\[(\d+), b\]\)", src)
            if mode:
                e(3, f"tile_get_mode(X, {k * TILE}, modes, {mode.group(1)}, first)")
                continue
            if src == "1.0 if status[b] == 0 else 0.0":
                e(3, f"tile_get_ok(X, {k * TILE}, status, first)")
                continue
            e(3, f"for l in range({TILE}):")
            e(4, "b = first + l")
            e(4, f"X[{k * TILE} + l] = {src}")
        e(2, "else:")
        e(3, f"for l in range({TILE}):")
        e(4, "b = min(first + l, b1 - 1)")
        for k, (_, src) in enumerate(rows):
            e(4, f"X[{k * TILE} + l] = {src}")
        e(2, call)
        e(2, f"if first + {TILE} <= b1:")
        for dst, k in outs:
            if plain(dst):
                arr, r = plain(dst)
                e(3, f"tile_put(Y, {k * TILE}, {arr}, {r}, first)")
                continue
            e(3, f"for l in range({TILE}):")
            e(4, "b = first + l")
            e(4, f"{dst} = Y[{k * TILE} + l]")
        e(2, "else:")
        e(3, "for l in range(b1 - first):")
        e(4, "b = first + l")
        for dst, k in outs:
            e(4, f"{dst} = Y[{k * TILE} + l]")
        if special:
            e(2, f"for l in range(min({TILE}, b1 - first)):")
            e(3, "b = first + l")
            for ind, line in special:
                e(3 + ind, line)

    def evv_function(self, e):
        """``_jlt_ev`` across the members (every clutch on the linear law), by tiles as
        :meth:`rk4v_function`: the stage-1 evaluation (:meth:`evaluate`, the stuck clutches
        by :meth:`stuck_across`) and the switch pass on it (:meth:`switch_check`'s tests,
        on values rather than branches) in :func:`_jlt_evtile`; a member whose stuck set's
        matrix is singular is tied up as the generic solve ties it up (its constraint
        torques left out)."""
        t = self.t
        nE = self.ncl + 2
        const = self.constant_signals()
        rd = sorted((set(t.tq_sig) | set(t.cl_sig)) - set(const))
        cs = sorted(set(t.cl_sig) - set(const))
        x = [(f"q0_{r}", f"Q[{r}, b]") for r in range(min(self.nq, self.ground))]
        x += [(f"w0_{r}", f"W[{r}, b]") for r in range(self.ground)]
        x += [(f"ak0_{k}", f"AK[{t.ndof + k}, b]") for k in range(t.nkin)]
        x += [(f"m_{c}", f"float(modes[{c}, b])") for c in range(self.ncl)]
        x.append(("okb", "1.0 if status[b] == 0 else 0.0"))
        x += [(f"negf_{c}", f"negf[{c}, b]") for c in range(self.ncl)]
        x += [(f"sig_{i}", f"sig[{i}, b]") for i in rd]
        x += [(f"dsig_{i}", f"dsig[{i}, b]") for i in cs]
        x += [(f"sigl_{i}", f"sigl[{i}, b]") for i in cs]
        y = [(f"F[{r}, b]", f"f_{r}") for r in range(self.ground + 1)]
        y += [(f"cl_dw[{c}, b]", f"dw_{c}") for c in range(self.ncl)]
        y += [(f"cl_tau[{c}, b]", f"tau_{c}") for c in range(self.ncl)]
        y += [(f"sp_tau[{j}, b]", f"stau_{j}") for j in range(self.nsp)]
        if t.energy:
            y += [(f"dE[{c}, b]", f"-tau_{c} * dw_{c}") for c in range(self.ncl)]
            y += [(f"dE[{self.ncl}, b]", "de_s"), (f"dE[{self.ncl + 1}, b]", "de_p")]
        y += [(f"negf[{c}, b]", f"negf_{c}") for c in range(self.ncl)]
        y += [("flag[b]", "need_b"), ("", "tie" if self.ncl else "0.0")]
        xi = {name: k for k, (name, _) in enumerate(x)}

        class _Sig:
            def format(self, i):
                return f"cs_{i}" if i in const else f"X[{xi[f'sig_{i}'] * TILE} + l]"

        self.tile_head(e, "_jlt_evtile(Pt, X, Y, npos)",
                       "The stage-1 evaluation and switch tests of one tile's members (see _topology._Gen.evv_function).",
                       xi, ("sig_", "dsig_", "sigl_"), tie=True)
        self.evaluate(e, 2, "0", _Sig(), across=True)
        # the switch pass of _jl_run on values
        self.switch_check(e, 2, dsig=lambda s_: "0.0" if s_ in const else f"X[{xi[f'dsig_{s_}'] * TILE} + l]",
                          sigl=lambda s_: f"cs_{s_}" if s_ in const else f"X[{xi[f'sigl_{s_}'] * TILE} + l]",
                          negf=lambda c: f"negf_{c}",
                          step="npos > 0.0", one=".0")
        for k, (_, v) in enumerate(y):
            e(2, f"Y[{k * TILE} + l] = {v}")
        e(1, "return")
        e(0, "")
        e(0, "")
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, "def _jlt_ev(PV, n, dsig, sigl, flag, cl_lp, Q, W, AK, modes, sig, F, cl_dw, cl_tau, sp_tau, dE, status,")
        e(0, "            negf, b0, b1):")
        e(1, '"""_jl_ev(..., 0, b1) and the switch pass of step n across the members (see')
        e(1, '_topology._Gen.evv_function); returns the number of clutches flagged."""')
        e(1, "npos = 1.0 if n > 0 else 0.0")
        e(1, "n_flag = 0")
        e(1, f"X = np.empty({len(x) * TILE})")
        e(1, f"Y = np.empty({len(y) * TILE})")
        special = []
        for k, (dst, _) in enumerate(y):
            if dst == "flag[b]":
                special += [(0, f"nf = int(Y[{k * TILE} + l])"), (0, "flag[b] = 1 if nf > 0 else 0"),
                            (0, "n_flag += nf")]
            elif dst == "":
                special += [(0, f"if Y[{k * TILE} + l] > 0.0 and status[b] == 0:"),
                            (1, "status[b] = 2  # _STATUS_TIEUP")]
        self.tile_loop(e, x, "_jlt_evtile(PV[tile], X, Y, npos)",
                       [(dst, k) for k, (dst, _) in enumerate(y) if dst not in ("flag[b]", "")], special)
        e(1, "return n_flag")
        e(0, "")
        e(0, "")

    def rk4v_function(self, e):
        """The step across the members (every clutch on the linear law), by tiles of
        :data:`TILE` members: a tile's state, forces, modes and signals copied into one
        buffer X, its parameters one row of the packed PV, the four stages of each of its
        members written out one after the other (:func:`_jlt_tile`) into a buffer Y, copied
        back. Inside the tile nothing branches (the stuck clutches by :meth:`stuck_across`,
        the laws' clamps as max) and every value is at a literal offset of one of three
        buffers, so the compiler runs several members at once in the vector registers (with
        the kernel's (rows, B) arrays, each row a pointer of its own, it would not: too many
        tests of overlap). The same arithmetic as :meth:`rk4_function` but for the
        constraint torques, x = A^-1 r with A^-1 made once per run rather than A's
        elimination at every stage (a difference of round-off)."""
        t = self.t
        xr, yr = self.tile_rows()
        xi = {name: k for k, (name, _) in enumerate(xr)}
        # the tile: members l of one tile, from X and Pt into Y
        self.tile_head(e, "_jlt_tile(Pt, X, Y, h, w16, w13, hh)",
                       "The RK4 step of one tile's members (see _topology._Gen.rk4v_function).",
                       xi, ("sigh_", "dsigh_", "sigl_", "dsigl_"))
        self.accumulate(e, 2, "w16", "hh", speeds="w0", first=True)

        const = self.constant_signals()

        class _Sig:
            def __init__(self, arr):
                self.arr = arr

            def format(self, i):
                if i in const:  # a constant: its value packed, its slope zero
                    return "0.0" if self.arr.startswith("d") else f"cs_{i}"
                return f"X[{xi[f'{self.arr}_{i}'] * TILE} + l]"

        for st, (arr, wgt, hs) in enumerate((("sigh", "w13", "hh"), ("sigh", "w13", "h"), ("sigl", "w16", "h")),
                                            start=2):
            e(2, f"# stage {st}")
            for k in range(t.nkin):
                s = t.kin_sig[k]
                e(2, f"ws_{t.ndof + k} = ks_{k} * {_Sig(arr).format(s)}")
                e(2, f"aks_{k} = ks_{k} * {_Sig('d' + arr).format(s)}")
            self.evaluate(e, 2, "s", _Sig(arr), across=True)
            if t.energy:
                self.store_energy(e, 2, "ke_{r} = {v}")
            self.accumulate(e, 2, wgt, hs, speeds="ws", first=False)
        for k, (_, name) in enumerate(yr):
            e(2, f"Y[{k * TILE} + l] = {name}")
        e(1, "return")
        e(0, "")
        e(0, "")
        # the step: tiles copied in, stepped, copied out
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, "def _jlt_rk4(PV, tu, sig_par, cl_lp, F, dE, b0, b1, t0, h, Q, W, E, oQ, oW, oE, sigh, dsigh, sigl, dsigl,")
        e(0, "             modes, status, negf):")
        e(1, '"""_jl_rk4(..., 0, b1) of this topology across the members (see _topology._Gen.rk4v_function);')
        e(1, 'the members from 0 (the call is the whole batch\'s, b0 = 0: PV\'s tiles start there)."""')
        e(1, "_jlt_signals(t0 + 0.5 * h, sig_par, sigh, dsigh, _NO, tu, 0, b1)")
        e(1, "_jlt_signals(t0 + h, sig_par, sigl, dsigl, _YES, tu, 0, b1)")
        e(1, "w16 = h / 6.0")
        e(1, "w13 = h / 3.0")
        e(1, "hh = 0.5 * h")
        e(1, f"X = np.empty({len(xr) * TILE})")
        e(1, f"Y = np.empty({len(yr) * TILE})")
        self.tile_loop(e, xr, "_jlt_tile(PV[tile], X, Y, h, w16, w13, hh)",
                       [(dst, k) for k, (dst, _) in enumerate(yr)])
        e(1, "return")
        e(0, "")
        e(0, "")
