# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Optional dependencies: each belongs to an extra of the package (pip install 'lara[gym]')."""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["MissingDependency", "require"]

#: The extra that installs each optional module.
EXTRAS = {"gymnasium": "gym", "matplotlib": "plot", "pandas": "analysis", "scipy": "analysis",
          "statsmodels": "analysis", "pyDOE3": "sweep", "ray": "ray", "pyarrow": "parquet"}


class MissingDependency(ImportError):
    """An optional dependency is not installed; the message names the extra that installs it."""


def require(module: str, what: str) -> ModuleType:
    """The module `module`, or MissingDependency saying that `what` needs it and which extra
    of lara installs it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        extra = EXTRAS.get(module.split(".")[0], "all")
        raise MissingDependency(f"{what} needs {module.split('.')[0]}: pip install 'lara[{extra}]'") from None
