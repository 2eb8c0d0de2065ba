"""Solving many problem files: serially or over a process pool, with a progress bar on a terminal.

Each worker process compiles its own solvers (CasADi functions do not cross processes); results come
back in the order of the files.  Plugin chatter on stdout is kept away (:mod:`reporting.quiet`).
"""
from __future__ import annotations

import io
import multiprocessing as mp
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager, redirect_stdout
from dataclasses import dataclass

from optigrip.models.errors import InputError
from optigrip.models.result import Result
from optigrip.reporting.quiet import solver_output


@dataclass(frozen=True)
class Outcome:
    """One file's outcome: a result, or the input error that stopped it."""

    path: str
    result: Result | None = None
    error: str | None = None


#: Options that make a plugin print its iterations and status (``-v``); the file's own options win.
VERBOSE_OPTIONS = {
    "ipopt": {"print_time": True, "ipopt": {"print_level": 5, "sb": "yes"}},
    "sqpmethod": {"print_time": True, "print_header": True, "print_iteration": True, "print_status": True},
    "feasiblesqpmethod": {"print_time": True, "print_header": True, "print_iteration": True,
                          "print_status": True},
    "bonmin": {"print_time": True, "bonmin": {"print_level": 5}},
}


def _verbose(settings):
    from dataclasses import replace

    from optigrip.formulations import plugins
    from optigrip.formulations.plugins import merge_options

    extra = VERBOSE_OPTIONS.get(settings.solver, {"print_time": True} if plugins.plugin(settings.solver).casadi else {})
    return replace(settings, options=merge_options(extra, settings.options))


@contextmanager
def _quiet(verbose: bool) -> Iterator[None]:
    """Plugin output off stdout: at the descriptor (C/C++ writes) and at ``sys.stdout`` (CasADi sends
    its log through Python's stdout, which an in-process caller may have replaced)."""
    target = sys.stderr if verbose else io.StringIO()
    with solver_output("stderr" if verbose else None), redirect_stdout(target):
        yield


def solve_one(path: str, solver: str | None = None, top: int = 5, progress: bool | None = None,
              exhaustive: bool = False, verbose: bool = False) -> Outcome:
    """Load, solve and cross-check one file; never raises for bad input or a crashing solve.

    ``verbose``: the plugin prints its log, to stderr (stdout stays for results).
    """
    from optigrip.formulations.backend import check_options, check_solver
    from optigrip.models.spec import load_problem
    from optigrip.pipeline import Settings, failed_result, solve_problem

    try:
        problem = load_problem(path)
        from optigrip.reporting.progress import callback

        settings = Settings.for_problem(problem, solver, top=top, progress=callback(progress),
                                        exhaustive=exhaustive)
        check_solver(settings.solver)
        with _quiet(False):
            check_options(settings.solver, settings.options)
        if verbose:
            settings = _verbose(settings)
    except InputError as err:
        key = err.key if not (solver and err.key == "solver.name") else "--solver"
        return Outcome(path, error=str(err.located(file=path, key=key)))
    except (RecursionError, MemoryError, ValueError, TypeError, KeyError, AttributeError) as exc:
        # validation itself broke: a bug, but this file's, never the batch's (reported as its input error)
        return Outcome(path, error=f"{path}: internal error while validating ({type(exc).__name__}: "
                                   f"{str(exc)[:200]}); please report this file")
    try:
        with _quiet(verbose):
            return Outcome(path, result=solve_problem(problem, settings))
    except InputError as err:
        return Outcome(path, error=str(err.located(file=path)))
    except Exception as exc:  # reported as a failed solve, never a traceback
        return Outcome(path, result=failed_result(problem, f"{type(exc).__name__}: {exc}", settings.solver))


def preload(kinds=None) -> None:
    """Import the family modules now, so forked workers inherit them instead of importing each time."""
    from optigrip.models import registry

    for kind in registry.kinds():
        if kinds is None or kind in kinds:
            try:
                registry.family_for(kind).solver_module()
            except Exception:  # a family that does not import is reported when a problem needs it
                pass


def _pool_context():
    # fork: workers start with the modules already imported (spawn would re-import casadi per worker)
    return mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None


def _show_bar(n: int, progress: bool | None) -> bool:
    return sys.stderr.isatty() and n > 1 if progress is None else bool(progress) and n > 1


def solve_many(paths: Sequence[str], solver: str | None = None, top: int = 5, workers: int = 1,
               progress: bool | None = None, exhaustive: bool = False, verbose: bool = False) -> list[Outcome]:
    """Outcomes of all ``paths`` in order; ``workers > 1`` solves them in a process pool.

    A bar over the files is drawn on stderr when it is a terminal (``progress=None``); the searches
    inside then run without their own bars (rich allows one live display at a time).
    """
    from optigrip.reporting.progress import track

    bar = _show_bar(len(paths), progress)
    inner = False if (bar or workers > 1) else progress
    if workers <= 1 or len(paths) <= 1:
        items = track(paths, len(paths), "solving", enabled=bar)
        return [solve_one(p, solver, top, inner, exhaustive, verbose) for p in items]
    preload()
    with ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context()) as pool:
        futures = [pool.submit(solve_one, p, solver, top, inner, exhaustive, verbose) for p in paths]
        for future in track(iter(futures), len(futures), f"solving ({workers} workers)", enabled=bar):
            future.exception()  # wait in submission order so the bar advances as files finish
        return [_collect(f, p, solver) for f, p in zip(futures, paths)]


def _collect(future, path: str, solver: str | None) -> Outcome:
    """A worker's outcome; a worker that died (crashing plugin) becomes a failed result."""
    exc = future.exception()
    if exc is None:
        return future.result()
    from optigrip.models.spec import load_problem
    from optigrip.pipeline import failed_result

    problem = load_problem(path)
    return Outcome(path, result=failed_result(problem, f"worker died: {type(exc).__name__}: {exc}",
                                              solver or problem.spec.solver.name))
