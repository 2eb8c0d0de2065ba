"""The ``friction-grasp`` problem as written (strict pydantic model) and its meaning checks.

Keys (docs/theory.md §1 conventions; issue 12): ``contacts`` (2, 3 or 4), ``friction`` μ ≥ 0, ``quality``
``l1 | linf``, ``torque_weight`` (``auto`` = 1/ρ by default, ρ the largest distance from G to a vertex),
optional fixed or edge-bound contacts in ``fingers`` (``edge`` and optional ``at``), ``margin`` and, for
two contacts, ``max_width`` (the jaw opening: the distance between the contacts).
"""
from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from optigrip.formulations.robust.model import Tolerance, tolerance_field
from optigrip.models.errors import InputError
from optigrip.models.polygon import Polygon
from optigrip.models.spec import (
    BaseProblemSpec,
    Geometry,
    Int,
    Num,
    ObjectSpec,
    SpecModel,
    check_edge_room,
    check_index,
    margin_field,
    object_field,
    require_object,
    torque_weight_field,
)

KIND = "friction-grasp"


class ContactSpec(SpecModel):
    """A contact on an edge: fixed at fraction ``at``, or free on its edge."""

    edge: Int = Field(description="The edge's index (edge i runs from vertex i to vertex i+1).")
    at: Annotated[Num, Field(ge=0.0, le=1.0)] | None = Field(None, description=(
        "Fraction along the edge in [0, 1] (0 at vertex i): the contact is fixed there; omitted: free."
    ))


class FrictionGraspSpec(BaseProblemSpec):
    """A friction-grasp problem exactly as written (after type checks), with defaults filled in."""

    problem: Literal["friction-grasp"] = Field(description=(
        "friction-grasp: 2, 3 or 4 contacts with Coulomb friction maximising ε (docs/theory.md §6)."
    ))
    object: ObjectSpec | None = object_field()
    contacts: Int | None = Field(None, description=(
        "Number of contacts: 2 (a parallel jaw), 3 or 4; default: the number of `fingers`, else 2."
    ))
    friction: Num = Field(0.5, description=(
        "Coulomb friction coefficient μ >= 0 of every contact (default 0.5; frictionless needs four to close)."
    ))
    quality: Literal["l1", "linf"] = Field("l1", description=(
        "l1: ε of the convex hull of the unit wrenches (default); linf: of their zonotope (each force <= "
        "1)."
    ))
    torque_weight: Num | Literal["auto"] = torque_weight_field()
    fingers: tuple[ContactSpec, ...] | None = Field(None, description=(
        "Optional contacts, each {edge: i, at: fraction} (fixed) or {edge: i} (free on its edge); "
        "default: search every edge tuple."
    ))
    margin: Num = margin_field()
    max_width: Annotated[Num, Field(gt=0.0)] | None = Field(None, description=(
        "Two contacts: the jaw's largest opening (a length), the greatest distance between the contacts."
    ))
    placement_tolerance: Tolerance = tolerance_field()
    objective: Literal["epsilon", "robust"] = Field("epsilon", description=(
        "epsilon: maximise the quality ε (default); robust: maximise the worst ε over "
        "±placement_tolerance."
    ))

    @property
    def n_contacts(self) -> int:
        if self.contacts is not None:
            return self.contacts
        return len(self.fingers) if self.fingers is not None else 2


def auto_torque_weight(poly: Polygon, center) -> float:
    """``λ = 1/ρ``, ρ the largest distance from G to a vertex (docs/theory.md §1)."""
    return 1.0 / float(np.max(np.linalg.norm(poly.vertices - np.asarray(center, dtype=float), axis=1)))


def torque_weight(spec: FrictionGraspSpec, poly: Polygon, center) -> float:
    """The λ this problem uses (``auto`` resolved)."""
    return auto_torque_weight(poly, center) if spec.torque_weight == "auto" else float(spec.torque_weight)


def check_meaning(spec: FrictionGraspSpec, data: dict, geometry: Geometry | None) -> Geometry:
    """Meaning checks of a friction grasp on the part already read; raises :class:`InputError`."""
    geometry = require_object(spec, geometry)
    poly = geometry.polygon
    k = spec.n_contacts
    if k not in (2, 3, 4):
        raise InputError(f"must be 2 (parallel jaw), 3 or 4 (got {k})", key="contacts")
    if spec.friction < 0:
        raise InputError(f"must be ≥ 0 (got {spec.friction})", key="friction")
    if spec.torque_weight != "auto" and spec.torque_weight <= 0:
        raise InputError(f"must be > 0 or 'auto' (got {spec.torque_weight})", key="torque_weight")
    if spec.max_width is not None and k != 2:
        raise InputError(f"only for two contacts (a parallel jaw's opening); this problem has {k}",
                         key="max_width")
    if spec.fingers is not None:
        if len(spec.fingers) != k:
            raise InputError(f"needs exactly {k} entries (one per contact, 'contacts: {k}'), got "
                             f"{len(spec.fingers)}", key="fingers")
        for i, f in enumerate(spec.fingers):
            check_index(f.edge, poly.n, f"fingers[{i}].edge", "edge")
            if f.at is None:
                check_edge_room(poly, f.edge, spec.margin, f"fingers[{i}].edge")
        if k == 2 and spec.fingers[0].edge == spec.fingers[1].edge:
            raise InputError("both contacts are on one edge; two contacts on one edge cannot close",
                             key="fingers")
    else:
        room = [e for e in range(poly.n) if poly.fraction_interval(e, spec.margin) is not None]
        if len(room) < 2:
            raise InputError(f"margin {spec.margin} leaves fewer than two edges with room", key="margin")
    return geometry
