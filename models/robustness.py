"""How fragile a grip is (docs/theory.md §5): its worst quality when every finger lands within ``±δ`` of where it was
sent along its edge, the record a result carries as ``robustness``.

By the corner theorem of docs/theory.md §5 the worst case over the box of positions is at one of two corners —
every finger at the low end of its interval (``side: "low"``, all slid against their edges' direction) or
every finger at the high end (``"high"``) — so the record is exact, not sampled.
"""
from __future__ import annotations

from dataclasses import dataclass

from optigrip.models.jsonable import jsonable


@dataclass(frozen=True)
class Interval:
    """One finger's positions under the tolerance: fractions ``lo..hi`` of ``edge`` (clipped to the edge
    and its margin; a finger the tolerance does not move has ``lo == hi``) and their end points."""

    edge: int
    lo: float
    hi: float
    start: tuple[float, float]
    end: tuple[float, float]

    def to_json(self) -> dict:
        return jsonable({"edge": self.edge, "from": self.lo, "to": self.hi, "points": [self.start, self.end]})


@dataclass(frozen=True)
class RobustnessCheck:
    """The record's independent cross-check: another evaluator at the corners and samples of the box."""

    method: str
    value: float | None  #: the reference's worst case (over every corner and the samples)
    agrees: bool
    samples: int

    def to_json(self) -> dict:
        return jsonable({"method": self.method, "value": self.value, "agrees": self.agrees,
                         "samples": self.samples})


@dataclass(frozen=True)
class Robustness:
    """The worst case of a grip's quality over its placement box.

    Attributes
    ----------
    tolerance
        δ, a length: each finger may land anywhere within ``δ`` of its position along its edge.
    quality
        What is scored: the result's objective name (``epsilon``, ``worst_case_total_force``, ...).
    sense
        ``max`` (ε: bigger is better, the worst case is the minimum) or ``min`` (F: the worst is the maximum).
    nominal
        The quality at the grip itself (the same evaluator as ``worst_case``).
    worst_case
        The worst quality over the box (ε clipped at 0: closure lost; F ``None``: infinite, closure lost).
    worst_corner
        ``"low"`` or ``"high"``: the corner where it is attained.
    other_corner
        The quality at the other corner.
    relative_loss
        The fraction of quality lost, in ``[0, 1]``: ``1 − ε_worst/ε`` for ε, ``1 − F/F_worst`` for F
        (``1/F`` is the zero-torque slice's inradius, the quality F measures); 1 when closure is lost.
    intervals
        Each finger's box, in the result's finger order.
    corner_at, corner_points
        The fingers' fractions and points at the worst corner.
    check
        The independent cross-check.
    """

    tolerance: float
    quality: str
    sense: str
    nominal: float | None
    worst_case: float | None
    worst_corner: str
    other_corner: float | None
    relative_loss: float
    intervals: tuple[Interval, ...]
    corner_at: tuple[float, ...]
    corner_points: tuple[tuple[float, float], ...]
    check: RobustnessCheck

    def to_json(self) -> dict:
        return jsonable({"tolerance": self.tolerance, "quality": self.quality, "sense": self.sense,
                         "nominal": self.nominal, "worst_case": self.worst_case,
                         "worst_corner": {"side": self.worst_corner, "at": list(self.corner_at),
                                          "points": [list(p) for p in self.corner_points]},
                         "other_corner": self.other_corner, "relative_loss": self.relative_loss,
                         "intervals": [i.to_json() for i in self.intervals], "check": self.check.to_json()})

    def summary(self) -> str:
        """The one line the text output prints."""
        def fmt(v):
            return "∞ (closure lost)" if v is None else f"{v:.6g}"
        return (f"robustness: ±{self.tolerance:.4g} per finger → worst {self.quality} {fmt(self.worst_case)} "
                f"(nominal {fmt(self.nominal)}, {100 * self.relative_loss:.3g} % lost) at the {self.worst_corner} "
                f"corner; check {'agrees' if self.check.agrees else 'DISAGREES'}")
