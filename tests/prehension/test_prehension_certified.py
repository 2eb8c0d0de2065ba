"""The prehension search certified as a search (issues 8 and 9): pruned = exhaustive on random convex,
regular, elongated 3:1 and concave polygons (two and three reflex vertices), bounds never above a
sampled achievable force, no-grip proofs never contradicted by sampling, and the orientation
reproducers of issue 8 (T-shape reversed, rotated L/T shapes)."""
from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest

from optigrip.formulations.edges import EdgeArrays
from optigrip.formulations.prehension import analytic, bounds
from optigrip.formulations.prehension.geometry import all_features, frame_for
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import L_PLATE, make_problem, random_convex_polygon, regular_polygon
from tests.prehension.test_prehension import _cross2

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")

T_SHAPE = [[0.752497, 0.0], [3.264152, 0.0], [3.264152, 1.321387], [3.700115, 1.321387],
           [3.700115, 2.943462], [0.0, 2.943462], [0.0, 1.321387], [0.752497, 1.321387]]


def concave(n: int, reflex: int, seed: int = 0):
    """A star-shaped n-gon with ``reflex`` non-adjacent vertices pulled in to 0.55 of the radius."""
    rng = np.random.default_rng(seed)
    V = regular_polygon(n, phase=rng.uniform(0, 1)) * rng.uniform(0.9, 1.1, (n, 1))
    for k in range(reflex):
        V[(2 * k * n) // (2 * reflex) + 1] *= 0.55
    return V


def elongated(n: int, seed: int = 0):
    return random_convex_polygon(np.random.default_rng(seed), n) * np.array([3.0, 1.0])


def _both(V, objective, **kw):
    pb = make_problem("prehension", V, objective=objective, **kw)
    pruned = solve_problem(pb, Settings(top=1, progress=False))
    full = solve_problem(pb, Settings(top=1, progress=False, exhaustive=True))
    return pruned, full


def _assert_same(pruned, full):
    assert pruned.check.agrees and full.check.agrees, (pruned.check, full.check)
    assert pruned.search is not None and full.search.exhaustive and not pruned.search.exhaustive
    assert pruned.search.failed == 0 and full.search.failed == 0
    assert pruned.objective.value == pytest.approx(full.objective.value, rel=1e-7)
    assert pruned.search.solved <= full.search.solved
    s = pruned.search
    assert s.candidates == full.search.candidates
    assert pruned.check.details["search"]["candidates"] == s.candidates


CASES = [("regular", regular_polygon(9)), ("random", random_convex_polygon(np.random.default_rng(3), 8)),
         ("elongated", elongated(8, 1)), ("concave2", concave(8, 2)), ("concave3", concave(9, 3, 1)),
         ("L", L_PLATE)]


@pytest.mark.parametrize("objective", ["total", "max"])
@pytest.mark.parametrize("name,V", CASES, ids=[c[0] for c in CASES])
def test_pruned_equals_exhaustive(name, V, objective):
    _assert_same(*_both(V, objective))


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["total", "max"])
@pytest.mark.parametrize("n", [10, 13, 16])
@pytest.mark.parametrize("kind", ["regular", "random", "elongated", "concave2", "concave3"])
def test_pruned_equals_exhaustive_up_to_16(kind, n, objective):
    V = {"regular": lambda: regular_polygon(n), "random": lambda: random_convex_polygon(np.random.default_rng(n), n),
         "elongated": lambda: elongated(n, n), "concave2": lambda: concave(n, 2, n),
         "concave3": lambda: concave(n, 3, n)}[kind]()
    _assert_same(*_both(V, objective))


# --- bounds against dense sampling (an independent evaluator written here) --------------------------
def _sampled(feats, H):
    """(Q, max sigma) at world points H for features given as (kind, a, u, v) in world coordinates, G = 0."""
    P, D, ok = [], [], np.ones(len(H), bool)
    for kind, a, u, v in feats:
        if kind == "E":
            t = (H - a) @ u / (u @ u)
            ok &= (t >= 0) & (t <= 1)
            P.append(a + t[:, None] * u)
            D.append(np.broadcast_to(v, H.shape))
        else:
            r = H - a
            det = u[0] * v[1] - u[1] * v[0]
            x = (r[:, 0] * v[1] - r[:, 1] * v[0]) / det
            y = (u[0] * r[:, 1] - u[1] * r[:, 0]) / det
            ok &= x * y >= 0
            d = r * np.sign(x + y)[:, None]
            D.append(d / np.linalg.norm(d, axis=1, keepdims=True))
            P.append(np.broadcast_to(a, H.shape))
    P, D = np.stack(P, 1), np.stack(D, 1)
    c = np.stack([_cross2(D[:, (i + 1) % 3], D[:, (i + 2) % 3]) for i in range(3)], 1)
    ok &= (c > 1e-12).all(1) | (c < -1e-12).all(1)
    sig = np.abs(c) / np.abs(c).sum(1, keepdims=True)
    sub = np.stack([_cross2(P[:, (i + 1) % 3], P[:, (i + 2) % 3]) for i in range(3)], 1)
    with np.errstate(all="ignore"):
        lam = sub / sub.sum(1, keepdims=True)
        q = np.where(ok, np.min(sig / np.abs(lam), axis=1), 0.0)
    return np.nan_to_num(q, posinf=0.0), sig.max(1)


def sampling_setup(V, grid: int):
    """The search's features of ``V`` and, beside them, the same features in world coordinates for
    :func:`_sampled` (G at the origin), with a ``grid`` × ``grid`` lattice of H over twice the diameter."""
    pb = make_problem("prehension", V)
    poly, G = pb.polygon, np.asarray(pb.center)
    edges, verts = all_features(poly, frame_for(poly, G))
    world = {("E", i): ("E", poly.edge_start(i) - G, poly.edge_vector(i), np.asarray(poly.inward_normal(i)))
             for i in range(poly.n)}
    world.update({("V", j): ("V", poly.vertex(j) - G, *map(np.asarray, poly.vertex_normal_cone(j)))
                  for j in poly.reflex_vertices})
    R = 2.0 * poly.diameter
    xs = np.linspace(-R, R, grid)
    return edges, verts, world, np.c_[np.repeat(xs, len(xs)), np.tile(xs, len(xs))]


@pytest.mark.parametrize("V,objective", [
    (concave(8, 2), "total"), pytest.param(concave(8, 2), "max", marks=pytest.mark.slow),
    (concave(7, 3, 2), "max"), (elongated(7), "max"), pytest.param(L_PLATE, "total", marks=pytest.mark.slow)])
def test_bounds_never_above_sampled_forces(V, objective):
    edges, verts, world, H = sampling_setup(V, 121)
    et = bounds.edge_triples(EdgeArrays.of(edges), bounds.index_triples(len(edges)))
    lb_e = et.lower_bound(objective)
    checked = 0
    for trip in combinations(list(edges) + list(verts), 3):
        q, smax = _sampled([world[(f.kind, f.index)] for f in trip], H)
        if all(f.kind == "E" for f in trip):
            m = int(np.flatnonzero((et.idx == [edges.index(f) for f in trip]).all(axis=1))[0])
            lb = lb_e[m]
        elif bounds.halfplane_proof(trip) or bounds.region_proof(trip, analytic.halfplanes):
            assert not (q > 0).any(), f"proof of no grip contradicted for {[f.label for f in trip]}"
            continue
        else:
            lb = bounds.vertex_lower_bound(trip, objective)
        good = q > 0
        if not good.any():
            assert lb > 0
            continue
        value = (1 / q[good]) if objective == "total" else smax[good] / q[good]
        assert lb <= value.min() * (1 + 1e-9), [f.label for f in trip]
        checked += 1
    assert checked > 0


def test_shares_by_solve_agree_with_the_closed_form():
    pb = make_problem("prehension", random_convex_polygon(np.random.default_rng(5), 9))
    edges, _ = all_features(pb.polygon, frame_for(pb.polygon, pb.center))
    et = bounds.edge_triples(EdgeArrays.of(edges), bounds.index_triples(len(edges)))
    other = bounds.shares_by_solve(EdgeArrays.of(edges).n[et.idx])
    assert np.array_equal(np.isfinite(other).all(1), et.spans)
    assert np.allclose(other[et.spans], et.sigma[et.spans], atol=1e-12)


# --- issue 8 item 1 ------------------------------------------------------------------------------------
def test_t_shape_reversed_gives_the_same_certified_optimum():
    kw = {"friction": 0.3829, "weight": 3.2624, "objective": "max"}
    a = solve_problem(make_problem("prehension", T_SHAPE, **kw), Settings(top=1, progress=False))
    b = solve_problem(make_problem("prehension", T_SHAPE[::-1], **kw), Settings(top=1, progress=False))
    fixed = solve_problem(make_problem("prehension", T_SHAPE[::-1], **kw,
                                       contacts=[{"edge": 2}, {"vertex": 5}, {"vertex": 0}]))
    assert a.check.agrees and b.check.agrees and fixed.check.agrees
    assert a.objective.value == pytest.approx(3.56754694, rel=1e-7)
    assert b.objective.value == pytest.approx(a.objective.value, rel=1e-7)
    assert fixed.objective.value == pytest.approx(a.objective.value, rel=1e-7)


@pytest.mark.parametrize("theta", [0.3, pytest.param(0.5, marks=pytest.mark.slow),
                                   pytest.param(0.7, marks=pytest.mark.slow), 1.0])
def test_rotated_t_and_l_reach_the_bound(theta):
    R = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    for V in (L_PLATE, T_SHAPE):
        res = solve_problem(make_problem("prehension", np.asarray(V) @ R.T, weight=2.0),
                            Settings(top=1, progress=False))
        assert res.check.agrees and res.search.failed == 0
        assert res.objective.value == pytest.approx(2.0, rel=1e-7)      # W/mu, the certificate


# --- degenerate centres of mass (issue 8 item 6) --------------------------------------------------------
def test_g_on_a_vertex_is_refused_with_the_infimum(tmp_path):
    import subprocess
    import sys

    from tests.conftest import ROOT
    f = tmp_path / "corner.yaml"
    f.write_text("problem: prehension\nobject: {vertices: [[0,0],[2,0],[1,1.7]], center_of_mass: [0,0]}\n")
    out = subprocess.run([sys.executable, str(ROOT / "solve.py"), "solve", str(f)], capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr + out.stdout
    msg = out.stdout + out.stderr
    assert "corner.yaml" in msg and "object.center_of_mass" in msg and "vertex 0" in msg
    # the infimum reported in issue 8 (found there by an independent sampling campaign) is about 1.4965
    assert "1.4965" in msg


@pytest.mark.parametrize("vertices,center", [
    ([[0, 0], [3, 0], [3.6, 1.5], [2.2, 2.6], [0.4, 2.2]], [1.5, 0.0]),        # G on an edge
    (L_PLATE, [2.5, 1.8]),                                                    # inside the hull, outside the L
])
def test_g_on_an_edge_or_outside_a_concave_part_matches_brute_force(vertices, center):
    from tests.prehension.test_prehension_search import brute_force
    pb = make_problem("prehension", vertices, object={"center_of_mass": center})
    res = solve_problem(pb, Settings(top=1, progress=False))
    best = 1.0 / max(brute_force(pb, n=121, zoom=5).values())
    assert res.status == "optimal" and res.check.agrees and res.search.failed == 0
    assert res.objective.value <= best * (1 + 1e-7)
    assert res.objective.value >= best * (1 - 0.02)


def test_search_counts_add_up():
    res = solve_problem(make_problem("prehension", L_PLATE), Settings(top=1, progress=False))
    s = res.search
    assert s.solved + s.pruned_by_bound + s.failed == s.candidates
