"""Form closure's typed extras: the grip's quadruple, the worst load point and direction, the value per load
point (the table) and the ranking of the search.

Declared in the family's registry entry (:mod:`.family`); built by :mod:`.solver`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from optigrip.models.result import Extras, jsonable


@dataclass(frozen=True)
class LoadPointValue(Extras):
    """One load point: where, its value ``F_v`` (primal LP over force directions), its worst unit force."""

    point: tuple[float, float]
    value: float
    direction: tuple[float, float]


@dataclass(frozen=True)
class RankedGrip(Extras):
    """One ranked quadruple: its certified value (upper end), bracket lower end, orientation, fractions."""

    rank: int
    edges: tuple[int, ...]
    value: float
    lower: float
    orientation: int
    at: tuple[float, ...]


@dataclass(frozen=True)
class FormClosureExtras(Extras):
    """A form-closure result's extras (``edges`` None when there is no grip)."""

    candidates: int
    no_closure: int
    edges: tuple[int, ...] | None = None
    orientation: int | None = None
    worst_point: tuple[float, float] | None = None
    worst_direction: tuple[float, float] | None = None
    load_points: tuple[LoadPointValue, ...] = ()
    ranking: tuple[RankedGrip, ...] = ()
    given_points: bool = False

    def to_json(self) -> dict:
        out: dict[str, Any] = {"candidates": self.candidates, "no_closure": self.no_closure,
                               "edges": self.edges, "orientation": self.orientation,
                               "worst_point": self.worst_point, "worst_direction": self.worst_direction,
                               "load_points": [p.to_json() for p in self.load_points],
                               "given_points": self.given_points,
                               "ranking": [r.to_json() for r in self.ranking]}
        return jsonable(out)

    def table(self) -> str:
        """The value per load point, worst first, as a Markdown table."""
        rows = sorted(self.load_points, key=lambda p: -p.value)
        lines = ["| load point | F | worst force direction |", "|---|---|---|"]
        lines += [f"| ({p.point[0]:.6g}, {p.point[1]:.6g}) | {p.value:.6g} | "
                  f"({p.direction[0]:.4f}, {p.direction[1]:.4f}) |" for p in rows]
        return "\n".join(lines)


TYPES = (FormClosureExtras, LoadPointValue, RankedGrip)
