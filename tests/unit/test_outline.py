"""Outlines from vertex rings, WKT, GeoJSON, DXF and SVG (models/outlines): references are closed forms,
dense sampling of the true curves, or a second reader of the same part."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point
from shapely.geometry import Polygon as ShapelyPolygon

from optigrip.models.errors import InputError
from optigrip.models.spec import parse_problem
from tests.conftest import PROBLEMS_DIR

SQUARE = [[0, 0], [4, 0], [4, 4], [0, 4]]
HOLE = [[2.5, 2.5], [3.5, 2.5], [3.5, 3.5], [2.5, 3.5]]
# closed form: 4x4 square (centre (2, 2), area 16) minus the 1x1 hole (centre (3, 3), area 1)
SQUARE_HOLE_G = np.array([(16 * 2 - 3) / 15, (16 * 2 - 3) / 15])


def _problem(obj: dict, source: str = "test.yaml"):
    return parse_problem({"problem": "semiclosure", "object": obj}, source)


def _fixed(obj: dict, source: str = "test.yaml"):
    """A problem with its features fixed: no search, so a finely flattened outline stays under the limit."""
    return parse_problem({"problem": "semiclosure", "object": obj, "edges": [0, 1, 2, 3]}, source)


def _error(obj: dict, source: str = "test.yaml") -> InputError:
    with pytest.raises(InputError) as info:
        _problem(obj, source)
    return info.value


def test_closed_ring_is_the_open_ring_and_says_so():
    open_, closed = _problem({"vertices": SQUARE}), _problem({"vertices": SQUARE + [SQUARE[0]]})
    assert np.array_equal(open_.polygon.vertices, closed.polygon.vertices)
    assert closed.outline["closing_repeat_dropped"] and not open_.outline["closing_repeat_dropped"]
    assert closed.outline["vertices_read"] == 5 and closed.outline["vertices"] == 4


def test_holes_move_the_centroid_closed_form():
    for obj in ({"vertices": SQUARE, "holes": [HOLE]},
                {"wkt": "POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0), (2.5 2.5, 3.5 2.5, 3.5 3.5, 2.5 3.5, 2.5 2.5))"}):
        p = _problem(obj)
        assert np.allclose(p.center, SQUARE_HOLE_G, rtol=0, atol=1e-12 * 4)
        assert p.polygon.n == 4 and p.outline["holes"] == 1  # fingers see only the four outer edges


def test_geojson_forms_agree():
    geom = {"type": "Polygon", "coordinates": [SQUARE + [SQUARE[0]], HOLE + [HOLE[0]]]}
    forms = [geom, json.dumps(geom), {"type": "Feature", "properties": {}, "geometry": geom},
             {"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": geom, "properties": {}}]}]
    for form in forms:
        p = _problem({"geojson": form})
        assert np.array_equal(p.polygon.vertices, np.array(SQUARE, float))
        assert np.allclose(p.center, SQUARE_HOLE_G)


@pytest.mark.parametrize("obj, key, fragment", [
    ({"vertices": SQUARE, "units": "furlong"}, "object.units", "allowed: mm, cm, m, in"),
    ({"vertices": SQUARE, "wkt": "POLYGON ((0 0, 1 0, 0 1, 0 0))"}, "object", "exactly one"),
    ({}, "object", "exactly one"),
    ({"wkt": "LINESTRING (0 0, 1 1)"}, "object.wkt", "LineString"),
    ({"wkt": "POLYGON ((0 0, 1 0"}, "object.wkt", "not valid WKT"),
    ({"geojson": {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "a"}, "geometry": {"type": "Polygon", "coordinates": [SQUARE]}},
        {"type": "Feature", "properties": {"name": "b"}, "geometry": {"type": "Polygon", "coordinates": [SQUARE]}}]}},
     "object.geojson", "2 polygon features (a, b)"),
    ({"vertices": SQUARE, "holes": [[[3.5, 3.5], [4.5, 3.5], [4.5, 4.5]]]}, "object.vertices", "not strictly inside"),
    ({"vertices": SQUARE, "tolerance": 0.1}, "object.tolerance", "for .dxf and .svg"),
    ({"file": "part.step"}, "object.file", "allowed: .dxf, .svg"),
    ({"file": "missing.dxf"}, "object.file", "no such file"),
])
def test_bad_objects_name_the_key(obj, key, fragment):
    err = _error(obj)
    assert err.key == key and fragment in err.message and err.file == "test.yaml", str(err)


# --- DXF -------------------------------------------------------------------------------------------
def _dxf(path, build, units=None):
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    if units is not None:
        doc.units = units
    build(doc.modelspace())
    doc.saveas(path)
    return path


def _stadium(msp, r=10.0):
    """LINE/ARC chain, entities in scrambled order and directions: a 40 x 20 rectangle with a
    semicircular right end of radius 10 (centre (40, 10))."""
    msp.add_arc((40, 10), r, -90, 90)
    msp.add_line((0, 20), (40, 20))
    msp.add_line((0, 0), (0, 20))
    msp.add_line((40, 0), (0, 0))


def test_dxf_line_arc_chain_within_the_chordal_tolerance(tmp_path):
    _dxf(tmp_path / "s.dxf", _stadium)
    tol = 0.05
    p = _problem({"file": "s.dxf", "tolerance": tol}, str(tmp_path / "p.yaml"))
    v = p.polygon.vertices
    arc = v[v[:, 0] > 40 + 1e-9]
    assert np.allclose(np.hypot(arc[:, 0] - 40, arc[:, 1] - 10), 10, atol=1e-9)  # vertices on the true arc
    # dense sampling of the true arc: every point within tol of the polygon's boundary, and vice versa
    t = np.linspace(-np.pi / 2, np.pi / 2, 4001)
    boundary = LineString(np.vstack([v, v[:1]]))
    assert max(boundary.distance(Point(40 + 10 * np.cos(a), 10 + 10 * np.sin(a))) for a in t) <= tol * (1 + 1e-9)
    # closed form of the area: 800 + 50 pi; chords cut off at most tol x arc length
    assert 0 <= 800 + 50 * np.pi - p.polygon.area <= tol * 10 * np.pi
    assert p.outline["vertices_read"] == 4 and p.outline["tolerance"] == tol


def test_dxf_default_tolerance_is_relative_and_units_from_the_header(tmp_path):
    _dxf(tmp_path / "s.dxf", _stadium, units=5)  # cm
    p = _problem({"file": "s.dxf"}, str(tmp_path / "p.yaml"))
    assert p.outline["tolerance"] == pytest.approx(1e-3 * 50) and p.outline["units"] == "cm"
    scaled = _problem({"file": "s.dxf", "units": "mm"}, str(tmp_path / "p.yaml"))
    assert scaled.outline["units"] == "mm" and "cm" in scaled.outline["note"]  # never converted silently


def test_dxf_errors(tmp_path):
    _dxf(tmp_path / "open.dxf", lambda m: (m.add_line((0, 0), (10, 0)), m.add_line((10, 0), (10, 10))))
    err = _error({"file": "open.dxf"}, str(tmp_path / "p.yaml"))
    assert err.key == "object.file" and "not closed" in err.message and "(10, 10)" in err.message

    def two(m):
        m.add_lwpolyline([(0, 0), (1, 0), (1, 1)], close=True, dxfattribs={"layer": "A"})
        m.add_lwpolyline([(5, 0), (6, 0), (6, 1)], close=True, dxfattribs={"layer": "B"})
    _dxf(tmp_path / "two.dxf", two)
    err = _error({"file": "two.dxf"}, str(tmp_path / "p.yaml"))
    assert "several closed outlines" in err.message and "'A'" in err.message and "'B'" in err.message
    p = _problem({"file": "two.dxf", "layer": "B"}, str(tmp_path / "p.yaml"))
    assert p.polygon.vertices[:, 0].min() == 5
    err = _error({"file": "two.dxf", "layer": "C"}, str(tmp_path / "p.yaml"))
    assert err.key == "object.layer" and "'A', 'B'" in err.message
    _dxf(tmp_path / "text.dxf", lambda m: m.add_text("hi"))
    assert "no closed outline found" in _error({"file": "text.dxf"}, str(tmp_path / "p.yaml")).message


def test_relative_paths_resolve_against_the_problem_folder(tmp_path, monkeypatch):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "sq.wkt").write_text("POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0))")
    monkeypatch.chdir(PROBLEMS_DIR)  # the working folder must not matter
    p = _problem({"file": "sq.wkt"}, str(tmp_path / "parts" / "p.yaml"))
    assert p.polygon.area == 16 and p.outline["closing_repeat_dropped"]


# --- the bundled L-bracket: DXF and SVG readers against each other and the closed form -----------------
def test_l_bracket_dxf_and_svg_agree_with_the_closed_form():
    pytest.importorskip("ezdxf")
    pytest.importorskip("svgpathtools")
    from optigrip.problems.make_l_bracket import HOLE_R, chord_count, exact_area_centroid

    src = str(PROBLEMS_DIR / "x.yaml")
    dxf, svg = (_problem({"file": f, "units": "mm"}, src) for f in ("l-bracket.dxf", "l-bracket.svg"))
    assert np.allclose(dxf.polygon.vertices, svg.polygon.vertices, atol=1e-9 * 120)
    tol = 1e-3 * 120
    for p in (dxf, svg):
        assert p.outline["vertices_read"] == 7 and p.outline["holes"] == 1 and p.outline["units"] == "mm"
        assert p.outline["vertices"] == 6 + chord_count(tol)  # 6 corners, the fillet's corner → its chords
        area, g = exact_area_centroid()
        # flattening only removes area near curves: fillet chords + hole chords, each within tol x arc length
        solid = ShapelyPolygon(p.polygon.vertices, [h for h in p.polygon.holes]).area
        lost = tol * (6 * np.pi / 2 + 2 * np.pi * HOLE_R)
        assert abs(solid - area) <= lost
        # G = (A g - sum a_i c_i) / (A - sum a_i): it moves by at most |dA| x (largest |c_i - g|) / (A - |dA|)
        assert np.linalg.norm(p.center - g) <= lost * math.hypot(120, 80) / (area - lost)
    assert "OUTLINE" in str(_error({"file": "l-bracket.dxf", "layer": "X"}, src))


def test_svg_bezier_within_the_chordal_tolerance(tmp_path):
    pytest.importorskip("svgpathtools")
    (tmp_path / "b.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
                                    '<path id="p" d="M 0 100 L 100 100 L 100 50 C 70 0 30 0 0 50 Z"/></svg>')
    tol = 0.02
    p = _fixed({"file": "b.svg", "tolerance": tol}, str(tmp_path / "p.yaml"))
    v = p.polygon.vertices
    boundary = LineString(np.vstack([v, v[:1]]))
    ctrl = np.array([[100, 50], [70, 100], [30, 100], [0, 50]], float)  # y turned up: y = 100 - y_svg
    for t in np.linspace(0, 1, 2001):
        b = ((1 - t) ** 3 * ctrl[0] + 3 * (1 - t) ** 2 * t * ctrl[1] + 3 * (1 - t) * t * t * ctrl[2]
             + t ** 3 * ctrl[3])
        assert boundary.distance(Point(*b)) <= tol * (1 + 1e-9)
    assert p.outline["vertices_read"] == 4 and p.polygon.n > 4


def test_simplify_is_reported_and_within_its_tolerance(tmp_path):
    _dxf(tmp_path / "s.dxf", _stadium)
    src = str(tmp_path / "p.yaml")
    fine = _fixed({"file": "s.dxf", "tolerance": 0.001}, src)
    simple = _fixed({"file": "s.dxf", "tolerance": 0.001, "simplify": 0.5}, src)
    o = simple.outline
    assert o["vertices_flattened"] == fine.polygon.n and o["vertices"] == simple.polygon.n < fine.polygon.n
    a, b = ShapelyPolygon(fine.polygon.vertices), ShapelyPolygon(simple.polygon.vertices)
    assert a.hausdorff_distance(b) <= 0.5 * (1 + 1e-9)
