"""friction-grasp (issue 12): closed forms, the μ = 0 reduction to force closure, the contract, input errors.

Reference values come from closed forms derived here, from today's force-closure family (a different
formulation and certificate) or from qhull — never from the friction code itself.
"""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from optigrip.formulations.backend import CACHE
from optigrip.models.errors import InputError
from optigrip.pipeline import solve_problem
from tests.conftest import HEXAGON, PROBLEMS_DIR, ROOT, make_problem

SQUARE = [[-1, -1], [1, -1], [1, 1], [-1, 1]]
REL = 1e-6


def friction(vertices, **keys):
    return make_problem("friction-grasp", vertices, **keys)


def test_square_jaw_at_mid_edges_closed_form():
    """Square of side 2 about G = 0, contacts at the middles of the bottom and top edges.

    Bottom: p = (0, −1), n = (0, 1), t = (1, 0): d± = (±μ, 1), τ = p_x d_y − p_y d_x = ±μ.
    Top: p = (0, 1), n = (0, −1), t = (−1, 0): d± = (∓μ, −1), τ = ±μ.  With w = λμ the wrenches are
    A = (μ, 1, w), B = (−μ, 1, −w), C = (−μ, −1, w), D = (μ, −1, −w), a tetrahedron symmetric under
    the maps that permute its vertices, so all faces are equally far.  Face ABC: n = (B−A)×(C−A) =
    (−4λμ, 4λμ², 4μ), n·A = 4λμ², so ε = λμ / √(1 + λ²(1 + μ²)), with λ = 1/ρ = 1/√2.
    """
    for mu in (0.2, 0.5, 1.0):
        r = solve_problem(friction(SQUARE, contacts=2, friction=mu,
                                   fingers=[{"edge": 0, "at": 0.5}, {"edge": 2, "at": 0.5}]))
        lam = 1 / np.sqrt(2)
        want = lam * mu / np.sqrt(1 + lam ** 2 * (1 + mu ** 2))
        assert r.status == "optimal" and r.check.agrees
        assert r.objective.value == pytest.approx(want, rel=REL)
        assert r.extras.torque_weight.value == pytest.approx(lam) and r.extras.friction == mu


def test_equilateral_three_midpoints_closed_form():
    """Equilateral triangle, inradius r = 1 (circumradius ρ = 2, λ = 1/2), fingers at the edge midpoints.

    p − G = −r n, so τ(d±) = cross(−r n, n ± μ t) = ∓ r μ cross(n, t) = ±rμ (CCW: n = rot90(t),
    cross(n, t) = −1): the three ``+`` wrenches lie in the plane z = λμr and the three ``−`` ones in
    z = −λμr, so those planes are facets at distance λμr.  The side facets are farther for small μ: the
    slice z = 0 contains the midpoints of ω+_i and ω−_j, whose force parts span a hexagon of inradius
    > 0.4 > λμr, so ε = λμr.
    """
    h = np.sqrt(3.0)
    tri = [[-h * 2 / 2 * 1.0, -1.0], [h, -1.0], [0.0, 2.0]]
    mu = 0.2
    r = solve_problem(friction(tri, contacts=3, friction=mu,
                               fingers=[{"edge": e, "at": 0.5} for e in range(3)]))
    assert r.status == "optimal" and r.check.agrees
    assert r.objective.value == pytest.approx(0.5 * mu * 1.0, rel=REL)


def frictionless_epsilon(vertices, fingers, torque_weight: float) -> float:
    """ε of frictionless point contacts by qhull (independent of both families): each finger pushes along
    its edge's inward normal, with torque λ·(p − G) × n about the centroid G; ε is the distance from the
    origin to the nearest facet of the wrenches' hull, negative when the origin lies outside it."""
    v = np.asarray(vertices, float)
    x, y = v[:, 0], v[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    G = np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (3 * cross.sum())
    W = []
    for f in fingers:
        s, t = v[f["edge"]], v[(f["edge"] + 1) % len(v)]
        d = (t - s) / np.linalg.norm(t - s)
        n = np.array([-d[1], d[0]])  # counter-clockwise outline: the left normal points inside
        p = s + f["at"] * (t - s) - G
        W.append([n[0], n[1], torque_weight * (p[0] * n[1] - p[1] * n[0])])
    return float(np.min(-ConvexHull(np.array(W)).equations[:, -1]))


def test_mu_zero_four_contacts_is_force_closure():
    """At μ = 0 the cone collapses to the normal: four contacts give today's force-closure ε, searched
    and at fixed points; a fixed grip that does not close is infeasible in both families."""
    fingers = [{"edge": 0}, {"edge": 1}, {"edge": 3}, {"edge": 4}]
    fr = solve_problem(friction(HEXAGON, contacts=4, friction=0.0, torque_weight=1.0, fingers=fingers))
    fc = solve_problem(make_problem("force-closure", HEXAGON, torque_weight=1.0, fingers=fingers))
    assert fc.status == fr.status == "optimal" and fc.check.agrees and fr.check.agrees
    assert fr.objective.value == pytest.approx(fc.objective.value, rel=1e-6)
    closing = [{"edge": e, "at": 0.5} for e in (0, 1, 3, 4)]
    want = frictionless_epsilon(HEXAGON, closing, 1.0)
    assert want > 0.05  # the midpoint grip closes (qhull), so the comparison below compares numbers
    fr = solve_problem(friction(HEXAGON, contacts=4, friction=0.0, torque_weight=1.0, fingers=closing))
    fc = solve_problem(make_problem("force-closure", HEXAGON, torque_weight=1.0, fingers=closing))
    assert fc.status == fr.status == "optimal" and fc.check.agrees and fr.check.agrees
    assert fr.objective.value == pytest.approx(want, rel=1e-9)
    assert fc.objective.value == pytest.approx(want, rel=1e-9)
    open_grip = [{"edge": 0, "at": 0.3}, {"edge": 1, "at": 0.6}, {"edge": 3, "at": 0.5}, {"edge": 4, "at": 0.2}]
    assert frictionless_epsilon(HEXAGON, open_grip, 1.0) < 0  # qhull: the origin is outside the hull
    fr = solve_problem(friction(HEXAGON, contacts=4, friction=0.0, torque_weight=1.0, fingers=open_grip))
    fc = solve_problem(make_problem("force-closure", HEXAGON, torque_weight=1.0, fingers=open_grip))
    for r in (fr, fc):
        assert r.status == "infeasible" and r.objective.value is None and r.check.agrees


def test_mu_zero_two_contacts_is_infeasible():
    r = solve_problem(friction(SQUARE, contacts=2, friction=0.0))
    assert r.status == "infeasible" and r.check.agrees and r.ok


def test_jaw_search_square_beats_every_sampled_grip_and_is_bracketed():
    """The search's answer is at least every qhull-valued random grip (independent sampling)."""
    mu = 0.4
    r = solve_problem(friction(SQUARE, contacts=2, friction=mu))
    assert r.status == "optimal" and r.check.agrees
    lo, up = r.check.lower, r.check.upper
    assert lo <= r.objective.value <= up and (up - lo) <= 1e-6 * lo
    rng = np.random.default_rng(3)
    v = np.array(SQUARE, float)
    lam = 1 / np.sqrt(2)
    best = -np.inf
    for _ in range(300):
        e = rng.choice(4, 2, replace=False)
        W = []
        for i in e:
            s, t = v[i], v[(i + 1) % 4]
            tt = (t - s) / np.linalg.norm(t - s)
            n = np.array([-tt[1], tt[0]])
            p = s + rng.random() * (t - s)
            for sg in (1, -1):
                d = n + sg * mu * tt
                W.append([d[0], d[1], lam * (p[0] * d[1] - p[1] * d[0])])
        best = max(best, float(np.min(-ConvexHull(np.array(W)).equations[:, -1])))
    assert best <= up * (1 + 1e-9)
    assert best >= 0.8 * lo  # the sampling is not vacuous


def test_one_compiled_structure_per_contact_count():
    CACHE.clear()
    before = CACHE.builds
    for at in (0.3, 0.5):
        r = solve_problem(friction(SQUARE, contacts=3, friction=0.5,
                                   fingers=[{"edge": 0, "at": 0.2}, {"edge": 1, "at": at}, {"edge": 2}]))
        assert r.status == "optimal" and r.check.agrees
    assert CACHE.builds - before == 1


def test_json_contract_and_demo_cli():
    out = subprocess.run([sys.executable, str(ROOT / "solve.py"), "solve",
                          str(PROBLEMS_DIR / "friction-l-bracket-jaw.yaml"), "--json"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    (d,) = json.loads(out.stdout)
    assert d["objective"]["name"] == "epsilon" and d["objective"]["sense"] == "max"
    assert d["check"]["agrees"] and d["check"]["lower"] <= d["check"]["upper"]
    assert d["friction"] == 0.5 and d["torque_weight"] > 0 and len(d["fingers"]) == 2
    p = np.array([f["point"] for f in d["fingers"]])
    assert np.linalg.norm(p[0] - p[1]) <= 60 * (1 + 1e-9)
    for f in d["fingers"]:
        dp, dm = np.array(f["cone_edges"])
        n = np.array(f["direction"])
        assert np.allclose((dp + dm) / 2, n) and np.isclose(np.linalg.norm(dp - dm) / 2, 0.5)


@pytest.mark.parametrize("keys, key", [
    ({"contacts": 5}, "contacts"),
    ({"friction": -0.1}, "friction"),
    ({"contacts": 3, "max_width": 2.0}, "max_width"),
    ({"quality": "l2"}, "quality"),
    ({"contacts": 2, "fingers": [{"edge": 0}]}, "fingers"),
    ({"fingers": [{"edge": 0}, {"edge": 9}]}, "fingers[1].edge"),
    ({"weight": 1.0}, "weight"),
])
def test_input_errors_name_the_key(keys, key):
    with pytest.raises(InputError) as exc:
        friction(SQUARE, **keys)
    assert exc.value.key == key or key in str(exc.value)


def test_input_error_cli_exit_2(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("problem: friction-grasp\nobject: {vertices: [[0,0],[1,0],[0,1]]}\ncontacts: 7\n")
    out = subprocess.run([sys.executable, str(ROOT / "solve.py"), "solve", str(f)], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 2 and "contacts" in (out.stderr + out.stdout) and "Traceback" not in out.stderr


def test_linf_fixed_grip_equals_qhull_of_minkowski_sum_and_free_grip_is_bracketed():
    mu, lam = 0.5, 1 / np.sqrt(2)
    A, B = (mu, 1, lam * mu), (-mu, 1, -lam * mu)  # bottom middle (see the L1 closed form above)
    C, D = (-mu, -1, lam * mu), (mu, -1, -lam * mu)  # top middle
    pts = np.array([np.add(p, q) for p in ((0, 0, 0), A, B) for q in ((0, 0, 0), C, D)], dtype=float)
    want = float(np.min(-ConvexHull(pts).equations[:, -1]))
    r = solve_problem(friction(SQUARE, contacts=2, friction=mu, quality="linf",
                               fingers=[{"edge": 0, "at": 0.5}, {"edge": 2, "at": 0.5}]))
    assert r.status == "optimal" and r.check.agrees
    assert r.objective.value == pytest.approx(want, rel=REL)
    free = solve_problem(friction(SQUARE, contacts=2, friction=mu, quality="linf",
                                  fingers=[{"edge": 0}, {"edge": 2}]))
    assert free.status == "optimal" and free.check.agrees
    assert free.objective.value >= want * (1 - 1e-9)
