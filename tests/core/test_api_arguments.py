"""The library API checks its arguments at the boundary (issue 18, §6): a TypeError or InputError that names
the argument and what is accepted; numpy numbers accepted wherever Python numbers are; complex refused;
``from_polygon`` keeps a shapely polygon's holes.

Reference centres of mass are closed forms (a square minus a square) or an area-weighted sum computed
here from the triangles of a fan, never the code under test.
"""
from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import Polygon as ShapelyPolygon

import optigrip
from optigrip.models.errors import InputError
from tests.conftest import PROBLEMS_DIR

TRIANGLE = [[0, 0], [3, 0], [1, 2]]
CASE1 = PROBLEMS_DIR / "fourth-finger-case1.yaml"


@pytest.fixture(scope="module")
def triangle():
    return optigrip.from_polygon(TRIANGLE, "prehension", friction=0.5)


@pytest.mark.parametrize("call, argument", [
    (lambda: optigrip.solve(None), "problem"),
    (lambda: optigrip.solve(123), "problem"),
    (lambda: optigrip.solve(b"problems/x.yaml"), "problem"),
    (lambda: optigrip.load(123), "path"),
    (lambda: optigrip.load(None), "path"),
    (lambda: optigrip.load(CASE1, allow_outside="yes"), "allow_outside"),
    (lambda: optigrip.loads(b"problem: prehension"), "text"),
    (lambda: optigrip.loads("problem: prehension", source=3), "source"),
    (lambda: optigrip.from_dict([("problem", "prehension")]), "data"),
    (lambda: optigrip.from_polygon("POLYGON ((0 0, 1 0, 0 1, 0 0))", "prehension"), "polygon"),
    (lambda: optigrip.from_polygon(None, "prehension"), "polygon"),
    (lambda: optigrip.from_polygon(TRIANGLE, 7), "problem"),
])
def test_a_wrong_type_is_a_type_error_naming_the_argument(call, argument):
    with pytest.raises(TypeError) as info:
        call()
    message = str(info.value)
    assert repr(argument) in message and "must be" in message, message
    assert info.traceback[-1].path.name == "api.py"  # raised at the boundary, not deep inside pathlib


@pytest.mark.parametrize("top, error", [(-1, InputError), (0, InputError), (True, TypeError), (2.5, TypeError),
                                        ("5", TypeError), (None, TypeError)])
def test_top_is_an_integer_of_at_least_one(triangle, top, error):
    with pytest.raises(error) as info:
        optigrip.solve(triangle, top=top)
    assert "top" in str(info.value) and "≥ 1" in str(info.value)


@pytest.mark.parametrize("keys, argument", [({"solver": 3}, "solver"), ({"options": [1]}, "options"),
                                            ({"progress": "bar"}, "progress"), ({"exhaustive": "no"}, "exhaustive")])
def test_other_solve_arguments_are_checked(triangle, keys, argument):
    with pytest.raises(TypeError, match=repr(argument)):
        optigrip.solve(triangle, **keys)


def test_numpy_integers_are_accepted_like_numpy_floats(triangle):
    """The same answer for a numpy integer ``top`` and coordinates as for Python ints and floats."""
    as_int = optigrip.from_polygon(np.array(TRIANGLE, dtype=np.int64), "prehension", friction=np.float64(0.5))
    as_f32 = optigrip.from_polygon(np.array(TRIANGLE, dtype=np.float32), "prehension", friction=0.5)
    for p in (as_int, as_f32):
        np.testing.assert_array_equal(p.polygon.vertices, triangle.polygon.vertices)
        np.testing.assert_array_equal(p.center, triangle.center)
    square = np.array([[0, 0], [3, 0], [3, 2], [0, 2]], dtype=np.int32)
    p = optigrip.from_dict({"problem": "semiclosure", "object": {"vertices": square},
                            "edges": np.array([0, 1, 2, 3], dtype=np.int64)})
    assert p.spec.edges == (0, 1, 2, 3)
    p = optigrip.from_polygon(square, "semiclosure", edges=[np.int64(0), np.int16(1), 2, 3],
                              center_of_mass=np.array([1, 1], dtype=np.int64))
    assert p.center.tolist() == [1.0, 1.0]
    assert optigrip.solve(triangle, top=np.int64(1)).status == optigrip.solve(triangle, top=1).status == "optimal"


@pytest.mark.parametrize("call", [
    lambda: optigrip.from_polygon(np.array(TRIANGLE, dtype=complex), "prehension", friction=0.5),
    lambda: optigrip.from_polygon([[0, 0], [3, 0], [1, 2j]], "prehension", friction=0.5),
    lambda: optigrip.from_dict({"problem": "prehension", "friction": 0.5,
                                "object": {"vertices": [[0, 0], [3 + 0j, 0], [1, 2]]}}),
    lambda: optigrip.from_dict({"problem": "prehension", "friction": np.complex128(0.5),
                                "object": {"vertices": TRIANGLE}}),
])
def test_complex_numbers_are_refused_not_cast(call):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # today: a ComplexWarning and the imaginary part dropped
        with pytest.raises(TypeError, match="complex"):
            call()


def _fan_centroid(rings) -> np.ndarray:
    """Area-weighted centroid of the region bounded by ``rings`` (exterior counter-clockwise, holes
    clockwise): the sum over fan triangles (0, p_i, p_i+1) of their signed area times their centroid."""
    total, moment = 0.0, np.zeros(2)
    for ring in rings:
        r = np.asarray(ring, dtype=float)
        for a, b in zip(r, np.roll(r, -1, axis=0)):
            area = 0.5 * (a[0] * b[1] - a[1] * b[0])
            total += area
            moment += area * (a + b) / 3.0
    return moment / total


def test_from_polygon_keeps_the_holes():
    outer = [(0, 0), (6, 0), (6, 4), (0, 4)]
    holes = [[(1, 1), (1, 2), (2, 2), (2, 1)], [(4, 2.5), (4, 3.5), (5, 3.5), (5, 2.5)]]
    shape = ShapelyPolygon(outer, holes)
    from_shape = optigrip.from_polygon(shape, "semiclosure", edges=[0, 1, 2, 3])
    from_wkt = optigrip.from_dict({"problem": "semiclosure", "edges": [0, 1, 2, 3], "object": {"wkt": shape.wkt}})
    np.testing.assert_allclose(from_shape.center, from_wkt.center, rtol=0, atol=1e-12 * 6)
    assert len(from_shape.polygon.holes) == 2
    # closed form: 6x4 (area 24, centre (3, 2)) minus 1x1 at (1.5, 1.5) minus 1x1 at (4.5, 3)
    closed = (24 * np.array([3, 2]) - np.array([1.5, 1.5]) - np.array([4.5, 3.0])) / 22
    np.testing.assert_allclose(from_shape.center, closed, rtol=0, atol=1e-12 * 6)
    np.testing.assert_allclose(from_shape.center, _fan_centroid([outer, *holes]), rtol=0, atol=1e-12 * 6)
    assert not np.allclose(from_shape.center, [3, 2])  # the holes move it: this test can fail


def test_from_polygon_refuses_a_multipolygon():
    from shapely.geometry import MultiPolygon

    two = MultiPolygon([ShapelyPolygon(TRIANGLE), ShapelyPolygon([(5, 5), (6, 5), (6, 6)])])
    with pytest.raises(TypeError, match="MultiPolygon"):
        optigrip.from_polygon(two, "prehension", friction=0.5)
