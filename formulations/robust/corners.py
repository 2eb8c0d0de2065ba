"""The corner theorem in numbers (docs/theory.md §5): a grip's worst quality over a box of finger positions.

Fingers on straight edges, finger ``c`` anywhere in ``[lo_c, hi_c]`` (fractions of its edge): the minimum
of ε (L1 and L∞, with or without friction) and the maximum of the semiclosure F (total and largest force)
over the box are attained at the *low* corner (every finger at ``lo``) or at the *high* corner (every finger
at ``hi``), because sliding any finger by ``s`` along its edge adds the same ``σ·λ·s`` to the torque of
each of its primitive wrenches, ``σ`` one sign for the whole polygon. So two evaluations are exact.

Evaluators (exact, vectorised over many grips):

- ε: the candidate-normal evaluator of :mod:`optigrip.formulations.friction.geometry` (every facet
  normal of the hull or of the Minkowski sum is among the candidates), clipped at 0 (no closure);
- F: ``1/F`` is the inradius of the zero-torque slice of ``conv{ω}`` (L1) or of the zonotope
  ``Σ[0, ω_i]`` (L∞) — docs/theory.md §3's general formula, which covers strict, flat and mixed grips. The slice
  is the 2-D hull of the zero-torque points and of every crossing of the plane ``τ = 0`` by a segment
  between a positive- and a negative-torque point (every edge crossing is among them, and every such
  point lies in the body).
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from optigrip.formulations.friction.geometry import Grip, contact, epsilon_batch, make_grip
from optigrip.models.polygon import Polygon

#: A weighted torque this small (the wrenches' force parts are unit vectors) is zero: the grip is flat there.
ZERO_TORQUE = 1e-12


@dataclass(frozen=True)
class Box:
    """A grip's primitive wrenches (affine in the fractions) and each finger's interval of fractions."""

    grip: Grip
    lo: np.ndarray
    hi: np.ndarray
    quality: str

    @property
    def k(self) -> int:
        return self.grip.k

    def corner(self, side: str) -> np.ndarray:
        return self.lo if side == "low" else self.hi

    def all_corners(self) -> np.ndarray:
        """The ``2^k`` corners of the box (rows of fractions)."""
        return np.array([np.where(np.array(bits, bool), self.hi, self.lo) for bits in product((0, 1), repeat=self.k)])


def interval(poly: Polygon, edge: int, at: float, delta: float, margin: float = 0.0) -> tuple[float, float]:
    """Finger fractions within ``delta`` (a length) of ``at`` on ``edge``, clipped to the edge less its
    ``margin`` (a finger already outside the margin keeps its own position as the bound on that side)."""
    room = poly.fraction_interval(edge, margin) or (at, at)
    d = delta / poly.edge_length(edge)
    return max(min(room[0], at), at - d), min(max(room[1], at), at + d)


def box(poly: Polygon, center, edges, at, delta: float, quality: str, friction: float, torque_weight: float,
        margin: float = 0.0, movable=None) -> Box:
    """The placement box of fingers on ``edges`` at fractions ``at``: ``±delta`` along each movable finger's
    edge (all of them when ``movable`` is None), clipped to the edge and its margin."""
    movable = (True,) * len(edges) if movable is None else tuple(movable)
    lo, hi = zip(*(interval(poly, e, a, delta if m else 0.0, margin) for e, a, m in zip(edges, at, movable)))
    contacts = [contact(poly, int(e), 0.0) for e in edges]
    return Box(make_grip(contacts, friction, torque_weight, center), np.array(lo), np.array(hi), quality)


def wrenches(b: Box, at) -> np.ndarray:
    """Primitive wrenches ``(..., m, 3)`` of the grips at fractions ``at`` ``(..., k)``."""
    a = np.asarray(at, dtype=float)
    g = b.grip
    z = g.Z0 + g.Z1 * a[..., g.owner]
    return np.concatenate([np.broadcast_to(g.D, z.shape + (2,)), z[..., None]], axis=-1)


def slice_inradius(W: np.ndarray, objective: str) -> float:
    """Inradius of the zero-torque slice of ``conv{ω}`` (``total``) or of the zonotope ``Σ[0, ω_i]``
    (``max``); 0 when the origin is not strictly inside the slice."""
    W = np.asarray(W, dtype=float)
    if objective == "max":
        pick = np.array(list(product((0.0, 1.0), repeat=len(W))))
        W = pick @ W
    z = W[:, 2]
    pos, neg = z > ZERO_TORQUE, z < -ZERO_TORQUE
    flat = W[~(pos | neg), :2]
    zp, zn = z[pos][:, None, None], z[neg][None, :, None]
    cross = (zp * W[neg][None, :, :2] - zn * W[pos][:, None, :2]) / (zp - zn)
    pts = np.vstack([flat, cross.reshape(-1, 2)])
    if len(pts) < 3:
        return 0.0
    try:
        hull = ConvexHull(pts)
    except QhullError:  # collinear: the slice has no interior
        return 0.0
    return max(0.0, float(np.min(-hull.equations[:, -1])))


def semiclosure_value(W: np.ndarray, objective: str) -> float:
    """The semiclosure F of one grip (docs/theory.md §3's general formula); ``inf`` without closure."""
    r = slice_inradius(W, objective)
    return 1.0 / r if r > 0.0 else np.inf


def values(b: Box, at) -> np.ndarray:
    """The quality of the grips at fractions ``at`` ``(N, k)``: ε ≥ 0 (0: no closure) or F (``inf``)."""
    W = wrenches(b, np.atleast_2d(at))
    if b.quality in ("l1", "linf"):
        return np.maximum(epsilon_batch(W, b.quality, b.grip.per), 0.0)
    return np.array([semiclosure_value(w, b.quality) for w in W])


def worse(quality: str, x: float, y: float) -> bool:
    """``x`` is strictly worse than ``y`` (smaller ε, larger F)."""
    return x < y if quality in ("l1", "linf") else x > y


@dataclass(frozen=True)
class Worst:
    """The worst case over a box: its value, its corner (``low`` / ``high``), the other corner's value."""

    value: float
    side: str
    other: float
    at: np.ndarray


def worst_case(b: Box) -> Worst:
    """The exact worst quality over the box: the worse of its two co-rotational corners (ties: ``low``)."""
    low, high = values(b, np.vstack([b.lo, b.hi]))
    if worse(b.quality, high, low):
        return Worst(float(high), "high", float(low), b.hi)
    return Worst(float(low), "low", float(high), b.lo)


def relative_loss(quality: str, nominal: float, worst: float) -> float:
    """Fraction of the quality lost in ``[0, 1]``: ``1 − ε_w/ε`` or ``1 − F/F_w`` (1/F is the quality)."""
    if quality in ("l1", "linf"):
        return float(np.clip(1.0 - worst / nominal, 0.0, 1.0)) if nominal > 0 else 1.0
    if not np.isfinite(worst):
        return 1.0
    return float(np.clip(1.0 - nominal / worst, 0.0, 1.0)) if np.isfinite(nominal) else 0.0
