"""The solve pipeline: validated :class:`~optigrip.models.spec.Problem` in, cross-checked
:class:`~optigrip.models.result.Result` out.

:func:`solve_problem` asks the registry (:mod:`optigrip.models.registry`) which family solves the
problem, runs it, applies the physics flags (:mod:`optigrip.flags`), carries the check's bracket as the
objective's bound and evaluates the ``expect`` block. Nothing here knows a kind by name. Importing this
module loads no solver code, so loading and validating problems stays cheap.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

from optigrip.flags import flag_near_vertices, refuse_absurd
from optigrip.formulations.settings import DEFAULT_SOLVER, Settings
from optigrip.models import registry
from optigrip.models.line_view import line_view
from optigrip.models.result import Check, Objective, Result, SolverInfo, Status, Units
from optigrip.models.spec import Problem

__all__ = ["Settings", "chord_fingers", "failed_result", "family_module", "outline_block", "solve_problem", "with_bound",
           "with_robustness"]


def family_module(kind: str):
    """The module that solves ``kind`` (``solve(problem, settings)``, ``nlps(problem)``)."""
    return registry.family_for(kind).solver_module()


def solve_problem(problem: Problem, settings: Settings | None = None) -> Result:
    """Solve a validated problem, cross-check it and evaluate its ``expect`` block."""
    from optigrip.formulations.backend import check_solver

    started = time.perf_counter()
    settings = settings or Settings.for_problem(problem)
    check_solver(settings.solver)
    view = line_view(problem)  # collinear edges are one line: the family sees the polygon of corners
    if view is None:
        result = _solve_family(problem, settings)
    else:
        result = view.restore(_solve_family(view.problem, settings))
    result = flag_near_vertices(problem, refuse_absurd(replace(result, source=problem.source)))
    result = with_bound(with_robustness(problem, result))
    outline = outline_block(problem, view)
    if outline is not None:  # how the outline was read (vertex counts, units, tolerances, lines)
        result = replace(result, outline=outline)
    result = replace(chord_fingers(problem, result), units=units_of(problem))
    return replace(result.with_expect(problem.spec.expect), seconds=time.perf_counter() - started)


def units_of(problem: Problem) -> Units:
    """The units of a problem's numbers: lengths in ``object.units`` (when given), forces in the unit of
    ``weight`` (``weight_units``, when a kind has one)."""
    obj = getattr(problem.spec, "object", None)
    length = getattr(obj, "units", None) or (problem.outline or {}).get("units")
    force = getattr(problem.spec, "weight_units", None)
    return Units(str(length) if length else None, str(force) if force else None)


def _solve_family(problem: Problem, settings: Settings) -> Result:
    """The family's own solve, or the robust optimum (docs/theory.md §5) for ``objective: robust``."""
    if getattr(problem.spec, "objective", None) == "robust" and registry.family_for(problem.kind).placement:
        from optigrip.formulations.robust.solver import solve as solve_robust

        return solve_robust(problem, settings)
    return family_module(problem.kind).solve(problem, settings)


def outline_block(problem: Problem, view) -> dict | None:
    """The result's ``outline`` block: how the outline was read, plus its collinear runs (when some
    user edges are one line) and the angular error of flattened curves (when fingers sit on chords)."""
    block = None if problem.outline is None else dict(problem.outline)
    if view is not None:
        block = {**(block or {}), **view.outline_block()}
    return block


def chord_fingers(problem: Problem, result: Result) -> Result:
    """Say where the answer depends on a curve's flattening: fingers on chords of a flattened curve push
    along the chord's normal, which differs from the true curve's by up to the chord's angular error."""
    poly = problem.polygon
    if poly is None or not poly.chords or not result.fingers:
        return result
    on = [(k, f.edge, poly.chord_error(f.edge)) for k, f in enumerate(result.fingers)
          if f.edge is not None and f.vertex is None and poly.chord_error(f.edge) is not None]
    if not on:
        return result
    import math

    rows = [{"finger": k + 1, "edge": e, "angular_error_degrees": math.degrees(a)} for k, e, a in on]
    worst = max(math.degrees(a) for _, _, a in on)
    note = (f"finger(s) {', '.join(str(r['finger']) for r in rows)} sit on chords of a flattened curve: their "
            f"normals may differ from the true curve's by up to {worst:.4g}°; the answer depends on the "
            "flattening (lower object.tolerance to tighten it)")
    outline = {**(result.outline or {}), "fingers_on_chords": rows, "note_chords": note}
    return replace(result, outline=outline, warnings=(*result.warnings, note))


def with_robustness(problem: Problem, result: Result) -> Result:
    """The worst case under placement error (docs/theory.md §5), for families declaring ``placement``."""
    if registry.family_for(problem.kind).placement is None:
        return result
    from optigrip.formulations.robust.attach import with_robustness as attach

    return attach(problem, result)


def with_bound(result: Result) -> Result:
    """Carry the check's certified bracket as the objective's bound (Pyomo's ``objective_bound``): the
    certificate's upper end for a ``max`` objective, its lower end for a ``min`` one."""
    obj = result.objective
    if obj.bound is not None or result.status != Status.OPTIMAL:
        return result
    side = result.check.upper if obj.sense == "max" else result.check.lower
    if side is None or not math.isfinite(side):
        return result
    return replace(result, objective=replace(obj, bound=float(side)))


def failed_result(problem: Problem, message: str, solver: str = DEFAULT_SOLVER) -> Result:
    """A ``failed`` result for a problem whose solve raised unexpectedly (reported, never hidden)."""
    name, sense = registry.objective_for(problem.kind, getattr(problem.spec, "objective", None))
    return Result(name=problem.name, problem=problem.kind, status=Status.FAILED, objective=Objective(name, sense, None),
                  fingers=(), check=Check("none", None, False), solver=SolverInfo(solver, "error", 0, 0.0),
                  source=problem.source, error=message)
