"""Typed per-family extras: every family declares frozen records, results carry them, and the JSON keys
are the records' (checked against docs/theory.md §4's key lists and against the records' own attributes)."""
from __future__ import annotations

import dataclasses
import json

import pytest

import optigrip
from optigrip.models import registry
from optigrip.models.result import Extras
from tests.conftest import ROOT

PROBLEMS = ROOT / "problems"


@pytest.fixture(scope="module")
def solved():
    names = ("fourth-finger-case3", "prehension-triangle", "semiclosure-equilateral", "force-closure-hexagon",
             "friction-l-bracket-jaw")
    return {n: optigrip.solve(optigrip.load(PROBLEMS / f"{n}.yaml")) for n in names}


def test_every_family_declares_frozen_extras_records():
    for fam in registry.families().values():
        assert fam.extras, f"{fam.name} declares no extras"
        for cls in fam.extras:
            assert issubclass(cls, Extras) and dataclasses.is_dataclass(cls)
            assert cls.__dataclass_params__.frozen, cls


def test_results_carry_their_familys_declared_record(solved):
    for name, r in solved.items():
        declared = registry.family_for(r.problem).extras
        assert type(r.extras) in declared, (name, type(r.extras))
        for f in r.fingers:
            assert type(f.extras) in declared + (Extras,), (name, type(f.extras))
        with pytest.raises(dataclasses.FrozenInstanceError):
            r.extras.__setattr__(dataclasses.fields(r.extras)[0].name, None)


#: The top-level keys docs/theory.md §4 gives each kind's result beyond the core ones (as written before issue 10's
#: typed extras; a bundled problem's outline/warnings/search are common keys, listed apart).
SPEC_KEYS = {
    "fourth-finger-case3": ["free_finger", "torque_range", "R_fc", "tau_opt", "tau_nlp", "torque_weight",
                            "torque_weight_mode", "torque_weight_units", "orientation", "wrenches"],
    "prehension-triangle": ["bound_W_over_mu", "H", "grip", "contacts", "total_force", "max_force",
                            "far_side_used", "ranking", "search_details"],
    "semiclosure-equilateral": ["edges", "orientation", "grip_source", "worst_direction", "ranking",
                                "quadruples", "seconds_total"],
    "force-closure-hexagon": ["edges", "ranking", "torque_weight", "torque_weight_mode", "torque_weight_units",
                              "rho", "orientation", "wrenches"],
    "friction-l-bracket-jaw": ["friction", "torque_weight", "torque_weight_mode", "torque_weight_units", "rho",
                               "quality", "contacts", "max_width", "edges",
                               "wrenches", "bracket", "ranking", "friction_required"],
}
COMMON = {"warnings", "outline", "search"}


def test_json_keys_are_the_spec_keys_in_order(solved):
    for name, r in solved.items():
        keys = [k for k in r.extras.to_json()]
        assert keys == SPEC_KEYS[name], name
        doc = json.loads(json.dumps(r.to_dict()))
        extra = [k for k in doc if k in set(SPEC_KEYS[name]) | COMMON]
        assert [k for k in extra if k not in COMMON] == SPEC_KEYS[name]


def test_attributes_and_json_say_the_same(solved):
    ff = solved["fourth-finger-case3"]
    doc = ff.to_dict()
    free = ff.extras.free
    assert doc["free_finger"] == free.free_finger and doc["tau_opt"] == free.tau_opt
    lo, hi = free.torque_range
    assert doc["torque_range"] == {"lower": lo, "upper": hi}
    assert doc["wrenches"] == [list(w) for w in ff.extras.wrenches]
    pre = solved["prehension-triangle"]
    assert pre.to_dict()["H"] == list(pre.extras.H) and pre.extras.grip.kind == pre.to_dict()["grip"]
    assert [row["total_force"] for row in pre.to_dict()["ranking"]] == [g.total_force for g in pre.extras.ranking]
    for f, fj in zip(pre.fingers, pre.to_dict()["fingers"]):
        assert fj["vertical_load"] == f.extras.vertical_load and fj["friction_share"] == f.extras.friction_share
    semi = solved["semiclosure-equilateral"]
    assert semi.to_dict()["quadruples"]["candidates"] == semi.extras.quadruples.candidates
    assert semi.to_dict()["worst_direction"] == list(semi.extras.worst_direction)
    jaw = solved["friction-l-bracket-jaw"]
    b = jaw.extras.bracket
    assert b.lower <= jaw.objective.value * (1 + 1e-12) and b.lower <= b.upper
    assert jaw.to_dict()["bracket"] == {"lower": b.lower, "upper": b.upper, "gap": b.gap}
    assert all(len(f.extras.cone_edges) == 2 for f in jaw.fingers)


def test_the_json_view_for_older_callers_matches_the_document(solved):
    for r in solved.values():
        doc = r.to_dict()
        for key, value in r.extras.to_json().items():
            assert doc[key] == value
        for f, fj in zip(r.fingers, doc["fingers"]):
            for key in f.extras.to_json():
                assert f.extras[key] == fj[key] and key in f.extras


def test_a_finger_on_a_corner_is_flagged_in_its_record(solved):
    r = solved["force-closure-hexagon"]
    flagged = [f for f in r.fingers if f.near_vertex is not None]
    assert flagged, "the bundled hexagon has a finger on a corner"
    assert len(flagged) == sum("near_vertex" in fj for fj in r.to_dict()["fingers"])
    assert len(r.warnings) >= len(flagged)
    for f in flagged:
        assert min(f.at, 1 - f.at) <= 1e-6


def test_status_is_an_enum_that_reads_and_writes_as_its_string():
    import json

    from optigrip.models.result import Check, Objective, Result, SolverInfo, Status

    r = Result("n", "toy", "infeasible", Objective("q", "max", None), (), Check("lp", None, True),
               SolverInfo("ipopt", "x", 0, 0.0))
    assert r.status is Status.INFEASIBLE and r.status == "infeasible" and f"{r.status}" == "infeasible"
    assert json.loads(json.dumps(r.to_dict()))["status"] == "infeasible"
    with pytest.raises(ValueError):
        Result("n", "toy", "optimal-ish", Objective("q", "max", None), (), Check("lp", None, True),
               SolverInfo("ipopt", "x", 0, 0.0))


def test_the_check_bracket_is_typed_and_keeps_its_json_keys():
    from optigrip.models.result import Check

    legacy = Check("bisection", 0.5, True, {"lower": 0.4, "upper": 0.6, "steps": 7})
    typed = Check("bisection", 0.5, True, {"steps": 7}, lower=0.4, upper=0.6)
    assert legacy.lower == typed.lower == 0.4 and legacy.upper == typed.upper == 0.6
    assert legacy.to_json() == typed.to_json() == {"method": "bisection", "value": 0.5, "agrees": True,
                                                   "lower": 0.4, "upper": 0.6, "steps": 7}
    one_sided = Check("bnb", 0.0, True, {"upper": 0.0})
    assert one_sided.lower is None and one_sided.upper == 0.0 and "lower" not in one_sided.to_json()
    assert Check("lp", None, True).lower is None and "lower" not in Check("lp", None, True).to_json()
    with pytest.raises(ValueError):
        Check("x", None, True, {"lower": 1.0}, lower=2.0)
