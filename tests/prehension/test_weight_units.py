"""The unit of ``weight`` reaches the result's forces and torques (issue 24 §2: units are not a label only)."""
from __future__ import annotations

from optigrip.pipeline import solve_problem
from tests.conftest import QUIET, TRIANGLE, make_problem


def test_weight_units_reach_forces_and_torques():
    p = make_problem("prehension", TRIANGLE, friction=1.0, weight=2.0, weight_units="N",
                     contacts=[{"edge": 0}, {"edge": 1}, {"edge": 2}], object={"units": "mm"})
    r = solve_problem(p, QUIET)
    assert r.units.length == "mm" and r.units.force == "N"
    assert "N" in r.units.torque and "mm" in r.units.torque
    assert r.to_dict()["units"]["force"] == "N"


def test_without_weight_units_forces_have_none():
    r = solve_problem(make_problem("prehension", TRIANGLE, friction=1.0,
                                   contacts=[{"edge": 0}, {"edge": 1}, {"edge": 2}]), QUIET)
    assert r.units is None or r.units.force is None
