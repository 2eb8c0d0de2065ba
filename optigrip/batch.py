"""The unit of work (:class:`Job` -> :class:`Outcome`) and a batch of them, serially or in processes.

:func:`run_job` loads, solves and cross-checks one problem and never raises; its outcome carries the
parsed :class:`~optigrip.models.spec.Problem`, so nothing reads the file again to draw the grip or to
build a failed row.  A problem given on stdin is a job with ``text``; it travels with its outcome like
any other.  Several jobs, or one with a timeout, run through the one guarded runner
(:mod:`optigrip.runner`); results come back in the order of the jobs.  Plugin chatter on stdout is
kept away (:mod:`reporting.quiet`).
"""
from __future__ import annotations

import io
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, redirect_stdout
from dataclasses import dataclass, field, replace
from pathlib import Path

from optigrip.models.errors import InputError
from optigrip.models.result import RawExtras, Result
from optigrip.models.spec import Problem
from optigrip.reporting.quiet import solver_output
from optigrip.runner import Stopped, run_all

#: The name a problem read from stdin (``solve -``) is reported under.
STDIN = "<stdin>"


@dataclass(frozen=True)
class Job:
    """One problem to solve and how: the unit of work of every runner and executor.

    ``path`` names the file (or :data:`STDIN` with the YAML ``text``); ``problem`` is an already parsed
    problem (``compare`` parses once and runs it through every solver).  ``allow_outside`` lets the
    problem read outline files outside its own folder.
    """

    path: str
    solver: str | None = None
    top: int = 5
    exhaustive: bool = False
    verbose: bool = False
    progress: bool | None = False
    allow_outside: bool = False
    text: str | None = None
    problem: Problem | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Outcome:
    """What one job gave: a result, an input error (``error``), or a ``failure`` before the problem was
    read (its worker died or timed out while reading it).  ``problem`` is the parsed problem, if any."""

    path: str
    result: Result | None = None
    error: str | None = None
    problem: Problem | None = field(default=None, compare=False, repr=False)
    failure: str | None = None

    def to_json(self) -> dict:
        """The JSON row: the result's, or ``status`` ``error`` (input error) / ``failed`` without one."""
        if self.result is not None:
            return self.result.to_dict()
        status, message = ("error", self.error) if self.error is not None else ("failed", self.failure)
        return {"file": self.path, "name": Path(self.path).stem, "status": status, "error": message}

    def portable(self) -> Outcome:
        """This outcome with the result's extras as JSON data (for a result whose extras do not pickle)."""
        import json

        if self.result is None:
            return self
        extras = RawExtras(json.loads(json.dumps(self.result.extras.to_json(), default=str)))
        return replace(self, result=replace(self.result, extras=extras))


def failed_outcome(path: str, message: str, problem: Problem | None, solver: str | None = None) -> Outcome:
    """The one builder of a ``failed`` row: a solve that raised, timed out, or whose worker died."""
    if problem is None:
        return Outcome(path, failure=message)
    from optigrip.pipeline import failed_result

    return Outcome(path, result=failed_result(problem, message, solver or problem.spec.solver.name),
                   problem=problem)


def settle(job: Job, value: Outcome | Stopped) -> Outcome:
    """The outcome of a job from what the runner gave back (a :class:`Stopped` becomes a failed row)."""
    if isinstance(value, Stopped):
        return failed_outcome(job.path, value.message, value.problem, job.solver)
    return value


#: Options that make a plugin print its iterations and status (``-v``); the file's own options win.
VERBOSE_OPTIONS = {
    "ipopt": {"print_time": True, "ipopt": {"print_level": 5, "sb": "yes"}},
    "sqpmethod": {"print_time": True, "print_header": True, "print_iteration": True, "print_status": True},
    "feasiblesqpmethod": {"print_time": True, "print_header": True, "print_iteration": True,
                          "print_status": True},
    "bonmin": {"print_time": True, "bonmin": {"print_level": 5}},
}


def _verbose(settings):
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


def load_job(job: Job) -> Problem:
    """The job's problem: given, parsed from its stdin text, or read from its file (raises InputError)."""
    from optigrip.models.spec import load_problem, parse_problem

    outside = {"allow_outside": job.allow_outside}
    if job.problem is not None:
        return job.problem
    if job.text is not None:
        from optigrip.models.yamlio import load_yaml_text

        data = load_yaml_text(job.text, STDIN)
        if isinstance(data, dict):
            data = {"name": "stdin", **data}
        return parse_problem(data, STDIN, **outside)
    return load_problem(job.path, **outside)


#: What validation itself raising means: a bug, but this file's, never the batch's.
_BROKEN = (RecursionError, MemoryError, ValueError, TypeError, KeyError, AttributeError)


def _input_error(job: Job, err: InputError, problem: Problem | None = None) -> Outcome:
    key = err.key if not (job.solver and err.key == "solver.name") else "--solver"
    return Outcome(job.path, error=str(err.located(file=job.path, key=key)), problem=problem)


def _broken(job: Job, exc: BaseException, problem: Problem | None = None) -> Outcome:
    return Outcome(job.path, error=f"{job.path}: internal error while validating ({type(exc).__name__}: "
                                   f"{str(exc)[:200]}); please report this file", problem=problem)


def run_job(job: Job, on_problem: Callable[[Problem], None] | None = None) -> Outcome:
    """Load, solve and cross-check one job; never raises for bad input or a crashing solve.

    ``on_problem(problem)`` is called once the problem is parsed (the guarded runner sends it to the
    parent, so a timeout's failed row has it).  ``job.verbose``: the plugin prints its log to stderr.
    """
    from optigrip.formulations.backend import check_options
    from optigrip.pipeline import Settings, solve_problem
    from optigrip.reporting.progress import callback

    problem, started = None, time.perf_counter()
    try:
        problem = load_job(job)
        if on_problem is not None:
            on_problem(problem)
        settings = Settings.for_problem(problem, job.solver, top=job.top, progress=callback(job.progress),
                                        exhaustive=job.exhaustive)
        with _quiet(False):
            check_options(settings.solver, settings.options)
        if job.verbose:
            settings = _verbose(settings)
    except InputError as err:
        return _input_error(job, err, problem)
    except _BROKEN as exc:
        return _broken(job, exc, problem)
    try:
        with _quiet(job.verbose):
            try:
                return Outcome(job.path, result=solve_problem(problem, settings), problem=problem)
            finally:
                getattr(settings.progress, "close", lambda: None)()  # the bar's line ends before any output
    except InputError as err:
        return _input_error(job, err, problem)
    except Exception as exc:  # reported as a failed solve, never a traceback
        out = failed_outcome(job.path, f"{type(exc).__name__}: {exc}", problem, settings.solver)
        if out.result is None:
            return out
        return replace(out, result=replace(out.result, seconds=time.perf_counter() - started))


def preload(kinds=None) -> None:
    """Import the family modules now, so forked workers inherit them instead of importing each time."""
    from optigrip.models import registry

    for kind in registry.kinds():
        if kinds is None or kind in kinds:
            try:
                registry.family_for(kind).solver_module()
            except Exception:  # a family that does not import is reported when a problem needs it
                pass


def cores() -> int:
    """The processors this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def pool_size(workers: int, work: int) -> int:
    """Processes worth starting for ``work`` jobs: never more than the jobs nor than the machine's
    processors (the solves are CPU-bound), never fewer than one."""
    return max(1, min(workers, work, cores()))


def check_solver_arg(solver: str | None) -> None:
    """A solver named for a whole batch (``--solver``), checked once before any file is solved."""
    if solver is None:
        return
    from optigrip.formulations.backend import check_solver

    try:
        check_solver(solver)
    except InputError as err:
        raise InputError(err.message, key="--solver") from None


def _show_bar(n: int, progress: bool | None) -> bool:
    return sys.stderr.isatty() and n > 1 if progress is None else bool(progress) and n > 1


def solve_many(jobs: Sequence[Job], workers: int = 1, timeout: float | None = None,
               progress: bool | None = None) -> list[Outcome]:
    """Outcomes of all ``jobs`` in order (raises :class:`InputError` for a solver the jobs name that does not
    load here, before any solve).  One worker and no timeout: in this process; otherwise each job
    in its own guarded child process (:func:`optigrip.runner.run_all`), ``workers`` at a time.

    A bar over the jobs is drawn on stderr when it is a terminal (``progress=None``); the searches
    inside then run without their own bars (rich allows one live display at a time).
    """
    from optigrip.reporting.progress import track

    for solver in {j.solver for j in jobs} - {None}:
        check_solver_arg(solver)
    bar = _show_bar(len(jobs), progress)
    if (bar or workers > 1) and len(jobs) > 1:
        jobs = [replace(j, progress=False) for j in jobs]
    if workers <= 1 and timeout is None:
        return [run_job(j) for j in track(jobs, len(jobs), "solving", enabled=bar)]
    preload()
    size = pool_size(workers, len(jobs))
    label = f"solving ({size} workers)" if size > 1 else "solving"
    got = {i: settle(jobs[i], v) for i, v in track(run_all(run_job, jobs, size, timeout), len(jobs), label,
                                                     enabled=bar)}
    return [got[i] for i in range(len(jobs))]
