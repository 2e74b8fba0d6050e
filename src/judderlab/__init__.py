"""judderlab — predict clutch judder from friction laws.

Importing the package is cheap on purpose: no numpy, scipy, numba, matplotlib or pint
is imported here, so ``judderlab --help`` starts instantly.  Import the sub-packages
(``judderlab.drivetrain``, ``judderlab.friction``, ...) for the actual work.
"""

from importlib.metadata import PackageNotFoundError, version as _distribution_version

try:
    __version__: str = _distribution_version("judderlab")
except PackageNotFoundError:  # running from a source tree that was never installed
    from judderlab._version import __version__

__all__ = ["__version__"]
