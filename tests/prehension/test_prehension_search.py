"""Whole-polygon prehension search: against a brute-force enumeration written here (grids over H for
every feature triple, grids over the fractions for every anti-parallel pair), ranking and ties,
compile-once, and invariance under rigid motions, vertex-order reversal and scaling (hypothesis)."""
from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import optigrip.formulations.prehension.solver as prehension
from optigrip.formulations import backend
from optigrip.formulations.prehension.geometry import all_features, frame_for
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import TRIANGLE, make_problem
from tests.prehension.test_prehension import NOTCH, _brute_pair
from tests.prehension.test_prehension_certified import _sampled

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


# --- brute force, independent of the package's evaluators --------------------------------------------
def _features(poly):
    out = [("E", i, poly.edge_start(i), poly.edge_vector(i), np.asarray(poly.inward_normal(i)))
           for i in range(poly.n)]
    for j in poly.reflex_vertices:
        na, nb = poly.vertex_normal_cone(j)
        out.append(("V", j, poly.vertex(j), np.asarray(na), np.asarray(nb)))
    return out


def _quality_grid(feats, H, G):
    """Q on points H (the independent numpy evaluator of the certified tests, moved so that G is the origin)."""
    G = np.asarray(G, dtype=float)
    return _sampled([(kind, a - G, u, v) for kind, _, a, u, v in feats], H - G)[0]


def brute_force(problem, n=181, zoom=6):
    """Best total-force quality over every feature triple (grid over H + zoom) and every pair."""
    poly, G = problem.polygon, problem.center
    R = 1.5 * poly.diameter
    xs = np.linspace(-R, R, n)
    X, Y = np.meshgrid(xs + G[0], xs + G[1])
    H0 = np.c_[X.ravel(), Y.ravel()]
    values = {}
    for trip in combinations(_features(poly), 3):
        q = _quality_grid(trip, H0, G)
        k, w = int(np.argmax(q)), 2 * R / (n - 1)
        best, c = q[k], H0[k]
        for _ in range(zoom):
            g = np.linspace(-2 * w, 2 * w, 21)
            Z = np.c_[np.repeat(g, 21), np.tile(g, 21)] + c
            qz = _quality_grid(trip, Z, G)
            if qz.max() > best:
                best, c = qz.max(), Z[np.argmax(qz)]
            w /= 4
        if best > 0:
            values[tuple(f[:2] for f in trip)] = best
    edges, _ = all_features(poly, frame_for(poly, G))
    for i, j in poly.anti_parallel_pairs:
        for one, two in ((i, j), (j, i)):
            values[("pair", one, two)] = _brute_pair(edges[one], edges[two], n1=121, n2=61)
    return values


@pytest.mark.parametrize("vertices,center", [
    (NOTCH, None),
    (NOTCH, [1.0, 0.6]),
    ([[0, 0], [3, 0], [3.6, 1.5], [2.2, 2.6], [0.4, 2.2]], [2.3, 0.5]),
    ([[0, 0], [4, 0], [4, 1.2], [1.5, 1.2], [1.5, 3], [0, 3]], [0.5, 2.6]),
])
def test_search_matches_brute_force(vertices, center):
    extra = {} if center is None else {"object": {"center_of_mass": center}}
    pb = make_problem("prehension", vertices, **extra)
    res = solve_problem(pb, Settings(top=3, progress=False))
    brute = brute_force(pb)
    best_brute = 1.0 / max(brute.values())                      # W = mu = 1: force = 1 / Q
    assert res.status == "optimal" and res.check.agrees
    assert res.objective.value <= best_brute * (1 + 1e-7)        # a grid only finds worse (or equal) grips
    assert res.objective.value >= best_brute * (1 - 0.02)        # ... and not much worse
    ranked = [r.total_force for r in res.extras.ranking]
    third = sorted(1.0 / q for q in brute.values())[:3]
    assert all(x <= y * (1 + 1e-7) for x, y in zip(ranked, ranked[1:]))
    assert np.allclose(ranked, third, rtol=0.02)


def test_ranking_length_ties_and_compile_once():
    # a regular hexagon: many edge triples reach W/mu; ties are broken by the largest force
    a = np.linspace(0, 2 * np.pi, 7)[:-1] + 0.1
    hexagon = np.c_[np.cos(a), np.sin(a)]
    pb = make_problem("prehension", hexagon)
    res = solve_problem(pb, Settings(top=4, progress=False))
    rows = res.extras.ranking
    assert len(rows) == 4 and [r.rank for r in rows] == [1, 2, 3, 4]
    assert all(r.total_force == pytest.approx(1.0) for r in rows)
    maxima = [r.max_force for r in rows]
    assert all(x <= y * (1 + 1e-7) for x, y in zip(maxima, maxima[1:]))
    assert maxima[0] == pytest.approx(1.0 / 3, rel=1e-6)      # alternate edges: equal shares
    builds = backend.CACHE.builds
    solve_problem(make_problem("prehension", hexagon * 2.5 + 1), Settings(top=4, progress=False))
    solve_problem(make_problem("prehension", NOTCH), Settings(top=2, progress=False))
    solve_problem(make_problem("prehension", NOTCH), Settings(top=2, progress=False))
    assert backend.CACHE.builds - builds <= 3                   # EEV, EVV... structures at most once each
    one = solve_problem(make_problem("prehension", NOTCH), Settings(top=1, progress=False))
    assert len(one.extras.ranking) == 1


def test_nlps_lists_structures_by_kind_only():
    keys = {nlp.key for nlp, _ in prehension.nlps(make_problem("prehension", NOTCH))}
    assert keys == {"prehension/EEE/total", "prehension/EEV/total", "prehension/AP/total"}
    fixed = prehension.nlps(make_problem("prehension", NOTCH, contacts=[{"edge": 0}, {"vertex": 3}, {"edge": 4}],
                                         objective="max"))
    assert [n.key for n, _ in fixed] == ["prehension/EEV/max"]


# --- invariance --------------------------------------------------------------------------------------
def _transform(V, theta, shift, scale):
    R = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    return (np.asarray(V, float) @ R.T) * scale + shift, lambda p: (R @ np.asarray(p)) * scale + shift


def _reverse(V):
    return np.asarray(V)[::-1]


transforms = st.tuples(st.floats(0, 2 * np.pi), st.floats(-5, 5), st.floats(-5, 5), st.floats(0.05, 20),
                       st.booleans())


@settings(max_examples=25, deadline=None)
@given(transforms)
def test_fixed_contacts_invariance(tr):
    theta, dx, dy, scale, rev = tr
    G = [1.6, 0.3]                     # off-centre: a boundary optimum, so positions are non-trivial
    contacts = [{"edge": 0}, {"edge": 1}, {"edge": 2}]
    base = solve_problem(make_problem("prehension", TRIANGLE, contacts=contacts, object={"center_of_mass": G}))
    V, f = _transform(TRIANGLE, theta, (dx, dy), scale)
    n = len(V)
    if rev:
        V = _reverse(V)
        contacts = [{"edge": (n - 2 - c["edge"]) % n} for c in contacts]
    res = solve_problem(make_problem("prehension", V, contacts=contacts, object={"center_of_mass": list(f(G))}))
    assert res.check.agrees and base.check.agrees
    assert res.objective.value == pytest.approx(base.objective.value, rel=1e-6)   # scale-free
    for a, b in zip(base.fingers, res.fingers):
        assert np.allclose(f(a.point), b.point, atol=1e-5 * scale)
        assert b.force == pytest.approx(a.force, rel=1e-5, abs=1e-9)
        assert b.at == pytest.approx(1 - a.at if rev else a.at, abs=1e-5)


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(transforms)
def test_search_invariance(tr):
    theta, dx, dy, scale, rev = tr
    G = [1.0, 0.6]
    base = solve_problem(make_problem("prehension", NOTCH, object={"center_of_mass": G}),
                         Settings(top=3, progress=False))
    V, f = _transform(NOTCH, theta, (dx, dy), scale)
    n = len(V)
    if rev:
        V = _reverse(V)
    res = solve_problem(make_problem("prehension", V, object={"center_of_mass": list(f(G))}),
                        Settings(top=3, progress=False))
    assert res.check.agrees
    assert res.objective.value == pytest.approx(base.objective.value, rel=1e-6)
    assert [r.total_force for r in res.extras.ranking] == pytest.approx(
        [r.total_force for r in base.extras.ranking], rel=1e-6)

    def label(fg):
        if fg.vertex is not None:
            return ("V", (n - 1 - fg.vertex) % n if rev else fg.vertex)
        return ("E", (n - 2 - fg.edge) % n if rev else fg.edge)
    assert sorted(label(fg) for fg in base.fingers) == sorted(
        ("V", fg.vertex) if fg.vertex is not None else ("E", fg.edge) for fg in res.fingers)
