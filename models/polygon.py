"""The polygon of docs/theory.md §1: validated vertices, edges in the order given, inward normals, features."""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import LinearRing
from shapely.geometry import Polygon as ShapelyPolygon

from optigrip.models.errors import InputError
from optigrip.models.lines import EdgeMap, collinear_tolerance

#: Relative tolerance for parallelism and collinearity tests.
ANGLE_TOL = 1e-9


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _ring(points, key: str) -> np.ndarray:
    """One ring as an (n, 2) float array, checked for shape, vertex count and finiteness."""
    v = np.array(points, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2:
        raise InputError("expected a list of [x, y] pairs", key=key)
    n = len(v)
    if n < 3:
        raise InputError(f"a polygon needs at least 3 vertices, got {n}", key=key)
    if not np.all(np.isfinite(v)):
        raise InputError("coordinates must be finite numbers (no inf or nan)", key=key)
    return v


def _local_scale(v: np.ndarray) -> tuple[np.ndarray, float]:
    """The ring's bounding-box centre (its local origin) and its size (largest bbox side)."""
    lo, hi = v.min(axis=0), v.max(axis=0)
    return 0.5 * (lo + hi), float((hi - lo).max())


def _shoelace(local: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed area and area centroid of a ring given in local coordinates (near the origin)."""
    x, y = local[:, 0], local[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    c = x * yn - xn * y
    a2 = float(c.sum())
    return 0.5 * a2, np.array([((x + xn) * c).sum(), ((y + yn) * c).sum()]) / (3.0 * a2)


@dataclass(frozen=True, eq=False)
class Polygon:
    """A simple polygon in either orientation, optionally with holes.

    Edge ``i`` runs from vertex ``i`` to vertex ``i + 1 (mod n)`` of the outer ring in the order given;
    indices never change with the orientation.  Holes only count for the area and the centre of mass:
    fingers touch the outer boundary alone.  Geometry is computed in a local frame centred on the
    bounding box (``origin``), so a part far from the coordinate origin loses no precision in the
    shoelace sums.  Build it with :meth:`from_vertices`, which validates.

    Consecutive collinear edges are one line (:attr:`edge_map`): a vertex inside a straight run is not a
    corner, never reflex, and no margin is kept free at it.  ``smooth`` holds the vertices that
    flattening a curve created (arcs, splines, Béziers): they are not corners either (no vertex
    contact).  ``windows`` restricts an edge's admissible fractions (the line view of a polygon whose
    fixed fingers sit on parts of a line, :meth:`reduced`).
    """

    vertices: np.ndarray
    holes: tuple[np.ndarray, ...] = ()
    origin: np.ndarray = field(default_factory=lambda: np.zeros(2))
    smooth: frozenset[int] = frozenset()
    windows: tuple[tuple[int, float, float], ...] = ()
    chords: tuple[tuple[int, float], ...] = ()

    @classmethod
    def from_vertices(cls, vertices, holes=None, smooth=(), chords=()) -> Polygon:
        """Validate and build; raises :class:`InputError` (key ``object.vertices`` / ``object.holes``).

        Parameters
        ----------
        vertices:
            The outer ring, ``[[x, y], ...]``, each vertex once (no closing repeat), either orientation.
        holes:
            Optional sequence of rings inside the outer one; they must not touch it or each other.
        smooth:
            Indices of the vertices that flattening a curve created (not corners).
        chords:
            ``(edge, angular error)`` of the edges that are chords of a flattened curve.
        """
        key = "object.vertices"
        v = _ring(vertices, key)
        n = len(v)
        origin, scale = _local_scale(v)
        if scale <= 0.0:
            raise InputError("the polygon is degenerate: all vertices coincide", key=key)
        local = v - origin
        # closeness is relative to the part's size, never absolute (a part in nanometres is valid)
        if np.linalg.norm(local[0] - local[-1]) <= 1e-12 * scale:
            raise InputError("the last vertex repeats the first; list each vertex once (the polygon is "
                             "closed automatically)", key=key)
        for i in range(n):
            d = np.linalg.norm(local[i + 1:] - local[i], axis=1)
            close = np.flatnonzero(d <= 1e-12 * scale)
            if close.size:
                j = i + 1 + int(close[0])
                what = "zero-length edge" if j == i + 1 or (i == 0 and j == n - 1) else "repeated vertex"
                raise InputError(f"{what}: vertices {i} and {j} coincide at {v[i].tolist()}", key=key)
        # shapely's predicates run on the local coordinates too (well-conditioned for any offset)
        if not LinearRing(local).is_simple:
            raise InputError("the polygon is not simple (its edges cross or touch); give the vertices "
                             "in boundary order without self-intersection", key=key)
        shape = ShapelyPolygon(local)
        if not shape.is_valid or shape.area <= 1e-12 * scale * scale:
            reason = shapely.is_valid_reason(shape)
            raise InputError(f"the polygon is degenerate ({reason}); it must bound a region of non-zero "
                             "area", key=key)
        rings = []
        for h, ring in enumerate(holes or ()):
            hk = f"object.holes[{h}]"
            hv = _ring(ring, hk)
            if np.linalg.norm(hv[0] - hv[-1]) <= 1e-12 * scale:
                hv = hv[:-1]
            hl = hv - origin
            hole = ShapelyPolygon(hl)
            if not hole.is_valid or hole.area <= 1e-12 * scale * scale:
                raise InputError(f"the hole is not a simple ring of non-zero area "
                                 f"({shapely.is_valid_reason(hole)})", key=hk)
            if not shape.contains(hole) or hole.exterior.distance(shape.exterior) <= 1e-12 * scale:
                raise InputError("the hole must lie strictly inside the outer boundary (fingers touch only "
                                 "the outer boundary)", key=hk)
            rings.append(hl)
        if rings:
            region = ShapelyPolygon(local, rings)
            if not region.is_valid:
                raise InputError(f"the holes overlap or touch ({shapely.is_valid_reason(region)}); give "
                                 "disjoint holes", key="object.holes")
        frozen = tuple(r + origin for r in rings)
        for a in (v, origin, *frozen):
            a.setflags(write=False)
        return cls(v, frozen, origin, frozenset(int(j) % n for j in smooth),
                   chords=tuple((int(i) % n, float(a)) for i, a in chords))

    # --- basic geometry -------------------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.vertices)

    @cached_property
    def local(self) -> np.ndarray:
        """The outer ring's vertices relative to :attr:`origin` (the frame every sum is taken in)."""
        return self.vertices - self.origin

    @cached_property
    def signed_area(self) -> float:
        """Signed area of the outer ring (> 0 counter-clockwise); holes do not change the sign."""
        return _shoelace(self.local)[0]

    @property
    def area(self) -> float:
        """Area of the region: the outer ring's minus the holes'."""
        return abs(self.signed_area) - sum(abs(_shoelace(h - self.origin)[0]) for h in self.holes)

    @property
    def orientation(self) -> int:
        """+1 for counter-clockwise vertex order, -1 for clockwise."""
        return 1 if self.signed_area > 0 else -1

    @cached_property
    def centroid(self) -> np.ndarray:
        """Area centroid of the region, holes subtracted (the default centre of mass).

        The shoelace sums run in the local frame and the origin is added back at the end, so the
        result is as exact as the coordinates themselves (relative error ~1e-16 of the offset).
        """
        a, c = _shoelace(self.local)
        a, m = abs(a), abs(a) * c
        for h in self.holes:
            ah, ch = _shoelace(h - self.origin)
            a, m = a - abs(ah), m - abs(ah) * ch
        return self.origin + m / a

    @property
    def size(self) -> float:
        """The largest side of the bounding box: the length scale of closeness tests."""
        return _local_scale(self.vertices)[1]

    def radius_about(self, center) -> float:
        """``ρ``: the largest distance from ``center`` to a vertex (docs/theory.md §1, ``torque_weight: auto``)."""
        d = self.local - (np.asarray(center, dtype=float) - self.origin)
        return float(np.sqrt((d ** 2).sum(axis=1)).max())

    @property
    def diameter(self) -> float:
        d = self.local[:, None, :] - self.local[None, :, :]
        return float(np.sqrt((d ** 2).sum(-1)).max())

    def vertex(self, i: int) -> np.ndarray:
        return self.vertices[i % self.n]

    def edge_start(self, i: int) -> np.ndarray:
        return self.vertices[i]

    def edge_end(self, i: int) -> np.ndarray:
        return self.vertices[(i + 1) % self.n]

    def edge_vector(self, i: int) -> np.ndarray:
        return self.local[(i + 1) % self.n] - self.local[i]

    def edge_length(self, i: int) -> float:
        return float(np.linalg.norm(self.edge_vector(i)))

    def edge_direction(self, i: int) -> np.ndarray:
        """Unit vector from vertex i to vertex i+1."""
        return self.edge_vector(i) / self.edge_length(i)

    def inward_normal(self, i: int) -> np.ndarray:
        """Unit normal of edge i pointing into the object."""
        ux, uy = self.edge_direction(i)
        left = np.array([-uy, ux])
        return left if self.orientation > 0 else -left

    def point(self, i: int, at: float) -> np.ndarray:
        """Point of edge i at fraction ``at`` (0 = vertex i, 1 = vertex i+1)."""
        return self.edge_start(i) + at * self.edge_vector(i)

    def fraction_of(self, i: int, point) -> float:
        """Fraction along edge i of the projection of ``point`` onto the edge's line."""
        e = self.edge_vector(i)
        return float(np.dot(np.asarray(point) - self.edge_start(i), e) / np.dot(e, e))

    def fraction_interval(self, i: int, margin: float = 0.0) -> tuple[float, float] | None:
        """Admissible fractions of edge i when ``margin`` (a length) is kept free at the corners.

        The margin is measured along the edge's line from its end corners (a collinear vertex is no
        corner), and the edge's window (:attr:`windows`) restricts the fractions further; None when
        nothing is left.
        """
        emap = self.edge_map
        L, t0, t1 = emap.window(i)
        run = emap.lines[L]
        length = float(np.linalg.norm(self.local[(run[-1] + 1) % self.n] - self.local[run[0]]))
        m = margin / length
        lo, hi = max(t0, m), min(t1, 1.0 - m)
        for edge, a, b in self.windows:
            if edge == i:
                lo, hi = max(lo, a), min(hi, b)
        if lo > hi:
            return None
        return ((lo - t0) / (t1 - t0), (hi - t0) / (t1 - t0)) if (t0, t1) != (0.0, 1.0) else (lo, hi)

    # --- lines and corners (issue 20) -----------------------------------------------------------
    @cached_property
    def edge_map(self) -> EdgeMap:
        """The user's edges grouped into lines (maximal collinear runs) and the true corners."""
        return EdgeMap.build(self.local, collinear_tolerance(self.vertices, self.size))

    @property
    def collinear_vertices(self) -> tuple[int, ...]:
        """Vertices inside a straight run of edges (not corners)."""
        return self.edge_map.collinear_vertices

    def chord_error(self, i: int) -> float | None:
        """The angular error (radians) of edge i when it is a chord of a flattened curve, else None."""
        return dict(self.chords).get(i % self.n)

    def is_corner(self, j: int) -> bool:
        """True at a vertex where the boundary turns: not collinear, not a smooth point of a curve."""
        j %= self.n
        return j not in self.smooth and self.edge_map.corner_of(j) is not None

    def reduced(self, windows=()) -> Polygon:
        """The same part with one edge per line (its corners only), the view the families search.

        Vertex ``c`` of the result is the user's vertex ``edge_map.corners[c]``; its edge ``L`` is the
        user's line ``L``; smooth points that are corners stay smooth.  ``windows`` (``(line, t0, t1)``)
        restricts lines to the parts of them that fixed fingers may use.
        """
        emap = self.edge_map
        corners = np.array(self.vertices[list(emap.corners)])
        corners.setflags(write=False)
        smooth = frozenset(c for c, j in enumerate(emap.corners) if j in self.smooth)
        return Polygon(corners, self.holes, self.origin, smooth, tuple(windows))

    # --- features -------------------------------------------------------------------------------
    def interior_turn(self, j: int) -> float:
        """Cross product of the edges meeting at vertex j, signed so that > 0 means convex."""
        return self.orientation * _cross(self.edge_direction(j - 1), self.edge_direction(j))

    def is_reflex(self, j: int) -> bool:
        """True when the interior angle at vertex j exceeds pi and j is a corner (the one definition every
        family uses: a collinear vertex or a smooth point of a flattened curve is never reflex)."""
        return self.is_corner(j) and self.interior_turn(j) < -ANGLE_TOL

    @cached_property
    def reflex_vertices(self) -> tuple[int, ...]:
        """The vertices a finger may hold as a vertex contact (every family's candidates: :meth:`is_reflex`)."""
        return tuple(j for j in range(self.n) if self.is_reflex(j))

    @property
    def is_convex(self) -> bool:
        return all(self.interior_turn(j) >= -ANGLE_TOL for j in range(self.n))

    def vertex_normal_cone(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """The two inward normals (of edges j-1 and j) spanning the normal cone of vertex j: every family's
        one definition of where a finger at a reflex vertex may push (edges j-1 and j lie on the lines
        meeting there, so a collinear vertex beside j does not change it)."""
        return self.inward_normal((j - 1) % self.n), self.inward_normal(j)

    @cached_property
    def anti_parallel_pairs(self) -> tuple[tuple[int, int], ...]:
        """Edge pairs (i, j), i < j, whose inward normals are opposite."""
        pairs = []
        for i in range(self.n):
            for j in range(i + 1, self.n):
                ni, nj = self.inward_normal(i), self.inward_normal(j)
                if abs(_cross(ni, nj)) <= ANGLE_TOL and float(np.dot(ni, nj)) < 0:
                    pairs.append((i, j))
        return tuple(pairs)

    def interior_angle(self, j: int) -> float:
        """Interior angle at vertex j, in (0, 2 pi)."""
        a = -self.edge_direction(j - 1)
        b = self.edge_direction(j)
        ang = float(np.arccos(np.clip(np.dot(a, b), -1.0, 1.0)))
        return ang if not self.is_reflex(j) else 2 * np.pi - ang

    def torque_line(self, i: int, center) -> tuple[float, float]:
        """``(tau0, tau1)`` with torque ``tau = tau0 + at * tau1`` of a unit inward normal force on edge i."""
        d = self.inward_normal(i)
        c = np.asarray(center, dtype=float) - self.origin
        tau0 = _cross(self.local[i] - c, d)
        tau1 = _cross(self.edge_vector(i), d)
        return tau0, tau1

    def contains(self, point) -> bool:
        """True when ``point`` lies strictly inside the region (not in a hole)."""
        shape = ShapelyPolygon(self.local, [h - self.origin for h in self.holes])
        return bool(shape.contains(shapely.Point(*(np.asarray(point, dtype=float) - self.origin))))

    def hull_contains(self, point, rel_tol: float = 1e-9) -> bool:
        """True when ``point`` lies in the convex hull of the outline (within ``rel_tol`` of its size)."""
        hull = ShapelyPolygon(self.local).convex_hull
        p = shapely.Point(*(np.asarray(point, dtype=float) - self.origin))
        return bool(hull.distance(p) <= rel_tol * self.size)
