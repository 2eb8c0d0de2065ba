"""Figure files of a result, as the CLI writes them (``--plot PATH``); the drawing is in :mod:`.plots`.

:func:`plot` is the public ``optigrip.plot``. Kept as the CLI's entry point: :func:`save`, :func:`path_for`, :func:`plot_format`, and the names older
callers import (:func:`figure_for`, :func:`to_bytes`, the wrench geometry).
"""
from __future__ import annotations

from pathlib import Path

from optigrip.models.result import Result
from optigrip.models.spec import Problem
from optigrip.reporting.plots import closes, epsilon_curve, face_distances, figure_for, has_curve, has_hull, to_bytes

__all__ = ["FORMATS", "plot", "closes", "epsilon_curve", "face_distances", "figure_for", "has_curve", "has_hull",
           "path_for", "plot_format", "save", "to_bytes"]

FORMATS = {".png": "png", ".svg": "svg"}


def plot_format(path: str | Path) -> str:
    """``png`` or ``svg`` from a file name; anything else is an input error."""
    from optigrip.models.errors import InputError

    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise InputError(f"plot file must end in .png or .svg, got {str(path)!r}", key="--plot")
    return fmt


def path_for(path: str | Path, name: str, many: bool) -> Path:
    """The plot file of problem ``name``: ``path`` itself for one problem, else ``stem-name.suffix``."""
    path = Path(path)
    if not many:
        return path
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
    return path.with_name(f"{path.stem}-{safe}{path.suffix}")


def save(problem: Problem, result: Result, path: str | Path) -> Path:
    """Write the figure of ``result`` to ``path`` (PNG or SVG by suffix)."""
    path = Path(path)
    fmt = plot_format(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure_for(problem, result).savefig(path, format=fmt, dpi=110)
    return path


def plot(result: Result, path: str | Path | None = None, problem: Problem | None = None):
    """The figure of ``result`` (a :class:`matplotlib.figure.Figure`), also written to ``path`` (PNG or SVG
    by suffix) when given.

    The figure needs the part's geometry, which a result does not carry: give the ``problem`` it was solved
    from, or leave it out and the problem is read again from ``result.source`` (the file
    ``optigrip.load`` read; a problem built in memory has none, so pass it).
    """
    from optigrip.models.errors import InputError

    if problem is None:
        source = result.source
        if source is None or not Path(source).is_file():
            raise InputError(f"result {result.name!r} has no problem file to draw it from ({source!r}): "
                             "pass problem=, e.g. optigrip.plot(result, problem=problem)", key="problem")
        from optigrip.models.spec import load_problem

        problem = load_problem(source)
    fig = figure_for(problem, result)
    if path is not None:
        path = Path(path)
        fmt = plot_format(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, format=fmt, dpi=110)
    return fig
