"""The drivetrain engine: components, networks, signals, integrators.

Every rig (judder bench, wear dynamometer, vehicle) is a network of rotating inertias
joined by spring-dampers, gears and friction clutches, driven by torque or speed
sources. Build a :class:`Network` from components, then call :func:`simulate` (one
scenario, reference or batch solver) or :func:`simulate_batch` (many parameter sets of
one topology on the fixed-step kernel).
"""

from judderlab.drivetrain.components import (  # noqa: F401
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
    mean_radius_uniform_wear,
)
from judderlab.drivetrain.network import Network, compile_network, with_parameters  # noqa: F401
from judderlab.drivetrain.signals import Constant, Product, Ramp, Sine, Step, Sum, Table  # noqa: F401
from judderlab.drivetrain.simulate import simulate, simulate_batch  # noqa: F401

__all__ = [
    "Brake", "Clutch", "compile_network", "Constant", "Damper", "Fixed", "Gear", "GROUND",
    "Inertia", "mean_radius_uniform_wear", "Network", "Product", "Ramp", "simulate",
    "simulate_batch", "Sine", "SpeedSource", "SpringDamper", "Step", "Sum", "Table", "TorqueSource",
    "with_parameters",
]
