"""Numeric descriptions of the features a prehension finger can touch, in a normalised frame.

A :class:`Frame` moves G to the origin and divides lengths by the polygon's diameter, so every NLP
and every analytic pass sees the same well-scaled numbers whatever the user's units; results are
mapped back with :meth:`Frame.to_world`.  Forces are scale-free (they depend on barycentric
coordinates and sines only), so nothing else needs mapping.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.models.polygon import Polygon


@dataclass(frozen=True)
class Frame:
    """``local = (world - origin) / scale``."""

    origin: np.ndarray
    scale: float

    def to_local(self, pt) -> np.ndarray:
        return (np.asarray(pt, dtype=float) - self.origin) / self.scale

    def to_world(self, pt) -> np.ndarray:
        return self.origin + self.scale * np.asarray(pt, dtype=float)


@dataclass(frozen=True, eq=False)
class Feature:
    """An edge (kind ``"E"``) or a reflex vertex (kind ``"V"``), with local-frame geometry.

    Edge: start ``a``, vector ``e``, inward normal ``n``, admissible fractions ``[lo, hi]``.
    Vertex: position ``a``; ``na``, ``nb`` the inward normals spanning its normal cone, ordered so that
    ``cross(na, nb) > 0``.
    """

    kind: str
    index: int
    a: np.ndarray
    e: np.ndarray | None = None
    n: np.ndarray | None = None
    lo: float = 0.0
    hi: float = 1.0
    na: np.ndarray | None = None
    nb: np.ndarray | None = None
    length: float = 0.0  # world length of the edge (for clearances)
    tol: float = 0.0     # how well the input's coordinates determine the normals (radians)

    @property
    def label(self) -> str:
        return f"{'edge' if self.kind == 'E' else 'vertex'} {self.index}"


def normal_uncertainty(poly: Polygon, i: int) -> float:
    """How well edge ``i``'s direction is known (radians) from coordinates rounded to double precision.

    Each input coordinate carries a rounding error up to ``eps * |x|``, so the edge vector's direction
    is determined only to ``~2 eps max|x| / length``: far from the origin (a part moved by 1e8 part sizes)
    that is 1e-7, and two edges that are parallel in the user's drawing are no longer parallel in its
    numbers.  The proofs of "no grip" treat directions within this of a degenerate configuration as
    degenerate, exactly as they treat directions within ``SPAN_TOL`` (the floor) everywhere else.
    """
    scale = float(np.abs(poly.vertices).max())
    return 4.0 * np.finfo(float).eps * scale / max(float(poly.edge_length(i)), np.finfo(float).tiny)


def frame_for(poly: Polygon, center) -> Frame:
    return Frame(np.asarray(center, dtype=float).copy(), float(poly.diameter))


def edge_feature(poly: Polygon, i: int, frame: Frame, margin: float = 0.0) -> Feature | None:
    """Edge ``i`` as a feature, or None when the margin leaves no room on it."""
    interval = poly.fraction_interval(i, margin)
    if interval is None:
        return None
    return Feature("E", i, frame.to_local(poly.edge_start(i)), e=poly.edge_vector(i) / frame.scale,
                   n=np.array(poly.inward_normal(i), dtype=float), lo=interval[0], hi=interval[1],
                   length=poly.edge_length(i), tol=normal_uncertainty(poly, i))


def vertex_feature(poly: Polygon, j: int, frame: Frame) -> Feature:
    na, nb = (np.array(v, dtype=float) for v in poly.vertex_normal_cone(j))
    if na[0] * nb[1] - na[1] * nb[0] < 0:
        na, nb = nb, na
    tol = max(normal_uncertainty(poly, j - 1), normal_uncertainty(poly, j))
    return Feature("V", j, frame.to_local(poly.vertex(j)), na=na, nb=nb, tol=tol)


def all_features(poly: Polygon, frame: Frame, margin: float = 0.0) -> tuple[list[Feature], list[Feature]]:
    """(edges with room for a finger, reflex vertices) of the polygon."""
    edges = [f for f in (edge_feature(poly, i, frame, margin) for i in range(poly.n)) if f is not None]
    return edges, [vertex_feature(poly, j, frame) for j in poly.reflex_vertices]


def canonical(features) -> tuple[tuple[Feature, ...], tuple[int, ...]]:
    """Features sorted edges first (the NLP's structure order) and the permutation used."""
    order = tuple(sorted(range(len(features)), key=lambda k: (features[k].kind, k)))
    return tuple(features[k] for k in order), order


def kinds(features) -> str:
    return "".join(f.kind for f in features)


def clip_halfplane(poly: list, normal, offset) -> list:
    """Sutherland-Hodgman: the part of the convex polygon ``poly`` (a list of points) with
    ``normal . x >= offset``."""
    out = []
    for k in range(len(poly)):
        p, q = poly[k], poly[(k + 1) % len(poly)]
        fp, fq = normal @ p - offset, normal @ q - offset
        if fp >= 0:
            out.append(p)
        if fp * fq < 0:
            out.append(p + fp / (fp - fq) * (q - p))
    return out
