"""The robust optimum on fixed edges (docs/theory.md §5) for four primitive wrenches: the grip whose worst ε over
its box ``±δ`` along every edge is largest, certified.

A box of half-width δ around every finger is a set of contact regions of length ``2δ`` each; by the corner
theorem its worst ε is at least ``t`` iff both corners are, so the robust optimum is the largest level
``t`` at which the longest ``min_length`` regions (one SOCP per orientation,
:func:`optigrip.formulations.contact_regions.certificate.longest_regions`) still reach ``2δ`` — found by
bisection on ``t`` (the length shrinks monotonically with ``t``).  The result brackets the robust optimum
to the bisection's tolerance; the grip is the regions' centre.  At δ = 0 it is the nominal optimum.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.bisection import Probe, bisect
from optigrip.formulations.contact_regions.certificate import best_epsilon, longest_regions
from optigrip.formulations.contact_regions.faces import affine_faces
from optigrip.formulations.friction.geometry import contact, make_grip


@dataclass(frozen=True)
class RobustOptimum:
    """``lower ≤ max_x min_box ε ≤ upper``; ``centre`` (fractions) attains ``lower``; ``nominal``: max ε."""

    lower: float | None
    upper: float | None
    centre: np.ndarray | None
    nominal: float | None
    steps: int


def robust_optimum(poly, center, edges, friction: float, torque_weight: float, delta: float,
                   margin: float = 0.0, tol: float = 1e-9, fixed=None) -> RobustOptimum:
    """The robust optimum of four primitive wrenches (4 frictionless fingers, or 2 with friction);
    ``fixed``: per finger its fixed fraction or None (free; the tolerance moves only free fingers)."""
    fixed = [None] * len(edges) if fixed is None else list(fixed)
    grip = make_grip([contact(poly, e, margin, at) for e, at in zip(edges, fixed)], friction, torque_weight,
                     center)
    moving = np.array([f is None for f in fixed])
    faces = affine_faces(grip)
    lengths = np.array([poly.edge_length(e) for e in edges])
    t_max = float(np.linalg.norm(grip.D, axis=1).max())
    best = best_epsilon(faces, grip.lo, grip.hi, t_max, tol)
    if best.lower is None:
        return RobustOptimum(None, None, None, None, best.steps)
    if delta <= 0:
        return RobustOptimum(best.lower, best.upper, best.witness, best.lower, best.steps)

    def probe(t: float) -> Probe:
        r = longest_regions(faces, lengths, grip.lo, grip.hi, t, "min_length", moving)
        ok = r is not None and r.value >= 2 * delta
        return Probe(ok, witness=None if not ok else 0.5 * (r.lo + r.hi))

    if not moving.any():
        return RobustOptimum(best.lower, best.upper, best.witness, best.lower, best.steps)
    first = longest_regions(faces, lengths, grip.lo, grip.hi, 0.0, "min_length", moving)
    if first is None or first.value < 2 * delta:  # no box of that size closes anywhere
        return RobustOptimum(None, None, None, best.lower, best.steps)
    br = bisect(probe, 0.0, best.upper, sense="max", atol=tol * t_max, rtol=0.0)
    return RobustOptimum(br.lower, br.upper, br.witness, best.lower, best.steps + br.steps)
