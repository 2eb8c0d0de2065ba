"""The second-order box bound of friction-grasp (:mod:`optigrip.formulations.friction.second_order`).

A box bound is an upper bound of ε over every grip in its box, so a grip sampled in the box whose ε
exceeds the bound is a bug.  The sampled ε here is independent of the family: wrenches written out from
the definitions (``grip_wrenches`` of ``test_friction_random``) and ε by qhull (L1: the wrench hull; L∞:
all sums of one point of each contact's {0, ω+, ω−}).  Boxes are random (position, width from 0.4 to
1e-3) around random closure grips of random convex polygons, two and three contacts; the samples include
the box's corners (where single-contact extremes sit).  The weights of the LP are not trusted either:
random weights must give an upper bound too (the lemma holds for every y ≥ 0).
"""
from __future__ import annotations

from itertools import product

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from optigrip.formulations.friction import bnb, second_order
from optigrip.models.polygon import Polygon
from tests.friction.test_friction_random import grip_wrenches, random_convex_polygon, sampled_best


def eps_independent(W: np.ndarray, quality: str) -> float:
    pts = W
    if quality == "linf":
        pts = np.zeros((1, 3))
        for c in range(len(W) // 2):
            opts = np.vstack([np.zeros(3), W[2 * c:2 * c + 2]])
            pts = (pts[:, None] + opts[None]).reshape(-1, 3)
    try:
        return float(np.min(-ConvexHull(pts).equations[:, -1]))
    except QhullError:
        return 0.0


def random_box_case(rng, k: int, quality: str):
    """A polygon, an edge tuple, a box of fractions whose centre is a closure grip, and the grip's data."""
    while True:
        v = random_convex_polygon(rng, int(rng.integers(4, 8)))
        edges = rng.choice(len(v), k, replace=k > len(v))
        if len(set(edges.tolist())) < 2:
            continue
        mu = rng.uniform(0.2, 1.0)
        g = v.mean(0) + rng.normal(0, 0.05, 2)
        lam = 1 / np.max(np.linalg.norm(v - g, axis=1))
        width = 10 ** rng.uniform(-3, np.log10(0.4))
        centre = rng.uniform(width / 2, 1 - width / 2, k)
        W, _, _ = grip_wrenches(v, edges, centre, mu, lam, g)
        if eps_independent(W, quality) > 1e-3:
            return v, edges, centre - width / 2, centre + width / 2, mu, lam, g


def sampled_max(v, edges, lo, hi, mu, lam, g, quality, n, rng) -> float:
    k = len(edges)
    pts = [np.where(np.array(c, bool), hi, lo) for c in product((0, 1), repeat=k)]
    pts += list(lo + rng.random((n, k)) * (hi - lo))
    return max(eps_independent(grip_wrenches(v, edges, s, mu, lam, g)[0], quality) for s in pts)


def bounds_of(v, edges, lo, hi, mu, lam, g, quality, level):
    poly = Polygon.from_vertices(v.tolist())
    assert np.allclose(poly.edge_start(int(edges[0])), v[edges[0]])  # same edge numbering as grip_wrenches
    b = bnb.make_batch(poly, g, np.array([edges]), lo[None], hi[None], mu, lam, quality)
    cid = np.array([0])
    A, G, ok = second_order.rows_on_box(b.rows, cid, lo[None], hi[None])
    return b, A, G, ok, second_order.box_bound(b.rows, cid, lo[None], hi[None], np.array([level]))[0]


def check_boxes(k: int, quality: str, n_boxes: int, n_samples: int, seed: int) -> list[float]:
    rng = np.random.default_rng(seed)
    excess = []
    for _ in range(n_boxes):
        v, edges, lo, hi, mu, lam, g = random_box_case(rng, k, quality)
        top = sampled_max(v, edges, lo, hi, mu, lam, g, quality, n_samples, rng)
        b, A, G, ok, ub = bounds_of(v, edges, lo, hi, mu, lam, g, quality, level=top)
        tol = 1e-9 * max(1.0, abs(top))
        assert ub >= top - tol, (edges, lo, hi, ub, top)
        # any non-negative weights give a bound (the LP's duals are only a choice)
        y = rng.random((1, A.shape[1])) * ok * (rng.random((1, A.shape[1])) < 0.3)
        if y.sum() > 0:
            uy = second_order.weighted_bound(A, G, y, second_order.corners(lo[None], hi[None]))[0]
            assert uy >= top - tol
        excess.append((ub - top) / top)
    return excess


@pytest.mark.parametrize("k,quality", [(2, "l1"), (3, "l1"), (2, "linf"), (3, "linf")])
def test_bound_is_above_sampled_epsilon(k, quality):
    check_boxes(k, quality, n_boxes=12, n_samples=25, seed=10 * k + len(quality))


@pytest.mark.slow
@pytest.mark.parametrize("k,quality", [(2, "l1"), (3, "l1"), (2, "linf"), (3, "linf")])
def test_bound_is_above_sampled_epsilon_many(k, quality):
    check_boxes(k, quality, n_boxes=150, n_samples=150, seed=100 + 10 * k + len(quality))


def test_rows_are_affine_in_the_fractions():
    """The lemma's premise: ``c_r(s)`` and ``p_rm(s) = c_r(s)·ω_m(s)`` from their affine coefficients equal
    the cross products and dot products recomputed from the wrenches at random grips."""
    rng = np.random.default_rng(3)
    for quality in ("l1", "linf"):
        v, edges, lo, hi, mu, lam, g = random_box_case(rng, 3, quality)
        poly = Polygon.from_vertices(v.tolist())
        b = bnb.make_batch(poly, g, np.array([edges]), lo[None], hi[None], mu, lam, quality)
        for _ in range(5):
            s = rng.random(3)
            W, _, _ = grip_wrenches(v, edges, s, mu, lam, g)
            s1 = np.r_[1.0, s]
            c = b.rows.c[0] @ s1
            p = b.rows.p[0] @ s1
            assert np.allclose(p, c @ W.T, atol=1e-12)
            # and the exact ε is the smallest row's support over its norm (the candidate normals are complete)
            h = p.max(1) if quality == "l1" else np.maximum(p.reshape(len(p), -1, 2).max(-1), 0).sum(-1)
            keep = np.linalg.norm(c, axis=1) > 1e-12
            assert np.min(h[keep] / np.linalg.norm(c[keep], axis=1)) == pytest.approx(
                eps_independent(W, quality), abs=1e-9)


def test_bound_is_second_order_at_a_kink():
    """At the certified optimum of a three-contact grip (several facets active: ε has a kink), boxes of
    width 4e-2 … 2.5e-3 around it: the second-order bound is within 1e-7 of ε there (the gap's target is
    1e-6), the first-order bound and the best single row are far above it."""
    from optigrip.pipeline import solve_problem
    from tests.conftest import make_problem
    n = 12
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.c_[1.3 * np.cos(a), np.sin(a)]
    r = solve_problem(make_problem("friction-grasp", v, contacts=3, friction=0.5))
    assert r.check.agrees
    edges = np.array(r.to_dict()["edges"])
    at = np.array([f.at for f in r.fingers])
    lam = r.to_dict()["torque_weight"]
    g = np.zeros(2)
    eps = eps_independent(grip_wrenches(v, edges, at, 0.5, lam, g)[0], "l1")
    poly = Polygon.from_vertices(v.tolist())
    first, second = [], []
    for w in (4e-2, 1e-2, 2.5e-3):
        lo, hi = np.clip(at - w / 2, 0, 1), np.clip(at + w / 2, 0, 1)
        b = bnb.make_batch(poly, g, np.array([edges]), lo[None], hi[None], 0.5, lam, "l1")
        _, ub1 = bnb.evaluate(b, np.array([0]), lo[None], hi[None])
        ub2 = second_order.box_bound(b.rows, np.array([0]), lo[None], hi[None], np.array([eps]))[0]
        single = second_order.box_bound(b.rows, np.array([0]), lo[None], hi[None])[0]
        first.append(ub1[0] - eps)
        second.append(ub2 - eps)
        # one row alone is first-order at a kink: the LP's weights (combining the active rows) close it
        assert single - eps > 1e-4 * eps
    assert all(s >= -1e-12 for s in second)
    assert max(second) <= 1e-7 * eps < min(first) / 10, (first, second)


PENTAGON = np.array([[0.0, 0.0], [3.0, 0.0], [3.6, 1.8], [1.4, 3.1], [-0.6, 1.6]])


@pytest.mark.parametrize("quality", ["l1", "linf"])
def test_three_contact_search_closes_its_bracket(quality):
    """A whole-polygon three-contact search: the bracket closes to 1e-6 and agrees; its lower end is ε at
    the reported grip recomputed here (own wrenches, qhull about the shapely centroid), and no sampled grip
    of any edge triple exceeds its upper end."""
    from shapely.geometry import Polygon as ShapelyPolygon

    from optigrip.pipeline import solve_problem
    from tests.conftest import make_problem
    mu = 0.4
    r = solve_problem(make_problem("friction-grasp", PENTAGON, contacts=3, friction=mu, quality=quality))
    d = r.check.details
    assert r.status == "optimal" and r.check.agrees and d["gap"] <= 1e-6
    g = np.array(ShapelyPolygon(PENTAGON).centroid.coords[0])
    lam = r.to_dict()["torque_weight"]
    edges = [f.edge for f in r.fingers]
    at = np.array([f.at for f in r.fingers])
    mine = eps_independent(grip_wrenches(PENTAGON, edges, at, mu, lam, g)[0], quality)
    assert mine == pytest.approx(r.check.lower, rel=1e-9)
    best = sampled_best(PENTAGON, mu, lam, g, lambda W: eps_independent(W, quality), np.random.default_rng(5))
    assert 0.5 * r.check.upper < best <= r.check.upper * (1 + 1e-12)
