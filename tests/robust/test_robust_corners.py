"""Placement error (docs/theory.md §5, issue 21 part 1): the two co-rotational corners give the exact worst case.

The references here share no code with ``formulations/robust``: the wrenches are rebuilt from the raw
vertices, ε is qhull's facet distance of the wrench hull (L1) or of the Minkowski sum (L∞), and the
semiclosure F is the largest ``‖y_xy‖`` over the vertices of the dual polytope ``{y : ω_i·y ≤ 1}``
(enumerated from triples) or, for flat grips and L∞, the primal LP maximised over dense force directions.
"""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from optigrip.formulations.robust import corners
from optigrip.models.errors import InputError
from optigrip.models.polygon import Polygon
from optigrip.models.result_schema import result_schema
from optigrip.pipeline import solve_problem
from tests.conftest import HEXAGON, make_problem, random_convex_polygon, regular_polygon


# --- independent references ----------------------------------------------------------------------
def ref_wrenches(V, G, lam, mu, edges, at):
    """Primitive wrenches from the raw vertices (either orientation), finger order kept."""
    V = np.asarray(V, float)
    x, y = V[:, 0], V[:, 1]
    ccw = np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0
    out = []
    for e, a in zip(edges, at):
        p0, p1 = V[e], V[(e + 1) % len(V)]
        t = (p1 - p0) / np.linalg.norm(p1 - p0)
        n = np.array([-t[1], t[0]]) * (1 if ccw else -1)
        p = p0 + a * (p1 - p0) - np.asarray(G, float)
        for d in ([n] if mu == 0 else [n + mu * t, n - mu * t]):
            out.append([d[0], d[1], lam * (p[0] * d[1] - p[1] * d[0])])
    return np.array(out)


def ref_epsilon(W, quality="l1", per=1):
    pts = np.asarray(W, float)
    if quality == "linf":
        sums = np.zeros((1, 3))
        for c in range(len(W) // per):
            opts = np.vstack([np.zeros(3), W[c * per:(c + 1) * per]])
            sums = (sums[:, None] + opts[None]).reshape(-1, 3)
        pts = sums
    try:
        hull = ConvexHull(pts)
    except QhullError:
        return 0.0
    return max(0.0, float(np.min(-hull.equations[:, -1])))


def ref_semiclosure_vertices(W, objective="total"):
    """F of a strict-closure grip: max ‖y_xy‖ over the vertices of the dual polytope, ``{y : ω_i·y ≤ 1}``
    (total) or ``{y : Σ_{i∈S} ω_i·y ≤ 1 for every subset S}`` (max: Σ max(0, ω_i·y) ≤ 1); inf without closure."""
    if ref_epsilon(W) <= 0:
        return np.inf
    rows = W if objective == "total" else np.array([W[list(S)].sum(0) for r in range(1, len(W) + 1)
                                                      for S in itertools.combinations(range(len(W)), r)])
    best = 0.0
    for tri in itertools.combinations(range(len(rows)), 3):
        A = rows[list(tri)]
        if abs(np.linalg.det(A)) < 1e-14:
            continue
        y = np.linalg.solve(A, np.ones(3))
        if np.all(rows @ y <= 1 + 1e-9):
            best = max(best, float(np.linalg.norm(y[:2])))
    return best


def ref_semiclosure_lp(W, objective="total", directions=360):
    """The primal game: max over sampled unit pushes of the cheapest balancing finger forces."""
    m, best = len(W), 0.0
    for th in np.linspace(0, 2 * np.pi, directions, endpoint=False):
        b = -np.array([np.cos(th), np.sin(th), 0.0])
        if objective == "total":
            r = linprog(np.ones(m), A_eq=W.T, b_eq=b, bounds=[(0, None)] * m, method="highs")
        else:
            r = linprog(np.r_[np.zeros(m), 1.0], A_ub=np.c_[np.eye(m), -np.ones(m)], b_ub=np.zeros(m),
                        A_eq=np.c_[W.T, np.zeros(3)], b_eq=b, bounds=[(0, None)] * (m + 1), method="highs")
        if r.status != 0:
            return np.inf
        best = max(best, float(r.fun))
    return best


def reference_extremes(score, lo, hi, rng, samples, worst=min):
    """(extreme over all 2^k corners, extreme over random interior samples) of ``score``."""
    k = len(lo)
    every = [score(np.where(np.array(bits, bool), hi, lo)) for bits in itertools.product((0, 1), repeat=k)]
    inside = [score(lo + rng.random(k) * (hi - lo)) for _ in range(samples)]
    return worst(every), worst(inside)


def check_box(V, G, lam, mu, edges, at, delta, quality, samples=150, seed=0):
    """The two-corner worst case against every corner and interior samples (reference evaluators)."""
    poly = Polygon.from_vertices(V)
    b = corners.box(poly, G, edges, at, delta, quality, mu, lam)
    w = corners.worst_case(b)
    per = 1 if mu == 0 else 2
    if quality in ("l1", "linf"):
        def score(x):
            return ref_epsilon(ref_wrenches(V, G, lam, mu, edges, x), quality, per)
        every, inside = reference_extremes(score, b.lo, b.hi, np.random.default_rng(seed), samples)
        assert w.value == pytest.approx(every, rel=1e-9, abs=1e-12)
        assert inside >= w.value - 1e-12
    else:
        def score(x):
            W = ref_wrenches(V, G, lam, 0.0, edges, x)
            return ref_semiclosure_vertices(W, quality)
        every, inside = reference_extremes(score, b.lo, b.hi, np.random.default_rng(seed), samples, worst=max)
        assert w.value == pytest.approx(every, rel=1e-6)
        assert inside <= w.value * (1 + 1e-9)
    return b, w


# --- the theorem on fixed boxes (fast) ------------------------------------------------------------
def test_four_frictionless_fingers_worst_case_is_a_co_rotational_corner():
    G = np.mean(HEXAGON, axis=0)
    b, w = check_box(HEXAGON, G, 0.5, 0.0, [0, 2, 3, 5], [0.5, 0.4, 0.6, 0.5], 0.2, "l1")
    nominal = corners.values(b, np.array([[0.5, 0.4, 0.6, 0.5]]))[0]
    assert 0 < w.value < nominal  # a real loss, not a degenerate box


def test_frictional_l1_and_linf_worst_cases_are_co_rotational_corners():
    V = [[0, 0], [4, 0], [4, 1], [0, 1]]
    G = [2.0, 0.5]
    _, w = check_box(V[::-1], G, 0.25, 0.4, [1, 3, 2], [0.3, 0.6, 0.5], 0.2, "l1")
    assert w.value > 0
    _, w = check_box(V, G, 0.25, 0.5, [0, 2], [0.5, 0.5], 0.1, "linf")
    assert w.value > 0


def test_semiclosure_worst_force_is_a_co_rotational_corner():
    V = regular_polygon(7, 1.0, 0.3)
    G = np.mean(V, axis=0)
    _, w = check_box(V, G, 1.0, 0.0, [0, 2, 4, 5], [0.3, 0.6, 0.4, 0.7], 0.02, "total", samples=60)
    assert np.isfinite(w.value)


def test_slice_formula_matches_the_primal_game_on_flat_and_strict_grips():
    V = regular_polygon(8, 1.0, 0.1)
    G = np.zeros(2)
    flat = ref_wrenches(V, G, 1.0, 0.0, [0, 2, 4, 6], [0.5] * 4)  # every finger through G (docs/theory.md §3)
    assert corners.semiclosure_value(flat, "total") == pytest.approx(np.sqrt(2), rel=1e-12)
    # the closed form of a flat grip (docs/theory.md §3): F0 = sec(largest gap between normals / 2) = sec(45°)
    strict = ref_wrenches(V, G, 1.0, 0.0, [0, 2, 4, 5], [0.2, 0.7, 0.4, 0.6])
    assert corners.semiclosure_value(strict, "total") == pytest.approx(ref_semiclosure_vertices(strict), rel=1e-9)
    assert corners.semiclosure_value(strict, "max") == pytest.approx(ref_semiclosure_vertices(strict, "max"),
                                                                      rel=1e-9)


@pytest.mark.slow
def test_dual_vertex_reference_matches_the_primal_game():
    V = regular_polygon(7, 1.0, 0.3)
    W = ref_wrenches(V, np.mean(V, axis=0), 1.0, 0.0, [0, 2, 4, 5], [0.2, 0.7, 0.4, 0.6])
    for objective in ("total", "max"):
        sampled = ref_semiclosure_lp(W, objective, 720)  # a lower bound, tight to the sampling's resolution
        assert sampled <= ref_semiclosure_vertices(W, objective) * (1 + 1e-9)
        assert ref_semiclosure_vertices(W, objective) == pytest.approx(sampled, rel=1e-4)


def test_interval_is_clipped_to_the_edge_and_its_margin():
    poly = Polygon.from_vertices([[0, 0], [4, 0], [4, 1], [0, 1]])
    assert corners.interval(poly, 0, 1.0, 0.4) == pytest.approx((0.9, 1.0))
    assert corners.interval(poly, 0, 0.5, 0.4, margin=1.8) == pytest.approx((0.45, 0.55))
    assert corners.interval(poly, 1, 0.5, 0.2) == pytest.approx((0.3, 0.7))


# --- through the pipeline -------------------------------------------------------------------------
def test_force_closure_result_reports_its_exact_worst_case_and_schema():
    jsonschema = pytest.importorskip("jsonschema")
    V = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
    p = make_problem("force-closure", V, fingers=[{"edge": e} for e in (1, 2, 4, 5)], placement_tolerance=0.1)
    r = solve_problem(p)
    rb = r.robustness
    assert r.ok and rb is not None and rb.tolerance == 0.1
    lam = 1.0 / p.polygon.radius_about(p.center)
    lo, hi = [], []
    for f in r.fingers:  # the box, rebuilt here: ±0.1 along the edge, clipped to [0, 1]
        L = np.linalg.norm(np.subtract(V[(f.edge + 1) % 6], V[f.edge]))
        lo.append(max(0.0, f.at - 0.1 / L))
        hi.append(min(1.0, f.at + 0.1 / L))
    edges = [f.edge for f in r.fingers]
    every = min(ref_epsilon(ref_wrenches(V, p.center, lam, 0.0, edges, np.where(np.array(bits, bool), hi, lo)))
                for bits in itertools.product((0, 1), repeat=4))
    assert rb.worst_case == pytest.approx(every, rel=1e-9)
    assert rb.nominal == pytest.approx(r.objective.value, rel=1e-6)
    assert rb.relative_loss == pytest.approx(1 - rb.worst_case / rb.nominal, rel=1e-9)
    assert rb.check.agrees
    doc = r.to_dict()
    jsonschema.validate(doc, result_schema())
    assert doc["robustness"]["worst_corner"]["side"] in ("low", "high")


def test_fourth_finger_moves_only_the_free_finger():
    p = make_problem("fourth-finger", [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]],
                     fingers=[{"edge": 1, "at": 0.5}, {"edge": 2, "at": 0.5}, {"edge": 4, "at": 0.5}, {"edge": 5}])
    rb = solve_problem(p).robustness
    assert rb is not None
    assert [iv.lo == iv.hi for iv in rb.intervals] == [True, True, True, False]
    assert rb.tolerance == pytest.approx(0.01 * p.polygon.radius_about(p.center))  # auto


def semiclosure_pipeline_case(edges, delta):
    V = [[0, 0], [4, 0], [0.5, 0.6]]  # the obtuse demo triangle
    p = make_problem("semiclosure", V, edges=edges, placement_tolerance=delta)
    r = solve_problem(p)
    rb = r.robustness
    assert r.ok and rb.sense == "min" and rb.check.agrees
    fe = [f.edge for f in r.fingers]
    lo = np.array([iv.lo for iv in rb.intervals])
    hi = np.array([iv.hi for iv in rb.intervals])
    every = max(ref_semiclosure_vertices(ref_wrenches(V, p.center, 1.0, 0.0, fe, np.where(np.array(b, bool), hi, lo)))
                for b in itertools.product((0, 1), repeat=4))
    assert np.isfinite(every)
    assert rb.worst_case == pytest.approx(every, rel=1e-7)
    assert rb.worst_case >= r.objective.value * (1 - 1e-9)
    return r


def test_semiclosure_result_worst_case_matches_the_dual_vertices():
    semiclosure_pipeline_case([0, 0, 1, 2], 0.05)


@pytest.mark.slow
def test_semiclosure_corner_optimum_loses_a_lot():
    r = semiclosure_pipeline_case([0, 1, 2, 2], 0.002)  # two fingers at the ends of edge 2
    assert r.robustness.worst_case > 1.1 * r.objective.value


def test_zero_tolerance_switches_it_off_and_bad_values_are_input_errors():
    V = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
    p = make_problem("force-closure", V, fingers=[{"edge": e} for e in (1, 2, 4, 5)], placement_tolerance=0)
    assert solve_problem(p).robustness is None
    with pytest.raises(InputError, match="placement_tolerance"):
        make_problem("friction-grasp", V, contacts=2, placement_tolerance=-1)
    with pytest.raises(InputError, match="placement_tolerance"):
        make_problem("fourth-finger", None, wrenches=[{"angle": 0.0, "torque": 0.2}, {"angle": 2.7, "torque": 1.0},
                                                      {"angle": 1.57, "torque": 0.4}],
                     free={"angle": 4.1, "torque_range": [-2.4, -0.2]}, placement_tolerance=0.1)


# --- randomized (slow) ----------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("quality", ["l1", "linf", "total", "max"])
def test_corner_theorem_on_random_boxes(quality):
    rng = np.random.default_rng({"l1": 1, "linf": 2, "total": 3, "max": 4}[quality])
    tested = nontrivial = 0
    while tested < 25:
        n = int(rng.integers(4, 9))
        V = random_convex_polygon(rng, n, 1.0)
        V = V if rng.random() < 0.5 else V[::-1]
        G = np.mean(V, axis=0) + rng.normal(0, 0.05, 2)
        k = 4 if quality in ("total", "max") else int(rng.integers(2, 5))
        mu = 0.0 if quality in ("total", "max") or (k == 4 and rng.random() < 0.4) else float(rng.uniform(0.2, 0.8))
        edges = np.sort(rng.choice(n, k, replace=False)) if k <= n else rng.integers(0, n, k)
        at = rng.uniform(0.1, 0.9, k)
        W = ref_wrenches(V, G, 1.0, mu, edges, at)
        if ref_epsilon(W) <= 0:
            continue
        delta = float(rng.uniform(0.02, 0.3) if quality in ("l1", "linf") else rng.uniform(0.002, 0.05))
        _, w = check_box(V, G, 1.0, mu, edges, at, delta, quality, samples=20 if quality == "max" else 100,
                         seed=tested)
        tested += 1
        nontrivial += bool(np.isfinite(w.value) and w.value > 0)
    assert nontrivial >= 5


def test_robustness_is_the_same_for_the_same_physical_part():
    V = np.array([[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]], float)
    base = solve_problem(make_problem("force-closure", V, fingers=[{"edge": e} for e in (1, 2, 4, 5)]))
    c, s = np.cos(0.7), np.sin(0.7)
    moved = (V[::-1] @ np.array([[c, s], [-s, c]])) * 1000.0 + [5e3, -2e3]  # reversed, rotated, scaled, shifted
    n = len(V)
    edges = [(n - 2 - e) % n for e in (1, 2, 4, 5)]  # edge i of V is edge n-2-i of the reversed ring
    other = solve_problem(make_problem("force-closure", moved, fingers=[{"edge": e} for e in edges]))
    a, b = base.robustness, other.robustness
    assert b.tolerance == pytest.approx(1000 * a.tolerance, rel=1e-9)  # auto = 0.01 ρ
    assert b.worst_case == pytest.approx(a.worst_case, rel=1e-6)
    assert b.relative_loss == pytest.approx(a.relative_loss, rel=1e-4, abs=1e-9)
    assert {a.worst_corner, b.worst_corner} == {"low", "high"} or a.worst_case == pytest.approx(a.other_corner)
