"""The force-closure search's bounds against dense sampling (a bound below a sampled ε is a bug), its
candidate enumeration against the direct multiset + directions test, and the exact vectorised ε
against qhull."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.edges import EdgeArrays
from optigrip.formulations.force_closure import bounds as B
from optigrip.formulations.force_closure.verify import epsilon_qhull
from optigrip.models.closure import directions_can_close, multisets
from optigrip.models.polygon import Polygon
from tests.conftest import random_convex_polygon, regular_polygon


def _elongated(rng, n):
    v = random_convex_polygon(rng, n)
    return v * [3.0 / np.ptp(v[:, 0]), 1.0 / np.ptp(v[:, 1])]


def _polygons():
    rng = np.random.default_rng(42)
    return [("regular7", Polygon.from_vertices(regular_polygon(7))),
            ("random8", Polygon.from_vertices(random_convex_polygon(rng, 8))),
            ("elongated6", Polygon.from_vertices(_elongated(rng, 6))),
            ("l-plate", Polygon.from_vertices([[0, 0], [4, 0], [4, 1.2], [1.5, 1.2], [1.5, 3], [0, 3]]))]


@pytest.mark.parametrize("name,poly", _polygons())
def test_candidates_are_the_spanning_multisets(name, poly):
    ed = EdgeArrays.from_polygon(poly, poly.centroid, 0.0, 1.0)
    quads, ranked, total = B.candidate_quadruples(ed)
    assert total == len(multisets(poly.n))
    want = {e for e in multisets(poly.n) if directions_can_close([poly.inward_normal(i) for i in e])}
    got = [tuple(sorted(ranked[q])) for q in quads]
    assert len(got) == len(set(got)) and set(got) == want


@pytest.mark.parametrize("name,poly", _polygons())
def test_quadruple_bounds_above_dense_sampling(name, poly):
    """Every sampled ε (uniform fractions plus every corner and cell centre of the grid) is ≤ the bound
    of its orientation; the samples are evaluated by the exact ε, not by any bound code."""
    rng = np.random.default_rng(7)
    lam = 1.0 / (0.5 * poly.diameter)
    center = poly.centroid + 0.05 * poly.diameter * rng.uniform(-1, 1, 2)
    ed = EdgeArrays.from_polygon(poly, center, 0.02 * poly.diameter, lam)
    quads, ranked, _ = B.candidate_quadruples(ed)
    er = ed.take(ranked)
    qb, _ = B.quadruple_bounds(B.TripleTable(er), quads)
    g = np.linspace(0, 1, 5)
    grid = np.stack(np.meshgrid(g, g, g, g, indexing="ij"), -1).reshape(-1, 4)
    u = np.concatenate([grid, rng.uniform(0, 1, (800, 4))])
    at = er.lo[quads][:, None, :] + u[None] * (er.hi - er.lo)[quads][:, None, :]
    edges = np.broadcast_to(quads[:, None, :], at.shape)
    for si, s in enumerate((1, -1)):
        sampled = B.epsilon(er, edges, at, orientation=s).max(axis=1)
        assert np.all(sampled <= qb[:, si] + 1e-12 * (1 + np.abs(sampled))), name
    # the bound is useful, not only valid: within a few times the (sampled, so lower) maximum where closure
    # exists — the 2×2×2 grid is coarse on these few-edge polygons; the search's pruning shows the rest
    best = B.epsilon(er, edges, at).max(axis=1)
    has = best > 0
    assert has.any() and np.median(qb.max(1)[has] / best[has]) < 5.0


def test_face_bounds_above_sampling_per_cell():
    """One face, many random boxes: σD/‖n‖ sampled inside each box never exceeds the box's bound."""
    rng = np.random.default_rng(3)
    poly = Polygon.from_vertices(random_convex_polygon(rng, 9))
    ed = EdgeArrays.from_polygon(poly, poly.centroid, 0.0, 1.7)
    tri = np.array([[0, 3, 6], [1, 1, 5], [2, 4, 4], [0, 2, 7]])
    af = B.affine_faces(ed, tri)
    for _ in range(20):
        lo = rng.uniform(0, 0.8, (4, 3))
        hi = lo + rng.uniform(0, 0.2, (4, 3))
        fb = B.face_bounds(af, lo, hi)
        a = lo[:, None] + rng.uniform(0, 1, (4, 400, 3)) * (hi - lo)[:, None]
        D, n = B.face_values(B.wrenches(ed, np.broadcast_to(tri[:, None], a.shape), a))
        r = D / np.linalg.norm(n, axis=-1)
        assert np.all(r.max(1) <= fb[:, 0] + 1e-12) and np.all((-r).max(1) <= fb[:, 1] + 1e-12)


def test_exact_epsilon_matches_qhull():
    rng = np.random.default_rng(5)
    poly = Polygon.from_vertices(random_convex_polygon(rng, 7))
    ed = EdgeArrays.from_polygon(poly, poly.centroid, 0.0, 1.0)
    checked = 0
    for edges in multisets(poly.n):
        at = rng.uniform(0, 1, 4)
        e = float(B.epsilon(ed, np.array(edges), at))
        q = epsilon_qhull(B.wrenches(ed, np.array(edges), at))
        if q <= 0:  # qhull's signed distance is negative outside closure, where ε is 0
            assert e == 0.0
        else:
            assert e == pytest.approx(q, rel=1e-9, abs=1e-12)
            checked += 1
    assert checked >= 3


def test_sorted_by_edge_keeps_epsilon_signed():
    """Reordering fingers flips the orientation by the permutation's sign: the signed ε is unchanged."""
    rng = np.random.default_rng(9)
    poly = Polygon.from_vertices(random_convex_polygon(rng, 8))
    ed = EdgeArrays.from_polygon(poly, poly.centroid, 0.0, 1.0)
    for _ in range(20):
        edges = rng.choice(8, 4, replace=False)
        at = rng.uniform(0, 1, 4)
        for s in (1, -1):
            e2, a2, s2 = B.sorted_by_edge(edges, at, s)
            assert list(e2) == sorted(edges)
            assert float(B.epsilon(ed, np.array(e2), a2, orientation=s2)) == pytest.approx(
                float(B.epsilon(ed, edges, at, orientation=s)), rel=1e-12, abs=1e-14)


def test_sign_test_lp_matches_scipy_linprog():
    """The sign-test LP called through HiGHS directly gives linprog's optimal margin (an independent
    route: scipy's own HiGHS wrapper), and the witness satisfies the constraints."""
    from scipy.optimize import linprog

    from optigrip.models.closure import _margin_lp

    rng = np.random.default_rng(11)
    for _ in range(25):
        A, b = rng.normal(size=(4, 4)), rng.normal(size=4)
        lo = rng.uniform(0, 0.4, 4)
        hi = lo + rng.uniform(0.1, 0.6, 4)
        for s in (1, -1):
            ok, at, delta = _margin_lp(A, b, lo, hi, s)
            ref = linprog(np.r_[np.zeros(4), -1.0], A_ub=np.hstack([-s * A, np.ones((4, 1))]), b_ub=s * b,
                          bounds=list(zip(lo, hi)) + [(None, 1.0)], method="highs")
            assert ok == (ref.status == 0)
            if ok:
                assert delta == pytest.approx(-ref.fun, rel=1e-9, abs=1e-12)
                assert np.all(s * (A @ at + b) >= delta - 1e-9) and np.all((lo - 1e-12 <= at) & (at <= hi + 1e-12))


@pytest.mark.parametrize("m", [0, 1, 2, 3, 9])
def test_triples_are_the_multisets_with_one_repeat_at_most(m):
    """The vectorised rank triples against itertools: distinct triples in lexicographic order, then the
    pairs repeating their first rank, then those repeating their second."""
    from itertools import combinations

    tri, rep = B._triples(m) if m >= 2 else (np.zeros((0, 3), int), np.zeros(0, bool))
    want = list(combinations(range(m), 3)) + [(a, a, b) for a, b in combinations(range(m), 2)] + \
        [(a, b, b) for a, b in combinations(range(m), 2)]
    assert [tuple(r) for r in tri] == want
    assert rep.tolist() == [len(set(t)) < 3 for t in want]


def test_float32_table_rounds_bounds_up():
    """The table keeps float32 bounds, each at or above the float64 bound it was computed from."""
    poly = Polygon.from_vertices(random_convex_polygon(np.random.default_rng(3), 9))
    ed = EdgeArrays.from_polygon(poly, poly.centroid, 0.0, 1.0 / poly.diameter)
    _, ranked, _ = B.candidate_quadruples(ed)
    table = B.TripleTable(ed.take(ranked), chunk=17)
    exact = table._compute(B._triples(len(ranked))[0])
    assert table.table.dtype == np.float32 and np.all(table.table >= exact)
    assert np.all(table.table <= np.nextafter(exact.astype(np.float32), np.float32(np.inf)))


@pytest.mark.parametrize("name,poly", _polygons())
def test_positive_bounds_keep_every_closure_candidate(name, poly):
    """Streamed in small chunks, the kept candidates are exactly the (quadruple, orientation) pairs with a
    positive bound, with that bound and its best cell."""
    ed = EdgeArrays.from_polygon(poly, poly.centroid, 0.0, 1.0 / poly.diameter)
    quads, ranked, _ = B.candidate_quadruples(ed)
    table = B.TripleTable(ed.take(ranked))
    qb, cell = B.quadruple_bounds(table, quads)
    got = B.positive_bounds(table, quads, chunk=5)
    r, s = np.nonzero(qb > 0)
    assert len(r) and np.array_equal(got.row, r) and np.array_equal(got.sign, s)
    assert np.array_equal(got.bound, qb[r, s]) and np.array_equal(got.cell, cell[r, s])


@pytest.mark.parametrize("name,poly", _polygons()[2:])
def test_sharper_bounds_above_dense_sampling(name, poly):
    """The finer-grid bound of the candidates a search solves is valid too (every sampled ε below it) and
    tightens the 2×2×2 table's bound (the search keeps the smaller of the two)."""
    rng = np.random.default_rng(11)
    lam = 1.0 / (0.5 * poly.diameter)
    ed = EdgeArrays.from_polygon(poly, poly.centroid, 0.02 * poly.diameter, lam)
    quads, ranked, _ = B.candidate_quadruples(ed)
    er = ed.take(ranked)
    qb, _ = B.quadruple_bounds(B.TripleTable(er), quads)
    u = rng.uniform(0, 1, (300, 4))
    at = er.lo[quads][:, None, :] + u[None] * (er.hi - er.lo)[quads][:, None, :]
    edges = np.broadcast_to(quads[:, None, :], at.shape)
    for si, s in enumerate((1, -1)):
        sharp = B.sharper_bounds(er, quads, np.full(len(quads), si), grid=3)
        sampled = B.epsilon(er, edges, at, orientation=s).max(axis=1)
        assert np.all(sampled <= sharp + 1e-12 * (1 + np.abs(sampled))), name
        pos = qb[:, si] > 0  # the search keeps the smaller of the two: it must tighten some
        assert np.minimum(sharp, qb[:, si])[pos].sum() < qb[pos, si].sum()
