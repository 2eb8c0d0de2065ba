"""Every bundled problem's figure, checked as a person looks at it.

Measured from matplotlib after drawing, not from the placement code: label boxes (text extents) overlap
neither each other nor the drawn arrows (their patch outlines, heads included) nor the markers; every
finger has a label carrying its force; legends and notes sit outside the plotting axes and inside the
figure; each family shows what it promises (weight, worst push, wrench hull with the ball of radius ε
recomputed with qhull, the R4 ∩ R_fc strip below ε = 0, the verdict of an infeasible problem).

All problems are solved and drawn once per session (about 10 s of CPU together).
"""
from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.patches import FancyArrowPatch
from matplotlib.path import Path
from matplotlib.text import Annotation, Text
from scipy.spatial import ConvexHull

from optigrip.models.spec import load_problem
from optigrip.pipeline import Settings, solve_problem
from optigrip.reporting import plot
from tests.conftest import PROBLEMS_DIR

ALL_FILES = sorted(p.name for p in PROBLEMS_DIR.glob("*.yaml"))
#: One bundled problem of each figure type in the default run; every other one in the slow tier.
QUICK = {"prehension-l-plate.yaml", "prehension-trapezoid.yaml", "semiclosure-octagon.yaml",
         "semiclosure-square-infeasible.yaml", "force-closure-l-plate.yaml", "fourth-finger-hexagon.yaml",
         "friction-l-bracket-jaw.yaml"}
FILES = [pytest.param(n, marks=() if n in QUICK else pytest.mark.slow) for n in ALL_FILES]
FINGER = re.compile(r"^(\d+): (\S+)")


@pytest.fixture(scope="session")
def rendered():
    """name -> (problem, result, figure, renderer): each bundled problem solved and drawn once, when a test
    first asks for it."""

    class Rendered(dict):
        def __missing__(self, name):
            problem = load_problem(PROBLEMS_DIR / name)
            result = solve_problem(problem, Settings(progress=False))
            fig = plot.figure_for(problem, result)  # drawn once inside, layout then frozen: extents are final
            self[name] = (problem, result, fig, fig.canvas.get_renderer())
            return self[name]

    return Rendered()


def _grip_axes(fig):
    """The 2-D axes that draw the part: the one with the most patches (the polygon fill and arrows)."""
    axes = [ax for ax in fig.axes if type(ax) is not Axes or ax.axison]
    plain = [ax for ax in axes if ax.name == "rectilinear" and ax.get_xlabel().startswith("x [")]
    return plain[0] if plain else None


def _labels(ax, renderer):
    return [(t.get_text(), t.get_window_extent(renderer)) for t in ax.texts
            if isinstance(t, (Text, Annotation)) and t.get_text().strip() and t.get_visible()]


def _arrow_paths(ax):
    return [p.get_transform().transform_path(p.get_path()) for p in ax.patches if isinstance(p, FancyArrowPatch)]


def _markers(ax):
    out = []
    for line in ax.get_lines():
        if line.get_marker() in (None, "None", "", " ") or not line.get_visible():
            continue
        xy = ax.transData.transform(np.c_[line.get_xdata(), line.get_ydata()])
        r = line.get_markersize() / 2 * ax.figure.dpi / 72
        out += [(p, r) for p in xy]
    return out


@pytest.mark.parametrize("name", FILES)
def test_labels_overlap_nothing(rendered, name):
    problem, result, fig, renderer = rendered[name]
    ax = _grip_axes(fig)
    if ax is None:  # raw wrench form: no part, only the ε(τ4) curve (its legend is checked below)
        assert problem.polygon is None and any(a.get_xlabel().startswith("τ4") for a in fig.axes)
        return
    labels = _labels(ax, renderer)
    assert labels
    fig_box = fig.bbox
    for i, (text, box) in enumerate(labels):
        assert fig_box.x0 <= box.x0 and box.x1 <= fig_box.x1 and fig_box.y0 <= box.y0 and box.y1 <= fig_box.y1, \
            f"{name}: label {text!r} leaves the figure"
        for other, obox in labels[i + 1:]:
            assert not box.overlaps(obox), f"{name}: labels {text!r} and {other!r} overlap"
        for path in _arrow_paths(ax):
            assert not path.intersects_bbox(box, filled=False), f"{name}: {text!r} on an arrow"
            inside = [box.contains(v[-2], v[-1]) for v, code in path.iter_segments(simplify=False)
                      if code != Path.CLOSEPOLY]
            assert not any(inside), f"{name}: {text!r} on an arrow"
        for p, r in _markers(ax):
            near = box.padded(r)
            assert not (near.x0 < p[0] < near.x1 and near.y0 < p[1] < near.y1), f"{name}: {text!r} on a point"


@pytest.mark.parametrize("name", FILES)
def test_every_finger_labelled_with_its_force(rendered, name):
    problem, result, fig, renderer = rendered[name]
    ax = _grip_axes(fig)
    if ax is None or result.status != "optimal":
        assert result.status != "optimal" or problem.polygon is None
        return
    found, bare = {}, set()
    for text, _ in _labels(ax, renderer):
        m = FINGER.match(text)
        if m:
            found[int(m.group(1))] = float(m.group(2))
        elif text.strip().isdigit():
            bare.add(int(text))
    drawn = [k + 1 for k, f in enumerate(result.fingers) if f.point is not None and f.force is not None]
    # a quality without finger forces (friction grasps: ε of the cones) labels each finger by number only
    unforced = [k + 1 for k, f in enumerate(result.fingers) if f.point is not None and f.force is None]
    assert sorted(found) == drawn, f"{name}: finger labels {sorted(found)}, fingers {drawn}"
    assert sorted(bare & set(unforced)) == unforced, f"{name}: unlabelled fingers among {unforced}"
    if not drawn:
        return
    scale = max(f.force for f in result.fingers if f.force is not None)
    for k in drawn:
        assert found[k] == pytest.approx(result.fingers[k - 1].force, abs=1e-3 * scale)


@pytest.mark.parametrize("name", FILES)
def test_legends_and_notes_cover_no_plot(rendered, name):
    _, _, fig, renderer = rendered[name]
    plots = [ax for ax in fig.axes if ax.axison]
    for ax in fig.axes:
        for artist in [ax.get_legend(), *[t for t in ax.texts if t.get_gid() == "notes"]]:
            if artist is None:
                continue
            box = artist.get_window_extent(renderer)
            assert fig.bbox.x0 - 1 <= box.x0 and box.x1 <= fig.bbox.x1 + 1, f"{name}: legend/notes leave the figure"
            assert box.y0 >= fig.bbox.y0 - 1
            for other in plots:
                if other is not ax:
                    assert not box.overlaps(other.get_window_extent(renderer)), f"{name}: legend/notes over a plot"


def _texts(fig) -> str:
    return " ".join(t.get_text() for ax in fig.axes for t in ax.texts) + " " + " ".join(
        ax.get_title() for ax in fig.axes) + " ".join(
        t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts())


def test_prehension_shows_weight_h_and_friction_loads(rendered):
    problem, result, fig, _ = rendered["prehension-l-plate.yaml"]
    text = _texts(fig)
    assert f"W = {problem.spec.weight:g}" in text and "H" in text
    for f in result.fingers:
        assert f"load {f.extras.vertical_load:.4g}" in text
    assert "lines of action" in text  # H explained in the legend


def test_semiclosure_draws_the_worst_push_and_four_answers(rendered):
    problem, result, fig, _ = rendered["semiclosure-octagon.yaml"]
    ax = _grip_axes(fig)
    u = np.asarray(result.extras.worst_direction, float)
    g = problem.center
    size = np.ptp(problem.polygon.vertices)

    def drawn(patch):  # the outline's points (CLOSEPOLY carries a dummy vertex)
        path = patch.get_path()
        return path.vertices if path.codes is None else path.vertices[path.codes != Path.CLOSEPOLY]

    pushes = [p for p in ax.patches if isinstance(p, FancyArrowPatch)
              and np.linalg.norm(drawn(p) - g, axis=1).min() < 1e-3 * size]
    assert len(pushes) == 1, "one arrow starts at G: the disturbing push"
    v = drawn(pushes[0])
    d = v[np.argmax(np.linalg.norm(v - g, axis=1))] - g
    assert np.dot(d, u) / np.linalg.norm(d) == pytest.approx(1.0, abs=1e-3)
    assert len([t for t, _ in _labels(ax, fig.canvas.get_renderer()) if FINGER.match(t)]) == 4


def test_force_closure_hull_ball_is_the_qhull_inradius(rendered):
    _, result, fig, _ = rendered["force-closure-hexagon.yaml"]
    (ax3,) = [ax for ax in fig.axes if ax.name == "3d"]
    hull = ConvexHull(np.array(result.extras.wrenches, float))
    inradius = float(np.min(-hull.equations[:, 3]))
    faces = [np.asarray(c._faces) for c in ax3.collections if type(c).__name__ == "Poly3DCollection"]
    hull_faces, ball = sorted(faces, key=len)  # 4 triangles, then the sphere's quads
    assert len(hull_faces) == 4
    radii = np.linalg.norm(ball.reshape(-1, 3), axis=1)
    assert np.allclose(radii, inradius, rtol=1e-6)
    assert "contact normal" in _texts(fig)


def test_fourth_finger_range_strip_lies_below_zero(rendered):
    _, _, fig, _ = rendered["fourth-finger-hexagon.yaml"]
    (curve,) = [ax for ax in fig.axes if ax.get_xlabel().startswith("τ4")]
    strips = [c for c in curve.collections if "R4 ∩ R_fc" in str(c.get_label())]
    assert len(strips) == 1
    ys = np.concatenate([p.vertices[:, 1] for p in strips[0].get_paths()])
    assert ys.max() < 0 and curve.get_ylim()[0] < ys.min()  # a strip of its own, inside the view


def test_infeasible_says_so_and_why(rendered):
    _, result, fig, _ = rendered["semiclosure-square-infeasible.yaml"]
    text = _texts(fig)
    flat = " ".join(text.split())
    assert "INFEASIBLE" in flat and " ".join(result.check.details["proof"].split()) in flat


def test_search_bars_sorted_best_first(rendered):
    _, result, fig, _ = rendered["force-closure-hexagon.yaml"]
    (bars,) = [ax for ax in fig.axes if ax.get_xlabel().startswith("epsilon")]
    widths = [p.get_width() for p in bars.patches]
    assert widths == sorted(widths, reverse=True) and len(widths) == len(result.extras.ranking)
    assert widths[0] == pytest.approx(result.objective.value)
