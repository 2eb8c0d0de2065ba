"""The forces family's typed extras: per contact its cone (and for ``contact-forces`` its force split into
normal and tangential parts, and whether it is about to slip); per result μ*, its certificate, the ε
curve, a search's ranking, or the LP dual, the per-load answers and the resistance polar.

Declared in the family's registry entry (:mod:`.family`); built by :mod:`.solver`.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from optigrip.models.result import Extras
from optigrip.models.wrench import TorqueWeight

Vec2 = tuple[float, float]


@dataclass(frozen=True)
class ContactCone(Extras):
    """A contact's friction coefficient (its own, or the μ* found) and its cone's unit edges at it."""

    friction: float | None
    own_friction: bool
    cone: tuple[Vec2, Vec2] | None


@dataclass(frozen=True)
class ContactForce(Extras):
    """A contact's optimal force ``f = normal·n + tangential·t`` (``force_vector`` in x, y; the finger's
    ``force`` is its normal part), its coefficient, its cone's edges, and ``on_edge``:
    ``|tangential| = μ·normal`` with ``normal > 0`` (about to slip)."""

    force_vector: Vec2
    normal: float
    tangential: float
    friction: float
    on_edge: bool
    cone: tuple[Vec2, Vec2]


@dataclass(frozen=True)
class RankedPlacement(Extras):
    """One ranked edge tuple of a search: the least μ over its placements (exact), and its bound."""

    rank: int
    edges: tuple[int, ...]
    friction_required: float | None
    bound: float | None


@dataclass(frozen=True)
class RequirementExtras(Extras):
    """A friction-requirement result's extras.

    ``friction_required`` is μ* (None when no μ closes: ``infeasible``); ``friction`` the problem's μ and
    ``holds`` whether μ* < μ; ``bracket`` the bisection's ``[lower, upper]``; ``closed_form`` Nguyen's
    value (two contacts); ``certificate`` closure at μ*(1 + 1e-6) and the separating direction at
    μ*(1 − 1e-6); ``epsilon_curve`` ``(μ, ε)`` pairs from μ* to the problem's μ (L1 ε, weight λ)."""

    friction: float
    torque_weight: TorqueWeight
    contacts: int
    friction_required: float | None
    holds: bool
    bracket: tuple[float | None, float | None]
    closed_form: float | None
    certificate: Mapping[str, Any]
    epsilon_curve: tuple[tuple[float, float], ...] = ()
    edges: tuple[int, ...] | None = None
    ranking: tuple[RankedPlacement, ...] | None = None
    max_width: float | None = None


@dataclass(frozen=True)
class LoadAnswer(Extras):
    """One load's answer: the wrench ``[fx, fy, torque about G]``, status, optimal value, the dual value
    and direction (its certificate), or the separating direction when no forces balance it."""

    wrench: tuple[float, float, float]
    status: str
    value: float | None
    dual_value: float | None
    direction: tuple[float, float, float] | None
    normals: tuple[float, ...] | None


@dataclass(frozen=True)
class Polar(Extras):
    """The resistance polar: per direction angle (rad) of the load's force at ``point``, the largest
    magnitude held with every normal force ≤ ``force_limit`` (Ipopt, stacked), and HiGHS's value."""

    point: Vec2
    force_limit: float
    angles: tuple[float, ...]
    values: tuple[float, ...]
    reference: tuple[float, ...]


@dataclass(frozen=True)
class ForcesExtras(Extras):
    """A contact-forces result's extras: the objective key, the problem's μ, the load(s) and their answers
    (``loads``; the reported fingers are those of the load needing the most), and the polar."""

    objective_key: str
    friction: float
    loads: tuple[LoadAnswer, ...]
    worst_load: int | None
    polar: Polar | None = None


TYPES = (ContactCone, ContactForce, RankedPlacement, RequirementExtras, LoadAnswer, Polar, ForcesExtras)
