"""The contact-regions family's declaration for the registry: the ``contact-regions`` kind, its spec
model (docs/theory.md §5) and meaning checks."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from optigrip.formulations.contact_regions import extras
from optigrip.models.errors import InputError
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
    margin_field,
    object_field,
    require_object,
    torque_weight_field,
)

KIND = "contact-regions"


class QualitySpec(SpecModel):
    """The level every grip of the regions must reach: ``at_least`` ε = t, or a ``fraction`` φ of the best
    ε of the edges (one key)."""

    at_least: Annotated[Num, Field(gt=0.0)] | None = Field(None, description=(
        "The least ε t every choice of one point per interval must keep (> 0)."
    ))
    fraction: Annotated[Num, Field(gt=0.0, lt=1.0)] | None = Field(None, description=(
        "t as a fraction φ in (0, 1) of the edge assignment's optimal ε."
    ))


class ContactRegionsSpec(BaseProblemSpec):
    """Contact regions exactly as written (after type checks), with defaults filled in."""

    problem: Literal["contact-regions"] = Field(description=(
        "contact-regions: one interval per finger on which every grip keeps ε >= t (docs/theory.md §5)."
    ))
    object: ObjectSpec | None = object_field()
    contacts: Int = Field(2, description="Number of fingers, 2-4 (default 2; frictionless needs 4).")
    friction: Num = Field(0.5, description="Coulomb friction coefficient μ >= 0 (default 0.5; 0 needs four contacts).")
    edges: tuple[Int, ...] | None = Field(None, description=(
        "Optional: each finger's edge; default: search the edge assignments."
    ))
    quality: QualitySpec = Field(default_factory=QualitySpec, description=(
        "The quality every choice of points must keep: {at_least: t} or {fraction: φ} of the assignment's "
        "optimal ε (default φ = 0.5)."
    ))
    objective: Literal["min_length", "sum_length"] = Field("min_length", description=(
        "min_length: maximise the common length of all intervals (default); sum_length: maximise the sum "
        "of their lengths."
    ))
    torque_weight: Num | Literal["auto"] = torque_weight_field()
    margin: Num = margin_field()

    @property
    def level(self) -> tuple[str, float]:
        """``("at_least", t)`` or ``("fraction", φ)`` (default φ = 0.5)."""
        q = self.quality
        return ("at_least", float(q.at_least)) if q.at_least is not None else ("fraction", float(q.fraction or 0.5))


def validate(spec: ContactRegionsSpec, data: dict, geometry: Geometry | None) -> Geometry:
    """Meaning pass: 2–4 contacts; μ ≥ 0 (μ = 0 needs 4); four primitive wrenches (this version); edges."""
    geometry = require_object(spec, geometry)
    poly = geometry.polygon
    k, mu = spec.contacts, spec.friction
    if k not in (2, 3, 4):
        raise InputError(f"must be 2, 3 or 4 (got {k})", key="contacts")
    if mu < 0:
        raise InputError(f"must be ≥ 0 (got {mu})", key="friction")
    if mu == 0 and k != 4:
        raise InputError(f"frictionless contacts need 4 fingers to close (got contacts: {k})", key="friction")
    if k * (1 if mu == 0 else 2) != 4:
        raise InputError(f"{k} contacts with friction {mu} give {k * (1 if mu == 0 else 2)} primitive wrenches; "
                         "contact regions are certified for four (contacts: 4 with friction: 0, or contacts: 2 "
                         "with friction > 0)", key="contacts")
    q = spec.quality
    if q.at_least is not None and q.fraction is not None:
        raise InputError("give one of 'at_least' (a level t) or 'fraction' (of the edges' best ε), not both",
                         key="quality")
    if spec.torque_weight != "auto" and spec.torque_weight <= 0:
        raise InputError(f"must be > 0 or 'auto' (got {spec.torque_weight})", key="torque_weight")
    if spec.edges is not None:
        if len(spec.edges) != k:
            raise InputError(f"needs exactly {k} edge indices (one per contact), got {len(spec.edges)}", key="edges")
        for i, e in enumerate(spec.edges):
            check_index(e, poly.n, f"edges[{i}]", "edge")
            check_edge_room(poly, e, spec.margin, f"edges[{i}]")
        if len(set(spec.edges)) < min(k, 3):
            raise InputError(f"needs at least {min(k, 3)} distinct edges", key="edges")
    elif sum(poly.fraction_interval(e, spec.margin) is not None for e in range(poly.n)) < min(k, 3):
        raise InputError(f"margin {spec.margin} leaves too few edges with room", key="margin")
    return geometry


#: Most vertices of a whole-polygon search over edge assignments.
SEARCH_LIMIT = 64


def search_limit(data: dict) -> int | None:
    """The vertex limit when the document asks for a search (no ``edges``), else None."""
    return SEARCH_LIMIT if data.get("edges") is None else None


FAMILY = register(Family(
    name="contact_regions",
    kinds={KIND: ContactRegionsSpec},
    objectives={(KIND, "min_length"): ("min_region_length", "max"),
                (KIND, "sum_length"): ("total_region_length", "max"),
                (KIND, None): ("min_region_length", "max")},
    module="optigrip.formulations.contact_regions.solver",
    extras=extras.TYPES,
    plot="optigrip.formulations.contact_regions.plot",
    validate=validate,
    searches={KIND: {"contacts": 2, "friction": 0.5}},
    bench="bench_robust",
    search_limit=search_limit,
))
