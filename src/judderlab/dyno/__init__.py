"""The wear dynamometer (Sincotec KDK24, thesis §5.3) on the drivetrain engine, and
synthetic engagement records with known friction laws for testing the identification."""

from judderlab.dyno.preset import RPM, DynoParameters, dyno_network  # noqa: F401
from judderlab.dyno.synth import EngagementTruth, SyntheticRecord, synthesize_engagements  # noqa: F401

__all__ = [
    "dyno_network", "DynoParameters", "EngagementTruth", "RPM", "synthesize_engagements",
    "SyntheticRecord",
]
