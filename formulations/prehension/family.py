"""Prehension's declaration for the family registry: kind, spec model, objectives, meaning checks."""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from optigrip.formulations.prehension import extras
from optigrip.models.errors import InputError
from optigrip.models.polygon import Polygon
from optigrip.models.registry import Family, register
from optigrip.models.spec import (
    BaseProblemSpec,
    Geometry,
    Int,
    Num,
    ObjectSpec,
    SpecModel,
    check_edge_room,
    check_index,
    check_positive,
    margin_field,
    object_field,
    require_object,
)


class ContactSpec(SpecModel):
    edge: Int | None = Field(None, description="The edge's index (edge i runs from vertex i to vertex i+1).")
    vertex: Int | None = Field(None, description="A reflex (concave) vertex's index: the finger pushes at that vertex.")


class PrehensionSpec(BaseProblemSpec):
    """Three-finger prehension of a plate held by friction (docs/theory.md §2)."""

    problem: Literal["prehension"] = Field(description=(
        "prehension: three fingers hold a plate by friction (docs/theory.md §2)."
    ))
    object: ObjectSpec | None = object_field()
    friction: Num = Field(1.0, description=(
        "μ > 0, the fingertips' friction coefficient that carries the weight (default 1)."
    ))
    weight: Num = Field(1.0, description=(
        "W > 0, the plate's weight, vertical at G (default 1); forces come out in its units."
    ))
    weight_units: str | None = Field(None, max_length=20, description=(
        "Optional: the unit of `weight` (e.g. N, kgf, lbf); the result's forces and torques carry it."
    ))
    objective: Literal["total", "max"] = Field("total", description=(
        "total: least total finger force (default); max: least largest finger force."
    ))
    contacts: tuple[ContactSpec, ...] | None = Field(None, description=(
        "Optional: the three features, each {edge: i} or {vertex: k} (k a reflex vertex); an edge given "
        "twice is an anti-parallel pair. Default: search the whole polygon."
    ))
    margin: Num = margin_field()


def check_contacts(spec: PrehensionSpec, poly: Polygon) -> None:
    contacts = spec.contacts
    if len(contacts) != 3:
        raise InputError(f"needs exactly 3 entries (three fingers), got {len(contacts)}", key="contacts")
    edges = []
    for i, c in enumerate(contacts):
        key = f"contacts[{i}]"
        if (c.edge is None) == (c.vertex is None):
            raise InputError("give exactly one of 'edge' or 'vertex'", key=key)
        if c.edge is not None:
            check_index(c.edge, poly.n, f"{key}.edge", "edge")
            check_edge_room(poly, c.edge, spec.margin, f"{key}.edge")
            edges.append(c.edge)
        else:
            check_index(c.vertex, poly.n, f"{key}.vertex", "vertex")
            if not poly.is_reflex(c.vertex):
                reflex = ", ".join(map(str, poly.reflex_vertices)) or ("none (the polygon is convex)" if poly.is_convex else "none")
                why = ("a smooth point of a flattened curve, not a corner" if c.vertex % poly.n in poly.smooth
                       else f"interior angle {np.degrees(poly.interior_angle(c.vertex)):.1f}° ≤ 180°"
                       if poly.is_corner(c.vertex) else "inside a straight run of collinear edges")
                raise InputError(f"vertex {c.vertex} is not reflex ({why}); a finger at a vertex "
                                 f"needs a reflex vertex; reflex vertices here: {reflex}", key=f"{key}.vertex")
    vertices = [c.vertex for c in contacts if c.vertex is not None]
    if len(set(vertices)) < len(vertices):
        raise InputError("the same vertex is given twice; each vertex takes one finger", key="contacts")
    for e in set(edges):
        if edges.count(e) == 3:
            raise InputError("all three fingers are on one edge; three parallel forces cannot balance",
                             key="contacts")
        if edges.count(e) == 2:
            others = [x for x in edges if x != e]
            partner_ok = others and any(tuple(sorted((e, o))) in poly.anti_parallel_pairs for o in others)
            if not partner_ok:
                pairs = ", ".join(map(str, poly.anti_parallel_pairs)) or "none"
                raise InputError(f"edge {e} appears twice, which needs the third finger on an edge anti-parallel "
                                 f"to it; anti-parallel edge pairs here: {pairs}", key="contacts")



def validate(spec: PrehensionSpec, data: dict, geometry: Geometry | None) -> Geometry:
    """Meaning pass: positive μ and W, a valid polygon, contacts that can balance."""
    check_positive(spec, data, "friction", "weight")
    geometry = require_object(spec, geometry)
    poly = geometry.polygon
    if spec.contacts is not None:
        check_contacts(spec, poly)
    return geometry


#: Most vertices of a whole-polygon search (candidates grow as n³ before pruning; 200-gons take seconds).
SEARCH_LIMIT = 300


def search_limit(data: dict) -> int | None:
    """The vertex limit when the raw document asks for a search (no ``contacts``), else None."""
    return SEARCH_LIMIT if data.get("contacts") is None else None


FAMILY = register(Family(
    name="prehension",
    kinds={"prehension": PrehensionSpec},
    objectives={("prehension", "total"): ("total_force", "min"), ("prehension", "max"): ("max_force", "min")},
    module="optigrip.formulations.prehension.solver",
    extras=extras.TYPES,
    plot="optigrip.formulations.prehension.plot",
    validate=validate,
    searches={"prehension": {"friction": 0.5}},
    bench="bench_prehension",
    search_limit=search_limit,
))
