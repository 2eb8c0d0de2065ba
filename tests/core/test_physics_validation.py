"""Validation where the physics says no (issue 11, Deliver 2 and 3; issue 8, items 4 and 7).

G outside the hull of the outline is an input error; G outside a concave part but inside its hull is
solved right (against dense sampling with independent geometry); a non-finite or absurd ε is never
`optimal`; a finger on a corner is flagged; ``torque_weight: auto`` is 1/ρ and makes ε unit-free.
"""
from __future__ import annotations

import io
import json
import math
from dataclasses import replace

import numpy as np
import pytest
import yaml
from rich.console import Console
from shapely.geometry import Polygon as ShapelyPolygon

from optigrip.flags import refuse_absurd
from optigrip.formulations.force_closure import search
from optigrip.models.errors import InputError
from optigrip.models.polygon import Polygon
from optigrip.pipeline import solve_problem
from optigrip.reporting.text import print_detail
from tests.conftest import QUIET, ROOT, make_problem, run_cli
from tests.core.test_tolerances import plane_epsilon

TRIANGLE = [[0, 0], [1, 0], [0, 1]]
HEXAGON = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
HEX_FINGERS = [{"edge": 0, "at": 0.3}, {"edge": 2, "at": 0.5}, {"edge": 4, "at": 0.6}, {"edge": 3}]
# a C-shaped part opening to the right; its area centroid lies in the gap (outside the part)
C_SHAPE = [[0, 0], [4, 0], [4, 1], [1, 1], [1, 3], [4, 3], [4, 4], [0, 4]]


# --- G and the hull -------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["prehension", "semiclosure", "force-closure"])
def test_center_of_mass_outside_hull_is_an_input_error(kind):
    with pytest.raises(InputError) as info:
        make_problem(kind, TRIANGLE, source="part.yaml", object={"center_of_mass": [5.0, 5.0]})
    err = info.value
    assert err.key == "object.center_of_mass" and err.file == "part.yaml"
    assert "convex hull" in err.message and "inside" in err.message


def test_center_of_mass_outside_hull_cli_exit_2(tmp_path):
    path = tmp_path / "far-g.yaml"
    path.write_text(yaml.safe_dump({"problem": "prehension",
                                    "object": {"vertices": TRIANGLE, "center_of_mass": [5, 5]}}))
    out = run_cli("solve", path)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr + out.stdout
    assert "far-g.yaml" in out.stderr and "object.center_of_mass" in out.stderr


def test_center_of_mass_on_hull_boundary_is_accepted():
    """G on a vertex or an edge of the hull is not outside it (relative tolerance, any scale)."""
    for s in (1e-9, 1.0, 1e9):
        make_problem("force-closure", np.array(TRIANGLE) * s, object={"center_of_mass": [0.5 * s, 0.5 * s]})
        make_problem("force-closure", np.array(TRIANGLE) * s, object={"center_of_mass": [0.0, 0.0]})


def _independent_lines(vertices, g, edges):
    """Unit inward normals and torques about G by shapely + plain numpy (not optigrip's Polygon)."""
    v = np.asarray(vertices, dtype=float)
    ccw = ShapelyPolygon(v).exterior.is_ccw
    out = []
    for e in edges:
        a, b = v[e], v[(e + 1) % len(v)]
        u = (b - a) / np.linalg.norm(b - a)
        d = np.array([-u[1], u[0]]) if ccw else np.array([u[1], -u[0]])
        out.append((a, b, d))
    return out


def test_c_shape_center_of_mass_in_the_gap_solves_right():
    """G in the C's gap (outside the part, inside its hull): the fourth finger's ε matches dense
    sampling of the free finger's edge, with G from shapely and wrenches from plain numpy."""
    shape = ShapelyPolygon(C_SHAPE)
    g = np.array([shape.centroid.x, shape.centroid.y])
    assert not shape.contains(shape.centroid) and shape.convex_hull.contains(shape.centroid)
    fingers = [{"edge": 0, "at": 0.8}, {"edge": 6, "at": 0.8}, {"edge": 7, "at": 0.3}, {"edge": 3}]
    res = solve_problem(make_problem("fourth-finger", C_SHAPE, fingers=fingers), QUIET)
    assert res.status == "optimal" and res.check.agrees
    lines = _independent_lines(C_SHAPE, g, [f["edge"] for f in fingers])
    rho = float(np.linalg.norm(np.asarray(C_SHAPE, dtype=float) - g, axis=1).max())

    def eps(at4):
        w = []
        for (a, b, d), at in zip(lines, [0.8, 0.8, 0.3, at4]):
            p = a + at * (b - a)
            r = p - g
            w.append((d[0], d[1], (r[0] * d[1] - r[1] * d[0]) / rho))
        return plane_epsilon(w)

    grid = np.linspace(0, 1, 4001)
    ref = max(eps(t) for t in grid)
    assert ref > 0
    assert res.objective.value >= ref * (1 - 1e-9)  # no grid point beats the answer
    assert res.objective.value <= ref + 2e-3 * ref  # and the grid comes close to it (step 2.5e-4)


# --- absurd values are never optimal --------------------------------------------------------------
@pytest.mark.parametrize("bad", [math.nan, math.inf, -0.25, 7.0])
def test_absurd_epsilon_is_never_optimal(monkeypatch, bad):
    real = search.solve_assignment

    def broken(fingers, solver, options=None):
        return replace(real(fingers, solver, options), value=bad)

    monkeypatch.setattr(search, "solve_assignment", broken)
    res = solve_problem(make_problem("fourth-finger", HEXAGON, fingers=HEX_FINGERS), QUIET)
    assert res.status == "failed" and not res.check.agrees and not res.ok
    assert res.to_dict()["objective"]["value"] is None


def test_refuse_absurd_any_kind():
    """The generic guard in solve_problem: a non-finite or non-positive optimum becomes failed."""
    good = solve_problem(make_problem("fourth-finger", HEXAGON, fingers=HEX_FINGERS), QUIET)
    for bad in (math.nan, -math.inf, 0.0):
        r = refuse_absurd(replace(good, objective=replace(good.objective, value=bad)))
        assert r.status == "failed" and not r.check.agrees and "refused" in r.check.details
    assert refuse_absurd(good) is good


# --- fingers on corners ---------------------------------------------------------------------------
CORNER_FINGERS = [{"edge": 0, "at": 0.8}, {"edge": 6, "at": 0.8}, {"edge": 3, "at": 0.0}, {"edge": 7}]


def test_finger_on_a_vertex_is_flagged():
    res = solve_problem(make_problem("fourth-finger", C_SHAPE, fingers=CORNER_FINGERS), QUIET)
    assert res.status == "optimal"
    data = res.to_dict()
    assert data["fingers"][2]["near_vertex"] is True and data["fingers"][2]["near_vertex_index"] == 3
    assert "near_vertex" not in data["fingers"][0]
    assert any("finger 3" in w and "margin" in w for w in data["warnings"])
    buf = io.StringIO()
    print_detail(Console(file=buf, width=200), res)
    assert "warning" in buf.getvalue() and "margin" in buf.getvalue()
    assert json.loads(json.dumps(data))["warnings"] == data["warnings"]  # plain JSON


def test_finger_off_the_vertices_is_not_flagged():
    res = solve_problem(make_problem("fourth-finger", HEXAGON, fingers=HEX_FINGERS), QUIET)
    assert "warnings" not in res.to_dict()


def test_relative_corner_threshold():
    """1e-6 of the edge's length: 5e-7 is flagged, 2e-6 is not, on a part in nanometres."""
    v = np.array(C_SHAPE) * 1e-9
    for at, flagged in ((5e-7, True), (2e-6, False)):
        fingers = [*CORNER_FINGERS[:2], {"edge": 3, "at": at}, {"edge": 7}]
        res = solve_problem(make_problem("fourth-finger", v, fingers=fingers), QUIET)
        assert res.status == "optimal"
        assert bool(res.to_dict()["fingers"][2].get("near_vertex")) is flagged


# --- torque_weight auto ---------------------------------------------------------------------------
def test_auto_torque_weight_is_one_over_rho():
    res = solve_problem(make_problem("fourth-finger", HEXAGON, fingers=HEX_FINGERS), QUIET)
    shape = ShapelyPolygon(HEXAGON)
    rho = float(np.linalg.norm(np.asarray(HEXAGON) - [shape.centroid.x, shape.centroid.y], axis=1).max())
    data = res.to_dict()
    assert data["torque_weight"] == pytest.approx(1 / rho, rel=1e-12)
    assert data["torque_weight_mode"] == "auto" and "length" in data["torque_weight_units"]


def test_raw_form_keeps_lambda_one():
    data = yaml.safe_load((ROOT / "problems" / "fourth-finger-case3.yaml").read_text())
    data.pop("expect")
    res = solve_problem(make_problem(**{"kind": "fourth-finger", **{k: v for k, v in data.items()
                                                                     if k not in ("problem", "name")}}),
                        QUIET)
    assert res.to_dict()["torque_weight"] == 1.0


@pytest.mark.parametrize("factor", [1e-3, 1e3, 25.4])
def test_auto_epsilon_is_unit_free(factor):
    """The same part in m, mm or inches: the same ε (issue 11: 0.4516 / 0.00145 / 0.5 before)."""
    base = solve_problem(make_problem("fourth-finger", HEXAGON, fingers=HEX_FINGERS), QUIET)
    other = solve_problem(make_problem("fourth-finger", np.array(HEXAGON) * factor, fingers=HEX_FINGERS),
                          QUIET)
    assert other.objective.value == pytest.approx(base.objective.value, rel=1e-9)


def test_torque_weight_rejects_other_words():
    with pytest.raises(InputError) as info:
        make_problem("force-closure", TRIANGLE, torque_weight="automatic")
    assert info.value.key == "torque_weight"


# --- holes -----------------------------------------------------------------------------------------
def test_hole_outside_the_part_is_refused():
    with pytest.raises(InputError) as info:
        Polygon.from_vertices([[0, 0], [4, 0], [4, 4], [0, 4]], holes=[[[5, 5], [6, 5], [6, 6]]])
    assert info.value.key == "object.holes[0]"


def test_overlapping_holes_are_refused():
    h1 = [[1, 1], [2.5, 1], [2.5, 2.5], [1, 2.5]]
    h2 = [[2, 2], [3, 2], [3, 3], [2, 3]]
    with pytest.raises(InputError) as info:
        Polygon.from_vertices([[0, 0], [4, 0], [4, 4], [0, 4]], holes=[h1, h2])
    assert info.value.key == "object.holes"
