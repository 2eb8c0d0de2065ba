"""The family registry owns every kind-specific fact; a family added from outside is solved end to end."""
from __future__ import annotations

from typing import Literal

import pytest

from optigrip.models import registry
from optigrip.models.errors import InputError
from optigrip.models.result import Check, Objective, Result, SolverInfo
from optigrip.models.spec import BaseProblemSpec, Num, ObjectSpec, parse_problem, require_object
from optigrip.pipeline import solve_problem
from tests.conftest import ROOT, TRIANGLE


def test_every_kind_has_one_family_a_spec_model_and_objectives():
    kinds = registry.kinds()
    assert {"prehension", "semiclosure", "force-closure", "fourth-finger"} <= set(kinds)
    for kind in kinds:
        fam = registry.family_for(kind)
        model = fam.kinds[kind]
        assert model.model_fields["problem"].annotation == Literal[kind]
        name, sense = registry.objective_for(kind, None if kind not in ("prehension", "semiclosure") else "total")
        assert name and sense in ("min", "max")
    with pytest.raises(InputError):
        registry.family_for("no-such-kind")


class _AreaSpec(BaseProblemSpec):
    problem: Literal["toy-area"]
    object: ObjectSpec | None = None
    scale: Num = 1.0


def _validate(spec, data, geometry):
    return require_object(spec, geometry)


def _area_solve(problem, settings):
    # the toy's "optimum" is the part's area times scale; its check is an independent shoelace sum
    import numpy as np

    v = np.array(problem.spec.object.vertices)
    shoelace = 0.5 * abs(np.dot(v[:, 0], np.roll(v[:, 1], -1)) - np.dot(v[:, 1], np.roll(v[:, 0], -1)))
    value = problem.polygon.area * problem.spec.scale
    check = Check("shoelace", shoelace * problem.spec.scale, abs(value - shoelace * problem.spec.scale) < 1e-9)
    return Result(problem.name, problem.kind, "optimal", Objective("area", "max", value), (), check,
                  SolverInfo("none", "closed form", 0, 0.0))


def test_a_family_registered_from_outside_is_parsed_validated_and_solved(monkeypatch, isolated_registry):
    import sys
    import types

    module = types.ModuleType("toy_family_solver")
    module.solve, module.nlps = _area_solve, lambda problem: []
    monkeypatch.setitem(sys.modules, "toy_family_solver", module)
    fam = registry.Family(name="toy", kinds={"toy-area": _AreaSpec}, objectives={("toy-area", None): ("area", "max")},
                          module="toy_family_solver", validate=_validate)
    registry.register(fam)
    problem = parse_problem({"problem": "toy-area", "scale": 2.0, "object": {"vertices": TRIANGLE}}, "toy.yaml")
    result = solve_problem(problem)
    assert result.status == "optimal" and result.check.agrees and result.objective.value == pytest.approx(6.0)
    with pytest.raises(InputError) as err:
        parse_problem({"problem": "toy-area", "friction": 1.0, "object": {"vertices": TRIANGLE}}, "toy.yaml")
    assert err.value.key == "friction" and "prehension" in err.value.message


def test_bundled_families_are_found_on_disk_without_importing_the_formulations_package():
    import subprocess
    import sys

    on_disk = sorted(p.parent.name for p in (ROOT / "formulations").glob("*/family.py"))
    assert [m.split(".")[-2] for m in registry.family_modules()] == on_disk and len(on_disk) >= 4
    code = ("import sys, optigrip.models.registry as r; names = r.family_modules(); "
            "print(len(names), 'optigrip.formulations' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.split() == [str(len(on_disk)), "False"]


def test_isolated_undoes_a_registration():
    before = registry.kinds()
    with registry.isolated():
        registry.register(registry.Family(name="toy_isolated", kinds={"toy-isolated": _AreaSpec},
                                          objectives={("toy-isolated", None): ("area", "max")},
                                          module="toy_isolated_solver", validate=_validate))
        assert "toy-isolated" in registry.kinds()
    assert registry.kinds() == before
