"""Four free fingers: NLP vs the bisection certificate, the multiset search vs brute force, and the
pipeline's checks (disagreement, infeasibility, one compiled structure)."""
from __future__ import annotations

from dataclasses import replace
from itertools import product

import numpy as np
import pytest

from optigrip.formulations import Settings, solve_problem
from optigrip.formulations.backend import CACHE
from optigrip.formulations.force_closure import cross_check, grip, nlps, search
from optigrip.formulations.force_closure.certificate import certify
from optigrip.models.closure import multisets
from optigrip.models.polygon import Polygon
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


def test_search_matches_brute_force():
    """A quadrilateral: every multiset sampled densely; the search's best is the grid's best (to the
    grid's resolution) and nothing on the grid beats it."""
    poly = Polygon.from_vertices([[0, 0], [2.0, 0.1], [1.6, 1.5], [0.2, 1.1]])
    problem = make_problem("force-closure", poly.vertices)
    res = solve_problem(problem, Settings(progress=False))
    assert res.ok and res.status == "optimal"
    best = res.objective.value
    grid = {edges: dense_best(poly, problem.center, edges, 15)[0] for edges in multisets(poly.n)}
    assert max(grid.values()) <= best + 1e-7
    top = res.extra["edges"]
    fine, _ = dense_best(poly, problem.center, top, 41)
    assert best - 0.01 <= fine <= best + 1e-7
    assert max(grid, key=grid.get) == tuple(top) or max(grid.values()) <= grid[tuple(top)] + 0.01
    ranking = res.extra["ranking"]
    assert ranking[0]["value"] == best and all(r["value"] <= best for r in ranking)
    assert len(ranking) == min(Settings().top, res.extra["search"]["solved"])


def test_octagon_search_compiles_once():
    problem = make_problem("force-closure", regular_polygon(8))
    solve_problem(make_problem("force-closure", HEXAGON), Settings(progress=False))
    builds = CACHE.builds
    res = solve_problem(problem, Settings(progress=False, top=3))
    assert CACHE.builds == builds
    assert res.ok and len(res.extra["ranking"]) == 3 and res.solver.solves >= res.extra["search"]["solved"]
    # regular octagon: by symmetry the edges {0,2,4,6} and {1,3,5,7} tie for the best value
    assert {tuple(r["edges"]) for r in res.extra["ranking"][:2]} == {(0, 2, 4, 6), (1, 3, 5, 7)}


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
    assert res.status == "infeasible" and res.objective.value is None and res.check.agrees and res.exit_code == 0
    assert res.check.details["R_fc"][1] == pytest.approx(-1.7568, abs=1e-4)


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
    best_sets = {tuple(r["edges"]) for r in other.extra["ranking"] if abs(r["value"] - other.objective.value) < 1e-6}
    assert tuple(sorted((n - 2 - e) % n for e in base.extra["edges"])) in best_sets
