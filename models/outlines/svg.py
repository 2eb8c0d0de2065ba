"""SVG drawings (svgpathtools): closed paths (and the shapes svgpathtools turns into paths) with their
transforms applied, curves flattened to a chordal tolerance, the y axis turned to point up."""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from optigrip.models.errors import InputError
from optigrip.models.outlines.limits import VertexLimit, check_tolerance
from optigrip.models.outlines.rings import Loop, Piece, chain
from optigrip.models.outlines.smooth import REFINE, Curve, arc_angles, sampled_angles

KEY = "object.file"
_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?:px)?\s*$")


class _Full(Exception):
    """Flattening made more points than the vertex limit lets through."""


def _dist_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = 0.0 if not ab.any() else float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def _bezier(ctrl: np.ndarray, tol: float, room: int) -> list[np.ndarray]:
    """End points of chords within ``tol`` of a Bézier curve (start point excluded), at most ``room``.

    A Bézier curve lies in the convex hull of its control points, so once every control point is
    within ``tol`` of the chord the whole curve is; otherwise split it in two (de Casteljau).  More than
    ``room`` points raise :class:`_Full`.
    """
    out, todo = [], [(ctrl, 0)]
    while todo:  # depth first, left half first: the points come out in order
        part, depth = todo.pop()
        a, b = part[0], part[-1]
        if depth >= 30 or all(_dist_to_segment(c, a, b) <= tol for c in part[1:-1]):
            out.append(b)
            if len(out) > room:
                raise _Full
            continue
        left, right, pts = [part[0]], [part[-1]], part
        while len(pts) > 1:
            pts = 0.5 * (pts[:-1] + pts[1:])
            left.append(pts[0])
            right.append(pts[-1])
        todo += [(np.array(right[::-1]), depth + 1), (np.array(left), depth + 1)]
    return out


def _arc(seg, tol: float, room: int) -> list[np.ndarray]:
    """Chord end points of an elliptical arc: the sagitta of the tightest curvature kept below ``tol``;
    more than ``room`` raise :class:`_Full` before any is made."""
    rx, ry = abs(seg.radius.real), abs(seg.radius.imag)
    r = max(rx * rx / max(ry, 1e-300), ry * ry / max(rx, 1e-300))
    sweep = math.radians(abs(seg.delta))
    # 2 acos(1 - tol / r), written so that it stays accurate (and > 0) when tol / r is below round-off
    step = 4 * math.asin(math.sqrt(tol / r / 2)) if r > tol else math.pi
    n = max(1, math.ceil(sweep / step)) if step > 0 else 1  # step 0: flat to within 1e-300 of its radius
    if n > room:
        raise _Full
    return [np.array([seg.point(k / n).real, seg.point(k / n).imag]) for k in range(1, n + 1)]


def _c(z: complex) -> np.ndarray:
    return np.array([z.real, z.imag])


def _flatten(subpath, tol: float, room: int, spans: list | None = None) -> np.ndarray:
    """The points of one subpath, at most ``room`` of them (else :class:`_Full`); each curve segment's
    ``(first, last, chord errors)`` index span is appended to ``spans`` (its chords measured against a
    finer flattening, about √REFINE times the points: smooth points, issue 20 §2)."""
    from svgpathtools import Arc, CubicBezier, Line, QuadraticBezier

    pts = [_c(subpath.start)]
    fine = int(room * REFINE)
    for seg in subpath:
        left = room - len(pts)
        first = len(pts) - 1
        if isinstance(seg, Line):
            pts.append(_c(seg.end))
            if len(pts) > room:
                raise _Full
            continue
        if isinstance(seg, (QuadraticBezier, CubicBezier)):
            ctrl = np.array([_c(z) for z in seg.bpoints()])
            pts += _bezier(ctrl, tol, left)
            dense = [ctrl[0], *_bezier(ctrl, tol / REFINE, fine)] if spans is not None else []
        elif isinstance(seg, Arc):
            pts += _arc(seg, tol, left)
            dense = [pts[first], *_arc(seg, tol / REFINE, fine)] if spans is not None else []
        else:  # pragma: no cover - svgpathtools has only these four
            raise InputError(f"unsupported SVG segment {type(seg).__name__}", key=KEY)
        if len(pts) > room:
            raise _Full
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


#: Shape attributes that SVG requires to be ≥ 0 (a negative one is an error in the SVG specification).
_SIZES = {"rect": ("width", "height", "rx", "ry"), "circle": ("r",), "ellipse": ("rx", "ry")}


def _check_sizes(root, path: Path) -> None:
    """Refuse a shape whose size is negative or not finite (SVG does not draw it; it is no outline)."""
    for k, el in enumerate(root.iter()):
        tag = _tag(el)
        for attr in _SIZES.get(tag, ()):
            m = _NUMBER.match(el.get(attr) or "0")
            value = float(m.group(1)) if m else None
            if value is not None and not (math.isfinite(value) and value >= 0):
                raise InputError(f"the <{tag}> element #{k} in {path} has a negative or non-finite {attr}; SVG "
                                 "allows sizes ≥ 0: fix the drawing", key=KEY)


#: The elements svgpathtools turns into paths.
_SHAPES = ("path", "polygon", "polyline", "rect", "circle", "ellipse", "line")
_NUMBERS = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_COMMANDS = re.compile(r"[LHVCSQTAZlhvcsqtaz]")


def _tag(el) -> str:
    return el.tag.rsplit("}", 1)[-1] if isinstance(el.tag, str) else ""


def _fewest_vertices(el) -> int:
    """A lower bound on the vertices an element flattens to, from its text alone (C-speed regexes): each
    path command but a move, and every 7 numbers (an arc's), start at least one segment; a polygon has a
    vertex per number pair."""
    tag = _tag(el)
    if tag == "path":
        d = el.get("d") or ""
        return max(len(_COMMANDS.findall(d)), len(_NUMBERS.findall(d)) // 7)
    if tag in ("polygon", "polyline"):
        return max(0, len(_NUMBERS.findall(el.get("points") or "")) // 2 - 1)
    return 1


def _elements(root, element_id: str | None) -> list:
    return [el for el in root.iter() if _tag(el) in _SHAPES and (element_id is None or el.get("id") == element_id)]


def _parse(path: Path, element_id: str | None, limit: VertexLimit):
    """The document and the paths of its shapes (only the one with ``element_id`` when given); anything
    svgpathtools cannot read exactly as drawn is an input error that says what kind of thing is wrong,
    never the file's text.  A drawing whose text alone shows more vertices than ``limit`` lets through is
    refused before svgpathtools parses its paths (seconds per megabyte)."""
    import warnings
    from xml.etree.ElementTree import ParseError

    from svgpathtools import Document

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a skipped piece would change the geometry drawn
            warnings.simplefilter("ignore", DeprecationWarning)
            doc = Document(str(path), strict_transform_parsing=True)
            root = doc.tree.getroot()
            _check_sizes(root, path)
            if sum(_fewest_vertices(el) for el in _elements(root, element_id)) > limit.cap:
                raise limit.error(limit.cap, KEY, stopped=True)
            if element_id is None:
                return doc, doc.paths()
            return doc, doc.paths(path_filter=lambda el: el.get("id") == element_id)
    except InputError:
        raise
    except ParseError as exc:
        line, col = exc.position
        raise InputError(f"cannot read the SVG {str(path)!r}: not well-formed XML at line {line}, column {col + 1}",
                         key=KEY) from None
    except OSError as exc:
        raise InputError(f"cannot read the SVG {str(path)!r} ({type(exc).__name__})", key=KEY) from None
    except Exception as exc:  # noqa: BLE001 - svgpathtools raises many types on hostile data
        what = "a transform attribute" if "transform" in str(exc).lower() else "a path, shape or attribute"
        raise InputError(f"cannot read the SVG {str(path)!r}: {what} is not valid SVG ({type(exc).__name__}); "
                         "expected numbers and path commands as SVG 1.1 defines them", key=KEY) from None


def read_svg(path: Path, tolerance: float | None, relative_default: float, element_id: str | None,
             limit: VertexLimit | None = None):
    """Closed loops of ``path`` (candidates for the outline and its holes) and what was read.

    ``tolerance`` is the chordal tolerance in SVG user units (None: ``relative_default`` times the
    largest side of the paths' bounding box); ``element_id`` reads only the element with that id;
    flattening stops once the loops hold more vertices than ``limit`` lets through.
    """
    limit = VertexLimit() if limit is None else limit
    doc, paths = _parse(path, element_id, limit)
    named = [(p, getattr(p, "element", None)) for p in paths if len(p)]
    if element_id is not None:
        named = [(p, el) for p, el in named if el is not None and el.get("id") == element_id]
        if not named:
            ids = sorted(str(el.get("id")) for el in _elements(doc.tree.getroot(), None) if el.get("id"))
            raise InputError(f"no path with id {element_id!r} in {path}; ids here: {', '.join(ids) or 'none'}",
                             key="object.id")
    if not named:
        raise InputError(f"no closed outline found in {path}: it holds no path or shape", key=KEY)
    try:
        boxes = np.array([p.bbox() for p, _ in named], dtype=float)  # xmin, xmax, ymin, ymax
        top, how = _height(doc.tree.getroot())
    except (ValueError, OverflowError, ZeroDivisionError, TypeError):
        raise InputError(f"the SVG {str(path)!r} has paths or a viewBox/height with invalid numbers; expected "
                         "finite numbers", key=KEY) from None
    size = max(boxes[:, 1].max() - boxes[:, 0].min(), boxes[:, 3].max() - boxes[:, 2].min())
    if not np.isfinite(boxes).all():
        raise InputError(f"the paths in {path} have non-finite coordinates; expected finite numbers", key=KEY)
    if not size > 0:
        raise InputError(f"the paths in {path} have zero extent", key=KEY)
    check_tolerance(tolerance, size, str(path))
    tol = tolerance if tolerance is not None else relative_default * size
    if not math.isfinite(top):
        raise InputError(f"the SVG {str(path)!r} has a non-finite viewBox or height", key=KEY)

    loops, loose, curves, count = [], [], [], 0
    for k, (p, el) in enumerate(named):
        tag = el.tag.rsplit("}", 1)[-1] if el is not None else "path"
        name = f"<{tag} id={el.get('id')!r}>" if el is not None and el.get("id") else f"<{tag}> #{k}"
        subs = p.continuous_subpaths()
        for j, sub in enumerate(subs):
            label = name if len(subs) == 1 else f"{name} subpath {j}"
            spans: list = []
            try:
                pts = _flatten(sub, tol, limit.cap - count + 1, spans)
            except _Full:
                raise limit.error(limit.cap, KEY, stopped=True) from None
            except (ValueError, OverflowError, ZeroDivisionError):
                raise InputError(f"{label} in {path} has a segment with non-finite or invalid numbers; expected "
                                 "finite coordinates and radii", key=KEY) from None
            count += len(pts) - 1  # a loop's last point repeats its first, a piece's meets the next
            if not np.isfinite(pts).all():
                raise InputError(f"{label} in {path} has non-finite coordinates; expected finite numbers", key=KEY)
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
