"""The thesis's own 5-DOF / 4-DOF vehicle equations (5.9-5.15) as a special case of the engine.

Slip phase, Eqs. (5.9)-(5.14) of [1]::

    T_emb = i F r_m mu(v),  v = r_m (theta1' - theta2')
    J1 theta1'' = T - T_emb - C1 theta1'
    J2 theta2'' = T_emb - K1 (theta2 - theta3)
    J3 theta3'' = K1 (theta2 - theta3) - K2 (theta3 - theta4) - C3 theta3'
    J4 theta4'' = K2 (theta3 - theta4) - K3 (theta4 - theta5) - C4 theta4'
    J5 theta5'' = K3 (theta4 - theta5)

Locked phase (5.15 ff.): J2 joins J1, J1 theta1'' = T - K1 (theta1 - theta3) - C1 theta1'.

As printed there are no gear ratios (everything reflected to one shaft), the dampers
act on absolute speeds (to ground), the shafts have no damping of their own and there is
no road load. The friction is read as a function of the sliding speed at the mean
radius (docs/thesis.md, Maucher's driveline); the printed T_emb writes the relative speed as engine minus
*gearbox* speed, but the clutch sits between J1 and J2, so engine minus disc is used.

:func:`gregori_network` builds exactly this on the engine's components (inertias,
springs, dampers to ground, a clutch with a constant normal force, a constant torque);
:func:`reflected_parameters` reduces a :class:`~judderlab.vehicle.preset.VehicleParameters`
to the one-shaft form (inertias / ratio^2, stiffnesses / ratio^2).

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010, §5.5.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["GregoriParameters", "gregori_network", "reflected_parameters"]


@dataclass(frozen=True)
class GregoriParameters:
    """Parameters of Eqs. (5.9)-(5.15), all on the engine shaft.

    inertias (J1..J5) [kg*m^2]; stiffnesses (K1, K2, K3) [N*m/rad]; dampings (C1, C3, C4)
    to ground [N*m*s/rad]; torque T [N*m]; normal_force F [N]; mean_radius r_m [m];
    surfaces i [-]; engine_speed: theta1' at t = 0 [rad/s] (the others start at rest).
    """

    inertias: tuple
    stiffnesses: tuple
    dampings: tuple
    torque: float
    normal_force: float
    mean_radius: float
    surfaces: int = 2
    engine_speed: float = 0.0


def gregori_network(p: GregoriParameters, law):
    """The 5-DOF network of Eqs. (5.9)-(5.14); the clutch's stick gives the 4-DOF (5.15).

    Node names J1 ... J5; clutch ``clutch`` (a = J1, b = J2); springs ``K1``, ``K2``,
    ``K3``; dampers ``C1``, ``C3``, ``C4``; torque source ``T``.
    """
    from judderlab.drivetrain import (
        Clutch,
        Constant,
        Damper,
        Inertia,
        Network,
        SpringDamper,
        TorqueSource,
    )

    j1, j2, j3, j4, j5 = p.inertias
    k1, k2, k3 = p.stiffnesses
    c1, c3, c4 = p.dampings
    return Network((
        Inertia("J1", j1, w0=p.engine_speed),
        Inertia("J2", j2), Inertia("J3", j3), Inertia("J4", j4), Inertia("J5", j5),
        TorqueSource("T", "J1", Constant(p.torque)),
        Damper("C1", "J1", c1),
        Clutch("clutch", "J1", "J2", Constant(p.normal_force), law, p.mean_radius, surfaces=p.surfaces),
        SpringDamper("K1", "J2", "J3", k1),
        SpringDamper("K2", "J3", "J4", k2),
        SpringDamper("K3", "J4", "J5", k3),
        Damper("C3", "J3", c3),
        Damper("C4", "J4", c4),
    ))


def reflected_parameters(vehicle, *, torque: float, normal_force: float, engine_speed: float,
                         dampings=(0.0, 0.0, 0.0)) -> GregoriParameters:
    """``vehicle`` reduced to the thesis's one-shaft form (gear ratios reflected).

    J3 = gearbox + gearbox output / i_g^2, J4 = (differential + axle / i_f^2) / i_g^2,
    J5 = (m r_w^2 + wheels) / (i_g i_f)^2; K2 / i_g^2, K3 / (i_g i_f)^2. No road load.
    """
    ig, i_all = vehicle.gear_ratio, vehicle.overall_ratio
    inertias = (
        vehicle.engine_side_inertia,
        vehicle.disc_inertia,
        vehicle.gearbox_inertia + vehicle.gearbox_output_inertia / ig**2,
        (vehicle.differential_inertia + vehicle.axle_inertia / vehicle.final_drive_ratio**2) / ig**2,
        (vehicle.vehicle_inertia + vehicle.wheel_inertia) / i_all**2,
    )
    stiffnesses = (vehicle.disc_damper_stiffness, vehicle.prop_shaft_stiffness / ig**2,
                   vehicle.half_shaft_stiffness / i_all**2)
    return GregoriParameters(inertias, stiffnesses, tuple(dampings), torque, normal_force,
                             vehicle.mean_radius, int(vehicle.surfaces), engine_speed)
