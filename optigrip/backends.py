"""Below the problem level: a problem's compiled NLP structures and the solver plugins that run them.

For benchmarks and for users who time or drive the NLPs themselves::

    import optigrip
    from optigrip import backends
    problem = optigrip.load("problems/fourth-finger-case3.yaml")
    (nlp, instance), = backends.nlps(problem)       # the family's structures, one instance each
    solver = backends.compile(nlp, "ipopt")         # one nlpsol per structure and options (cached)
    solution = backends.run(solver, nlp, instance, "ipopt")
    many = backends.solve_stacked(nlp, [instance] * 30)   # K same-structure instances in one Ipopt solve
    backends.native_derivatives(nlp)                # do stacked batches run on compiled derivatives here?
    nlp, batch, edges = backends.instances(optigrip.from_dict(...), 600)  # a force-closure search's own NLPs
    sol = backends.solve_attempts(nlp, instance, backends.family_attempts(problem, "sqpmethod"))  # as the family does
    with backends.solver_output():                  # silence the solvers' own printing (C-level stdout)
        backends.solve(nlp, instance, "slsqp")

Importing this module loads CasADi (``import optigrip`` does not).
"""
from __future__ import annotations

from optigrip.formulations.backend import (
    STACK_K,
    Instance,
    Solution,
    available_solvers,
    build_solver,
    run,
    solve,
    solve_attempts,
    solve_stacked,
)
from optigrip.formulations.backend import compiled as compile  # noqa: A001 - the CasADi verb
from optigrip.formulations.epigraph import SymbolicNLP
from optigrip.formulations.native import available as native_derivatives
from optigrip.models import registry
from optigrip.reporting.quiet import solver_output

__all__ = ["STACK_K", "Instance", "Solution", "SymbolicNLP", "available_solvers", "build_solver", "compile",
           "family_attempts", "instances", "native_derivatives", "nlps", "run", "solve", "solve_attempts",
           "solve_stacked", "solver_output"]


def nlps(problem) -> list[tuple[SymbolicNLP, Instance]]:
    """The compiled structures a problem uses, each with one representative instance (its family's
    ``nlps``; what ``optigrip compile`` shows)."""
    if getattr(problem.spec, "objective", None) == "robust" and registry.family_for(problem.kind).placement:
        from optigrip.formulations.robust.solver import nlps as robust_nlps

        return list(robust_nlps(problem))
    return list(registry.family_for(problem.kind).solver_module().nlps(problem))


def instances(problem, limit: int = 600):
    """The structure, the first ``limit`` instances a whole-polygon search of ``problem`` solves, and the
    edges of each (its family's ``instances``: real same-structure NLPs, for solver benchmarks).
    Families without one raise ``NotImplementedError``."""
    module = registry.family_for(problem.kind).solver_module()
    if not hasattr(module, "instances"):
        raise NotImplementedError(f"the {problem.kind} family does not list its search's instances")
    return module.instances(problem, limit)


def family_attempts(problem, solver: str = "ipopt", options=None) -> tuple:
    """The ordered attempts (plugin, the family's tuned options under ``options``, its fallbacks) that
    ``problem``'s family runs for one NLP with ``solver``; a family that tunes nothing gets one plain
    attempt.  Run them with :func:`solve_attempts`."""
    from optigrip.formulations.plugins import Attempt

    module = registry.family_for(problem.kind).solver_module()
    if hasattr(module, "attempts"):
        return tuple(module.attempts(solver, options))
    return (Attempt(solver, dict(options or {})),)
