"""Pictures a newcomer reads (issue 24 §5): holes drawn, a fourth finger with no closing position shows
what was fixed and why it fails, flattened arcs labelled sparsely, timing bars with their values on
decade ticks that do not overlap, and a report page that fits 1400 px."""
from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest

from optigrip.models.result import Check, Objective, Result, SolverInfo
from optigrip.reporting.plots.grip import LABEL_EDGE, labelled_edges
from tests.conftest import write_yaml


def _arc_part(n_arc: int = 40) -> np.ndarray:
    """A 4 x 2 plate whose right end is a half circle flattened into ``n_arc`` chords."""
    t = np.linspace(-np.pi / 2, np.pi / 2, n_arc + 1)
    arc = np.c_[4 + np.cos(t), 1 + np.sin(t)]
    return np.vstack([[0, 0], arc, [0, 2]])


def test_short_edges_are_labelled_sparsely_long_ones_and_fingered_ones_always():
    v = _arc_part()
    size = float(np.ptp(v, axis=0).max())
    lengths = np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1)
    keep = {7}
    got = labelled_edges(v, keep, size)
    long = {i for i, length in enumerate(lengths) if length >= LABEL_EDGE * size}
    assert long | keep <= got and len(got) < len(v) // 2
    # between two labelled short edges at least LABEL_EDGE of boundary (unless one carries a finger)
    start = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    short = sorted(i for i in got if i not in long | keep)
    for a, b in zip(short, short[1:]):
        assert start[b] - start[a] >= LABEL_EDGE * size - 1e-12 * size
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    assert labelled_edges(square, set(), 1.0) == {0, 1, 2, 3}


@pytest.mark.slow  # draws the canvas (fonts, text extents)
def test_timing_bars_carry_their_values_on_decade_ticks_that_do_not_overlap():
    from optigrip.reporting.comparison import Row
    from optigrip.reporting.report import timing_figure

    times = [0.0123, 0.0456, 0.031, 1.7]
    rows = [Row("p", "k", f"solver{i}", "optimal", 1.0, 1.0, 0.0, 3, t, t, True) for i, t in enumerate(times)]
    fig = timing_figure("p", rows)
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.texts] == [f"{t:.3g} s" for t in times]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    lo, hi = ax.get_xlim()
    shown = [t for t in ax.get_xticklabels(minor=False) + ax.get_xticklabels(minor=True)
             if t.get_text() and lo * (1 - 1e-9) <= t.get_position()[0] <= hi * (1 + 1e-9)]  # the drawn ones
    for t in shown:  # only decades are labelled
        x = t.get_position()[0]
        assert np.log10(x) == pytest.approx(round(np.log10(x)), abs=1e-9)
    boxes = sorted((t.get_window_extent(renderer) for t in shown), key=lambda b: b.x0)
    assert len(boxes) >= 2 and all(a.x1 < b.x0 for a, b in zip(boxes, boxes[1:]))
    assert hi >= 10 * max(times)  # room right of the longest bar for its value


@pytest.mark.slow
def test_holes_are_drawn_where_they_are(tmp_path):
    from optigrip.models.spec import load_problem
    from optigrip.pipeline import Settings, solve_problem
    from optigrip.reporting.plot import figure_for

    hole = [[0.5, 0.5], [1.5, 0.5], [1.5, 1.2], [0.5, 1.2]]
    path = write_yaml(tmp_path, f"""name: holed
problem: prehension
object:
  vertices: [[0, 0], [4, 0], [4, 2], [0, 2]]
  holes: [{hole}]
friction: 0.5
weight: 1.0
""", "holed.yaml")
    problem = load_problem(path)
    fig = figure_for(problem, solve_problem(problem, Settings(progress=False)))
    drawn = [p for ax in fig.axes for p in ax.patches if p.get_gid() == "hole"]
    assert len(drawn) == 1
    xy = drawn[0].get_xy()
    assert {tuple(np.round(q, 12)) for q in xy} == {tuple(q) for q in np.asarray(hole, float)}


@pytest.mark.slow
def test_a_fourth_finger_that_cannot_close_shows_its_fingers_and_the_failing_side(tmp_path):
    from optigrip.models.spec import load_problem
    from optigrip.pipeline import Settings, solve_problem
    from optigrip.reporting.plot import figure_for

    path = write_yaml(tmp_path, """name: no-fourth
problem: fourth-finger
object:
  vertices: [[0, 0], [4, 0], [4, 2], [0, 2]]
fingers:
  - {edge: 0, at: 0.3}
  - {edge: 1, at: 0.5}
  - {edge: 2, at: 0.5}
  - {edge: 0}
""", "no-fourth.yaml")
    # independently: the inward normals up, left, down, up leave the half-plane x > 0 empty
    normals = np.array([[0, 1], [-1, 0], [0, -1], [0, 1]], float)
    assert (normals[:, 0] <= 0).all()
    problem = load_problem(path)
    result = solve_problem(problem, Settings(progress=False))
    assert result.status == "infeasible"
    fig = figure_for(problem, result)
    grip = fig.axes[0]
    arrows = [p for p in grip.patches if p.get_gid() == "force-arrow"]
    heads = sorted(tuple(np.round(a._posA_posB[1], 9)) for a in arrows)
    assert heads == sorted([(1.2, 0.0), (4.0, 1.0), (2.0, 2.0)])
    free = [ln for ln in grip.get_lines() if ln.get_gid() == "free-edge"]
    assert len(free) == 1 and sorted(map(tuple, free[0].get_xydata())) == [(0.0, 0.0), (4.0, 0.0)]
    notes = " ".join(t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == "notes")
    assert "half-plane" in notes and "f1f3" in notes.replace("f3f1", "f1f3")


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium not installed (.ci/run installs it)")
def test_the_report_page_fits_1400_px_with_many_solvers(tmp_path):
    from optigrip.reporting.comparison import ProblemReport, Row
    from optigrip.reporting.report import write_reports

    solvers = [f"a-rather-long-solver-name-{i}" for i in range(14)]
    rows = tuple(Row("wide-problem", "prehension", s, "optimal", 2.0, 2.0, 0.0, 10, 0.01, 0.02, True,
                     "Solve_Succeeded", "fine") for s in solvers)
    out = write_reports([ProblemReport("wide-problem", "prehension", "wide.yaml", "closed-form", 2.0, rows)],
                        tmp_path / "rep", 1)
    page = out["html"].read_text()
    probe = ('<script>window.addEventListener("load",()=>{document.body.setAttribute("data-width",'
             'String(document.documentElement.scrollWidth))});</script>')
    (tmp_path / "p.html").write_text(page.replace("</body>", probe + "</body>", 1))
    proc = subprocess.run([shutil.which("chromium"), "--headless", "--no-sandbox", "--disable-gpu",
                           "--window-size=1400,1000", "--virtual-time-budget=4000", "--dump-dom",
                           (tmp_path / "p.html").as_uri()], capture_output=True, text=True, timeout=120)
    width = int(re.search(r'data-width="(\d+)"', proc.stdout).group(1))
    assert width <= 1400


def test_a_small_ball_is_marked_where_it_touches_the_hull_and_labelled():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from optigrip.reporting.plots.wrench import _ball_and_axes, touch_point

    # a regular tetrahedron (inradius 1/sqrt(3), the face v2v3v4 opposite v1 touching at -v1/3) with v1
    # pushed out: that face stays the nearest, its distance and touching point unchanged
    pts = np.array([[2, 2, 2], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    eps = 1 / np.sqrt(3)
    assert touch_point(pts, eps) == pytest.approx(np.full(3, -1 / 3))
    small = pts * 40  # at this scale the ball is a speck: the radius, its end and the value still show
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    _ball_and_axes(ax, small, eps)
    radius = [ln for ln in ax.get_lines() if ln.get_gid() == "eps-radius"]
    assert len(radius) == 1
    xs, ys, zs = radius[0].get_data_3d()
    assert np.array([xs[1], ys[1], zs[1]]) == pytest.approx(np.full(3, -1 / 3))
    assert [t.get_text() for t in ax.texts if t.get_gid() == "eps-label"] == [f"ε = {eps:.3g}"]
    assert touch_point(small, 0.0) is None


def test_compare_draws_the_grip_solve_draws_where_optima_tie():
    """Two solvers reach tied optima at different grips: the report draws the run of the solver ``solve``
    uses (the problem's solver block), whatever the order ``--solvers`` lists them in."""
    from dataclasses import replace

    from optigrip.models.spec import parse_problem
    from optigrip.reporting.report import representative

    problem = parse_problem({"name": "sq", "problem": "force-closure",
                             "object": {"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]]},
                             "solver": {"name": "sqpmethod"}})
    base = Result("sq", "force-closure", "optimal", Objective("epsilon", "max", 0.3), (), Check("qhull", 0.3, True),
                  SolverInfo("ipopt", "ok", 1, 0.0))
    by_ipopt, by_sqp = replace(base, name="ipopt-grip"), replace(base, name="sqp-grip")
    for order in (("ipopt", "sqpmethod"), ("sqpmethod", "ipopt")):
        runs = {s: {"ipopt": by_ipopt, "sqpmethod": by_sqp}[s] for s in order}
        assert representative(problem, runs).name == "sqp-grip"
    failed = replace(by_sqp, check=replace(by_sqp.check, agrees=False))
    assert representative(problem, {"sqpmethod": failed, "ipopt": by_ipopt}).name == "ipopt-grip"
    assert representative(problem, {"sqpmethod": None}, fallback=base) is base
