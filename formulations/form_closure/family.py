"""Form closure's declaration for the family registry: kind, spec model, objectives, meaning checks."""
from __future__ import annotations

from typing import Literal

from pydantic import Field

from optigrip.formulations.form_closure import extras
from optigrip.formulations.semiclosure.family import SEARCH_LIMIT
from optigrip.formulations.semiclosure.family import validate as validate_edges
from optigrip.models.errors import InputError
from optigrip.models.registry import Family, register
from optigrip.models.spec import BaseProblemSpec, Geometry, Int, Num, ObjectSpec, Point, margin_field, object_field


class FormClosureSpec(BaseProblemSpec):
    """Four frictionless fingers minimising the worst-case force against a unit push anywhere on the part
    (or at ``load_points``), in any direction (docs/theory.md §9)."""

    problem: Literal["form-closure"] = Field(description=(
        "form-closure: four frictionless fingers against a unit push anywhere on the part (docs/theory.md §9)."
    ))
    object: ObjectSpec | None = object_field()
    objective: Literal["total", "max"] = Field("total", description=(
        "total: least worst-case total force over every load point (L1, default); max: least worst-case "
        "largest force (L∞)."
    ))
    edges: tuple[Int, ...] | None = Field(None, description=(
        "Optional: the four fingers' edges [i, j, k, l] (an edge may repeat); default: search the assignments."
    ))
    margin: Num = margin_field()
    load_points: tuple[Point, ...] | None = Field(None, description=(
        "Optional: the points [[x, y], ...] where the push may act (each on the part); default: anywhere on "
        "the part (the convex hull's vertices decide it)."
    ))


def validate(spec: FormClosureSpec, data: dict, geometry: Geometry | None) -> Geometry:
    """Semiclosure's checks of the part and the edges, and load points that lie on the part."""
    geometry = validate_edges(spec, data, geometry)
    if spec.load_points is not None:
        if not spec.load_points:
            raise InputError("needs at least one point [x, y] (or leave the key out: any point of the part)",
                             key="load_points")
        poly = geometry.polygon
        for i, p in enumerate(spec.load_points):
            if not poly.hull_contains(p, rel_tol=1e-9):
                raise InputError(f"point {list(p)} lies outside the part; a load point must lie on it",
                                 key=f"load_points[{i}]")
    return geometry


def search_limit(data: dict) -> int | None:
    """The vertex limit when the raw document asks for a search (no ``edges``), else None."""
    return SEARCH_LIMIT if data.get("edges") is None else None


FAMILY = register(Family(
    name="form_closure",
    kinds={"form-closure": FormClosureSpec},
    objectives={("form-closure", None): ("worst_case_total_force_anywhere", "min"),  # the default objective
                ("form-closure", "total"): ("worst_case_total_force_anywhere", "min"),
                ("form-closure", "max"): ("worst_case_max_force_anywhere", "min")},
    module="optigrip.formulations.form_closure.solver",
    extras=extras.TYPES,
    plot="optigrip.formulations.form_closure.plot",
    validate=validate,
    searches={"form-closure": {}},
    bench="bench_form_closure",
    search_limit=search_limit,
))
