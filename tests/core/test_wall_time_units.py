"""Issue 24 §2: every result carries the whole problem's wall time and the units of its numbers."""
from __future__ import annotations

import jsonschema
import pytest

from optigrip.models.result_schema import result_schema
from optigrip.pipeline import solve_problem
from tests.conftest import QUIET, make_problem

SQUARE = [(0, 0), (2, 0), (2, 2), (0, 2)]


def _problem(**object_keys):
    fingers = [{"edge": 1, "at": 0.5}, {"edge": 3, "at": 0.5}, {"edge": 2, "at": 0.5}]
    return make_problem("contact-forces", SQUARE, fingers=fingers, load={"force": [0, -1], "at": [1, 1]}, friction=0.5,
                        object=object_keys)


def _solved(**object_keys):
    return solve_problem(_problem(**object_keys), QUIET)


def test_wall_seconds_cover_the_whole_problem_and_reach_the_json():
    r = _solved()
    assert r.seconds is not None and r.seconds > r.solver.seconds  # NLP time is a part of the whole
    doc = r.to_dict()
    assert doc["seconds"] == r.seconds
    jsonschema.validate(doc, result_schema())


def test_object_units_reach_the_result_and_its_json():
    r = _solved(units="mm")
    assert r.units.length == "mm" and r.units.force is None
    assert r.to_dict()["units"] == {"length": "mm", "force": None, "torque": "force·mm"}
    jsonschema.validate(r.to_dict(), result_schema())
    assert _solved().units.length is None


@pytest.mark.slow  # imports matplotlib
def test_plot_axes_say_the_outline_unit():
    from optigrip.reporting.plots.grip import units

    problem = _problem(units="in")
    assert units(problem, solve_problem(problem, QUIET)) == "in"
