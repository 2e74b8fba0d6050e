"""Linearisation of a drivetrain network about a slipping (or stuck, or open) state.

For fixed clutch states the network's equations of motion are linear apart from the
sliding clutches' friction torque ``-sgn(w_rel) i F_n(t) r_m mu(r_m |w_rel|)``. About an
operating sliding speed v_op its derivative with respect to ``w_rel`` is
``-i F_n(t) r_m^2 mu'(v_op)`` whatever the slip direction (sgn^2 = 1), so a slipping
clutch acts as a viscous damper of coefficient

    c_clutch = i F_n(t) r_m^2 mu'(v_op)  [N m s/rad]                          (1)

between its two nodes (docs/thesis.md, Maucher's driveline and the judder bench: a falling mu, mu' < 0, *removes*
damping). The constant part of the friction torque only shifts the equilibrium and
does not enter the linear model.

Clutch states
-------------
``"slipping"``  the clutch slides at the operating sliding speed and contributes the
                damper (1); a normal force F_n(t) <= 0 contributes nothing.
``"stuck"``     the clutch transmits whatever torque keeps ``w_rel = 0``: its two nodes
                are merged into one degree of freedom (like a gear of ratio 1). Its
                friction is never linearised - the known pitfall: mu'(0) of a stuck
                clutch is meaningless, the clutch is a rigid link.
``"open"``      the clutch transmits nothing.

Default states (``clutch_states`` None or a clutch missing from it): ``"open"`` if
F_n(time) <= 0; otherwise ``"slipping"`` if the operating sliding speed is > 0 and
``"stuck"`` if it is 0.

Default operating sliding speed (``sliding_speed`` None or a clutch missing from it):
v_op = r_m |w_b - w_a| with the node speeds of the operating point: prescribed nodes at
their speed source's value at ``time``, free nodes at their initial speed ``w0`` (gear
factors applied). On the bench (disc starting at rest, motor at 500 rpm) this is
r_m * omega_motor = 4.42 m/s, the bench's operating point (thesis §5.4).

Degrees of freedom: nodes joined by gears and by stuck clutches are merged into rigid
clusters (``phi_node = factor * q_cluster``); a cluster holding ground, a fixed node or
a speed-source node has a prescribed motion and no perturbation, so it is not a degree
of freedom. The reduced matrices are

    M = diag(sum J_n factor_n^2),  K = sum k g g^T,  C = sum c g g^T            (2)

over every spring-damper, damper and slipping clutch with its connection vector ``g``
(``+factor_b`` at b's cluster, ``-factor_a`` at a's), and the linear model is
``M q'' + C q' + K q = 0``.

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010; see docs/thesis.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from judderlab.errors import ModelError
from judderlab.validate import check_number

__all__ = [
    "CLUTCH_STATES",
    "LinearModel",
    "Mode",
    "linear_modes",
    "linearize",
    "modes_of",
]

CLUTCH_STATES = ("slipping", "stuck", "open")
ClutchState = Literal["slipping", "stuck", "open"]


@dataclass(frozen=True)
class Mode:
    """One eigenmode of a linear model.

    Attributes
    ----------
    eigenvalue : complex
        lambda of the state matrix (the one with Im >= 0 of a conjugate pair). [1/s]
    frequency_hz : float
        undamped natural frequency |lambda| / (2 pi). [Hz]
    damped_frequency_hz : float
        Im(lambda) / (2 pi); 0 for a real (non-oscillating) eigenvalue. [Hz]
    damping_ratio : float
        -Re(lambda) / |lambda| [-]; < 0 for an unstable mode; +-1 for a real eigenvalue.
    shape : dict of str -> complex
        angle of every node (not ground) per unit modal amplitude, scaled so that the
        largest entry is 1 (real, positive); prescribed nodes are 0. [rad/rad]
    """

    eigenvalue: complex
    frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    shape: dict = field(compare=False)

    @property
    def growth_rate(self) -> float:
        """Re(lambda): > 0 grows, < 0 decays. [1/s]"""
        return float(self.eigenvalue.real)

    @property
    def stable(self) -> bool:
        return self.eigenvalue.real < 0

    def to_dict(self) -> dict:
        """JSON-friendly form (complex numbers as [re, im])."""
        return {
            "frequency_hz": self.frequency_hz,
            "damped_frequency_hz": self.damped_frequency_hz,
            "damping_ratio": self.damping_ratio,
            "growth_rate_per_s": self.growth_rate,
            "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
            "shape": {k: [v.real, v.imag] for k, v in self.shape.items()},
        }


@dataclass(frozen=True)
class LinearModel:
    """``M q'' + C q' + K q = 0`` over the independent degrees of freedom.

    Attributes
    ----------
    dof_names : list of str
        the root node of each degree of freedom (a rigid cluster of nodes).
    M, C, K : ndarray (n, n)
        inertia [kg m^2], damping [N m s/rad] and stiffness [N m/rad] matrices.
    node_map : dict of str -> (int, float)
        node -> (degree-of-freedom index or -1 for a prescribed node, factor) with
        phi_node = factor * q[index].
    clutch_states : dict of str -> str
        the state used for every clutch and brake.
    sliding_speeds : dict of str -> float
        operating sliding speed v_op of every slipping clutch. [m/s]
    clutch_damping : dict of str -> float
        c = i F_n r_m^2 mu'(v_op) of every slipping clutch, Eq. (1). [N m s/rad]
    clutch_factor : dict of str -> float
        i F_n(time) r_m^2 of every slipping clutch (damping per unit gradient).
        [N m s/rad per s/m]
    clutch_vectors : dict of str -> ndarray (n,)
        connection vector g of every slipping clutch (its damper is c g g^T).
    time : float
        the time at which normal forces and speed sources were evaluated. [s]
    """

    dof_names: list
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    node_map: dict
    clutch_states: dict
    sliding_speeds: dict
    clutch_damping: dict
    clutch_factor: dict
    clutch_vectors: dict
    time: float

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    def state_matrix(self, C=None) -> np.ndarray:
        """A of x' = A x with x = (q, q'); ``C`` replaces the damping matrix if given."""
        n = self.n_dof
        C = self.C if C is None else C
        Minv = np.diag(1.0 / np.diag(self.M))
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -Minv @ self.K
        A[n:, n:] = -Minv @ C
        return A

    def damping_with_slope(self, slopes: Mapping[str, float]) -> np.ndarray:
        """C with the gradient mu' of the named slipping clutches replaced. [N m s/rad]

        slopes : clutch name -> friction gradient [s/m] to use instead of mu'(v_op).
        """
        C = self.C.copy()
        for name, s in slopes.items():
            if name not in self.clutch_vectors:
                raise ModelError(f"'{name}' is not a slipping clutch of this linear model "
                                 f"(slipping: {sorted(self.clutch_vectors)})", field=name)
            g = self.clutch_vectors[name]
            C += (self.clutch_factor[name] * float(s) - self.clutch_damping[name]) * np.outer(g, g)
        return C


# ----------------------------------------------------------------------------------------
class _Rigid:
    """Union-find over nodes with factors: phi_node = factor * phi_root."""

    def __init__(self, nodes):
        self.parent = {n: (n, 1.0) for n in nodes}

    def find(self, n):
        p, f = self.parent[n]
        if p == n:
            return n, 1.0
        root, fr = self.find(p)
        self.parent[n] = (root, f * fr)
        return root, f * fr

    def link(self, a, b, ratio, what):
        """Impose phi_a = ratio * phi_b."""
        ra, fa = self.find(a)
        rb, fb = self.find(b)
        # phi_a = fa q_ra, phi_b = fb q_rb  ->  fa q_ra = ratio fb q_rb
        if ra == rb:
            if not math.isclose(fa, ratio * fb, rel_tol=1e-9):
                raise ModelError("this rigid link closes a loop with inconsistent ratios: "
                                 "the network is over-constrained (tie-up)", field=what)
            return
        self.parent[rb] = (ra, fa / (ratio * fb))


def _node_names(network):
    from judderlab.drivetrain.components import GROUND, Fixed, Inertia, SpeedSource

    nodes = [GROUND]
    for c in network.components:
        if isinstance(c, (Inertia, Fixed)):
            nodes.append(c.name)
        elif isinstance(c, SpeedSource) and c.node not in nodes:
            nodes.append(c.node)
    return nodes


def _operating_speeds(network, time):
    """Node speeds of the operating point [rad/s]: sources at ``time``, free nodes at w0."""
    from judderlab.drivetrain.network import compile_network
    from judderlab.drivetrain.signals import evaluate

    comp = compile_network(network)
    f = comp.floats
    kin_speed = [evaluate(src.speed, time) for src in _sources_by_root(network, comp)]
    speeds = {}
    for node, (kind, idx, factor) in comp.node_map.items():
        if kind == "dof":
            speeds[node] = factor * float(f["w0"][idx])
        elif kind == "kin":
            speeds[node] = factor * kin_speed[idx] * float(f["kin_scale"][idx])
        else:
            speeds[node] = 0.0
    return speeds


def _sources_by_root(network, comp):
    from judderlab.drivetrain.components import SpeedSource

    by_node = {c.node: c for c in network.components if isinstance(c, SpeedSource)}
    out = []
    for root in comp.kin_names:
        members = [n for n, (kind, idx, _) in comp.node_map.items()
                   if kind == "kin" and comp.kin_names[idx] == root]
        out.append(next(by_node[n] for n in members if n in by_node))
    return out


def coupling_vector(node_map, n: int, a: str, b: str) -> np.ndarray:
    """How an element between nodes a and b sees the degrees of freedom: g (n,) with
    g[dof of b] += ratio of b and g[dof of a] -= ratio of a, so that g . theta is the
    element's twist theta_b - theta_a (a prescribed or grounded node contributes nothing).

    ``node_map``: node -> (dof index or -1, ratio), as :attr:`LinearModel.node_map`.
    """
    g = np.zeros(n)
    ja, ra = node_map[a]
    jb, rb = node_map[b]
    if jb >= 0:
        g[jb] += rb
    if ja >= 0:
        g[ja] -= ra
    return g


def linearize(
    network,
    *,
    clutch_states: Mapping[str, ClutchState] | None = None,
    sliding_speed: Mapping[str, float] | None = None,
    time: float = 0.0,
) -> LinearModel:
    """Linearise a network about its operating point with fixed clutch states.

    Parameters
    ----------
    network : judderlab.drivetrain.Network
    clutch_states : dict of clutch name -> "slipping" | "stuck" | "open", optional
        see the module docstring for the meaning of each state and the default.
    sliding_speed : dict of clutch name -> float, optional
        operating sliding speed v_op at the mean radius of slipping clutches [m/s];
        default r_m |w_b - w_a| at the operating point (module docstring).
    time : float
        when normal forces and speed sources are evaluated. [s]

    Returns
    -------
    LinearModel
        M, C, K over the independent degrees of freedom, Eq. (2) of the module.

    Raises
    ------
    ModelError
        an unknown clutch name or state, a negative sliding speed, or stuck clutches
        that over-constrain the network (both sides prescribed, or a rigid loop).
    """
    from judderlab.drivetrain.components import (
        GROUND,
        Damper,
        Fixed,
        Gear,
        Inertia,
        SpeedSource,
        SpringDamper,
    )
    from judderlab.drivetrain.signals import evaluate

    check_number(time, "time", what="a finite time in s")
    clutches = network.clutches
    names = [c.name for c in clutches]
    states_in = dict(clutch_states or {})
    speeds_in = dict(sliding_speed or {})
    for key, what in ((states_in, "clutch_states"), (speeds_in, "sliding_speed")):
        for name in key:
            if name not in names:
                raise ModelError(f"no clutch or brake '{name}' in the network (clutches: {names})",
                                 field=f"{what}.{name}")
    for name, st in states_in.items():
        if st not in CLUTCH_STATES:
            raise ModelError(f"expected a clutch state in {CLUTCH_STATES}, got {st!r}",
                             field=f"clutch_states.{name}")
    for name, v in speeds_in.items():
        check_number(v, "sliding_speed", nonnegative=True, what="a sliding speed", unit="m/s",
                     field=f"sliding_speed.{name}")

    node_speed = _operating_speeds(network, time)
    states, v_op, F_n = {}, {}, {}
    for c in clutches:
        F_n[c.name] = float(evaluate(c.normal_force, time))
        v_default = c.mean_radius * abs(node_speed[c.b] - node_speed[c.a])
        v_op[c.name] = float(speeds_in.get(c.name, v_default))
        if c.name in states_in:
            states[c.name] = states_in[c.name]
        elif F_n[c.name] <= 0:
            states[c.name] = "open"
        else:
            states[c.name] = "slipping" if v_op[c.name] > 0 else "stuck"

    nodes = _node_names(network)
    rigid = _Rigid(nodes)
    for comp in network.components:
        if isinstance(comp, Gear):
            rigid.link(comp.a, comp.b, comp.ratio, comp.name)
    for c in clutches:
        if states[c.name] == "stuck":
            rigid.link(c.a, c.b, 1.0, c.name)

    prescribed = {GROUND} | {c.name for c in network.components if isinstance(c, Fixed)}
    prescribed |= {c.node for c in network.components if isinstance(c, SpeedSource)}
    roots_prescribed: dict = {}
    for n in nodes:
        root, _ = rigid.find(n)
        if n in prescribed:
            roots_prescribed.setdefault(root, []).append(n)
    for root, members in roots_prescribed.items():
        if len(members) > 1:
            kin = [m for m in members if m != GROUND]
            if len(kin) > 1 or (kin and GROUND in members):
                stuck = [c.name for c in clutches if states[c.name] == "stuck"]
                raise ModelError(f"stuck clutches {stuck} join the prescribed nodes {sorted(members)}: "
                                 "over-constrained (tie-up)", field="clutch_states")

    dof_roots = []
    for n in nodes:
        root, _ = rigid.find(n)
        if root not in roots_prescribed and root not in dof_roots:
            dof_roots.append(root)
    node_map = {}
    for n in nodes:
        root, factor = rigid.find(n)
        node_map[n] = (dof_roots.index(root) if root in dof_roots else -1, factor)

    n = len(dof_roots)
    M = np.zeros(n)
    for comp in network.components:
        if isinstance(comp, Inertia):
            j, r = node_map[comp.name]
            if j >= 0:
                M[j] += comp.J * r * r
    if np.any(M <= 0):
        bad = [dof_roots[j] for j in np.flatnonzero(M <= 0)]
        raise ModelError(f"degrees of freedom {bad} have no inertia: the linear model is singular",
                         field="network")

    def vector(a, b):
        return coupling_vector(node_map, n, a, b)

    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for comp in network.components:
        if isinstance(comp, SpringDamper):
            g = vector(comp.a, comp.b)
            K += comp.stiffness * np.outer(g, g)
            C += comp.damping * np.outer(g, g)
        elif isinstance(comp, Damper):
            g = vector(GROUND, comp.node)
            C += comp.damping * np.outer(g, g)

    damping, factor, vectors, speeds = {}, {}, {}, {}
    for c in clutches:
        if states[c.name] != "slipping":
            continue
        g = vector(c.a, c.b)
        fac = c.surfaces * max(F_n[c.name], 0.0) * c.mean_radius**2
        slope = float(np.asarray(c.friction.dmu_dv(v_op[c.name])))
        damping[c.name] = fac * slope
        factor[c.name] = fac
        vectors[c.name] = g
        speeds[c.name] = v_op[c.name]
        C += fac * slope * np.outer(g, g)

    return LinearModel(dof_names=dof_roots, M=np.diag(M), C=C, K=K, node_map=node_map,
                       clutch_states=states, sliding_speeds=speeds, clutch_damping=damping,
                       clutch_factor=factor, clutch_vectors=vectors, time=float(time))


# ----------------------------------------------------------------------------------------
def _rigid_tol(lam):
    # a k-fold zero eigenvalue (a rigid body: defective, q = a + b t) splits numerically
    # into eigenvalues of size ~ eps^(1/k) * scale; 1e-6 of the largest |lambda| covers
    # k <= 2 with margin and k = 3 (seen on vehicle chains) - a mode that slow (a time
    # constant 1e6 times the fastest one) is rigid for any practical purpose
    scale = float(np.max(np.abs(lam), initial=0.0))
    return 1e-6 * max(scale, 1.0)


def eigenvalues(model: LinearModel, C=None) -> np.ndarray:
    """Eigenvalues of the state matrix, rigid-body ones (|lambda| ~ 0) removed. [1/s]"""
    if model.n_dof == 0:
        return np.zeros(0, dtype=complex)
    lam = np.linalg.eigvals(model.state_matrix(C))
    return lam[np.abs(lam) > _rigid_tol(lam)]


def modes_of(model: LinearModel, C=None) -> list[Mode]:
    """The modes of a linear model, sorted by undamped natural frequency.

    Conjugate pairs give one mode (the eigenvalue with Im > 0); every real eigenvalue is
    a mode of its own (damped frequency 0). Rigid-body eigenvalues (|lambda| below 1e-6
    of the largest) are excluded.
    """
    n = model.n_dof
    if n == 0:
        return []
    lam, vec = np.linalg.eig(model.state_matrix(C))
    tol = _rigid_tol(lam)
    out = []
    nodes = [k for k in model.node_map if k != "ground"]
    for i, li in enumerate(lam):
        if abs(li) <= tol or li.imag < -tol * 1e-3:
            continue
        if abs(li.imag) <= 1e-12 * abs(li):
            li = complex(li.real, 0.0)
        q = vec[:n, i]
        shape = {}
        for node in nodes:
            j, r = model.node_map[node]
            shape[node] = complex(r * q[j]) if j >= 0 else 0j
        big = max(shape.values(), key=abs)
        if abs(big) > 0:
            shape = {k: v / big for k, v in shape.items()}
        mag = abs(li)
        out.append(Mode(eigenvalue=complex(li), frequency_hz=float(mag / (2 * math.pi)),
                        damped_frequency_hz=float(abs(li.imag) / (2 * math.pi)),
                        damping_ratio=float(-li.real / mag), shape=shape))
    out.sort(key=lambda m: (m.frequency_hz, m.damping_ratio))
    return out


def linear_modes(
    network,
    *,
    clutch_states: Mapping[str, ClutchState] | None = None,
    sliding_speed: Mapping[str, float] | None = None,
    time: float = 0.0,
) -> list[Mode]:
    """Eigenmodes of a network linearised about its operating point.

    Parameters are those of :func:`linearize` (clutch states "slipping", "stuck",
    "open"; operating sliding speeds [m/s]; evaluation time [s]).

    Returns
    -------
    list of Mode
        sorted by undamped natural frequency; rigid-body modes (lambda ~ 0) excluded.

    Examples
    --------
    >>> from judderlab.bench.preset import bench_network
    >>> from judderlab.friction.laws import LinearFriction
    >>> net = bench_network(LinearFriction(0.5, -0.003), normal_force=1800.0)
    >>> round(linear_modes(net)[0].frequency_hz, 2)
    8.51
    """
    return modes_of(linearize(network, clutch_states=clutch_states, sliding_speed=sliding_speed, time=time))
