"""Force closure's declaration for the family registry: the ``force-closure`` and ``fourth-finger`` kinds,
their spec models, objectives and meaning checks."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from optigrip.formulations.force_closure import extras
from optigrip.formulations.robust.model import Placement, Tolerance, tolerance_field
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
    margin_field,
    object_field,
    require_object,
    torque_weight_field,
)
from optigrip.models.wrench import resolve_torque_weight


class FingerSpec(SpecModel):
    edge: Int = Field(description="The edge's index (edge i runs from vertex i to vertex i+1).")
    at: Annotated[Num, Field(ge=0.0, le=1.0)] | None = Field(None, description=(
        "Fraction along the edge in [0, 1] (0 at vertex i): the finger is fixed there; omitted: free."
    ))


class WrenchSpec(SpecModel):
    angle: Num = Field(description="Direction of the finger's unit force, in radians.")
    torque: Num = Field(description="The finger's torque (λ = 1 in the raw wrench form).")


class FreeSpec(SpecModel):
    angle: Num = Field(description="Direction of the free finger's unit force, in radians.")
    torque_range: tuple[Num, Num] = Field(description=(
        "[low, high]: the torques the free finger reaches along its edge."
    ))


class ForceClosureSpec(BaseProblemSpec):
    """Four frictionless fingers maximising the Ferrari–Canny ε (docs/theory.md §3.1); fingers with ``at`` are fixed."""

    problem: Literal["force-closure"] = Field(description=(
        "force-closure: four frictionless fingers maximising ε (docs/theory.md §3.1)."
    ))
    object: ObjectSpec | None = object_field()
    torque_weight: Num | Literal["auto"] = torque_weight_field()
    fingers: tuple[FingerSpec, ...] | None = Field(None, description=(
        "Four fingers, each {edge: i, at: fraction} (fixed) or {edge: i} (free on its edge); default: "
        "search every 4-multiset of edges."
    ))
    margin: Num = margin_field()
    placement_tolerance: Tolerance = tolerance_field()
    objective: Literal["epsilon", "robust"] = Field("epsilon", description=(
        "epsilon: maximise the quality ε (default); robust: maximise the worst ε over "
        "±placement_tolerance."
    ))


class FourthFingerSpec(BaseProblemSpec):
    """Where to put a fourth finger given three fixed ones: polygon form or paper 001's raw wrench form."""

    problem: Literal["fourth-finger"] = Field(description=(
        "fourth-finger: where to put a fourth frictionless finger given three (docs/theory.md §3.1)."
    ))
    object: ObjectSpec | None = object_field()
    torque_weight: Num | Literal["auto"] = torque_weight_field()
    fingers: tuple[FingerSpec, ...] | None = Field(None, description=(
        "Three fixed fingers {edge: i, at: fraction} and one free {edge: i}."
    ))
    margin: Num = margin_field()
    placement_tolerance: Tolerance = tolerance_field()
    objective: Literal["epsilon", "robust"] = Field("epsilon", description=(
        "epsilon: maximise the quality ε (default); robust: maximise the worst ε over "
        "±placement_tolerance."
    ))
    wrenches: tuple[WrenchSpec, ...] | None = Field(None, description=(
        "Raw wrench form (instead of object and fingers): the three fixed fingers as {angle, torque}, as "
        "in paper 001's tables."
    ))
    free: FreeSpec | None = Field(None, description=(
        "Raw wrench form: the free finger's force angle and the range of its torque."
    ))


def check_fingers(spec, poly: Polygon) -> None:
    fingers = spec.fingers
    if len(fingers) != 4:
        raise InputError(f"needs exactly 4 fingers, got {len(fingers)}", key="fingers")
    for i, f in enumerate(fingers):
        check_index(f.edge, poly.n, f"fingers[{i}].edge", "edge")
        if f.at is None:
            check_edge_room(poly, f.edge, spec.margin, f"fingers[{i}].edge")
    if len({f.edge for f in fingers}) < 3:
        raise InputError("the fingers use fewer than 3 distinct edges; frictionless closure needs forces in "
                         "at least 3 directions", key="fingers")
    if spec.problem == "fourth-finger":
        fixed = sum(f.at is not None for f in fingers)
        if fixed != 3:
            raise InputError(f"fourth-finger needs exactly 3 fixed fingers (with 'at') and 1 free, got {fixed} "
                             "fixed; for other mixes use problem: force-closure", key="fingers")



def _check_raw(spec: FourthFingerSpec, data: dict) -> None:
    for key in ("object", "fingers", "margin", "placement_tolerance"):
        if key in data:
            raise InputError("the raw wrench form (wrenches + free) takes no object, fingers, margin or "
                             "placement_tolerance (it has no lengths); "
                             "give either object + fingers or wrenches + free", key=key)
    if spec.wrenches is None or spec.free is None:
        missing = "wrenches" if spec.wrenches is None else "free"
        raise InputError("the raw wrench form needs both 'wrenches' (3 fixed) and 'free'", key=missing)
    if len(spec.wrenches) != 3:
        raise InputError(f"needs exactly 3 fixed wrenches, got {len(spec.wrenches)}", key="wrenches")
    lo, hi = spec.free.torque_range
    if not lo < hi:
        raise InputError(f"must be increasing [min, max], got [{lo}, {hi}]", key="free.torque_range")


def validate(spec: ForceClosureSpec | FourthFingerSpec, data: dict, geometry: Geometry | None) -> Geometry | None:
    """Meaning pass: positive λ; the raw wrench form, or a polygon with four fingers on valid edges."""
    if spec.torque_weight != "auto" and spec.torque_weight <= 0:
        raise InputError(f"must be > 0 or 'auto' (1/ρ, ρ the largest distance from G to a vertex); "
                         f"got {spec.torque_weight}", key="torque_weight")
    if spec.problem == "fourth-finger" and ("wrenches" in data or "free" in data):
        _check_raw(spec, data)
        return None
    geometry = require_object(spec, geometry)
    poly = geometry.polygon
    if spec.fingers is None and spec.problem == "fourth-finger":
        raise InputError("missing; give 4 fingers (3 with 'at') or the raw form wrenches + free", key="fingers")
    if spec.fingers is not None:
        check_fingers(spec, poly)
    return geometry


#: Most vertices of a force-closure search (4-multisets of edges grow as n⁴ before the bounds prune them).
SEARCH_LIMIT = 128


def search_limit(data: dict) -> int | None:
    """The vertex limit when a force-closure document leaves a finger free or gives none, else None."""
    if data.get("problem") != "force-closure":
        return None
    fingers = data.get("fingers")
    fixed = isinstance(fingers, list) and all(isinstance(f, dict) and f.get("at") is not None for f in fingers)
    return None if fixed else SEARCH_LIMIT


def placement(problem) -> Placement | None:
    """Placement error (docs/theory.md §5): ε of four frictionless fingers; the tolerance moves the free fingers (those
    the solve placed: all in a search, the free one of fourth-finger), never one fixed by ``at``."""
    spec = problem.spec
    if problem.raw_form:
        return None
    movable = None if spec.fingers is None else tuple(f.at is None for f in spec.fingers)
    lam = resolve_torque_weight(spec.torque_weight, problem.polygon, problem.center)
    edges = None if spec.fingers is None else tuple(f.edge for f in spec.fingers)
    fixed = None if spec.fingers is None else tuple(f.at for f in spec.fingers)
    return Placement("l1", 0.0, lam, spec.placement_tolerance, movable, 4, edges, fixed, spec.margin)


FAMILY = register(Family(
    name="force_closure",
    kinds={"force-closure": ForceClosureSpec, "fourth-finger": FourthFingerSpec},
    objectives={("force-closure", None): ("epsilon", "max"), ("fourth-finger", None): ("epsilon", "max"),
                ("force-closure", "robust"): ("robust_epsilon", "max"),
                ("fourth-finger", "robust"): ("robust_epsilon", "max")},
    module="optigrip.formulations.force_closure.solver",
    extras=extras.TYPES,
    plot="optigrip.formulations.force_closure.plot",
    validate=validate,
    searches={"force-closure": {}},
    bench="bench_force_closure",
    search_limit=search_limit,
    placement=placement,
))
