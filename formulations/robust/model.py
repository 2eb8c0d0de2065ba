"""What a family declares about placement error: the ``placement_tolerance`` key and, per solved problem,
which fingers a placement error moves and how their grip is scored (:class:`Placement`).

A family's ``family.py`` adds ``placement_tolerance: Tolerance = "auto"`` to its spec models and declares
``placement=<function problem -> Placement | None>`` in its registry entry; the pipeline's post-solve step
(:mod:`.attach`) does the rest.  This module is light (pydantic and the standard library only).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

from pydantic import AfterValidator, Field
from pydantic_core import PydanticCustomError

from optigrip.models.spec import Num


def _non_negative(value):
    if value != "auto" and not value >= 0:
        raise PydanticCustomError("placement_tolerance", "must be a length ≥ 0 (0 switches it off) or 'auto' "
                                  "(0.01·ρ)")
    return value


#: The ``placement_tolerance`` key: a length ≥ 0 (0 switches the robustness report off) or ``auto``.
Tolerance = Annotated[Num | Literal["auto"], AfterValidator(_non_negative)]


def tolerance_field():
    """The ``placement_tolerance`` key (δ) of the kinds that report their robustness."""
    return Field("auto", description=(
        "δ, how far (a length) a finger may land from where it was sent: 'auto' (0.01·ρ, the default), a "
        "length, or 0 (off). The result's robustness is the worst quality over ±δ (docs/theory.md §5)."
    ))

#: ``auto`` is this fraction of ρ, the largest distance from G to a vertex (as ``torque_weight: auto``).
AUTO_FRACTION = 0.01

#: The qualities the corner theorem covers: ε (L1, L∞; sense max) and the semiclosure F (sense min).
QUALITIES = ("l1", "linf", "total", "max")


@dataclass(frozen=True)
class Placement:
    """How a solved grip is scored under placement error.

    Attributes
    ----------
    quality
        ``l1`` / ``linf``: the Ferrari–Canny ε of the primitive wrenches' hull / Minkowski sum;
        ``total`` / ``max``: the semiclosure value F (worst total / largest finger force per unit push).
    friction
        μ of the 2-D Coulomb cones ``n ± μt`` (0: frictionless fingers, one wrench each).
    torque_weight
        λ, the weight of the torque coordinate (F does not depend on it).
    tolerance
        The spec's ``placement_tolerance`` (a length, or ``"auto"``).
    movable
        Per finger, whether the tolerance moves it (None: every finger); e.g. fourth-finger moves only
        the free finger.
    contacts, edges, fixed, margin
        For ``objective: robust`` (:mod:`.solver`): the number of fingers, their edges (None: search the
        assignments), each finger's fixed fraction or None, and the edges' margin.
    """

    quality: str
    friction: float
    torque_weight: float
    tolerance: float | str
    movable: tuple[bool, ...] | None = None
    contacts: int = 4
    edges: tuple[int, ...] | None = None
    fixed: tuple[float | None, ...] | None = None
    margin: float = 0.0

    def __post_init__(self):
        if self.quality not in QUALITIES:
            raise ValueError(f"quality {self.quality!r} is not one of {QUALITIES}")


#: The ``objective`` value that asks for the robust optimum (``objective: robust``).
ROBUST = "robust"


def resolve_tolerance(tolerance: float | str, rho: float) -> float:
    """δ as a length: ``auto`` is ``AUTO_FRACTION · ρ``."""
    return AUTO_FRACTION * float(rho) if tolerance == "auto" else float(tolerance)
