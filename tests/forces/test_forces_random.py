"""Randomized comparisons of the forces family against independent methods (slow tier).

- μ* of random fixed grasps (3 and 4 contacts) against bisection over qhull's closure test;
- a 3-contact placement search against random placements valued by qhull bisection;
- optimal contact forces of random grasps and loads (total and max) against SciPy ``linprog`` in
  normal/tangential variables, and infeasibility against ``linprog``'s own status.
"""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.forces.contacts import from_fingers
from optigrip.formulations.forces.requirement import requirement
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import make_problem, random_convex_polygon
from tests.forces.test_forces import linprog_reference, primitive, qhull_closes

pytestmark = pytest.mark.slow


def qhull_mu_star(points, normals, center, hi=1e-3, rtol=1e-9):
    """μ* by bisection over qhull's closure test (None when none up to 1e4 closes)."""
    while not qhull_closes(primitive(points, normals, [hi] * len(points), center)):
        hi *= 2
        if hi > 1e4:
            return None
    lo = 0.0
    while hi - lo > rtol * hi and hi > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if qhull_closes(primitive(points, normals, [mid] * len(points), center)) else (mid, hi)
    return hi


def test_random_fixed_grasps_against_qhull_bisection():
    rng = np.random.default_rng(23)
    checked = 0
    while checked < 20:
        V = random_convex_polygon(rng, int(rng.integers(5, 9)))
        k = 3 if checked % 2 else 4
        edges = rng.choice(len(V), size=k, replace=False).tolist()
        fingers = [{"edge": int(e), "at": float(a)} for e, a in zip(edges, rng.uniform(0.05, 0.95, k))]
        p = make_problem("friction-requirement", V, fingers=fingers)
        c = from_fingers(p.polygon, p.center, p.spec.fingers)
        ref = qhull_mu_star(c.points, c.normals, c.center)
        got = requirement(c)
        if ref is None:
            assert got.mu == float("inf")
            continue
        assert got.mu == pytest.approx(ref, rel=1e-6, abs=1e-9)
        assert got.certificate["holds"]
        r = solve_problem(p)
        assert r.check.agrees and r.objective.value == pytest.approx(ref, rel=1e-6, abs=1e-9)
        checked += 1


def test_three_contact_search_against_random_placements():
    rng = np.random.default_rng(7)
    V = [[0, 0], [3, 0], [3.4, 1.0], [1.0, 2.2]]
    r = solve_problem(make_problem("friction-requirement", V, contacts=3), Settings(top=3))
    assert r.status == "optimal" and r.check.agrees
    best = r.objective.value
    p = make_problem("friction-requirement", V, fingers=[{"edge": 0, "at": 0.5}] * 3)
    sampled = np.inf
    for _ in range(300):
        edges = sorted(rng.choice(4, size=3, replace=True).tolist())
        if len(set(edges)) < 2:
            continue
        ats = rng.uniform(0, 1, 3)
        pts = np.array([p.polygon.point(e, a) for e, a in zip(edges, ats)])
        nrm = np.array([p.polygon.inward_normal(e) for e in edges])
        mu = qhull_mu_star(pts, nrm, p.center, rtol=1e-6)
        if mu is not None:
            sampled = min(sampled, mu)
    assert best <= sampled * (1 + 1e-6) + 1e-9
    pts = np.array([f.point for f in r.fingers])
    nrm = np.array([f.direction for f in r.fingers])
    assert qhull_closes(primitive(pts, nrm, [best * 1.01 + 1e-6] * 3, p.center))


@pytest.mark.parametrize("objective", ["total", "max"])
def test_random_contact_forces_against_linprog(objective):
    rng = np.random.default_rng(31 if objective == "total" else 32)
    for _ in range(15):
        V = random_convex_polygon(rng, int(rng.integers(4, 8)))
        k = int(rng.integers(2, 5))
        edges = rng.choice(len(V), size=k, replace=False).tolist()
        fingers = [{"edge": int(e), "at": float(a)} for e, a in zip(edges, rng.uniform(0.05, 0.95, k))]
        mu = float(rng.uniform(0.1, 0.8))
        w = rng.normal(size=3)
        p = make_problem("contact-forces", V, fingers=fingers, friction=mu, objective=objective,
                         load={"wrench": w.tolist()})
        r = solve_problem(p)
        c = from_fingers(p.polygon, p.center, p.spec.fingers)
        ref = linprog_reference(c.points, c.normals, [mu] * k, c.center, w, objective)
        assert r.check.agrees
        if ref.status == 2:
            assert r.status == "infeasible"
        else:
            assert r.status == "optimal" and r.objective.value == pytest.approx(ref.fun, rel=1e-5)


def test_random_grasps_with_their_own_friction_against_qhull_bisection():
    """Contacts keeping their own μ (one frictionless, for four contacts one more at a random μ)."""
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 15:
        V = random_convex_polygon(rng, int(rng.integers(5, 8)))
        k = int(rng.integers(3, 5))
        edges = rng.choice(len(V), size=k, replace=False).tolist()
        own = [0.0] + ([float(rng.uniform(0, 0.5))] if k == 4 else []) + [None] * (k - (2 if k == 4 else 1))
        fingers = [{"edge": int(e), "at": float(a), **({} if f is None else {"friction": f})}
                   for e, a, f in zip(edges, rng.uniform(0.05, 0.95, k), own)]
        p = make_problem("friction-requirement", V, fingers=fingers)
        c = from_fingers(p.polygon, p.center, p.spec.fingers)

        def closes(mu):
            mus = [mu if f is None else f for f in own]
            return qhull_closes(primitive(c.points, c.normals, mus, c.center))
        hi = 1e-3
        while not closes(hi) and hi < 1e4:
            hi *= 2
        r = solve_problem(p)
        if not closes(hi):
            assert r.status == "infeasible" and r.check.agrees
            continue
        lo = 0.0
        while hi - lo > 1e-9 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if closes(mid) else (mid, hi)
        assert r.check.agrees and r.objective.value == pytest.approx(hi, rel=1e-6, abs=1e-9)
        checked += 1
