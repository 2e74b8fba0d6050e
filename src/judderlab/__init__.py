"""judderlab — predict clutch judder from friction laws.

Importing the package is cheap on purpose: no numpy, scipy, numba, matplotlib or pint
is imported here, so ``judderlab --help`` starts instantly.  Import the sub-packages
(``judderlab.drivetrain``, ``judderlab.friction``, ...) for the actual work.
"""

# the one place the version is written (pyproject.toml reads it from there too); not
# importlib.metadata, whose import alone takes about 0.2 s of every command's start
from judderlab._version import __version__

__all__ = ["__version__"]
