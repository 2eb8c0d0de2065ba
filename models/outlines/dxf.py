"""DXF drawings (ezdxf): closed LWPOLYLINE/POLYLINE outlines, or LINE/ARC/SPLINE/ELLIPSE chains joined end
to end, every curve flattened to a chordal tolerance."""
from __future__ import annotations

import re
from itertools import islice
from pathlib import Path

import numpy as np

from optigrip.models.errors import InputError
from optigrip.models.outlines.limits import VertexLimit, check_tolerance
from optigrip.models.outlines.rings import Loop, Piece, chain
from optigrip.models.outlines.smooth import REFINE, Curve, arc_angles, sampled_angles

KEY = "object.file"
CURVES = ("LINE", "ARC", "CIRCLE", "ELLIPSE", "SPLINE")
POLYLINES = ("LWPOLYLINE", "POLYLINE")
#: $INSUNITS codes of the units a problem may state.
INSUNITS = {1: "in", 4: "mm", 5: "cm", 6: "m"}


def _label(e) -> str:
    return f"{e.dxftype()} #{e.dxf.handle} (layer {e.dxf.layer!r})"


_ENTITIES = re.compile(rb"\n[ \t]*2\r?\nENTITIES\r?\n(.*?)\n[ \t]*0\r?\nENDSEC", re.S)
_OUTLINE_ENTITY = re.compile(rb"\n[ \t]*0\r?\n(?:LINE|ARC|CIRCLE|ELLIPSE|SPLINE|LWPOLYLINE|POLYLINE)\r?\n")


def _fewest_vertices(path: Path) -> int:
    """A lower bound on the vertices an ASCII DXF's outline entities flatten to (one per entity), counted
    in its ENTITIES section by a regex — ezdxf takes seconds per megabyte to read a file; 0 for a binary
    DXF."""
    try:
        raw = path.read_bytes()
    except OSError:
        return 0  # ezdxf reports it, with its own words
    section = _ENTITIES.search(raw)
    return len(_OUTLINE_ENTITY.findall(b"\n" + section.group(1))) if section else 0


class _Full(Exception):
    """Flattening made more points than the vertex limit lets through."""


def _xy(points, room: int) -> np.ndarray:
    """The first points of an iterator of vertices; more than ``room`` raise :class:`_Full`."""
    xy = np.array([(p.x, p.y) for p in islice(points, room + 1)], dtype=float).reshape(-1, 2)
    if len(xy) > room:
        raise _Full
    return xy


def _flatten(e, tol: float, room: int, curves: list[Curve]) -> np.ndarray:
    """Points of one primitive entity, start to end, within ``tol`` of the curve (at most ``room``); a curve
    (not a LINE) is recorded in ``curves`` with its chords' angular errors (smooth points, issue 20 §2)."""
    kind = e.dxftype()
    if kind == "LINE":
        return _xy(iter([e.dxf.start, e.dxf.end]), max(room, 2))
    if kind in ("ARC", "CIRCLE"):
        pts = _xy(e.flattening(sagitta=tol), room)
        angles = arc_angles(pts, float(e.dxf.radius))
    else:  # ELLIPSE, SPLINE: against a finer flattening of the same curve (about √REFINE times the points)
        pts = _xy(e.flattening(distance=tol), room)
        angles = sampled_angles(pts, _xy(e.flattening(distance=tol / REFINE), int(room * REFINE)))
    closed = kind == "CIRCLE" or len(pts) > 2 and np.array_equal(pts[0], pts[-1])
    curves.append(Curve(pts[:-1] if closed else pts, angles, closed=bool(closed)))
    return pts


def _polyline_pieces(e, tol: float, room: int, curves: list[Curve]) -> list[Piece]:
    label, pieces = _label(e), []
    for v in e.virtual_entities():
        if v.dxftype() in ("LINE", "ARC"):
            pieces.append(Piece(_flatten(v, tol, room, curves), label))
            room -= len(pieces[-1].points) - 1
    return pieces


def _polyline_vertices(e) -> int:
    return len(e) if e.dxftype() == "LWPOLYLINE" else len(list(e.vertices))


def read_dxf(path: Path, tolerance: float | None, relative_default: float, layer: str | None,
             limit: VertexLimit | None = None):
    """Closed loops of ``path`` (candidates for the outline and its holes) and what was read.

    Parameters
    ----------
    path : Path
        The DXF file.
    tolerance : float or None
        Chordal tolerance (largest distance between a curve and its chords), in drawing units; None:
        ``relative_default`` times the largest side of the outline entities' bounding box.
    layer : str or None
        Read only the entities on this layer.
    limit : VertexLimit
        Flattening stops once the loops hold more vertices than it lets through.
    """
    import ezdxf

    limit = VertexLimit() if limit is None else limit
    if layer is None and _fewest_vertices(path) > limit.cap:
        raise limit.error(limit.cap, KEY, stopped=True)
    try:
        doc = ezdxf.readfile(str(path))
        msp = doc.modelspace()
    except OSError as exc:  # ezdxf's word for "no DXF structure found" (the file exists: it was resolved)
        raise InputError(f"cannot read the DXF {str(path)!r}: not a DXF file ({type(exc).__name__}); expected an "
                         "ASCII or binary DXF as AutoCAD writes it", key=KEY) from None
    except Exception as exc:  # noqa: BLE001 - ezdxf raises many types on corrupt files (binary DXF above all)
        line = re.search(r"line[: ]+(\d+)", str(exc))
        where = f" near line {line.group(1)}" if line else ""
        raise InputError(f"cannot read the DXF {str(path)!r}: not a valid DXF file{where} ({type(exc).__name__}); "
                         "expected an ASCII or binary DXF as AutoCAD writes it", key=KEY) from None
    try:
        return _read(doc, msp, path, tolerance, relative_default, layer, limit)
    except (InputError, _Full):
        raise
    except Exception as exc:  # noqa: BLE001 - a corrupt entity fails deep inside ezdxf
        raise InputError(f"cannot read the DXF {str(path)!r}: an entity holds invalid data ({type(exc).__name__}); "
                         "expected finite coordinates and well-formed entities", key=KEY) from None


def _read(doc, msp, path: Path, tolerance, relative_default: float, layer, limit: VertexLimit):
    from ezdxf import bbox

    wanted = [e for e in msp if e.dxftype() in CURVES + POLYLINES]
    if layer is not None:
        layers = sorted({e.dxf.layer for e in wanted})
        wanted = [e for e in wanted if e.dxf.layer == layer]
        if not wanted:
            raise InputError(f"no outline entities on layer {layer!r} in {path}; layers with some: "
                             f"{', '.join(map(repr, layers)) or 'none'}", key="object.layer")
    ignored = sorted({e.dxftype() for e in msp} - set(CURVES + POLYLINES))
    if not wanted:
        raise InputError(f"no closed outline found in {path}: no LWPOLYLINE, POLYLINE, LINE, ARC, CIRCLE, ELLIPSE or "
                         f"SPLINE in the model space (found: {', '.join(ignored) or 'nothing'})", key=KEY)
    box = bbox.extents(wanted)
    size = max(box.size.x, box.size.y)
    if not np.isfinite(size):
        raise InputError(f"the outline entities in {path} have non-finite coordinates", key=KEY)
    if not size > 0:
        raise InputError(f"the outline entities in {path} have zero extent", key=KEY)
    check_tolerance(tolerance, size, str(path))
    tol = tolerance if tolerance is not None else relative_default * size
    try:
        loops, loose, curves = _loops(wanted, tol, limit.cap, path)
    except _Full:
        raise limit.error(limit.cap, KEY, stopped=True) from None
    loops += chain(loose, tol, KEY, str(path))
    info = {"tolerance": float(tol), "tolerance_default": tolerance is None, "entities": len(wanted), "curves": curves,
            "file_units": INSUNITS.get(int(doc.header.get("$INSUNITS", 0) or 0))}
    if ignored:
        info["ignored_entities"] = ignored
    return loops, info


def _loops(wanted, tol: float, cap: int, path: Path) -> tuple[list[Loop], list[Piece], list[Curve]]:
    """The closed loops and the loose pieces of the outline entities, at most ``cap`` vertices in all
    (else :class:`_Full`), and the flattened curves among them."""
    loops, loose, curves, count = [], [], [], 0

    def room() -> int:
        return cap - count + 1  # each entity's last point repeats its first or meets the next one's

    for e in wanted:
        kind = e.dxftype()
        if kind in POLYLINES:
            if _polyline_vertices(e) > cap - count:
                raise _Full
            pieces = _polyline_pieces(e, tol, room(), curves)
            if not pieces:
                continue
            count += sum(len(p.points) - 1 for p in pieces)
            closed = e.closed or np.linalg.norm(pieces[0].points[0] - pieces[-1].points[-1]) <= tol
            if closed:
                for loop in chain(pieces, tol, KEY, str(path)):
                    loops.append(Loop(loop.points, read=_polyline_vertices(e), label=_label(e)))
            else:
                loose.append(Piece(np.vstack([pieces[0].points] + [p.points[1:] for p in pieces[1:]]), _label(e)))
        elif kind == "CIRCLE" or (kind == "ELLIPSE" and abs(abs(e.dxf.end_param - e.dxf.start_param)
                                                            - 2 * np.pi) < 1e-9):
            loops.append(Loop(_flatten(e, tol, room(), curves)[:-1], read=1, label=_label(e)))
            count += len(loops[-1].points)
        elif kind == "SPLINE" and e.closed:
            loops.append(Loop(_flatten(e, tol, room(), curves), read=len(e.control_points), label=_label(e)))
            count += len(loops[-1].points) - 1
        else:
            loose.append(Piece(_flatten(e, tol, room(), curves), _label(e)))
            count += len(loose[-1].points) - 1
    points = [x.points for x in loops + loose]
    if points and not all(np.isfinite(p).all() for p in points):
        raise InputError(f"the outline entities in {path} have non-finite coordinates; expected finite numbers",
                         key=KEY)
    return loops, loose, curves
