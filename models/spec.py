"""YAML problem -> validated, immutable :class:`Problem` (SPEC §4).

Three passes, each with one job: the keys allowed for the problem kind, the types (pydantic, strict),
then the meaning (polygon, indices, reflex vertices, ranges).  Every failure is an :class:`InputError`
that names the file, the key and what is allowed.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError

from optigrip.models.errors import InputError
from optigrip.models.polygon import Polygon
from optigrip.models.yamlio import load_yaml_file

PROBLEM_KINDS = ("prehension", "semiclosure", "force-closure", "fourth-finger", "friction-grasp")

Num = Annotated[float, Strict(), Field(allow_inf_nan=False)]
Int = Annotated[int, Strict()]
Point = tuple[Num, Num]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ObjectSpec(_Model):
    vertices: tuple[Point, ...]
    center_of_mass: Point | None = None


class ContactSpec(_Model):
    edge: Int | None = None
    vertex: Int | None = None


class FingerSpec(_Model):
    edge: Int
    at: Annotated[Num, Field(ge=0.0, le=1.0)] | None = None


class WrenchSpec(_Model):
    angle: Num
    torque: Num


class FreeSpec(_Model):
    angle: Num
    torque_range: tuple[Num, Num]


class ExpectSpec(_Model):
    value: Num | None = None
    tolerance: Annotated[Num, Field(gt=0.0)] = 1e-4
    status: Literal["optimal", "infeasible"] | None = None


class SolverSpec(_Model):
    name: str = "ipopt"
    options: dict[str, Any] = Field(default_factory=dict)


class ProblemSpec(_Model):
    """The user's problem exactly as written (after type checks), with defaults filled in."""

    name: str
    problem: Literal["prehension", "semiclosure", "force-closure", "fourth-finger"]
    object: ObjectSpec | None = None
    friction: Num = 1.0
    weight: Num = 1.0
    objective: Literal["total", "max"] = "total"
    contacts: tuple[ContactSpec, ...] | None = None
    margin: Num = 0.0
    edges: tuple[Int, ...] | None = None
    torque_weight: Num = 1.0
    fingers: tuple[FingerSpec, ...] | None = None
    wrenches: tuple[WrenchSpec, ...] | None = None
    free: FreeSpec | None = None
    expect: ExpectSpec | None = None
    solver: SolverSpec = Field(default_factory=SolverSpec)


_COMMON = {"name", "problem", "expect", "solver"}
ALLOWED_KEYS: dict[str, frozenset[str]] = {
    "prehension": frozenset(_COMMON | {"object", "friction", "weight", "objective", "contacts", "margin"}),
    "semiclosure": frozenset(_COMMON | {"object", "objective", "edges", "margin"}),
    "force-closure": frozenset(_COMMON | {"object", "torque_weight", "fingers", "margin"}),
    "fourth-finger": frozenset(_COMMON | {"object", "torque_weight", "fingers", "margin", "wrenches", "free"}),
    # friction-grasp: the model and meaning checks live in optigrip.formulations.friction.spec
    "friction-grasp": frozenset(_COMMON | {"object", "contacts", "friction", "quality", "torque_weight", "fingers",
                                           "margin", "max_width"}),
}
_NESTED_KEYS = {"object": ObjectSpec, "free": FreeSpec, "expect": ExpectSpec, "solver": SolverSpec}
_LIST_KEYS = {"contacts": ContactSpec, "fingers": FingerSpec, "wrenches": WrenchSpec}


@dataclass(frozen=True, eq=False)
class Problem:
    """A validated problem: the spec as given plus the geometry derived from it."""

    spec: ProblemSpec
    source: str
    polygon: Polygon | None
    center: np.ndarray | None

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def kind(self) -> str:
        return self.spec.problem

    @property
    def raw_form(self) -> bool:
        """True for a fourth-finger problem stated as raw wrenches (paper 001's tables)."""
        return self.spec.wrenches is not None


# --- pass 1: keys --------------------------------------------------------------------------------
def _fmt_keys(keys) -> str:
    return ", ".join(sorted(keys))


def _check_keys(data: dict) -> None:
    if "problem" not in data:
        raise InputError(f"missing; allowed: {', '.join(PROBLEM_KINDS)}", key="problem")
    kind = data["problem"]
    if kind not in ALLOWED_KEYS:
        raise InputError(f"unknown problem {kind!r}; allowed: {', '.join(PROBLEM_KINDS)}", key="problem")
    allowed = ALLOWED_KEYS[kind]
    for key in data:
        if key not in allowed:
            other = [k for k, keys in ALLOWED_KEYS.items() if key in keys]
            hint = f" (it belongs to problem {' / '.join(other)})" if other else ""
            raise InputError(f"unknown key for problem {kind!r}{hint}; allowed: {_fmt_keys(allowed)}",
                             key=str(key))
    for key, model in _NESTED_KEYS.items():
        if isinstance(data.get(key), dict):
            _check_entry(data[key], model, key)
    for key, model in _LIST_KEYS.items():
        if isinstance(data.get(key), list):
            for i, entry in enumerate(data[key]):
                if isinstance(entry, dict):
                    _check_entry(entry, model, f"{key}[{i}]")


def _check_entry(entry: dict, model: type[_Model], where: str) -> None:
    allowed = model.model_fields.keys()
    for key in entry:
        if key not in allowed:
            raise InputError(f"unknown key; allowed here: {_fmt_keys(allowed)}", key=f"{where}.{key}")


# --- pass 2: types -------------------------------------------------------------------------------
def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("function-after", "tagged-union") or str(part).startswith(("float", "int", "none")):
            continue
        else:
            out += ("." if out else "") + str(part)
    return out


def _type_error(exc: ValidationError) -> InputError:
    err = exc.errors()[0]
    value = err.get("input")
    shown = "" if isinstance(value, (dict, list)) or value is None else f" (got {value!r})"
    return InputError(f"{err['msg']}{shown}", key=_loc(err["loc"]))


# --- pass 3: meaning -----------------------------------------------------------------------------
def _positive(spec: ProblemSpec, data: dict, key: str) -> None:
    if key in data and getattr(spec, key) <= 0:
        raise InputError(f"must be > 0 (got {getattr(spec, key)})", key=key)


def _index(value: int, n: int, key: str, what: str) -> None:
    if not 0 <= value < n:
        raise InputError(f"{what} index {value} is out of range; allowed: 0 … {n - 1}", key=key)


def _edge_room(poly: Polygon, edge: int, margin: float, key: str) -> None:
    if poly.fraction_interval(edge, margin) is None:
        raise InputError(f"margin {margin} leaves no room on edge {edge} (length {poly.edge_length(edge):.6g}); "
                         f"use a margin below {poly.edge_length(edge) / 2:.6g}", key=key)


def _check_contacts(spec: ProblemSpec, poly: Polygon) -> None:
    contacts = spec.contacts
    if len(contacts) != 3:
        raise InputError(f"needs exactly 3 entries (three fingers), got {len(contacts)}", key="contacts")
    edges = []
    for i, c in enumerate(contacts):
        key = f"contacts[{i}]"
        if (c.edge is None) == (c.vertex is None):
            raise InputError("give exactly one of 'edge' or 'vertex'", key=key)
        if c.edge is not None:
            _index(c.edge, poly.n, f"{key}.edge", "edge")
            _edge_room(poly, c.edge, spec.margin, f"{key}.edge")
            edges.append(c.edge)
        else:
            _index(c.vertex, poly.n, f"{key}.vertex", "vertex")
            if not poly.is_reflex(c.vertex):
                reflex = ", ".join(map(str, poly.reflex_vertices)) or "none (the polygon is convex)"
                raise InputError(f"vertex {c.vertex} is not reflex (interior angle "
                                 f"{np.degrees(poly.interior_angle(c.vertex)):.1f}° ≤ 180°); a finger at a vertex "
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


def _check_fingers(spec: ProblemSpec, poly: Polygon) -> None:
    fingers = spec.fingers
    if len(fingers) != 4:
        raise InputError(f"needs exactly 4 fingers, got {len(fingers)}", key="fingers")
    for i, f in enumerate(fingers):
        _index(f.edge, poly.n, f"fingers[{i}].edge", "edge")
        if f.at is None:
            _edge_room(poly, f.edge, spec.margin, f"fingers[{i}].edge")
    if len({f.edge for f in fingers}) < 3:
        raise InputError("the fingers use fewer than 3 distinct edges; frictionless closure needs forces in "
                         "at least 3 directions", key="fingers")
    if spec.problem == "fourth-finger":
        fixed = sum(f.at is not None for f in fingers)
        if fixed != 3:
            raise InputError(f"fourth-finger needs exactly 3 fixed fingers (with 'at') and 1 free, got {fixed} "
                             "fixed; for other mixes use problem: force-closure", key="fingers")


def _check_meaning(spec: ProblemSpec, data: dict) -> tuple[Polygon | None, np.ndarray | None]:
    kind = spec.problem
    for key in ("friction", "weight", "torque_weight"):
        _positive(spec, data, key)
    if spec.margin < 0:
        raise InputError(f"must be ≥ 0 (got {spec.margin})", key="margin")
    if spec.expect is not None and spec.expect.value is None and spec.expect.status is None:
        raise InputError("give 'value' (with optional 'tolerance') or 'status'", key="expect")

    raw = kind == "fourth-finger" and ("wrenches" in data or "free" in data)
    if raw:
        for key in ("object", "fingers", "margin"):
            if key in data:
                raise InputError("the raw wrench form (wrenches + free) takes no object, fingers or margin; "
                                 "give either object + fingers or wrenches + free", key=key)
        if spec.wrenches is None or spec.free is None:
            missing = "wrenches" if spec.wrenches is None else "free"
            raise InputError("the raw wrench form needs both 'wrenches' (3 fixed) and 'free'", key=missing)
        if len(spec.wrenches) != 3:
            raise InputError(f"needs exactly 3 fixed wrenches, got {len(spec.wrenches)}", key="wrenches")
        lo, hi = spec.free.torque_range
        if not lo < hi:
            raise InputError(f"must be increasing [min, max], got [{lo}, {hi}]", key="free.torque_range")
        return None, None

    if spec.object is None:
        raise InputError(f"missing; problem {kind!r} needs an object with vertices", key="object")
    poly = Polygon.from_vertices(spec.object.vertices)
    center = poly.centroid if spec.object.center_of_mass is None else np.array(spec.object.center_of_mass)
    center.setflags(write=False)

    if kind == "prehension" and spec.contacts is not None:
        _check_contacts(spec, poly)
    if kind == "semiclosure" and spec.edges is not None:
        if len(spec.edges) != 4:
            raise InputError(f"needs exactly 4 edge indices, got {len(spec.edges)}", key="edges")
        for i, e in enumerate(spec.edges):
            _index(e, poly.n, f"edges[{i}]", "edge")
            _edge_room(poly, e, spec.margin, f"edges[{i}]")
        if len(set(spec.edges)) < 3:
            raise InputError("needs at least 3 distinct edges (two fingers may share one edge)", key="edges")
    if kind in ("force-closure", "fourth-finger"):
        if spec.fingers is None and kind == "fourth-finger":
            raise InputError("missing; give 4 fingers (3 with 'at') or the raw form wrenches + free",
                             key="fingers")
        if spec.fingers is not None:
            _check_fingers(spec, poly)
    return poly, center


# --- entry points --------------------------------------------------------------------------------
def parse_problem(data: Any, source: str = "<string>") -> Problem:
    """Validate a parsed YAML document; ``source`` names the file in error messages."""
    try:
        if not isinstance(data, dict):
            got = "an empty file" if data is None else type(data).__name__
            raise InputError(f"the document must be a mapping of keys (problem, object, …), got {got}")
        data = dict(data)
        data.setdefault("name", Path(source).stem)
        _check_keys(data)
        if data["problem"] == "friction-grasp":  # family-owned model and meaning checks
            from optigrip.formulations.friction import spec as friction_spec
            model, meaning = friction_spec.FrictionGraspSpec, friction_spec.check_meaning
        else:
            model, meaning = ProblemSpec, _check_meaning
        try:
            spec = model.model_validate(data)
        except ValidationError as exc:
            raise _type_error(exc) from None
        polygon, center = meaning(spec, data)
    except InputError as err:
        raise err.located(file=source) from None
    return Problem(spec=spec, source=source, polygon=polygon, center=center)


def load_problem(path: str | Path) -> Problem:
    """Read, parse and validate one problem file."""
    return parse_problem(load_yaml_file(path), str(path))
