"""Simulation results: time series with named columns, events, energies, status."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from judderlab.atomic import write_text_atomic
from judderlab.drivetrain.layout import EVENT_KINDS, RawLayout

__all__ = ["Event", "EventLog", "SimulationResult", "BatchResult"]


@dataclass(frozen=True)
class Event:
    """A clutch mode switch.

    time [s]; component: clutch or brake name; kind: "stick", "breakaway", "reverse",
    "open" or "close"; mode: the mode after the switch (+1 forward slip, 0 stuck,
    -1 backward slip, 2 free).
    """

    time: float
    component: str
    kind: str
    mode: int


class EventLog:
    """The events of every batch member, made into :class:`Event` lists on access.

    ``log[i]`` is member i's list; iterating gives every member's list in turn. Large
    batches keep only the kernel's arrays until a member is looked at.
    """

    def __init__(self, time, component, kind, mode, count, names):
        self._arrays = (time, component, kind, mode)
        self._count = np.minimum(count, time.shape[1])
        self._names = list(names)

    def __len__(self):
        return self._count.shape[0]

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        i %= len(self)
        time, comp, kind, mode = self._arrays
        return [Event(float(time[i, k]), self._names[comp[i, k]], EVENT_KINDS[int(kind[i, k])], int(mode[i, k]))
                for k in range(int(self._count[i]))]

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def __eq__(self, other):
        try:
            return len(self) == len(other) and all(a == b for a, b in zip(self, other))
        except TypeError:
            return NotImplemented


def _column_spec(compiled):
    """(name, unit, raw row, scale) per output column.

    scale is None (the row as is), ("node_r", k): times the node factor (gear
    clusters), or ("cl_rm", c): |row| times the clutch's mean radius.
    """
    L = RawLayout.of(compiled).slices()
    specs = []
    for k, (node, (kind, idx, _)) in enumerate(compiled.node_map.items()):
        if kind == "fixed":
            continue
        qrow = (L["q"] if kind == "dof" else L["qk"]).start + idx
        wrow = (L["w"] if kind == "dof" else L["wk"]).start + idx
        specs.append((f"{node}.phi", "rad", qrow, ("node_r", k)))
        specs.append((f"{node}.w", "rad/s", wrow, ("node_r", k)))
    for c, name in enumerate(compiled.clutch_names):
        specs += [
            (f"{name}.w_rel", "rad/s", L["cl_dw"].start + c, None),
            (f"{name}.v", "m/s", L["cl_dw"].start + c, ("cl_rm", c)),
            (f"{name}.tau", "N*m", L["cl_tau"].start + c, None),
            (f"{name}.mode", "-", L["cl_mode"].start + c, None),
            (f"{name}.F_n", "N", L["cl_F"].start + c, None),
            (f"{name}.E", "J", L["E_cl"].start + c, None),
        ]
    for e, name in enumerate(compiled.spring_names):
        specs.append((f"{name}.tau", "N*m", L["sp_tau"].start + e, None))
    specs.append(("E_damper", "J", L["E_damp"].start, None))
    specs.append(("W_sources", "J", L["W_src"].start, None))
    # friction states of dynamic-law clutches (batch kernel rows after the layout; the
    # reference integrator adds these columns itself)
    from judderlab.drivetrain._kernel import KNOWN_LAWS  # the kernel's codes, by law kind

    size = RawLayout.of(compiled).size
    for c, (name, law) in enumerate(zip(compiled.clutch_names, compiled.ints["cl_law"])):
        if law == KNOWN_LAWS["lugre"]:
            specs.append((f"{name}.z", "m", size + c, None))
        elif law == KNOWN_LAWS["dahl"]:
            specs.append((f"{name}.mu_state", "-", size + c, None))
    return specs


def _apply_scale(values, scale, floats):
    """values (n, ...) of one raw row; floats: the member's (or stacked) float arrays."""
    if scale is None:
        return values
    key, k = scale
    factor = floats[key][k]
    return factor * (np.abs(values) if key == "cl_rm" else values)


@dataclass
class SimulationResult:
    """Result of one simulation.

    Attributes
    ----------
    t : ndarray (n,)
        output times. [s]
    columns : dict of ndarray (n,)
        ``<component>.<quantity>``: ``J.phi`` [rad], ``J.w`` [rad/s] per inertia and
        driven node; ``clutch.w_rel`` (w_b - w_a) [rad/s], ``clutch.v`` sliding speed at
        r_m [m/s], ``clutch.tau`` torque on node b [N*m], ``clutch.mode`` (+1, 0, -1, 2),
        ``clutch.F_n`` [N], ``clutch.E`` dissipated energy so far [J];
        ``spring.tau`` torque on node b [N*m]; ``E_damper`` damper losses [J];
        ``W_sources`` work done by all torque and speed sources [J].
    events : list of Event
    status : str
        "ok", "diverged", "tie-up", "too-many-events" or "failed"; anything but "ok"
        means the series stop where the integration stopped (``message`` says why).
    metadata : dict
        judderlab version, solver and its settings, end time, output interval.
    """

    t: np.ndarray
    columns: dict
    units: dict
    events: list
    status: str
    message: str
    metadata: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)

    def __getitem__(self, name):
        return self.columns[name]

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def dissipated(self) -> dict:
        """Energy dissipated per clutch over the run [J]."""
        return {k[:-2]: float(v[-1]) if len(v) else 0.0 for k, v in self.columns.items() if k.endswith(".E")}

    def events_of(self, component=None, kind=None) -> list:
        return [e for e in self.events
                if (component is None or e.component == component) and (kind is None or e.kind == kind)]

    def to_frame(self):
        """The time series as a pandas DataFrame indexed by time [s] (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_frame() needs pandas: pip install 'judderlab[frame]' (or pandas)") from exc
        return pd.DataFrame(self.columns, index=pd.Index(self.t, name="t"))

    def to_csv_text(self) -> str:
        names = list(self.columns)
        header = ["# " + json.dumps({k: self.metadata[k] for k in sorted(self.metadata)}, default=str),
                  ",".join(["t"] + names),
                  ",".join(["s"] + [self.units.get(n, "") for n in names])]
        header[2] = "# units: " + header[2]
        from judderlab._csvrows import repr_rows

        lines = repr_rows([self.t] + [self.columns[n] for n in names])
        return "\n".join([header[0], header[2], header[1], *lines]) + "\n"

    def write_csv(self, path) -> Path:
        """Write the series as CSV (comment lines: metadata, units), atomically."""
        write_text_atomic(path, self.to_csv_text())
        return Path(path)

    def write_mat(self, path) -> Path:
        """Write the series as a MATLAB v5 MAT-file, atomically: the CSV's columns.

        ``t`` [s] and one ``n×1`` variable per column, named as in the CSV with ``.`` and
        other characters MATLAB does not allow as ``_`` (``J.w`` is ``J_w``); the SI units in
        a ``units`` struct (``units.J_w = 'rad/s'``), each variable's CSV name in a ``columns``
        struct (``columns.J_w = 'J.w'``), and the metadata as a JSON string ``metadata``.
        """
        from judderlab.io.mat import write_series

        names = list(self.columns)
        series = {"t": self.t, **{n: self.columns[n] for n in names}}
        units = {"t": "s", **{n: self.units.get(n, "") for n in names}}
        metadata = json.dumps({k: self.metadata[k] for k in sorted(self.metadata)}, default=str)
        return write_series(path, series, units, metadata=metadata)

    def write(self, path) -> Path:
        """Write the series in the format the suffix names: ``.mat`` (MATLAB v5), else CSV."""
        return self.write_mat(path) if Path(path).suffix.lower() == ".mat" else self.write_csv(path)

    def summary(self) -> dict:
        """JSON-serialisable summary: status, events, energies, final speeds."""
        final = {k: float(v[-1]) for k, v in self.columns.items() if k.endswith(".w") and len(v)}
        return {
            "status": self.status,
            "message": self.message,
            "t_end": float(self.t[-1]) if len(self.t) else None,
            "events": [dict(time=e.time, component=e.component, kind=e.kind, mode=e.mode) for e in self.events],
            "dissipated_energy_J": self.dissipated,
            "damper_loss_J": float(self.columns["E_damper"][-1]) if len(self.t) else 0.0,
            "source_work_J": float(self.columns["W_sources"][-1]) if len(self.t) else 0.0,
            "final_speeds_rad_s": final,
            "warnings": list(self.warnings),
            "metadata": self.metadata,
        }

    def plot(self, columns=None, ax=None):
        """Plot columns against time (matplotlib imported here only)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        for name in columns or [k for k in self.columns if k.endswith(".w")]:
            ax.plot(self.t, self.columns[name], label=f"{name} [{self.units.get(name, '')}]")
        ax.set_xlabel("t [s]")
        ax.legend()
        return ax


def build_result(compiled, t, raw, events, status, message, metadata, warnings=(), floats=None, recorded=None):
    """Named columns from a raw (n, n_rec) array of the raw rows ``recorded`` (default: all).

    floats: the member's parameters (default: the compiled ones).
    """
    floats = compiled.floats if floats is None else floats
    specs = _column_spec(compiled)
    pos = {int(r): j for j, r in enumerate(range(raw.shape[1]) if recorded is None else recorded)}
    columns = {name: np.array(_apply_scale(raw[:, pos[row]], scale, floats), dtype=float)
               for name, _, row, scale in specs if row in pos}
    units = {name: unit for name, unit, row, _ in specs if row in pos}
    return SimulationResult(t=np.asarray(t, dtype=float), columns=columns, units=units, events=list(events),
                            status=status, message=message, metadata=dict(metadata), warnings=list(warnings))


@dataclass
class BatchResult:
    """Results of a batch of one topology: ``len(batch)`` members, each a SimulationResult.

    ``column(name)`` gives an array (batch, n); rows past a member's stop (status not
    "ok") are zero, ``n_valid`` gives each member's valid length; ``status`` and
    ``messages`` per member.
    """

    t: np.ndarray
    chunks: list  # (first member, raw (n_out, n_rec, members)) per kernel call
    recorded: np.ndarray  # the raw rows held in the chunks
    compiled: object  # the first member's compilation (topology and names)
    floats: dict  # stacked float parameters, batch on the last axis
    final: np.ndarray  # (ndof + nkin + ndof + ncl + 2, B): final angles, speeds, energies
    events: list
    status: list
    messages: list
    n_valid: np.ndarray
    metadata: dict
    warnings: list

    def __len__(self):
        return len(self.status)

    def _raw(self, i):
        for first, raw in self.chunks:
            if first <= i < first + raw.shape[2]:
                return raw[:, :, i - first]
        raise IndexError(i)

    def __getitem__(self, i) -> SimulationResult:
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        i = i % len(self)
        n = int(self.n_valid[i])
        floats = {k: v[..., i] for k, v in self.floats.items()}
        return build_result(self.compiled, self.t[:n], self._raw(i)[:n], self.events[i], self.status[i],
                            self.messages[i], {**self.metadata, "member": int(i)}, self.warnings[i], floats,
                            self.recorded)

    def column(self, name) -> np.ndarray:
        """One column for every member, shape (batch, n_out)."""
        spec = next((s for s in _column_spec(self.compiled) if s[0] == name), None)
        if spec is None:
            raise KeyError(f"no column {name!r}")
        _, _, row, scale = spec
        where = np.flatnonzero(self.recorded == row)
        if where.size == 0:
            raise KeyError(f"column {name!r} was not recorded (pass it in outputs=)")
        out = np.empty((len(self), self.t.size))
        for first, raw in self.chunks:
            out[first:first + raw.shape[2]] = raw[:, where[0], :].T  # one copy, no temporaries
        if scale is not None:
            key, k = scale
            factor = self.floats[key][k]  # (B,)
            if key == "cl_rm":
                np.abs(out, out=out)
            if not np.all(factor == 1.0):
                out *= factor[:, None]
        return out

    @property
    def dissipated(self) -> np.ndarray:
        """Energy dissipated per clutch over the run, shape (batch, n_clutches). [J]"""
        if not self.metadata.get("energy", True):
            raise ValueError("energies were not integrated (simulate_batch(..., energy=False))")
        L = RawLayout.of(self.compiled)
        start = 2 * L.ndof + L.nkin
        return self.final[start:start + L.ncl].T.copy()

    @property
    def ok(self) -> np.ndarray:
        return np.array([s == "ok" for s in self.status])
