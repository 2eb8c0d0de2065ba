"""The ``friction-grasp`` problem as written (strict pydantic model) and its meaning checks.

Keys (SPEC §1 conventions; issue 12): ``contacts`` (2, 3 or 4), ``friction`` μ ≥ 0, ``quality``
``l1 | linf``, ``torque_weight`` (``auto`` = 1/ρ by default, ρ the largest distance from G to a vertex),
optional fixed or edge-bound contacts in ``fingers`` (``edge`` and optional ``at``), ``margin`` and, for
two contacts, ``max_width`` (the jaw opening: the distance between the contacts).
"""
from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from optigrip.models.errors import InputError
from optigrip.models.polygon import Polygon
from optigrip.models.spec import ExpectSpec, FingerSpec, Int, Num, ObjectSpec, SolverSpec, _Model

KIND = "friction-grasp"
KEYS = frozenset({"name", "problem", "expect", "solver", "object", "contacts", "friction", "quality",
                  "torque_weight", "fingers", "margin", "max_width"})


class FrictionGraspSpec(_Model):
    """A friction-grasp problem exactly as written (after type checks), with defaults filled in."""

    name: str
    problem: Literal["friction-grasp"]
    object: ObjectSpec | None = None
    contacts: Int | None = None
    friction: Num = 0.5
    quality: Literal["l1", "linf"] = "l1"
    torque_weight: Num | Literal["auto"] = "auto"
    fingers: tuple[FingerSpec, ...] | None = None
    margin: Num = 0.0
    max_width: Annotated[Num, Field(gt=0.0)] | None = None
    expect: ExpectSpec | None = None
    solver: SolverSpec = Field(default_factory=SolverSpec)

    @property
    def objective(self) -> None:
        """Friction grasps have one objective, ``epsilon`` (kept for the shared result helpers)."""
        return None

    @property
    def n_contacts(self) -> int:
        if self.contacts is not None:
            return self.contacts
        return len(self.fingers) if self.fingers is not None else 2


def auto_torque_weight(poly: Polygon, center) -> float:
    """``λ = 1/ρ``, ρ the largest distance from G to a vertex (SPEC §1)."""
    return 1.0 / float(np.max(np.linalg.norm(poly.vertices - np.asarray(center, dtype=float), axis=1)))


def torque_weight(spec: FrictionGraspSpec, poly: Polygon, center) -> float:
    """The λ this problem uses (``auto`` resolved)."""
    return auto_torque_weight(poly, center) if spec.torque_weight == "auto" else float(spec.torque_weight)


def check_meaning(spec: FrictionGraspSpec, data: dict) -> tuple[Polygon, np.ndarray]:
    """Meaning checks of a friction grasp; returns the polygon and G.  Raises :class:`InputError`."""
    if spec.object is None:
        raise InputError("missing; problem 'friction-grasp' needs an object with vertices", key="object")
    k = spec.n_contacts
    if k not in (2, 3, 4):
        raise InputError(f"must be 2 (parallel jaw), 3 or 4 (got {k})", key="contacts")
    if spec.friction < 0:
        raise InputError(f"must be ≥ 0 (got {spec.friction})", key="friction")
    if spec.torque_weight != "auto" and spec.torque_weight <= 0:
        raise InputError(f"must be > 0 or 'auto' (got {spec.torque_weight})", key="torque_weight")
    if spec.margin < 0:
        raise InputError(f"must be ≥ 0 (got {spec.margin})", key="margin")
    if spec.max_width is not None and k != 2:
        raise InputError(f"only for two contacts (a parallel jaw's opening); this problem has {k}",
                         key="max_width")
    if spec.expect is not None and spec.expect.value is None and spec.expect.status is None:
        raise InputError("give 'value' (with optional 'tolerance') or 'status'", key="expect")
    poly = Polygon.from_vertices(spec.object.vertices)
    center = poly.centroid if spec.object.center_of_mass is None else np.array(spec.object.center_of_mass)
    center.setflags(write=False)
    if spec.fingers is not None:
        if len(spec.fingers) != k:
            raise InputError(f"needs exactly {k} entries (one per contact, 'contacts: {k}'), got "
                             f"{len(spec.fingers)}", key="fingers")
        for i, f in enumerate(spec.fingers):
            if not 0 <= f.edge < poly.n:
                raise InputError(f"edge index {f.edge} is out of range; allowed: 0 … {poly.n - 1}",
                                 key=f"fingers[{i}].edge")
            if f.at is None and poly.fraction_interval(f.edge, spec.margin) is None:
                raise InputError(f"margin {spec.margin} leaves no room on edge {f.edge}; use a margin below "
                                 f"{poly.edge_length(f.edge) / 2:.6g}", key=f"fingers[{i}].edge")
        if k == 2 and spec.fingers[0].edge == spec.fingers[1].edge:
            raise InputError("both contacts are on one edge; two contacts on one edge cannot close",
                             key="fingers")
    else:
        room = [e for e in range(poly.n) if poly.fraction_interval(e, spec.margin) is not None]
        if len(room) < 2:
            raise InputError(f"margin {spec.margin} leaves fewer than two edges with room", key="margin")
    return poly, center
