"""Stability analysis and design maps on the drivetrain engine.

* :func:`linearize`, :func:`linear_modes` - the network linearised about a slipping,
  stuck or open clutch state: M, C, K, eigenvalues, modes (``analysis.linear``);
* :func:`critical_slope` - the friction gradient at which the least-damped mode loses
  stability and the stability margin in N m s (``analysis.stability``);
* :func:`parameter_map`, :func:`parse_axis` - parameter maps by batched simulation beside
  the linear analysis (Maucher's Figs. 38-40; ``analysis.maps``);
* ``analysis.forced`` - normal-force pulsation (Fig. 41);
* ``analysis.pca`` - principal components of R values per material and condition (Fig. 64).

Submodules are imported lazily so that ``import judderlab.analysis`` stays light.
"""

from __future__ import annotations

from judderlab._lazy import lazy_names

__all__ = [
    "LinearModel",
    "Mode",
    "StabilityResult",
    "critical_slope",
    "linear_modes",
    "linearize",
    "modes_of",
    "parameter_map",
    "parse_axis",
]

_WHERE = {
    "linearize": "linear", "linear_modes": "linear", "modes_of": "linear", "LinearModel": "linear",
    "Mode": "linear", "critical_slope": "stability", "StabilityResult": "stability",
    "parameter_map": "maps", "parse_axis": "maps",
}


__getattr__, __dir__ = lazy_names(__name__, _WHERE, __all__)
