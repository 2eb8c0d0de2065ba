"""Friction grasps' typed extras: μ, λ, the quality, the contacts' friction cones, the certified bracket
and the ranking of the edge tuples.

Declared in the family's registry entry (:mod:`.family`); built by :mod:`optigrip.formulations.friction.solver`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from optigrip.models.result import Extras, jsonable
from optigrip.models.wrench import TorqueWeight

Vec2 = tuple[float, float]


@dataclass(frozen=True)
class ContactCone(Extras):
    """A contact's friction cone: its two unit edge directions ``n ± μ t`` (normalised), and whether the
    problem fixed the contact."""

    cone_edges: tuple[Vec2, Vec2]
    fixed: bool


@dataclass(frozen=True)
class Bracket(Extras):
    """``lower`` (qhull ε at the grip) ≤ max ε ≤ ``upper`` (branch and bound), ``gap`` relative to lower."""

    lower: float
    upper: float
    gap: float


@dataclass(frozen=True)
class RankedTuple(Extras):
    """One ranked edge tuple: the best ε found on it and its certified upper bound."""

    rank: int
    edges: tuple[int, ...]
    best_found: float
    upper_bound: float


@dataclass(frozen=True)
class FrictionExtras(Extras):
    """A friction-grasp result's extras; the grip's fields are None when there is no grip."""

    friction: float
    torque_weight: TorqueWeight
    quality: str
    contacts: int
    max_width: float | None
    edges: tuple[int, ...] | None = None
    wrenches: tuple[tuple[float, float, float], ...] | None = None  # the primitive wrenches at the grip
    bracket: Bracket | None = None
    ranking: tuple[RankedTuple, ...] | None = None
    friction_required: float | None = None  # μ* of the grip: the least μ at which it still closes

    def to_json(self) -> dict:
        out: dict[str, Any] = {"friction": self.friction, **self.torque_weight.json_keys(),
                               "quality": self.quality, "contacts": self.contacts, "max_width": self.max_width}
        if self.edges is not None:
            out.update({"edges": self.edges, "wrenches": self.wrenches, "bracket": self.bracket.to_json(),
                        "ranking": [r.to_json() for r in self.ranking], "friction_required": self.friction_required})
        return jsonable(out)


TYPES = (FrictionExtras, ContactCone)
