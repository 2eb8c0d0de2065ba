"""A result that prints and plots itself: ``str(result)``, ``to_dict``/``to_json``, ``_repr_html_`` and
``optigrip.plot`` (issue 24 §4)."""
from __future__ import annotations

import json
import re

import pytest

import optigrip
from optigrip.models.errors import InputError
from optigrip.models.result import Check, Finger, Objective, Result, SolverInfo
from tests.conftest import PROBLEMS_DIR, solve_file


def _hand_made(n_fingers: int = 8) -> Result:
    fingers = tuple(Finger(edge=i, vertex=None, at=0.25, point=(float(i), -0.0), direction=(0.0, 1.0),
                           torque=0.0, force=1.5) for i in range(n_fingers))
    check = Check("a-very-long-method-name-" * 10, 2.5, True, {"tau_opt_unclipped": 753691.0,
                                                              "candidates": list(range(200))},
                  lower=2.4, upper=2.5)
    return Result("plate", "force-closure", "optimal", Objective("epsilon", "max", 2.5, 2.5), fingers, check,
                  SolverInfo("ipopt", "Solve_Succeeded", 12, 0.01))


def test_str_is_short_and_says_kind_status_value_bound_fingers_and_verdict():
    r = _hand_made()
    text = str(r)
    assert len(text) <= 600
    assert text.splitlines()[0] == "force-closure 'plate': optimal"
    assert "max epsilon = 2.5 (bound 2.5)" in text
    assert "agrees" in text and "bracket [2.4, 2.5]" in text
    assert "tau_opt_unclipped" not in text and "753691" not in text  # internals stay in to_dict()
    finger_lines = [line for line in text.splitlines() if re.match(r"  \d+: edge", line)]
    assert len(finger_lines) == 6 and "2 more" in text and "-0" not in text


def test_str_says_when_the_check_disagrees():
    from dataclasses import replace
    r = _hand_made(2)
    bad = replace(r, check=replace(r.check, agrees=False))
    assert "DISAGREES" in str(bad) and "DISAGREES" not in str(r)


def test_to_json_is_the_text_of_to_dict():
    r = _hand_made(3)
    assert isinstance(r.to_json(), str) and isinstance(r.to_dict(), dict)
    assert json.loads(r.to_json()) == r.to_dict()
    assert r.to_json() == json.dumps(r.to_dict(), indent=2)
    assert not hasattr(r, "extra")  # one public name for the family's record: ``extras``


@pytest.mark.slow
def test_str_of_a_solved_demo_shows_its_value_and_fingers():
    _, r = solve_file("prehension-triangle.yaml")
    text = str(r)
    assert len(text) <= 600 and "optimal" in text and "closed-form agrees" in text
    shown = float(re.search(r"total_force = (\S+)", text).group(1))
    assert shown == pytest.approx(r.objective.value, rel=1e-5)
    assert sum(bool(re.match(r"  \d+: ", line)) for line in text.splitlines()) == len(r.fingers) == 3
    assert "e-16" not in text  # a coordinate at round-off prints as 0


@pytest.mark.slow  # imports matplotlib
def test_plot_without_a_problem_file_says_to_pass_the_problem():
    with pytest.raises(InputError, match="problem="):
        optigrip.plot(_hand_made(2))
    html = _hand_made(2)._repr_html_()
    assert "<pre>" in html and "no figure" in html and "force-closure" in html


@pytest.mark.slow
def test_plot_returns_the_figure_saves_it_and_the_html_embeds_it(tmp_path):
    from matplotlib.figure import Figure

    problem, r = solve_file("prehension-triangle.yaml")
    assert r.source == str(PROBLEMS_DIR / "prehension-triangle.yaml")
    fig = optigrip.plot(r)  # the geometry read again from result.source
    assert isinstance(fig, Figure) and fig.axes
    out = optigrip.plot(r, tmp_path / "grip.png", problem=problem)
    assert isinstance(out, Figure) and (tmp_path / "grip.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(InputError):
        optigrip.plot(r, tmp_path / "grip.gif", problem=problem)
    html = r._repr_html_()
    assert "<img" in html and "data:image/png;base64," in html and "prehension-triangle" in html
