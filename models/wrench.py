"""Contacts and the unit wrenches of frictionless finger forces (docs/theory.md §1)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.models.polygon import Polygon


def torque(point, direction, center) -> float:
    """Torque about ``center`` of a unit force along ``direction`` applied at ``point``."""
    r = np.asarray(point, dtype=float) - np.asarray(center, dtype=float)
    d = np.asarray(direction, dtype=float)
    return float(r[0] * d[1] - r[1] * d[0])


def resolve_torque_weight(given, polygon: Polygon | None, center) -> float:
    """The ``λ`` a problem uses: ``auto`` is ``1/ρ`` for a polygon (docs/theory.md §1) and 1 in the raw wrench form.

    ``ρ`` is the largest distance from ``center`` (G) to a vertex, so ``|λτ| ≤ 1`` for every unit
    finger force and ε does not depend on the unit of length.
    """
    if given != "auto":
        return float(given)
    if polygon is None:
        return 1.0
    return 1.0 / polygon.radius_about(center)


@dataclass(frozen=True)
class TorqueWeight:
    """λ as a result reports it (docs/theory.md §1), one record for every kind: its value, how it was chosen
    (``auto``: 1/ρ; ``given``: the problem's number), its units and ρ when auto."""

    value: float
    mode: str
    units: str
    rho: float | None = None

    @classmethod
    def of(cls, given, polygon: Polygon | None, center, value: float | None = None) -> TorqueWeight:
        """The record of a problem's ``torque_weight`` (``given``: ``auto`` or a number); ``value`` the λ the
        family used when it resolved it itself (default :func:`resolve_torque_weight`)."""
        lam = resolve_torque_weight(given, polygon, center) if value is None else float(value)
        if polygon is None:
            return cls(lam, "auto" if given == "auto" else "given", "none (raw wrench form)")
        auto = given == "auto"
        return cls(lam, "auto" if auto else "given", "1/length (length: the unit of object.vertices)",
                   polygon.radius_about(center) if auto else None)

    def __float__(self) -> float:
        return float(self.value)

    def json_keys(self) -> dict:
        """The result document's keys: ``torque_weight`` (the number), ``torque_weight_mode``,
        ``torque_weight_units`` and ``rho`` when auto."""
        out = {"torque_weight": self.value, "torque_weight_mode": self.mode, "torque_weight_units": self.units}
        if self.rho is not None:
            out["rho"] = self.rho
        return out


def unit_wrench(direction, tau: float, torque_weight: float = 1.0) -> np.ndarray:
    """Wrench ``(d_x, d_y, lambda * tau)`` of a unit force."""
    return np.array([direction[0], direction[1], torque_weight * tau], dtype=float)


def angle_direction(angle: float) -> np.ndarray:
    """Unit direction of a force at ``angle`` radians (the raw form of paper 001's tables)."""
    return np.array([np.cos(angle), np.sin(angle)])


@dataclass(frozen=True)
class Contact:
    """A finger's contact: on an edge at a fraction, or at a vertex, with its force direction."""

    point: np.ndarray
    direction: np.ndarray
    edge: int | None = None
    at: float | None = None
    vertex: int | None = None

    def torque(self, center) -> float:
        return torque(self.point, self.direction, center)

    def wrench(self, center, torque_weight: float = 1.0) -> np.ndarray:
        return unit_wrench(self.direction, self.torque(center), torque_weight)


def edge_contact(poly: Polygon, edge: int, at: float) -> Contact:
    """A frictionless contact on ``edge`` at fraction ``at``, pushing along the inward normal."""
    return Contact(point=poly.point(edge, at), direction=poly.inward_normal(edge), edge=edge, at=float(at))


def in_normal_cone(poly: Polygon, vertex: int, direction, tol: float = 1e-9) -> bool:
    """True when ``direction`` lies in the cone spanned by the inward normals at ``vertex``."""
    a, b = poly.vertex_normal_cone(vertex)
    d = np.asarray(direction, dtype=float)
    # d = x a + y b with x, y >= 0 (a, b independent at a reflex vertex)
    x, y = np.linalg.solve(np.column_stack([a, b]), d)
    return bool(x >= -tol and y >= -tol)
