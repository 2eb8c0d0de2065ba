"""The forces family's declaration for the registry (models and checks in :mod:`.spec`): the least friction
that closes a grasp (``friction-requirement``) and optimal contact forces for a load (``contact-forces``)."""
from __future__ import annotations

from optigrip.formulations.forces import extras
from optigrip.formulations.forces.spec import (
    FORCES,
    REQUIREMENT,
    ContactForcesSpec,
    FrictionRequirementSpec,
    check_forces,
    check_requirement,
)
from optigrip.models.registry import Family, register

#: Most vertices of a whole-polygon friction-requirement search, by contact count (edge pairs are exact by a
#: closed form each; triples and quadruples are LP bisections ranked by a bound: O(n³), O(n⁴) candidates).
SEARCH_LIMIT = {2: 256, 3: 48, 4: 24}


def check_meaning(spec, data: dict, geometry):
    """The meaning pass of either kind."""
    return (check_requirement if spec.problem == REQUIREMENT else check_forces)(spec, data, geometry)


def search_limit(data: dict) -> int | None:
    """The vertex limit of a friction-requirement search (contacts without ``at``), else None."""
    if data.get("problem") != REQUIREMENT:
        return None
    fingers = data.get("fingers")
    fixed = isinstance(fingers, list) and all(isinstance(f, dict) and f.get("at") is not None for f in fingers)
    if fixed:
        return None
    k = data.get("contacts", len(fingers) if isinstance(fingers, list) else 2)
    return SEARCH_LIMIT.get(k, min(SEARCH_LIMIT.values())) if isinstance(k, int) else min(SEARCH_LIMIT.values())


FAMILY = register(Family(
    name="forces",
    kinds={REQUIREMENT: FrictionRequirementSpec, FORCES: ContactForcesSpec},
    objectives={(REQUIREMENT, None): ("friction_required", "min"),
                (FORCES, None): ("total_normal_force", "min"),
                (FORCES, "total"): ("total_normal_force", "min"),
                (FORCES, "max"): ("max_normal_force", "min")},
    module="optigrip.formulations.forces.solver",
    extras=extras.TYPES,
    validate=check_meaning,
    searches={REQUIREMENT: {"contacts": 2, "friction": 0.5}},
    plot="optigrip.formulations.forces.plot",
    bench="bench_forces",
    search_limit=search_limit,
))
