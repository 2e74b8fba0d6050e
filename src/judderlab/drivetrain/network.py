"""Network validation and compilation to arrays.

A :class:`Network` is a validated collection of components. Compilation merges nodes
joined by ideal gears into *clusters* (one degree of freedom each, node angle =
factor * cluster angle), marks clusters driven by a speed source as *kinematic* and the
cluster holding ground as *fixed*, and lays every element out as arrays the integrators
read. Because gear clusters are rigid, the reduced inertia matrix is diagonal:
M_k = sum over nodes of J_n * factor_n^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, is_dataclass, replace

import numpy as np

from judderlab.drivetrain import signals as sg
from judderlab.drivetrain.components import (
    GROUND,
    Brake,
    Clutch,
    Damper,
    Fixed,
    Gear,
    Inertia,
    SpeedSource,
    SpringDamper,
    TorqueSource,
)
from judderlab.errors import ModelError
from judderlab.friction.dynamic import is_dynamic

__all__ = ["Network", "Compiled", "compile_columns", "compile_network", "compile_variants", "with_parameters",
           "get_parameter"]

_COMPONENT_TYPES = (Inertia, Fixed, SpringDamper, Damper, Gear, Clutch, Brake, TorqueSource, SpeedSource)


def _finite(name, field_name, value, *, positive=False, nonnegative=False, nonzero=False):
    where = f"{name}.{field_name}"
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"expected a number, got {value!r}", field=where) from None
    if not math.isfinite(x):
        raise ModelError(f"expected a finite number, got {value!r}", field=where)
    if positive and not x > 0:
        raise ModelError(f"expected a value > 0, got {x!r}", field=where)
    if nonnegative and not x >= 0:
        raise ModelError(f"expected a value >= 0, got {x!r}", field=where)
    if nonzero and x == 0:
        raise ModelError("expected a non-zero value", field=where)
    return x


def _signal_finite(name, field_name, sig):
    params = sg.compile_signals([sig])[2]
    if not np.all(np.isfinite(params)):
        raise ModelError("signal parameters must be finite", field=f"{name}.{field_name}")


@dataclass(frozen=True)
class Network:
    """A validated drivetrain network (a tuple of components).

    Raises :class:`~judderlab.errors.ModelError` naming the component and field for
    unknown nodes, disconnected or over-constrained networks, and invalid values.
    """

    components: tuple

    def __post_init__(self):
        object.__setattr__(self, "components", tuple(self.components))
        _validate(self)

    def component(self, name):
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(name)

    @property
    def clutches(self) -> list:
        """Clutches and brakes (brakes as clutches to ground), in component order."""
        out = []
        for c in self.components:
            if isinstance(c, Clutch):
                out.append(c)
            elif isinstance(c, Brake):
                out.append(c.as_clutch())
        return out

    @property
    def inertias(self) -> list:
        return [c for c in self.components if isinstance(c, Inertia)]


def _validate(net: Network):
    names = set()
    for c in net.components:
        if not isinstance(c, _COMPONENT_TYPES):
            raise ModelError(f"unknown component type {type(c).__name__}")
        if not isinstance(c.name, str) or not c.name:
            raise ModelError("component names must be non-empty strings")
        if c.name in names:
            raise ModelError("duplicate component name", field=c.name)
        if c.name == GROUND:
            raise ModelError(f"'{GROUND}' is reserved for the fixed node", field=c.name)
        names.add(c.name)

    nodes = {GROUND}
    kinematic = {}
    for c in net.components:
        if isinstance(c, Inertia):
            _finite(c.name, "J", c.J, positive=True)
            _finite(c.name, "phi0", c.phi0)
            _finite(c.name, "w0", c.w0)
            nodes.add(c.name)
        elif isinstance(c, Fixed):
            nodes.add(c.name)
    for c in net.components:
        if isinstance(c, SpeedSource):
            if c.node in kinematic:
                raise ModelError(
                    f"node '{c.node}' is driven by two speed sources ('{kinematic[c.node]}' and "
                    f"'{c.name}'): over-constrained", field=f"{c.name}.node")
            if c.node == GROUND or any(isinstance(f, Fixed) and f.name == c.node for f in net.components):
                raise ModelError(f"a speed source cannot drive the fixed node '{c.node}'", field=f"{c.name}.node")
            kinematic[c.node] = c.name
            nodes.add(c.node)
            _finite(c.name, "phi0", c.phi0)
            _signal_finite(c.name, "speed", c.speed)

    def check_node(c, field_name):
        node = getattr(c, field_name)
        if node not in nodes:
            known = ", ".join(sorted(nodes))
            raise ModelError(f"unknown node '{node}' (known nodes: {known})", field=f"{c.name}.{field_name}")
        return node

    edges = []
    for c in net.components:
        if isinstance(c, SpringDamper):
            a, b = check_node(c, "a"), check_node(c, "b")
            _finite(c.name, "stiffness", c.stiffness, nonnegative=True)
            _finite(c.name, "damping", c.damping, nonnegative=True)
            _finite(c.name, "phi_rel0", c.phi_rel0)
            if a == b:
                raise ModelError("a and b are the same node", field=c.name)
            edges.append((a, b))
        elif isinstance(c, Damper):
            edges.append((check_node(c, "node"), GROUND))
            _finite(c.name, "damping", c.damping, nonnegative=True)
        elif isinstance(c, Gear):
            a, b = check_node(c, "a"), check_node(c, "b")
            _finite(c.name, "ratio", c.ratio, nonzero=True)
            if a == b:
                raise ModelError("a and b are the same node", field=c.name)
            edges.append((a, b))
        elif isinstance(c, (Clutch, Brake)):
            if isinstance(c, Clutch):
                a, b = check_node(c, "a"), check_node(c, "b")
                if a == b:
                    raise ModelError("a and b are the same node", field=c.name)
            else:
                a, b = GROUND, check_node(c, "node")
            edges.append((a, b))
            _finite(c.name, "mean_radius", c.mean_radius, positive=True)
            _finite(c.name, "peak", c.peak)
            if c.peak < 1:
                raise ModelError(f"expected a static peak factor >= 1, got {c.peak!r}", field=f"{c.name}.peak")
            if int(c.surfaces) != c.surfaces or c.surfaces < 1:
                raise ModelError(f"expected a whole number of friction surfaces >= 1, got {c.surfaces!r}",
                                 field=f"{c.name}.surfaces")
            _signal_finite(c.name, "normal_force", c.normal_force)
            if not (hasattr(c.friction, "_compiled") or is_dynamic(c.friction)):
                raise ModelError(f"not a friction law: {c.friction!r}", field=f"{c.name}.friction")
        elif isinstance(c, TorqueSource):
            edges.append((check_node(c, "node"), GROUND))
            _signal_finite(c.name, "torque", c.torque)
        elif isinstance(c, SpeedSource):
            edges.append((c.node, GROUND))
        elif isinstance(c, Fixed):
            edges.append((c.name, GROUND))

    # connectivity over every node that exists (ground only if something refers to it)
    parent = {n: n for n in nodes}

    def find(n):
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    used = set()
    for a, b in edges:
        used.update((a, b))
        parent[find(a)] = find(b)
    present = {n for n in nodes if n != GROUND} | (used & {GROUND})
    groups: dict = {}
    for n in present:
        groups.setdefault(find(n), []).append(n)
    if len(groups) > 1:
        parts = sorted(sorted(g) for g in groups.values())
        desc = " | ".join("{" + ", ".join(p) + "}" for p in parts)
        raise ModelError(f"network is disconnected: {desc} are not joined by any element")
    if not present:
        raise ModelError("network has no inertia and no speed source")


# ----------------------------------------------------------------------------------------
@dataclass
class Compiled:
    """A network laid out as arrays (one parameter set).

    Integer arrays describe the topology; float arrays the parameters. Endpoint
    encodings: ``*_dof`` the cluster (degree-of-freedom) index or -1, ``*_kin`` the
    kinematic cluster index or -1 (both -1: fixed), ``*_r`` the node's factor.
    """

    dof_names: list
    kin_names: list
    node_map: dict  # node -> (kind, index, factor); kind in {"dof", "kin", "fixed"}
    clutch_names: list
    spring_names: list
    source_names: list
    ints: dict
    floats: dict

    def topology_key(self):
        return (
            tuple(self.dof_names), tuple(self.kin_names), tuple(self.clutch_names),
            tuple(self.spring_names), tuple(self.source_names),
            tuple((k, v.shape, v.tobytes()) for k, v in sorted(self.ints.items())),
            tuple((k, v.shape) for k, v in sorted(self.floats.items())),
        )


def _clusters(net: Network):
    """Merge gear-joined nodes. Returns node -> (root, factor) with phi_node = factor*phi_root."""
    nodes = {GROUND}
    for c in net.components:
        if isinstance(c, (Inertia, Fixed)):
            nodes.add(c.name)
        elif isinstance(c, SpeedSource):
            nodes.add(c.node)
    adj = {n: [] for n in nodes}
    for g in net.components:
        if isinstance(g, Gear):
            # phi_a = ratio * phi_b
            adj[g.a].append((g.b, 1.0 / g.ratio, g.name))
            adj[g.b].append((g.a, g.ratio, g.name))
    out = {}
    # roots: prefer ground, then speed-source nodes, then inertias in component order
    order = [GROUND] + [c.node for c in net.components if isinstance(c, SpeedSource)]
    order += [c.name for c in net.components if isinstance(c, (Fixed, Inertia))]
    used_gears = set()
    for root in order:
        if root in out:
            continue
        out[root] = (root, 1.0)
        stack = [root]
        while stack:
            n = stack.pop()
            fn = out[n][1]
            for m, r, gname in adj[n]:
                if gname in used_gears:
                    continue
                used_gears.add(gname)
                if m in out:
                    raise ModelError("gears form a closed loop: over-constrained", field=gname)
                out[m] = (root, fn * r)
                stack.append(m)
    return out


def compile_network(net: Network) -> Compiled:
    """Compile one network to arrays; see :class:`Compiled`."""
    cl = _clusters(net)
    speed_src = {c.node: c for c in net.components if isinstance(c, SpeedSource)}
    fixed_nodes = {GROUND} | {c.name for c in net.components if isinstance(c, Fixed)}
    roots = []
    for node, (root, _) in cl.items():
        if root not in roots:
            roots.append(root)
    root_kind = {}
    root_src = {}
    for root in roots:
        members = [n for n, (r, _) in cl.items() if r == root]
        fixed = [n for n in members if n in fixed_nodes]
        driven = [n for n in members if n in speed_src]
        if len(driven) > 1 or (driven and fixed):
            what = ", ".join(sorted(driven + fixed))
            raise ModelError(f"nodes {what} are geared together and each prescribed: over-constrained",
                             field=speed_src[driven[-1]].name)
        if fixed:
            root_kind[root] = "fixed"
        elif driven:
            root_kind[root] = "kin"
            root_src[root] = driven[0]
        else:
            root_kind[root] = "dof"
    dof_roots = [r for r in roots if root_kind[r] == "dof"]
    kin_roots = [r for r in roots if root_kind[r] == "kin"]
    node_map = {}
    for node, (root, factor) in cl.items():
        kind = root_kind[root]
        idx = dof_roots.index(root) if kind == "dof" else kin_roots.index(root) if kind == "kin" else -1
        node_map[node] = (kind, idx, factor)

    ndof, nkin = len(dof_roots), len(kin_roots)
    inertia = {c.name: c for c in net.components if isinstance(c, Inertia)}
    M = np.zeros(ndof)
    Mk = np.zeros(nkin)
    q0 = np.zeros(ndof)
    w0 = np.zeros(ndof)
    for j in range(ndof):
        root = dof_roots[j]
        q0[j] = inertia[root].phi0
        w0[j] = inertia[root].w0
    for name, c in inertia.items():
        kind, idx, r = node_map[name]
        if kind == "dof":
            M[idx] += c.J * r * r
            for attr, ref in (("phi0", q0[idx]), ("w0", w0[idx])):
                val = getattr(c, attr)
                if val != 0.0 and not math.isclose(val, r * ref, rel_tol=1e-9, abs_tol=1e-12):
                    raise ModelError(
                        f"initial {attr} {val!r} contradicts the gear-coupled '{dof_roots[idx]}' "
                        f"({r * ref!r} expected)", field=f"{name}.{attr}")
        elif kind == "kin":
            Mk[idx] += c.J * r * r

    def endpoint(node):
        kind, idx, r = node_map[node]
        return (idx if kind == "dof" else -1, idx if kind == "kin" else -1, r)

    signals_list = []

    def sig_index(sig):
        signals_list.append(sig)
        return len(signals_list) - 1

    kin_sig = np.zeros(nkin, dtype=np.int64)
    kin_scale = np.zeros(nkin)
    kin_phi0 = np.zeros(nkin)
    for k, root in enumerate(kin_roots):
        src = speed_src[root_src[root]]
        r = node_map[src.node][2]
        kin_sig[k] = sig_index(src.speed)
        kin_scale[k] = 1.0 / r
        kin_phi0[k] = src.phi0 / r

    springs = [c for c in net.components if isinstance(c, (SpringDamper, Damper))]
    sp = {k: [] for k in ("a_dof", "a_kin", "b_dof", "b_kin")}
    spf = {k: [] for k in ("ra", "rb", "k", "c", "phi0")}
    for s in springs:
        if isinstance(s, Damper):
            a, b, kk, cc, p0 = GROUND, s.node, 0.0, s.damping, 0.0
        else:
            a, b, kk, cc, p0 = s.a, s.b, s.stiffness, s.damping, s.phi_rel0
        ad, ak, ra = endpoint(a)
        bd, bk, rb = endpoint(b)
        for key, val in zip(("a_dof", "a_kin", "b_dof", "b_kin"), (ad, ak, bd, bk)):
            sp[key].append(val)
        for key, val in zip(("ra", "rb", "k", "c", "phi0"), (ra, rb, kk, cc, p0)):
            spf[key].append(val)

    sources = [c for c in net.components if isinstance(c, TorqueSource)]
    trq_dof, trq_kin, trq_r, trq_sig = [], [], [], []
    for s in sources:
        d, k, r = endpoint(s.node)
        trq_dof.append(d)
        trq_kin.append(k)
        trq_r.append(r)
        trq_sig.append(sig_index(s.torque))

    clutches = net.clutches
    cli = {k: [] for k in ("a_dof", "a_kin", "b_dof", "b_kin", "sig", "law")}
    clf = {k: [] for k in ("ra", "rb", "irm", "rm", "peak")}
    lawpars = []
    for c in clutches:
        ad, ak, ra = endpoint(c.a)
        bd, bk, rb = endpoint(c.b)
        if ad < 0 and bd < 0:
            raise ModelError("both sides of this clutch have prescribed (fixed or driven) speeds; "
                             "it can never move", field=c.name)
        if node_map[c.a][0] == node_map[c.b][0] and node_map[c.a][1] == node_map[c.b][1]:
            raise ModelError("both sides of this clutch are geared together", field=c.name)
        # kernel code (assigned by judderlab.friction.registry) and kernel parameters of the law
        law, pars = c.friction._compiled()
        for key, val in zip(("a_dof", "a_kin", "b_dof", "b_kin", "sig", "law"),
                            (ad, ak, bd, bk, sig_index(c.normal_force), law)):
            cli[key].append(val)
        for key, val in zip(("ra", "rb", "irm", "rm", "peak"),
                            (ra, rb, c.surfaces * c.mean_radius, c.mean_radius, c.peak)):
            clf[key].append(val)
        lawpars.append(pars)
    nlp = max([len(p) for p in lawpars], default=1)
    law_par = np.zeros((len(clutches), nlp))
    law_len = np.zeros(len(clutches), dtype=np.int64)
    for i, p in enumerate(lawpars):
        law_par[i, : len(p)] = p
        law_len[i] = len(p)

    ops, bounds, sig_par, depth = sg.compile_signals(signals_list)

    ints = {
        "kin_sig": kin_sig,
        "sp_a_dof": np.asarray(sp["a_dof"], dtype=np.int64),
        "sp_a_kin": np.asarray(sp["a_kin"], dtype=np.int64),
        "sp_b_dof": np.asarray(sp["b_dof"], dtype=np.int64),
        "sp_b_kin": np.asarray(sp["b_kin"], dtype=np.int64),
        "tq_dof": np.asarray(trq_dof, dtype=np.int64),
        "tq_kin": np.asarray(trq_kin, dtype=np.int64),
        "tq_sig": np.asarray(trq_sig, dtype=np.int64),
        "cl_a_dof": np.asarray(cli["a_dof"], dtype=np.int64),
        "cl_a_kin": np.asarray(cli["a_kin"], dtype=np.int64),
        "cl_b_dof": np.asarray(cli["b_dof"], dtype=np.int64),
        "cl_b_kin": np.asarray(cli["b_kin"], dtype=np.int64),
        "cl_sig": np.asarray(cli["sig"], dtype=np.int64),
        "cl_law": np.asarray(cli["law"], dtype=np.int64),
        "cl_law_len": law_len,
        "sig_ops": ops,
        "sig_bounds": bounds,
        "sig_depth": np.asarray([depth], dtype=np.int64),
    }
    floats = {
        "M": M,
        "Mk": Mk,
        "q0": q0,
        "w0": w0,
        "kin_scale": kin_scale,
        "kin_phi0": kin_phi0,
        "sp_ra": np.asarray(spf["ra"], dtype=float),
        "sp_rb": np.asarray(spf["rb"], dtype=float),
        "sp_k": np.asarray(spf["k"], dtype=float),
        "sp_c": np.asarray(spf["c"], dtype=float),
        "sp_phi0": np.asarray(spf["phi0"], dtype=float),
        "tq_r": np.asarray(trq_r, dtype=float),
        "cl_ra": np.asarray(clf["ra"], dtype=float),
        "cl_rb": np.asarray(clf["rb"], dtype=float),
        "cl_irm": np.asarray(clf["irm"], dtype=float),
        "cl_rm": np.asarray(clf["rm"], dtype=float),
        "cl_peak": np.asarray(clf["peak"], dtype=float),
        "cl_law_par": law_par,
        "sig_par": sig_par,
        "node_r": np.asarray([r for (_, _, r) in node_map.values()], dtype=float),
    }
    return Compiled(
        dof_names=dof_roots,
        kin_names=kin_roots,
        node_map=node_map,
        clutch_names=[c.name for c in clutches],
        spring_names=[s.name for s in springs],
        source_names=[s.name for s in sources],
        ints=ints,
        floats=floats,
    )


def _unchecked_network(components) -> Network:
    """A Network of ``components`` without :func:`_validate`: for a variant of a validated
    network that changes only component values, never its structure (see
    :func:`compile_variants`, which checks the structure and the values' finiteness)."""
    net = object.__new__(Network)
    object.__setattr__(net, "components", tuple(components))
    return net


def _same_place(c, c0) -> bool:
    """``c`` sits where ``c0`` sits in the network: the same type, name and endpoints."""
    if type(c) is not type(c0) or c.name != c0.name:
        return False
    if isinstance(c, (SpringDamper, Gear, Clutch)):
        return c.a == c0.a and c.b == c0.b
    if isinstance(c, (Damper, Brake, TorqueSource, SpeedSource)):
        return c.node == c0.node
    return isinstance(c, (Inertia, Fixed))


def compile_variants(networks) -> tuple:
    """(compiled first network, floats of every network stacked on a last axis, B).

    The networks of one structure (the batch of :func:`~judderlab.drivetrain.simulate_batch`)
    compiled as :func:`compile_network` compiles each, with the same numbers to the bit, but
    the first one compiled whole and the others only where their components differ from
    the first's (a component that is the first's object is not looked at again; another
    object in its place has its values written): an inertia's cluster mass, a spring's stiffness, damping and twist, a source's
    or clutch's signal parameters and a clutch's law parameters, with compile_network's
    own arithmetic. A member whose difference is more than values (another component type
    or connection, gear ratio, initial state, law kind, signal shape) is compiled whole;
    its topology must then equal the first's (a ModelError names the member otherwise).
    Every member's floats must be finite (a ModelError names the member).
    """
    members = list(networks)
    if not members:
        raise ModelError("empty batch")
    base = members[0]
    c0 = compile_network(base)
    B = len(members)
    stacked = {k: np.repeat(v[..., None], B, axis=-1) for k, v in c0.floats.items()}
    comps0 = base.components
    key0 = None
    springs = {c.name: j for j, c in enumerate(c for c in comps0 if isinstance(c, (SpringDamper, Damper)))}
    sources = {c.name: j for j, c in enumerate(c for c in comps0 if isinstance(c, TorqueSource))}
    clutches = {c.name: j for j, c in enumerate(c for c in comps0 if isinstance(c, (Clutch, Brake)))}
    ops0, bounds0 = c0.ints["sig_ops"], c0.ints["sig_bounds"]
    law0, len0 = c0.ints["cl_law"], c0.ints["cl_law_len"]
    nlp = c0.floats["cl_law_par"].shape[-1]

    # each signal's parameters are one block of sig_par, in signal order
    starts = [int(ops0[f:f + n, 1][ops0[f:f + n, 1] >= 0].min()) for f, n in bounds0]
    ends = starts[1:] + [c0.floats["sig_par"].size]

    def put_signal(s, sig, b):
        """Signal ``s``'s parameters of member b; False when its program's shape differs."""
        first, n = bounds0[s]
        code = int(ops0[first, 0]) if n == 1 else -1
        # the two primitives launch networks vary, laid out as _emit lays them out
        if code == sg.OP_TABLE and type(sig) is sg.Table:
            if len(sig.times) != (ends[s] - starts[s] - 1) // 2:
                return False
            column = stacked["sig_par"][:, b]
            column[starts[s]] = float(len(sig.times))
            column[starts[s] + 1:ends[s]] = (*sig.times, *sig.values)
            return True
        if code == sg.OP_CONST and type(sig) is sg.Constant:
            stacked["sig_par"][starts[s], b] = sig.value
            return True
        ops, _, par, _ = sg.compile_signals([sig])
        if ops.shape[0] != n or np.any(ops[:, 0] != ops0[first:first + n, 0]) or par.size != ends[s] - starts[s]:
            return False
        mine, ref = ops[:, 1], ops0[first:first + n, 1]
        if np.any(np.where(mine >= 0, mine + starts[s], -1) != ref):
            return False
        stacked["sig_par"][starts[s]:ends[s], b] = par
        return True

    def columns() -> list:
        """Every member's values written where its components differ from the first's, one
        component place at a time over all members (the values as compile_network computes
        them); a member whose difference is more than values is marked False (compiled
        whole after: every float of it is written again then)."""
        ok = [len(net.components) == len(comps0) for net in members]
        ok[0] = True
        rows = [net.components if ok[b] else comps0 for b, net in enumerate(members)]
        masses = [False] * B
        for i, c_ref in enumerate(comps0):
            diff = [b for b in range(1, B) if rows[b][i] is not c_ref]
            # another object in the same place: its values written (equal ones too: writing them
            # costs less than comparing a component with its signals and law)
            for b in diff:
                if ok[b] and not _same_place(rows[b][i], c_ref):
                    ok[b] = False
            diff = [b for b in diff if ok[b]]
            if not diff:
                continue
            col = [rows[b][i] for b in diff]
            if isinstance(c_ref, Inertia):
                for b, c in zip(diff, col):
                    if c.phi0 != c_ref.phi0 or c.w0 != c_ref.w0:
                        ok[b] = False
                    elif c.J != c_ref.J:
                        masses[b] = True
            elif isinstance(c_ref, (SpringDamper, Damper)):
                j = springs[c_ref.name]
                if isinstance(c_ref, Damper):
                    stacked["sp_k"][j, diff] = 0.0
                    stacked["sp_phi0"][j, diff] = 0.0
                else:
                    stacked["sp_k"][j, diff] = [c.stiffness for c in col]
                    stacked["sp_phi0"][j, diff] = [c.phi_rel0 for c in col]
                stacked["sp_c"][j, diff] = [c.damping for c in col]
            elif isinstance(c_ref, TorqueSource):
                put_signals(int(c0.ints["tq_sig"][sources[c_ref.name]]), [c.torque for c in col], diff, ok)
            elif isinstance(c_ref, (Clutch, Brake)):
                i_cl = clutches[c_ref.name]
                width = int(len0[i_cl])
                pars, kept = [], []
                for b, c in zip(diff, col):
                    law, p = c.friction._compiled() if hasattr(c.friction, "_compiled") else (None, ())
                    if law != law0[i_cl] or len(p) != width:
                        ok[b] = False
                    else:
                        pars.append(p)
                        kept.append(c)
                diff = [b for b in diff if ok[b]]
                if not diff:
                    continue
                stacked["cl_irm"][i_cl, diff] = [c.surfaces * c.mean_radius for c in kept]
                stacked["cl_rm"][i_cl, diff] = [c.mean_radius for c in kept]
                stacked["cl_peak"][i_cl, diff] = [c.peak for c in kept]
                law_par = stacked["cl_law_par"][i_cl]  # (nlp, B), a view
                law_par[:, diff] = 0.0
                if width:
                    law_par[:width, diff] = np.array(pars, dtype=float).reshape(len(diff), width).T
                put_signals(int(c0.ints["cl_sig"][i_cl]), [c.normal_force for c in kept], diff, ok)
            else:  # gears, speed sources, fixed nodes: the layout itself may change
                for b in diff:
                    ok[b] = False
        heavy = [b for b in range(B) if masses[b] and ok[b]]
        if heavy:  # compile_network's sums over the inertias, in component order
            M = np.zeros((stacked["M"].shape[0], len(heavy)))
            Mk = np.zeros((stacked["Mk"].shape[0], len(heavy)))  # inertias a speed source drives
            for i, c_ref in enumerate(comps0):
                if isinstance(c_ref, Inertia):
                    kind, idx, r = c0.node_map[c_ref.name]
                    J = np.array([rows[b][i].J for b in heavy], dtype=float)
                    if kind == "dof":
                        M[idx] += J * r * r
                    elif kind == "kin":
                        Mk[idx] += J * r * r
            stacked["M"][:, heavy] = M
            stacked["Mk"][:, heavy] = Mk
        return ok

    def put_signals(s, sigs, diff, ok):
        """Signal ``s``'s parameters of the members ``diff`` (their signals ``sigs``); a member
        whose signal program has another shape is marked False in ``ok``."""
        first, n = bounds0[s]
        code = int(ops0[first, 0]) if n == 1 else -1
        if code == sg.OP_TABLE:  # the primitive launch networks vary most, as _emit lays it out
            length = (ends[s] - starts[s] - 1) // 2
            tables = [b for b, sig in zip(diff, sigs) if type(sig) is sg.Table and len(sig.times) == length]
            if len(tables) == len(diff):
                block = np.array([(*sig.times, *sig.values) for sig in sigs], dtype=float)
                stacked["sig_par"][starts[s], diff] = float(length)
                stacked["sig_par"][starts[s] + 1:ends[s], diff] = block.reshape(len(diff), 2 * length).T
                return
        elif code == sg.OP_CONST and all(type(sig) is sg.Constant for sig in sigs):
            stacked["sig_par"][starts[s], diff] = [sig.value for sig in sigs]
            return
        for b, sig in zip(diff, sigs):
            if not put_signal(s, sig, b):
                ok[b] = False

    for b, fast in enumerate(columns()):
        if fast:
            continue
        net = members[b]
        cb = compile_network(net)
        if key0 is None:
            key0 = c0.topology_key()
        if cb.topology_key() != key0:
            raise ModelError(f"batch member {b} has a different topology (components, connections, "
                             "friction-law kinds or signal shapes) from member 0; a batch shares one topology")
        for k, v in cb.floats.items():
            stacked[k][..., b] = v
    return c0, _checked_stack(stacked, B), B


def _checked_stack(stacked: dict, B: int) -> dict:
    """The stacked floats of a batch, contiguous, once every member's are finite and its
    inertias > 0 (a ModelError names the first member that is not)."""
    for k, v in stacked.items():
        if not np.all(np.isfinite(v)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(v.reshape(-1, B)), axis=0))[0])
            raise ModelError(f"batch member {bad}: a non-finite parameter ({k})")
    if np.any(stacked["M"] <= 0):
        bad = int(np.flatnonzero(np.any(stacked["M"] <= 0, axis=0))[0])
        raise ModelError(f"batch member {bad}: an inertia <= 0")
    return {k: np.ascontiguousarray(v) for k, v in stacked.items()}


def compile_columns(base: Network, columns: dict, B: int, compiled: Compiled | None = None) -> tuple:
    """(compiled ``base``, floats of B members stacked on a last axis, B) as
    :func:`compile_variants` gives them for B networks of ``base``'s structure whose
    components differ from ``base``'s only in the values ``columns`` gives, one per member
    (member 0 included), without a network or component object per member: the launches
    of a Monte Carlo chunk, their values as arrays.

    ``columns``: component name -> field -> values, where a field is one of

    * ``J`` of an inertia (B,), ``stiffness``, ``damping`` of a spring-damper (``damping``
      of a damper) (B,);
    * ``torque`` of a torque source, ``normal_force`` of a clutch or brake: ``("constant",
      values (B,))`` or ``("table", times (B, n), values (B, n))``, a signal of the base's
      kind (a Constant, or a Table of n points);
    * ``friction`` of a clutch or brake: its law's kernel parameters (B, width), of laws of
      the base law's kernel code and parameter count (the caller checks the code).

    The values land where ``compile_network`` puts them, with its arithmetic (an inertia's
    cluster mass summed over the cluster's inertias in component order), so every member's
    floats are those of compiling its network, to the bit. ModelError when a field is not
    one of these or the signal's kind or length is not the base's, and (as
    :func:`compile_variants`) when a member's floats are not finite or an inertia is <= 0.
    ``compiled``: ``compile_network(base)`` when the caller has it."""
    c0 = compile_network(base) if compiled is None else compiled
    stacked = {k: np.repeat(v[..., None], B, axis=-1) for k, v in c0.floats.items()}
    comps = {c.name: c for c in base.components}
    springs = {c.name: j for j, c in enumerate(c for c in base.components if isinstance(c, (SpringDamper, Damper)))}
    sources = {c.name: j for j, c in enumerate(c for c in base.components if isinstance(c, TorqueSource))}
    clutches = {c.name: j for j, c in enumerate(c for c in base.components if isinstance(c, (Clutch, Brake)))}
    ops0, bounds0 = c0.ints["sig_ops"], c0.ints["sig_bounds"]
    starts = [int(ops0[f:f + n, 1][ops0[f:f + n, 1] >= 0].min()) for f, n in bounds0]
    ends = starts[1:] + [c0.floats["sig_par"].size]

    def column(name, field, value, shape=(B,)):
        arr = np.asarray(value, dtype=float)
        if arr.shape != shape:
            raise ModelError(f"expected {shape} values, got {arr.shape}", field=f"columns.{name}.{field}")
        return arr

    def put_signal(name, field, s, value):
        first, n = bounds0[s]
        code = int(ops0[first, 0]) if n == 1 else -1
        kind = value[0] if isinstance(value, tuple) and value else None
        if kind == "constant" and code == sg.OP_CONST:
            stacked["sig_par"][starts[s]] = column(name, field, value[1])
            return
        if kind == "table" and code == sg.OP_TABLE:
            length = (ends[s] - starts[s] - 1) // 2
            times = column(name, field, value[1], (B, length))
            values = column(name, field, value[2], (B, length))
            stacked["sig_par"][starts[s]] = float(length)
            stacked["sig_par"][starts[s] + 1:starts[s] + 1 + length] = times.T
            stacked["sig_par"][starts[s] + 1 + length:ends[s]] = values.T
            return
        raise ModelError("expected the base's kind of signal (a Constant or a Table of its length)",
                         field=f"columns.{name}.{field}")

    masses = False
    for name, changes in columns.items():
        c = comps.get(name)
        if c is None:
            raise ModelError(f"no component {name!r} in the base network", field=f"columns.{name}")
        for field, value in changes.items():
            if isinstance(c, Inertia) and field == "J":
                masses = True
            elif isinstance(c, SpringDamper) and field in ("stiffness", "damping"):
                stacked["sp_k" if field == "stiffness" else "sp_c"][springs[name]] = column(name, field, value)
            elif isinstance(c, Damper) and field == "damping":
                stacked["sp_c"][springs[name]] = column(name, field, value)
            elif isinstance(c, TorqueSource) and field == "torque":
                put_signal(name, field, int(c0.ints["tq_sig"][sources[name]]), value)
            elif isinstance(c, (Clutch, Brake)) and field == "normal_force":
                put_signal(name, field, int(c0.ints["cl_sig"][clutches[name]]), value)
            elif isinstance(c, (Clutch, Brake)) and field == "friction":
                i_cl = clutches[name]
                width = int(c0.ints["cl_law_len"][i_cl])
                pars = column(name, field, value, (B, width))
                law_par = stacked["cl_law_par"][i_cl]  # (nlp, B), a view
                law_par[:] = 0.0
                law_par[:width] = pars.T
            else:
                raise ModelError(f"not a value a column may give: {type(c).__name__}.{field}",
                                 field=f"columns.{name}.{field}")
    if masses:  # compile_network's sums over the inertias, in component order
        M = np.zeros(stacked["M"].shape)
        Mk = np.zeros(stacked["Mk"].shape)
        for c in base.components:
            if isinstance(c, Inertia):
                kind, idx, r = c0.node_map[c.name]
                given = columns.get(c.name, {}).get("J")
                J = np.full(B, c.J, dtype=float) if given is None else column(c.name, "J", given)
                if kind == "dof":
                    M[idx] += J * r * r
                elif kind == "kin":
                    Mk[idx] += J * r * r
        stacked["M"], stacked["Mk"] = M, Mk
    return c0, _checked_stack(stacked, B), B


def signal_list(net: Network) -> list:
    """Every signal of the network, in the compiled order (for breakpoints)."""
    out = [c.speed for c in net.components if isinstance(c, SpeedSource)]
    out += [c.torque for c in net.components if isinstance(c, TorqueSource)]
    out += [c.normal_force for c in net.clutches]
    return out


# ----------------------------------------------------------------------------------------
def _apply_updates(obj, updates: dict):
    """Apply nested updates {field or index: value or nested dict} with one rebuild per object.

    Rebuilding each object once, with all its new values, lets coupled constraints hold
    (e.g. a table's speeds set together must increase only as a whole).
    """
    if isinstance(obj, tuple):
        items = list(obj)
        for key, val in updates.items():
            idx = int(key)
            items[idx] = _apply_updates(items[idx], val) if isinstance(val, dict) else val
        return tuple(items)
    if not is_dataclass(obj):
        raise KeyError(next(iter(updates)))
    names = {f.name for f in fields(obj)}
    changes = {}
    for key, val in updates.items():
        if key not in names:
            raise KeyError(key)
        changes[key] = _apply_updates(getattr(obj, key), val) if isinstance(val, dict) else val
    return replace(obj, **changes)


def get_parameter(net: Network, key: str):
    """The value at a dotted parameter path (see :func:`with_parameters`)."""
    parts = key.split(".")
    try:
        obj = net.component(parts[0])
        for p in parts[1:]:
            obj = obj[int(p)] if isinstance(obj, tuple) else getattr(obj, p)
    except (KeyError, AttributeError, IndexError, ValueError):
        raise ModelError(f"no parameter '{key}' in the network", field=key) from None
    return obj


def with_parameters(net: Network, parameters: dict) -> Network:
    """A copy of ``net`` with parameters replaced by dotted paths.

    Examples: ``{"bar.stiffness": 120.0, "clutch.friction.gradient": -0.003,
    "clutch.normal_force.height": 1500.0, "motor.speed.terms.0.value": 60.0}``.
    """
    comps = list(net.components)
    names = [c.name for c in comps]
    tree: dict = {}
    for key, value in parameters.items():
        parts = key.split(".")
        if parts[0] not in names or len(parts) < 2:
            raise ModelError(f"no component '{parts[0]}' for parameter '{key}'", field=key)
        node = tree.setdefault(parts[0], {})
        for p in parts[1:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ModelError(f"parameter '{key}' conflicts with another parameter", field=key)
        node[parts[-1]] = value
    for comp_name, updates in tree.items():
        i = names.index(comp_name)
        try:
            comps[i] = _apply_updates(comps[i], updates)
        except (KeyError, IndexError, TypeError) as exc:
            raise ModelError(f"no such parameter: {exc}", field=comp_name) from None
        except ValueError as exc:
            raise ModelError(str(exc), field=comp_name) from None
    return Network(tuple(comps))
