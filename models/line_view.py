"""The line view of a problem: the part with one edge per straight run, as every family searches it, and
the way back to the user's edges (issue 20 §1).

A polygon with collinear vertices is the same part as the polygon of its corners.  :func:`line_view`
gives the problem on that polygon (fixed features renumbered: a user edge becomes its line, restricted
to the part of the line the user edge covers; a fraction ``at`` becomes the line's fraction; a vertex
its corner) and :meth:`LineView.restore` turns the answer back into the user's terms: every finger on
the user edge that contains it, with the fraction along that edge, and the ranked runners-up's edges
and fractions likewise.  A line of several user edges is named by its first edge where no position says
which one (a runner-up without fractions); the result's ``outline`` block lists the lines.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, fields, is_dataclass, replace
from typing import Any

from pydantic import BaseModel

from optigrip.models.lines import EdgeMap
from optigrip.models.polygon import Polygon


@dataclass(frozen=True, eq=False)
class LineView:
    """A problem on the polygon of corners, and what :meth:`restore` needs to map an answer back.

    Attributes
    ----------
    problem
        The problem the family solves (``polygon`` of corners, spec renumbered to lines and corners).
    user
        The problem as the user gave it.
    edge_map
        The user's edges against the lines.
    requested
        Line -> the user edges the fixed features without ``at`` named on it (their windows), in order.
    """

    problem: Any
    user: Any
    edge_map: EdgeMap
    requested: dict[int, tuple[int, ...]]

    def outline_block(self) -> dict:
        """What the result's ``outline`` block says about the lines."""
        em = self.edge_map
        return {"collinear_vertices": list(em.collinear_vertices),
                "lines": [list(run) for run in em.lines if len(run) > 1]}

    def restore(self, result):
        """``result`` (in lines and corners) in the user's edges, vertices and fractions."""
        em = self.edge_map
        fingers, misplaced = list(result.fingers), []
        slots = {L: sorted(edges, key=lambda e: em.window(e)[1]) for L, edges in self.requested.items()}
        by_line: dict[int, list[int]] = {}
        for k, f in enumerate(fingers):
            if f.edge is not None and f.vertex is None and f.at is not None:
                by_line.setdefault(f.edge, []).append(k)
        for L, ks in by_line.items():
            order = sorted(ks, key=lambda k: fingers[k].at)
            want = slots.get(L)
            for pos, k in enumerate(order):
                f = fingers[k]
                prefer = want[pos] if want and len(want) == len(order) else None
                edge, at = em.to_edge(L, f.at, prefer)
                if want and prefer is None and edge not in want or prefer is not None and edge != prefer:
                    misplaced.append(k)
                fingers[k] = replace(f, edge=edge, at=at)
        for k, f in enumerate(fingers):
            changes = {}
            if f.vertex is not None:
                changes["vertex"] = em.corners[f.vertex]
            if f.edge is not None and (f.at is None or f.vertex is not None) and k not in sum(by_line.values(), []):
                changes["edge"] = em.lines[f.edge][0]
            if changes:
                fingers[k] = replace(f, **changes)
        finger_edges = tuple(f.edge for f in fingers)
        out = replace(result, fingers=tuple(fingers), extras=_remap(result.extras, em, finger_edges))
        if misplaced:
            where = ", ".join(str(k + 1) for k in sorted(misplaced))
            note = (f"finger(s) {where}: the best grip on the line puts them outside the collinear user edge "
                    "they were fixed to; that restriction was not solved")
            out = replace(out, check=replace(out.check, agrees=False,
                                             details={**out.check.details, "collinear_restriction": note}),
                          warnings=(*out.warnings, note))
        return out


def _remap(obj, em: EdgeMap, finger_edges: tuple):
    """Edge indices, fractions and contact labels of a family's extras record, from lines to user edges."""
    if isinstance(obj, (list, tuple)) and obj and is_dataclass(obj[0]):
        return type(obj)(_remap(o, em, finger_edges) for o in obj)
    if not is_dataclass(obj) or isinstance(obj, type):
        return obj
    names = {f.name for f in fields(obj)}
    changes: dict[str, Any] = {}
    edges = getattr(obj, "edges", None) if "edges" in names else None
    ats = getattr(obj, "at", None) if "at" in names else None
    if isinstance(edges, tuple) and all(isinstance(e, int) for e in edges):
        if isinstance(ats, tuple) and len(ats) == len(edges):
            pairs = [em.to_edge(L, t) for L, t in zip(edges, ats)]
            changes["edges"] = tuple(e for e, _ in pairs)
            changes["at"] = tuple(a for _, a in pairs)
        elif len(edges) == len(finger_edges) and sorted(em.line_of(e)[0] for e in finger_edges
                                                        if e is not None) == sorted(edges):
            changes["edges"] = _match(edges, finger_edges, em)
        else:
            changes["edges"] = tuple(em.lines[L][0] for L in edges)
    for name in names - {"edges", "at"}:
        value = getattr(obj, name)
        if name == "contacts" and isinstance(value, str):
            changes[name] = _relabel(value, em)
        elif is_dataclass(value) or isinstance(value, (list, tuple)) and value and is_dataclass(value[0]):
            changes[name] = _remap(value, em, finger_edges)
    return replace(obj, **changes) if changes else obj


def _match(lines: tuple, finger_edges: tuple, em: EdgeMap) -> tuple:
    """Each line of ``lines`` as the user edge of a finger on it (one finger each)."""
    left = [e for e in finger_edges if e is not None]
    out = []
    for L in lines:
        e = next(x for x in left if em.line_of(x)[0] == L)
        left.remove(e)
        out.append(e)
    return tuple(out)


def _relabel(text: str, em: EdgeMap) -> str:
    text = re.sub(r"\bedge (\d+)", lambda m: f"edge {em.label(int(m.group(1)))}", text)
    return re.sub(r"\bvertex (\d+)", lambda m: f"vertex {em.corners[int(m.group(1))]}", text)


def _spec_remap(model, em: EdgeMap, windows: dict[int, list[tuple[int, float, float]]]):
    """The spec with user edges, fractions and vertices renumbered to lines and corners."""
    if isinstance(model, tuple):
        return tuple(_spec_remap(m, em, windows) for m in model)
    if not isinstance(model, BaseModel):
        return model
    data = dict(model.__dict__)
    changes: dict[str, Any] = {}
    if "edge" in data and isinstance(data["edge"], int) and not isinstance(data["edge"], bool):
        e, at = data["edge"], data.get("at")
        if at is None:
            L, t0, t1 = em.window(e)
            windows.setdefault(L, []).append((e, t0, t1))
            changes["edge"] = L
        else:
            changes["edge"], changes["at"] = em.to_line(e, at)
    if "vertex" in data and isinstance(data["vertex"], int) and em.corner_of(data["vertex"]) is not None:
        changes["vertex"] = em.corner_of(data["vertex"])
    if isinstance(data.get("edges"), tuple) and all(isinstance(e, int) for e in data["edges"]):
        out = []
        for e in data["edges"]:
            L, t0, t1 = em.window(e)
            windows.setdefault(L, []).append((e, t0, t1))
            out.append(L)
        changes["edges"] = tuple(out)
    for name, value in data.items():
        if name not in changes and name != "object" and (isinstance(value, BaseModel) or isinstance(value, tuple)
                                                         and value and isinstance(value[0], BaseModel)):
            changes[name] = _spec_remap(value, em, windows)
    return model.model_copy(update=changes) if changes else model


def line_view(problem) -> LineView | None:
    """The problem on its polygon of corners, or None when every vertex is a corner (nothing to do)."""
    poly: Polygon | None = problem.polygon
    if poly is None or poly.edge_map.identity:
        return None
    em = poly.edge_map
    windows: dict[int, list[tuple[int, float, float]]] = {}
    spec = _spec_remap(problem.spec, em, windows)
    spans = tuple((L, min(w[1] for w in ws), max(w[2] for w in ws)) for L, ws in sorted(windows.items())
                  if (min(w[1] for w in ws), max(w[2] for w in ws)) != (0.0, 1.0))
    requested = {L: tuple(w[0] for w in ws) for L, ws in windows.items() if len(em.lines[L]) > 1}
    reduced = replace(problem, spec=spec, polygon=poly.reduced(spans))
    return LineView(reduced, problem, em, requested)
