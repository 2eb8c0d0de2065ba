"""Numeric passes around the ε NLP: the closure sign test per orientation (the start point), the solve of
one finger assignment in both orientations, and the search over every 4-multiset of edges."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from optigrip.formulations.backend import Solution
from optigrip.formulations.backend import solve as nlp_solve
from optigrip.formulations.force_closure import grip
from optigrip.formulations.force_closure.nlp import epsilon_nlp
from optigrip.models.closure import closure_lp, directions_can_close, multisets
from optigrip.reporting.progress import track

#: A sign-test margin below this is no closure (the LP's dets are O(1) for unit wrenches).
CLOSURE_TOL = 1e-9


@dataclass(frozen=True)
class Witness:
    """Fractions with ``s·(−1)^m det_m > 0`` for all m, and the LP's margin."""

    orientation: int
    at: np.ndarray
    margin: float


def closure_witnesses(fingers: grip.Fingers) -> tuple[Witness, ...]:
    """For each orientation ``s`` that admits force closure over the fraction box, an LP witness.

    The sign test (paper 000 §3.4) is split by orientation because the two closure regions are
    disjoint convex sets; each is searched from its own witness.
    """
    out = []
    for s in (1, -1):
        test = closure_lp(*fingers.sign_test(), tol=CLOSURE_TOL, orientations=(s,))  # O(1) dets
        if test.feasible:
            out.append(Witness(s, np.asarray(test.witness), test.margin))
    return tuple(out)


@dataclass(frozen=True)
class Assignment:
    """The best grip of one finger assignment: fractions, ε and the solves that produced it."""

    fingers: grip.Fingers | None
    status: str  # optimal | infeasible | failed
    at: np.ndarray | None
    value: float | None
    orientation: int
    solution: Solution | None
    solves: tuple[Solution, ...] = field(default=())

    @property
    def iterations(self) -> int:
        return sum(s.iterations for s in self.solves)

    @property
    def seconds(self) -> float:
        return sum(s.seconds for s in self.solves)


def solve_assignment(fingers: grip.Fingers, solver: str, options=None) -> Assignment:
    """Maximise ε for fixed edges: one NLP solve per closure orientation, the better kept."""
    witnesses = closure_witnesses(fingers)
    if not witnesses:
        return Assignment(fingers, "infeasible", None, None, 1, None)
    nlp = epsilon_nlp()
    sols, best = [], None
    for wit in witnesses:
        sol = nlp_solve(nlp, grip.instance(fingers, wit.orientation, wit.at), solver, options)
        sols.append(sol)
        if sol.ok and (best is None or sol.x[-1] > best[1].x[-1]):
            best = (wit.orientation, sol)
    if best is None:
        return Assignment(fingers, "failed", None, None, witnesses[0].orientation, sols[0], tuple(sols))
    s, sol = best
    return Assignment(fingers, "optimal", sol.x[:4].copy(), fingers.epsilon_from_nlp(sol.x), s, sol, tuple(sols))


@dataclass(frozen=True)
class SearchOutcome:
    """Every assignment the search solved (ranked best first) and how many the tests pruned."""

    ranked: tuple[Assignment, ...]
    candidates: int
    pruned_directions: int
    pruned_closure: int
    failed: int

    @property
    def best(self) -> Assignment | None:
        return self.ranked[0] if self.ranked else None


def search_edges(poly, center, margin: float, torque_weight: float, solver: str, options=None,
                 progress: bool | None = None) -> SearchOutcome:
    """All 4-multisets of edges with ≥ 3 distinct edges, pruned by direction and closure tests."""
    sets = multisets(poly.n, 4, 3)
    normals = [poly.inward_normal(e) for e in range(poly.n)]
    solved, pruned_dir, pruned_lp, failed = [], 0, 0, 0
    for edges in track(sets, len(sets), "force-closure search", enabled=progress):
        if not directions_can_close([normals[e] for e in edges]):
            pruned_dir += 1
            continue
        fingers = grip.on_edges(poly, center, edges, margin, torque_weight)
        if fingers is None:
            pruned_dir += 1
            continue
        res = solve_assignment(fingers, solver, options)
        if res.status == "infeasible":
            pruned_lp += 1
        elif res.status == "failed":
            failed += 1
            solved.append(res)
        else:
            solved.append(res)
    ranked = sorted(solved, key=lambda a: (a.value is None, 0.0 if a.value is None else -a.value))
    return SearchOutcome(tuple(ranked), len(sets), pruned_dir, pruned_lp, failed)
