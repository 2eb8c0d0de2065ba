"""Numeric passes of semiclosure: the finger lines of an edge quadruple, the closure sign-test pruning,
one NLP solve per feasible closure orientation, and the search over every edge 4-multiset."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from optigrip.formulations.backend import Solution, compiled, run
from optigrip.formulations.plugins import merge_options
from optigrip.formulations.progress import track
from optigrip.formulations.semiclosure import nlp as formulation
from optigrip.formulations.semiclosure import through_g
from optigrip.models.closure import (
    ClosureTest,
    FingerLine,
    closure_lp,
    directions_can_close,
    multisets,
    signed_dets_affine,
)
from optigrip.models.polygon import Polygon

#: Starting points: witness + mix * (box centre - witness), tried in turn until one converges.
START_MIXES = (0.0, 0.5)
MAX_ITER = 300


@dataclass(frozen=True)
class Quadruple:
    """Four fingers on ``edges``: unit inward normals and torque lines in units of ``scale``."""

    edges: tuple[int, ...]
    lines: tuple[FingerLine, ...]
    scale: float

    @property
    def directions(self) -> list[np.ndarray]:
        return [ln.direction for ln in self.lines]

    def torques(self, at) -> np.ndarray:
        """Torques in the user's units at fractions ``at``."""
        return self.scale * np.array([ln.torque(a) for ln, a in zip(self.lines, at)])

    @property
    def torque_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Torques (user's units) at the low and high fraction ends of each finger."""
        return self.torques([ln.lo for ln in self.lines]), self.torques([ln.hi for ln in self.lines])


def quadruple(polygon: Polygon, center, edges, margin: float = 0.0) -> Quadruple:
    """The finger lines of ``edges``; torques normalised by the polygon's diameter (F is scale-free)."""
    scale = polygon.diameter
    lines = []
    for e in edges:
        tau0, tau1 = polygon.torque_line(e, center)
        lo, hi = polygon.fraction_interval(e, margin)
        lines.append(FingerLine(polygon.inward_normal(e), tau0 / scale, tau1 / scale, lo, hi))
    return Quadruple(tuple(int(e) for e in edges), tuple(lines), scale)


@dataclass(frozen=True)
class Grip:
    """The best grip found on one quadruple: by the NLP in one closure orientation, or three fingers
    or four through G (``source="through-G"``, orientation 0, no NLP solution)."""

    edges: tuple[int, ...]
    orientation: int
    at: np.ndarray
    value: float
    solution: Solution | None
    source: str = "nlp"

    @property
    def raw_status(self) -> str:
        return self.solution.raw_status if self.solution is not None else "closed form (fingers through G)"


@dataclass(frozen=True)
class Outcome:
    """Everything done for one quadruple: the sign tests, the NLP solves and the best grip (if any)."""

    quad: Quadruple
    tests: tuple[ClosureTest, ...]
    solutions: tuple[Solution, ...] = ()
    grip: Grip | None = None

    @property
    def feasible(self) -> bool:
        return any(t.feasible for t in self.tests)

    @property
    def failed(self) -> bool:
        return self.feasible and self.grip is None


def solve_quadruple(quad: Quadruple, objective: str, solver: str, options) -> Outcome:
    """Sign-test each closure orientation (LP) and solve the NLP where it passes.

    The start is the LP's witness (a strict closure grip); only if the solver does not converge, the
    next option set (:func:`_options`), then a point between the witness and the box centre that is
    still in closure.  The value of a grip is re-evaluated at the fractions the solution maps back to.
    """
    nlp = formulation.build(objective)
    fns = [compiled(nlp, solver, opts) for opts in _options(solver, options)]
    lo = np.array([ln.lo for ln in quad.lines])
    hi = np.array([ln.hi for ln in quad.lines])
    tau0 = np.array([ln.tau0 for ln in quad.lines])
    tau1 = np.array([ln.tau1 for ln in quad.lines])
    tau_a, tau_b = tau0 + lo * tau1, tau0 + hi * tau1
    A, b = signed_dets_affine(quad.lines)
    tests, solutions = [], []
    best = _through_g(quad, objective, np.minimum(tau_a, tau_b), np.maximum(tau_a, tau_b), lo, hi)
    if best is not None:  # the NLP only has to show it can do better: one pass, one start
        fns, starts_mixes = fns[:1], START_MIXES[:1]
    else:
        starts_mixes = START_MIXES
    for s in (1, -1):
        test = closure_lp(quad.lines, orientations=(s,))
        tests.append(test)
        if not test.feasible:
            continue
        p = formulation.parameters(quad.directions, np.minimum(tau_a, tau_b), np.maximum(tau_a, tau_b), s)
        starts = [(1 - mix) * test.witness + mix * 0.5 * (lo + hi) for mix in starts_mixes]
        for at0, fn in ((a, f) for a in starts if np.all(s * (A @ a + b) > 0) for f in fns):
            sol = run(fn, nlp, formulation.instance(objective, p, tau0 + at0 * tau1), solver)
            solutions.append(sol)
            if not np.all(np.isfinite(sol.x)):
                continue
            at = np.clip((formulation.torques(sol.x) - tau0) / tau1, lo, hi)
            value = formulation.value(objective, tau0 + at * tau1, p)
            if np.isfinite(value) and (best is None or value < best.value):
                best = Grip(quad.edges, s, at, value, sol)
            if sol.ok:
                break
    return Outcome(quad, tuple(tests), tuple(solutions), best)


def flat_grip(quad: Quadruple, objective: str) -> Grip | None:
    """The best flat grip of ``quad`` (three or four fingers at G's projections), if it has one."""
    lo = np.array([ln.lo for ln in quad.lines])
    hi = np.array([ln.hi for ln in quad.lines])
    tau0 = np.array([ln.tau0 for ln in quad.lines])
    tau1 = np.array([ln.tau1 for ln in quad.lines])
    tau_a, tau_b = tau0 + lo * tau1, tau0 + hi * tau1
    return _through_g(quad, objective, np.minimum(tau_a, tau_b), np.maximum(tau_a, tau_b), lo, hi)


def _through_g(quad: Quadruple, objective: str, tau_lo, tau_hi, lo, hi) -> Grip | None:
    """The best flat grip, three or four fingers at G's projections (see :mod:`.through_g`), if any."""
    found = through_g.candidates(quad.directions, tau_lo, tau_hi, objective)
    if not found:
        return None
    value, fingers = found[0]
    at = 0.5 * (lo + hi)  # a finger not through G may sit anywhere: the middle of its edge
    for k in fingers:
        ln = quad.lines[k]
        at[k] = np.clip(-ln.tau0 / ln.tau1, lo[k], hi[k])
    return Grip(quad.edges, 0, at, value, None, source="through-G")


@dataclass(frozen=True)
class Search:
    """All outcomes, ranked: solved grips by value first, then failures, then infeasible quadruples."""

    outcomes: tuple[Outcome, ...]
    skipped: tuple[tuple[int, ...], ...] = field(default=())  # directions cannot positively span

    @property
    def ranked(self) -> list[Outcome]:
        return sorted((o for o in self.outcomes if o.grip is not None), key=lambda o: o.grip.value)

    @property
    def failures(self) -> list[Outcome]:
        return [o for o in self.outcomes if o.failed]


#: Ipopt settings tried in turn on each start: the exact Hessian with the adaptive (probing) barrier
#: update, which copes with the flat, degenerate optima that sit where torques vanish; then a
#: quasi-Newton Hessian, slower but steadier on the few that still do not converge.  Rows whose
#: denominator is small (a nearly flat face) need a tight constraint tolerance for a 1e-5 relative value.
IPOPT_PASSES = ({"mu_strategy": "adaptive", "mu_oracle": "probing", "constr_viol_tol": 1e-10, "tol": 1e-6},
                {"hessian_approximation": "limited-memory", "constr_viol_tol": 1e-10, "tol": 1e-6})


#: The option sets this structure declares per plugin, tried in turn (each compiled once); a plugin not
#: listed gets the user's options alone.
PASSES = {"ipopt": tuple({"ipopt": {"max_iter": MAX_ITER, **extra}} for extra in IPOPT_PASSES)}


def _options(solver: str, options) -> tuple[dict, ...]:
    """The option sets to try in turn: the structure's passes for ``solver``, the user's options over them."""
    return tuple(merge_options(p, options or {}) for p in PASSES.get(solver, ({},)))


def admissible(polygon: Polygon, margin: float = 0.0) -> list[int]:
    """The edges that keep room for a contact after ``margin`` is kept free at both ends."""
    return [e for e in range(polygon.n) if polygon.fraction_interval(e, margin) is not None]


def edge_sets(polygon: Polygon, edges=None, margin: float = 0.0) -> list[tuple[int, ...]]:
    """The fixed assignment, or every 4-multiset of admissible edges with at least 3 distinct edges."""
    if edges is not None:
        return [tuple(edges)]
    keep = admissible(polygon, margin)
    return [tuple(keep[i] for i in c) for c in multisets(len(keep), 4, 3)]


def search(polygon: Polygon, center, objective: str, solver: str, options=None, edges=None, margin: float = 0.0,
           progress: bool | None = None) -> Search:
    """Solve every candidate quadruple.  Quadruples whose directions cannot positively span the plane
    are skipped (no closure possible); a fixed assignment is always sign-tested."""
    sets = edge_sets(polygon, edges, margin)
    outcomes, skipped = [], []
    for es in track(sets, len(sets), "semiclosure: edge quadruples", progress):
        quad = quadruple(polygon, center, es, margin)
        if edges is None and not directions_can_close(quad.directions):
            skipped.append(es)
            continue
        outcomes.append(solve_quadruple(quad, objective, solver, options))
    return Search(tuple(outcomes), tuple(skipped))


def prove_infeasible(polygon: Polygon, center, quads, margin: float = 0.0) -> tuple[bool, float]:
    """Re-run the sign-test LP on ``quads`` (both orientations): ``(all infeasible, best margin)``."""
    margins = [closure_lp(quadruple(polygon, center, es, margin).lines).margin for es in quads]
    best = max(margins, default=-np.inf)
    return all(m <= 1e-9 for m in margins), float(best)
