"""The library API: load or build a problem, solve it, read the typed result.

>>> import optigrip
>>> problem = optigrip.from_polygon([[0, 0], [3, 0], [1, 2]], problem="prehension", friction=0.5)
>>> result = optigrip.solve(problem)
>>> result.status, round(result.objective.value, 6), result.check.agrees
('optimal', 2.0, True)
"""
from __future__ import annotations

import numbers
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from optigrip.models.errors import InputError
from optigrip.models.spec import Problem, load_problem, parse_problem
from optigrip.models.yamlio import load_yaml_text

_PATH = "a path to a problem file (str or os.PathLike)"


def _type_error(function: str, argument: str, accepted: str, value) -> TypeError:
    return TypeError(f"{function}(): argument {argument!r} must be {accepted}, got {type(value).__name__}")


def _check_path(function: str, argument: str, value) -> None:
    if not isinstance(value, (str, os.PathLike)) or isinstance(value, bytes):
        raise _type_error(function, argument, _PATH, value)


def _check_flag(function: str, argument: str, value) -> None:
    if not isinstance(value, (bool, np.bool_)):
        raise _type_error(function, argument, "True or False", value)


def _plain(value, where: str):
    """``value`` with numpy scalars and arrays turned into Python numbers and lists (numpy integers count
    as integers, numpy floats as floats); complex numbers are refused, never cast."""
    if isinstance(value, Mapping):
        return {k: _plain(v, f"{where}.{k}" if where else str(k)) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, (complex, np.complexfloating)):
        raise TypeError(f"{where or 'value'} is the complex number {value!r}; coordinates and values must be real "
                        "numbers (int or float, numpy's included)")
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def load(path: str | Path, *, allow_outside: bool = False) -> Problem:
    """Read and validate a problem file (YAML or JSON); bad input raises :class:`optigrip.InputError`.

    ``allow_outside`` lets the problem's outline file (``object.file``) lie outside the problem file's
    folder (refused by default: a problem file is data, it must not make optigrip read anything else).
    """
    _check_path("load", "path", path)
    _check_flag("load", "allow_outside", allow_outside)
    return load_problem(path, allow_outside=bool(allow_outside))


def loads(text: str, source: str = "<string>", *, allow_outside: bool = False) -> Problem:
    """Validate a problem given as YAML or JSON text; ``source`` names it in error messages. Relative
    outline files are read from the working folder, and only from inside it unless ``allow_outside``."""
    if not isinstance(text, str):
        raise _type_error("loads", "text", "YAML or JSON text (str; decode bytes first)", text)
    if not isinstance(source, str):
        raise _type_error("loads", "source", "a str naming the text in messages", source)
    _check_flag("loads", "allow_outside", allow_outside)
    return parse_problem(load_yaml_text(text, source), source, allow_outside=bool(allow_outside))


def from_dict(data: Mapping[str, Any], source: str = "<dict>", *, allow_outside: bool = False) -> Problem:
    """Validate a problem given as a mapping of its YAML keys (``{"problem": "prehension", ...}``); numpy
    numbers and arrays are accepted wherever Python numbers and lists are. Relative outline files are
    read from the working folder, and only from inside it unless ``allow_outside``."""
    if not isinstance(data, Mapping):
        raise _type_error("from_dict", "data", "a mapping of the problem's keys (dict)", data)
    if not isinstance(source, str):
        raise _type_error("from_dict", "source", "a str naming the problem in messages", source)
    _check_flag("from_dict", "allow_outside", allow_outside)
    return parse_problem(_plain(data, ""), source, allow_outside=bool(allow_outside))


def _ring(coords, argument: str) -> list[list[float]]:
    """An (n, 2) array of real numbers (numpy integers and floats included) as lists; complex refused."""
    try:
        arr = np.asarray(coords)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"from_polygon(): {argument} must be an (n, 2) array of real numbers ({exc})") from None
    if arr.dtype.kind == "c":
        raise TypeError(f"from_polygon(): {argument} holds complex numbers; coordinates must be real numbers "
                        "(give x and y as two columns)")
    if arr.dtype.kind not in "iuf" or arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise TypeError(f"from_polygon(): {argument} must be an (n, 2) array of real numbers, got an array of "
                        f"shape {arr.shape} and dtype {arr.dtype}")
    return arr[:, :2].astype(float).tolist()


def _open_ring(coords: list) -> list:
    return coords[:-1] if len(coords) > 1 and coords[0] == coords[-1] else coords


def from_polygon(polygon, problem: str, *, center_of_mass=None, name: str = "polygon", **keys) -> Problem:
    """A problem on a part given as a shapely ``Polygon`` or an ``(n, 2)`` array of vertices.

    ``keys`` are the problem's other YAML keys (``friction=0.5``, ``edges=[0, 1, 2, 2]``, ...; numpy
    numbers accepted). A shapely polygon's closing vertex is dropped and its holes are kept: the centre
    of mass is that of the region with the holes removed, as for the same part given as WKT.
    """
    if not isinstance(problem, str):
        raise _type_error("from_polygon", "problem", "the name of a problem kind (str)", problem)
    if not isinstance(name, str):
        raise _type_error("from_polygon", "name", "a str", name)
    obj: dict[str, Any] = {}
    if hasattr(polygon, "geom_type"):  # shapely
        if polygon.geom_type != "Polygon" or polygon.is_empty:
            raise TypeError(f"from_polygon(): argument 'polygon' must be one non-empty shapely Polygon or an (n, 2) "
                            f"array, got a {polygon.geom_type}{' (empty)' if polygon.is_empty else ''}")
        obj["vertices"] = _open_ring(_ring(polygon.exterior.coords, "the polygon's exterior"))
        holes = [_open_ring(_ring(r.coords, f"hole {i}")) for i, r in enumerate(polygon.interiors)]
        if holes:
            obj["holes"] = holes
    elif isinstance(polygon, (str, bytes, Mapping)) or polygon is None:
        raise _type_error("from_polygon", "polygon", "a shapely Polygon or an (n, 2) array of vertices", polygon)
    else:
        obj["vertices"] = _ring(polygon, "argument 'polygon'")
    if center_of_mass is not None:
        point = _plain(center_of_mass, "center_of_mass")
        if not isinstance(point, list) or len(point) != 2 or not all(isinstance(c, numbers.Real) for c in point):
            raise TypeError("from_polygon(): argument 'center_of_mass' must be a point [x, y] of two real numbers")
        obj["center_of_mass"] = [float(c) for c in point]
    return parse_problem({"name": name, "problem": problem, "object": obj, **_plain(keys, "")}, f"<{name}>")


def _check_top(top) -> int:
    if isinstance(top, (bool, np.bool_)) or not isinstance(top, (int, np.integer)):
        raise _type_error("solve", "top", "an integer ≥ 1 (how many runners-up a search ranks)", top)
    if top < 1:
        raise InputError(f"must be an integer ≥ 1 (how many runners-up a search ranks), got {int(top)}", key="top")
    return int(top)


def solve(problem: Problem | str | Path, *, solver: str | None = None, options: Mapping[str, Any] | None = None,
          top: int = 5, progress: bool | Callable = False, exhaustive: bool = False):
    """Solve and cross-check a problem (a :class:`Problem` or a file path); returns a :class:`Result`.

    Parameters
    ----------
    problem
        A :class:`Problem` (from :func:`load`, :func:`loads`, :func:`from_dict`, :func:`from_polygon`) or
        a path to a problem file (read with ``load``'s defaults).
    solver, options
        NLP plugin (see :func:`available_solvers`) and its options; default: the problem's ``solver``
        block, else Ipopt.
    top
        How many runners-up a search ranks: an integer ≥ 1 (numpy integers accepted).
    progress
        ``False`` (default), ``True`` for a bar on stderr, or a callable ``progress(done, total, label)``.
    exhaustive
        Searches solve every candidate instead of pruning by certified bounds.

    Raises
    ------
    TypeError
        An argument of the wrong type (the message names it and what is accepted).
    InputError
        A bad problem file, or a value out of range (``top < 1``).
    """
    from dataclasses import replace

    from optigrip.pipeline import Settings, solve_problem

    if not isinstance(problem, Problem):
        if not isinstance(problem, (str, os.PathLike)) or isinstance(problem, bytes):
            accepted = f"a Problem (optigrip.load, loads, from_dict, from_polygon) or {_PATH}"
            raise _type_error("solve", "problem", accepted, problem)
        problem = load_problem(problem)
    if solver is not None and not isinstance(solver, str):
        raise _type_error("solve", "solver", "None or the name of an NLP plugin (str)", solver)
    if options is not None and not isinstance(options, Mapping):
        raise _type_error("solve", "options", "None or a mapping of solver options (dict)", options)
    top = _check_top(top)
    if not (isinstance(progress, (bool, np.bool_)) or callable(progress)):
        raise _type_error("solve", "progress", "True, False or a callable progress(done, total, label)", progress)
    _check_flag("solve", "exhaustive", exhaustive)
    if progress is True or progress is np.True_:  # a bar on stderr
        from optigrip.reporting.progress import RichBar

        progress = RichBar()
    settings = Settings.for_problem(problem, solver, top=top, progress=progress or None, exhaustive=bool(exhaustive))
    if options is not None:
        settings = replace(settings, options=_plain(options, "options"))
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
