"""Issue 24 §2: an ``objective: max`` grip's caption names the largest single force, not a total."""
from __future__ import annotations

from unittest.mock import MagicMock

import pytest

from optigrip.formulations.prehension.plot import draw
from optigrip.pipeline import solve_problem
from tests.conftest import QUIET, make_problem

TRIANGLE = [(-1, 0), (1, 0), (0, 2.5)]


def _notes(problem, result) -> list[str]:
    panel = MagicMock(notes=[], fmt=lambda v: "—" if v is None else f"{v:.4g}", colours={"H": "red"})
    draw(MagicMock(), problem, result, panel)
    return panel.notes


@pytest.mark.parametrize("objective", ["max", "total"])
def test_caption_names_the_objective_it_shows(objective):
    problem = make_problem("prehension", TRIANGLE, friction=0.5, weight=2.0, objective=objective)
    r = solve_problem(problem, QUIET)
    forces = [f.force for f in r.fingers]
    last = _notes(problem, r)[-1]
    if objective == "max":
        assert r.objective.value == pytest.approx(max(forces), rel=1e-6)
        assert last.startswith(f"Largest N = {max(forces):.4g}") and f"total N = {sum(forces):.4g}" in last
    else:
        assert last.startswith(f"Total N = {sum(forces):.4g}")
