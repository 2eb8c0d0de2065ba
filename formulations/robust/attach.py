"""The post-solve step that gives a result its ``robustness`` record (docs/theory.md §5), for every family that
declares a ``placement`` hook in its registry entry.

The record is exact (the two co-rotational corners of :mod:`.corners`) and is cross-checked here by
evaluators that share no code with it: qhull's hull of the wrenches (ε) or the primal game by linear
programming (semiclosure F), at every corner of the box and at random points inside it (ε) or at the
worst corner (F; the tests sample its box densely). A disagreement marks the result's check as disagreeing, never hidden.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from optigrip.formulations.agreement import BRACKET_RTOL, EPSILON_UNIT, RTOL, agree
from optigrip.formulations.robust import corners
from optigrip.formulations.robust.model import Placement, resolve_tolerance
from optigrip.models.registry import family_for
from optigrip.models.result import Result
from optigrip.models.robustness import Interval, Robustness, RobustnessCheck
from optigrip.models.spec import Problem

#: Random points of the box the runtime check evaluates besides the corners (fixed seed: reproducible).
SAMPLES = 8


def placement(problem: Problem) -> Placement | None:
    """The family's declaration for this problem (None: the kind has no robustness report)."""
    hook = getattr(family_for(problem.kind), "placement", None)
    return None if hook is None or problem.polygon is None else hook(problem)


def with_robustness(problem: Problem, result: Result) -> Result:
    """``result`` with its ``robustness`` record, when its family declares one, the tolerance is not 0
    and the grip is a solved grip of edge fingers."""
    decl = placement(problem)
    if decl is None or result.status != "optimal" or not result.fingers:
        return result
    if any(f.edge is None or f.at is None or f.vertex is not None for f in result.fingers):
        return result
    delta = resolve_tolerance(decl.tolerance, problem.polygon.radius_about(problem.center))
    if delta <= 0.0:
        return result
    record = evaluate(problem, result, decl, delta)
    result = replace(result, robustness=record)
    if not record.check.agrees:
        details = {**result.check.details, "robustness": f"the worst case {record.worst_case} disagrees with "
                   f"its independent check {record.check.value} ({record.check.method})"}
        result = replace(result, check=replace(result.check, agrees=False, details=details))
    return result


def evaluate(problem: Problem, result: Result, decl: Placement, delta: float) -> Robustness:
    """The exact worst case of ``result``'s grip over the box ``±delta`` and its independent check."""
    poly = problem.polygon
    edges = [int(f.edge) for f in result.fingers]
    at = np.array([float(f.at) for f in result.fingers])
    b = corners.box(poly, problem.center, edges, at, delta, decl.quality, decl.friction, decl.torque_weight,
                    getattr(problem.spec, "margin", 0.0), decl.movable)
    nominal = float(corners.values(b, at[None])[0])
    w = corners.worst_case(b)
    check = independent_check(b, w)
    intervals = tuple(Interval(e, float(lo), float(hi), tuple(poly.point(e, lo)), tuple(poly.point(e, hi)))
                      for e, lo, hi in zip(edges, b.lo, b.hi))
    return Robustness(
        tolerance=delta, quality=result.objective.name, sense=result.objective.sense,
        nominal=_finite(nominal), worst_case=_finite(w.value), worst_corner=w.side, other_corner=_finite(w.other),
        relative_loss=corners.relative_loss(decl.quality, nominal, w.value), intervals=intervals,
        corner_at=tuple(float(a) for a in w.at), corner_points=tuple(tuple(poly.point(e, a)) for e, a in zip(edges, w.at)),
        check=check)


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def independent_check(b: corners.Box, w: corners.Worst) -> RobustnessCheck:
    """Recompute the worst case with evaluators that share no code with :mod:`.corners`: for ε the minimum
    by qhull over every corner and random interior points, for F the primal game at the worst corner; it
    must equal the two-corner value."""
    worst = w.value
    rng = np.random.default_rng(0)
    inside = b.lo + rng.random((SAMPLES, b.k)) * (b.hi - b.lo)
    if b.quality in ("l1", "linf"):
        pts = np.vstack([b.all_corners(), inside])
        ref = min(_epsilon_reference(b, W) for W in corners.wrenches(b, pts))
        method = f"qhull ε at all {2 ** b.k} corners and {SAMPLES} interior points"
        return RobustnessCheck(method, ref, agree(worst, ref, BRACKET_RTOL, EPSILON_UNIT), len(pts))
    ref = _game_reference(b, corners.wrenches(b, w.at))
    ok = (ref == worst == np.inf) or agree(worst, ref, RTOL)
    method = "primal game (LP over force directions) at the worst corner"
    return RobustnessCheck(method, _finite(ref), bool(ok), 1)


def _epsilon_reference(b: corners.Box, W: np.ndarray) -> float:
    from optigrip.formulations.force_closure.verify import epsilon_qhull
    from optigrip.formulations.friction.geometry import epsilon_qhull as epsilon_linf

    if b.quality == "l1":
        return max(0.0, epsilon_qhull(W))
    return max(0.0, epsilon_linf(W, "linf", b.grip.per))


def _game_reference(b: corners.Box, W: np.ndarray) -> float:
    from optigrip.formulations.semiclosure.primal import game

    return float(game(W[:, :2], W[:, 2], b.quality).value)
