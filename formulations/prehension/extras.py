"""Prehension's typed extras: what a prehension result adds to the common :class:`~optigrip.models.result.Result`.

Declared in the family's registry entry (:mod:`.family`); built by :mod:`.solver`.
The JSON keys are the field names (``H``, ``grip``, ``bound_W_over_mu``, ...), written at the result's top level.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from optigrip.models.result import Extras, jsonable


@dataclass(frozen=True)
class FingerLoad(Extras):
    """One finger's share of the weight: ``vertical_load = W λ_i`` carried by friction, and
    ``friction_share = |w_i| / (μ F_i)`` of its friction capacity (1 for the finger that limits the grip).
    A vertex finger says on which ``side`` of its normal cone H lies (``ahead`` or ``behind``);
    ``cone_slack = μ F_i − |w_i|`` is how far its force is from slipping (0 on the cone's edge)."""

    vertical_load: float
    friction_share: float | None
    side: str | None = None
    cone_slack: float | None = None

    def to_json(self) -> dict:
        out = {"vertical_load": self.vertical_load, "friction_share": self.friction_share,
               "cone_slack": self.cone_slack}
        if self.side is not None:
            out["side"] = self.side
        return jsonable(out)


@dataclass(frozen=True)
class RankedGrip(Extras):
    """One ranked candidate of a search: its features, forces and independent check."""

    rank: int
    contacts: str
    total_force: float | None
    max_force: float | None
    check: str
    check_value: float | None
    agrees: bool
    clearance: float | None


@dataclass(frozen=True)
class GripSummary:
    """The chosen grip: ``H`` (where the lines of action meet; None for an anti-parallel pair), its kind
    (``triple`` or ``antiparallel``), features, forces, and whether a finger uses a vertex's far side."""

    H: tuple[float, float] | None
    kind: str
    contacts: str
    total_force: float
    max_force: float
    far_side_used: bool


@dataclass(frozen=True)
class PrehensionExtras(Extras):
    """A prehension result's extras: the bound ``W/μ``, the grip (None without one), a search's ranking
    and the search certificate's details (None for fixed contacts)."""

    bound_W_over_mu: float
    grip: GripSummary | None = None
    ranking: tuple[RankedGrip, ...] | None = None
    search_details: Mapping[str, Any] | None = None

    @property
    def H(self) -> tuple[float, float] | None:
        return None if self.grip is None else self.grip.H

    def to_json(self) -> dict:
        out: dict[str, Any] = {"bound_W_over_mu": self.bound_W_over_mu}
        g = self.grip
        if g is not None:
            out.update({"H": g.H, "grip": g.kind, "contacts": g.contacts, "total_force": g.total_force,
                        "max_force": g.max_force, "far_side_used": g.far_side_used})
        if self.ranking is not None:
            out["ranking"] = [r.to_json() for r in self.ranking]
        if self.search_details is not None:
            out["search_details"] = self.search_details
        return jsonable(out)


TYPES = (PrehensionExtras, FingerLoad)
