"""One bisection for every quasiconcave certificate (docs/theory.md §3): bracket an optimum by probing levels.

A family's certificate supplies ``probe(t)``: a convex feasibility problem at level ``t`` that says
whether the level is attained and, if so, the value actually achieved there and a witness. For a
``max`` problem (ε) an attained level raises the lower bound; for a ``min`` problem (a worst-case force)
it lowers the upper bound. Unattained levels move the other end. The bracket is valid whatever the
tolerances, because each end only ever moves to a level that was proven or refuted.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Probe:
    """The answer at one level: attained or not, and the value achieved by a witness found on the way (it
    tightens the attainable end even when the level itself is refuted)."""

    attained: bool
    value: float | None = None
    witness: Any = None
    stop: bool = False  # the feasibility solver gave up: the level is neither proven nor refuted


@dataclass(frozen=True)
class Bracket:
    """``lower ≤ optimum ≤ upper``; ``witness`` achieves the end that the sense makes attainable."""

    lower: float
    upper: float
    witness: Any
    steps: int
    status: str  # converged | stalled (out of steps, or the solver gave up) | empty (no level attained)

    @property
    def gap(self) -> float:
        return self.upper - self.lower


def bisect(probe: Callable[[float], Probe], lower: float, upper: float, *, sense: str, rtol: float = 1e-8,
           atol: float = 0.0, max_steps: int = 200, grow: float = 2.0) -> Bracket:
    """Bracket the optimum of a quasiconcave (``max``) or quasiconvex (``min``) problem.

    Parameters
    ----------
    probe
        ``probe(t)`` for a level ``t``; see :class:`Probe`.
    lower, upper
        A valid initial bracket. For ``min`` the upper end may be ``inf``: levels then grow by ``grow``
        from ``lower`` until one is attained.
    sense
        ``"max"`` or ``"min"``.
    rtol, atol
        Stop when ``upper - lower <= max(atol, rtol * |end|)`` (relative to the problem's own scale).
    """
    if sense not in ("max", "min"):
        raise ValueError(f"sense must be 'max' or 'min', got {sense!r}")
    witness, steps, attained_any = None, 0, False
    trial = 0.5 * (lower + upper) if np.isfinite(upper) else max(grow * lower, lower + 1.0)
    while steps < max_steps:
        scale = max(abs(lower), abs(upper)) if np.isfinite(upper) else np.inf
        if np.isfinite(upper) and upper - lower <= max(atol, rtol * scale):
            return Bracket(lower, upper, witness, steps, "converged" if attained_any else "empty")
        p = probe(trial)
        steps += 1
        if p.stop:
            return Bracket(lower, upper, witness, steps, "stalled" if attained_any else "empty")
        if p.value is not None and (upper > p.value if sense == "min" else lower < p.value):
            witness, attained_any = p.witness, True
            upper, lower = (min(upper, p.value), lower) if sense == "min" else (upper, max(lower, p.value))
        if p.attained:
            if p.value is None:
                witness, attained_any = p.witness, True
            lower, upper = (max(lower, trial), upper) if sense == "max" else (lower, min(upper, trial))
        elif sense == "max":
            upper = min(upper, trial)
        else:
            lower = max(lower, trial)
        trial = 0.5 * (lower + upper) if np.isfinite(upper) else grow * trial
    return Bracket(lower, upper, witness, steps, "stalled" if attained_any else "empty")
