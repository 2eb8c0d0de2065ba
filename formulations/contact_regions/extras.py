"""Contact regions' typed extras: the level, the edges' best ε, each finger's region, the worst corner,
the certificate and the ranking of edge assignments.  Built by :mod:`.solver`."""
from __future__ import annotations

from dataclasses import dataclass

from optigrip.models.result import Extras
from optigrip.models.wrench import TorqueWeight

Vec2 = tuple[float, float]


@dataclass(frozen=True)
class Region(Extras):
    """One finger's region on its edge: fractions ``from``–``to``, end points and length."""

    region_from: float
    region_to: float
    region_points: tuple[Vec2, Vec2]
    length: float

    def to_json(self) -> dict:
        from optigrip.models.result import jsonable
        return jsonable({"from": self.region_from, "to": self.region_to, "points": self.region_points,
                         "length": self.length})


@dataclass(frozen=True)
class RankedAssignment(Extras):
    """One ranked edge assignment: its regions' value (ℓ or the sum) and the level it was solved at."""

    rank: int
    edges: tuple[int, ...]
    value: float
    level: float
    best_epsilon: float


@dataclass(frozen=True)
class ContactRegionsExtras(Extras):
    """A contact-regions result's extras."""

    friction: float
    torque_weight: TorqueWeight
    level: float                   #: t, the ε every grip of the regions reaches
    level_rule: str                #: "at_least" or "fraction"
    fraction: float | None         #: φ when the level is a fraction of the best ε
    best_epsilon: float | None     #: the edges' best ε (lower end of its bisection bracket)
    best_epsilon_upper: float | None
    edges: tuple[int, ...] | None = None
    worst_corner: str | None = None              #: "low" or "high"
    worst_corner_epsilon: float | None = None    #: exact ε at the worse corner (≥ level)
    corner_epsilons: tuple[float, float] | None = None  #: ε at the low and the high corner
    worst_corner_points: tuple[Vec2, ...] | None = None
    ranking: tuple[RankedAssignment, ...] | None = None


TYPES = (ContactRegionsExtras, Region, RankedAssignment)
