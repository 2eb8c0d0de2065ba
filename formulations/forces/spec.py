"""The ``friction-requirement`` and ``contact-forces`` problems as written (strict pydantic models) and
their meaning checks (docs/theory.md §1 conventions, §7).

Both take contacts on edges (``fingers``: ``edge``, ``at``, optionally their own ``friction``; 0 is a
frictionless finger).  ``friction-requirement`` may leave ``at`` out to search the placement that needs
the least friction (``contacts`` 2–4, ``max_width`` for a jaw); ``contact-forces`` needs every ``at`` and
a ``load`` (a point force or a wrench about G) or a list of ``loads``.
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from optigrip.models.errors import InputError
from optigrip.models.spec import (
    BaseProblemSpec,
    Geometry,
    Int,
    Num,
    ObjectSpec,
    Point,
    SpecModel,
    check_edge_room,
    check_index,
    margin_field,
    object_field,
    require_object,
    torque_weight_field,
)

REQUIREMENT = "friction-requirement"
FORCES = "contact-forces"
NonNeg = Annotated[Num, Field(ge=0.0)]


class FingerSpec(SpecModel):
    """A contact on an edge at fraction ``at`` (free on its edge when missing, searches only), with its own
    friction coefficient if given (0: frictionless); otherwise it takes the problem's μ."""

    edge: Int = Field(description="The edge's index (edge i runs from vertex i to vertex i+1).")
    at: Annotated[Num, Field(ge=0.0, le=1.0)] | None = Field(None, description=(
        "Fraction along the edge in [0, 1] (0 at vertex i): the finger is fixed there; omitted: free."
    ))
    friction: NonNeg | None = Field(None, description=(
        "This contact's own friction coefficient μ >= 0 (0: frictionless), instead of the problem's."
    ))


class LoadSpec(SpecModel):
    """A load on the part: a force ``[fx, fy]`` applied at ``at`` (default G), or a wrench
    ``[fx, fy, torque]`` with the torque about G."""

    force: Point | None = Field(None, description="A point load's force [fx, fy].")
    at: Point | None = Field(None, description="Where the point load acts, [x, y] (default G).")
    wrench: tuple[Num, Num, Num] | None = Field(None, description=(
        "The load as a wrench [fx, fy, torque], the torque about G (instead of force and at)."
    ))


class PolarSpec(SpecModel):
    """The resistance polar: the largest load held per direction when no normal force exceeds
    ``force_limit``, over ``directions`` equally spaced directions of the load's force."""

    directions: Annotated[Int, Field(ge=4, le=720)] = Field(72, description=(
        "Number of equally spaced load directions (4-720, default 72)."
    ))
    force_limit: Annotated[Num, Field(gt=0.0)] = Field(1.0, description=(
        "The largest normal force a contact may carry (> 0, default 1)."
    ))


class FrictionRequirementSpec(BaseProblemSpec):
    """The least friction coefficient μ* for force closure of fixed contacts, or the placement needing least."""

    problem: Literal["friction-requirement"] = Field(description=(
        "friction-requirement: the least friction coefficient for force closure (docs/theory.md §7)."
    ))
    object: ObjectSpec | None = object_field()
    contacts: Int | None = Field(None, description=(
        "Number of contacts (2-4) to place when searching the placement that needs the least friction."
    ))
    fingers: tuple[FingerSpec, ...] | None = Field(None, description=(
        "The contacts, each {edge: i, at: fraction, friction: μ (optional, its own)}; without `at` the "
        "placement is searched."
    ))
    friction: NonNeg = Field(0.5, description=(
        "The friction μ >= 0 the hand has (default 0.5): the result says whether the least μ* is below it "
        "(`holds`) and gives ε up to it."
    ))
    torque_weight: Num | Literal["auto"] = torque_weight_field()
    margin: Num = margin_field()
    max_width: Annotated[Num, Field(gt=0.0)] | None = Field(None, description=(
        "Two contacts: the jaw's largest opening (a length), the greatest distance between the contacts."
    ))

    @property
    def objective(self) -> None:
        return None

    @property
    def n_contacts(self) -> int:
        if self.contacts is not None:
            return self.contacts
        return len(self.fingers) if self.fingers is not None else 2

    @property
    def fixed(self) -> bool:
        return self.fingers is not None and all(f.at is not None for f in self.fingers)


class ContactForcesSpec(BaseProblemSpec):
    """Optimal contact forces of a fixed grasp for a load (or many loads), and its resistance polar."""

    problem: Literal["contact-forces"] = Field(description=(
        "contact-forces: the least contact forces of a fixed grasp that balance a load (docs/theory.md "
        "§7)."
    ))
    object: ObjectSpec | None = object_field()
    fingers: tuple[FingerSpec, ...] = Field(description=(
        "The fixed grasp: contacts {edge: i, at: fraction, friction: μ (optional, its own)}."
    ))
    friction: NonNeg = Field(0.5, description=(
        "Coulomb friction coefficient μ >= 0 of the contacts that do not give their own (default 0.5)."
    ))
    load: LoadSpec | None = Field(None, description=(
        "The load to balance: {force: [fx, fy], at: [x, y]} or {wrench: [fx, fy, torque]} (torque about "
        "G)."
    ))
    loads: tuple[LoadSpec, ...] | None = Field(None, description=(
        "Several loads, each as `load`, solved one by one (instead of `load`)."
    ))
    objective: Literal["total", "max"] = Field("total", description=(
        "total: least sum of normal forces (default); max: least largest normal force."
    ))
    polar: PolarSpec | None = Field(None, description=(
        "Optional resistance polar: the largest load held per direction of its force."
    ))


def _check_fingers(fingers, poly, margin: float, need_at: bool) -> None:
    for i, f in enumerate(fingers):
        check_index(f.edge, poly.n, f"fingers[{i}].edge", "edge")
        if f.at is None:
            if need_at:
                raise InputError("missing; every contact of this problem needs its fraction 'at' (0 … 1)",
                                 key=f"fingers[{i}].at")
            check_edge_room(poly, f.edge, margin, f"fingers[{i}].edge")


def check_requirement(spec: FrictionRequirementSpec, data: dict, geometry: Geometry | None) -> Geometry:
    """Meaning checks of a friction-requirement problem; raises :class:`InputError`."""
    geometry = require_object(spec, geometry)
    poly, k = geometry.polygon, spec.n_contacts
    if k not in (2, 3, 4):
        raise InputError(f"must be 2 (parallel jaw), 3 or 4 (got {k})", key="contacts")
    if spec.torque_weight != "auto" and spec.torque_weight <= 0:
        raise InputError(f"must be > 0 or 'auto' (got {spec.torque_weight})", key="torque_weight")
    if spec.max_width is not None and k != 2:
        raise InputError(f"only for two contacts (a parallel jaw's opening); this problem has {k}",
                         key="max_width")
    if spec.fingers is None:
        room = [e for e in range(poly.n) if poly.fraction_interval(e, spec.margin) is not None]
        if len(room) < 2:
            raise InputError(f"margin {spec.margin} leaves fewer than two edges with room", key="margin")
        return geometry
    if len(spec.fingers) != k:
        raise InputError(f"needs exactly {k} entries (one per contact, 'contacts: {k}'), got {len(spec.fingers)}",
                         key="fingers")
    _check_fingers(spec.fingers, poly, spec.margin, need_at=False)
    if spec.fixed:
        if all(f.friction is not None for f in spec.fingers):
            raise InputError("every contact fixes its own friction, so no μ is left to find; leave 'friction' "
                             "out on the contacts that take the problem's μ", key="fingers")
        if spec.max_width is not None:
            raise InputError("only for a search (contacts without 'at'); these contacts are fixed", key="max_width")
    else:
        for i, f in enumerate(spec.fingers):
            if f.friction is not None:
                raise InputError("a contact's own friction needs fixed contacts (every finger with 'at'); a "
                                 "search gives every contact the μ it finds", key=f"fingers[{i}].friction")
        if any(f.at is not None for f in spec.fingers):
            raise InputError("give 'at' on every contact (fixed grasp) or on none (search the placement)",
                             key="fingers")
    return geometry


def _check_load(load: LoadSpec, poly, key: str) -> None:
    if (load.force is None) == (load.wrench is None):
        raise InputError("give exactly one of 'force' ([fx, fy], with optional 'at') or 'wrench' "
                         "([fx, fy, torque about G])", key=key)
    if load.wrench is not None and load.at is not None:
        raise InputError("'at' goes with 'force'; a 'wrench' already carries its torque about G", key=f"{key}.at")
    vec = load.force if load.force is not None else load.wrench
    if all(v == 0 for v in vec):
        raise InputError("the load is zero; give a non-zero force or wrench", key=key)


def check_forces(spec: ContactForcesSpec, data: dict, geometry: Geometry | None) -> Geometry:
    """Meaning checks of a contact-forces problem; raises :class:`InputError`."""
    geometry = require_object(spec, geometry)
    poly = geometry.polygon
    if not 1 <= len(spec.fingers) <= 8:
        raise InputError(f"needs 1 to 8 contacts, got {len(spec.fingers)}", key="fingers")
    _check_fingers(spec.fingers, poly, 0.0, need_at=True)
    if (spec.load is None) == (spec.loads is None):
        raise InputError("give exactly one of 'load' (one load) or 'loads' (a list, solved together)", key="load")
    if spec.loads is not None and not 1 <= len(spec.loads) <= 10_000:
        raise InputError(f"needs 1 to 10000 loads, got {len(spec.loads)}", key="loads")
    if spec.load is not None:
        _check_load(spec.load, poly, "load")
    for i, load in enumerate(spec.loads or ()):
        _check_load(load, poly, f"loads[{i}]")
    return geometry
