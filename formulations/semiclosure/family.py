"""Semiclosure's declaration for the family registry: kind, spec model, objectives, meaning checks."""
from __future__ import annotations

from typing import Literal

from pydantic import Field

from optigrip.formulations.robust.model import Placement, Tolerance, tolerance_field
from optigrip.formulations.semiclosure import extras
from optigrip.models.errors import InputError
from optigrip.models.registry import Family, register
from optigrip.models.spec import (
    BaseProblemSpec,
    Geometry,
    Int,
    Num,
    ObjectSpec,
    check_edge_room,
    check_index,
    margin_field,
    object_field,
    require_object,
)


class SemiclosureSpec(BaseProblemSpec):
    """Four-finger form semiclosure: the worst-case force against a unit push through G (docs/theory.md §3.2)."""

    problem: Literal["semiclosure"] = Field(description=(
        "semiclosure: four frictionless fingers against any push through G (docs/theory.md §3.2)."
    ))
    object: ObjectSpec | None = object_field()
    objective: Literal["total", "max", "robust"] = Field("total", description=(
        "total: least worst-case total force (L1, default); max: least worst-case largest force (L∞); "
        "robust: least worst-case total force over ±placement_tolerance (docs/theory.md §5)."
    ))
    edges: tuple[Int, ...] | None = Field(None, description=(
        "Optional: the four fingers' edges [i, j, k, l] (an edge may repeat); default: search every "
        "4-multiset with at least 3 distinct edges."
    ))
    margin: Num = margin_field()
    placement_tolerance: Tolerance = tolerance_field()


def validate(spec: SemiclosureSpec, data: dict, geometry: Geometry | None) -> Geometry:
    """Meaning pass: a valid polygon and, when fixed, four edges (at least three distinct) with room."""
    geometry = require_object(spec, geometry)
    poly = geometry.polygon
    if spec.edges is not None:
        if len(spec.edges) != 4:
            raise InputError(f"needs exactly 4 edge indices, got {len(spec.edges)}", key="edges")
        for i, e in enumerate(spec.edges):
            check_index(e, poly.n, f"edges[{i}]", "edge")
            check_edge_room(poly, e, spec.margin, f"edges[{i}]")
        if len(set(spec.edges)) < 3:
            raise InputError("needs at least 3 distinct edges (two fingers may share one edge)", key="edges")
    return geometry


#: Most vertices of a whole-polygon search (4-multisets of edges grow as n⁴ before the bounds prune them).
SEARCH_LIMIT = 64


def search_limit(data: dict) -> int | None:
    """The vertex limit when the raw document asks for a search (no ``edges``), else None."""
    return SEARCH_LIMIT if data.get("edges") is None else None


def placement(problem) -> Placement:
    """Placement error (docs/theory.md §5): the worst-case force F (its objective; ``robust``: the total force),
    every finger moved."""
    lam = 1.0 / problem.polygon.radius_about(problem.center)  # F does not depend on λ; this keeps |λτ| ≤ 1
    spec = problem.spec
    quality = "total" if spec.objective == "robust" else spec.objective
    edges = None if spec.edges is None else tuple(int(e) for e in spec.edges)
    return Placement(quality, 0.0, lam, spec.placement_tolerance, edges=edges, margin=float(spec.margin))


FAMILY = register(Family(
    name="semiclosure",
    kinds={"semiclosure": SemiclosureSpec},
    objectives={("semiclosure", "total"): ("worst_case_total_force", "min"),
                ("semiclosure", "max"): ("worst_case_max_force", "min"),
                ("semiclosure", "robust"): ("robust_worst_case_total_force", "min")},
    module="optigrip.formulations.semiclosure.solver",
    extras=extras.TYPES,
    plot="optigrip.formulations.semiclosure.plot",
    validate=validate,
    searches={"semiclosure": {}},
    bench="bench_semiclosure",
    search_limit=search_limit,
    placement=placement,
))
