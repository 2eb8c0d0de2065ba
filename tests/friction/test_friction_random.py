"""Randomised cross-checks of the frictional ε against routes that share no code with it.

- Nguyen's theorem, implemented here with angles, against the sign of qhull's ε (scipy) and of the
  family's vectorised ε, on random two-contact grips.
- An LP-based ε implemented here (ray shooting with scipy's HiGHS: ρ(u) = max r with r·u in the hull;
  ρ ≥ ε for every u and = ε along the nearest facet's normal, a triple's normal) against qhull, on random
  grips of two and three contacts, with the family's ε beside both.
- Invariance of the searched optimum under rotation, translation, mirroring, vertex reversal, scaling.
The default run keeps small samples; the ``slow`` variants run the ≥ 500 grips of issue 12.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from optigrip.formulations.friction.geometry import epsilon_batch
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem


def random_convex_polygon(rng, n):
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(0.6, 1.4, n)
    pts = np.c_[r * np.cos(ang), r * np.sin(ang)]
    return pts[ConvexHull(pts).vertices]


def grip_wrenches(v, edges, ats, mu, lam, g):
    """Primitive wrenches written out from the definitions (issue 12), independent of the family."""
    ccw = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]) > 0
    out, pts, cones = [], [], []
    for e, a in zip(edges, ats):
        s, t = v[e], v[(e + 1) % len(v)]
        tt = (t - s) / np.linalg.norm(t - s)
        n = np.array([-tt[1], tt[0]]) * (1 if ccw else -1)
        p = s + a * (t - s)
        pts.append(p)
        cones.append((n, tt))
        for sg in (1, -1):
            d = n + sg * mu * tt
            r = p - g
            out.append([d[0], d[1], lam * (r[0] * d[1] - r[1] * d[0])])
    return np.array(out), np.array(pts), cones


def qhull_eps(W):
    return float(np.min(-ConvexHull(W).equations[:, -1]))


def nguyen(pts, cones, mu):
    """Closure iff the line between the contacts is inside both cones: angle to each normal < atan μ."""
    half = np.arctan(mu)
    ok = True
    for i, j in ((0, 1), (1, 0)):
        v = pts[j] - pts[i]
        n, _ = cones[i]
        ang = np.arccos(np.clip(np.dot(v, n) / np.linalg.norm(v), -1, 1))
        ok &= ang < half
    return bool(ok)


def lp_eps(W):
    """Ray-shooting LP ε, or None when the origin is not interior (LP: max s with Σβω = 0, β ≥ s, Σβ = 1)."""
    m = len(W)
    # variables beta (m), s: maximise s
    A_eq = np.vstack([np.c_[W.T, np.zeros(3)], np.r_[np.ones(m), 0.0]])
    res = linprog(np.r_[np.zeros(m), -1.0], A_ub=np.c_[-np.eye(m), np.ones(m)], b_ub=np.zeros(m), A_eq=A_eq,
                  b_eq=np.r_[np.zeros(3), 1.0], bounds=[(0, None)] * m + [(None, None)], method="highs")
    if res.status != 0 or -res.fun <= 1e-9:
        return None
    best = np.inf
    for i, j, k in combinations(range(m), 3):
        n = np.cross(W[j] - W[i], W[k] - W[i])
        if np.linalg.norm(n) < 1e-12:
            continue
        for u in (n / np.linalg.norm(n), -n / np.linalg.norm(n)):
            # maximise r s.t. r u = W^T beta, sum beta = 1, beta >= 0
            A_eq = np.vstack([np.c_[W.T, -u], np.r_[np.ones(m), 0.0]])
            res = linprog(np.r_[np.zeros(m), -1.0], A_eq=A_eq, b_eq=np.r_[np.zeros(3), 1.0],
                          bounds=[(0, None)] * m + [(0, None)], method="highs")
            if res.status == 0:
                best = min(best, -res.fun)
    return best


def _random_grip(rng, k):
    v = random_convex_polygon(rng, int(rng.integers(4, 9)))
    edges = rng.choice(len(v), k, replace=k > len(v))
    ats = rng.random(k)
    mu = rng.uniform(0.05, 1.2)
    g = v.mean(0) + rng.normal(0, 0.05, 2)
    lam = 1 / np.max(np.linalg.norm(v - g, axis=1))
    return v, edges, ats, mu, lam, g


def _nguyen_cases(n, seed):
    rng = np.random.default_rng(seed)
    agree, closures = 0, 0
    for _ in range(n):
        v, edges, ats, mu, lam, g = _random_grip(rng, 2)
        while edges[0] == edges[1]:
            edges = rng.choice(len(v), 2, replace=False)
        W, pts, cones = grip_wrenches(v, edges, ats, mu, lam, g)
        q = qhull_eps(W)
        mine = float(epsilon_batch(W[None], "l1", 2)[0])
        assert mine == pytest.approx(q, abs=1e-9) if q > 0 else mine <= 1e-9
        if abs(q) < 1e-9:
            continue  # on the boundary of the closure set: the strict statements cannot differ
        assert nguyen(pts, cones, mu) == (q > 0)
        agree += 1
        closures += q > 0
    return agree, closures


def test_nguyen_theorem_small():
    agree, closures = _nguyen_cases(120, 1)
    assert agree >= 100 and closures >= 10


@pytest.mark.slow
def test_nguyen_theorem_500():
    agree, closures = _nguyen_cases(600, 2)
    assert agree >= 500 and closures >= 50


def _lp_cases(n, k, seed):
    rng = np.random.default_rng(seed)
    inside = 0
    for it in range(n):
        for _ in range(300 if it % 4 else 1):  # three grips in four are drawn until they close
            v, edges, ats, mu, lam, g = _random_grip(rng, k)
            W, _, _ = grip_wrenches(v, edges, ats, mu, lam, g)
            q = qhull_eps(W)
            if q > 0:
                break
        lp = lp_eps(W)
        mine = float(epsilon_batch(W[None], "l1", 2)[0])
        assert mine == pytest.approx(q, abs=1e-9) if q > 0 else mine <= 1e-9
        if lp is None:
            assert q <= 1e-7
            continue
        inside += 1
        assert lp == pytest.approx(q, rel=1e-6, abs=1e-9)
    return inside


def test_lp_epsilon_matches_qhull_small():
    assert _lp_cases(8, 2, 5) >= 5
    assert _lp_cases(8, 3, 6) >= 5


@pytest.mark.slow
@pytest.mark.parametrize("k", [2, 3])
def test_lp_epsilon_matches_qhull_500(k):
    assert _lp_cases(500, k, 10 + k) >= 300


def test_linf_matches_qhull_of_minkowski_sum():
    """L∞: qhull over all 3^k sums of one point of each {0, ω+, ω−}, built here."""
    rng = np.random.default_rng(8)
    for _ in range(40):
        k = int(rng.integers(2, 4))
        v, edges, ats, mu, lam, g = _random_grip(rng, k)
        W, _, _ = grip_wrenches(v, edges, ats, mu, lam, g)
        pts = np.zeros((1, 3))
        for c in range(k):
            opts = np.vstack([np.zeros(3), W[2 * c:2 * c + 2]])
            pts = (pts[:, None] + opts[None]).reshape(-1, 3)
        try:
            q = qhull_eps(pts)
        except Exception:
            q = 0.0
        assert float(epsilon_batch(W[None], "linf", 2)[0]) == pytest.approx(q, abs=1e-9)


PENTAGON = np.array([[0.0, 0.0], [3.0, 0.0], [3.6, 1.8], [1.4, 3.1], [-0.6, 1.6]])


def _transforms():
    th = 0.7
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return {"rotation": lambda p: p @ R.T, "translation": lambda p: p + [5.0, -2.0],
            "mirror": lambda p: p * [-1.0, 1.0], "reversal": lambda p: p[::-1],
            "scaling": lambda p: 37.0 * p}


@pytest.mark.parametrize("name", list(_transforms()))
def test_invariance_two_contacts(name):
    base = solve_problem(make_problem("friction-grasp", PENTAGON, contacts=2, friction=0.4))
    moved = solve_problem(make_problem("friction-grasp", _transforms()[name](PENTAGON), contacts=2, friction=0.4))
    assert base.check.agrees and moved.check.agrees
    assert moved.objective.value == pytest.approx(base.objective.value, rel=2e-6)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(_transforms()))
def test_invariance_three_contacts(name):
    """Values and brackets are invariant, and both brackets close (gap ≤ 1e-6, ``check.agrees``)."""
    base = solve_problem(make_problem("friction-grasp", PENTAGON, contacts=3, friction=0.4))
    moved = solve_problem(make_problem("friction-grasp", _transforms()[name](PENTAGON), contacts=3, friction=0.4))
    assert base.check.agrees and moved.check.agrees
    assert base.check.details["gap"] <= 1e-6 and moved.check.details["gap"] <= 1e-6
    assert moved.objective.value == pytest.approx(base.objective.value, rel=2e-6)
    for r in (base, moved):
        assert r.check.lower <= r.check.upper
    assert moved.check.upper >= base.objective.value * (1 - 1e-9)
    assert base.check.upper >= moved.objective.value * (1 - 1e-9)


def sampled_best(v, mu, lam, g, score, rng, draws: int = 1500) -> float:
    """The best ``score(W)`` over ``draws`` random three-contact grips (edges drawn with replacement, two
    distinct at least; fractions uniform)."""
    best = -np.inf
    for _ in range(draws):
        edges = rng.integers(0, len(v), 3)
        if len(set(edges.tolist())) < 2:
            continue
        best = max(best, score(grip_wrenches(v, edges, rng.random(3), mu, lam, g)[0]))
    return best


def test_hexagon_demo_not_beaten_by_sampling():
    """Dense random sampling of every edge triple (qhull) stays below the demo's expected value."""
    R = 50.0
    v = np.array([[R * np.cos(a), R * np.sin(a)] for a in np.arange(6) * np.pi / 3])
    g = np.zeros(2)
    best = sampled_best(v, 0.5, 1 / R, g, qhull_eps, np.random.default_rng(4))
    assert 0.4 < best <= 0.458769239 * (1 + 1e-9)
