"""A batched kernel generated for one network topology (numba source, cached on disk).

Private; :func:`judderlab.drivetrain.simulate.simulate_batch` uses it (``kernel=``).

The engine's batched kernel (:mod:`judderlab.drivetrain._kernel`) evaluates any network
generically: loops over the elements with their endpoints read from index arrays, one
law dispatch per clutch, a small dense solve per member for the stuck clutches, and
work arrays of shape (rows, B) written and read back at each of the four RK4 stages.
For one topology all of that is known before the run: which nodes each spring, source
and clutch joins, each clutch's friction law, which clutches can be stuck together. This
module writes, for one compiled network, the numba source of the calls of the kernel's
time loop (:func:`_jl_run`) and of its event location (:func:`_jl_locate`), fused and
unrolled:

* ``_jlt_ev``: the stage-1 evaluation of every member at the step start (in place of
  ``_jl_ev(..., 0, nb)``) and, from its locals, the switch pass that follows it in
  ``_jl_run`` (the same tests per clutch, :func:`_switch_pass`, which the copy of
  ``_jl_run`` leaves out),
* ``_jlt_rk4``: the lockstep RK4 step of every member (in place of
  ``_jl_rk4(..., 0, nb)``),
* ``_jlt_signals``: the signals of every member at a step's midpoint and end (in place
  of the generic ``_jl_signals`` there and at the next step start), each signal's ops
  written out, a table's segment found by bisection rather than a linear scan (the same
  segment: the breakpoints are strictly increasing), once per call for all members when
  they share the table's breakpoints (``_jlt_uniform``, checked once per run: the launch
  Monte Carlo's clamp-load table), else per member,
* ``_jlt_locate``: the generic ``_jl_locate`` (its source, the same brackets and
  iteration) with its single-member signals, evaluations (``_jlt_ev1``), event functions
  (``_jlt_gval``) and trial re-steps (``_jlt_sub`` on ``_jlt_rk4m``, the step member by
  member) replaced by these, which take their arrays one by one rather than the model
  tuple (whose thirty arrays' reference counts cost more than a trial step's arithmetic).

Every element is written out with its endpoints as literal rows, each clutch's law the
registry's own kernel evaluation inlined. When every clutch is on the linear law the
evaluation and the step are made **across the members** (:meth:`_Gen.evv_function`,
:meth:`_Gen.rk4v_function`, in :mod:`~judderlab.drivetrain._topology_tiles`): by tiles of
:data:`TILE` members copied into one buffer, branch-free, every value at a literal
offset, so that the compiler vectorises the loop over a tile's members; the stuck
clutches' constraint torques are x = A^-1 r with each stuck set's A^-1 made once per run
(``_jlt_pack``) by the generic solve's elimination.
Otherwise **member by member** (a member's state in local variables through the four
stages, the stuck clutches' constraint torques solved in closed form for each set of
stuck clutches: Gaussian elimination with partial pivoting unrolled, the same operations
as the generic :func:`_jl_solve`). The arithmetic is the generic path's, operation for
operation (the same expressions in the same order) but for A^-1 across the members, so
the results agree with it to round-off.

Memory. The members' constant values (masses, spring, source and clutch coefficients,
the stuck sets' constraint matrices) are packed once per run (``_jlt_pack``) into one
member-major matrix ``P`` (the member-by-member code: a member's values lie together
rather than in one row of each of some fifty (rows, B) arrays, which at B = 512 are
4 KiB apart and so fall in the same cache sets) and, across the members, into tiles
``PV`` (a tile's values parameter-major, with the inverses). The generated functions
take the arrays they read one by one, not the kernel's model and work tuples (each
array taken out of a tuple costs a reference count). They are compiled with numba's
``error_model='numpy'`` (no zero-division test, which keeps their loops free of
exception exits): each of their divisions has a non-zero divisor (a pivot beyond
1e-300, the width of a table segment or of a ramp that has begun and not ended).

The generated module is the law-instantiated kernel module's machinery with these
calls swapped: its own copies of ``_jl_run`` and ``_jl_locate`` (the template's source
with the call sites renamed, each checked to occur, and no generic single-member call
left in the location), the generated functions, and every other function imported from
the law kernel module. Mode resolution (``_jl_resolve``, once per event) stays the
generic one: numba links its already cached machine code rather than compiling it
again (docs/engine.md, "Generated kernels", has the compile times).

Topologies the generator does not handle (:func:`unsupported`) run on the generic
kernel: a clutch with a dynamic law (LuGre, Dahl: their friction state is updated per
stage by the generic ``_jl_zstep``), or more than :data:`MAX_CLUTCHES` clutches (the
stuck sets, 2^n - 1 of them, are each written out).
"""

from __future__ import annotations

import inspect
import re

import numpy as np

from judderlab.drivetrain._topology_signals import SignalsSource
from judderlab.drivetrain._topology_tiles import TILE, TilesSource

__all__ = ["MAX_CLUTCHES", "Topology", "compiled_on_disk", "generated_source", "generated_module", "unsupported"]

#: Most clutches a generated kernel writes out: every non-empty set of stuck clutches gets
#: its own unrolled solve (7 sets for 3 clutches); more fall back to the generic kernel.
MAX_CLUTCHES = 3
# the whole-batch calls of _jl_run that the generated functions replace (exact text)
_CALL_EV = "_jl_ev(mdl, scr, Q, W, AK, Z, modes, sig0, F, dw0, tau0, sp_tau, dE, status, n_stuck, energy, negf, 0, nb)"
_CALL_RK4 = ("_jl_rk4(mdl, scr, wk, 0, nb, t, dt, Q, W, E, Z, accQ, accW, accE, accZ, dw0, sigh, dsigh, sigl, dsigl,\n"
             "                modes, nq, status, n_stuck, energy, has_dyn, negf)")
_CALL_SIG = "_jl_signals(t + dt, sig_ops, sig_bounds, sig_par, sig1, dsig1, stack, dstack, _NO, _NO, 0, nb)"
_CALL_LOCATE = "_jl_locate(mdl, "
_CALL_EV1 = ("_jl_ev(mdl, scr, Q, W, AK, Z, modes, sig0, F, dw0, tau0, sp_tau, dE, status, _ONE, energy, negf,\n"
             "                       b, b + 1)")
_LOOP = "    for n in range(n_steps + 1):\n"
# _jl_run's switch pass over every clutch of every member (from its first line to the line
# after it), done in _jlt_ev (:meth:`_Gen.switch_check`); the pass is cut out of the
# template's text, which must hold it exactly as _jlt_ev was written against (its sha256)
_SWITCH_FIRST = "        n_flag = 0\n"
_SWITCH_AFTER = "        changed = False\n"
_SWITCH_SHA256 = "6001d50f1cc3a02f4d81b064b29ef615fd738cca1e9e3698352ada5ebde59d0f"


class Topology:
    """What a generated kernel is specialised to: the integer arrays of a compiled network
    in extended rows (as :func:`simulate_batch` passes them to ``_jl_run``) and the options.

    Attributes: ``ndof``, ``nkin``; ``sp_a``, ``sp_b`` (springs), ``tq_n``, ``tq_sig``
    (torque sources), ``cl_a``, ``cl_b``, ``cl_sig``, ``cl_law`` (clutches), ``kin_sig``
    (speed sources) as tuples of int, ``sig_ops``, ``sig_bounds`` (the signal program: op
    codes and parameter offsets, as pairs); ``energy``, ``kin_angles`` (bool).
    """

    __slots__ = ("ndof", "nkin", "sp_a", "sp_b", "tq_n", "tq_sig", "cl_a", "cl_b", "cl_sig", "cl_law",
                 "kin_sig", "sig_ops", "sig_bounds", "energy", "kin_angles")

    def __init__(self, *, ndof, nkin, sp_a, sp_b, tq_n, tq_sig, cl_a, cl_b, cl_sig, cl_law, kin_sig, sig_ops,
                 sig_bounds, energy, kin_angles):
        def ints(a):
            return tuple(int(x) for x in np.asarray(a).ravel())

        self.ndof, self.nkin = int(ndof), int(nkin)
        self.sp_a, self.sp_b = ints(sp_a), ints(sp_b)
        self.tq_n, self.tq_sig = ints(tq_n), ints(tq_sig)
        self.cl_a, self.cl_b, self.cl_sig, self.cl_law = ints(cl_a), ints(cl_b), ints(cl_sig), ints(cl_law)
        self.kin_sig = ints(kin_sig)
        self.sig_ops = tuple(tuple(int(x) for x in row) for row in np.asarray(sig_ops).reshape(-1, 2))
        self.sig_bounds = tuple(tuple(int(x) for x in row) for row in np.asarray(sig_bounds).reshape(-1, 2))
        self.energy, self.kin_angles = bool(energy), bool(kin_angles)

    def key(self) -> tuple:
        return tuple(getattr(self, s) for s in self.__slots__)

    def __repr__(self):
        return "Topology(" + ", ".join(f"{s}={getattr(self, s)!r}" for s in self.__slots__) + ")"


def unsupported(topo: Topology, dynamic_codes) -> str:
    """Why ``topo`` runs on the generic kernel ('' when a kernel can be generated for it)."""
    dyn = [c for c, law in enumerate(topo.cl_law) if law in set(dynamic_codes)]
    if dyn:
        return f"clutch {dyn[0]} has a dynamic friction law (its state is updated by the generic kernel)"
    if len(topo.cl_law) > MAX_CLUTCHES:
        return f"{len(topo.cl_law)} clutches (a generated kernel writes out at most {MAX_CLUTCHES})"
    return ""


# --- source emitter ----------------------------------------------------------------------------
class _Src:
    def __init__(self):
        self.lines: list[str] = []

    def __call__(self, indent: int, text: str):
        self.lines.append("    " * indent + text)

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


class _Gen(SignalsSource, TilesSource):
    """Emits the per-member evaluation and step of one topology (the signals' functions
    from :class:`~judderlab.drivetrain._topology_signals.SignalsSource`, the evaluation and
    step across the members from :class:`~judderlab.drivetrain._topology_tiles.TilesSource`)."""

    def __init__(self, topo: Topology, law_names: dict, linear_code: int):
        self.t = topo
        self.law_names = law_names  # code -> registered name
        self.linear = linear_code
        self.ground = topo.ndof + topo.nkin
        self.ncl = len(topo.cl_law)
        self.nsp = len(topo.sp_a)
        self.nq = topo.ndof + (topo.nkin if topo.kin_angles else 0)
        # every clutch on the linear law: the step is made across the members (see
        # :meth:`rk4v_function`)
        self.vector = all(law == linear_code for law in topo.cl_law)

    # rows: 'd' free cluster, 'k' prescribed, 'g' ground
    def kind(self, r: int) -> str:
        return "d" if r < self.t.ndof else ("k" if r < self.ground else "g")

    def w(self, r: int, st: str) -> str:
        """Speed of extended row r at stage st ('0': the step start, from the arrays)."""
        if self.kind(r) == "g":
            return "0.0"
        return f"w{st}_{r}"

    def q(self, r: int, st: str) -> str:
        if self.kind(r) == "g" or r >= self.nq:
            return "0.0"  # ground; prescribed angles not integrated (no spring reads them)
        return f"q{st}_{r}"

    # --- parameters of member b: packed member-major once per run, loaded once per member ---
    def params(self) -> list:
        """The member's constant values as (local name, expression) in the column order of
        the packed parameter matrix P (B, n): the model arrays' entries, then the constraint
        matrices A = G M^-1 G^T of every stuck set (parameters only), each expression in
        terms of the names before it."""
        t = self.t
        out = []
        for d in range(t.ndof):
            out.append((f"mi_{d}", f"Minv[{d}, b]"))
        if t.energy:
            for k in range(t.nkin):
                out.append((f"mk_{k}", f"Mk[{k}, b]"))
        for k in range(t.nkin):
            out.append((f"ks_{k}", f"kin_scale[{k}, b]"))
        for j in range(self.nsp):
            out += [(f"sra_{j}", f"sp_ra[{j}, b]"), (f"srb_{j}", f"sp_rb[{j}, b]"), (f"sk_{j}", f"sp_k[{j}, b]"),
                    (f"sc_{j}", f"sp_c[{j}, b]"), (f"sp0_{j}", f"sp_phi0[{j}, b]")]
        for j in range(len(t.tq_n)):
            out.append((f"tr_{j}", f"tq_r[{j}, b]"))
        for c in range(self.ncl):
            out += [(f"cra_{c}", f"cl_ra[{c}, b]"), (f"crb_{c}", f"cl_rb[{c}, b]"), (f"irm_{c}", f"cl_irm[{c}, b]"),
                    (f"rm_{c}", f"cl_rm[{c}, b]")]
            if t.cl_law[c] == self.linear:
                out += [(f"lp0_{c}", f"cl_lp[{c}, 0, b]"), (f"lp1_{c}", f"cl_lp[{c}, 1, b]")]
            out += [(f"pk_{c}", f"cl_peak[{c}, b]")]
        for sub in self.subsets():
            for i, ci in enumerate(sub):
                for j, cj in enumerate(sub):
                    out.append((f"a{self.sname(sub)}_{i}{j}", self.a_entry(ci, cj)))
        out += [(f"cs_{i}", f"sig_par[{p}, b]") for i, p in self.constant_signals().items()]
        return out

    def constant_signals(self) -> dict:
        """{signal: its parameter offset} of the constant signals the evaluation reads (a
        constant's row holds par[p, b] at every time, its slope 0): the steps across the
        members take them from the packed parameters, not from rows copied every step."""
        read = set(self.t.tq_sig) | set(self.t.cl_sig) | set(self.t.kin_sig)
        return {sidx: p for sidx, p in self.constants().items() if sidx in read}

    def inverse_params(self) -> list:
        """The names of the stuck sets' inverse constraint matrices (by set, row-major),
        packed after :meth:`params` for the step across the members."""
        out = []
        for sub in self.subsets():
            out += [f"inv{self.sname(sub)}_{i}{j}" for i in range(len(sub)) for j in range(len(sub))]
            out.append(f"sing{self.sname(sub)}")
        return out

    def pack_inverses(self, e: _Src, ind: int, first: int):
        """Each stuck set's A^-1, column by column: :meth:`solve` (the generic _jl_solve's
        elimination) on the unit vectors; zeros for a singular set (the stage-1 evaluation
        then ties the member up before a step is made with it)."""
        row = first
        for sub in self.subsets():
            m, nm = len(sub), self.sname(sub)
            for j in range(m):
                for i in range(m):
                    for k in range(m):
                        e(ind, f"s{i}{k} = a{nm}_{i}{k}")
                    e(ind, f"x{i} = {1.0 if i == j else 0.0}")
                self.solve(e, ind, m)
                for i in range(m):
                    e(ind, f"c{i}{j} = x{i} if ok else 0.0")
            for i in range(m):
                for j in range(m):
                    e(ind, f"PV[tile, {row * TILE} + lane] = c{i}{j}")
                    row += 1
            e(ind, f"PV[tile, {row * TILE} + lane] = 0.0 if ok else 1.0")
            row += 1

    def pack_function(self, e: _Src):
        """``_jlt_pack``: (P, PV). P (B, n) the values of :meth:`params`, one row per member
        (its values in one contiguous run rather than one row of each of some fifty (rows, B)
        arrays, which at B = 512 lie 4 KiB apart and evict each other from the cache); PV,
        across the members, the same values and the stuck sets' inverses by tiles of
        :data:`TILE` members (:meth:`pack_inverses`), else P itself."""
        ps = self.params()
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, "def _jlt_pack(mdl, sig_par, nb):")
        e(1, '"""The members\' constant values, member-major (see _topology._Gen.params)."""')
        self.unpack(e)
        e(1, "cl_peak = mdl[20]")
        e(1, f"P = np.empty((nb, {max(len(ps), 1)}))")
        e(1, "for b in range(nb):")
        for i, (name, expr) in enumerate(ps):
            e(2, f"{name} = {expr}")
            e(2, f"P[b, {i}] = {name}")
        if not ps:
            e(2, "P[b, 0] = 0.0")
        if self.vector:
            # tiles of TILE members, a tile's values parameter-major (row k of member l at
            # k * TILE + l); the last tile's spare lanes take the last member's values
            n = max(len(ps) + len(self.inverse_params()), 1)
            e(1, f"PV = np.empty((-(-nb // {TILE}), {n * TILE}))")
            e(1, f"for bt in range(PV.shape[0] * {TILE}):")
            e(2, "b = min(bt, nb - 1)")
            e(2, f"tile, lane = bt // {TILE}, bt % {TILE}")
            for i, (name, _) in enumerate(ps):
                e(2, f"{name} = P[b, {i}]")
                e(2, f"PV[tile, {i * TILE} + lane] = {name}")
            self.pack_inverses(e, 2, len(ps))
        else:
            e(1, "PV = P")
        e(1, "return P, PV")
        e(0, "")
        e(0, "")

    def load_params(self, e: _Src, ind: int):
        t = self.t
        for i, (name, _) in enumerate(self.params()):
            e(ind, f"{name} = P[b, {i}]")
        for c in range(self.ncl):
            e(ind, f"m_{c} = modes[{c}, b]")
            if t.cl_law[c] == self.linear:
                e(ind, f"sg_{c} = (1.0 if m_{c} == 1 else 0.0) - (1.0 if m_{c} == -1 else 0.0)")
        if self.ncl:
            e(ind, "mask = " + " + ".join(f"({1 << c} if m_{c} == 0 else 0)" for c in range(self.ncl)))

    def subsets(self):
        out = []
        for mask in range(1, 1 << self.ncl):
            out.append(tuple(c for c in range(self.ncl) if mask >> c & 1))
        return out

    @staticmethod
    def sname(sub) -> str:
        return "".join(str(c) for c in sub)

    def a_entry(self, ci: int, cj: int) -> str:
        """_jl_constraint_matrix's entry (i, j), the same terms in the same order; a term on
        a row without a mass (prescribed, ground: M^-1 = 0) is an exact zero and left out."""
        t = self.t
        expr = "0.0"
        terms = ((t.cl_b[ci] == t.cl_b[cj], "+", f"crb_{ci} * crb_{cj}", t.cl_b[ci]),
                 (t.cl_b[ci] == t.cl_a[cj], "-", f"crb_{ci} * cra_{cj}", t.cl_b[ci]),
                 (t.cl_a[ci] == t.cl_b[cj], "-", f"cra_{ci} * crb_{cj}", t.cl_a[ci]),
                 (t.cl_a[ci] == t.cl_a[cj], "+", f"cra_{ci} * cra_{cj}", t.cl_a[ci]))
        for same, op, prod, row in terms:
            if same and self.kind(row) == "d":
                expr = f"({expr} {op} {prod} * mi_{row})"
        return expr

    # --- one evaluation (the generic _jl_eval for this topology) ---
    def evaluate(self, e: _Src, ind: int, st: str, sig: str, across: bool = False):
        """Forces f_r, clutch w_rel dw_c and torques tau_c, spring torques stau_j and (if
        energy) energy rates de_r at stage ``st`` (speeds w{st}_r, angles q{st}_r,
        prescribed accelerations ak{st}_k); ``sig.format(i)`` reads signal i."""
        t = self.t
        rows = range(self.ground + 1)
        for r in rows:
            e(ind, f"f_{r} = 0.0")
        en = t.energy
        if en:
            e(ind, "de_s = 0.0")
            e(ind, "de_p = 0.0")
        for j in range(self.nsp):
            ia, ib = t.sp_a[j], t.sp_b[j]
            e(ind, f"dv = srb_{j} * {self.w(ib, st)} - sra_{j} * {self.w(ia, st)}")
            e(ind, f"stau_{j} = -sk_{j} * (srb_{j} * {self.q(ib, st)} - sra_{j} * {self.q(ia, st)} - sp0_{j})"
                   f" - sc_{j} * dv")
            if en:
                e(ind, f"de_s += sc_{j} * dv * dv")
            e(ind, f"f_{ib} += srb_{j} * stau_{j}")
            e(ind, f"f_{ia} -= sra_{j} * stau_{j}")
        for j in range(len(t.tq_n)):
            i = t.tq_n[j]
            e(ind, f"T = tr_{j} * {sig.format(t.tq_sig[j])}")
            e(ind, f"f_{i} += T")
            if en:
                e(ind, f"de_p += T * {self.w(i, st)}")
        for c in range(self.ncl):
            ia, ib = t.cl_a[c], t.cl_b[c]
            e(ind, f"dw_{c} = crb_{c} * {self.w(ib, st)} - cra_{c} * {self.w(ia, st)}")
            e(ind, f"fn_{c} = {sig.format(t.cl_sig[c])}")
            law = t.cl_law[c]
            if law == self.linear:
                e(ind, f"mu = max(lp0_{c} + lp1_{c} * rm_{c} * abs(dw_{c}), 0.0)")
                e(ind, f"tau_{c} = -sg_{c} * irm_{c} * max(fn_{c}, 0.0) * mu")
            else:
                name = self.law_names[law]
                e(ind, f"tau_{c} = 0.0")
                e(ind, f"if m_{c} == 1 or m_{c} == -1:")
                e(ind + 1, f"mu = _k_{name}(cl_lp[{c}, :, b], rm_{c} * abs(dw_{c}))[0]")
                e(ind + 1, "if mu < 0.0:")
                e(ind + 2, f"negf[{c}, b] = min(negf[{c}, b], mu)")
                e(ind + 2, "mu = 0.0")
                e(ind + 1, f"tau_{c} = -m_{c} * irm_{c} * max(fn_{c}, 0.0) * mu")
            e(ind, f"f_{ib} += crb_{c} * tau_{c}")
            e(ind, f"f_{ia} -= cra_{c} * tau_{c}")
        if self.ncl:
            (self.stuck_across if across else self.stuck)(e, ind, st)
        if en:
            for k in range(t.nkin):
                r = t.ndof + k
                e(ind, f"de_p += (mk_{k} * ak{st}_{k} - f_{r}) * {self.w(r, st)}")

    def acc(self, r: int, st: str) -> str:
        """F M^-1 + AK of row r (AK is zero on free rows, M^-1 zero elsewhere)."""
        k = self.kind(r)
        if k == "d":
            return f"(f_{r} * mi_{r} + 0.0)"
        if k == "k":
            return f"(f_{r} * 0.0 + ak{st}_{r - self.t.ndof})"
        return f"(f_{r} * 0.0 + 0.0)"

    def stuck(self, e: _Src, ind: int, st: str):
        t = self.t
        e(ind, "if mask != 0 and status[b] == 0:")
        first = True
        for sub in self.subsets():
            mask = sum(1 << c for c in sub)
            e(ind + 1, f"{'if' if first else 'elif'} mask == {mask}:")
            first = False
            i2 = ind + 2
            m = len(sub)
            nm = self.sname(sub)
            for i, c in enumerate(sub):
                e(i2, f"x{i} = -(crb_{c} * {self.acc(t.cl_b[c], st)} - cra_{c} * {self.acc(t.cl_a[c], st)})")
            for i in range(m):
                for j in range(m):
                    e(i2, f"s{i}{j} = a{nm}_{i}{j}")
            self.solve(e, i2, m)
            e(i2, "if ok:")
            for i, c in enumerate(sub):
                e(i2 + 1, f"tau_{c} = x{i}")
                e(i2 + 1, f"f_{t.cl_b[c]} += crb_{c} * x{i}")
                e(i2 + 1, f"f_{t.cl_a[c]} -= cra_{c} * x{i}")
            e(i2, "else:")
            e(i2 + 1, "status[b] = 2  # _STATUS_TIEUP")

    @staticmethod
    def solve(e: _Src, ind: int, m: int):
        """_jl_solve (Gaussian elimination, partial pivoting) on locals s_ij, x_i; sets ok."""
        e(ind, "ok = True")

        def step(k, ind):
            if k == m:
                # back substitution
                for kk in range(m - 1, -1, -1):
                    acc = f"x{kk}"
                    for j in range(kk + 1, m):
                        acc = f"({acc} - s{kk}{j} * x{j})"
                    e(ind, f"x{kk} = {acc} / s{kk}{kk}")
                return
            e(ind, f"piv = {k}")
            e(ind, f"big = abs(s{k}{k})")
            for i in range(k + 1, m):
                e(ind, f"if abs(s{i}{k}) > big:")
                e(ind + 1, f"big = abs(s{i}{k})")
                e(ind + 1, f"piv = {i}")
            e(ind, "if big <= 1e-300:")
            e(ind + 1, "ok = False")
            e(ind, "else:")
            ind += 1
            for i in range(k + 1, m):
                e(ind, f"if piv == {i}:")
                for j in range(m):
                    e(ind + 1, f"s{k}{j}, s{i}{j} = s{i}{j}, s{k}{j}")
                e(ind + 1, f"x{k}, x{i} = x{i}, x{k}")
            for i in range(k + 1, m):
                e(ind, f"fct = s{i}{k} / s{k}{k}")
                for j in range(k, m):
                    e(ind, f"s{i}{j} -= fct * s{k}{j}")
                e(ind, f"x{i} -= fct * x{k}")
            step(k + 1, ind)

        step(0, ind)

    def accumulate(self, e: _Src, ind: int, weight: str, to_next: str, *, speeds: str, first: bool):
        """One RK4 stage's contribution: the step-end sums oq, ow, oe (started from the
        step's start values at the first stage) gain ``weight`` times the stage's
        derivatives, and the next stage's state is the start plus ``to_next`` times them
        (angles' derivatives: the stage speeds ``speeds``_r; speeds': f_d / M_d)."""
        t = self.t
        q, w, en = ("q0", "w0", "e0") if first else ("oq", "ow", "oe")
        for r in range(self.nq):
            e(ind, f"oq_{r} = {q}_{r} + {weight} * {speeds}_{r}")
            e(ind, f"qs_{r} = q0_{r} + {to_next} * {speeds}_{r}")
        for d in range(t.ndof):
            e(ind, f"kw = f_{d} * mi_{d}")
            e(ind, f"ow_{d} = {w}_{d} + {weight} * kw")
            e(ind, f"ws_{d} = w0_{d} + {to_next} * kw")
        if t.energy:
            for r in range(self.ncl + 2):  # the energy rows (nE of rk4_function)
                e(ind, f"oe_{r} = {en}_{r} + {weight} * ke_{r}")

    # --- the generated functions ---
    def load_state(self, e: _Src, ind: int):
        t = self.t
        for r in range(self.ground):
            if r < self.nq:
                e(ind, f"q0_{r} = Q[{r}, b]")
            e(ind, f"w0_{r} = W[{r}, b]")

    def ev_function(self, e: _Src, switch: bool = True):
        """``_jlt_ev``: the stage-1 evaluation and the switch pass of the time loop;
        ``_jlt_ev1`` (``switch`` False): the evaluation alone, the generic ``_jl_ev`` of one
        member in the event location and mode resolution."""
        t = self.t
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        if switch:
            e(0, "def _jlt_ev(P, n, dsig, sigl, flag, cl_lp, Q, W, AK, modes, sig, F, cl_dw, cl_tau, sp_tau, dE, "
                 "status,")
            e(0, "            negf, b0, b1):")
            e(1, '"""_jl_ev(..., b0, b1) of this topology: the stage-1 evaluation, member by member, and')
            e(1, "_jl_run's switch pass of step n on it (flag[b]: a switch is due or happened; returns")
            e(1, 'the number of clutches flagged)."""')
        else:
            e(0, "def _jlt_ev1(P, cl_lp, Q, W, AK, modes, sig, F, cl_dw, cl_tau, sp_tau, dE, status, negf, b0, b1):")
            e(1, '"""_jl_ev(..., b0, b1) of this topology, without the switch pass (see _jlt_ev)."""')
        e(1, "n_flag = 0")
        e(1, "for b in range(b0, b1):")
        self.load_params(e, 2)
        self.load_state(e, 2)
        for k in range(t.nkin):
            e(2, f"ak0_{k} = AK[{t.ndof + k}, b]")
        self.evaluate(e, 2, "0", "sig[{}, b]")
        for r in range(self.ground + 1):
            e(2, f"F[{r}, b] = f_{r}")
        for c in range(self.ncl):
            e(2, f"cl_dw[{c}, b] = dw_{c}")
            e(2, f"cl_tau[{c}, b] = tau_{c}")
        for j in range(self.nsp):
            e(2, f"sp_tau[{j}, b] = stau_{j}")
        if t.energy:
            self.store_energy(e, 2, "dE[{r}, b] = {v}")
        if switch:
            self.switch_check(e, 2)
        e(1, "return n_flag")
        e(0, "")
        e(0, "")

    def switch_check(self, e: _Src, ind: int, *, dsig=None, sigl=None, negf=None, step="n > 0", one=""):
        """_jl_run's switch pass (:func:`_switch_pass`) for member b, from the evaluation's
        locals (fn_c the force at t, dw_c, tau_c, m_c): the same branch-free tests.

        Member by member (the defaults) it reads the arrays and ends with flag[b] and
        n_flag; across the members (:meth:`evv_function`) ``dsig(s)``, ``sigl(s)`` and
        ``negf(c)`` give where a signal's slope at t, its left value and clutch c's lowest
        mu are read and written, ``step`` the test of a step after the first, ``one`` the
        suffix of the mode literals (".0": the modes are floats there), and need_b counts
        the clutches flagged (the caller writes flag and n_flag from it)."""
        t = self.t
        dsig = dsig or (lambda s: f"dsig[{s}, b]")
        sigl = sigl or (lambda s: f"sigl[{s}, b]")
        negf = negf or (lambda c: f"negf[{c}, b]")
        m1, m0, m2 = f"1{one}", f"0{one}", f"2{one}"
        e(ind, f"need_b = {m0}")
        for c in range(self.ncl):
            s = t.cl_sig[c]
            e(ind, f"Fn = fn_{c}")
            e(ind, f"closed = (Fn > _FORCE_ATOL) | ((abs(Fn) <= _FORCE_ATOL) & ({dsig(s)} > 0.0))")
            e(ind, f"Fl = {sigl(s)}")
            e(ind, f"m = m_{c}")
            if t.cl_law[c] == self.linear:
                e(ind, f"mu_s = lp0_{c}")
                e(ind, f"sl2 = 1.0 if (m == {m1}) | (m == -{m1}) else 0.0")
                e(ind, f"{negf(c)} = min({negf(c)}, sl2 * (mu_s + lp1_{c} * rm_{c} * abs(dw_{c})))")
            else:
                e(ind, f"mu_s = _jl_mu(np.int64({t.cl_law[c]}), cl_lp, np.int64({c}), b, 0.0) if m == 0 else 0.0")
            e(ind, f"cap = pk_{c} * irm_{c} * max(Fn, 0.0) * max(mu_s, 0.0)")
            e(ind, f"slips = (m == {m0}) & (abs(tau_{c}) - cap * (1.0 + _CAPACITY_RTOL) - _TORQUE_ATOL > 0.0)")
            head = f"inside = ({step}) & ("
            e(ind, f"{head}(((m == {m1}) | (m == -{m1})) & (m * dw_{c} <= 0.0))")
            e(ind, " " * len(head) + f"| ((m == {m2}) & (Fl > _FORCE_ATOL)) | ((m != {m2}) & (Fl <= _FORCE_ATOL)))")
            e(ind, f"need = slips | ((m == {m2}) & closed) | ((m != {m2}) & (not closed)) | inside")
            if one:
                e(ind, "need_b += 1.0 if need else 0.0")
            else:
                e(ind, "need_b |= 1 if need else 0")
                e(ind, "n_flag += 1 if need else 0")
        if not one:
            e(ind, "flag[b] = need_b")

    def store_energy(self, e: _Src, ind: int, pattern: str):
        for c in range(self.ncl):
            e(ind, pattern.format(r=c, v=f"-tau_{c} * dw_{c}"))
        e(ind, pattern.format(r=self.ncl, v="de_s"))
        e(ind, pattern.format(r=self.ncl + 1, v="de_p"))

    def unpack(self, e: _Src):
        e(1, "Minv, Mk = mdl[0], mdl[1]")
        e(1, "sp_ra, sp_rb, sp_k, sp_c, sp_phi0 = mdl[6], mdl[7], mdl[8], mdl[9], mdl[10]")
        e(1, "tq_r = mdl[12]")
        e(1, "cl_ra, cl_rb, cl_irm, cl_rm = mdl[16], mdl[17], mdl[18], mdl[19]")
        e(1, "cl_lp = mdl[23]")
        e(1, "kin_scale = mdl[25]")

    def rk4_function(self, e: _Src, name: str = "_jlt_rk4"):
        """The step member by member: stage 1 from the arrays (the evaluation at the step
        start), then a loop over the stage points 2, 3, 4 with the evaluation written once
        in its body (``_jlt_rk4m`` beside the step across the members: the single-member
        re-steps of the event location)."""
        t = self.t
        nE = self.ncl + 2
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, f"def {name}(P, tu, sig_par, cl_lp, F, dE, b0, b1, t0, h, Q, W, E, oQ, oW, oE, sigh, dsigh, sigl, dsigl,")
        e(0, "             modes, status, negf):")
        e(1, '"""_jl_rk4(..., b0, b1) of this topology: the four stages of a member in one pass (the')
        e(1, "arrays it reads passed one by one, not the kernel's model and work tuples: a tuple")
        e(1, 'element taken out costs a reference count, each call some fifty)."""')
        e(1, "_jlt_signals(t0 + 0.5 * h, sig_par, sigh, dsigh, _NO, tu, b0, b1)")
        e(1, "_jlt_signals(t0 + h, sig_par, sigl, dsigl, _YES, tu, b0, b1)")
        e(1, "w16 = h / 6.0")
        e(1, "w13 = h / 3.0")
        e(1, "hh = 0.5 * h")
        e(1, "for b in range(b0, b1):")
        self.load_params(e, 2)
        self.load_state(e, 2)
        # stage 1: the derivatives of the evaluation the kernel made at the step start
        for d in range(t.ndof):
            e(2, f"f_{d} = F[{d}, b]")
        if t.energy:
            for r in range(nE):
                e(2, f"e0_{r} = E[{r}, b]")
                e(2, f"ke_{r} = dE[{r}, b]")
        self.accumulate(e, 2, "w16", "hh", speeds="w0", first=True)
        # stage points 2 and 3 (midpoint, right-sided signals), 4 (step end, left-sided)
        # (the signal arrays are picked per value, not as a variable: an array variable
        # assigned in the loop costs numba reference counting at every stage)
        e(2, "for st in range(2, 5):")
        for k in range(t.nkin):
            s = t.kin_sig[k]
            e(3, f"ws_{t.ndof + k} = ks_{k} * (sigh[{s}, b] if st < 4 else sigl[{s}, b])")
            e(3, f"aks_{k} = ks_{k} * (dsigh[{s}, b] if st < 4 else dsigl[{s}, b])")
        self.evaluate(e, 3, "s", "(sigh[{0}, b] if st < 4 else sigl[{0}, b])")
        if t.energy:
            self.store_energy(e, 3, "ke_{r} = {v}")
        e(3, "wgt = w13 if st < 4 else w16")
        e(3, "hs = hh if st == 2 else h")
        self.accumulate(e, 3, "wgt", "hs", speeds="ws", first=False)
        for r in range(self.nq):
            e(2, f"oQ[{r}, b] = oq_{r}")
        for d in range(t.ndof):
            e(2, f"oW[{d}, b] = ow_{d}")
        if t.energy:
            for r in range(nE):
                e(2, f"oE[{r}, b] = oe_{r}")
        e(1, "return")
        e(0, "")
        e(0, "")

    def sub_function(self, e: _Src):
        """``_jlt_sub``: the generic ``_jl_sub`` (member b re-stepped by h from state a into
        state o) with this topology's signals, evaluation and member-major step. Unlike the
        generic one it has no ``energy`` switch: with energies on, the trial re-steps of the
        event location (energy off in the generic one) also write the energy rows of o and
        member b's column of dE. Both are scratch there: o's energies are written again by
        the re-step to the located event (or copied from the step end), and dE's column by
        the member's stage-1 evaluation at the step start, before either is read."""
        t = self.t
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, "def _jlt_sub(P, tu, sig_par, cl_lp, kin_sig, kin_scale, ms0, mds0, msh, mdsh, msl, mdsl, AK, F, dE, "
             "sp_tau,")
        e(0, "             b, t0, h, Qa, Wa, Ea, Qo, Wo, Eo, mdw, mtau, modes, status, negf):")
        e(1, '"""_jl_sub of this topology: member b re-stepped by h from (t0, state a) into state o."""')
        e(1, "_jlt_signals(t0, sig_par, ms0, mds0, _NO, tu, b, b + 1)")
        if t.nkin:
            e(1, f"_jl_kin_rows(Wa, AK, ms0, mds0, kin_sig, kin_scale, np.int64({t.ndof}), b, b + 1)")
        e(1, "_jlt_ev1(P, cl_lp, Qa, Wa, AK, modes, ms0, F, mdw, mtau, sp_tau, dE, status, negf, b, b + 1)")
        self.restep(e)
        # the Illinois trials of _jlt_locate: the same re-step from the bracket's start, whose
        # stage-1 evaluation the locate made once (F1, dE1: member b's columns of F and dE
        # after it; every input of it is the same for every trial of the bracket)
        # (inlined: a call passing some twenty arrays costs about a fifth of the trial)
        e(0, "@njit(cache=True, nogil=True, error_model='numpy', inline='always')")
        e(0, "def _jlt_trial(P, tu, sig_par, cl_lp, kin_sig, kin_scale, F1, dE1, msh, mdsh, msl, mdsl, AK, F, dE,")
        e(0, "               b, t0, h, Qa, Wa, Ea, Qo, Wo, Eo, modes, status, negf):")
        e(1, '"""_jlt_sub with its stage-1 evaluation at t0 given (F1, dE1) rather than made again."""')
        e(1, "for r in range(F1.shape[0]):")
        e(2, "F[r, b] = F1[r]")
        e(1, "for r in range(dE1.shape[0]):")
        e(2, "dE[r, b] = dE1[r]")
        self.restep(e)

    def restep(self, e: _Src):
        """The end of ``_jlt_sub`` and ``_jlt_trial`` from the stage-1 evaluation at t0 on: the
        member's RK4 step into state o and o's prescribed rows."""
        e(1, "_jlt_rk4m(P, tu, sig_par, cl_lp, F, dE, b, b + 1, t0, h, Qa, Wa, Ea, Qo, Wo, Eo, msh, mdsh, msl, mdsl,")
        e(1, "          modes, status, negf)")
        if self.t.nkin:
            e(1, f"_jl_kin_rows(Wo, AK, msl, mdsl, kin_sig, kin_scale, np.int64({self.t.ndof}), b, b + 1)")
        e(0, "")
        e(0, "")

    def gval_function(self, e: _Src):
        """``_jlt_gval``: the generic ``_jl_gval`` (event function k of member b) with this
        topology's clutches written out and their constants read from the member's row of P
        (the generic one takes the model tuple, whose arrays' reference counts cost about
        1,200 cycles a call: more than the trial re-step it judges)."""
        t = self.t
        col = {name: i for i, (name, _) in enumerate(self.params())}
        e(0, "@njit(cache=True, nogil=True, error_model='numpy')")
        e(0, "def _jlt_gval(k, b, modes, sig, mdw, mtau, P, cl_lp, wscale):")
        e(1, '"""_jl_gval of this topology: event function k of member b (> 0 before the event)."""')
        e(1, "c = k // 2")
        e(1, "m = modes[c, b]")
        for c in range(self.ncl):
            e(1, f"if c == {c}:")
            e(2, f"Fn = sig[{t.cl_sig[c]}, b]")
            e(2, "if k % 2 == 1:")
            e(3, "return _FORCE_ATOL - Fn if m == 2 else Fn - _FORCE_ATOL")
            e(2, "if m == 1 or m == -1:")
            e(3, f"return m * mdw[{c}, b] + _CROSSING_WTOL * wscale")
            e(2, "if m == 0:")
            e(3, f"cap = P[b, {col[f'pk_{c}']}] * P[b, {col[f'irm_{c}']}] * max(Fn, 0.0) * "
                 f"max(_jl_mu(np.int64({t.cl_law[c]}), cl_lp, np.int64({c}), b, 0.0), 0.0)")
            e(3, f"return -(abs(mtau[{c}, b]) - cap * (1.0 + _CAPACITY_RTOL) - _TORQUE_ATOL)")
            e(2, "return 1.0")
        e(1, "return 1.0")
        e(0, "")
        e(0, "")


# the generic single-member calls of _jl_locate and the generated ones that replace them
_LOCATE_SUBS = (
    (r"_jl_gval\(k, b, modes, (\w+), mdw, mtau, mdl, wscale\)", r"_jlt_gval(k, b, modes, \1, mdw, mtau, P, cl_lp, wscale)"),
    (r"_jl_kin\(mdl, (\w+), AK, (\w+), (\w+), b, b \+ 1\)",
     r"_jl_kin_rows(\1, AK, \2, \3, kin_sig, kin_scale, ndof, b, b + 1)"),
    (r"_jl_sig\(mdl, (\w+), (\w+), (\w+), stack, dstack, (\w+), b, b \+ 1\)",
     r"_jlt_signals(\1, sig_par, \2, \3, \4, tu, b, b + 1)"),
    (r"_jl_ev\(mdl, scr, (\w+), (\w+), AK, \w+, modes, (\w+), F, mdw, mtau, sp_tau, dE, status, _ONE, \w+, negf,"
     r"\s*b, b \+ 1\)",
     r"_jlt_ev1(P, cl_lp, \1, \2, AK, modes, \3, F, mdw, mtau, sp_tau, dE, status, negf, b, b + 1)"),
    # (the state arrays by their names' first letters: the generic argument order Q, W, E, Z)
    (r"_jl_sub\(mdl, scr, wk, ms, b, ([^,]+), ([^,]+), (Q\w*), (W\w*), (E\w*), Z\w*, (Q\w*), (W\w*), (E\w*), Z\w*, "
     r"mdw, mtau, modes, nq,\s*status, \w+, has_dyn, negf\)",
     r"_jlt_sub(P, tu, sig_par, cl_lp, kin_sig, kin_scale, ms0, mds0, msh, mdsh, msl, mdsl, AK, F, dE, sp_tau, b, "
     r"\1, \2, \3, \4, \5, \6, \7, \8, mdw, mtau, modes, status, negf)"),
)
# the Illinois trials re-step from the bracket's start ta with the stage-1 evaluation there
# kept from the locate's own evaluation at ta (the first of its head), not made again: the
# same inputs (member b's state at ta, its modes, the signals and prescribed rows at ta),
# so the same values, at about a third less cost per trial
_EV_AT_TA = "_jlt_ev1(P, cl_lp, Qa, Wa, AK, modes, ms0, F, mdw, mtau, sp_tau, dE, status, negf, b, b + 1)\n"
_LOCATE_TRIAL = (
    ("        " + _EV_AT_TA,
     "        " + _EV_AT_TA + "        for r in range(F1.shape[0]):\n            F1[r] = F[r, b]\n"
     "        for r in range(dE1.shape[0]):\n            dE1[r] = dE[r, b]\n"),
    ("_jlt_sub(P, tu, sig_par, cl_lp, kin_sig, kin_scale, ms0, mds0, msh, mdsh, msl, mdsl, AK, F, dE, sp_tau, "
     "b, ta, tm - ta, Qa, Wa, Ea, Qe, We, Ee, mdw, mtau, modes, status, negf)",
     "_jlt_trial(P, tu, sig_par, cl_lp, kin_sig, kin_scale, F1, dE1, msh, mdsh, msl, mdsl, AK, F, dE, "
     "b, ta, tm - ta, Qa, Wa, Ea, Qe, We, Ee, modes, status, negf)"),
    ("    located = False\n",
     "    located = False\n    F1 = np.empty(F.shape[0])\n    dE1 = np.empty(dE.shape[0])\n"),
)
_LOCATE_HEAD = ("def _jl_locate(mdl, ", "def _jlt_locate(P, tu, mdl, ")
_LOCATE_UNPACK = ("    ms0, mds0, msl, mdsl = ms[0], ms[1], ms[4], ms[5]\n",
                  "    ms0, mds0, msh, mdsh, msl, mdsl = ms[0], ms[1], ms[2], ms[3], ms[4], ms[5]\n"
                  "    sig_par, cl_lp, kin_sig, kin_scale = mdl[28], mdl[23], mdl[24], mdl[25]\n")


def _locate_source(kmod) -> str:
    """``_jl_locate`` of the kernel module with its single-member signals, evaluations and
    re-steps replaced by this topology's (``_jlt_locate``): the same bracketing, Illinois
    iteration and resolution, at the generated kernel's cost per trial step rather than
    the generic one's (a trial re-step of the C180 launch: about 20,000 cycles generic).
    Every generic call must be replaced (a change to them in ``_kernel.py`` stops the
    generator). The Illinois trials then re-step by ``_jlt_trial`` with the stage-1
    evaluation at the bracket's start kept from the locate's own (:data:`_LOCATE_TRIAL`)."""
    text = inspect.getsource(kmod._jl_locate.py_func)
    text = re.sub(r"\A@njit\([^)]*\)\n", "@njit(cache=True, nogil=True)\n", text)
    for old, new in (_LOCATE_HEAD, _LOCATE_UNPACK):
        if text.count(old) != 1:
            raise RuntimeError(f"the kernel's _jl_locate has {text.count(old)} copies of {old!r} (expected 1): "
                               "update judderlab.drivetrain._topology")
        text = text.replace(old, new)
    for pat, rep in _LOCATE_SUBS:
        text, n = re.subn(pat, rep, text)
        if n == 0:
            raise RuntimeError(f"the kernel's _jl_locate has no call {pat!r}: update judderlab.drivetrain._topology")
    left = re.findall(r"\b(_jl_sig|_jl_signals|_jl_ev|_jl_eval|_jl_sub|_jl_rk4|_jl_gval|_jl_kin)\(", text)
    if left:
        raise RuntimeError(f"the kernel's _jl_locate calls {left[0]} in a form the generator does not replace: "
                           "update judderlab.drivetrain._topology")
    for old, new in _LOCATE_TRIAL:
        if text.count(old) != 1:
            raise RuntimeError(f"the generated _jlt_locate has {text.count(old)} copies of {old!r} (expected 1): "
                               "update judderlab.drivetrain._topology")
        text = text.replace(old, new)
    return text


def _switch_pass(text: str) -> str:
    """The switch pass of the template ``_jl_run`` source ``text`` (from :data:`_SWITCH_FIRST`
    up to :data:`_SWITCH_AFTER`), checked against the text ``_jlt_ev`` reproduces: a change
    to it in ``_kernel.py`` stops the generator rather than letting the two differ."""
    import hashlib

    first, after = text.find(_SWITCH_FIRST), text.find(_SWITCH_AFTER)
    block = text[first:after] if 0 <= first < after else ""
    if hashlib.sha256(block.encode("utf-8")).hexdigest() != _SWITCH_SHA256:
        raise RuntimeError("the kernel's _jl_run switch pass is not the one _jlt_ev reproduces: "
                           "update judderlab.drivetrain._topology (_Gen.switch_check, _SWITCH_SHA256)")
    return block


def _run_source(kmod, ev_params: str = "PV") -> str:
    """``_jl_run`` of the kernel module ``kmod`` with its whole-batch calls replaced by the
    generated functions, its switch pass left out (done in ``_jlt_ev``) and the packed
    parameters made before the time loop (each text must occur exactly once);
    ``ev_params``: the packing ``_jlt_ev`` reads (``PV`` the tiles of the evaluation across
    the members, ``P`` member-major)."""
    text = inspect.getsource(kmod._jl_run.py_func)
    for old, new in ((_CALL_EV, f"n_flag = _jlt_ev({ev_params}, n, dsig0, sigl, flag, cl_lp, Q, W, AK, modes, sig0, F, dw0, tau0, "
                                "sp_tau, dE, status, negf, 0, nb)"),
                     (_switch_pass(text), ""),
                     (_CALL_RK4, "_jlt_rk4(PV, tu, sig_par, cl_lp, F, dE, 0, nb, t, dt, Q, W, E, accQ, accW, accE, "
                                 "sigh, dsigh, sigl, dsigl, modes, status, negf)"),
                     (_CALL_SIG, "_jlt_signals(t + dt, sig_par, sig1, dsig1, _NO, tu, 0, nb)"),
                     (_CALL_LOCATE, "_jlt_locate(P, tu, mdl, "),
                     (_CALL_EV1, "_jlt_ev1(P, cl_lp, Q, W, AK, modes, sig0, F, dw0, tau0, sp_tau, dE, status, negf, b, b + 1)"),
                     (_LOOP, "    P, PV = _jlt_pack(mdl, sig_par, nb)\n    tu = _jlt_uniform(sig_par, nb)\n" + _LOOP)):
        n = text.count(old)
        if n != 1:
            raise RuntimeError(f"the kernel's _jl_run has {n} copies of {old!r} (expected 1): "
                               "update judderlab.drivetrain._topology")
        text = text.replace(old, new)
    return text


_SOURCES: dict = {}  # (topology key, kernel module) -> source: a chunked run asks once per chunk


def generated_source(topo: Topology, kmod) -> str:
    """The numba source of the kernel for ``topo``, on the law kernel module ``kmod``
    (:func:`judderlab.drivetrain._kernel.for_registered_laws`). Deterministic: the same
    topology and kernel module give the same text (kept per process: writing it takes
    about 40 ms, a launch Monte Carlo's chunk of 256 launches well under a second of engine)."""
    key = (topo.key(), kmod.__name__, id(kmod))
    text = _SOURCES.get(key)
    if text is None:
        text = _SOURCES[key] = _generated_source(topo, kmod)
    return text


def _generated_source(topo: Topology, kmod) -> str:
    laws = kmod._LAWS
    names = {code: name for name, code in laws.CODES.items()}
    why = unsupported(topo, laws.DYNAMIC)
    if why:
        raise ValueError(f"no generated kernel for this topology: {why}")
    g = _Gen(topo, names, laws.CODES["linear"])
    run = _run_source(kmod, "PV" if g.vector else "P")
    code = kmod._jl_run.py_func.__code__
    names_used = set(code.co_names) | set(kmod._jl_locate.py_func.__code__.co_names)
    # and what the generated functions call (_jlt_gval: the constants of _jl_gval)
    names_used |= {"_jl_on", "_jl_mu", "_jl_kin_rows", "_CROSSING_WTOL", "_CAPACITY_RTOL", "_TORQUE_ATOL",
                   "_FORCE_ATOL", "_ZERO", "_ONE", "_NO", "_YES"}
    used = sorted({n for n in names_used if hasattr(kmod, n)})
    e = _Src()
    e(0, f"# Generated by judderlab.drivetrain._topology for {topo!r}")
    e(0, f"# on {kmod.__name__}; do not edit.")
    e(0, "import math")
    e(0, "")
    e(0, "import numpy as np")
    e(0, "from numba import njit")
    e(0, "")
    e(0, f"from {kmod.__name__} import (")
    for n in used:
        e(1, f"{n},")
    e(0, ")")
    e(0, f"from {kmod.__name__} import _LAWS")
    if g.vector:
        e(0, "from judderlab.drivetrain._tilecopy import tile_get, tile_get_mode, tile_get_ok, tile_put  "
             f"# version {_tilecopy_version()}")
    for code_ in sorted(set(topo.cl_law)):
        if code_ != laws.CODES["linear"]:
            e(0, f"_k_{names[code_]} = _LAWS._k_{names[code_]}")
    e(0, "")
    e(0, "")
    g.pack_function(e)
    g.uniform_function(e)
    g.signals_function(e)
    (g.evv_function if g.vector else g.ev_function)(e)
    g.ev_function(e, switch=False)
    if g.vector:
        g.rk4v_function(e)
        g.rk4_function(e, "_jlt_rk4m")
    else:
        g.rk4_function(e)
        e(0, "_jlt_rk4m = _jlt_rk4")
        e(0, "")
        e(0, "")
    g.sub_function(e)
    g.gval_function(e)
    e(0, _locate_source(kmod))
    e(0, "")
    text = e.text() + "\n" + re.sub(r"\A\s*", "", run)
    return text


def _tilecopy_version() -> str:
    """A digest of :mod:`judderlab.drivetrain._tilecopy`'s source, written into the generated
    text: numba's disk cache of a generated kernel does not see a change to the intrinsics
    it calls, the kernel's name (a digest of its text) then does."""
    import hashlib

    from judderlab.drivetrain import _tilecopy

    return hashlib.sha256(inspect.getsource(_tilecopy).encode("utf-8")).hexdigest()[:16]


def generated_module(topo: Topology, kmod):
    """The generated kernel module for ``topo`` (written to the cache folder by the hash of its
    text and imported, :func:`judderlab._codegen.load_generated`); its ``_jl_run`` takes the
    arguments of the generic one."""
    from judderlab._codegen import load_generated

    return load_generated("topology", generated_source(topo, kmod))


def compiled_on_disk(topo: Topology, kmod) -> bool:
    """Whether the kernel for ``topo`` is already compiled in the cache folder (numba's cache
    of its ``_jl_run`` is there), so that using it costs a load, not a compile."""
    from judderlab._codegen import cache_dir, module_name, numba_cache_folder

    name = module_name("topology", generated_source(topo, kmod))
    try:
        return any(numba_cache_folder(cache_dir()).glob(f"{name}._jl_run-*.nbi"))
    except OSError:
        return False
