"""Writes the L-bracket demo part as DXF (ezdxf) and SVG, and computes the demos' expected values.

The part: the 120 mm L-bracket [[0,0],[120,0],[120,20],[20,20],[20,80],[0,80]] with its inner corner
filleted (radius ``R`` about (20+R, 20+R)) and a round hole (radius ``HOLE_R`` at ``HOLE_C``), so both
flattening and holes matter.  Run ``python problems/make_l_bracket.py`` to rewrite the files;
``--reference`` prints the expected values from the independent route (see :func:`reference`).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
R = 6.0
HOLE_C = (10.0, 50.0)
HOLE_R = 4.0
#: the fillet runs clockwise from (20+R, 20) to (20, 20+R): bulge = -tan(90° / 4)
BULGE = -math.tan(math.pi / 8)


def exact_area_centroid() -> tuple[float, np.ndarray]:
    """Area and centroid of the true part in closed form (rectangles + fillet web − hole)."""
    parts = [(120 * 20, (60.0, 10.0)), (20 * 60, (10.0, 50.0))]
    # the fillet web: the R x R square at the corner minus the quarter disc about (20+R, 20+R)
    sq, q = R * R, math.pi * R * R / 4
    d = 4 * R / (3 * math.pi)  # quarter disc centroid offset from its centre
    web_c = ((sq * (20 + R / 2) - q * (20 + R - d)) / (sq - q), (sq * (20 + R / 2) - q * (20 + R - d)) / (sq - q))
    parts.append((sq - q, web_c))
    parts.append((-math.pi * HOLE_R ** 2, HOLE_C))
    area = sum(a for a, _ in parts)
    c = sum(a * np.array(p) for a, p in parts) / area
    return area, c


def chord_count(tol: float) -> int:
    """Chords of the 90° fillet whose sagitta R (1 - cos(θ / 2)) stays within the chordal tolerance."""
    return math.ceil((math.pi / 2) / (2 * math.acos(1 - tol / R)))


def flattened_outline(tol: float = 1e-3 * 120) -> list[list[float]]:
    """The exterior with the fillet cut into :func:`chord_count` equal chords (the reference route)."""
    n = chord_count(tol)
    arc = [[20 + R + R * math.cos(t), 20 + R + R * math.sin(t)]
           for t in np.linspace(-math.pi / 2, -math.pi, n + 1)]
    return [[0, 0], [120, 0], [120, 20], *arc, [20, 80], [0, 80]]


def write_dxf(path: Path) -> None:
    import ezdxf

    doc = ezdxf.new("R2010")
    doc.units = 4  # $INSUNITS: mm
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0, 0), (120, 0, 0), (120, 20, 0), (20 + R, 20, BULGE), (20, 20 + R, 0), (20, 80, 0),
                        (0, 80, 0)], format="xyb", close=True, dxfattribs={"layer": "OUTLINE"})
    msp.add_circle(HOLE_C, HOLE_R, dxfattribs={"layer": "OUTLINE"})
    msp.add_text("L-bracket 120 mm", dxfattribs={"layer": "NOTES", "height": 3}).set_placement((40, 50))
    doc.saveas(path)


def write_svg(path: Path) -> None:
    """SVG user units = mm; y points down, so y_svg = 80 - y."""
    def p(x, y):
        return f"{x:g} {80 - y:g}"

    d = (f"M {p(0, 0)} L {p(120, 0)} L {p(120, 20)} L {p(20 + R, 20)} A {R:g} {R:g} 0 0 1 {p(20, 20 + R)} "
         f"L {p(20, 80)} L {p(0, 80)} Z")
    path.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" width="120mm" height="80mm" viewBox="0 0 120 80">\n'
        f'  <path id="bracket" d="{d}" fill="#ccc" stroke="black" stroke-width="0.3"/>\n'
        f'  <circle id="hole" cx="{HOLE_C[0]:g}" cy="{80 - HOLE_C[1]:g}" r="{HOLE_R:g}" fill="white" '
        'stroke="black" stroke-width="0.3"/>\n'
        '</svg>\n', encoding="utf-8")


def edge_contacts_optimum(vertices, center, friction: float) -> float:
    """The prehension optimum with fingers on edges only, by solving every fixed edge multiset (three
    edges, or a pair with an anti-parallel partner) through the fixed-contact route, not the search."""
    from itertools import combinations_with_replacement

    from optigrip.models.errors import InputError
    from optigrip.models.spec import parse_problem
    from optigrip.pipeline import solve_problem

    best = math.inf
    for edges in combinations_with_replacement(range(len(vertices)), 3):
        data = {"name": "ref-edges", "problem": "prehension", "friction": friction,
                "object": {"vertices": vertices, "center_of_mass": list(center)},
                "contacts": [{"edge": e} for e in edges]}
        try:
            r = solve_problem(parse_problem(data))
        except InputError:  # three parallel forces, or a repeated edge without an anti-parallel partner
            continue
        if r.status == "optimal" and r.check.agrees:
            best = min(best, r.objective.value)
    return best


def reference() -> dict[str, float]:
    """Expected values by an independent route: the outline as plain vertices (the fillet cut into
    chords by the sagitta rule here, not by the DXF/SVG readers), the centre of mass from the closed
    form above (not the polygon's centroid, and with the true circular hole), solved by optigrip's
    ordinary vertex input.

    The fillet's chord vertices are smooth points of the true part, not corners (issue 20 §2): no finger
    holds one as a vertex contact, so the prehension reference is the best grip with every finger on an
    edge, found here by solving each edge multiset as fixed contacts (:func:`edge_contacts_optimum`)."""
    from optigrip.models.spec import parse_problem
    from optigrip.pipeline import solve_problem

    _, g = exact_area_centroid()
    out = {"prehension": edge_contacts_optimum(flattened_outline(), g.tolist(), 0.5)}
    data = {"name": "ref-semiclosure", "problem": "semiclosure",
            "object": {"vertices": flattened_outline(), "center_of_mass": g.tolist()}}
    out["semiclosure"] = solve_problem(parse_problem(data)).objective.value
    return out


if __name__ == "__main__":
    if "--reference" in sys.argv:
        print("centroid (closed form):", exact_area_centroid()[1].tolist())
        print(reference())
    else:
        write_dxf(HERE / "l-bracket.dxf")
        write_svg(HERE / "l-bracket.svg")
        print("wrote", HERE / "l-bracket.dxf", HERE / "l-bracket.svg")
