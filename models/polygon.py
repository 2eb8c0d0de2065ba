"""The polygon of SPEC §1: validated vertices, edges in the order given, inward normals, features."""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import LinearRing
from shapely.geometry import Polygon as ShapelyPolygon

from optigrip.models.errors import InputError

#: Relative tolerance for parallelism and collinearity tests.
ANGLE_TOL = 1e-9


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


@dataclass(frozen=True, eq=False)
class Polygon:
    """A simple polygon in either orientation.

    Edge ``i`` runs from vertex ``i`` to vertex ``i + 1 (mod n)`` in the order given; indices never
    change with the orientation.  Build it with :meth:`from_vertices`, which validates.
    """

    vertices: np.ndarray
    # holes (issue 11, minimal): open rings inside the outline; they move the centroid, fingers never touch them
    holes: tuple[np.ndarray, ...] = ()

    @classmethod
    def from_vertices(cls, vertices, holes=()) -> Polygon:
        """Validate and build; raises :class:`InputError` (key ``object.vertices``) when not simple.

        ``holes`` (open rings, already checked to lie inside) count for :attr:`centroid` only.
        """
        v = np.array(vertices, dtype=float)
        key = "object.vertices"
        if v.ndim != 2 or v.shape[1] != 2:
            raise InputError("expected a list of [x, y] pairs", key=key)
        n = len(v)
        if n < 3:
            raise InputError(f"a polygon needs at least 3 vertices, got {n}", key=key)
        if not np.all(np.isfinite(v)):
            raise InputError("coordinates must be finite numbers (no inf or nan)", key=key)
        if np.allclose(v[0], v[-1]):
            raise InputError("the last vertex repeats the first; list each vertex once (the polygon is "
                             "closed automatically)", key=key)
        scale = max(float(np.ptp(v, axis=0).max()), 1e-300)
        for i in range(n):
            for j in range(i + 1, n):
                if np.linalg.norm(v[i] - v[j]) <= 1e-12 * scale:
                    what = "zero-length edge" if j == i + 1 or (i == 0 and j == n - 1) else "repeated vertex"
                    raise InputError(f"{what}: vertices {i} and {j} coincide at {v[i].tolist()}", key=key)
        ring = LinearRing(v)
        if not ring.is_simple:
            raise InputError("the polygon is not simple (its edges cross or touch); give the vertices "
                             "in boundary order without self-intersection", key=key)
        shape = ShapelyPolygon(v)
        if not shape.is_valid or shape.area <= 1e-12 * scale * scale:
            reason = shapely.is_valid_reason(shape)
            raise InputError(f"the polygon is degenerate ({reason}); it must bound a region of non-zero "
                             "area", key=key)
        v.setflags(write=False)
        rings = tuple(np.array(h, dtype=float) for h in holes)
        for h in rings:
            h.setflags(write=False)
        return cls(v, rings)

    # --- basic geometry -------------------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.vertices)

    @cached_property
    def signed_area(self) -> float:
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))

    @property
    def area(self) -> float:
        return abs(self.signed_area)

    @property
    def orientation(self) -> int:
        """+1 for counter-clockwise vertex order, -1 for clockwise."""
        return 1 if self.signed_area > 0 else -1

    @cached_property
    def centroid(self) -> np.ndarray:
        """Area centroid (the default centre of mass), holes removed."""
        if self.holes:
            c = ShapelyPolygon(self.vertices, [h for h in self.holes]).centroid
            return np.array([c.x, c.y])
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        c = x * yn - xn * y
        a6 = 3.0 * c.sum()
        return np.array([((x + xn) * c).sum() / a6, ((y + yn) * c).sum() / a6])

    @property
    def diameter(self) -> float:
        d = self.vertices[:, None, :] - self.vertices[None, :, :]
        return float(np.sqrt((d ** 2).sum(-1)).max())

    def vertex(self, i: int) -> np.ndarray:
        return self.vertices[i % self.n]

    def edge_start(self, i: int) -> np.ndarray:
        return self.vertices[i]

    def edge_end(self, i: int) -> np.ndarray:
        return self.vertices[(i + 1) % self.n]

    def edge_vector(self, i: int) -> np.ndarray:
        return self.edge_end(i) - self.edge_start(i)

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
        """Admissible fractions of edge i when ``margin`` (a length) is kept free at both ends."""
        m = margin / self.edge_length(i)
        return (m, 1.0 - m) if m <= 0.5 else None

    # --- features -------------------------------------------------------------------------------
    def interior_turn(self, j: int) -> float:
        """Cross product of the edges meeting at vertex j, signed so that > 0 means convex."""
        return self.orientation * _cross(self.edge_direction(j - 1), self.edge_direction(j))

    def is_reflex(self, j: int) -> bool:
        """True when the interior angle at vertex j exceeds pi."""
        return self.interior_turn(j) < -ANGLE_TOL

    @cached_property
    def reflex_vertices(self) -> tuple[int, ...]:
        return tuple(j for j in range(self.n) if self.is_reflex(j))

    @property
    def is_convex(self) -> bool:
        return not self.reflex_vertices

    def vertex_normal_cone(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """The two inward normals (of edges j-1 and j) spanning the normal cone of vertex j."""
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
        c = np.asarray(center, dtype=float)
        tau0 = _cross(self.edge_start(i) - c, d)
        tau1 = _cross(self.edge_vector(i), d)
        return tau0, tau1

    def contains(self, point) -> bool:
        return bool(ShapelyPolygon(self.vertices).contains(shapely.Point(*point)))
