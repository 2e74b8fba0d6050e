"""Reference integrator: readable, adaptive, one scenario, every mode switch located.

The equations of motion of the compiled network (clusters of gear-coupled inertias
with diagonal reduced inertia M) are

    M dw/dt = f(t, q, w) + G_S^T lambda,        G_S dw/dt = gamma(t),

where f holds spring-damper, source and sliding-clutch torques, G_S the rows of the
*stuck* clutches' kinematic constraints (w_rel = 0) and lambda their transmitted
torques. Each combination of clutch modes is one such constrained system; it is
integrated with scipy's DOP853 at tight tolerance until an event (a sliding clutch's
w_rel crossing zero, a stuck clutch's torque reaching its static capacity, a normal
force crossing zero) is located in time, then the modes are resolved as in
Modelica's Rotational Clutch and integration restarts. Signal breakpoints (ramp
corners, steps, table points) are integration boundaries.

A clutch with a dynamic friction law (LuGre, Dahl; friction-coefficient form) has no
stick mode: its friction state is appended to the state vector, its torque
-i F_n r_m mu(z, r_m w_rel) acts whenever it is closed, and its state is reset to zero
when it opens. A network with one is integrated by the implicit Radau method (stiff
bristles) at the same tolerances; every other network by DOP853.

The friction coefficient of a static law is clamped at zero, as in the batch kernel: a
law that would go negative at the sliding speed reached (a linear law with a falling
gradient at large slip) gives no torque there rather than one driving the clutch the
wrong way, and the result carries a warning with the lowest value it gave.

This module favours clarity over speed and reads the component dataclasses (signals
and friction laws evaluated by their own functions), so that it is an independent
check of the batched kernel, which reads compiled arrays.
"""

from __future__ import annotations

import numpy as np

from judderlab.drivetrain import signals as sg
from judderlab.drivetrain.components import (
    GROUND,
    MODE_FREE,
    MODE_STUCK,
    Damper,
    SpeedSource,
    SpringDamper,
    TorqueSource,
)
from judderlab.drivetrain.layout import RawLayout, output_count
from judderlab.errors import SimulationError
from judderlab.friction.dynamic import is_dynamic

__all__ = ["ReferenceModel", "integrate_reference", "CAPACITY_RTOL", "TORQUE_ATOL", "CROSSING_WTOL", "FORCE_ATOL"]

#: Relative slack of the static capacity a stuck clutch holds [-]: the constraint
#: torque is solved, not integrated, so it is exact to rounding (~1e-16 relative);
#: 1e-12 keeps a clutch stuck whose torque sits exactly at its capacity.
CAPACITY_RTOL = 1e-12
#: Absolute torque a clutch with zero capacity (F_n = 0, closing on a rising ramp) still
#: holds [N*m]: rounding of a torque that is zero (1e-12 N*m is far below any torque
#: of a rig, ~1e-1 .. 1e4 N*m, and far above the rounding of a zero torque).
TORQUE_ATOL = 1e-12
#: Normal force below which a clutch is open [N] (unless the force is rising from it):
#: 1e-6 N is nothing for any clutch (capacities of micro-N*m) and far above the rounding
#: of a signal that ends at 0 N (a ramp of 1e4 N leaves ~1e-12 of it, 1e-8 N).
FORCE_ATOL = 1e-6
#: Offset of the zero-crossing event of a sliding clutch, relative to the speed scale
#: 1 + max |w| [-]: 1e4 times the rounding of w_rel after a projection (~1e-16 of the
#: speeds), 1e3 below the 1e-9 within which mode resolution treats w_rel as zero.
CROSSING_WTOL = 1e-12


class TieUp(SimulationError):
    """Stuck clutches over-constrain the network (a closed loop of stuck clutches, or two
    paths of them between prescribed nodes): their torques are indeterminate."""


class ReferenceModel:
    """The dynamics of one network, as plain Python over its components."""

    def __init__(self, network, compiled):
        self.net = network
        self.c = compiled
        self.node_map = compiled.node_map
        self.M = compiled.floats["M"]
        self.Mk = compiled.floats["Mk"]
        self.ndof = len(compiled.dof_names)
        self.nkin = len(compiled.kin_names)
        src = {s.node: s for s in network.components if isinstance(s, SpeedSource)}
        self.kin = []  # (speed signal, scale) per kinematic cluster: w_cluster = scale * s(t)
        for root in compiled.kin_names:
            s = next(s for node, s in src.items() if self.node_map[node][1] == compiled.kin_names.index(root)
                     and self.node_map[node][0] == "kin")
            self.kin.append((s.speed, 1.0 / self.node_map[s.node][2]))
        self.springs = []
        for e in network.components:
            if isinstance(e, SpringDamper):
                self.springs.append((e.a, e.b, e.stiffness, e.damping, e.phi_rel0))
            elif isinstance(e, Damper):
                self.springs.append((GROUND, e.node, 0.0, e.damping, 0.0))
        self.sources = [(e.node, e.torque) for e in network.components if isinstance(e, TorqueSource)]
        self.clutches = network.clutches
        self.ncl = len(self.clutches)
        self.layout = RawLayout.of(compiled)
        #: lowest friction coefficient a static law gave while sliding, where it went below
        #: zero (clutch index -> mu [-]); the torque used mu = 0 there (:meth:`evaluate`)
        self.mu_low = {}
        # dynamic friction laws: their states follow the energies in y, per clutch in order
        self.n_base = 2 * self.ndof + self.nkin + self.ncl + 2
        self.dyn = {}  # clutch index -> slice of its friction state in y
        start = self.n_base
        for ci, cl in enumerate(self.clutches):
            if is_dynamic(cl.friction):
                self.dyn[ci] = slice(start, start + cl.friction.n_states)
                start += cl.friction.n_states

    # --- kinematics ------------------------------------------------------------------
    def node(self, name, t, q, w, qk):
        """Angle [rad], speed [rad/s] and prescribed acceleration [rad/s^2] of a node."""
        kind, i, r = self.node_map[name]
        if kind == "dof":
            return r * q[i], r * w[i], 0.0
        if kind == "kin":
            sig, scale = self.kin[i]
            return r * qk[i], r * scale * sg.evaluate(sig, t), r * scale * sg.derivative(sig, t)
        return 0.0, 0.0, 0.0

    def constraint_rows(self, t, q, w, qk, stuck):
        """G (m, ndof), prescribed part of w_rel (m,) and of dw_rel/dt (m,) of stuck clutches."""
        G = np.zeros((len(stuck), self.ndof))
        w_known = np.zeros(len(stuck))
        a_known = np.zeros(len(stuck))
        for row, ci in enumerate(stuck):
            cl = self.clutches[ci]
            for node, sign in ((cl.b, 1.0), (cl.a, -1.0)):
                kind, i, r = self.node_map[node]
                if kind == "dof":
                    G[row, i] += sign * r
                else:
                    _, wn, an = self.node(node, t, q, w, qk)
                    w_known[row] += sign * wn
                    a_known[row] += sign * an
        return G, w_known, a_known

    def capacity(self, ci, t):
        """Static capacity peak * i * F_n * r_m * mu(0) of a clutch at time t. [N*m]"""
        cl = self.clutches[ci]
        F = max(sg.evaluate(cl.normal_force, t), 0.0)
        return cl.peak * cl.surfaces * F * cl.mean_radius * max(float(cl.friction.mu(0.0)), 0.0)

    def hold_excess(self, ci, t, tau):
        """How far a stuck clutch's torque ``tau`` [N*m] is beyond what it holds. [N*m]

        A stuck clutch holds ``|tau| <= capacity * (1 + CAPACITY_RTOL) + TORQUE_ATOL``
        (positive result: it cannot hold). The same threshold is the breakaway event
        function, so a clutch accepted as stuck always starts below its event's zero and
        the breakaway cannot be missed; TORQUE_ATOL lets a closing clutch with zero
        capacity (F_n = 0 on a rising ramp) hold a torque that is zero to rounding.
        """
        return abs(tau) - self.capacity(ci, t) * (1.0 + CAPACITY_RTOL) - TORQUE_ATOL

    # --- dynamics --------------------------------------------------------------------
    def evaluate(self, t, y, modes):
        """Derivative of the state and the element torques for fixed clutch modes."""
        nd, nk = self.ndof, self.nkin
        q, w, qk = y[:nd], y[nd:2 * nd], y[2 * nd:2 * nd + nk]
        f = np.zeros(nd)
        power = [0.0]  # work rate of the sources [W]

        def apply(name, tau):
            kind, i, r = self.node_map[name]
            if kind == "dof":
                f[i] += r * tau
            elif kind == "kin":  # the speed source supplies the reaction
                power[0] -= tau * self.node(name, t, q, w, qk)[1]

        sp_tau = np.zeros(len(self.springs))
        damp_rate = 0.0
        for e, (a, b, k, c, phi0) in enumerate(self.springs):
            pa, wa, _ = self.node(a, t, q, w, qk)
            pb, wb, _ = self.node(b, t, q, w, qk)
            tau = -k * (pb - pa - phi0) - c * (wb - wa)
            sp_tau[e] = tau
            damp_rate += c * (wb - wa) ** 2
            apply(b, tau)
            apply(a, -tau)
        for node, sig in self.sources:
            T = sg.evaluate(sig, t)
            apply(node, T)
            power[0] += T * self.node(node, t, q, w, qk)[1]
        cl_dw = np.zeros(self.ncl)
        cl_tau = np.zeros(self.ncl)
        cl_F = np.zeros(self.ncl)
        dz = np.zeros(y.size - self.n_base)
        for ci, cl in enumerate(self.clutches):
            cl_dw[ci] = self.node(cl.b, t, q, w, qk)[1] - self.node(cl.a, t, q, w, qk)[1]
            cl_F[ci] = sg.evaluate(cl.normal_force, t)
            if ci in self.dyn:
                # dynamic law, friction-coefficient form: mu(z, v) with v = r_m w_rel signed;
                # open (free): no torque and the state held (it was reset to zero on opening)
                if modes[ci] != MODE_FREE:
                    zs = self.dyn[ci]
                    v = cl.mean_radius * cl_dw[ci]
                    mu = cl.friction.force(y[zs], v)
                    dz[zs.start - self.n_base:zs.stop - self.n_base] = cl.friction.state_rate(y[zs], v)
                    tau = -cl.surfaces * max(cl_F[ci], 0.0) * cl.mean_radius * mu
                    cl_tau[ci] = tau
                    apply(cl.b, tau)
                    apply(cl.a, -tau)
            elif modes[ci] in (1, -1):
                v = cl.mean_radius * abs(cl_dw[ci])
                mu = float(cl.friction.mu(v))
                if mu < 0.0:  # clamped at zero, as in the batch kernel; the lowest value is reported
                    self.mu_low[ci] = min(self.mu_low.get(ci, 0.0), mu)
                    mu = 0.0
                tau = -modes[ci] * cl.surfaces * max(cl_F[ci], 0.0) * cl.mean_radius * mu
                cl_tau[ci] = tau
                apply(cl.b, tau)
                apply(cl.a, -tau)
        stuck = [ci for ci in range(self.ncl) if modes[ci] == MODE_STUCK]
        if stuck:
            G, _, a_known = self.constraint_rows(t, q, w, qk, stuck)
            A = (G / self.M) @ G.T
            rhs = -a_known - G @ (f / self.M)
            try:
                lam = np.linalg.solve(A, rhs)
            except np.linalg.LinAlgError:
                names = ", ".join(self.clutches[ci].name for ci in stuck)
                raise TieUp(f"stuck clutches {names} over-constrain the network (tie-up)") from None
            for row, ci in enumerate(stuck):
                cl = self.clutches[ci]
                cl_tau[ci] = lam[row]
                apply(cl.b, lam[row])
                apply(cl.a, -lam[row])
        alpha = f / self.M
        wk = np.array([scale * sg.evaluate(sig, t) for sig, scale in self.kin])
        for k, (sig, scale) in enumerate(self.kin):
            power[0] += self.Mk[k] * scale * sg.derivative(sig, t) * wk[k]
        dy = np.concatenate([w, alpha, wk, -cl_tau * cl_dw, [damp_rate, power[0]], dz])
        return dy, dict(cl_dw=cl_dw, cl_tau=cl_tau, cl_F=cl_F, sp_tau=sp_tau, wk=wk)

    def jacobian(self, t, y, modes):
        """Forward-difference Jacobian of :meth:`evaluate` for the implicit (Radau) solver.

        No derivative depends on the integrated energies, so their columns are zero and
        are not perturbed (scipy's own estimate would grow their steps without bound).
        Step per column sqrt(eps) * max(|y_j|, 1e-6).
        """
        f0 = self.evaluate(t, y, modes)[0]
        J = np.zeros((y.size, y.size))
        e0, e1 = self.n_base - self.ncl - 2, self.n_base
        for j in [*range(e0), *range(e1, y.size)]:
            h = 1.4901161193847656e-08 * max(abs(y[j]), 1e-6)
            yp = y.copy()
            yp[j] += h
            J[:, j] = (self.evaluate(t, yp, modes)[0] - f0) / (yp[j] - y[j])
        return J

    def project(self, t, y, modes):
        """Remove any w_rel of stuck clutches by the momentum-conserving (M-orthogonal) projection."""
        stuck = [ci for ci in range(self.ncl) if modes[ci] == MODE_STUCK]
        if not stuck:
            return y
        nd = self.ndof
        q, w, qk = y[:nd], y[nd:2 * nd], y[2 * nd:2 * nd + self.nkin]
        G, w_known, _ = self.constraint_rows(t, q, w, qk, stuck)
        A = (G / self.M) @ G.T
        try:
            mu = np.linalg.solve(A, G @ w + w_known)
        except np.linalg.LinAlgError:
            names = ", ".join(self.clutches[ci].name for ci in stuck)
            raise TieUp(f"stuck clutches {names} over-constrain the network (tie-up)") from None
        y = y.copy()
        y[nd:2 * nd] = w - (G.T @ mu) / self.M
        return y

    def is_closed(self, ci, t):
        """Normal force on: F_n > FORCE_ATOL, or within it and rising (right-sided: a ramp
        starting at t counts as closing at t; one ending at F_n = 0 a rounding error above
        zero counts as open)."""
        sig = self.clutches[ci].normal_force
        F = sg.evaluate(sig, t)
        return F > FORCE_ATOL or (abs(F) <= FORCE_ATOL and sg.derivative(sig, t) > 0.0)

    def resolve(self, t, y, modes, events, at_crossing=(), at_breakaway=(), at_force=()):
        """Modelica-style mode resolution at time t; returns new modes and (projected) y.

        Parameters
        ----------
        t : float
            time of the resolution. [s]
        y : ndarray
            state at t (angles [rad], speeds [rad/s], energies [J], friction states).
        modes : sequence of int
            clutch modes before the switch (+1, 0, -1, 2).
        events : list
            receives ``(t, clutch name, kind, mode after)`` per switch.
        at_crossing : set of int
            sliding clutches whose w_rel zero crossing was just located.
        at_breakaway : set of int
            stuck clutches whose torque was just located at the static capacity: released
            even if the located root lies a rounding error below it.
        at_force : set of int
            clutches whose normal-force event was just located: a closed one opens, a free
            one closes, even if the located root lies a rounding error on the near side
            of zero (otherwise the event would fire again at once without a switch: the
            stall of a clutch opened by a cosine clamp load).

        Notes
        -----
        As in Modelica's ``Rotational.Interfaces.PartialFriction``: a free clutch that
        closes slips in the direction of w_rel, or is stuck if w_rel is zero (to 1e-9 of
        the speed scale); a sliding clutch whose w_rel reaches zero is stuck; then, one at
        a time and with the network re-solved after each, the stuck clutch whose torque
        most exceeds its static capacity (largest excess in N*m, the batch kernel's rule)
        starts sliding against that torque: after a crossing this is a reversal, after
        closing a slipping close, otherwise a breakaway. A clutch whose force is <= 0 is
        free whatever its mode.
        """
        entry = list(modes)
        modes = list(modes)
        nd = self.ndof
        wscale = 1.0 + float(np.max(np.abs(y[nd:2 * nd]), initial=0.0))
        candidates = {}
        _, aux = self.evaluate(t, y, [MODE_FREE] * self.ncl)
        for ci in range(self.ncl):
            dw = aux["cl_dw"][ci]
            closed = (modes[ci] == MODE_FREE) if ci in at_force else self.is_closed(ci, t)
            if ci in self.dyn:  # no stick mode: only open and close
                if not closed and modes[ci] != MODE_FREE:
                    events.append((t, self.clutches[ci].name, "open", MODE_FREE))
                    y = y.copy()
                    y[self.dyn[ci]] = 0.0  # unloaded bristles
                elif closed and modes[ci] == MODE_FREE:
                    events.append((t, self.clutches[ci].name, "close", 1 if dw >= 0 else -1))
                modes[ci] = 1 if closed else MODE_FREE
                continue
            if not closed:
                if modes[ci] != MODE_FREE:
                    events.append((t, self.clutches[ci].name, "open", MODE_FREE))
                modes[ci] = MODE_FREE
            elif modes[ci] == MODE_FREE:
                if abs(dw) > 1e-9 * wscale:
                    modes[ci] = 1 if dw > 0 else -1
                    events.append((t, self.clutches[ci].name, "close", modes[ci]))
                else:
                    modes[ci] = MODE_STUCK
                    candidates[ci] = "close"
            elif modes[ci] in (1, -1) and (ci in at_crossing or modes[ci] * dw <= 1e-9 * wscale):
                candidates[ci] = "crossing"
                modes[ci] = MODE_STUCK
        for _ in range(self.ncl + 1):
            y = self.project(t, y, modes)
            _, aux = self.evaluate(t, y, modes)
            worst, worst_excess = None, 0.0
            for ci in range(self.ncl):
                if modes[ci] == MODE_STUCK and ci not in self.dyn:
                    excess = self.hold_excess(ci, t, aux["cl_tau"][ci])
                    # a located breakaway releases down to 1e-9 of the capacity below the
                    # threshold (the root finder's rounding in the torque), anything else
                    # only beyond it
                    limit = -1e-9 * self.capacity(ci, t) - TORQUE_ATOL if ci in at_breakaway else 0.0
                    if excess > limit and (worst is None or excess > worst_excess):
                        worst, worst_excess = ci, excess
            if worst is None:
                break
            modes[worst] = -1 if aux["cl_tau"][worst] > 0 else 1
            why = candidates.pop(worst, None)
            if why == "crossing" and modes[worst] == entry[worst]:
                continue  # w_rel within rounding of zero and slipping on the same way: no switch
            kind = "reverse" if why == "crossing" else "close" if why == "close" else "breakaway"
            events.append((t, self.clutches[worst].name, kind, modes[worst]))
        for ci, why in candidates.items():
            # closing at zero slip is one switch (free -> stuck), as in the kernel
            events.append((t, self.clutches[ci].name, "close" if why == "close" else "stick", MODE_STUCK))
        return modes, y

    def event_functions(self, modes, speed_limit, y=None):
        """scipy event functions for the current modes (all terminal); tags say which.

        Per static-law clutch: sliding (+-1) - w_rel crossing zero, offset by
        ``CROSSING_WTOL`` times the speed scale (1 + max |w| of ``y``) to the far side,
        so that a clutch that has just started sliding from w_rel = 0 (breakaway,
        reversal) does not fire on the rounding of w_rel at its start; stuck - the
        torque reaching the static capacity (:meth:`hold_excess` = 0); every clutch -
        the normal force falling to or rising past ``FORCE_ATOL`` (closed / free). Plus
        one event for any speed beyond ``speed_limit`` [rad/s].
        """
        nd = self.ndof
        wscale = 1.0 if y is None else 1.0 + float(np.max(np.abs(y[nd:2 * nd]), initial=0.0))
        eps = CROSSING_WTOL * wscale
        funcs, tags = [], []

        def add(fn, direction, tag):
            fn.terminal = True
            fn.direction = direction
            funcs.append(fn)
            tags.append(tag)

        for ci, cl in enumerate(self.clutches):
            m = modes[ci]
            if ci in self.dyn:
                pass  # no slip/stick switching; only the normal-force events below
            elif m in (1, -1):
                add(lambda t, y, ci=ci, m=m: self._dw(ci, t, y) + m * eps, -m, ("crossing", ci))
            elif m == MODE_STUCK:
                add(lambda t, y, ci=ci: self.hold_excess(ci, t, self.evaluate(t, y, modes)[1]["cl_tau"][ci]),
                    1, ("breakaway", ci))
            sig = cl.normal_force
            # the force events cross FORCE_ATOL, where is_closed switches: a force that comes
            # to rest at exactly 0 (a ramp or table ending there) is then a clear crossing,
            # not a function flat at its root (whose located "root" is anywhere in the step)
            if m == MODE_FREE:
                add(lambda t, y, sig=sig: sg.evaluate(sig, t) - FORCE_ATOL, 1, ("force", ci))
            else:
                add(lambda t, y, sig=sig: sg.evaluate(sig, t) - FORCE_ATOL, -1, ("force", ci))
        add(lambda t, y: float(np.max(np.abs(y[nd:2 * nd]), initial=0.0)) - speed_limit, 1, ("diverged", -1))
        return funcs, tags

    def _dw(self, ci, t, y):
        nd = self.ndof
        q, w, qk = y[:nd], y[nd:2 * nd], y[2 * nd:2 * nd + self.nkin]
        cl = self.clutches[ci]
        return self.node(cl.b, t, q, w, qk)[1] - self.node(cl.a, t, q, w, qk)[1]

    def initial_state(self):
        f = self.c.floats
        ncl = self.ncl
        n_dyn = sum(s.stop - s.start for s in self.dyn.values())
        return np.concatenate([f["q0"], f["w0"], f["kin_phi0"], np.zeros(ncl + 2 + n_dyn)])

    def raw_row(self, t, y, modes):
        _, aux = self.evaluate(t, y, modes)
        nd, nk = self.ndof, self.nkin
        ncl = self.ncl
        modes = list(modes)
        for ci in self.dyn:  # a dynamic clutch reports the sign of w_rel while closed
            if modes[ci] != MODE_FREE:
                modes[ci] = 1 if aux["cl_dw"][ci] >= 0 else -1
        return np.concatenate([
            y[:2 * nd + nk], aux["wk"], aux["cl_dw"], aux["cl_tau"], np.asarray(modes, dtype=float),
            aux["cl_F"], aux["sp_tau"], y[2 * nd + nk:2 * nd + nk + ncl + 2],
        ])


def integrate_reference(network, compiled, t_end, output_interval, *, rtol=1e-10, atol=1e-10,
                        max_events=100_000, speed_limit=1e5, states=None):
    """Integrate one network with located mode switches.

    A network without dynamic friction laws is integrated by DOP853 (explicit, order 8).
    One with a LuGre or Dahl clutch is integrated by scipy's implicit Radau method
    (order 5, same ``rtol``, ``atol``): the bristle dynamics are stiff (eigenvalues up to
    ~ i F_n r_m^2 sigma0 / J and sigma0 |v| / g(v)), where an explicit method would be
    held to tiny steps by stability rather than accuracy.

    ``states``, if a dict, receives ``"method"``, ``"warnings"`` (a list of str: per
    clutch whose static law gave mu < 0 while sliding, the lowest value; mu was clamped
    at 0 there, as in the batch kernel, whose warning text it shares) and, per dynamic
    clutch, ``"<clutch>.z"`` (LuGre bristle deflection [m]) or ``"<clutch>.mu_state"``
    (Dahl's friction coefficient [-]) as ``(unit, values at the output times)``.

    Returns
    -------
    t : ndarray (n_out,) [s]
    raw : ndarray (n_out, n_var) in :class:`~judderlab.drivetrain.layout.RawLayout` order
    events : list of (time [s], clutch name, kind, mode after)
    status : str ("ok", "diverged", "tie-up", "too-many-events", "failed")
    message : str
    """
    from scipy.integrate import solve_ivp

    from judderlab.drivetrain.network import signal_list

    model = ReferenceModel(network, compiled)
    n_out = output_count(t_end, output_interval)
    t_out = np.arange(n_out) * output_interval
    bps = sorted({b for s in signal_list(network) for b in sg.breakpoints(s) if 0.0 < b < t_end})
    edges = [0.0, *bps, t_end]
    events: list = []
    y = model.initial_state()
    pieces = []  # (t0, t1, dense solution, modes)
    status, message = "ok", ""
    t = 0.0
    try:
        modes, y = model.resolve(0.0, y, [MODE_FREE] * model.ncl, events)
    except TieUp as exc:
        status, message, modes = "tie-up", f"{exc} at t = 0 s", [MODE_FREE] * model.ncl
    stalled, t_last_event = 0, -1.0
    max_step = max(output_interval, 1e-6) * 10
    method = "Radau" if model.dyn else "DOP853"
    implicit = {}
    for seg in range(len(edges) - 1):
        if status != "ok":
            break
        t_stop = edges[seg + 1]
        if seg > 0:
            try:
                modes, y = model.resolve(t, y, modes, events)
            except TieUp as exc:
                status, message = "tie-up", f"{exc} at t = {t:.6g} s"
                break
        while t < t_stop and status == "ok":
            funcs, tags = model.event_functions(modes, speed_limit, y)
            if model.dyn:
                implicit = {"jac": lambda tt, yy, modes=modes: model.jacobian(tt, yy, modes)}
            try:
                sol = solve_ivp(lambda tt, yy: model.evaluate(tt, yy, modes)[0], (t, t_stop), y,
                                method=method, rtol=rtol, atol=atol, events=funcs,
                                dense_output=True, max_step=max_step, **implicit)
            except TieUp as exc:
                status, message = "tie-up", f"{exc} after t = {t:.6g} s"
                break
            except SimulationError as exc:
                status, message = "failed", str(exc)
                break
            if sol.status == -1:
                status, message = "failed", f"integration failed at t = {sol.t[-1]:.6g} s: {sol.message}"
                break
            t_new = float(sol.t[-1])
            pieces.append((t, t_new, sol.sol, list(modes)))
            y = sol.y[:, -1].copy()
            t = t_new
            if sol.status == 1 and t_stop - t <= 1e-12 * max(1.0, t_stop):
                # an event a rounding error before a segment end is a signal jumping there
                # (a step on a breakpoint); the resolution at the next segment start handles it
                t = t_stop
            elif sol.status == 1:
                fired = [i for i, te in enumerate(sol.t_events) if len(te)]
                if any(tags[i][0] == "diverged" for i in fired):
                    status, message = "diverged", f"speeds exceed {speed_limit:g} rad/s at t = {t:.6g} s"
                    break
                crossing = {tags[i][1] for i in fired if tags[i][0] == "crossing"}
                breakaway = {tags[i][1] for i in fired if tags[i][0] == "breakaway"}
                force = {tags[i][1] for i in fired if tags[i][0] == "force"}
                # clutches with the same clamp-load signal, on the same side (closed or free),
                # cross together: scipy reports one of the coinciding events, and the other,
                # then a rounding error before its threshold, would switch back at once
                # (an open / close loop of two clutches sharing a ramp to 0 N)
                force |= {cj for cj in range(model.ncl) for ci in tuple(force) if cj not in force
                          and model.clutches[cj].normal_force == model.clutches[ci].normal_force
                          and (modes[cj] == MODE_FREE) == (modes[ci] == MODE_FREE)}
                before = list(modes)
                try:
                    modes, y = model.resolve(t, y, modes, events, at_crossing=crossing, at_breakaway=breakaway,
                                             at_force=force)
                except TieUp as exc:
                    status, message = "tie-up", f"{exc} at t = {t:.6g} s"
                    break
                # a backstop: every located event switches a mode (see resolve), so a run of
                # events at one instant without a switch means the event functions and the
                # resolution disagree; stop and name them rather than loop
                stalled = stalled + 1 if (modes == before and t - t_last_event <= 1e-12 * max(1.0, t)) else 0
                t_last_event = t
                if len(events) > max_events:
                    status, message = "too-many-events", f"more than {max_events} mode switches by t = {t:.6g} s"
                elif stalled > 50:
                    what = ", ".join(f"{tags[i][0]} of {model.clutches[tags[i][1]].name}" if tags[i][1] >= 0
                                     else tags[i][0] for i in fired)
                    status, message = "failed", (f"mode switching stalled at t = {t:.9g} s: events ({what}) fire "
                                                 f"without changing any clutch mode (modes {modes})")
            if not np.all(np.isfinite(y)):
                status, message = "diverged", f"state is not finite at t = {t:.6g} s"
        if status != "ok":
            break
    if status == "ok" and pieces:
        # switches due exactly at the end time (a clamp load rising through zero there) are
        # resolved as at every segment start, so the last output row shows them - as the
        # batch kernel's does, which resolves at every step point including the last; a
        # zero-length piece carries the new modes (and the projected state, if one sticks)
        try:
            end_modes, y_end = model.resolve(t, y, modes, events)
        except TieUp as exc:
            status, message = "tie-up", f"{exc} at t = {t:.6g} s"
        else:
            if end_modes != modes:
                pieces.append((t, t, lambda tt, y_end=y_end: y_end, list(end_modes)))
    # sample the pieces at the output times (a time on a piece boundary takes the later piece)
    rows, times, zrows = [], [], []
    k = 0
    for i, (t0, t1, dense, pm) in enumerate(pieces):
        last = i == len(pieces) - 1
        while k < n_out and (t_out[k] < t1 or (last and t_out[k] <= t1 + 1e-12)):
            if t_out[k] >= t0 - 1e-12:
                yk = dense(t_out[k])
                rows.append(model.raw_row(t_out[k], yk, pm))
                if model.dyn:
                    zrows.append(yk)
                times.append(t_out[k])
            k += 1
    raw = np.asarray(rows).reshape(len(rows), model.layout.size)
    if states is not None:
        states["method"] = method
        states["warnings"] = [f"clutch {model.clutches[ci].name}: its friction law gave mu down to {mu:.3g} at the "
                              "sliding speeds reached; mu was clamped at 0 there" for ci, mu in sorted(model.mu_low.items())]
        for ci, zs in model.dyn.items():
            cl = model.clutches[ci]
            name, unit = (f"{cl.name}.z", "m") if cl.friction.kind == "lugre" else (f"{cl.name}.mu_state", "-")
            states[name] = (unit, np.asarray([z[zs.start] for z in zrows], dtype=float))
    return np.asarray(times), raw, events, status, message

