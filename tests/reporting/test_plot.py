"""Plots: real image files, paper 001's ε(τ4) curve recomputed right, file naming for batches.

The face distances the curve draws are checked against paper 001's printed numbers (Case 3:
D1 = 0.3686, D2 = D3 = 0.1674 at τ4 = −0.9386) and against scipy's qhull facets.
"""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from optigrip.models.spec import load_problem
from optigrip.pipeline import Settings, solve_problem
from optigrip.reporting import plot
from tests.conftest import PROBLEMS_DIR, ROOT

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _paper_wrenches(tau4: float) -> np.ndarray:
    """Paper 001's Case 3 table: angles α_i and torques τ_i, wrench (cos α, sin α, τ)."""
    alpha = [0.0, 2.7744, 1.5708, 4.1123]
    tau = [0.2, 1.0, 0.4, tau4]
    return np.array([[np.cos(a), np.sin(a), t] for a, t in zip(alpha, tau)])


def test_face_distances_match_paper_001_case3():
    d = plot.face_distances(_paper_wrenches(-0.9386))
    # faces opposite wrench m; paper's D1 is the face of the fixed fingers 2, 3, 4 opposite finger 1, etc.
    assert d[0] == pytest.approx(0.3686, abs=2e-4)
    assert d[1] == pytest.approx(0.1674, abs=2e-4)
    assert d[2] == pytest.approx(0.1674, abs=2e-4)
    assert plot.closes(_paper_wrenches(-0.9386))
    assert not plot.closes(_paper_wrenches(0.5))  # outside R_fc = [−2.8409, −0.4430]


@pytest.mark.parametrize("tau4", [-2.5, -1.5, -0.9386, -0.6])
def test_epsilon_curve_is_qhull_inradius_inside_rfc(tau4):
    w = _paper_wrenches(tau4)
    hull = ConvexHull(w)
    inradius = float(np.min(-hull.equations[:, 3]))  # unit normals, origin inside: offsets are -distances
    _, eps = plot.epsilon_curve(w, 3, np.array([tau4]))
    assert eps[0] == pytest.approx(inradius, abs=1e-9)


def test_epsilon_curve_zero_outside_rfc():
    _, eps = plot.epsilon_curve(_paper_wrenches(0.0), 3, np.array([-3.0, 0.0, 1.0]))
    assert np.all(eps == 0.0)  # paper: R_fc = [−2.8409, −0.4430]


def _solved(name):
    problem = load_problem(PROBLEMS_DIR / name)
    return problem, solve_problem(problem, Settings(progress=False))


@pytest.mark.parametrize("name", ["fourth-finger-case3.yaml", "fourth-finger-hexagon.yaml",
                                  "force-closure-l-plate.yaml", "prehension-l-plate.yaml",
                                  "semiclosure-equilateral.yaml", "semiclosure-square-infeasible.yaml"])
def test_png_is_a_real_image(tmp_path, name):
    problem, result = _solved(name)
    path = plot.save(problem, result, tmp_path / "grip.png")
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 1000


def test_svg_and_fourth_finger_has_curve_and_polygon(tmp_path):
    problem, result = _solved("fourth-finger-hexagon.yaml")
    assert plot.has_curve(result)
    fig = plot.figure_for(problem, result)
    titles = [ax.get_title() for ax in fig.axes]
    assert any(t.startswith("fourth-finger-hexagon") for t in titles) and any("ε(τ4)" in t for t in titles)
    text = plot.save(problem, result, tmp_path / "grip.svg").read_text()
    assert "<svg" in text


def test_cli_plot_names_one_file_per_problem(tmp_path):
    files = [PROBLEMS_DIR / "fourth-finger-case1.yaml", PROBLEMS_DIR / "fourth-finger-case3.yaml"]
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "solve", *map(str, files),
                           "--plot", str(tmp_path / "out.png")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    for stem in ("fourth-finger-case1", "fourth-finger-case3"):
        data = (tmp_path / f"out-{stem}.png").read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 1000
    assert not (tmp_path / "out.png").exists()


def test_prehension_figure_marks_h_and_scales_arrows(tmp_path):
    from matplotlib.patches import FancyArrowPatch

    problem, result = _solved("prehension-l-plate.yaml")
    h = result.extras.H
    ax = next(a for a in plot.figure_for(problem, result).axes if a.get_xlabel().startswith("x ["))
    xs = [(tuple(line.get_xdata()), tuple(line.get_ydata())) for line in ax.get_lines()]
    assert ((h[0],), (h[1],)) in xs  # H drawn as a marker where the family reports it
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    lengths = [np.hypot(*np.subtract(p._posA_posB[1], p._posA_posB[0])) for p in arrows]
    forces = [f.force for f in result.fingers]
    assert len(arrows) == 3
    assert np.allclose(np.array(lengths) / max(lengths), np.array(forces) / max(forces))  # arrow ∝ force


def test_importing_and_drawing_leaves_the_backend_alone():
    """A notebook user's backend stays theirs: no matplotlib.use(), no pyplot figure registered."""
    code = ("import matplotlib; from optigrip.reporting import plot; from optigrip.models.spec import load_problem;"
            "from optigrip.pipeline import Settings, solve_problem;"
            "p = load_problem('problems/force-closure-l-plate.yaml'); plot.figure_for(p, solve_problem(p, "
            "Settings(progress=False))); import sys; sys.modules.get('matplotlib.pyplot') is None or sys.exit(3);"
            "print(matplotlib.get_backend())")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT,
                          env={**__import__("os").environ, "MPLBACKEND": "svg"})
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "svg"


@pytest.mark.parametrize("cone", [np.arctan(0.5), {"mu": 0.5}, {"half_angle": np.arctan(0.5)},
                                  [[-0.5, 1.0], [0.5, 1.0]]])
def test_friction_cone_edges_make_the_friction_angle(cone):
    from optigrip.reporting.plots.grip import cone_edges

    d = np.array([0.0, 1.0])
    edges = cone_edges(cone, d)
    assert len(edges) == 2
    for e in edges:  # tan(angle to the normal) = μ = 0.5, one edge on each side
        assert np.arccos(e @ d) == pytest.approx(np.arctan(0.5), abs=1e-12)
    assert np.sign(edges[0][0]) == -np.sign(edges[1][0])
    assert cone_edges("nonsense", d) == [] and cone_edges(None, d) == []


@pytest.mark.parametrize("name", ["friction-hexagon-three.yaml", "friction-l-bracket-jaw.yaml"])
def test_friction_figure_draws_each_cone_and_the_wrench_set(name):
    """Issue 12.4: the cones n ± μt at every contact (their half-angle is atan μ, recomputed here from the
    drawn lines and the part's edge normals) and, beside the grip, the hull whose inscribed ball is ε."""
    problem, result = _solved(name)
    fig = plot.figure_for(problem, result)
    ax = next(a for a in fig.axes if a.get_xlabel().startswith("x ["))
    cones = [line for line in ax.get_lines() if line.get_gid() == "cone"]
    assert len(cones) == 2 * len(result.fingers)
    mu = problem.spec.friction
    for k, f in enumerate(result.fingers):
        n = np.asarray(problem.polygon.inward_normal(f.edge))
        for line in cones[2 * k:2 * k + 2]:
            (qx, px), (qy, py) = line.get_xdata(), line.get_ydata()
            d = np.array([px - qx, py - qy]) / np.hypot(px - qx, py - qy)  # the push: outside towards p
            assert np.isclose(np.arccos(np.clip(d @ n, -1, 1)), np.arctan(mu), rtol=1e-9)
            assert np.allclose([px, py], f.point)
    hull_ax = next(a for a in fig.axes if a.name == "3d")
    assert f"{result.objective.value:.4g}" in hull_ax.get_title()  # qhull's inradius of the drawn set = ε
