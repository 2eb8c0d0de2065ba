"""SVG drawings (svgpathtools): closed paths (and the shapes svgpathtools turns into paths) with their
transforms applied, curves flattened to a chordal tolerance, the y axis turned to point up."""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from optigrip.models.errors import InputError
from optigrip.models.outlines.rings import Loop, Piece, chain
from optigrip.models.outlines.smooth import REFINE, Curve, arc_angles, sampled_angles

KEY = "object.file"
_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?:px)?\s*$")


def _dist_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = 0.0 if not ab.any() else float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def _bezier(ctrl: np.ndarray, tol: float, depth: int = 0) -> list[np.ndarray]:
    """End points of chords within ``tol`` of a Bézier curve (start point excluded).

    A Bézier curve lies in the convex hull of its control points, so once every control point is
    within ``tol`` of the chord the whole curve is; otherwise split it in two (de Casteljau).
    """
    a, b = ctrl[0], ctrl[-1]
    if depth >= 30 or all(_dist_to_segment(c, a, b) <= tol for c in ctrl[1:-1]):
        return [b]
    left, right, pts = [ctrl[0]], [ctrl[-1]], ctrl
    while len(pts) > 1:
        pts = 0.5 * (pts[:-1] + pts[1:])
        left.append(pts[0])
        right.append(pts[-1])
    return _bezier(np.array(left), tol, depth + 1) + _bezier(np.array(right[::-1]), tol, depth + 1)


def _arc(seg, tol: float) -> list[np.ndarray]:
    """Chord end points of an elliptical arc: the sagitta of the tightest curvature kept below ``tol``."""
    rx, ry = abs(seg.radius.real), abs(seg.radius.imag)
    r = max(rx * rx / max(ry, 1e-300), ry * ry / max(rx, 1e-300))
    sweep = math.radians(abs(seg.delta))
    step = 2 * math.acos(max(-1.0, 1 - tol / r)) if r > tol else math.pi
    n = max(1, math.ceil(sweep / step))
    return [np.array([seg.point(k / n).real, seg.point(k / n).imag]) for k in range(1, n + 1)]


def _c(z: complex) -> np.ndarray:
    return np.array([z.real, z.imag])


def _flatten(subpath, tol: float, spans: list | None = None) -> np.ndarray:
    """The subpath's points; each curve segment's ``(first, last, chord errors)`` index span is appended to
    ``spans`` (its chords measured against a finer flattening: smooth points, issue 20 §2)."""
    from svgpathtools import Arc, CubicBezier, Line, QuadraticBezier

    pts = [_c(subpath.start)]
    for seg in subpath:
        first = len(pts) - 1
        if isinstance(seg, Line):
            pts.append(_c(seg.end))
            continue
        if isinstance(seg, (QuadraticBezier, CubicBezier)):
            ctrl = np.array([_c(z) for z in seg.bpoints()])
            pts += _bezier(ctrl, tol)
            dense = [ctrl[0], *_bezier(ctrl, tol / REFINE)]
        elif isinstance(seg, Arc):
            pts += _arc(seg, tol)
            dense = [pts[first], *_arc(seg, tol / REFINE)]
        else:  # pragma: no cover - svgpathtools has only these four
            raise InputError(f"unsupported SVG segment {type(seg).__name__}", key=KEY)
        if spans is not None:
            chord_pts = np.array(pts[first:])
            circle = isinstance(seg, Arc) and math.isclose(abs(seg.radius.real), abs(seg.radius.imag), rel_tol=1e-12)
            angles = (arc_angles(chord_pts, abs(seg.radius.real)) if circle
                      else sampled_angles(chord_pts, np.array(dense)))
            spans.append((first, len(pts) - 1, angles))
    return np.array(pts)


def _height(root) -> tuple[float | None, str]:
    """The y that maps to 0 when the axis is turned up (viewBox bottom, else height), and how."""
    vb = root.get("viewBox")
    if vb:
        parts = [float(x) for x in re.split(r"[\s,]+", vb.strip()) if x]
        if len(parts) == 4:
            return parts[1] + parts[3], "viewBox bottom"
    m = _NUMBER.match(root.get("height") or "")
    return (float(m.group(1)), "height") if m else (0.0, "y = 0")


def read_svg(path: Path, tolerance: float | None, relative_default: float, element_id: str | None):
    """Closed loops of ``path`` (candidates for the outline and its holes) and what was read.

    ``tolerance`` is the chordal tolerance in SVG user units (None: ``relative_default`` times the
    largest side of the paths' bounding box); ``element_id`` reads only the element with that id.
    """
    from xml.etree.ElementTree import ParseError

    from svgpathtools import Document

    try:
        doc = Document(str(path))
        paths = doc.paths()
    except (OSError, ParseError, ValueError, IndexError) as exc:
        raise InputError(f"cannot read the SVG {str(path)!r} ({type(exc).__name__}: {exc})", key=KEY) from None
    named = [(p, getattr(p, "element", None)) for p in paths if len(p)]
    if element_id is not None:
        ids = sorted(str(el.get("id")) for _, el in named if el is not None and el.get("id"))
        named = [(p, el) for p, el in named if el is not None and el.get("id") == element_id]
        if not named:
            raise InputError(f"no path with id {element_id!r} in {path}; ids here: {', '.join(ids) or 'none'}",
                             key="object.id")
    if not named:
        raise InputError(f"no closed outline found in {path}: it holds no path or shape", key=KEY)
    boxes = np.array([p.bbox() for p, _ in named])  # xmin, xmax, ymin, ymax
    size = max(boxes[:, 1].max() - boxes[:, 0].min(), boxes[:, 3].max() - boxes[:, 2].min())
    if not size > 0:
        raise InputError(f"the paths in {path} have zero extent", key=KEY)
    tol = tolerance if tolerance is not None else relative_default * size
    top, how = _height(doc.tree.getroot())

    loops, loose, curves = [], [], []
    for k, (p, el) in enumerate(named):
        tag = el.tag.rsplit("}", 1)[-1] if el is not None else "path"
        name = f"<{tag} id={el.get('id')!r}>" if el is not None and el.get("id") else f"<{tag}> #{k}"
        subs = p.continuous_subpaths()
        for j, sub in enumerate(subs):
            label = name if len(subs) == 1 else f"{name} subpath {j}"
            spans: list = []
            pts = _flatten(sub, tol, spans)
            pts[:, 1] = top - pts[:, 1]
            curves += [Curve(pts[a:b + 1].copy(), angles) for a, b, angles in spans]
            if np.linalg.norm(pts[0] - pts[-1]) <= tol:
                loops.append(Loop(pts[:-1], read=len(sub), label=label))
            else:
                loose.append(Piece(pts, label))
    loops += chain(loose, tol, KEY, str(path))
    info = {"tolerance": float(tol), "tolerance_default": tolerance is None, "curves": curves,
            "y_axis": f"up: y = {top:g} - y_svg ({how})"}
    return loops, info
