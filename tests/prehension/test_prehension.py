"""Three-finger prehension with fixed features: paper 000's closed forms, the NLP against the analytic
enumeration on random triangles, anti-parallel pairs, reflex vertices, input errors, bundled demos."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from optigrip.formulations import backend
from optigrip.formulations.prehension import analytic, sampling
from optigrip.formulations.prehension.geometry import all_features, frame_for
from optigrip.formulations.prehension.grips import Candidate
from optigrip.formulations.prehension.options import nlp_options
from optigrip.formulations.prehension.search import Ctx, solve_candidate
from optigrip.models.errors import InputError
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import L_PLATE, PROBLEMS_DIR, ROOT, make_problem

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def _cross2(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def isosceles(alpha: float):
    """Base [-1, 1] on the x axis, apex on the y axis; alpha is the HALF apex angle."""
    return [[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0 / np.tan(alpha)]]


@pytest.mark.parametrize("alpha_deg", [10, 20, 30, 40, 55, 70])
@pytest.mark.parametrize("g_frac", [1 / 3, 0.45])
def test_paper_isosceles_side_contacts_at_1_plus_sin_alpha_g(alpha_deg, g_frac):
    alpha = np.radians(alpha_deg)
    V = isosceles(alpha)
    g = g_frac * V[2][1]
    res = solve_problem(make_problem("prehension", V, friction=0.4, weight=3.0,
                                     contacts=[{"edge": 0}, {"edge": 1}, {"edge": 2}],
                                     object={"center_of_mass": [0.0, g]}))
    assert res.status == "optimal" and res.check.agrees
    assert res.objective.value == pytest.approx(3.0 / 0.4, rel=1e-7)      # W / mu (paper: sum of forces 1/mu)
    base, right, left = res.fingers
    assert base.point[0] == pytest.approx(0.0, abs=1e-7)                   # middle of the base
    assert right.point[1] == pytest.approx((1 + np.sin(alpha)) * g, rel=1e-6)
    assert left.point[1] == pytest.approx((1 + np.sin(alpha)) * g, rel=1e-6)
    assert sum(f.force for f in res.fingers) == pytest.approx(res.objective.value, rel=1e-9)
    assert all(f.extras.friction_share == pytest.approx(1.0, abs=1e-6) for f in res.fingers)
    assert sum(f.extras.vertical_load for f in res.fingers) == pytest.approx(3.0, rel=1e-9)


def _random_triangle_cases(rng, count):
    """(vertices, G): half with G at the centroid, half far from it (one barycentric weight small)."""
    out = []
    while len(out) < count:
        V = rng.uniform(-1, 1, (3, 2))
        if abs(_cross2(V[1] - V[0], V[2] - V[0])) < 0.2:
            continue
        if len(out) % 2 == 0:
            w = np.full(3, 1 / 3)
        else:  # one barycentric weight in [0.04, 0.12]: G near an edge, optima often on the boundary
            j = rng.integers(3)
            w = rng.dirichlet([1, 1, 1])
            w[j] = 0.0
            w = w / w.sum()
            small = rng.uniform(0.04, 0.12)
            w = (1 - small) * w
            w[j] = small
        out.append((V, w @ V))
    return out


def test_random_triangles_nlp_matches_enumeration_with_one_compiled_solver():
    rng = np.random.default_rng(7)
    ctx = Ctx("total", 1.0, 1.0, "ipopt", nlp_options("ipopt", {}))
    cases = _random_triangle_cases(rng, 200)
    methods = []
    builds0 = None
    for k, (V, G) in enumerate(cases):
        poly = make_problem("prehension", V).polygon
        edges, _ = all_features(poly, frame_for(poly, G))
        solved = solve_candidate(Candidate("triple", tuple(edges)), ctx)
        if builds0 is None:
            builds0 = backend.CACHE.builds
        ref = analytic.edge_triple(edges)
        methods.append(ref.method)
        assert solved.grip is not None, k
        assert solved.check.agrees, (k, solved.check)
        assert 1.0 / solved.grip.Q == pytest.approx(1.0 / ref.Q, rel=1e-5), k
    assert backend.CACHE.builds == builds0          # 200 instances, no rebuild after the first
    boundary = methods.count("closed-form+boundary-enumeration")
    assert boundary >= 60 and methods.count("closed-form") >= 30  # both cases exercised


def test_enumeration_agrees_with_independent_dense_sampling():
    """The boundary enumeration (docs/theory.md §2's claim that the optimum leaves H* for the region's boundary)
    against dense sampling + refinement, which assumes nothing about where the optimum is."""
    rng = np.random.default_rng(11)
    for V, G in _random_triangle_cases(rng, 24):
        poly = make_problem("prehension", V).polygon
        edges, _ = all_features(poly, frame_for(poly, G))
        ref = analytic.edge_triple(edges)
        dense = sampling.dense_sampling(edges)
        assert dense.Q <= ref.Q * (1 + 1e-7)            # sampling never beats the enumeration
        assert dense.Q == pytest.approx(ref.Q, rel=1e-5)


@pytest.mark.parametrize("gx,gy", [(2.0, 0.8), (1.7, 1.3), (2.4, 0.5)])
@pytest.mark.parametrize("one", ["top", "bottom"])
def test_antiparallel_closed_form_against_nlp(gx, gy, one):
    V = [[0, 0], [5, 0], [4, 2], [1, 2]]     # edge 0 bottom (y = 0), edge 2 top (y = 2)
    a_top, b_bottom = 2 - gy, gy
    contacts = [{"edge": 2}, {"edge": 0}, {"edge": 0}] if one == "top" else [{"edge": 0}, {"edge": 2}, {"edge": 2}]
    res = solve_problem(make_problem("prehension", V, friction=0.7, weight=1.3, contacts=contacts,
                                     object={"center_of_mass": [gx, gy]}))
    a, b = (a_top, b_bottom) if one == "top" else (b_bottom, a_top)   # a: G from the one-finger edge
    expected = 2 * max(a, b) / (a + b) * 1.3 / 0.7
    # attained when G projects inside both edges (a >= b needs finger 1 at G's projection)
    assert res.status == "optimal" and res.check.agrees
    assert res.objective.value == pytest.approx(expected, rel=1e-6)
    assert res.check.method == "antiparallel-closed-form"
    single = res.fingers[0]
    if a > b:
        assert single.point[0] == pytest.approx(gx, abs=1e-5)
    xs = sorted(f.point[0] for f in res.fingers[1:])
    assert xs[0] <= single.point[0] <= xs[1]                            # lever rule ordering


def _brute_pair(one, two, n1=401, n2=201):
    """Independent brute force: grid over the three fractions, barycentric by least squares."""
    x1 = np.linspace(one.lo, one.hi, n1)
    x2 = np.linspace(two.lo, two.hi, n2)
    P1 = one.a + x1[:, None] * one.e
    Pb = two.a + x2[:, None] * two.e
    u = two.e / np.linalg.norm(two.e)
    best = 0.0
    for p1 in P1:
        s1 = p1 @ u
        sb = Pb @ u
        lo, hi = Pb[sb <= s1], Pb[sb >= s1]
        if not len(lo) or not len(hi):
            continue
        p2 = np.repeat(lo, len(hi), axis=0)
        p3 = np.tile(hi, (len(lo), 1))
        s2, s3 = p2 @ u, p3 @ u
        S = np.c_[s3 - s2, s3 - s1, s1 - s2]
        ok = S[:, 0] > 1e-12
        sig = S[ok] / (2 * S[ok, :1])
        M = np.stack([np.c_[np.full(ok.sum(), p1[0]), p2[ok, 0], p3[ok, 0]],
                      np.c_[np.full(ok.sum(), p1[1]), p2[ok, 1], p3[ok, 1]], np.ones((ok.sum(), 3))], axis=1)
        lam = np.linalg.solve(M, np.broadcast_to([0.0, 0.0, 1.0], (ok.sum(), 3))[..., None])[..., 0]
        with np.errstate(divide="ignore"):
            q = np.min(sig / np.abs(lam), axis=1)
        best = max(best, float(q.max(initial=0.0)))
    return best


# G inside the hull (the input rule); one case by default, the others in the slow tier
@pytest.mark.parametrize("G", [(4.6, 0.5), *(pytest.param(g, marks=pytest.mark.slow)
                                             for g in [(0.8, 1.5), (2.5, 0.15), (4.45, 1.0)])])
def test_antiparallel_boundary_case_against_brute_force_and_nlp(G):
    V = [[0, 0], [5, 0], [4, 2], [1, 2]]
    for contacts in ([{"edge": 2}, {"edge": 0}, {"edge": 0}], [{"edge": 0}, {"edge": 2}, {"edge": 2}]):
        pb = make_problem("prehension", V, contacts=contacts, object={"center_of_mass": list(G)})
        edges, _ = all_features(pb.polygon, frame_for(pb.polygon, pb.center))
        one, two = edges[contacts[0]["edge"]], edges[contacts[1]["edge"]]
        ref = analytic.antiparallel(one, two)
        brute = _brute_pair(one, two)
        assert brute <= ref.Q * (1 + 1e-9)
        assert brute == pytest.approx(ref.Q, rel=1e-2)
        res = solve_problem(pb)
        assert res.status == "optimal" and res.check.agrees, res.check
        assert res.objective.value == pytest.approx(1 / ref.Q, rel=1e-5)
        assert res.objective.value >= 2 * max(ref.details["a"], ref.details["b"]) / (
            ref.details["a"] + ref.details["b"]) * (1 - 1e-9)


def test_l_plate_best_grip_uses_reflex_vertex_on_far_side():
    res = solve_problem(make_problem("prehension", L_PLATE, friction=0.5, weight=1.0), Settings(top=5))
    assert res.status == "optimal" and res.check.agrees
    vertex_fingers = [f for f in res.fingers if f.vertex is not None]
    assert [f.vertex for f in vertex_fingers] == [3]
    assert res.objective.value == pytest.approx(1.0 / 0.5, rel=1e-6)     # the bound W/mu: a certificate
    assert res.check.method == "bound-W/mu"
    assert vertex_fingers[0].extras.side == "behind" and res.extras.grip.far_side_used is True
    # no edges-only grip of the L-plate reaches the bound (its runners-up are anti-parallel pairs)
    others = [r for r in res.extras.ranking[1:] if "vertex" not in r.contacts]
    assert others and all(r.total_force > 2.0 * 1.05 for r in others)
    # the reported forces balance in the plane and carry the weight
    F = sum(f.force * np.array(f.direction) for f in res.fingers)
    assert np.allclose(F, 0, atol=1e-6)
    assert sum(f.extras.vertical_load for f in res.fingers) == pytest.approx(1.0)


NOTCH = [[0, 0], [4, 0], [4, 3], [2, 1.5], [0, 3]]   # a V-notch at the top: vertex 3 is reflex


@pytest.mark.parametrize("objective", ["total", "max"])
@pytest.mark.parametrize("edges", [(0, 1), (0, 4)])
def test_reflex_vertex_triple_nlp_against_dense_sampling(objective, edges):
    contacts = [{"edge": edges[0]}, {"vertex": 3}, {"edge": edges[1]}]
    res = solve_problem(make_problem("prehension", NOTCH, contacts=contacts, objective=objective))
    assert res.status == "optimal" and res.check.agrees
    assert res.check.method == "dense-sampling"          # below the bound: the sampling check is active
    assert res.objective.value == pytest.approx(res.check.value, rel=1e-6)
    assert res.objective.value > 1.0 * (1 + 1e-3) if objective == "total" else True
    vertex = res.fingers[1]                              # the user's finger order is kept
    assert vertex.vertex == 3 and vertex.edge is None and vertex.at is None
    assert vertex.point == pytest.approx((2.0, 1.5))
    assert vertex.extras.side in ("ahead", "behind")
    assert res.extras.grip.far_side_used == (vertex.extras.side == "behind")
    # the vertex force lies in the vertex's normal cone and its line of action passes through H
    poly = make_problem("prehension", NOTCH).polygon
    na, nb = poly.vertex_normal_cone(3)
    c = np.linalg.solve(np.column_stack([na, nb]), vertex.direction)
    assert (c >= -1e-9).all()
    r = np.array(res.extras.H) - np.array(vertex.point)
    assert abs(_cross2(r, vertex.direction)) <= 1e-6 * np.linalg.norm(r)


def test_objectives_total_and_max_on_an_edge_triangle():
    V = [[0, 0], [3, 0], [1, 2]]
    tot = solve_problem(make_problem("prehension", V, friction=0.8, weight=2.0))
    mx = solve_problem(make_problem("prehension", V, friction=0.8, weight=2.0, objective="max"))
    assert tot.objective.name == "total_force" and mx.objective.name == "max_force"
    assert tot.objective.value == pytest.approx(2.0 / 0.8)
    # for three edges sigma is constant: same H, largest force = W/mu * max sigma (sigma_i ~ sin of angles)
    angles = [make_problem("prehension", V).polygon.interior_angle(j) for j in range(3)]
    sig = np.sin(angles) / np.sin(angles).sum()
    assert mx.objective.value == pytest.approx(2.0 / 0.8 * sig.max(), rel=1e-6)
    assert mx.extras.H == pytest.approx(tot.extras.H, abs=1e-6)


@pytest.mark.parametrize("contacts,key,fragment", [
    ([{"edge": 0}, {"edge": 1}], "contacts", "exactly 3"),
    ([{"edge": 0, "vertex": 3}, {"edge": 1}, {"edge": 2}], "contacts[0]", "exactly one of"),
    ([{"edge": 9}, {"edge": 1}, {"edge": 2}], "contacts[0].edge", "out of range"),
    ([{"vertex": 1}, {"edge": 1}, {"edge": 2}], "contacts[0].vertex", "not reflex"),
    ([{"vertex": 3}, {"vertex": 3}, {"edge": 2}], "contacts", "same vertex"),
    ([{"edge": 0}, {"edge": 0}, {"edge": 0}], "contacts", "one edge"),
    ([{"edge": 0}, {"edge": 0}, {"edge": 1}], "contacts", "anti-parallel"),
])
def test_bad_contacts_are_input_errors(contacts, key, fragment):
    with pytest.raises(InputError) as err:
        make_problem("prehension", L_PLATE, contacts=contacts)
    assert err.value.key == key and fragment in err.value.message


def test_margin_leaving_no_room_is_an_input_error():
    with pytest.raises(InputError) as err:
        make_problem("prehension", L_PLATE, contacts=[{"edge": 1}, {"edge": 4}, {"vertex": 3}], margin=0.7)
    assert "margin" in err.value.message and err.value.key == "contacts[0].edge"


def test_cli_exit_code_2_on_bad_contacts(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("problem: prehension\nobject: {vertices: [[0,0],[4,0],[4,1.2],[1.5,1.2],[1.5,3],[0,3]]}\n"
                 "contacts: [{vertex: 1}, {edge: 1}, {edge: 2}]\n")
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "solve", str(f)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2
    assert "contacts[0].vertex" in proc.stderr and "not reflex" in proc.stderr and "bad.yaml" in proc.stderr


def test_directions_that_cannot_span_are_proven_infeasible():
    # three edges of the L-plate: normals +y, -x, -y never positively span
    res = solve_problem(make_problem("prehension", L_PLATE, contacts=[{"edge": 0}, {"edge": 1}, {"edge": 2}]))
    assert res.status == "infeasible" and res.objective.value is None and res.check.agrees
    assert res.check.method == "direction-test" and res.ok


@pytest.mark.parametrize("path", sorted(PROBLEMS_DIR.glob("prehension-*.yaml")), ids=lambda p: p.stem)
def test_bundled_prehension_problems_meet_expectations(path):
    from optigrip.models.spec import load_problem

    res = solve_problem(load_problem(path))
    assert res.ok, (res.status, res.check, res.expect)


def test_margin_keeps_contacts_off_the_edge_ends():
    V, G = [[0, 0], [3, 0], [1, 2]], [2.5, 0.2]      # G near vertex 1: the free optimum pins a contact
    free = solve_problem(make_problem("prehension", V, object={"center_of_mass": G}))
    kept = solve_problem(make_problem("prehension", V, object={"center_of_mass": G}, margin=0.25))
    poly = make_problem("prehension", V).polygon
    ends = [min(f.at, 1 - f.at) * poly.edge_length(f.edge) for f in free.fingers]
    assert min(ends) < 1e-6                                                  # pinned without a margin
    for f in kept.fingers:
        assert min(f.at, 1 - f.at) * poly.edge_length(f.edge) >= 0.25 - 1e-7
    assert kept.check.agrees and kept.objective.value > free.objective.value * (1 + 1e-6)
