"""The friction-grasp family's declaration for the registry (model and checks in :mod:`.spec`)."""
from __future__ import annotations

from optigrip.formulations.friction import extras
from optigrip.formulations.friction.spec import KIND, FrictionGraspSpec, check_meaning, torque_weight
from optigrip.formulations.robust.model import Placement
from optigrip.models.registry import Family, register

#: Most vertices of a whole-polygon search (edge pairs and triples, pruned by certified bounds).
SEARCH_LIMIT = 128


def search_limit(data: dict) -> int | None:
    """The vertex limit when some contact is free (a search over edges), else None."""
    fingers = data.get("fingers")
    fixed = isinstance(fingers, list) and all(isinstance(f, dict) and f.get("at") is not None for f in fingers)
    return None if fixed else SEARCH_LIMIT


def placement(problem) -> Placement:
    """Placement error (docs/theory.md §5): the grasp's ε (its ``quality``) with its friction; the tolerance moves the
    free contacts (never one fixed by ``at``)."""
    spec = problem.spec
    lam = torque_weight(spec, problem.polygon, problem.center)
    edges = None if spec.fingers is None else tuple(f.edge for f in spec.fingers)
    fixed = None if spec.fingers is None else tuple(f.at for f in spec.fingers)
    movable = None if spec.fingers is None else tuple(f.at is None for f in spec.fingers)
    return Placement(spec.quality, float(spec.friction), lam, spec.placement_tolerance, movable, spec.n_contacts,
                     edges, fixed, spec.margin)


FAMILY = register(Family(
    name="friction",
    kinds={KIND: FrictionGraspSpec},
    objectives={(KIND, None): ("epsilon", "max"), (KIND, "robust"): ("robust_epsilon", "max")},
    module="optigrip.formulations.friction.solver",
    extras=extras.TYPES,
    validate=check_meaning,
    searches={KIND: {"contacts": 2, "friction": 0.5}},
    plot="optigrip.formulations.friction.plot",
    bench="bench_friction",
    search_limit=search_limit,
    placement=placement,
))
