"""Formulations: one package per problem family, each building symbolic CasADi NLPs and solving them
through :mod:`formulations.backend`, with its independent cross-checks beside it.

:func:`solve_problem` is the single entry point: validated :class:`~models.spec.Problem` in,
:class:`~models.result.Result` out.
"""
from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from optigrip.formulations.backend import DEFAULT_SOLVER, check_solver
from optigrip.models.result import Check, Objective, Result, SolverInfo, objective_for
from optigrip.models.spec import Problem

#: problem kind -> module exposing ``solve(problem, settings) -> Result``
PROBLEM_MODULES = {
    "force-closure": "optigrip.formulations.force_closure",
    "fourth-finger": "optigrip.formulations.force_closure",
    "friction-grasp": "optigrip.formulations.friction",
    "prehension": "optigrip.formulations.prehension",
    "semiclosure": "optigrip.formulations.semiclosure",
}


@dataclass(frozen=True)
class Settings:
    """How to solve: the NLP plugin and its options, how many runners-up to rank, progress display."""

    solver: str = DEFAULT_SOLVER
    options: Mapping[str, Any] = field(default_factory=dict)
    top: int = 5
    progress: bool | None = None  # None: only on a terminal
    exhaustive: bool = False  # searches: solve every candidate instead of pruning by bounds

    @classmethod
    def for_problem(cls, problem: Problem, solver: str | None = None, **kw) -> Settings:
        """Settings from the problem's ``solver`` block, a CLI ``--solver`` overriding its name."""
        name = solver or problem.spec.solver.name
        options = problem.spec.solver.options if solver in (None, problem.spec.solver.name) else {}
        return cls(solver=name, options=dict(options), **kw)


def solve_problem(problem: Problem, settings: Settings | None = None) -> Result:
    """Solve a validated problem, cross-check it and evaluate its ``expect`` block."""
    settings = settings or Settings.for_problem(problem)
    check_solver(settings.solver)
    module = importlib.import_module(PROBLEM_MODULES[problem.kind])
    result = module.solve(problem, settings)
    result = replace(result, source=problem.source)
    return result.with_expect(problem.spec.expect)


def failed_result(problem: Problem, message: str, solver: str = DEFAULT_SOLVER) -> Result:
    """A ``failed`` result for a problem whose solve raised unexpectedly (reported, never hidden)."""
    name, sense = objective_for(problem.kind, problem.spec.objective)
    return Result(name=problem.name, problem=problem.kind, status="failed", objective=Objective(name, sense, None),
                  fingers=(), check=Check("none", None, False, {"error": message}),
                  solver=SolverInfo(solver, "error", 0, 0.0), source=problem.source)
