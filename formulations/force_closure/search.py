"""Numeric passes around the ε NLP: the closure sign test per orientation (the start point), the solve of
one finger assignment in both orientations, the exhaustive search over every 4-multiset of edges, and
the best-first search pruned by the rigorous bounds of :mod:`.bounds`."""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from optigrip.formulations import backend
from optigrip.formulations.backend import Solution
from optigrip.formulations.backend import solve as nlp_solve
from optigrip.formulations.edges import EdgeArrays
from optigrip.formulations.force_closure import bounds, grip
from optigrip.formulations.force_closure.nlp import epsilon_nlp
from optigrip.formulations.progress import track
from optigrip.formulations.search import Block, Family, SearchContext, Solved, best_first
from optigrip.formulations.search import SearchStats as DriverStats
from optigrip.models.closure import FingerLine, closure_lp, directions_can_close, multisets

#: How many of the best-bounded pruned multisets the check re-solves by the exhaustive route.
AUDIT = 10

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
    for edges in track(sets, len(sets), "force-closure search", progress):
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


@dataclass(frozen=True)
class BoundedOutcome(SearchOutcome):
    """A best-first search's outcome: :class:`SearchOutcome` plus what the bounds proved."""

    pruned_by_bound: int = 0
    bound_gap: float | None = None
    solved_nlps: int = 0
    failed_candidates: tuple[str, ...] = ()
    seconds: float = 0.0
    certified_no_closure: int = 0
    pruned_top: tuple[tuple[tuple[int, ...], float], ...] = ()  # the best-bounded pruned multisets
    stats: DriverStats | None = None  # the driver's counts and proof (best discarded bound vs K-th value)


#: The finer cell grid of the bounds of candidates handed to the driver (0: the table's bounds alone).
SHARP_GRID = 3

#: Candidates handed to the driver sorted at once; the rest wait in a :class:`Family` under their best bound.
TIER = 1024


def tiers(bound: np.ndarray, idx: np.ndarray, size: int = TIER, sharpen=None):
    """The candidates ``idx`` (bounds ``bound[idx]``) as driver blocks, best first and lazily: the ``size``
    best as a :class:`Block`, the rest as one :class:`Family` under their largest bound (valid for all of
    them), expanded the same way only if that bound reaches the top of the queue — so the millions of
    candidates a K-th value prunes are never sorted (``sense="max"``).  ``sharpen(rows)``, if given, is a
    tighter valid bound of a block's candidates, computed only for the blocks handed out."""
    def block(rows):
        b = bound[rows]
        return Block(rows, b if sharpen is None else np.minimum(b, sharpen(rows)))

    if len(idx) <= 2 * size:
        yield block(idx)
        return
    part = np.argpartition(-bound[idx], size)
    top, rest = idx[part[:size]], idx[part[size:]]
    yield block(top)
    yield Family(float(bound[rest].max()), lambda: tiers(bound, rest, 2 * size, sharpen), len(rest))


def _fingers(ed: EdgeArrays, rows, edge_ids) -> grip.Fingers:
    """All four fingers free on edges ``edge_ids``, built from the search's per-edge arrays (rows ``rows``
    of ``ed``) instead of recomputing the polygon's normals and torque lines per candidate."""
    lines = tuple(FingerLine(ed.n[r], float(ed.tau0[r]), float(ed.tau1[r]), float(ed.lo[r]), float(ed.hi[r]))
                  for r in rows)
    return grip.Fingers(lines, (False,) * 4, tuple(int(e) for e in edge_ids), ed.torque_weight)


def _sorted_assignment(ed, edges, at, s, value, status, sol, solves) -> Assignment:
    """An assignment with its fingers in increasing edge order (the exhaustive search's order)."""
    e, a, s2 = bounds.sorted_by_edge(edges, at if at is not None else np.zeros(4), s)
    return Assignment(_fingers(ed, e, e), status, None if at is None else a, value, s2, sol, tuple(solves))


def _rescue(fingers: grip.Fingers, s: int, solver: str, options) -> tuple[Solution | None, bool]:
    """A start from the sign-test LP for orientation ``s`` when the bound's start did not reach closure:
    returns the re-solve (or None) and whether the LP proved that ``s`` admits no closure."""
    test = closure_lp(fingers.lines, fingers.torque_weight, tol=CLOSURE_TOL, orientations=(s,))
    if not test.feasible:
        return None, True
    return nlp_solve(epsilon_nlp(), grip.instance(fingers, s, test.witness), solver, options), False


def _value(er, q, fingers, sol, s) -> float:
    if not sol.ok:
        return -np.inf
    return float(bounds.epsilon(er, q, np.clip(sol.x[:4], *fingers.box()), orientation=s))


def search_bounded(poly, center, margin: float, torque_weight: float, solver: str, options=None,
                   ctx: SearchContext | None = None, grid: int = 2) -> BoundedOutcome:
    """Best-first search over all 4-multisets of edges, pruned by the rigorous bounds of :mod:`.bounds`, on
    the shared driver (:func:`optigrip.formulations.search.best_first`, ``sense="max"``).

    Candidates (multiset, orientation) are solved in decreasing order of their bound, in stacked Ipopt
    batches of ``ctx.stack_k`` (single solves for other plugins, batched alike), each from its best
    cell's centre with ``t0 = ε(x0)`` (a feasible start of the epigraph NLP, no LP needed).  The driver
    stops when the K-th best value found (per multiset, K = ``ctx.top``) beats the next bound.  A solve
    that fails, or ends outside closure although the bound allows closure, is retried from the sign-test
    LP's witness; one that still fails is reported in ``failed_candidates``, never dropped.
    """
    ctx = ctx or SearchContext(top=1)
    t_start = time.perf_counter()
    ed = EdgeArrays.from_polygon(poly, center, margin, torque_weight)
    quads, ranked, total = bounds.candidate_quadruples(ed)
    er = ed.take(ranked)
    cand = bounds.positive_bounds(bounds.TripleTable(er, grid), quads)
    qi, si = cand.row, cand.sign
    nlp = epsilon_nlp()
    k_stack = ctx.stack_k or backend.STACK_K

    def solve(picks):
        ks = np.array([p.item for p in picks])
        q, sg = quads[qi[ks]], np.where(si[ks] == 0, 1, -1)
        at0 = bounds.cell_centre(er, q, cand.cell[ks].astype(np.int64), grid)
        t0 = bounds.epsilon(er, q, at0, orientation=sg)
        t0 = np.where(np.isfinite(t0), t0, -1.0)  # a flat face at the start: any finite t is feasible
        fingers = [_fingers(er, row, ranked[row]) for row in q]
        insts = [replace(inst, x0=np.r_[inst.x0[:4], t]) for inst, t in
                 ((grip.instance(f, int(s), a), t) for f, s, a, t in zip(fingers, sg, at0, t0))]
        sols = (backend.solve_stacked(nlp, insts, k_stack, options) if backend.stacks(solver)
                else [nlp_solve(nlp, i, solver, options) for i in insts])
        xs = np.clip(np.array([sol.x[:4] for sol in sols]), er.lo[q], er.hi[q])
        vals = np.where([sol.ok for sol in sols], bounds.epsilon(er, q, xs, orientation=sg), -np.inf)
        out = []
        for k, row, s, fg, sol, val in zip(ks, q, sg, fingers, sols, vals):
            s, solves, val = int(s), [sol], float(val)
            if val <= 0:
                again, proven = _rescue(fg, s, solver, options)
                if proven:
                    out.append(Solved(None, nlps=1, status="proved"))
                    continue
                solves.append(again)
                sol, val = again, _value(er, row, fg, again, s)
            if val <= 0:
                name = "+".join(str(e) for e in sorted(ranked[row])) + f" (s={s})"
                out.append(Solved(None, nlps=len(solves), status="failed", payload=(name, _sorted_assignment(
                    ed, ranked[row], None, s, None, "failed", sol, solves))))
                continue
            out.append(Solved(val, key=int(qi[k]), nlps=len(solves),
                              payload=(s, np.clip(sol.x[:4], *fg.box()), sol, solves)))
        return out

    def sharpen(rows):
        return bounds.sharper_bounds(er, quads[qi[rows]], si[rows], SHARP_GRID)

    found = best_first(tiers(cand.bound, np.arange(len(qi)), sharpen=sharpen if SHARP_GRID else None), solve, ctx,
                       sense="max", stack=k_stack)
    results: dict[int, list] = {}
    failed_names, fail_rows = [], []
    for _pick, res in found.solved:
        if res.status == "failed":
            failed_names.append(res.payload[0])
            fail_rows.append(res.payload[1])
        elif res.status == "solved":
            results.setdefault(res.key, []).append((res.value, *res.payload))
    ranked_out = []
    for key, rows in results.items():
        val, s, at, sol, _ = max(rows, key=lambda r: r[0])
        ranked_out.append(_sorted_assignment(ed, ranked[quads[key]], at, s, val, "optimal", sol,
                                             [x for r in rows for x in r[4]]))
    ranked_out.sort(key=lambda a: -a.value)
    st = found.stats
    seen, pruned_top = {int(qi[p.item]) for p, _ in found.solved}, []
    for p in found.discarded("max"):
        if len(pruned_top) >= AUDIT:
            break
        if int(qi[p.item]) not in seen:
            seen.add(int(qi[p.item]))
            pruned_top.append((tuple(sorted(int(e) for e in ranked[quads[qi[p.item]]])), float(p.bound)))
    solved_quads = len({int(qi[p.item]) for p, _ in found.solved})
    return BoundedOutcome(tuple(ranked_out) + tuple(fail_rows), total, total - len(quads), st.proved,
                          len(fail_rows), pruned_by_bound=total - solved_quads, bound_gap=st.gap,
                          solved_nlps=st.nlps, failed_candidates=tuple(failed_names),
                          seconds=time.perf_counter() - t_start, certified_no_closure=st.proved,
                          pruned_top=tuple(pruned_top), stats=st)
