"""Form semiclosure: NLP vs closed form (triangles), bisection certificate and primal game (LP)."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations import backend
from optigrip.formulations.semiclosure import certificate, primal
from optigrip.formulations.semiclosure.search import quadruple, solve_quadruple
from optigrip.formulations.semiclosure.solver import _flat_values
from optigrip.models.closure import directions_can_close
from optigrip.models.polygon import Polygon
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import make_problem, random_convex_polygon, regular_polygon

SETTINGS = Settings(top=3, progress=False)
TRIANGLES = {
    "equilateral": [[0, 0], [2, 0], [1, np.sqrt(3)]],
    "acute": [[0, 0], [3, 0], [1.2, 2.2]],
    "obtuse-G-outside": [[0, 0], [4, 0], [0.5, 0.6]],
    "clockwise": [[0, 0], [1.2, 2.2], [3, 0]],
}


def _angles(v):
    v = np.asarray(v, float)
    out = []
    for j in range(3):  # reference written here from the vertices alone
        a, b = v[j - 1] - v[j], v[(j + 1) % 3] - v[j]
        out.append(np.arctan2(abs(a[0] * b[1] - a[1] * b[0]), a @ b))
    return np.array(out)


@pytest.mark.parametrize("name", list(TRIANGLES))
def test_triangle_closed_form(name):
    v = TRIANGLES[name]
    r = solve_problem(make_problem("semiclosure", v), SETTINGS)
    ref = 1 / np.sin(_angles(v).min() / 2)
    assert r.status == "optimal" and r.check.agrees
    assert r.objective.value == pytest.approx(ref, rel=1e-6)
    assert r.check.details["primal_game"] == pytest.approx(ref, rel=1e-6)
    if name == "equilateral":
        assert r.objective.value == pytest.approx(2.0, rel=1e-7)
    f = np.array([fi.force for fi in r.fingers])
    W = primal.wrench_matrix([fi.direction for fi in r.fingers], [fi.torque for fi in r.fingers])
    # the reported forces balance the reported worst disturbing force and cost the reported value
    assert W @ f == pytest.approx(np.r_[-np.array(r.extras.worst_direction), 0.0], abs=1e-7)
    assert f.sum() == pytest.approx(r.objective.value, rel=1e-6)


def test_obtuse_G_projects_outside_a_side():
    poly = Polygon.from_vertices(TRIANGLES["obtuse-G-outside"])
    fr = [poly.fraction_of(i, poly.centroid) for i in range(3)]
    assert min(fr) < 0 or max(fr) > 1


def test_scaling_leaves_F_unchanged():
    rng = np.random.default_rng(5)
    v = random_convex_polygon(rng, 5)
    a = solve_problem(make_problem("semiclosure", v, edges=[0, 1, 2, 3]), SETTINGS)
    b = solve_problem(make_problem("semiclosure", 7.5 * v + 3.0, edges=[0, 1, 2, 3]), SETTINGS)
    assert a.check.agrees and b.check.agrees
    assert a.objective.value == pytest.approx(b.objective.value, rel=1e-6)


def test_infeasible_quadruple_is_reported_as_such():
    r = solve_problem(make_problem("semiclosure", [[0, 0], [1, 0], [1, 1], [0, 1]], edges=[0, 1, 2, 2]), SETTINGS)
    assert r.status == "infeasible" and r.objective.value is None
    assert r.check.method == "closure-sign-test-lp" and r.check.agrees
    assert r.to_dict()["objective"]["value"] is None


def _instances(n_total=100, seed=11):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n_total:
        n = int(rng.choice([4, 5]))
        poly = Polygon.from_vertices(random_convex_polygon(rng, n))
        edges = tuple(sorted(rng.choice(n, 4, replace=bool(n == 4 or rng.random() < 0.3))))
        if len(set(edges)) < 3:
            continue
        q = quadruple(poly, poly.centroid, edges)
        if directions_can_close(q.directions):
            out.append(q)
    return out


@pytest.mark.parametrize("objective", ["total", "max"])
@pytest.mark.parametrize("n_total", [12, pytest.param(100, marks=pytest.mark.slow)])
def test_random_polygons_nlp_certificate_primal(objective, n_total):
    quads = _instances(n_total)
    solve_quadruple(quads[0], objective, "ipopt", {})  # compile once
    builds = backend.CACHE.builds
    agree, compared, flats = 0, 0, 0
    for q in quads:
        out = solve_quadruple(q, objective, "ipopt", {})
        lo, hi = q.torque_box
        certs = [certificate.certify(q.directions, lo, hi, s, objective)
                 for s, t in zip((1, -1), out.tests) if t.feasible]
        if not certs:
            assert out.grip is None
            continue
        cert = min(certs, key=lambda c: c.upper)
        assert cert.status == "converged"
        # the certificate's grip, evaluated by the primal game (LPs): an independent value
        game = primal.game(q.directions, cert.torques, objective)
        assert game.value == pytest.approx(cert.upper, rel=1e-6)
        compared += 1
        # flat grips (fingers through G) lie outside the bisection's domain: the primal game prices them
        flat = min(_flat_values(q, objective), default=np.inf)
        upper, lower = min(cert.upper, flat), min(cert.lower, flat)
        flats += flat < cert.lower
        assert out.grip is not None, f"no grip found on {q.edges}, certified {upper}"
        # nothing beats the global lower bound
        assert out.grip.value >= lower * (1 - 1e-6)
        agree += abs(out.grip.value - upper) <= 1e-5 * upper
    assert backend.CACHE.builds == builds  # one compiled solver for every instance
    assert compared >= 0.9 * n_total
    assert agree == compared, f"the search reached the certified optimum on {agree}/{compared}"
    assert 0 < flats < compared  # both kinds of optimum occur


@pytest.mark.parametrize("objective", ["total", "max"])
def test_three_fingers_through_G_closed_form_against_primal_game(objective):
    """Three zero-torque fingers: the dual-polygon vertex value equals the primal game (LPs)."""
    from optigrip.formulations.semiclosure import through_g

    rng = np.random.default_rng(21)
    checked = 0
    while checked < 15:
        ang = rng.uniform(0, 2 * np.pi, 4)
        d = np.c_[np.cos(ang), np.sin(ang)]
        if not directions_can_close(d[:3]):
            continue
        torques = np.r_[0.0, 0.0, 0.0, rng.uniform(-1, 1)]  # the fourth finger's torque is irrelevant
        game = primal.game(list(d), torques, objective)
        assert through_g.value(list(d[:3]), objective) == pytest.approx(game.value, rel=1e-6)
        checked += 1


@pytest.mark.parametrize("objective", ["total", "max"])
def test_regular_octagon_optimum_is_four_fingers_through_G(objective):
    """A regular octagon: four fingers at the midpoints of every other edge (normals 90° apart, all
    through G) form a flat grip the tetrahedron formulas cannot price.  Its value in closed form: the
    dual polygon is the square {|p_x|, |p_y| <= 1} (total: farthest vertex sqrt 2) and, for the largest
    force, {sum (d_k . p)+ <= 1} (farthest point 1, along a normal).  For the total force sqrt 2 is also the
    global optimum: any four unit normals leave a gap >= 90° between neighbours, and the w = 0 polygon
    then has a vertex at distance >= 1 / cos(45°)."""
    r = solve_problem(make_problem("semiclosure", regular_polygon(8), objective=objective), SETTINGS)
    assert r.status == "optimal" and r.check.agrees, r.check.details
    ref = {"total": np.sqrt(2.0), "max": 1.0}[objective]
    assert r.objective.value == pytest.approx(ref, rel=1e-9)
    assert r.check.details["primal_game"] == pytest.approx(ref, rel=1e-6)
    if objective == "total":
        assert r.extras.grip.grip_source == "through-G"
        assert sorted(r.extras.grip.edges) in ([0, 2, 4, 6], [1, 3, 5, 7])
        assert all(abs(f.torque) < 1e-12 for f in r.fingers)
