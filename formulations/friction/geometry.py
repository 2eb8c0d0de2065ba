"""Frictional contacts in numbers: friction-cone edges, primitive wrenches affine in the edge fractions,
the exact ε (L1 and L∞) of many grips at once, and its exact maximum over a fraction box for one
direction (the upper bound of the branch and bound).

Conventions (issue 12): a contact on edge ``i`` with inward unit normal ``n`` and unit tangent ``t`` (the
edge direction) has cone edges ``d± = n ± μ t``; its primitive wrenches are ``(d±, λ·cross(p − G, d±))``.
At ``μ = 0`` the two coincide and the contact has one wrench.  Every wrench's torque is affine in its own
contact's fraction; its force part is constant on the edge.

**ε from candidate normals.**  For a polytope ``P`` containing the origin and any unit ``u``, the
support ``h_P(u) ≥ ε`` (the inscribed ball lies in the half-space), with equality for the nearest facet's
normal.  Every facet normal of ``conv{ω}`` (L1) is, up to sign, the normal of a triple of wrenches;
every facet normal of the Minkowski sum ``Σ_c conv{0, ω+_c, ω−_c}`` (L∞) is the normal of one triangle or
the cross product of two edges of different triangles.  So ``ε = min over those candidates u of
h(u)/‖u‖`` exactly (negative when the origin is outside), with ``h = max_i u·ω_i`` (L1) or
``h = Σ_c max(0, u·ω+_c, u·ω−_c)`` (L∞).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from itertools import combinations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from optigrip.models.polygon import Polygon


def cross2(a, b):
    """The 2-D cross product over the last axis (broadcast)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@dataclass(frozen=True)
class Contact:
    """A contact bound to an edge: ``p(a) = start + a·vector`` for ``a`` in ``[lo, hi]``."""

    edge: int
    normal: np.ndarray
    tangent: np.ndarray
    start: np.ndarray
    vector: np.ndarray
    lo: float
    hi: float

    def point(self, a: float) -> np.ndarray:
        return self.start + a * self.vector


def contact(poly: Polygon, edge: int, margin: float, at: float | None = None) -> Contact | None:
    """The contact on ``edge`` (fixed at ``at``, else free within ``margin``); None if no room."""
    box = (at, at) if at is not None else poly.fraction_interval(edge, margin)
    if box is None:
        return None
    return Contact(edge, poly.inward_normal(edge), poly.edge_direction(edge), poly.edge_start(edge),
                   poly.edge_vector(edge), float(box[0]), float(box[1]))


@dataclass(frozen=True)
class Grip:
    """The primitive wrenches of ``k`` contacts: force parts ``D`` (m×2), weighted torques
    ``Z0 + Z1·a[owner]`` (m), ``per`` wrenches per contact (2, or 1 at μ = 0)."""

    contacts: tuple[Contact, ...]
    mu: float
    torque_weight: float
    D: np.ndarray
    Z0: np.ndarray
    Z1: np.ndarray
    per: int

    @property
    def k(self) -> int:
        return len(self.contacts)

    @property
    def m(self) -> int:
        return len(self.D)

    @property
    def owner(self) -> np.ndarray:
        return np.repeat(np.arange(self.k), self.per)

    @property
    def lo(self) -> np.ndarray:
        return np.array([c.lo for c in self.contacts])

    @property
    def hi(self) -> np.ndarray:
        return np.array([c.hi for c in self.contacts])

    @property
    def edges(self) -> tuple[int, ...]:
        return tuple(c.edge for c in self.contacts)

    def wrenches(self, at) -> np.ndarray:
        """The m×3 primitive wrenches at fractions ``at``."""
        a = np.asarray(at, dtype=float)
        return np.column_stack([self.D, self.Z0 + self.Z1 * a[self.owner]])

    def points(self, at) -> np.ndarray:
        return np.array([c.point(a) for c, a in zip(self.contacts, at)])

    def cone_edges(self) -> np.ndarray:
        """k×2×2: ``d+`` and ``d−`` of every contact."""
        return np.array([[c.normal + self.mu * c.tangent, c.normal - self.mu * c.tangent] for c in self.contacts])


def make_grip(contacts, mu: float, torque_weight: float, center) -> Grip:
    """Primitive wrenches of ``contacts`` with friction ``mu`` and weight ``λ`` about G = ``center``."""
    g = np.asarray(center, dtype=float)
    signs = (1.0, -1.0) if mu > 0 else (0.0,)
    D, Z0, Z1 = [], [], []
    for c in contacts:
        for s in signs:
            d = c.normal + s * mu * c.tangent
            D.append(d)
            Z0.append(torque_weight * cross2(c.start - g, d))
            Z1.append(torque_weight * cross2(c.vector, d))
    return Grip(tuple(contacts), float(mu), float(torque_weight), np.array(D), np.array(Z0), np.array(Z1),
                len(signs))


# --- candidate normals ------------------------------------------------------------------------------
@cache
def candidate_pairs(m: int, per: int, quality: str) -> np.ndarray:
    """Index quadruples ``(a1, b1, a2, b2)`` into the points ``[ω_0 … ω_{m−1}, 0]``: the candidate normal
    is ``(P[b1] − P[a1]) × (P[b2] − P[a2])``; both signs are candidates (see the module docstring)."""
    if quality == "l1":
        rows = [(i, j, i, k) for i, j, k in combinations(range(m), 3)]
    else:
        zero, k = m, m // per
        pts = [[zero] + [c * per + s for s in range(per)] for c in range(k)]
        edges = [list(combinations(p, 2)) for p in pts]
        rows = [(zero, c * per, zero, c * per + 1) for c in range(k)] if per == 2 else []
        for c1, c2 in combinations(range(k), 2):
            rows += [(a1, b1, a2, b2) for a1, b1 in edges[c1] for a2, b2 in edges[c2]]
    return np.array(rows, dtype=int)


def normals(W: np.ndarray, quality: str, per: int) -> np.ndarray:
    """Candidate normals (…, 2R, 3) of wrench sets ``W`` (…, m, 3), both signs."""
    m = W.shape[-2]
    q = candidate_pairs(m, per, quality)
    P = np.concatenate([W, np.zeros(W.shape[:-2] + (1, 3))], axis=-2)
    n = np.cross(P[..., q[:, 1], :] - P[..., q[:, 0], :], P[..., q[:, 3], :] - P[..., q[:, 2], :])
    return np.concatenate([n, -n], axis=-2)


def dot3(U: np.ndarray, W: np.ndarray) -> np.ndarray:
    """``U @ Wᵀ`` over the last two axes (…, R, 3) × (…, m, 3) → (…, R, m), without einsum's overhead."""
    Wt = W[..., None, :, :]
    return U[..., 0:1] * Wt[..., 0] + U[..., 1:2] * Wt[..., 1] + U[..., 2:3] * Wt[..., 2]


def support(W: np.ndarray, U: np.ndarray, quality: str, per: int) -> np.ndarray:
    """``h(u)`` for every row of ``U`` (…, R, 3) over the wrench sets ``W`` (…, m, 3)."""
    dots = dot3(U, W)
    if quality == "l1":
        return dots.max(-1)
    k = W.shape[-2] // per
    return np.maximum(dots.reshape(dots.shape[:-1] + (k, per)).max(-1), 0.0).sum(-1)


def support_ratio(h: np.ndarray, U: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """``h / ‖U‖`` (a support value over its direction's length: a bound on ε), +inf for a null direction."""
    norm = np.linalg.norm(U, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(norm > 1e-12 * scale, h / norm, np.inf)


def epsilon_batch(W: np.ndarray, quality: str, per: int) -> np.ndarray:
    """Exact ε of many wrench sets (…, m, 3) at once.  When the origin is not inside (no closure) the value
    is ≤ 0 — for L1 then ``min_u h(u)``, which is not qhull's signed facet distance; only its sign counts.
    A set whose candidate normals are all null (its points span less than a plane through the origin: at
    μ = 0 several contacts on one edge at one fraction give one wrench) is flat: ε = 0, no closure."""
    return epsilon_from(W, normals(W, quality, per), quality, per)


def epsilon_from(W: np.ndarray, U: np.ndarray, quality: str, per: int) -> np.ndarray:
    """ε of wrench sets ``W`` given their candidate normals ``U`` (:func:`normals`); 0 when all are null."""
    eps = support_ratio(support(W, U, quality, per), U).min(-1)
    return np.where(np.isinf(eps), 0.0, eps)


def box_support(D, Z0, Z1, owner, lo, hi, U, quality: str, per: int) -> np.ndarray:
    """``max over a in [lo, hi] of h_a(u)`` exactly, for grips stacked on axis 0 (D: N×m×2, Z0/Z1: N×m,
    lo/hi: N×k, U: N×R×3): each wrench's ``u·ω`` is affine in its own fraction, so its maximum is at an
    end of that fraction's interval, and h is a max (L1) or a sum over contacts of maxima (L∞)."""
    za, zb = Z0 + Z1 * lo[:, owner], Z0 + Z1 * hi[:, owner]
    uz = U[..., 2:3]
    g = U[..., 0:1] * D[:, None, :, 0] + U[..., 1:2] * D[:, None, :, 1]
    g += np.maximum(uz * za[:, None, :], uz * zb[:, None, :])
    if quality == "l1":
        return g.max(-1)
    k = D.shape[1] // per
    return np.maximum(g.reshape(g.shape[:-1] + (k, per)).max(-1), 0.0).sum(-1)


# --- independent references ------------------------------------------------------------------------
def minkowski_vertices(W: np.ndarray, per: int) -> np.ndarray:
    """All sums of one point of each contact's ``{0, ω+, ω−}`` (a superset of the L∞ body's vertices)."""
    k = len(W) // per
    out = np.zeros((1, 3))
    for c in range(k):
        opts = np.vstack([np.zeros(3), W[c * per:(c + 1) * per]])
        out = (out[:, None, :] + opts[None, :, :]).reshape(-1, 3)
    return out


def epsilon_qhull(W: np.ndarray, quality: str, per: int) -> float:
    """ε recomputed by qhull from the wrench hull (L1) or the Minkowski sum's points (L∞); 0 if flat."""
    pts = np.asarray(W, dtype=float) if quality == "l1" else minkowski_vertices(np.asarray(W, float), per)
    try:
        hull = ConvexHull(pts)
    except (QhullError, ValueError):
        return 0.0
    return float(np.min(-hull.equations[:, -1]))


def nguyen_closure(grip: Grip, at, rtol: float = 1e-9) -> bool:
    """Nguyen's theorem for two frictional contacts: force closure iff the segment between the contacts
    lies strictly inside both friction cones (angle to the normal below ``atan μ`` at both ends)."""
    p = grip.points(at)
    v = p[1] - p[0]
    c0, c1 = grip.contacts
    ok0 = np.dot(v, c0.normal) > 0 and abs(np.dot(v, c0.tangent)) < grip.mu * np.dot(v, c0.normal) * (1 - rtol)
    w = -v
    ok1 = np.dot(w, c1.normal) > 0 and abs(np.dot(w, c1.tangent)) < grip.mu * np.dot(w, c1.normal) * (1 - rtol)
    return bool(ok0 and ok1)


def segment_distance_min(s1, v1, s2, v2) -> np.ndarray:
    """Smallest distance between segments ``s1 + [0,1]·v1`` and ``s2 + [0,1]·v2`` (arrays N×2) that do not
    cross (sub-segments of two edges of a simple polygon): the minimum of the four end-to-segment
    distances."""
    def pt_seg(p, s, v):
        vv = np.maximum((v * v).sum(-1), 1e-300)
        t = np.clip(((p - s) * v).sum(-1) / vv, 0.0, 1.0)
        return np.linalg.norm(p - (s + t[:, None] * v), axis=-1)
    return np.minimum.reduce([pt_seg(s1, s2, v2), pt_seg(s1 + v1, s2, v2), pt_seg(s2, s1, v1),
                              pt_seg(s2 + v2, s1, v1)])
