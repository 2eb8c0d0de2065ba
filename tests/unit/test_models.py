"""models/: polygon geometry, features, contacts and wrenches against closed forms."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon as ShapelyPolygon

from optigrip.models.polygon import Polygon
from optigrip.models.wrench import edge_contact, in_normal_cone, torque, unit_wrench
from tests.conftest import L_PLATE, random_convex_polygon


def test_square_normals_point_inward_in_both_orientations():
    ccw = Polygon.from_vertices([[0, 0], [2, 0], [2, 2], [0, 2]])
    cw = Polygon.from_vertices([[0, 0], [0, 2], [2, 2], [2, 0]])
    assert ccw.orientation == 1 and cw.orientation == -1
    assert np.allclose(ccw.inward_normal(0), [0, 1])   # bottom edge, normal up
    assert np.allclose(cw.inward_normal(0), [1, 0])    # left edge (0,0)->(0,2), normal right
    for poly in (ccw, cw):
        for i in range(4):
            mid = poly.point(i, 0.5)
            assert poly.contains(mid + 1e-3 * poly.inward_normal(i))


def test_edge_indices_follow_the_given_order():
    poly = Polygon.from_vertices([[0, 0], [0, 2], [2, 2], [2, 0]])
    assert np.allclose(poly.edge_start(1), [0, 2]) and np.allclose(poly.edge_end(1), [2, 2])
    assert np.allclose(poly.point(1, 0.25), [0.5, 2])
    assert poly.fraction_of(1, [1.5, 7]) == pytest.approx(0.75)


def test_l_plate_features():
    poly = Polygon.from_vertices(L_PLATE)
    assert poly.reflex_vertices == (3,)
    assert poly.interior_angle(3) == pytest.approx(1.5 * np.pi)
    assert poly.interior_angle(0) == pytest.approx(0.5 * np.pi)
    assert set(poly.anti_parallel_pairs) == {(0, 2), (0, 4), (1, 5), (3, 5)}
    ref = ShapelyPolygon(L_PLATE)
    assert poly.area == pytest.approx(ref.area)
    assert np.allclose(poly.centroid, [ref.centroid.x, ref.centroid.y])
    a, b = poly.vertex_normal_cone(3)
    assert np.allclose(a, [0, -1]) and np.allclose(b, [-1, 0])  # edge 2 faces down, edge 3 faces -x
    assert in_normal_cone(poly, 3, [-1, -1]) and not in_normal_cone(poly, 3, [1, -1])


def test_torque_line_matches_direct_torque():
    poly = Polygon.from_vertices(L_PLATE)
    g = poly.centroid
    for i in range(poly.n):
        tau0, tau1 = poly.torque_line(i, g)
        for at in (0.0, 0.3, 1.0):
            c = edge_contact(poly, i, at)
            assert tau0 + at * tau1 == pytest.approx(torque(c.point, c.direction, g))
            w = c.wrench(g, torque_weight=2.0)
            assert np.allclose(w, unit_wrench(c.direction, c.torque(g), 2.0))
            assert w[2] == pytest.approx(2.0 * c.torque(g))


def test_torque_sign_convention():
    # force +y at (1, 0) about the origin: tau = x*dy - y*dx = 1
    assert torque([1, 0], [0, 1], [0, 0]) == pytest.approx(1.0)
    assert torque([0, 1], [1, 0], [0, 0]) == pytest.approx(-1.0)


def test_margin_interval():
    poly = Polygon.from_vertices([[0, 0], [4, 0], [4, 1], [0, 1]])
    assert poly.fraction_interval(0, 1.0) == pytest.approx((0.25, 0.75))
    assert poly.fraction_interval(1, 0.6) is None


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(3, 9), angle=st.floats(0, 2 * np.pi),
       shift=st.tuples(st.floats(-50, 50), st.floats(-50, 50)))
def test_features_invariant_under_rigid_motion_and_reversal(seed, n, angle, shift):
    v = random_convex_polygon(np.random.default_rng(seed), n)
    c, s = np.cos(angle), np.sin(angle)
    moved = v @ np.array([[c, -s], [s, c]]).T + np.array(shift)
    a, b = Polygon.from_vertices(v), Polygon.from_vertices(moved)
    rev = Polygon.from_vertices(v[::-1])
    assert b.area == pytest.approx(a.area, rel=1e-9)
    for i in range(n):
        assert np.allclose(b.inward_normal(i), np.array([[c, -s], [s, c]]) @ a.inward_normal(i), atol=1e-9)
        j = (n - 2 - i) % n  # reversed order: edge i of v is edge n-2-i of v[::-1], traversed backwards
        assert np.allclose(rev.inward_normal(j), a.inward_normal(i), atol=1e-9)
        assert np.allclose(rev.point(j, 0.3), a.point(i, 0.7))
    assert np.allclose(rev.centroid, a.centroid)
    assert a.reflex_vertices == () and rev.reflex_vertices == ()
