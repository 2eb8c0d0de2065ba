"""Physics flags on a solved result: an impossible value is not an optimum, and fingers on a corner
(where the edge normal is undefined) are flagged."""
from __future__ import annotations

import math
from dataclasses import replace

from optigrip.models.result import Result
from optigrip.models.spec import Problem

#: A finger closer than this fraction of its edge's length to an end sits on the corner.
NEAR_VERTEX = 1e-6


def refuse_absurd(result: Result) -> Result:
    """An ``optimal`` result whose value is non-finite or not positive becomes ``failed``.

    Every objective here is positive at an optimum (ε > 0 in force closure, finger forces > 0 to hold
    a load), or zero where the independent check certifies exactly zero (the least friction of contacts
    that close without any); anything else is a numerical breakdown, reported with a disagreeing check,
    never hidden.
    """
    v = result.objective.value
    if result.status != "optimal" or (v is not None and math.isfinite(v) and v > 0):
        return result
    if v == 0 and result.check.agrees and result.check.value == 0:
        return result  # a zero the independent check itself certifies (e.g. no friction needed) is an answer
    check = replace(result.check, agrees=False,
                    details={**result.check.details, "refused": f"objective value {v!r} is not a finite "
                                                               "positive number"})
    return replace(result, status="failed", check=check)


def flag_near_vertices(problem: Problem, result: Result) -> Result:
    """Mark edge fingers within ``NEAR_VERTEX`` (relative to the edge length) of a vertex.

    Such a finger has ``near_vertex`` set to the vertex index; the result's ``warnings``
    (printed by the text report) says which finger and what ``margin`` keeps
    fingers off the corners.  Vertex contacts (prehension at a reflex vertex) are meant to be there.
    """
    poly = problem.polygon
    if poly is None or not result.fingers:
        return result
    shortest = min(poly.edge_length(i) for i in range(poly.n))
    fingers, warnings = [], list(result.warnings)
    for k, f in enumerate(result.fingers):
        if f.edge is None or f.at is None or f.vertex is not None:
            fingers.append(f)
            continue
        end = 0 if f.at <= 0.5 else 1
        gap = f.at if end == 0 else 1.0 - f.at
        if gap > NEAR_VERTEX:
            fingers.append(f)
            continue
        vertex = (f.edge + end) % poly.n
        if vertex in poly.collinear_vertices or vertex in poly.smooth:  # no corner there (issue 20)
            fingers.append(f)
            continue
        length = poly.edge_length(f.edge)
        fingers.append(replace(f, near_vertex=vertex))
        warnings.append(f"finger {k + 1} on edge {f.edge} is {gap * length:.3g} from vertex {vertex} (at = "
                        f"{f.at:.9g}), where the edge's normal is undefined; to keep fingers off the corners "
                        f"set margin (a length), e.g. margin: {1e-2 * shortest:.3g}")
    if not warnings:
        return result
    return replace(result, fingers=tuple(fingers), warnings=tuple(warnings))
