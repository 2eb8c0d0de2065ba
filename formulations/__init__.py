"""Formulations: one package per problem family, each building symbolic CasADi NLPs and solving them
through :mod:`optigrip.formulations.backend`, with its independent cross-checks beside it.

:func:`solve_problem` is the single entry point: validated :class:`~optigrip.models.spec.Problem` in,
:class:`~optigrip.models.result.Result` out. Which family solves a problem is the registry's answer
(:mod:`optigrip.models.registry`); nothing here knows a kind by name. This module imports no solver code,
so loading and validating problems stays cheap.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from optigrip.formulations.flags import flag_near_vertices, refuse_absurd
from optigrip.models import registry
from optigrip.models.line_view import line_view
from optigrip.models.result import Check, Objective, Result, SolverInfo
from optigrip.models.spec import Problem

DEFAULT_SOLVER = "ipopt"

#: ``progress(done, total, label)``: called by long searches as they advance.
ProgressCallback = Callable[[int, int, str], None]


@dataclass(frozen=True)
class Settings:
    """How to solve: the NLP plugin and its options, how many runners-up to rank, progress reporting.

    ``progress`` is ``None`` (no reports) or a :data:`ProgressCallback` that long searches call as they
    advance (the CLI passes one drawing a rich bar on a terminal; a library user passes their own).
    """

    solver: str = DEFAULT_SOLVER
    options: Mapping[str, Any] = field(default_factory=dict)
    top: int = 5
    progress: ProgressCallback | None = None
    exhaustive: bool = False  # searches: solve every candidate instead of pruning by bounds

    @classmethod
    def for_problem(cls, problem: Problem, solver: str | None = None, **kw) -> Settings:
        """Settings from the problem's ``solver`` block, a CLI ``--solver`` overriding its name."""
        name = solver or problem.spec.solver.name
        options = problem.spec.solver.options if solver in (None, problem.spec.solver.name) else {}
        return cls(solver=name, options=dict(options), **kw)


def family_module(kind: str):
    """The module that solves ``kind`` (``solve(problem, settings)``, ``nlps(problem)``)."""
    return registry.family_for(kind).solver_module()


def solve_problem(problem: Problem, settings: Settings | None = None) -> Result:
    """Solve a validated problem, cross-check it and evaluate its ``expect`` block."""
    from optigrip.formulations.backend import check_solver

    settings = settings or Settings.for_problem(problem)
    check_solver(settings.solver)
    view = line_view(problem)  # collinear edges are one line: the family sees the polygon of corners
    if view is None:
        result = family_module(problem.kind).solve(problem, settings)
    else:
        result = view.restore(family_module(problem.kind).solve(view.problem, settings))
    result = flag_near_vertices(problem, refuse_absurd(replace(result, source=problem.source)))
    result = with_bound(result)
    outline = outline_block(problem, view)
    if outline is not None:  # how the outline was read (vertex counts, units, tolerances, lines)
        result = replace(result, outline=outline)
    return chord_fingers(problem, result).with_expect(problem.spec.expect)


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


def with_bound(result: Result) -> Result:
    """Carry the check's certified bracket as the objective's bound (Pyomo's ``objective_bound``): the
    certificate's upper end for a ``max`` objective, its lower end for a ``min`` one."""
    obj, details = result.objective, result.check.details or {}
    if obj.bound is not None or result.status != "optimal":
        return result
    side = details.get("upper" if obj.sense == "max" else "lower")
    if not isinstance(side, (int, float)) or side != side or abs(side) == float("inf"):
        return result
    return replace(result, objective=replace(obj, bound=float(side)))


def failed_result(problem: Problem, message: str, solver: str = DEFAULT_SOLVER) -> Result:
    """A ``failed`` result for a problem whose solve raised unexpectedly (reported, never hidden)."""
    name, sense = registry.objective_for(problem.kind, getattr(problem.spec, "objective", None))
    return Result(name=problem.name, problem=problem.kind, status="failed", objective=Objective(name, sense, None),
                  fingers=(), check=Check("none", None, False), solver=SolverInfo(solver, "error", 0, 0.0),
                  source=problem.source, error=message)
