"""Results in the user's terms (docs/theory.md §4 JSON): fingers, objective, cross-check, solver, expectation.

What a family adds is typed: :class:`Extras` records (frozen dataclasses each family declares in its
``extras.py``) on :attr:`Result.extras` and :attr:`Finger.extras`, beside the common records
(:class:`SearchStats`, ``warnings``, ``outline``); their JSON keys are written at the document's top level
(or the finger's), so the format does not change with the typing.

JSON encoding (``FORMAT_VERSION``): every document carries ``optigrip_version`` and ``format_version``;
a non-finite number is never written as a bare number — a value that is unknown or undefined is ``null``,
and a range that is unbounded on one side is an object ``{"lower": ..., "upper": ...}`` whose missing
side is ``null`` (use :func:`interval`). ``-0`` is written as ``0``.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from enum import StrEnum
from typing import TYPE_CHECKING, Any

from optigrip.models.jsonable import jsonable

if TYPE_CHECKING:
    from optigrip.models.robustness import Robustness

FORMAT_VERSION = "2"


class Status(StrEnum):
    """A result's status: ``optimal`` (solved and cross-checked, see ``check.agrees``), ``infeasible``
    (proven by a family's certificate — never by an NLP solver alone) or ``failed`` (anything else; the
    solver's own words are in ``solver.status``). A ``StrEnum``: it compares equal to, and is written to
    JSON as, its string."""

    OPTIMAL = "optimal"
    INFEASIBLE = "infeasible"
    FAILED = "failed"

    def __repr__(self) -> str:  # as the string it equals (a Result built from it is equal), e.g. in reprs
        return repr(self.value)


def interval(lower: float | None, upper: float | None) -> dict:
    """A range for JSON: ``{"lower", "upper"}``, an infinite or missing side ``null``."""
    def side(v):
        return None if v is None or not math.isfinite(float(v)) else float(v)
    return {"lower": side(lower), "upper": side(upper)}


def _plain(value):
    """A field value ready for :func:`jsonable`: records by their ``to_json``, sequences element-wise."""
    if hasattr(value, "to_json"):
        return value.to_json()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


@dataclass(frozen=True)
class Extras:
    """Base of a family's typed extras: what one family adds to a :class:`Result` or a :class:`Finger`.

    Each family declares frozen dataclasses deriving from this in its ``extras.py`` (and lists them in its
    registry declaration); readers use their attributes. ``to_json`` gives the JSON keys the result
    document carries (by default every field by name, nested records through their own ``to_json``);
    a family overrides it where a key is written only when it applies. The base itself has no fields
    (a result without extras).
    """

    def to_json(self) -> dict:
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if hasattr(value, "json_keys"):  # a record written as top-level keys (e.g. the torque weight)
                out.update(value.json_keys())
            else:
                out[f.name] = _plain(value)
        return jsonable(out)

    def __getitem__(self, key: str):
        """The JSON view by key, for code written against format 2's dicts; new code reads attributes."""
        return self.to_json()[key]

    def get(self, key: str, default=None):
        """Like ``dict.get`` on the JSON view (see :meth:`__getitem__`)."""
        return self.to_json().get(key, default)

    def __contains__(self, key: str) -> bool:
        return key in self.to_json()


NO_EXTRAS = Extras()


@dataclass(frozen=True)
class RawExtras(Extras):
    """Extras kept as their JSON data, for a result that had to cross a boundary its family's records
    cannot (e.g. a worker process whose extras would not pickle)."""

    data: Mapping[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict:
        return jsonable(dict(self.data))


@dataclass(frozen=True)
class Finger:
    """One finger of a grip: where it touches, which way it pushes, and how hard."""

    edge: int | None
    vertex: int | None
    at: float | None
    point: tuple[float, float] | None
    direction: tuple[float, float] | None
    torque: float | None
    force: float | None
    angle: float | None = None
    extras: Extras = NO_EXTRAS  #: the family's per-finger record (its ``extras.py``)
    near_vertex: int | None = None  #: the vertex this edge finger is within 1e-6 of (flagged, see ``warnings``)

    def to_json(self) -> dict:
        out = {"edge": self.edge, "vertex": self.vertex, "at": self.at, "point": self.point,
               "direction": self.direction, "torque": self.torque, "force": self.force}
        if self.angle is not None:
            out["angle"] = self.angle
        out.update(self.extras.to_json())
        if self.near_vertex is not None:
            out.update({"near_vertex": True, "near_vertex_index": self.near_vertex})
        return jsonable(out)


@dataclass(frozen=True)
class Objective:
    """The objective's name, sense (``min`` / ``max``) and value; ``bound`` is a proven bound on the optimum
    from the independent check (an upper bound for ``max``, a lower bound for ``min``), when there is one."""

    name: str
    sense: str
    value: float | None
    bound: float | None = None


@dataclass(frozen=True)
class Check:
    """An independent cross-check of the NLP's answer.

    ``lower`` and ``upper`` are the certified bracket on the optimum, where the check proves one (None: no
    bound proven on that side); ``details`` holds everything the family's check reports, the bracket too
    under the keys ``lower`` / ``upper`` (as the JSON writes it). Either way of giving the bracket fills
    the other; giving both with different values is an error.
    """

    method: str
    value: float | None
    agrees: bool
    details: Mapping[str, Any] = field(default_factory=dict)
    lower: float | None = None
    upper: float | None = None

    def __post_init__(self):
        details, changed = dict(self.details), False
        for side in ("lower", "upper"):
            mine, given = getattr(self, side), details.get(side)
            if mine is not None and given is not None and float(given) != float(mine):
                raise ValueError(f"Check.{side} is {mine!r} but details[{side!r}] is {given!r}: give it once")
            if mine is not None and given is None:
                details[side], changed = float(mine), True
            value = mine if mine is not None else given
            object.__setattr__(self, side, None if value is None else float(value))
        if changed:
            object.__setattr__(self, "details", details)

    def to_json(self) -> dict:
        return jsonable({"method": self.method, "value": self.value, "agrees": self.agrees, **self.details})


@dataclass(frozen=True)
class SolverInfo:
    name: str
    status: str
    iterations: int
    seconds: float
    solves: int = 1

    def to_json(self) -> dict:
        return jsonable({"name": self.name, "status": self.status, "iterations": self.iterations,
                          "seconds": self.seconds, "solves": self.solves})


@dataclass(frozen=True)
class SearchStats:
    """What a search did and why its answer is the best: every candidate is solved, pruned by a bound
    that is itself a certificate, or reported as failed (never silently dropped)."""

    candidates: int
    pruned_by_bound: int
    solved: int
    failed: int = 0
    seconds: float = 0.0
    bound_gap: float | None = None  # best remaining bound minus incumbent at the stop (<= 0: proven)
    exhaustive: bool = False
    failed_candidates: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return jsonable({"candidates": self.candidates, "pruned_by_bound": self.pruned_by_bound,
                          "solved": self.solved, "failed": self.failed, "seconds": self.seconds,
                          "bound_gap": self.bound_gap, "exhaustive": self.exhaustive,
                          "failed_candidates": list(self.failed_candidates)})


@dataclass(frozen=True)
class Units:
    """The units a result's numbers are in: ``length`` from ``object.units``, ``force`` from the unit of
    ``weight`` when one is given; None where the problem names none (then numbers are in the input's own
    unit).  Torques are force × length; the torque weight λ is 1/length."""

    length: str | None = None
    force: str | None = None

    @property
    def torque(self) -> str | None:
        """The unit of a torque: force·length (``force`` standing for the forces' own unit when unnamed)."""
        if self.length is None and self.force is None:
            return None
        return f"{self.force or 'force'}·{self.length or 'length'}"

    def to_json(self) -> dict:
        return {"length": self.length, "force": self.force, "torque": self.torque}


@dataclass(frozen=True)
class Expectation:
    """Outcome of a problem's ``expect`` block."""

    value: float | None
    tolerance: float
    status: str | None
    met: bool
    reason: str = ""

    def to_json(self) -> dict:
        return jsonable({"value": self.value, "tolerance": self.tolerance, "status": self.status,
                          "met": self.met, "reason": self.reason})


#: How many fingers :meth:`Result.__str__` lists one a line (the rest are counted).
SHOWN_FINGERS = 6


def _g(x) -> str:
    """A number to 6 significant digits, never ``-0``; ``—`` for none."""
    if x is None:
        return "—"
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    text = f"{x:.6g}"
    return "0" if float(text) == 0 else text


def _finger_line(i: int, f: Finger, scale: float) -> str:
    where = (f"vertex {f.vertex}" if f.vertex is not None
             else f"edge {f.edge} at {_g(f.at)}" if f.edge is not None else "free")
    if f.point is None:
        point = ""
    else:  # a coordinate at round-off of the grip's size is 0 (not -1.5e-16)
        x, y = (0.0 if abs(float(c)) <= 1e-12 * scale else c for c in f.point)
        point = f"  ({_g(x)}, {_g(y)})"
    force = "" if f.force is None else f"  force {_g(f.force)}"
    return f"  {i}: {where}{point}{force}"


def summary_lines(result: Result) -> list[str]:
    """The lines of :meth:`Result.__str__`: what a person reads first, short enough for a notebook cell."""
    lines = [f"{result.problem} {result.name!r}: {result.status}"]
    obj = result.objective
    if result.status == Status.OPTIMAL:
        bound = "" if obj.bound is None else f" (bound {_g(obj.bound)})"
        lines.append(f"{obj.sense} {obj.name} = {_g(obj.value)}{bound}")
    if result.error:
        lines.append(f"error: {result.error[:200]}")
    why = result.check.details.get("reason") or result.check.details.get("proof")
    if result.status == Status.INFEASIBLE and isinstance(why, str):
        lines.append(f"why: {why[:160]}")
    shown = result.fingers[:SHOWN_FINGERS]
    if shown:
        lines.append("fingers:")
        scale = max((abs(float(c)) for f in result.fingers if f.point is not None for c in f.point), default=0.0)
        lines += [_finger_line(i, f, scale) for i, f in enumerate(shown, 1)]
        if len(result.fingers) > len(shown):
            lines.append(f"  … {len(result.fingers) - len(shown)} more (to_dict()['fingers'])")
    chk = result.check
    bracket = ("" if chk.lower is None and chk.upper is None
               else f", bracket [{_g(chk.lower)}, {_g(chk.upper)}]")
    lines.append(f"check: {chk.method[:60]} {'agrees' if chk.agrees else 'DISAGREES'}"
                 f" (value {_g(chk.value)}{bracket})")
    if result.expect is not None:
        lines.append(f"expect: {'met' if result.expect.met else 'NOT met: ' + result.expect.reason[:120]}")
    return lines


@dataclass(frozen=True)
class Result:
    """The answer to one problem, as the JSON of docs/theory.md §4 reports it."""

    name: str
    problem: str
    status: Status  #: a :class:`Status` (a plain string of one is converted)
    objective: Objective
    fingers: tuple[Finger, ...]
    check: Check
    solver: SolverInfo
    extras: Extras = NO_EXTRAS  #: the family's typed record (its ``extras.py``; JSON keys at the top level)
    expect: Expectation | None = None
    source: str | None = None
    search: SearchStats | None = None
    error: str | None = None  # why a solve raised (the result is then ``failed``)
    warnings: tuple[str, ...] = ()  #: e.g. a finger on a corner, with the margin that avoids it
    outline: Mapping[str, Any] | None = None  #: how the part's outline was read (format, unit, counts)
    robustness: Robustness | None = None  #: the worst case under placement error (models/robustness.py)
    seconds: float | None = None  #: wall time of the whole problem (search, NLPs, checks), set by the pipeline
    units: Units | None = None  #: the units of lengths, forces and torques (set by the pipeline)

    def __post_init__(self):
        if type(self.status) is not Status:
            object.__setattr__(self, "status", Status(self.status))

    def __str__(self) -> str:
        """A short summary a person reads: kind and name, status, the objective with its proven bound, one
        line a finger (at most :data:`SHOWN_FINGERS`), the check's verdict; everything else is in
        :meth:`to_dict`."""
        return "\n".join(summary_lines(self))

    def _repr_html_(self) -> str:
        """The summary and the figure (an embedded PNG), for notebooks; the figure needs the problem's
        geometry, read from :attr:`source` (see ``optigrip.plot``), and is left out when that is not a file."""
        import html

        head = f"<pre>{html.escape(str(self))}</pre>"
        try:
            import base64
            import io

            import optigrip  # the public namespace's plot (the figure lives in the reporting layer)

            buf = io.BytesIO()
            optigrip.plot(self).savefig(buf, format="png", dpi=80)
        except Exception as exc:  # noqa: BLE001 - a summary without its figure beats no summary at all
            return f"{head}<p><i>no figure: {html.escape(str(exc))}</i></p>"
        data = base64.b64encode(buf.getvalue()).decode("ascii")
        return f'{head}<img alt="{html.escape(self.name)}" src="data:image/png;base64,{data}"/>'

    @property
    def ok(self) -> bool:
        """Solved (optimal or proven infeasible), cross-check agreeing, expectation met."""
        return (self.error is None and self.status in (Status.OPTIMAL, Status.INFEASIBLE) and self.check.agrees
                and (self.expect is None or self.expect.met))

    def with_expect(self, expect_spec) -> Result:
        """Evaluate an ``expect`` block (``models.spec.ExpectSpec``) against this result."""
        if expect_spec is None:
            return self
        want_status = expect_spec.status or ("optimal" if expect_spec.value is not None else None)
        reasons = []
        if want_status is not None and self.status != want_status:
            reasons.append(f"status {self.status}, expected {want_status}")
        if expect_spec.value is not None:
            got = self.objective.value
            if got is None or not abs(got - expect_spec.value) <= expect_spec.tolerance:
                reasons.append(f"value {got}, expected {expect_spec.value} ± {expect_spec.tolerance}")
        exp = Expectation(expect_spec.value, expect_spec.tolerance, want_status, not reasons, "; ".join(reasons))
        return replace(self, expect=exp)

    def to_json(self, indent: int | None = 2) -> str:
        """The JSON document (docs/theory.md §4) as text, the same bytes the CLI's ``--json`` writes for one result."""
        import json

        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def to_dict(self) -> dict:
        """The JSON document (docs/theory.md §4) as plain data: dicts, lists, strings, finite floats and ``None``."""
        from optigrip import __version__

        out = {"optigrip_version": __version__, "format_version": FORMAT_VERSION,
               "name": self.name, "problem": self.problem, "status": self.status.value,
               "objective": jsonable({"name": self.objective.name, "sense": self.objective.sense,
                                       "value": self.objective.value if self.status == "optimal" else None,
                                       "bound": self.objective.bound}),
               "fingers": [f.to_json() for f in self.fingers],
               "check": self.check.to_json(),
               "solver": self.solver.to_json()}
        out.update(self.extras.to_json())
        if self.warnings:
            out["warnings"] = list(self.warnings)
        if self.outline is not None:
            out["outline"] = jsonable(dict(self.outline))
        if self.robustness is not None:
            out["robustness"] = self.robustness.to_json()
        if self.search is not None:
            out["search"] = self.search.to_json()
        if self.expect is not None:
            out["expect"] = self.expect.to_json()
        if self.seconds is not None:
            out["seconds"] = self.seconds
        if self.units is not None:
            out["units"] = self.units.to_json()
        if self.source is not None:
            out["file"] = self.source
        if self.error is not None:
            out["error"] = self.error
        return out
