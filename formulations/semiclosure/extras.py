"""Semiclosure's typed extras: the chosen quadruple, the worst disturbing push, the ranking and the
candidate counts of the search.

Declared in the family's registry entry (:mod:`.family`); built by :mod:`optigrip.formulations.semiclosure.solver`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from optigrip.models.result import Extras, jsonable


@dataclass(frozen=True)
class QuadrupleCounts(Extras):
    """How many edge quadruples there were, were skipped by their directions, passed the sign test,
    were solved, and failed in the NLP."""

    candidates: int
    skipped_directions: int
    sign_test_feasible: int
    solved: int
    nlp_failures: int


@dataclass(frozen=True)
class RankedQuadruple(Extras):
    """One ranked quadruple: its grip, the certificate's upper end, where the grip came from."""

    rank: int
    edges: tuple[int, ...]
    value: float
    orientation: int
    at: tuple[float, ...]
    certificate: float | None
    source: str
    solver_status: str


@dataclass(frozen=True)
class SemiclosureGrip:
    """The chosen grip's quadruple and closure orientation, where its start came from, and the unit push
    through G that is worst for it."""

    edges: tuple[int, ...]
    orientation: int
    grip_source: str
    worst_direction: tuple[float, float]


@dataclass(frozen=True)
class SemiclosureExtras(Extras):
    """A semiclosure result's extras (``grip`` None when there is no grip)."""

    quadruples: QuadrupleCounts
    grip: SemiclosureGrip | None = None
    ranking: tuple[RankedQuadruple, ...] | None = None
    seconds_total: float | None = None

    @property
    def worst_direction(self) -> tuple[float, float] | None:
        return None if self.grip is None else self.grip.worst_direction

    def to_json(self) -> dict:
        out: dict[str, Any] = {}
        ranking = None if self.ranking is None else [r.to_json() for r in self.ranking]
        g = self.grip
        if g is not None:
            out.update({"edges": g.edges, "orientation": g.orientation, "grip_source": g.grip_source,
                        "worst_direction": g.worst_direction, "ranking": ranking,
                        "quadruples": self.quadruples.to_json(), "seconds_total": self.seconds_total})
        else:
            out["quadruples"] = self.quadruples.to_json()
            if ranking is not None:
                out["ranking"] = ranking
        return jsonable(out)


TYPES = (SemiclosureExtras,)
