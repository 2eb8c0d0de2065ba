"""Form semiclosure: NLP vs closed form (triangles), bisection certificate and primal game (LP)."""
from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import make_problem, random_convex_polygon
from formulations import Settings, solve_problem
from formulations import backend
from formulations.semiclosure import certificate, primal
from formulations.semiclosure.search import quadruple, solve_quadruple
from models.closure import directions_can_close
from models.polygon import Polygon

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
    assert W @ f == pytest.approx(np.r_[-np.array(r.extra["worst_direction"]), 0.0], abs=1e-7)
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
    assert r.to_json()["objective"]["value"] is None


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
def test_random_polygons_nlp_certificate_primal(objective):
    quads = _instances()
    solve_quadruple(quads[0], objective, "ipopt", {})  # compile once
    builds = backend.CACHE.builds
    agree, compared = 0, 0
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
        assert out.grip is not None, f"the NLP found no grip on {q.edges}, certified {cert.upper}"
        # the NLP never beats the global lower bound
        assert out.grip.value >= cert.lower * (1 - 1e-6)
        agree += abs(out.grip.value - cert.upper) <= 1e-5 * cert.upper
    assert backend.CACHE.builds == builds  # one compiled solver for every instance
    assert compared >= 90
    assert agree == compared, f"NLP reached the certified optimum on {agree}/{compared}"
