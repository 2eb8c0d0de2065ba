"""Vertices made by flattening a curve are smooth points, not corners (issue 20 §2).

References: the fillet's closed form (a 90° arc of radius 6 cut into equal chords: each chord's normal is
off the radius by half the angle it subtends), the sagitta bound acos(1 − e/r), a curve's tangents
sampled from its own parametrisation (svgpathtools' derivative, not the readers' flattening), and for the
L-bracket's optimum the fixed-contact route over every edge multiset (problems/make_l_bracket.py).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from optigrip.models.spec import parse_problem
from optigrip.pipeline import solve_problem
from tests.conftest import PROBLEMS_DIR

SRC = str(PROBLEMS_DIR / "x.yaml")


def _bracket(fmt: str, **keys):
    pytest.importorskip("ezdxf" if fmt == "dxf" else "svgpathtools")
    return parse_problem({"problem": "prehension", "friction": 0.5, **keys,
                          "object": {"file": f"l-bracket.{fmt}", "units": "mm"}}, SRC)


@pytest.mark.parametrize("fmt", ["dxf", "svg"])
def test_fillet_points_are_smooth_not_reflex(fmt):
    from optigrip.problems.make_l_bracket import R, chord_count

    p = _bracket(fmt)
    n = chord_count(1e-3 * 120)
    assert len(p.polygon.smooth) == n + 1  # the chords' n - 1 inner points and the two tangent joins
    assert p.polygon.reflex_vertices == ()  # the bracket's only concave corner is the fillet
    # each chord subtends 90°/n of the radius-R arc: its normal is off the fillet's by half of it
    half = math.pi / 2 / n / 2
    assert p.outline["angular_error"]["radians"] == pytest.approx(half, rel=1e-9)
    assert p.outline["chords"] == n
    assert math.cos(half) >= 1 - 1e-3 * 120 / R - 1e-12  # within the sagitta rule's acos(1 − e/r)


@pytest.mark.parametrize("fmt", ["dxf", "svg"])
def test_no_vertex_contact_at_a_flattening_vertex(fmt):
    p = _bracket(fmt)
    with pytest.raises(Exception, match="not reflex"):
        parse_problem({"problem": "prehension", "friction": 0.5, "object": {"file": f"l-bracket.{fmt}"},
                       "contacts": [{"vertex": sorted(p.polygon.smooth)[2]}, {"edge": 0}, {"edge": 9}]}, SRC)


def test_l_bracket_optimum_on_edges_says_it_depends_on_the_flattening():
    r = solve_problem(_bracket("dxf"))
    assert r.status == "optimal" and r.check.agrees
    assert all(f.vertex is None for f in r.fingers)
    chords = r.outline["fingers_on_chords"]
    assert chords and all(c["angular_error_degrees"] == pytest.approx(11.25) for c in chords)
    assert any("flattened curve" in w for w in r.warnings)
    assert not any("normal is undefined" in w for w in r.warnings)  # a smooth point is no corner


@pytest.mark.slow
def test_l_bracket_optimum_equals_the_fixed_edge_enumeration():
    from optigrip.problems.make_l_bracket import edge_contacts_optimum

    p = _bracket("dxf")
    r = solve_problem(p)
    ref = edge_contacts_optimum(p.polygon.vertices.tolist(), p.center.tolist(), 0.5)
    assert r.objective.value == pytest.approx(ref, rel=1e-5)


def test_dxf_circle_error_within_the_sagitta_bound(tmp_path):
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    doc.modelspace().add_circle((3.0, 4.0), 5.0)
    doc.saveas(tmp_path / "c.dxf")
    p = parse_problem({"problem": "semiclosure", "object": {"file": "c.dxf", "tolerance": 0.01}}, str(tmp_path / "p.yaml"))
    bound = math.acos(1 - 0.01 / 5.0)
    err = p.outline["angular_error"]["radians"]
    assert 0.5 * bound <= err <= bound * (1 + 1e-12)
    assert len(p.polygon.smooth) == p.polygon.n  # a circle has no corner


def test_svg_bezier_error_against_its_own_tangents(tmp_path):
    pytest.importorskip("svgpathtools")
    from svgpathtools import CubicBezier

    (tmp_path / "b.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
                                    '<path id="p" d="M 0 100 L 100 100 L 100 50 C 70 0 30 0 0 50 Z"/></svg>')
    p = parse_problem({"problem": "semiclosure", "object": {"file": "b.svg", "tolerance": 0.5}}, str(tmp_path / "p.yaml"))
    curve = CubicBezier(100 + 50j, 70 + 0j, 30 + 0j, 0 + 50j)
    v = p.polygon.vertices
    grid = np.linspace(0, 1, 20001)
    pts = curve.poly()(grid)
    worst = 0.0
    for edge, _ in p.polygon.chords:
        a, b = v[edge], v[(edge + 1) % len(v)]
        chord = (b - a) / np.linalg.norm(b - a)
        # the curve's parameters between the chord's ends (y flipped back to SVG's)
        ts = [grid[np.argmin(np.abs(pts - complex(q[0], 100 - q[1])))] for q in (a, b)]
        d = curve.poly().deriv()(np.linspace(min(ts), max(ts), 200))
        tangent = np.c_[d.real, -d.imag] / np.abs(d)[:, None]
        worst = max(worst, float(np.arccos(np.clip(np.abs(tangent @ chord), 0, 1)).max()))
    assert p.polygon.chords and worst > 0
    assert p.outline["angular_error"]["radians"] == pytest.approx(worst, rel=0.05)
    corners = [j for j in range(p.polygon.n) if p.polygon.is_corner(j)]
    assert len(corners) >= 3 and not p.polygon.reflex_vertices
