"""Heavy optional imports made on first use, so that loading, validating and most solves never pay for
them: cvxpy (with Clarabel) costs about a second to import and only the conic certificates use it."""
from __future__ import annotations

import importlib
from types import ModuleType


class LazyModule:
    """A stand-in for a module, imported when an attribute is first read (``cp.Variable(...)``)."""

    def __init__(self, name: str):
        self._name = name
        self._module: ModuleType | None = None

    def __getattr__(self, attr: str):
        if self._module is None:
            self._module = importlib.import_module(self._name)
        return getattr(self._module, attr)


cvxpy = LazyModule("cvxpy")
