"""Friction-coefficient laws mu(v) and, later, materials (named conditions -> law)."""

from judderlab.friction.laws import (  # noqa: F401
    FrictionLaw,
    LinearFriction,
    PolynomialFriction,
    StribeckFriction,
    TableFriction,
    friction_linear,
    friction_polynomial,
    friction_stribeck,
    friction_table,
)
