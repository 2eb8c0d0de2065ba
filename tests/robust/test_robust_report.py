"""The robustness record in the user's views (issue 21 part 1): one text line, the plot's bands and worst
corner, the compare/report column."""
from __future__ import annotations

import io

import numpy as np
import pytest
from rich.console import Console

from optigrip.compare import _row
from optigrip.pipeline import solve_problem
from optigrip.reporting.report import COLUMNS, cells
from optigrip.reporting.text import print_detail
from tests.conftest import make_problem

V = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]


@pytest.fixture(scope="module")
def solved():
    p = make_problem("fourth-finger", V, placement_tolerance=0.2,
                     fingers=[{"edge": 1, "at": 0.5}, {"edge": 2, "at": 0.3}, {"edge": 4, "at": 0.5}, {"edge": 0}])
    return p, solve_problem(p)


def test_text_output_has_one_robustness_line(solved):
    _, r = solved
    out = io.StringIO()
    print_detail(Console(file=out, width=200), r)
    lines = [ln for ln in out.getvalue().splitlines() if ln.startswith("robustness:")]
    assert len(lines) == 1
    assert f"{r.robustness.worst_case:.6g}" in lines[0] and r.robustness.worst_corner in lines[0]


def test_plot_draws_the_moving_fingers_band_and_the_worst_corner(solved):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from optigrip.reporting.plots import grip

    p, r = solved
    fig, ax = plt.subplots()
    grip.draw(ax, p, r)
    bands = [ln for ln in ax.lines if ln.get_gid() == "tolerance-band"]
    worst = [ln for ln in ax.lines if ln.get_gid() == "worst-corner"]
    plt.close(fig)
    assert len(bands) == 1  # only the free finger moves
    ends = np.array(bands[0].get_xydata())
    free = r.robustness.intervals[3]
    assert np.allclose(ends, [free.start, free.end])
    assert len(worst) == 4
    assert np.allclose([ln.get_xydata()[0] for ln in worst], r.robustness.corner_points)


def test_compare_row_and_report_carry_the_worst_case(solved):
    _, r = solved
    row = _row("x", r.problem, "ipopt", {"runs": [(r, 0.1)]}, r.objective.value)
    assert row.worst_case == r.robustness.worst_case
    assert cells(row)[COLUMNS.index("worst case")] == f"{r.robustness.worst_case:.6g}"
