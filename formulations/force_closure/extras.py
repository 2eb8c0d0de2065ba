"""Force closure's typed extras (``force-closure`` and ``fourth-finger`` results): the free finger's
Proposition 3 ranges, a search's ranking, the λ used, the grip's unit wrenches.

Declared in the family's registry entry (:mod:`.family`); built by :mod:`optigrip.formulations.force_closure.solver`.
The JSON keys are those of docs/theory.md §4 (``free_finger``, ``torque_range``, ``R_fc``, ``tau_opt``, ...).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from optigrip.models.result import Extras, interval, jsonable
from optigrip.models.wrench import TorqueWeight

#: A torque range ``(lower, upper)``; an unbounded side is ``±inf`` (written ``null`` in JSON).
Range = tuple[float, float]


@dataclass(frozen=True)
class FixedFlag(Extras):
    """Whether a finger was fixed by the problem (``at`` given) or placed by the optimiser."""

    fixed: bool


@dataclass(frozen=True)
class FreeFinger:
    """Paper 001's view of the one free finger: its index, the torques its edge reaches (R4), the torques
    that close the grip (R_fc, None when none do), Proposition 3's optimum and the NLP's torque."""

    free_finger: int
    torque_range: Range
    R_fc: Range | None
    tau_opt: float | None
    tau_nlp: float | None = None


@dataclass(frozen=True)
class RankedAssignment(Extras):
    """One ranked edge multiset of a search."""

    rank: int
    edges: tuple[int, ...]
    at: tuple[float, ...] | None
    value: float | None
    status: str


@dataclass(frozen=True)
class ForceClosureExtras(Extras):
    """A force-closure or fourth-finger result's extras; a field that does not apply is None."""

    torque_weight: TorqueWeight
    free: FreeFinger | None = None
    edges: tuple[int, ...] | None = None  # a search's chosen multiset
    ranking: tuple[RankedAssignment, ...] | None = None  # a search's runners-up
    reason: str | None = None  # why an NLP answer was refused
    orientation: int | None = None
    wrenches: tuple[tuple[float, float, float], ...] | None = None  # the grip's unit wrenches (n, λτ)

    def to_json(self) -> dict:
        out: dict[str, Any] = {}
        f = self.free
        if f is not None:
            out.update({"free_finger": f.free_finger, "torque_range": interval(*f.torque_range),
                        "R_fc": None if f.R_fc is None else interval(*f.R_fc), "tau_opt": f.tau_opt})
            if f.tau_nlp is not None:
                out["tau_nlp"] = f.tau_nlp
        if self.edges is not None:
            out["edges"] = self.edges
        if self.ranking is not None:
            out["ranking"] = [r.to_json() for r in self.ranking]
        if self.reason is not None:
            out["reason"] = self.reason
        out.update(self.torque_weight.json_keys())
        if self.orientation is not None:
            out.update({"orientation": self.orientation, "wrenches": self.wrenches})
        return jsonable(out)


TYPES = (ForceClosureExtras, FixedFlag)
