"""Four free fingers: NLP vs the bisection certificate, the multiset search vs brute force, and the
pipeline's checks (disagreement, infeasibility, one compiled structure)."""
from __future__ import annotations

from dataclasses import replace
from itertools import product

import numpy as np
import pytest

from optigrip.formulations.backend import CACHE
from optigrip.formulations.force_closure import grip, search
from optigrip.formulations.force_closure.certificate import certify
from optigrip.formulations.force_closure.solver import cross_check, nlps
from optigrip.models.closure import multisets
from optigrip.models.polygon import Polygon
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import (
    HEXAGON,
    L_PLATE,
    PROBLEMS_DIR,
    make_problem,
    random_convex_polygon,
    regular_polygon,
    solver_params,
)


def eps_dense(W: np.ndarray) -> np.ndarray:
    """ε of many wrench quadruples ``W`` (..., 4, 3), vectorised here with numpy: the distance of the
    origin to the nearest face when all four signed volumes agree in sign, else 0."""
    vols, dists = [], []
    for m in range(4):
        a, b, c = (W[..., k, :] for k in range(4) if k != m)
        n = np.cross(b - a, c - a)
        vol = (-1) ** m * np.einsum("...i,...i", n, a)
        vols.append(vol)
        with np.errstate(invalid="ignore", divide="ignore"):  # flat faces: no closure, masked below
            dists.append(np.abs(vol) / np.linalg.norm(n, axis=-1))
    vols = np.stack(vols)
    closure = np.all(vols > 0, axis=0) | np.all(vols < 0, axis=0)
    return np.where(closure, np.min(np.stack(dists), axis=0), 0.0)


def dense_best(poly: Polygon, center, edges, k: int = 21):
    """Max of ε over a k^4 grid of fractions on ``edges``."""
    g = np.linspace(0, 1, k)
    at = np.array(list(product(g, repeat=4)))
    W = np.empty((len(at), 4, 3))
    for q, e in enumerate(edges):
        d = poly.inward_normal(e)
        p = poly.vertices[e] + at[:, q:q + 1] * (poly.vertices[(e + 1) % poly.n] - poly.vertices[e])
        r = p - center
        W[:, q] = np.c_[np.full(len(at), d[0]), np.full(len(at), d[1]), r[:, 0] * d[1] - r[:, 1] * d[0]]
    e = eps_dense(W)
    return float(e.max()), at[e.argmax()]


@pytest.mark.parametrize("seed", range(8))
def test_certificate_vs_nlp_four_free(seed):
    rng = np.random.default_rng(1000 + seed)
    poly = Polygon.from_vertices(random_convex_polygon(rng, int(rng.integers(5, 8))))
    sets = multisets(poly.n)
    for idx in rng.permutation(len(sets)):
        fingers = grip.on_edges(poly, poly.centroid, sets[idx], 0.0, float(rng.uniform(0.5, 2.0)))
        if search.closure_witnesses(fingers):
            break
    a = search.solve_assignment(fingers, "ipopt")
    cert = certify(fingers.lines, fingers.torque_weight)
    assert a.status == "optimal" and cert.lower is not None
    assert cert.upper - cert.lower <= 1e-7
    assert cert.lower - 1e-6 <= a.value <= cert.upper + 1e-6
    assert cert.witness_epsilon >= cert.lower - 1e-7  # the witness grip really attains the lower bound
    check, _ = cross_check(fingers, a)
    assert check.agrees and check.method == "bisection-certificate+qhull"


@pytest.mark.slow
def test_search_matches_brute_force():
    """A quadrilateral: every multiset sampled densely; the search's best is the grid's best (to the
    grid's resolution) and nothing on the grid beats it."""
    poly = Polygon.from_vertices([[0, 0], [2.0, 0.1], [1.6, 1.5], [0.2, 1.1]])
    problem = make_problem("force-closure", poly.vertices, torque_weight=1.0)  # dense_best uses λ = 1
    res = solve_problem(problem, Settings(progress=False))
    assert res.ok and res.status == "optimal"
    best = res.objective.value
    grid = {edges: dense_best(poly, problem.center, edges, 15)[0] for edges in multisets(poly.n)}
    assert max(grid.values()) <= best + 1e-7
    top = res.extras.edges
    fine, _ = dense_best(poly, problem.center, top, 41)
    assert best - 0.01 <= fine <= best + 1e-7
    assert max(grid, key=grid.get) == tuple(top) or max(grid.values()) <= grid[tuple(top)] + 0.01
    ranking = res.extras.ranking
    assert ranking[0].value == best and all(r.value <= best for r in ranking)
    assert len(ranking) == min(Settings().top, res.search.solved)


def test_octagon_search_compiles_once():
    problem = make_problem("force-closure", regular_polygon(8))
    solve_problem(make_problem("force-closure", HEXAGON), Settings(progress=False))
    builds = CACHE.builds
    res = solve_problem(problem, Settings(progress=False, top=3))
    assert CACHE.builds == builds
    assert res.ok and len(res.extras.ranking) == 3 and res.solver.solves >= res.search.solved
    # regular octagon: by symmetry the edges {0,2,4,6} and {1,3,5,7} tie for the best value
    assert {tuple(r.edges) for r in res.extras.ranking[:2]} == {(0, 2, 4, 6), (1, 3, 5, 7)}


@pytest.mark.parametrize("solver", solver_params())
def test_given_fingers_subset_free(solver):
    """fingers given: two fixed, two free → certificate; one free → Proposition 3; none free → qhull."""
    fixed2 = [{"edge": 0, "at": 0.4}, {"edge": 2}, {"edge": 3, "at": 0.5}, {"edge": 5}]
    fixed3 = [{"edge": 0, "at": 0.4}, {"edge": 2, "at": 0.3}, {"edge": 3, "at": 0.5}, {"edge": 5}]
    fixed4 = [{"edge": 0, "at": 0.4}, {"edge": 2, "at": 0.3}, {"edge": 3, "at": 0.5}, {"edge": 5, "at": 0.6}]
    methods = []
    for fingers in (fixed2, fixed3, fixed4):
        res = solve_problem(make_problem("force-closure", HEXAGON, fingers=fingers), Settings(solver=solver))
        assert res.ok, res.check
        methods.append(res.check.method)
        for f, given in zip(res.fingers, fingers):
            assert f.edge == given["edge"] and (given.get("at") is None or f.at == given["at"])
    assert methods == ["bisection-certificate+qhull", "proposition3+qhull", "qhull"]


def test_margin_shrinks_free_fingers():
    poly = Polygon.from_vertices(L_PLATE)
    margin = 0.3
    res = solve_problem(make_problem("force-closure", L_PLATE, margin=margin), Settings(progress=False))
    assert res.ok
    for f in res.fingers:
        m = margin / poly.edge_length(f.edge)
        assert m - 1e-7 <= f.at <= 1 - m + 1e-7


def test_disagreement_is_reported():
    """A wrong NLP value must be flagged by each independent route."""
    for fingers_spec in ([{"edge": 0, "at": 0.4}, {"edge": 2}, {"edge": 3, "at": 0.5}, {"edge": 5}],
                         [{"edge": 0, "at": 0.4}, {"edge": 2, "at": 0.3}, {"edge": 3, "at": 0.5}, {"edge": 5}],
                         [{"edge": 0, "at": 0.4}, {"edge": 2, "at": 0.3}, {"edge": 3, "at": 0.5},
                          {"edge": 5, "at": 0.6}]):
        fingers = grip.from_problem(make_problem("force-closure", HEXAGON, fingers=fingers_spec))
        a = search.solve_assignment(fingers, "ipopt")
        assert cross_check(fingers, a)[0].agrees
        wrong = replace(a, value=a.value * (1 + 1e-3))
        assert not cross_check(fingers, wrong)[0].agrees


def test_fourth_finger_out_of_range_is_infeasible():
    """R_4 entirely outside R_fc (paper 001 III-C): no closure, proven by both routes; exit code 0."""
    problem = make_problem("fourth-finger", wrenches=[{"angle": 0.0, "torque": -0.2}, {"angle": 4.9574, "torque": 0.5},
                                                     {"angle": 2.7744, "torque": 1.0}],
                           free={"angle": 4.1123, "torque_range": [-1.5, 0.5]})
    res = solve_problem(problem, Settings())
    assert res.status == "infeasible" and res.objective.value is None and res.check.agrees and res.ok
    assert res.check.details["R_fc"]["upper"] == pytest.approx(-1.7568, abs=1e-4)


def test_one_structure_for_every_instance():
    keys = set()
    for path in sorted(PROBLEMS_DIR.glob("fo*-*.yaml")):
        from optigrip.models.spec import load_problem
        problem = load_problem(path)
        ((nlp, inst),) = nlps(problem)
        keys.add(nlp.key)
        assert len(inst.p) == nlp.np and len(inst.x0) == len(inst.lbx) == len(inst.ubx) == nlp.nx
    assert len(keys) == 1


def test_search_invariant_under_reversal_and_motion():
    """The whole search: the L-plate listed backwards, rotated and shifted has the same best ε, found on
    the mapped edges (old edge i = new edge n-2-i mod n)."""
    v = np.asarray(L_PLATE, dtype=float)
    n = len(v)
    base = solve_problem(make_problem("force-closure", v), Settings(progress=False))
    c, s = np.cos(0.7), np.sin(0.7)
    moved = (v @ np.array([[c, s], [-s, c]]) + [3.0, -2.0])[::-1]
    other = solve_problem(make_problem("force-closure", moved), Settings(progress=False))
    assert base.ok and other.ok
    assert abs(base.objective.value - other.objective.value) <= 1e-6
    best_sets = {tuple(r.edges) for r in other.extras.ranking if abs(r.value - other.objective.value) < 1e-6}
    assert tuple(sorted((n - 2 - e) % n for e in base.extras.edges)) in best_sets


def _elongated_polygon(rng, n):
    v = random_convex_polygon(rng, n)
    return v * [3.0 / np.ptp(v[:, 0]), 1.0 / np.ptp(v[:, 1])]


def _compare_pruned_exhaustive(vertices, top=4):
    """The pruned best-first search and the exhaustive one: same optimum, same top-K values, and the
    pruned one's SearchStats account for every candidate."""
    problem = make_problem("force-closure", vertices)
    pruned = solve_problem(problem, Settings(progress=False, top=top))
    full = solve_problem(problem, Settings(progress=False, top=top, exhaustive=True))
    assert pruned.ok and full.ok, (pruned.check, full.check)
    scale = full.objective.value
    assert abs(pruned.objective.value - scale) <= 1e-6 * scale
    pv = [r.value for r in pruned.extras.ranking]
    fv = [r.value for r in full.extras.ranking]
    assert len(pv) == len(fv) == top
    assert np.max(np.abs(np.subtract(pv, fv))) <= 1e-6 * scale
    st = pruned.search
    assert st is not None and not st.exhaustive and full.search.exhaustive
    assert st.candidates == full.search.candidates == len(multisets(len(vertices)))
    assert st.solved + st.pruned_by_bound + st.failed <= st.candidates + st.failed
    assert st.failed == 0 and (st.bound_gap is None or st.bound_gap <= 0)
    assert pruned.check.details["search"]["pruned_by_bound"] == st.pruned_by_bound
    return pruned, full


@pytest.mark.parametrize("kind", ["regular", "random", "elongated"])
def test_pruned_search_equals_exhaustive_small(kind):
    rng = np.random.default_rng({"regular": 1, "random": 2, "elongated": 3}[kind])
    n = 6
    v = {"regular": lambda: regular_polygon(n), "random": lambda: random_convex_polygon(rng, n),
         "elongated": lambda: _elongated_polygon(rng, n)}[kind]()
    pruned, _ = _compare_pruned_exhaustive(v)
    assert pruned.search.solved < pruned.search.candidates


@pytest.mark.slow
@pytest.mark.parametrize("n", [9, 12, 16])
@pytest.mark.parametrize("kind", ["regular", "random", "elongated"])
def test_pruned_search_equals_exhaustive(kind, n):
    rng = np.random.default_rng(100 * n + len(kind))
    v = {"regular": lambda: regular_polygon(n), "random": lambda: random_convex_polygon(rng, n),
         "elongated": lambda: _elongated_polygon(rng, n)}[kind]()
    _compare_pruned_exhaustive(v, top=5)


def test_pruned_search_concave_l_plate():
    _compare_pruned_exhaustive(L_PLATE, top=3)


def test_audit_flags_a_wrong_bound(monkeypatch):
    """A bound made wrong (the winner's set below its own ε and the runner-up) prunes the optimum: the
    check's independent sampling audit of the best-bounded pruned multisets must report it (exit 1).
    (The audit samples the best-bounded pruned sets only; a bound wrong by far more can escape it.)"""
    from optigrip.formulations.force_closure import bounds

    v = random_convex_polygon(np.random.default_rng(21), 12)
    good = solve_problem(make_problem("force-closure", v), Settings(progress=False, top=1))
    assert good.ok and good.check.details["search"]["audit"]["ok"]
    real, real_cq = bounds.quadruple_bounds, bounds.candidate_quadruples
    seen = {}

    def record(ed, *a, **k):
        quads, ranked, total = real_cq(ed, *a, **k)
        seen["ranked"] = ranked
        return quads, ranked, total

    # every multiset that reaches the optimum (ties exist: a finger on a shared vertex), by the exhaustive route
    full = solve_problem(make_problem("force-closure", v), Settings(progress=False, top=50, exhaustive=True))
    winners = np.array([sorted(r.edges) for r in full.extras.ranking
                        if r.value is not None and r.value >= good.objective.value * (1 - 1e-6)])
    runner_up = max(r.value for r in full.extras.ranking
                    if r.value is not None and r.value < good.objective.value * (1 - 1e-6))

    def halved(table, quads, chunk=200_000):
        b, cell = real(table, quads, chunk)
        edges = np.sort(seen["ranked"][quads], axis=1)
        hit = np.any(np.all(edges[:, None, :] == winners[None, :, :], axis=2), axis=1)
        b = b.copy()
        b[hit] = 0.99 * runner_up  # below its own ε and under the runner-up: pruned by a wrong bound
        return b, cell

    from optigrip.formulations import search as driver

    # small batches, so the first one does not reach the winner
    monkeypatch.setattr(driver, "DEFAULT", replace(driver.DEFAULT, stack_k=8))
    monkeypatch.setattr(bounds, "candidate_quadruples", record)
    monkeypatch.setattr(bounds, "quadruple_bounds", halved)
    from optigrip.formulations.force_closure import search as fc_search

    monkeypatch.setattr(fc_search, "SHARP_GRID", 0)  # the table's bounds alone: the order this test is built on
    bad = solve_problem(make_problem("force-closure", v), Settings(progress=False, top=1))
    assert bad.objective.value < good.objective.value * (1 - 1e-6)  # the wrong pruning lost the optimum
    assert not bad.check.agrees and not bad.ok
    assert not bad.check.details["search"]["audit"]["ok"]


def test_failed_candidate_is_reported(monkeypatch):
    """An NLP that fails on one multiset (stacked, single and LP-start routes alike): the search lists it in
    failed_candidates and SearchStats, and keeps solving the rest."""
    from optigrip.formulations import backend
    from optigrip.formulations.force_closure import search as fsearch

    v = regular_polygon(9)
    bad_p = {}
    real_stacked, real_single = backend.solve_stacked, fsearch.nlp_solve

    def poisoned(sol, inst):
        if bad_p and np.allclose(inst.p, bad_p["p"]):
            return replace(sol, status="failed", raw_status="poisoned")
        return sol

    def stacked(nlp, insts, k=backend.STACK_K, options=None, **kw):
        if not bad_p:
            bad_p["p"] = insts[0].p.copy()
        return [poisoned(s, i) for s, i in zip(real_stacked(nlp, insts, k, options, **kw), insts)]

    monkeypatch.setattr(backend, "solve_stacked", stacked)
    monkeypatch.setattr(fsearch, "nlp_solve", lambda nlp, inst, *a, **k: poisoned(real_single(nlp, inst, *a, **k),
                                                                                  inst))
    res = solve_problem(make_problem("force-closure", v), Settings(progress=False))
    assert res.search.failed == 1 and len(res.search.failed_candidates) == 1
    assert res.check.details["search"]["failed"] == 1
    assert res.status == "optimal" and "failed_nlp_certified" in res.check.details
