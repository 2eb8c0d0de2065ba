"""YAML problem -> validated, immutable :class:`Problem` (docs/theory.md §4).

Three passes, each with one job: the keys allowed for the problem kind, the types (pydantic, strict),
then the meaning (polygon, indices, reflex vertices, ranges).  Every failure is an :class:`InputError`
that names the file, the key and what is allowed.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Union, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError

from optigrip.models import registry
from optigrip.models.errors import InputError
from optigrip.models.polygon import Polygon
from optigrip.models.yamlio import load_yaml_file

Num = Annotated[float, Strict(), Field(allow_inf_nan=False)]
Int = Annotated[int, Strict()]
Point = tuple[Num, Num]


class SpecModel(BaseModel):
    """Base of every spec model: unknown keys refused, immutable once validated."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class ObjectSpec(SpecModel):
    """The part: exactly one of ``vertices`` (open or closed ring), ``wkt``, ``geojson`` or ``file``
    (.dxf, .svg, .wkt, .geojson), with the unit, flattening and simplification tolerances."""

    vertices: tuple[tuple[Num, Num], ...] | None = Field(None, description=(
        "The outline as [[x, y], ...]: a simple polygon in either orientation (open or closed ring)."
    ))
    holes: tuple[tuple[Point, ...], ...] | None = Field(None, description=(
        "Holes inside the outline, each a ring [[x, y], ...]; they move G."
    ))
    wkt: str | None = Field(None, description="The outline as WKT text (a POLYGON, holes included).")
    geojson: Any = Field(None, description=(  # checked by the reader (models/outlines/text.py)
        "The outline as a GeoJSON Polygon (a mapping or JSON text)."
    ))
    file: str | None = Field(None, description=(
        "An outline file (.dxf, .svg, .wkt, .geojson), relative to the problem file's folder."
    ))
    units: str | None = Field(None, description="The unit of length of the outline (e.g. mm), carried to the results.")
    tolerance: Num | None = Field(None, description=(
        "Chordal tolerance (a length) for flattening arcs and curves into straight edges."
    ))
    simplify: Num | None = Field(None, description="Drop vertices that move the outline by less than this length.")
    layer: str | None = Field(None, description="DXF: read only the entities on this layer.")
    id: str | None = Field(None, description="SVG: read the element with this id.")
    center_of_mass: Point | None = Field(None, description=(
        "The centre of mass G as [x, y]; default: the area centroid (holes included)."
    ))


class ExpectSpec(SpecModel):
    value: Num | None = Field(None, description="The expected objective value.")
    tolerance: Annotated[Num, Field(gt=0.0)] = Field(1e-4, description=(
        "The largest accepted difference from `value` (> 0, default 1e-4)."
    ))
    status: Literal["optimal", "infeasible"] | None = Field(None, description=(
        "The expected status: optimal or infeasible."
    ))


class SolverSpec(SpecModel):
    """The NLP plugin and its options.  The options are data: before any solver sees them they are checked
    against the plugin's declared allow-list (:mod:`optigrip.formulations.option_rules`, the table in
    ``docs/solver-options.md``): names, types, finite ranges, enumerations; nothing that compiles code or
    names a file or a library."""

    name: str = Field("ipopt", description=(
        "The NLP plugin (default ipopt; `optigrip compare` lists those that load here)."
    ))
    options: dict[str, Any] = Field(default_factory=dict, description=(
        "Options per plugin, e.g. {ipopt: {tol: 1.0e-10}}; the allowed ones are in "
        "docs/solver-options.md."
    ))


def object_field():
    """The ``object`` key every kind with a part declares (one description in the schema)."""
    return Field(None, description=(
        "The part: its outline (`vertices`, `wkt`, `geojson` or `file`), holes, units and centre of mass."
    ))


def torque_weight_field():
    """The ``torque_weight`` key (λ) of the kinds that weigh torque against force."""
    return Field("auto", description=(
        "λ, the weight of torque against force in a wrench: 'auto' (1/ρ, ρ the largest distance from G to "
        "a vertex; the default) or a number > 0 (docs/theory.md §1)."
    ))


def margin_field():
    """The ``margin`` key: a length kept free at both ends of every edge."""
    return Field(0.0, description="A length kept free at both ends of every edge (>= 0; default 0).")


class BaseProblemSpec(SpecModel):
    """The keys every problem kind takes. A family's spec model adds ``problem: Literal[kind]`` and its own
    keys; the user's problem is kept exactly as written (after type checks), with defaults filled in."""

    name: str = Field(description="The problem's name in results and tables; default: the file's stem.")
    expect: ExpectSpec | None = Field(None, description=(
        "Optional regression expectation for `optigrip check`: `value` (with `tolerance`) or `status`."
    ))
    solver: SolverSpec = Field(default_factory=SolverSpec, description=(
        "The NLP plugin and its options, checked against the plugin's allow-list "
        "(docs/solver-options.md)."
    ))


@dataclass(frozen=True, eq=False)
class Geometry:
    """The part as read and validated: polygon (holes included), centre of mass, and the outline report
    (how many vertices were read, flattened, simplified; units) — nothing of the user's outline is changed
    silently."""

    polygon: Polygon
    center: np.ndarray
    outline: dict | None = None


@dataclass(frozen=True, eq=False)
class Problem:
    """A validated problem: the spec as given plus the geometry derived from it."""

    spec: BaseProblemSpec
    source: str
    polygon: Polygon | None
    center: np.ndarray | None
    outline: dict | None = None  # what reading the object did (models/outlines), reported in results

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def kind(self) -> str:
        return self.spec.problem

    @property
    def raw_form(self) -> bool:
        """True for a problem stated as raw wrenches, with no object (paper 001's tables)."""
        return getattr(self.spec, "wrenches", None) is not None


# --- pass 1: keys --------------------------------------------------------------------------------
def _fmt_keys(keys) -> str:
    return ", ".join(sorted(keys))


def did_you_mean(word: str, allowed) -> str:
    """`` (did you mean 'x'?)`` for the allowed name closest to a misspelled ``word``, else ``""``."""
    from difflib import get_close_matches

    close = get_close_matches(str(word), [str(a) for a in allowed], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _nested_model(annotation) -> type[SpecModel] | None:
    """The spec model inside a field's annotation (``X``, ``X | None``, ``tuple[X, ...]``), if any."""
    if isinstance(annotation, type) and issubclass(annotation, SpecModel):
        return annotation
    for arg in get_args(annotation):
        found = _nested_model(arg)
        if found is not None:
            return found
    return None


# --- size and name limits (hostile input: bounded work before any geometry or solve) ------------
#: Longest problem name, in characters.
MAX_NAME = 200
#: Most vertices of any outline.
MAX_VERTICES = 1000


def vertex_limit(data: dict):
    """The :class:`~optigrip.models.outlines.limits.VertexLimit` of a raw document: the most vertices its
    outline may have once read (1000, or the family's smaller limit when the document asks for a
    whole-polygon search, ``Family.search_limit``), the same for every outline format."""
    from optigrip.models.outlines.limits import VertexLimit

    kind = data.get("problem")
    obj = data.get("object")
    simplify = isinstance(obj, dict) and obj.get("simplify") is not None
    fam = registry.family_for(kind) if isinstance(kind, str) and kind in registry.kinds() else None
    search = fam.search_limit(data) if fam is not None and fam.search_limit is not None else None
    if search is None:
        return VertexLimit(MAX_VERTICES, "an outline", "", simplify)
    return VertexLimit(min(MAX_VERTICES, search), f"a {kind} search",
                       " or fix the features (contacts / edges / fingers with 'at')", simplify)


def _check_limits(data: dict) -> None:
    """Refuse a document whose kind is not a name, or whose name or inline outline is too large to handle
    (bounded work before any type check; outlines in other forms are held to the same limit as read)."""
    kind = data.get("problem")
    if "problem" in data and not isinstance(kind, str):
        raise InputError(f"must be one name, got a {type(kind).__name__}; allowed: {', '.join(registry.kinds())}",
                         key="problem")
    name = data.get("name")
    if isinstance(name, str) and len(name) > MAX_NAME:
        raise InputError(f"{len(name)} characters, more than the limit of {MAX_NAME}; use a shorter name",
                         key="name")
    obj = data.get("object")
    vertices = obj.get("vertices") if isinstance(obj, dict) else None
    if not isinstance(vertices, list):
        return
    holes = obj.get("holes")
    n = len(vertices) + (sum(len(h) for h in holes if isinstance(h, list)) if isinstance(holes, list) else 0)
    vertex_limit(data).check_read(n, "object.vertices")


def _check_keys(data: dict) -> type[BaseProblemSpec]:
    """The kind's spec model, once every key (at every level) is one the kind allows."""
    _check_limits(data)
    if "problem" not in data:
        raise InputError(f"missing; allowed: {', '.join(registry.kinds())}", key="problem")
    kind = data["problem"]
    if not isinstance(kind, str):
        raise InputError(f"must be a string; allowed: {', '.join(registry.kinds())}", key="problem")
    if kind not in registry.kinds():
        raise InputError(f"unknown problem {kind!r}{did_you_mean(kind, registry.kinds())}; allowed: "
                         f"{', '.join(registry.kinds())}", key="problem")
    model = registry.family_for(kind).kinds[kind]
    allowed = model.model_fields.keys()
    for key in data:
        if key not in allowed:
            other = [k for k in registry.kinds() if key in registry.family_for(k).kinds[k].model_fields]
            hint = f" (it belongs to problem {' / '.join(other)})" if other else did_you_mean(key, allowed)
            raise InputError(f"unknown key for problem {kind!r}{hint}; allowed: {_fmt_keys(allowed)}",
                             key=str(key))
    _check_nested(data, model, "")
    return model


def _check_nested(data: dict, model: type[SpecModel], where: str) -> None:
    for key, info in model.model_fields.items():
        sub = _nested_model(info.annotation)
        value = data.get(key)
        if sub is None or value is None:
            continue
        entries = [(f"{where}{key}", value)] if isinstance(value, dict) else (
            [(f"{where}{key}[{i}]", v) for i, v in enumerate(value)] if isinstance(value, list) else [])
        for name, entry in entries:
            if isinstance(entry, dict):
                _check_entry(entry, sub, name)
                _check_nested(entry, sub, name + ".")


def _check_entry(entry: dict, model: type[SpecModel], where: str) -> None:
    allowed = model.model_fields.keys()
    for key in entry:
        if key not in allowed:
            raise InputError(f"unknown key{did_you_mean(key, allowed)}; allowed here: {_fmt_keys(allowed)}",
                             key=f"{where}.{key}")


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


# --- pass 3: meaning (shared checks; each family's ``validate`` composes them) ------------------------
def check_positive(spec: SpecModel, data: dict, *keys: str) -> None:
    """Each of ``keys`` the user gave must be > 0."""
    for key in keys:
        value = getattr(spec, key, None)
        if key in data and isinstance(value, (int, float)) and value <= 0:
            raise InputError(f"must be > 0 (got {value})", key=key)


def check_index(value: int, n: int, key: str, what: str) -> None:
    """``value`` must index one of ``n`` edges / vertices."""
    if not 0 <= value < n:
        raise InputError(f"{what} index {value} is out of range; allowed: 0 … {n - 1}", key=key)


def check_edge_room(poly: Polygon, edge: int, margin: float, key: str) -> None:
    """A free finger on ``edge`` needs room left by the margin at both ends."""
    if poly.fraction_interval(edge, margin) is None:
        raise InputError(f"margin {margin} leaves no room on edge {edge} (length {poly.edge_length(edge):.6g}); "
                         f"use a margin below {poly.edge_length(edge) / 2:.6g}", key=key)


def check_common(spec: BaseProblemSpec, data: dict) -> None:
    """Checks every kind shares: a non-negative margin, an expect block that says what it expects."""
    margin = getattr(spec, "margin", 0.0)
    if margin < 0:
        raise InputError(f"must be ≥ 0 (got {margin})", key="margin")
    if spec.expect is not None and spec.expect.value is None and spec.expect.status is None:
        raise InputError("give 'value' (with optional 'tolerance') or 'status'", key="expect")


def check_margin_room(spec: BaseProblemSpec, geometry: Geometry | None) -> None:
    """A margin must leave room for a finger on some edge: 0 ≤ margin ≤ half the longest edge (each edge
    keeps ``margin`` free at both ends; an edge of length ℓ has room when margin ≤ ℓ / 2)."""
    margin = getattr(spec, "margin", 0.0)
    if geometry is None or not margin > 0:
        return
    poly = geometry.polygon
    longest = max(poly.edge_length(e) for e in range(poly.n))
    if not margin <= longest / 2:
        raise InputError(f"{margin:g} leaves no room on any edge: each edge keeps the margin free at both ends, "
                         f"so the allowed range is 0 ≤ margin ≤ half the edge's length; here ≤ {longest / 2:.6g} "
                         f"(the longest edge is {longest:.6g} long)", key="margin")


def object_geometry(obj: ObjectSpec, source: str, *, limit=None, allow_outside: bool = False) -> Geometry:
    """Read and validate an ``object`` block: the outline (any of its forms), the centre of mass (given,
    or the area centroid, holes subtracted), which must lie in the outline's convex hull. Relative file
    paths are read from the folder of ``source`` (the working folder for stdin and mappings); a file
    outside that folder is refused unless ``allow_outside``. ``limit`` (a ``VertexLimit``, see
    :func:`vertex_limit`) bounds the outline as read."""
    from optigrip.models.outlines import read_outline

    base = Path(source).parent if source and not source.startswith("<") else Path.cwd()
    outline = read_outline(obj, base, limit=limit, allow_outside=allow_outside)
    try:
        poly = Polygon.from_vertices(outline.exterior, holes=outline.holes, smooth=outline.smooth,
                                     chords=outline.chords)
    except InputError as err:
        if obj.vertices is not None:
            raise
        key = "object.file" if obj.file is not None else ("object.wkt" if obj.wkt is not None else "object.geojson")
        raise InputError(f"the outline read ({outline.report['vertices']} vertices): {err.message}", key=key) from None
    center = poly.centroid if obj.center_of_mass is None else np.array(obj.center_of_mass)
    center.setflags(write=False)
    if not poly.hull_contains(center):
        # G outside the hull of the outline cannot be held by fingers on it (no force closure, no
        # equilibrium of the weight); inside the hull but outside a concave part is fine
        raise InputError(f"the centre of mass {center.tolist()} lies outside the convex hull of the outline; "
                         "give a point inside the hull of the outline (or omit it for the area centroid)",
                         key="object.center_of_mass")
    return Geometry(poly, center, outline.report)


def require_object(spec: BaseProblemSpec, geometry: Geometry | None) -> Geometry:
    """The geometry of a kind that needs a part; a missing ``object`` is an input error."""
    if geometry is None:
        raise InputError(f"missing; problem {spec.problem!r} needs an object (vertices, wkt, geojson or file)",
                         key="object")
    return geometry


# --- entry points --------------------------------------------------------------------------------
def parse_problem(data: Any, source: str = "<string>", *, allow_outside: bool = False) -> Problem:
    """Validate a parsed YAML/JSON document (a mapping); ``source`` names the file in error messages.

    Outline files (``object.file``) are read from the folder of ``source`` (the working folder when
    ``source`` is no path, e.g. ``<stdin>``); one outside it (``..``, an absolute path, a symlink leading
    out) is refused unless ``allow_outside``. Numeric warnings of shapely / numpy never reach stderr.
    """
    import warnings

    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)  # degenerate input is refused by name, not warned about
        return _parse(data, source, allow_outside)


def _parse(data: Any, source: str, allow_outside: bool) -> Problem:
    try:
        if not isinstance(data, dict):
            got = "an empty file" if data is None else type(data).__name__
            raise InputError(f"the document must be a mapping of keys (problem, object, …), got {got}")
        data = dict(data)
        data.setdefault("name", Path(source).stem)
        model = _check_keys(data)
        try:
            spec = model.model_validate(data)
        except ValidationError as exc:
            raise _type_error(exc) from None
        check_common(spec, data)
        obj = getattr(spec, "object", None)
        limit = vertex_limit(data)
        geometry = None if obj is None else object_geometry(obj, source, limit=limit, allow_outside=allow_outside)
        geometry = registry.family_for(spec.problem).validate(spec, data, geometry)
        check_margin_room(spec, geometry)  # after the family's own checks of fixed edges, which name the edge
        if geometry is None:
            return Problem(spec=spec, source=source, polygon=None, center=None)
        problem = Problem(spec=spec, source=source, polygon=geometry.polygon, center=geometry.center,
                          outline=geometry.outline)
        _validate_lines(problem, data)
    except InputError as err:
        raise err.located(file=source) from None
    return problem


def _validate_lines(problem: Problem, data: dict) -> None:
    """The meaning checks again on the line view (collinear edges are one line): e.g. two contacts on
    two collinear edges are two contacts on one line."""
    from optigrip.models.line_view import line_view

    view = line_view(problem)
    if view is None:
        return
    p = view.problem
    try:
        registry.family_for(p.kind).validate(p.spec, data, Geometry(p.polygon, p.center, p.outline))
    except InputError as err:
        lines = "; ".join(f"line {L} = edges {', '.join(map(str, run))}"
                          for L, run in enumerate(view.edge_map.lines) if len(run) > 1)
        raise InputError(f"{err.message} (collinear edges are one line; this check numbers the lines in order, "
                         f"{lines})", key=err.key) from None


def load_problem(path: str | Path, *, allow_outside: bool = False) -> Problem:
    """Read, parse and validate one problem file; ``allow_outside`` lets its outline file lie outside the
    problem file's folder."""
    return parse_problem(load_yaml_file(path), str(path), allow_outside=allow_outside)


def spec_schema() -> dict:
    """JSON Schema of a problem file: the union of every registered kind's model, tagged by ``problem``."""
    from pydantic import TypeAdapter

    models = [model for fam in registry.families().values() for model in fam.kinds.values()]
    union = Annotated[Union[tuple(models)], Field(discriminator="problem")]  # noqa: UP007 - built at run time
    schema = TypeAdapter(union).json_schema()
    for model in schema.get("$defs", {}).values():  # `name` defaults to the file's stem
        if "name" in model.get("required", []):
            model["required"] = [k for k in model["required"] if k != "name"]
    schema["title"] = "optigrip problem"
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema
