"""Names of a package imported from their modules on first use (PEP 562), shown by ``dir()``.

A package that must stay light to import (``import judderlab.vehicle`` without numpy)
lists where each public name lives and takes its ``__getattr__`` and ``__dir__`` from here::

    _WHERE = {"simulate_launch": "launch", "load_vehicle": "preset"}
    __getattr__, __dir__ = lazy_names(__name__, _WHERE, __all__)
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["lazy_names"]


def lazy_names(package: str, where: dict, public):
    """``(__getattr__, __dir__)`` for ``package``: ``where`` maps a name to the submodule
    (relative to ``package``) it is imported from; ``public`` is the package's ``__all__``."""

    def __getattr__(name):  # noqa: N807 - the module hook's own name
        if name in where:
            return getattr(importlib.import_module(f"{package}.{where[name]}"), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():  # noqa: N807
        return sorted(set(vars(sys.modules[package])) | set(public))

    return __getattr__, __dir__
