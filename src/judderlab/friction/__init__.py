"""Friction-coefficient laws mu(v), their registry, and materials (named conditions -> law).

Every law is declared once in the registry (:mod:`judderlab.friction.registry`); the
model and material files, the ``--law`` text form (:func:`parse_law`), describing and
writing a law, the programme's scatter and both kernels' dispatch derive from it.
"""

from judderlab.friction.laws import (  # noqa: F401  (registers the static laws first)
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
from judderlab.friction.dynamic import DahlFriction, LuGreFriction  # noqa: F401,E402
from judderlab.friction.registry import (  # noqa: F401,E402
    REQUIRED,
    LawSpec,
    Param,
    describe_law,
    kernel_codes,
    law_from_mapping,
    law_names,
    law_spec,
    law_to_mapping,
    parse_law,
    register_law,
    unregister_law,
    registered_laws,
    scatter_law,
)


def load_material(name_or_path):
    """A shipped material by name (``"F8"``, ``"gregori2010_F8"``) or a material file's path.

    See :func:`judderlab.friction.materials.load_material`.
    """
    from judderlab.friction.materials import load_material as _load

    return _load(name_or_path)


__all__ = [
    "FrictionLaw", "LinearFriction", "PolynomialFriction", "StribeckFriction", "TableFriction",
    "DahlFriction", "LuGreFriction",
    "friction_linear", "friction_polynomial", "friction_stribeck", "friction_table",
    "REQUIRED", "LawSpec", "Param", "register_law", "unregister_law", "registered_laws", "law_spec", "law_names", "kernel_codes",
    "law_from_mapping", "parse_law", "describe_law", "law_to_mapping", "scatter_law",
    "load_material",
]
