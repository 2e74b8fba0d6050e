"""The raw output layout both integrators write, one row per output time.

Rows hold, in this order: cluster angles q [rad] and speeds w [rad/s] (ndof each),
kinematic cluster angles and speeds (nkin each), per clutch the relative speed w_rel
[rad/s], torque on node b tau [N*m], mode [-] and normal force F_n [N], per
spring-damper the torque on node b [N*m], then the integrated energies: per clutch the
dissipated energy [J], the damper losses [J] and the work of all sources [J].
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def output_count(t_end: float, output_interval: float) -> int:
    """Output times 0, h, 2h, ... up to ``t_end`` (h = ``output_interval``; 1e-9 round-off slack)."""
    return math.floor(t_end / output_interval + 1e-9) + 1


def fixed_step(output_interval: float, dt: float) -> tuple[float, int]:
    """The fixed step rounded down to ``output_interval / n_sub`` and ``n_sub`` (steps per output)."""
    n_sub = max(1, math.ceil(output_interval / dt - 1e-9))
    return output_interval / n_sub, n_sub


@dataclass(frozen=True)
class RawLayout:
    ndof: int
    nkin: int
    ncl: int
    nsp: int

    def _sizes(self):
        return [("q", self.ndof), ("w", self.ndof), ("qk", self.nkin), ("wk", self.nkin),
                ("cl_dw", self.ncl), ("cl_tau", self.ncl), ("cl_mode", self.ncl), ("cl_F", self.ncl),
                ("sp_tau", self.nsp), ("E_cl", self.ncl), ("E_damp", 1), ("W_src", 1)]

    def slices(self) -> dict:
        out, start = {}, 0
        for name, n in self._sizes():
            out[name] = slice(start, start + n)
            start += n
        return out

    @property
    def size(self) -> int:
        return sum(n for _, n in self._sizes())

    @classmethod
    def of(cls, compiled) -> "RawLayout":
        return cls(len(compiled.dof_names), len(compiled.kin_names),
                   len(compiled.clutch_names), len(compiled.spring_names))


# event kinds, shared by both integrators
EVENT_KINDS = {1: "stick", 2: "breakaway", 3: "reverse", 4: "open", 5: "close"}
EVENT_CODES = {v: k for k, v in EVENT_KINDS.items()}
