"""General form closure (docs/theory.md §9): the worst case over load points, its certificate and its cross-checks.

References are independent of the solver: the semiclosure family's own solve (a different family), the
primal LP over dense force directions written here with ``scipy.optimize.linprog`` (not the solver's
HiGHS path nor its dual ascent), and random grips of the torque box priced by the docs/theory.md §3 closed form."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from optigrip.models.errors import InputError
from tests.conftest import QUIET, make_problem, regular_polygon, solve_file, solved

HEX = regular_polygon(6, phase=0.0)
RECT = [[-2.0, -1.0], [2.0, -1.0], [2.0, 1.0], [-2.0, 1.0]]


def lp_value(fingers, G, point, angles) -> float:
    """max over unit forces at ``point`` (directions ``angles``) of min sum x, x >= 0, balancing it about G."""
    d = np.array([f.direction for f in fingers])
    p = np.array([f.point for f in fingers]) - G
    tau = p[:, 0] * d[:, 1] - p[:, 1] * d[:, 0]
    W = np.vstack([d.T, tau])
    r = np.asarray(point, float) - G
    worst = 0.0
    for a in angles:
        f = np.array([np.cos(a), np.sin(a)])
        b = -np.r_[f, r[0] * f[1] - r[1] * f[0]]
        res = linprog(np.ones(4), A_eq=W, b_eq=b, bounds=[(0, None)] * 4, method="highs")
        worst = max(worst, res.fun if res.status == 0 else np.inf)
    return worst


def test_form_closure_is_at_least_semiclosure_on_the_same_edges():
    """A push anywhere includes the push through G: F_general >= the semiclosure optimum on the same edges,
    and the form-closure grip's own push at G (primal LP) is no worse than its worst load point."""
    fc = solved("form-closure", RECT, edges=[0, 1, 2, 3], margin=0.1)
    sc = solved("semiclosure", RECT, edges=[0, 1, 2, 3], margin=0.1)
    assert fc.check.agrees and sc.check.agrees
    assert fc.objective.value >= sc.objective.value * (1 - 1e-7)
    assert fc.objective.value > 1.2 * sc.objective.value  # a push at a corner needs real torque
    G = np.zeros(2)
    assert lp_value(fc.fingers, G, G, np.linspace(0, 2 * np.pi, 48, endpoint=False)) <= fc.objective.value


@pytest.mark.parametrize("part, edges", [(RECT, [0, 1, 2, 3]), (HEX, [0, 2, 3, 5]),
                                         pytest.param(HEX, [0, 1, 3, 4], marks=pytest.mark.slow)])
def test_load_point_at_the_centre_of_a_symmetric_part_is_semiclosure(part, edges):
    """Centrally symmetric part, G at its centre, load_points = [G]: exactly the semiclosure problem, flat
    grips included (edges 0-3: four fingers through G, F = sqrt 2 by semiclosure's primal game)."""
    fc = solved("form-closure", part, edges=edges, load_points=[[0.0, 0.0]], margin=0.1)
    sc = solved("semiclosure", part, edges=edges, margin=0.1)
    assert fc.check.agrees and sc.check.agrees and sc.status == "optimal"
    assert fc.objective.value == pytest.approx(sc.objective.value, rel=1e-6)


def test_no_random_grip_beats_the_certificates_lower_end():
    """The bisection's lower end is a bound over the whole box: 1000 random grips priced in closed form
    (torques about every hull vertex), half of them near the certificate's grip, never beat it."""
    from optigrip.formulations.form_closure import certificate
    from optigrip.formulations.semiclosure.search import quadruple

    prob = make_problem("form-closure", HEX, edges=[0, 2, 3, 5])
    q = quadruple(prob.polygon, prob.center, (0, 2, 3, 5))
    lo, hi = q.torque_box
    shift = certificate.shifts(q.directions, prob.center, HEX)
    certs = [certificate.certify(q.directions, lo, hi, shift, s) for s in (1, -1)]
    lower = min(c.lower for c in certs)
    rng = np.random.default_rng(3)
    best = min(certs, key=lambda c: c.upper)
    from optigrip.formulations.form_closure.solver import fractions

    star = fractions(q, best.torques)
    at = np.vstack([rng.uniform(0, 1, size=(500, 4)), np.clip(star + rng.normal(0, 0.02, size=(500, 4)), 0, 1)])
    maps = [certificate.maps(q.directions, s, "total") for s in (1, -1)]
    vals = [min(np.max(certificate.values_by_maps(*m, q.torques(a), shift)) for m in maps) for a in at]
    assert min(vals) >= lower * (1 - 1e-9)
    assert best.upper <= lower * (1 + 1e-6)


def test_bad_load_point_names_the_key():
    with pytest.raises(InputError) as err:
        make_problem("form-closure", HEX, load_points=[[5.0, 0.0]])
    assert "load_points[0]" in str(err.value)
    with pytest.raises(InputError):
        make_problem("form-closure", HEX, load_points=[])


@pytest.mark.slow
def test_demo_plate():
    """The bundled demo: certified search, the worst of the four corners, the table per point."""
    problem, r = solve_file("general-form-closure-plate.yaml")
    assert r.status == "optimal" and r.check.agrees
    ex = r.extras
    assert len(ex.load_points) == 4 and not ex.given_points
    assert max(p.value for p in ex.load_points) == pytest.approx(r.objective.value, rel=1e-6)
    assert ex.worst_point in [p.point for p in ex.load_points]
    assert r.check.lower <= r.objective.value <= r.check.lower * (1 + 1e-6)
    assert "| load point |" in ex.table()


@pytest.mark.slow
def test_dense_primal_lp_confirms_the_value_at_every_load_point():
    """At the answer: the LP over 360 force directions at every hull vertex reaches the value (within
    the sampling), and random points inside the part never exceed it."""
    verts = np.array([[0, 0], [3, 0], [3.5, 1.2], [2, 2.5], [0.3, 2]], float)
    r = solved("form-closure", verts, margin=0.05)
    assert r.check.agrees
    G = np.asarray(make_problem("form-closure", verts).center)
    angles = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    at_vertices = [lp_value(r.fingers, G, v, angles) for v in verts[ConvexHull(verts).vertices]]
    assert max(at_vertices) <= r.objective.value * (1 + 1e-6)
    assert max(at_vertices) >= r.objective.value * (1 - 1e-3)
    rng = np.random.default_rng(0)
    inner = rng.dirichlet(np.ones(5), size=8) @ verts
    assert max(lp_value(r.fingers, G, p, angles[::4]) for p in inner) <= r.objective.value * (1 + 1e-6)


@pytest.mark.slow
def test_search_equals_exhaustive_and_invariant_under_frame():
    """The pruned best-first search's optimum equals the exhaustive one; rotating, scaling and shifting the
    part leaves the value unchanged (F is scale-free)."""
    from dataclasses import replace

    verts = np.array([[0, 0], [4, 0], [4.5, 1.0], [3, 2.2], [0.5, 1.8]], float)
    a = solved("form-closure", verts, margin=0.05)
    b = solved("form-closure", verts, replace(QUIET, exhaustive=True), margin=0.05)
    assert a.objective.value == pytest.approx(b.objective.value, rel=1e-6)
    c, s = np.cos(0.7), np.sin(0.7)
    moved = 2.5 * verts @ np.array([[c, s], [-s, c]]) + [100.0, -40.0]
    m = solved("form-closure", moved, margin=0.125)
    assert m.objective.value == pytest.approx(a.objective.value, rel=1e-6)


def test_closed_form_maps_match_semiclosures_linear_maps():
    """The torque maps of the L1 value written out here equal semiclosure's (read off at unit torques)."""
    from optigrip.formulations.form_closure.certificate import maps
    from optigrip.formulations.semiclosure.certificate import linear_maps

    rng = np.random.default_rng(5)
    for _ in range(20):
        a = rng.uniform(0, 2 * np.pi, 4)
        d = np.c_[np.cos(a), np.sin(a)]
        N, L, A = linear_maps(d, "total")
        N2, L2, A2 = maps(d, -1, "total")
        assert np.allclose(np.array(N), N2, atol=1e-14) and np.allclose(-A, A2, atol=1e-14)
        assert list(L) == list(L2)
