"""Ring operations shared by the outline readers: closing repeats, chaining pieces end to end,
telling the outline from its holes, and topology-preserving simplification."""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LinearRing
from shapely.geometry import Polygon as ShapelyPolygon

from optigrip.models.errors import InputError

#: Relative distance (to the ring's size) under which the last vertex counts as a repeat of the first.
CLOSE_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class Loop:
    """A closed ring as read: its points (closing repeat allowed), how many vertices the source stated
    for it, and a label that names it in messages (entity, handle, layer, path id)."""

    points: np.ndarray
    read: int
    label: str


@dataclass(frozen=True, eq=False)
class Piece:
    """An open piece of boundary (a LINE, an ARC, a flattened curve) waiting to be chained."""

    points: np.ndarray
    label: str


def _size(points: np.ndarray) -> float:
    return max(float(np.ptp(points, axis=0).max()), 1e-300) if len(points) else 1.0


def drop_closing_repeat(points: np.ndarray) -> tuple[np.ndarray, bool]:
    """The open ring and whether a closing repeat of the first vertex was dropped."""
    v = np.array(points, dtype=float)
    if len(v) > 3 and np.linalg.norm(v[0] - v[-1]) <= CLOSE_TOL * _size(v):
        return v[:-1].copy(), True
    return v, False


def _fmt(p) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"


def chain(pieces: Sequence[Piece], join_tol: float, key: str, file: str | None) -> list[Loop]:
    """Join open pieces end to end (either way round) into closed loops.

    Ends closer than ``join_tol`` meet.  A piece left over at an open end, or an end where several
    pieces meet, is an input error that says where.
    """
    pieces = list(pieces)
    starts = np.array([p.points[0] for p in pieces], dtype=float).reshape(-1, 2)
    ends = np.array([p.points[-1] for p in pieces], dtype=float).reshape(-1, 2)
    used = np.zeros(len(pieces), dtype=bool)
    loops = []
    where = f" in {file}" if file else ""
    for k, first in enumerate(pieces):
        if used[k]:
            continue
        used[k] = True
        pts, labels = [first.points], [first.label]
        start, end = first.points[0], first.points[-1]
        while np.linalg.norm(end - start) > join_tol:
            # the open end against every unused piece's two ends at once (a 1000-piece chain stays fast)
            d_start, d_end = np.linalg.norm(starts - end, axis=1), np.linalg.norm(ends - end, axis=1)
            hits = np.flatnonzero(~used & (np.minimum(d_start, d_end) <= join_tol))
            if not len(hits):
                raise InputError(f"the outline made of {', '.join(labels)}{where} is not closed: nothing continues "
                                 f"it at {_fmt(end)} (gap larger than the join tolerance {join_tol:.3g}); close "
                                 "the outline in the drawing or raise object.tolerance", key=key)
            if len(hits) > 1:
                names = ", ".join(pieces[i].label for i in hits)
                raise InputError(f"the outline branches at {_fmt(end)}{where}: {names} all continue it; keep a "
                                 "single closed outline (or select one by layer/id)", key=key)
            i = int(hits[0])
            used[i] = True
            piece = pieces[i]
            nxt = piece.points if d_start[i] <= join_tol else piece.points[::-1]
            pts.append(nxt[1:])
            labels.append(piece.label)
            end = nxt[-1]
        ring = np.vstack(pts)
        if len(pts) > 1 or np.linalg.norm(ring[-1] - ring[0]) <= join_tol:
            ring = ring[:-1]  # the end met the start: drop the duplicate
        label = labels[0] if len(labels) == 1 else f"{labels[0]} + {len(labels) - 1} more"
        loops.append(Loop(ring, read=len(labels), label=label))
    return loops


def split_outer_holes(loops: Sequence[Loop], key: str, file: str | None) -> tuple[Loop, list[Loop]]:
    """The outline (the loop containing every other) and its holes; anything else is an input error."""
    where = f" in {file}" if file else ""
    if not loops:
        raise InputError(f"no closed outline found{where}", key=key)
    shapes = []
    for loop in loops:
        if len(loop.points) < 3:
            raise InputError(f"{loop.label}{where} has fewer than 3 vertices", key=key)
        shapes.append(ShapelyPolygon(loop.points).buffer(0))
    order = sorted(range(len(loops)), key=lambda i: -shapes[i].area)
    outer = order[0]
    outside = [i for i in order[1:] if not shapes[outer].contains(shapes[i])]
    if outside:
        names = "; ".join(f"{loops[i].label} (bounds {_bounds(loops[i].points)})" for i in [outer, *outside])
        raise InputError(f"several closed outlines found{where}, not nested in one part: {names}; keep one part per "
                         "file, or select it by layer (DXF) or id (SVG)", key=key)
    holes = [loops[i] for i in order[1:]]
    return loops[outer], holes


def _bounds(points: np.ndarray) -> str:
    lo, hi = points.min(axis=0), points.max(axis=0)
    return f"{_fmt(lo)}–{_fmt(hi)}"


def check_holes(outer: Loop, holes: Sequence[Loop], key: str) -> None:
    """Holes must lie strictly inside the outline and apart from each other."""
    if not holes:
        return
    ext = drop_closing_repeat(outer.points)[0]
    rings = [drop_closing_repeat(h.points)[0] for h in holes]
    for h, ring in zip(holes, rings):
        if len(ring) < 3 or not LinearRing(ring).is_simple:
            raise InputError(f"hole {h.label} is not a simple ring of at least 3 vertices", key=key)
    if not LinearRing(ext).is_simple:
        return  # Polygon.from_vertices reports the exterior with its own message
    shell = ShapelyPolygon(ext)
    for h, ring in zip(holes, rings):
        if not shell.contains(ShapelyPolygon(ring)) or shell.exterior.intersects(LinearRing(ring)):
            raise InputError(f"hole {h.label} is not strictly inside the outline (holes may not touch or cross "
                             "the boundary that fingers use)", key=key)
    full = ShapelyPolygon(ext, rings)
    if not full.is_valid:
        raise InputError(f"the holes overlap or touch each other ({shapely.is_valid_reason(full)})", key=key)


def simplify_rings(exterior: np.ndarray, holes: Sequence[np.ndarray], tol: float):
    """shapely's topology-preserving Douglas–Peucker with tolerance ``tol``; open rings in and out."""
    shape = ShapelyPolygon(exterior, list(holes)).simplify(tol, preserve_topology=True)
    if shape.geom_type != "Polygon" or shape.is_empty or len(shape.exterior.coords) < 4:
        raise InputError(f"simplifying with tolerance {tol:g} leaves no polygon; use a smaller value",
                         key="object.simplify")
    ext = np.asarray(shape.exterior.coords)[:-1]
    if LinearRing(exterior).is_ccw != LinearRing(ext).is_ccw:  # keep the user's orientation
        ext = ext[::-1]
    return ext.copy(), [np.asarray(r.coords)[:-1].copy() for r in shape.interiors]
