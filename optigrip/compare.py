"""Solver comparison: every problem through every NLP plugin, against the analytic/certified reference.

Each (problem, solver) cell runs through the guarded runner (:mod:`optigrip.runner`: a forked child
of its own process group, stopped after the timeout), so a plugin that crashes (segfault), raises or
hangs becomes a row saying so instead of ending the report.  Each problem is parsed once, by the
caller; inside a cell it is solved ``repeat`` times through :func:`formulations.solve_problem`; the
first solve compiles, the later ones reuse the compiled solver, and times are medians over the repeats.
"""
from __future__ import annotations

import json
import pickle
import statistics
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from optigrip.formulations.agreement import COMPARE_RTOL, agree
from optigrip.models.errors import InputError
from optigrip.models.result import RawExtras, Result
from optigrip.models.spec import Problem
from optigrip.reporting.comparison import ProblemReport, Row
from optigrip.runner import Stopped, can_isolate, run_guarded

__all__ = ["ProblemReport", "Row", "applicable", "compare", "compare_problem", "run_cell", "summary", "why"]


@dataclass(frozen=True)
class CellJob:
    """One cell's work: a parsed problem, one solver, how many solves."""

    problem: Problem
    solver: str
    repeat: int


def _median(values: Sequence[float]) -> float | None:
    return statistics.median(values) if values else None


def _cell(job: CellJob, on_problem=None, quiet_stderr: bool = False) -> dict:
    """Solve one problem with one solver ``repeat`` times; plain data back (never raises)."""
    from optigrip.pipeline import Settings, solve_problem
    from optigrip.reporting.quiet import solver_output

    try:
        settings = Settings.for_problem(job.problem, job.solver, top=1, progress=False)
        runs = []
        with solver_output(stderr=quiet_stderr):
            for _ in range(max(1, job.repeat)):
                t0 = time.perf_counter()
                result = solve_problem(job.problem, settings)
                runs.append((result, time.perf_counter() - t0))
        return {"runs": runs, "counts_iterations": counts_iterations(job.solver)}
    except InputError as exc:
        status = "unavailable" if exc.key == "solver.name" else "input error"
        return {"error": str(exc), "status": status}
    except Exception as exc:  # a plugin raising is a row, not an aborted report
        return {"error": f"{type(exc).__name__}: {exc}".strip()}  # whole: the cause is often past line 1


def _portable(out: dict) -> dict:
    """``out`` made picklable: a result whose ``extras`` hold foreign objects keeps them as JSON data."""
    try:
        pickle.dumps(out)
        return out
    except Exception:
        runs = [(replace(r, extras=RawExtras(json.loads(json.dumps(r.extras.to_json(), default=str)))), wall)
                for r, wall in out.get("runs", [])]
        return {**out, "runs": runs}


def _guarded_cell(job: CellJob, on_problem=None) -> dict:  # pragma: no cover - runs in the forked child
    return _portable(_cell(job, quiet_stderr=True))


def run_cell(problem: Problem, solver: str, repeat: int, timeout: float | None) -> dict:
    """:func:`_cell` in a guarded child stopped after ``timeout`` s; in-process when timeout is falsy."""
    job = CellJob(problem, solver, repeat)
    if not timeout or not can_isolate():
        return _cell(job)
    value = run_guarded(_guarded_cell, job, timeout)
    if isinstance(value, Stopped):
        if value.reason == "timeout":
            return {"error": f"timeout after {timeout:g} s", "status": "timeout"}
        return {"error": value.message, "status": "crashed"}
    return value


def counts_iterations(solver: str) -> bool:
    """Whether ``solver`` reports an iteration count (``iter_count``/``n_iter`` in its stats).

    Probed on a one-variable NLP, because a plugin that reports none would otherwise show 0 iterations.
    SciPy SLSQP always reports ``nit``.  Runs inside the cell's worker, so a crashing plugin costs a row.
    """
    if solver == "slsqp":
        return True
    import casadi

    from optigrip.reporting.quiet import solver_output

    try:
        x = casadi.SX.sym("x")
        with solver_output(stderr=True):
            fn = casadi.nlpsol("probe", solver, {"x": x, "f": (x - 1) ** 2}, {"print_time": False})
            fn(x0=0)
        stats = fn.stats()
    except Exception:
        return True  # cannot tell: keep the backend's count
    return "iter_count" in stats or "n_iter" in stats


def why(r: Result, gap: float | None, reference: float | None, close: bool) -> str:
    """Why a solved cell is not a success, in words ("local optimum 2.45 vs certified 2"); "" if it is one."""
    reasons = []
    if r.status == "failed":
        reasons.append(str(r.error or r.solver.status))
    elif r.status not in ("optimal", "infeasible"):
        reasons.append(f"status {r.status} ({r.solver.status})")
    if not close and gap is not None:
        worse = (gap > 0) == (r.objective.sense == "min")
        if worse:
            reasons.append(f"local optimum {r.objective.value:.6g} vs certified {reference:.6g} "
                           f"(gap {gap:+.2e})")
        else:
            reasons.append(f"objective {r.objective.value:.6g} beats the certified {reference:.6g} "
                           f"(gap {gap:+.2e}): the point is infeasible or the reference is wrong")
    if r.status != "failed" and not r.check.agrees:
        reasons.append(f"cross-check {r.check.method} disagrees (check value {r.check.value})")
    if r.expect is not None and not r.expect.met and close:  # a gap already says why the value is off
        reasons.append(f"expectation missed: {r.expect.reason}")
    return "; ".join(reasons)


def _row(name: str, kind: str, solver: str, cell: dict, reference: float | None) -> Row:
    if "error" in cell:
        return Row(name, kind, solver, cell.get("status", "error"), None, reference, None, None, None, None,
                   False, note=cell["error"])
    runs = cell["runs"]
    r: Result = runs[0][0]
    obj = r.objective.value if r.status == "optimal" else None
    gap = None if obj is None or reference is None else obj - reference
    close = gap is None or agree(obj, reference, COMPARE_RTOL)  # relative to the reference, no absolute floor
    status_ok = r.status in ("optimal", "infeasible")
    success = bool(r.ok and status_ok and close)
    note = why(r, gap, reference, close)
    if not success and not note:
        note = f"not a success: status {r.status}, check {r.check.method} agrees={r.check.agrees}"
    iterations = r.solver.iterations if cell.get("counts_iterations", True) else None
    return Row(name, kind, solver, r.status, obj, reference, gap, iterations,
               _median([x.solver.seconds for x, _ in runs]), _median([w for _, w in runs]),
               success, r.solver.status, note,
               r.robustness.worst_case if r.robustness is not None and r.status == "optimal" else None)


def _reference(cells: dict[str, dict]) -> tuple[str | None, float | None, str | None, Result | None]:
    """The certified value (Result.check.value) from the first cell that has one, and that result."""
    fallback = (None, None, None, None)
    for cell in cells.values():
        for r, _ in cell.get("runs", [])[:1]:
            if r.check.value is not None:
                return r.check.method, float(r.check.value), r.status, r
            if fallback[3] is None:
                fallback = (r.check.method, None, r.status, r)
    return fallback


def applicable(kind: str, solvers: Sequence[str]) -> tuple[list[str], list[tuple[str, str]]]:
    """``(run, skipped)``: the solvers whose plugin applies to problems of ``kind``, and ``(solver, why)`` for
    the others (:meth:`~optigrip.formulations.plugins.Plugin.skip_reason`, declared on each plugin)."""
    from optigrip.formulations.plugins import plugins

    known, run, skipped = plugins(), [], []
    for s in solvers:
        reason = known[s].skip_reason(kind) if s in known else None
        if reason is None:
            run.append(s)
        else:
            skipped.append((s, reason))
    return run, skipped


def compare_problem(problem: Problem, solvers: Sequence[str], repeat: int = 3, timeout: float | None = 120.0,
                    on_cell=None, only_applicable: bool = False) -> ProblemReport:
    """Rows for one problem: the reference first, then one per solver (in the order given).

    ``only_applicable``: skip the solvers that do not apply to the problem's kind (:func:`applicable`);
    the report lists them with why.
    """
    from optigrip.batch import preload
    from optigrip.reporting.report import representative

    skipped: list[tuple[str, str]] = []
    if only_applicable:
        solvers, skipped = applicable(problem.kind, solvers)
        for _ in skipped:
            if on_cell is not None:
                on_cell(None)

    preload([problem.kind])  # the forked cells inherit the family instead of importing it (and cvxpy) each
    cells = {}
    for solver in solvers:
        cells[solver] = run_cell(problem, solver, repeat, timeout)
        if on_cell is not None:
            on_cell(solver)
    method, ref, ref_status, rep = _reference(cells)
    rows = [Row(problem.name, problem.kind, f"reference: {method or 'none'}", ref_status or "—", ref, ref, 0.0 if
                ref is not None else None, None, None, None, ref is not None or ref_status == "infeasible",
                note="the family's independent cross-check")]
    rows += [_row(problem.name, problem.kind, s, cells[s], ref) for s in solvers]
    first = {s: next((r for r, _ in cells[s].get("runs", [])[:1]), None) for s in solvers}
    best = representative(problem, first, rep)  # the grip ``solve`` draws, where optima tie
    return ProblemReport(problem.name, problem.kind, problem.source, method, ref, tuple(rows), best, problem,
                         tuple(skipped))


def compare(problems: Sequence[Problem], solvers: Sequence[str], repeat: int = 3, timeout: float | None = 120.0,
            progress: bool | None = None, only_applicable: bool = False) -> list[ProblemReport]:
    """Comparison reports for all problems (a bar on stderr over the cells when it is a terminal);
    ``only_applicable``: each problem with the solvers that apply to its kind (see :func:`compare_problem`)."""
    import sys

    total = len(problems) * len(solvers)
    show = (sys.stderr.isatty() if progress is None else progress) and total > 1
    if not show:
        return [compare_problem(p, solvers, repeat, timeout, only_applicable=only_applicable) for p in problems]
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   console=Console(stderr=True), transient=True)
    with bar:
        task = bar.add_task("comparing", total=total)
        return [compare_problem(p, solvers, repeat, timeout, on_cell=lambda s: bar.advance(task),
                                only_applicable=only_applicable) for p in problems]


def summary(reports: Sequence[ProblemReport]) -> list[dict[str, Any]]:
    """All rows of all reports as flat dicts (CSV/JSON)."""
    return [row.to_json() for rep in reports for row in rep.rows]
