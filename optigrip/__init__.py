"""optigrip: optimal, certified finger placements on planar parts.

Load or build a problem, solve it, and read a typed result whose ``check`` says how the answer was
verified independently::

    import optigrip
    problem = optigrip.load("problems/fourth-finger-case3.yaml")
    result = optigrip.solve(problem)
    print(result.status, result.objective.value, result.check.method, result.check.agrees)
    print(result)                         # a short summary; in a notebook the result shows its figure too
    fig = optigrip.plot(result, "grip.png")   # the matplotlib figure, also saved
    text = result.to_json()               # the JSON document as text; result.to_dict() as data

``docs/example.ipynb`` walks through this on the bundled demos.

Importing this package is cheap: the solver stack (CasADi, SciPy, the certificates) loads when first used.
"""
from __future__ import annotations

from pathlib import Path

__version__ = "0.2.0"

#: The repository's top-level folders that are sub-packages of ``optigrip`` (setup.py's ``MAPPED``).
MAPPED = ("models", "formulations", "reporting", "problems")


class _CheckoutFinder:
    """In a source checkout the sub-packages live beside this folder (models/, formulations/, reporting/,
    problems/, as the repository lays them out); an install copies them in here. This finder maps exactly
    those four names, so ``optigrip.tests`` or ``optigrip.optigrip`` do not import from a checkout."""

    def __init__(self, root: Path):
        self.root = root

    def find_spec(self, fullname: str, path=None, target=None):
        parent, _, child = fullname.rpartition(".")
        if parent != __name__ or child not in MAPPED:
            return None
        import importlib.util

        folder = self.root / child
        return importlib.util.spec_from_file_location(fullname, folder / "__init__.py",
                                                      submodule_search_locations=[str(folder)])


_root = Path(__file__).resolve().parent.parent
if not (Path(__file__).parent / "models").is_dir() and (_root / "models" / "__init__.py").is_file():
    import sys

    sys.meta_path.insert(0, _CheckoutFinder(_root))


_API = {
    "load": "optigrip.api", "loads": "optigrip.api", "from_dict": "optigrip.api", "from_polygon": "optigrip.api",
    "solve": "optigrip.api", "available_solvers": "optigrip.api", "problem_kinds": "optigrip.api",
    "schema": "optigrip.api", "families": "optigrip.models.registry", "run_batch": "optigrip.executors",
    "Problem": "optigrip.models.spec", "Result": "optigrip.models.result", "Settings": "optigrip.pipeline",
    "InputError": "optigrip.models.errors", "plot": "optigrip.reporting.plot",
}
#: Sub-modules of the public API, imported on first access (``backends`` loads CasADi; ``references`` the
#: families' geometry): the surface below the problem level.
_MODULES = ("backends", "references")
__all__ = ["__version__", *_API, *_MODULES]


def __getattr__(name: str):
    if name in _MODULES:
        import importlib

        return importlib.import_module(f"optigrip.{name}")
    if name in _API:
        import importlib

        value = getattr(importlib.import_module(_API[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'optigrip' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
