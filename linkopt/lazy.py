"""The lazy seam of a package (PEP 562), one engine for every layer's ``__init__``.

A seam lists its public names and the submodule each one lives in; a name's module is imported on its
first lookup (``from linkopt.analysis import certify`` imports ``linkopt.analysis.robustness`` then, not
before), so importing a low layer loads nothing it does not use. This module imports only the standard
library: any layer may use it.
"""

from __future__ import annotations

import importlib
import sys
from typing import Callable, Mapping

__all__ = ["lazy_seam"]


def lazy_seam(package: str, table: Mapping[str, str], before: Callable[[str], None] | None = None):
    """``(__getattr__, __dir__)`` for the package named ``package``, whose public names live in its submodules
    ``table[name]`` (relative to the package: ``"robustness"``, or ``"io"`` at the top level).
    ``before(module)`` runs before a name's module is imported (the io seam loads its export formats there,
    so that the registry they fill is complete on first use). A found name is bound in the package, so later
    lookups skip the hook."""
    namespace = sys.modules[package].__dict__

    def __getattr__(name: str):
        if name not in table:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        if before is not None:
            before(table[name])
        value = getattr(importlib.import_module(f".{table[name]}", package), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted([*namespace, *table])

    return __getattr__, __dir__
