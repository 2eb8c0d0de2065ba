"""DXF drawings (ezdxf): closed LWPOLYLINE/POLYLINE outlines, or LINE/ARC/SPLINE/ELLIPSE chains joined end
to end, every curve flattened to a chordal tolerance."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from optigrip.models.errors import InputError
from optigrip.models.outlines.rings import Loop, Piece, chain
from optigrip.models.outlines.smooth import REFINE, Curve, arc_angles, sampled_angles

KEY = "object.file"
CURVES = ("LINE", "ARC", "CIRCLE", "ELLIPSE", "SPLINE")
POLYLINES = ("LWPOLYLINE", "POLYLINE")
#: $INSUNITS codes of the units a problem may state.
INSUNITS = {1: "in", 4: "mm", 5: "cm", 6: "m"}


def _label(e) -> str:
    return f"{e.dxftype()} #{e.dxf.handle} (layer {e.dxf.layer!r})"


def _xy(points) -> np.ndarray:
    return np.array([(p.x, p.y) for p in points], dtype=float)


def _flatten(e, tol: float, curves: list[Curve]) -> np.ndarray:
    """Points of one primitive entity, start to end, within ``tol`` of the curve; a curve (not a LINE)
    is recorded in ``curves`` with its chords' angular errors (smooth points, issue 20 §2)."""
    kind = e.dxftype()
    if kind == "LINE":
        return _xy([e.dxf.start, e.dxf.end])
    if kind in ("ARC", "CIRCLE"):
        pts = _xy(e.flattening(sagitta=tol))
        angles = arc_angles(pts, float(e.dxf.radius))
    else:  # ELLIPSE, SPLINE: against a finer flattening of the same curve
        pts = _xy(e.flattening(distance=tol))
        angles = sampled_angles(pts, _xy(e.flattening(distance=tol / REFINE)))
    closed = kind == "CIRCLE" or len(pts) > 2 and np.array_equal(pts[0], pts[-1])
    curves.append(Curve(pts[:-1] if closed else pts, angles, closed=bool(closed)))
    return pts


def _polyline_pieces(e, tol: float, curves: list[Curve]) -> list[Piece]:
    label = _label(e)
    return [Piece(_flatten(v, tol, curves), label) for v in e.virtual_entities() if v.dxftype() in ("LINE", "ARC")]


def _polyline_vertices(e) -> int:
    return len(e) if e.dxftype() == "LWPOLYLINE" else len(list(e.vertices))


def read_dxf(path: Path, tolerance: float | None, relative_default: float, layer: str | None):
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
    """
    import ezdxf
    from ezdxf import bbox

    try:
        doc = ezdxf.readfile(str(path))
    except (OSError, ezdxf.DXFError) as exc:
        raise InputError(f"cannot read the DXF {str(path)!r} ({type(exc).__name__}: {exc})", key=KEY) from None
    msp = doc.modelspace()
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
    if not size > 0:
        raise InputError(f"the outline entities in {path} have zero extent", key=KEY)
    tol = tolerance if tolerance is not None else relative_default * size

    loops, loose, curves = [], [], []
    for e in wanted:
        kind = e.dxftype()
        if kind in POLYLINES:
            pieces = _polyline_pieces(e, tol, curves)
            if not pieces:
                continue
            closed = e.closed or np.linalg.norm(pieces[0].points[0] - pieces[-1].points[-1]) <= tol
            if closed:
                for loop in chain(pieces, tol, KEY, str(path)):
                    loops.append(Loop(loop.points, read=_polyline_vertices(e), label=_label(e)))
            else:
                loose.append(Piece(np.vstack([pieces[0].points] + [p.points[1:] for p in pieces[1:]]), _label(e)))
        elif kind == "CIRCLE" or (kind == "ELLIPSE" and abs(abs(e.dxf.end_param - e.dxf.start_param)
                                                            - 2 * np.pi) < 1e-9):
            loops.append(Loop(_flatten(e, tol, curves)[:-1], read=1, label=_label(e)))
        elif kind == "SPLINE" and e.closed:
            loops.append(Loop(_flatten(e, tol, curves), read=len(e.control_points), label=_label(e)))
        else:
            loose.append(Piece(_flatten(e, tol, curves), _label(e)))
    loops += chain(loose, tol, KEY, str(path))
    info = {"tolerance": float(tol), "tolerance_default": tolerance is None, "entities": len(wanted), "curves": curves,
            "file_units": INSUNITS.get(int(doc.header.get("$INSUNITS", 0) or 0))}
    if ignored:
        info["ignored_entities"] = ignored
    return loops, info
