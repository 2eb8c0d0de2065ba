"""The forces family (issue 23): the least friction that closes a grasp, and optimal contact forces.

References never come from the code under test: closed forms (Stanford CS237B's family μ* = c/h,
Nguyen's two-contact angle computed here from the points alone, the weight carried by friction),
qhull's hull of the primitive wrenches (a different code path from the closure LP), SciPy's ``linprog``
on the force LP in other variables (normal and tangential parts), and numpy checks of the certificates.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from optigrip.formulations.forces.contacts import Contacts
from optigrip.formulations.forces.lp import solve_lp
from optigrip.formulations.forces.requirement import requirement
from optigrip.models.errors import InputError
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import make_problem

SQUARE = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]


def cs237b(c: float, h: float) -> Contacts:
    """The CS237B grasp of the unit square: frictional at (0, −0.5) up, frictionless at (0.5, h − 0.5)
    left and at (c, 0.5) down."""
    return Contacts(np.array([[0, -0.5], [0.5, h - 0.5], [c, 0.5]]), np.array([[0, 1.0], [-1, 0], [0, -1]]),
                    np.array([[1.0, 0], [0, 1], [-1, 0]]), (None, 0.0, 0.0), np.zeros(2))


def primitive(points, normals, mus, center):
    """Primitive wrenches written here from docs/theory.md §1 (cone edges n ± μ t, torque about G)."""
    rows = []
    for p, n, mu in zip(np.asarray(points, float), np.asarray(normals, float), mus):
        t = np.array([-n[1], n[0]])
        for d in ([n + mu * t, n - mu * t] if mu > 0 else [n]):
            r = p - center
            rows.append([d[0], d[1], r[0] * d[1] - r[1] * d[0]])
    return np.array(rows)


def qhull_closes(W) -> bool:
    """Origin strictly inside the hull of the wrenches (qhull; flat hulls do not close)."""
    try:
        hull = ConvexHull(W)
    except Exception:
        return False
    return bool(np.all(hull.equations[:, -1] < -1e-12))


@pytest.mark.parametrize("c,h", [(0.2, 0.5), (0.4, 0.9), (0.1, 0.2), (0.3, 0.3), (0.05, 0.8)])
def test_cs237b_family_closed_form(c, h):
    req = requirement(cs237b(c, h))
    assert req.mu == pytest.approx(c / h, rel=1e-8)
    assert req.certificate["holds"]
    pts, nrm = [[0, -0.5], [0.5, h - 0.5], [c, 0.5]], [[0, 1], [-1, 0], [0, -1]]
    assert qhull_closes(primitive(pts, nrm, [c / h * (1 + 1e-5), 0, 0], np.zeros(2)))
    assert not qhull_closes(primitive(pts, nrm, [c / h * (1 - 1e-5), 0, 0], np.zeros(2)))


def test_cs237b_certificate_checked_independently():
    c, h = 0.2, 0.5
    cert = requirement(cs237b(c, h)).certificate
    below = cert["below"]
    W = primitive([[0, -0.5], [0.5, h - 0.5], [c, 0.5]], [[0, 1], [-1, 0], [0, -1]], [below["mu"], 0, 0], np.zeros(2))
    u = np.asarray(below["direction"])
    # the certificate is for λ-weighted torques; scale u's torque part back to this test's raw wrenches
    lam = 1.0 / cs237b(c, h).scale()
    dots = (W * [1, 1, lam]) @ u / np.linalg.norm(W * [1, 1, lam], axis=1)
    assert np.linalg.norm(u) == pytest.approx(1.0) and dots.min() >= -1e-9
    assert cert["above"]["mu"] == pytest.approx(c / h * (1 + 1e-6), rel=1e-8) and cert["above"]["holds"]


def test_cs237b_no_closure_when_the_top_finger_is_left_of_centre():
    # c ≤ 0: μ h (a − b) = c (a + b) forces a ≤ b, so the left push k = μ (a − b) is not positive: no μ closes
    req = requirement(cs237b(-0.2, 0.5))
    assert req.mu == float("inf") and req.certificate["holds"]


def test_cs237b_through_the_api():
    p = make_problem("friction-requirement", SQUARE, object={"center_of_mass": [0, 0]}, friction=0.8,
                     fingers=[{"edge": 0, "at": 0.5}, {"edge": 1, "at": 0.5, "friction": 0},
                              {"edge": 2, "at": 0.25, "friction": 0}])  # c = 0.25, h = 0.5
    r = solve_problem(p)
    assert r.status == "optimal" and r.check.agrees
    assert r.objective.value == pytest.approx(0.25 / 0.5, rel=1e-8)
    curve = np.asarray(r.extras.epsilon_curve)
    assert curve[0, 0] == pytest.approx(0.5, rel=1e-8) and curve[-1, 0] == pytest.approx(0.8)
    assert np.all(np.diff(curve[:, 1]) >= -1e-12) and curve[-1, 1] > 0  # more friction, no worse quality
    assert r.to_dict()["friction_required"] == pytest.approx(0.5, rel=1e-8)


def nguyen_reference(p1, n1, p2, n2) -> float:
    """Nguyen's μ* from the points alone: tan of the larger angle between the line p1p2 and the normals."""
    v = np.asarray(p2, float) - np.asarray(p1, float)
    if np.linalg.norm(v) == 0:
        return float("inf")
    best = float("inf")
    for s in (1, -1):  # the line inside both double cones, squeezing or pushing apart
        a1 = np.arccos(np.clip(np.dot(s * v, n1) / np.linalg.norm(v), -1, 1))
        a2 = np.arccos(np.clip(np.dot(-s * v, n2) / np.linalg.norm(v), -1, 1))
        if max(a1, a2) < np.pi / 2:
            best = min(best, float(np.tan(max(a1, a2))))
    return best


def test_two_contacts_bisection_matches_nguyen_and_qhull():
    rng = np.random.default_rng(3)
    for _ in range(6):
        y1, y2 = rng.uniform(-0.45, 0.45, 2)
        c = Contacts(np.array([[-0.5, y1], [0.5, y2]]), np.array([[1.0, 0], [-1, 0]]), np.array([[0, -1.0], [0, 1]]),
                     (None, None), np.array([0.0, 0.1]))
        req = requirement(c)
        ref = nguyen_reference([-0.5, y1], [1, 0], [0.5, y2], [-1, 0])
        assert req.mu == pytest.approx(ref, rel=1e-8) and req.closed_form == pytest.approx(ref, rel=1e-12)
        W = primitive(c.points, c.normals, [ref * 1.001] * 2, c.center)
        assert qhull_closes(W) and not qhull_closes(primitive(c.points, c.normals, [ref * 0.999] * 2, c.center))


def test_frictionless_pair_never_closes():
    c = Contacts(np.array([[-0.5, 0.0], [0.5, 0.0]]), np.array([[1.0, 0], [-1, 0]]), np.array([[0, -1.0], [0, 1]]),
                 (None, 0.0), np.zeros(2))
    assert requirement(c).mu == float("inf")


def test_highs_dual_sign_convention():
    # min x1 + 2 x2 s.t. x1 + x2 ≥ 1, x ≥ 0: optimum 1 at x = (1, 0), row dual y = 1 (c − Aᵀy ≥ 0)
    res = solve_lp([1.0, 2.0], [[1.0, 1.0]], [1.0], [np.inf], [0, 0], [np.inf, np.inf])
    assert res.status == "optimal" and res.value == pytest.approx(1.0) and res.y[0] == pytest.approx(1.0)


# --- contact forces ----------------------------------------------------------------------------------------
BOX = [[0, 0], [2, 0], [2, 2], [0, 2]]
JAW = [{"edge": 1, "at": 0.5}, {"edge": 3, "at": 0.5}, {"edge": 2, "at": 0.5}]


def forces_problem(**kw):
    keys = {"friction": 0.5, "fingers": JAW, "load": {"force": [0, -1], "at": [1, 1]}, **kw}
    return make_problem("contact-forces", BOX, **keys)


def linprog_reference(points, normals, mus, center, w, objective="total"):
    """The force LP in normal/tangential variables (fn, ft) by SciPy: a different formulation."""
    k = len(points)
    T = np.array([[-n[1], n[0]] for n in normals])
    A = np.zeros((3, 2 * k))
    for i, (p, n) in enumerate(zip(np.asarray(points, float), np.asarray(normals, float))):
        r = p - center
        A[:2, i], A[:2, k + i] = n, T[i]
        A[2, i], A[2, k + i] = r[0] * n[1] - r[1] * n[0], r[0] * T[i][1] - r[1] * T[i][0]
    cone = np.zeros((2 * k, 2 * k))
    for i, mu in enumerate(mus):
        cone[2 * i, i], cone[2 * i, k + i] = -mu, 1.0
        cone[2 * i + 1, i], cone[2 * i + 1, k + i] = -mu, -1.0
    bounds = [(0, None)] * k + [(None, None)] * k
    if objective == "total":
        res = linprog(np.r_[np.ones(k), np.zeros(k)], A_ub=cone, b_ub=np.zeros(2 * k), A_eq=A, b_eq=-np.asarray(w),
                      bounds=bounds, method="highs")
    else:
        A_ub = np.vstack([np.c_[cone, np.zeros(2 * k)], np.c_[np.eye(k), np.zeros((k, k)), -np.ones(k)]])
        res = linprog(np.r_[np.zeros(2 * k), 1.0], A_ub=A_ub, b_ub=np.zeros(3 * k), A_eq=np.c_[A, np.zeros(3)],
                      b_eq=-np.asarray(w), bounds=bounds + [(None, None)], method="highs")
    return res


def test_weight_carried_by_friction_closed_form():
    r = solve_problem(forces_problem())
    assert r.status == "optimal" and r.check.agrees
    assert r.objective.value == pytest.approx(2 * 0.5 / 0.5, rel=1e-6)  # each side: 0.5 N by friction, fn = 0.5/μ
    side = [f for f in r.fingers if f.edge in (1, 3)]
    assert all(f.extras.on_edge and f.extras.normal == pytest.approx(1.0, rel=1e-6) for f in side)
    top = [f for f in r.fingers if f.edge == 2][0]
    assert not top.extras.on_edge and abs(top.extras.normal) < 1e-6
    u = np.asarray(r.extras.loads[0].direction)
    assert r.extras.loads[0].dual_value == pytest.approx(2.0, rel=1e-9)
    assert r.objective.bound == pytest.approx(2.0, rel=1e-9)  # weak duality: a lower bound on the optimum
    assert u[1] == pytest.approx(2.0, rel=1e-9)  # −w·u = u_y = 2 with w = (0, −1, 0)


def test_max_objective_and_wrench_load_against_linprog():
    load = {"wrench": [0.3, -1.0, 0.2]}
    r = solve_problem(forces_problem(load=load, objective="max"))
    pts = [[2, 1], [0, 1], [1, 2]]
    nrm = [[-1, 0], [1, 0], [0, -1]]
    ref = linprog_reference(pts, nrm, [0.5] * 3, np.array([1.0, 1.0]), [0.3, -1.0, 0.2], "max")
    assert ref.status == 0 and r.status == "optimal" and r.check.agrees
    assert r.objective.value == pytest.approx(ref.fun, rel=1e-6)
    assert r.objective.name == "max_normal_force"


def test_no_balancing_forces_is_infeasible_with_a_checked_separating_direction():
    # two frictionless jaws cannot hold a load along the jaws' faces
    r = solve_problem(forces_problem(friction=0.0, fingers=JAW[:2], load={"force": [0, -1]}))
    assert r.status == "infeasible" and r.check.agrees and r.objective.value is None
    u = np.asarray(r.extras.loads[0].direction)
    W = np.array([[-1, 0, 0], [1, 0, 0]])  # the jaws' unit pushes at the height of G: no torque
    assert np.all(W @ u <= 1e-9) and np.dot([0, 1, 0], u) > 0  # −w·u > 0 for w = (0, −1, 0)


def test_many_loads_in_one_stacked_solve_match_single_solves():
    rng = np.random.default_rng(5)
    loads = [{"force": [float(a), float(b)], "at": [1.0, 1.0]} for a, b in rng.uniform(-1, 1, (9, 2))]
    r = solve_problem(forces_problem(load=None, loads=loads))
    assert r.check.agrees and len(r.extras.loads) == 9
    pts, nrm = [[2, 1], [0, 1], [1, 2]], [[-1, 0], [1, 0], [0, -1]]
    for ld, ans in zip(loads, r.extras.loads):
        ref = linprog_reference(pts, nrm, [0.5] * 3, np.array([1.0, 1.0]), [*ld["force"], 0.0])
        if ref.status == 2:
            assert ans.status == "infeasible"
        else:
            assert ans.value == pytest.approx(ref.fun, rel=1e-6)


def test_resistance_polar_against_linprog():
    r = solve_problem(forces_problem(polar={"directions": 8, "force_limit": 2.0}))
    pol = r.extras.polar
    assert r.check.agrees and len(pol.values) == 8
    pts, nrm = [[2, 1], [0, 1], [1, 2]], [[-1, 0], [1, 0], [0, -1]]
    k, center = 3, np.array([1.0, 1.0])
    T = np.array([[-n[1], n[0]] for n in nrm])
    for a, v in zip(pol.angles, pol.values):
        d = np.array([np.cos(a), np.sin(a)])
        # max s over (fn, ft, s): s·d at G held, |ft| ≤ μ fn, 0 ≤ fn ≤ 2 (SciPy, normal/tangential variables)
        A = np.zeros((3, 2 * k + 1))
        for i, (p, n) in enumerate(zip(np.asarray(pts, float), np.asarray(nrm, float))):
            r_ = p - center
            A[:2, i], A[:2, k + i] = n, T[i]
            A[2, i], A[2, k + i] = r_[0] * n[1] - r_[1] * n[0], r_[0] * T[i][1] - r_[1] * T[i][0]
        A[:2, -1] = d
        cone = np.zeros((2 * k, 2 * k + 1))
        for i in range(k):
            cone[2 * i, [i, k + i]] = [-0.5, 1.0]
            cone[2 * i + 1, [i, k + i]] = [-0.5, -1.0]
        ref = linprog(np.r_[np.zeros(2 * k), -1.0], A_ub=cone, b_ub=np.zeros(2 * k), A_eq=A, b_eq=np.zeros(3),
                      bounds=[(0, 2.0)] * k + [(None, None)] * k + [(0, None)], method="highs")
        assert ref.status == 0 and v == pytest.approx(-ref.fun, rel=1e-6, abs=1e-7)
    assert pol.values[6] == pytest.approx(2.0 * 0.5 * 2, rel=1e-6)  # straight down: friction of both jaws


# --- search, invariance, input -------------------------------------------------------------------------------
HEX = [[2.0, 0.0], [1.1, 1.6], [-0.9, 1.4], [-2.1, 0.1], [-1.0, -1.5], [1.2, -1.3]]


def test_jaw_search_beats_dense_sampling_and_ranks_exact_pairs():
    r = solve_problem(make_problem("friction-requirement", HEX, contacts=2, max_width=3.0), Settings(top=3))
    assert r.status == "optimal" and r.check.agrees and r.search.candidates == 15
    ranked = [x.friction_required for x in r.extras.ranking]
    assert ranked == sorted(ranked) and len(ranked) == 3
    g = np.linspace(0, 1, 401)
    V = np.asarray(HEX)
    best = np.inf
    for i in range(6):
        for j in range(i + 1, 6):
            a1, v1, a2, v2 = V[i], V[(i + 1) % 6] - V[i], V[j], V[(j + 1) % 6] - V[j]
            n1, n2 = np.array([-v1[1], v1[0]]) / np.linalg.norm(v1), np.array([-v2[1], v2[0]]) / np.linalg.norm(v2)
            D = (a2 + g[None, :, None] * v2) - (a1 + g[:, None, None] * v1)
            L = np.linalg.norm(D, axis=-1)
            c1, c2 = (D @ n1) / L, -(D @ n2) / L
            theta = np.maximum(np.arccos(np.clip(c1, -1, 1)), np.arccos(np.clip(c2, -1, 1)))
            ok = (c1 > 0) & (c2 > 0) & (L <= 3.0)
            if ok.any():
                best = min(best, float(np.tan(theta[ok]).min()))
    assert r.objective.value <= best * (1 + 1e-9)
    f1, f2 = r.fingers
    assert np.linalg.norm(np.subtract(f1.point, f2.point)) <= 3.0 * (1 + 1e-9)
    assert nguyen_reference(f1.point, f1.direction, f2.point, f2.direction) == pytest.approx(r.objective.value,
                                                                                             rel=1e-7)


def test_requirement_does_not_depend_on_frame_scale_or_vertex_order():
    fingers = [{"edge": 0, "at": 0.3}, {"edge": 2, "at": 0.6}, {"edge": 4, "at": 0.5}]
    base = solve_problem(make_problem("friction-requirement", HEX, fingers=fingers)).objective.value
    rot = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    moved = (np.asarray(HEX) @ rot.T) * 37.0 + [5.0, -2.0]
    other = solve_problem(make_problem("friction-requirement", moved, fingers=fingers)).objective.value
    # reversed vertex order: edge i becomes edge n−2−i (mod n) with the fraction flipped
    rev = np.asarray(HEX)[::-1]
    flipped = [{"edge": (6 - 2 - f["edge"]) % 6, "at": 1 - f["at"]} for f in fingers]
    again = solve_problem(make_problem("friction-requirement", rev, fingers=flipped)).objective.value
    assert other == pytest.approx(base, rel=1e-7) and again == pytest.approx(base, rel=1e-7)


@pytest.mark.parametrize("keys,key", [
    ({"fingers": [{"edge": 0, "at": 0.5}, {"edge": 2}]}, "fingers"),
    ({"fingers": [{"edge": 0, "at": 0.5, "friction": 0.3}, {"edge": 2, "at": 0.5, "friction": 0}]}, "fingers"),
    ({"contacts": 3, "max_width": 2.0}, "max_width"),
    ({"contacts": 5}, "contacts"),
    ({"fingers": [{"edge": 0, "at": 0.5}, {"edge": 9, "at": 0.5}]}, "fingers[1].edge"),
])
def test_requirement_input_errors(keys, key):
    with pytest.raises(InputError) as err:
        make_problem("friction-requirement", HEX, **keys)
    assert err.value.key == key


@pytest.mark.parametrize("keys,key", [
    ({"load": {"force": [0, 1], "wrench": [0, 1, 0]}}, "load"),
    ({"load": {"wrench": [0, 1, 0], "at": [0, 0]}}, "load.at"),
    ({"load": {"force": [0, 0]}}, "load"),
    ({"fingers": [{"edge": 1}, {"edge": 3, "at": 0.5}]}, "fingers[0].at"),
    ({"loads": [{"force": [0, 1]}]}, "load"),
])
def test_forces_input_errors(keys, key):
    with pytest.raises(InputError) as err:
        forces_problem(**keys)
    assert err.value.key == key


# --- beside the other families (issue 23 §3) ------------------------------------------------------------------
def test_friction_required_of_a_grip_matches_nguyen():
    from optigrip.formulations.forces.beside import friction_required
    from optigrip.models.result import Finger

    rng = np.random.default_rng(11)
    for _ in range(4):
        y1, y2 = rng.uniform(-1, 1, 2)
        fingers = (Finger(0, None, 0.5, (-1.0, y1), (1.0, 0.0), 0.0, None),
                   Finger(2, None, 0.5, (1.0, y2), (-1.0, 0.0), 0.0, None))
        ref = nguyen_reference((-1.0, y1), (1, 0), (1.0, y2), (-1, 0))
        assert friction_required(fingers, (0.0, 0.3)) == pytest.approx(ref, rel=1e-8)


@pytest.mark.slow
def test_friction_grasp_result_carries_the_grips_friction_requirement():
    fingers = [{"edge": 0, "at": 0.3}, {"edge": 3, "at": 0.6}]
    r = solve_problem(make_problem("friction-grasp", HEX, contacts=2, friction=0.5, fingers=fingers))
    f1, f2 = r.fingers
    ref = nguyen_reference(f1.point, f1.direction, f2.point, f2.direction)
    assert r.extras.friction_required == pytest.approx(ref, rel=1e-8) and ref < 0.5
    assert r.to_dict()["friction_required"] == pytest.approx(ref, rel=1e-8)


def test_prehension_fingers_carry_their_cone_slack():
    from tests.conftest import TRIANGLE

    r = solve_problem(make_problem("prehension", TRIANGLE, friction=0.5, weight=2.0,
                                   contacts=[{"edge": 0}, {"edge": 1}, {"edge": 2}]))
    assert r.status == "optimal" and len(r.fingers) == 3
    slack = [f.extras.cone_slack for f in r.fingers]
    for f, s in zip(r.fingers, slack):  # μF − |w| from the finger's own numbers, 0 when its share is 1
        assert s == pytest.approx(0.5 * f.force - abs(f.extras.vertical_load), abs=1e-12)
        assert s >= -1e-9 * 2.0
        assert s == pytest.approx(0.5 * f.force * (1 - f.extras.friction_share), abs=1e-9)  # share = |w|/(μF)
    assert min(slack) <= 1e-6 * 2.0  # the optimal grip uses some finger's friction fully


def kept_aside_cases():
    """Twelve random 3- and 4-contact grasps whose μ* was computed once by bisection over qhull's closure
    test (``tests/forces/data/make_forces_reference.py``, no forces code) and kept in ``forces_reference.json``."""
    import json
    from pathlib import Path

    return json.loads((Path(__file__).parent / "data" / "forces_reference.json").read_text())["cases"]


@pytest.mark.parametrize("which", [slice(0, 12, 6), pytest.param(slice(None), marks=pytest.mark.slow)],
                         ids=["two", "all"])
def test_random_fixed_grasps_kept_aside_by_qhull_bisection(which):
    from optigrip.formulations.forces.contacts import from_fingers

    for case in kept_aside_cases()[which]:
        p = make_problem("friction-requirement", case["vertices"], fingers=case["fingers"],
                         object={"center_of_mass": case["center_of_mass"]})
        got = requirement(from_fingers(p.polygon, p.center, p.spec.fingers)).mu
        assert got == pytest.approx(case["mu_star"], rel=1e-7, abs=1e-9), case


def test_contacts_closing_without_friction_need_none():
    # four frictionless fingers whose opposite pairs turn the square opposite ways close (every μ ≥ 0 does):
    # bottom and top torques −0.25 each, right and left +0.25 each
    fingers = [{"edge": e, "at": a} for e, a in enumerate([0.25, 0.75, 0.25, 0.75])]
    r = solve_problem(make_problem("friction-requirement", SQUARE, fingers=fingers))
    assert r.status == "optimal" and r.check.agrees and r.objective.value == 0.0
    W = primitive([f.point for f in r.fingers], [f.direction for f in r.fingers], [0.0] * 4, np.zeros(2))
    assert qhull_closes(W)


def test_fingers_pushing_apart_across_a_notch():
    # a U-shaped part: fingers on the inner faces of the slot push outwards, away from each other
    U = [[0, 0], [3, 0], [3, 2], [2, 2], [2, 0.5], [1, 0.5], [1, 2], [0, 2]]
    fingers = [{"edge": 3, "at": 0.3}, {"edge": 5, "at": 0.6}]  # the slot's two walls
    p = make_problem("friction-requirement", U, fingers=fingers)
    from optigrip.formulations.forces.contacts import from_fingers

    c = from_fingers(p.polygon, p.center, p.spec.fingers)
    assert np.dot(c.points[1] - c.points[0], c.normals[0]) < 0  # the line leaves finger 1's side of the part
    ref = nguyen_reference(c.points[0], c.normals[0], c.points[1], c.normals[1])
    req = requirement(c)
    assert np.isfinite(ref) and req.closed_form == pytest.approx(ref, rel=1e-12)
    assert req.upper == pytest.approx(ref, rel=1e-7)
    assert qhull_closes(primitive(c.points, c.normals, [ref * 1.001] * 2, c.center))
    assert not qhull_closes(primitive(c.points, c.normals, [ref * 0.999] * 2, c.center))


@pytest.mark.slow
def test_figures_draw_the_familys_own_panels():
    from optigrip.reporting.plots import figure_for

    p = forces_problem(polar={"directions": 8, "force_limit": 1.0})
    fig = figure_for(p, solve_problem(p))
    polar = [ax for ax in fig.axes if ax.name == "polar"]
    assert len(polar) == 1 and len(polar[0].lines[0].get_xdata()) == 9  # closed curve over 8 directions
    assert any(a.get_gid() == "contact-force" for ax in fig.axes for a in ax.patches)


@pytest.mark.slow
def test_requirement_figure_has_the_epsilon_curve():
    from optigrip.reporting.plots import figure_for

    p = make_problem("friction-requirement", SQUARE, object={"center_of_mass": [0, 0]}, friction=0.8,
                     fingers=[{"edge": 0, "at": 0.5}, {"edge": 1, "at": 0.5, "friction": 0},
                              {"edge": 2, "at": 0.25, "friction": 0}])
    fig = figure_for(p, solve_problem(p))
    curve = [ax for ax in fig.axes if ax.get_xlabel() == "friction coefficient μ"]
    assert len(curve) == 1 and curve[0].lines[0].get_xdata()[0] == pytest.approx(0.5, rel=1e-8)
