"""The library API: load or build a problem, solve it, read the typed result.

>>> import optigrip
>>> problem = optigrip.from_polygon([[0, 0], [3, 0], [1, 2]], problem="prehension", friction=0.5)
>>> result = optigrip.solve(problem)
>>> result.status, round(result.objective.value, 6), result.check.agrees
('optimal', 2.0, True)
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from optigrip.models.spec import Problem, load_problem, parse_problem
from optigrip.models.yamlio import load_yaml_text


def load(path: str | Path) -> Problem:
    """Read and validate a problem file (YAML or JSON); bad input raises :class:`optigrip.InputError`."""
    return load_problem(path)


def loads(text: str, source: str = "<string>") -> Problem:
    """Validate a problem given as YAML or JSON text; ``source`` names it in error messages."""
    return parse_problem(load_yaml_text(text, source), source)


def from_dict(data: Mapping[str, Any], source: str = "<dict>") -> Problem:
    """Validate a problem given as a mapping of its YAML keys (``{"problem": "prehension", ...}``)."""
    return parse_problem(dict(data), source)


def from_polygon(polygon, problem: str, *, center_of_mass=None, name: str = "polygon", **keys) -> Problem:
    """A problem on a part given as a shapely ``Polygon`` or an ``(n, 2)`` array of vertices.

    ``keys`` are the problem's other YAML keys (``friction=0.5``, ``edges=[0, 1, 2, 2]``, ...). A shapely
    polygon's closing vertex is dropped; its holes, if any, are not used by this constructor.
    """
    import numpy as np

    exterior = getattr(polygon, "exterior", None)
    coords = np.asarray(exterior.coords if exterior is not None else polygon, dtype=float)
    if exterior is not None and len(coords) > 1 and np.array_equal(coords[0], coords[-1]):
        coords = coords[:-1]
    obj: dict[str, Any] = {"vertices": coords.tolist()}
    if center_of_mass is not None:
        obj["center_of_mass"] = [float(c) for c in center_of_mass]
    return parse_problem({"name": name, "problem": problem, "object": obj, **keys}, f"<{name}>")


def solve(problem: Problem | str | Path, *, solver: str | None = None, options: Mapping[str, Any] | None = None,
          top: int = 5, progress=False, exhaustive: bool = False):
    """Solve and cross-check a problem (a :class:`Problem` or a file path); returns a :class:`Result`.

    Parameters
    ----------
    solver, options
        NLP plugin (see :func:`available_solvers`) and its options; default: the problem's ``solver``
        block, else Ipopt.
    top
        How many runners-up a search ranks.
    progress
        ``False`` (default), ``True`` for a bar on stderr, or a callable ``progress(done, total, label)``.
    exhaustive
        Searches solve every candidate instead of pruning by certified bounds.
    """
    from dataclasses import replace

    from optigrip.pipeline import Settings, solve_problem

    if not isinstance(problem, Problem):
        problem = load_problem(problem)
    if progress is True:  # a bar on stderr
        from optigrip.reporting.progress import RichBar

        progress = RichBar()
    settings = Settings.for_problem(problem, solver, top=top, progress=progress or None, exhaustive=exhaustive)
    if options is not None:
        settings = replace(settings, options=dict(options))
    return solve_problem(problem, settings)


def available_solvers() -> tuple[str, ...]:
    """The NLP plugins that load on this machine (CasADi plugins, then SciPy SLSQP)."""
    from optigrip.formulations.backend import available_solvers as plugins

    return plugins()


def problem_kinds() -> tuple[str, ...]:
    """The problem kinds the registered families solve."""
    from optigrip.models import registry

    return registry.kinds()


def schema() -> dict:
    """JSON Schema of a problem file (every registered kind), for editors and validators."""
    from optigrip.models.spec import spec_schema

    return spec_schema()
