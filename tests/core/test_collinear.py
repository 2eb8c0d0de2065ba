"""Collinear vertices never change an answer (issue 20 §1): consecutive collinear edges are one line for
every family, in searches, fixed contacts and certificates; results keep the user's edges and fractions.

References: the same part without the inserted vertices (a different polygon, solved independently), and
for the trapezoid the closed value 1.3 of the issue (one finger on the top edge, an anti-parallel pair on
the bottom edge: ``W/μ · ...`` found by the prehension closed form on the unsplit part).
"""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.agreement import agree
from optigrip.models.lines import EdgeMap, collinear_tolerance
from optigrip.models.polygon import Polygon
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem

TRAPEZOID = [[0, 0], [8, 0], [5, 2], [3, 2]]
G_TRAP = [2.2, 1.3]


def insert(verts, where):
    """``verts`` with points inserted on edges: ``where[i]`` lists fractions along edge i."""
    out, n = [], len(verts)
    for i, v in enumerate(verts):
        out.append([float(x) for x in v])
        a, b = np.array(v, float), np.array(verts[(i + 1) % n], float)
        out += [(a + t * (b - a)).tolist() for t in where.get(i, [])]
    return out


def user_edge_point(verts, edge, at):
    a, b = np.array(verts[edge], float), np.array(verts[(edge + 1) % len(verts)], float)
    return a + at * (b - a)


def assert_same_answer(a, b, verts_b):
    """Same status and value, the grip as the same physical points (as sets), each finger's point on the
    user edge it names at the fraction it gives."""
    assert a.status == b.status == "optimal"
    assert a.check.agrees and b.check.agrees
    assert agree(b.objective.value, a.objective.value)
    pa = sorted(tuple(np.round(f.point, 4)) for f in a.fingers)
    pb = sorted(tuple(np.round(f.point, 4)) for f in b.fingers)
    # the optimum may be a face of grips; compare points only where the answer is unique (prehension);
    # elsewhere the values decide
    if a.problem == "prehension":
        assert pa == pb
    for f in b.fingers:
        if f.edge is not None and f.vertex is None:
            assert np.allclose(user_edge_point(verts_b, f.edge, f.at), f.point, atol=1e-9 * 8)


def test_lines_of_a_split_trapezoid():
    verts = insert(TRAPEZOID, {0: [0.5, 0.75], 2: [0.25]})
    poly = Polygon.from_vertices(verts)
    em = poly.edge_map
    assert em.lines == ((0, 1, 2), (3,), (4, 5), (6,))
    assert em.collinear_vertices == (1, 2, 5)
    assert em.breaks[0] == pytest.approx((0.0, 0.5, 0.75, 1.0))
    assert em.to_edge(0, 0.6) == (1, pytest.approx(0.4))
    assert em.to_line(2, 0.5) == (0, pytest.approx(0.875))
    assert not any(poly.is_reflex(j) for j in em.collinear_vertices)
    assert poly.reduced().n == 4


def test_collinear_tolerance_follows_the_input_round_off():
    # far from the origin the coordinates themselves are known to eps·|x|: a vertex that far off the line
    # is on it; near the origin the same offset is a real corner
    far = np.array(TRAPEZOID, float) + 4e8
    split = insert(far.tolist(), {0: [0.5]})
    split[1][1] += 1e-7  # 1e-7 at 4e8 is 2 ulps
    assert Polygon.from_vertices(split).collinear_vertices == (1,)
    near = insert(TRAPEZOID, {0: [0.5]})
    near[1][1] -= 1e-7
    assert Polygon.from_vertices(near).collinear_vertices == ()
    assert collinear_tolerance(np.array(TRAPEZOID, float), 8.0) == pytest.approx(8e-10)


@pytest.mark.parametrize("objective, value", [("total", 1.3), ("max", 0.65)])
def test_prehension_trapezoid_with_a_collinear_vertex(objective, value):
    verts = insert(TRAPEZOID, {0: [0.5]})
    plain = solve_problem(make_problem("prehension", TRAPEZOID, object={"center_of_mass": G_TRAP}, friction=1,
                                       objective=objective))
    split = solve_problem(make_problem("prehension", verts, object={"center_of_mass": G_TRAP}, friction=1,
                                       objective=objective))
    assert agree(plain.objective.value, value)
    assert_same_answer(plain, split, verts)
    assert split.outline["collinear_vertices"] == [1]


def test_prehension_fixed_contacts_on_both_halves_of_a_split_edge():
    verts = insert(TRAPEZOID, {0: [0.5]})
    r = solve_problem(make_problem("prehension", verts, object={"center_of_mass": G_TRAP}, friction=1,
                                   contacts=[{"edge": 3}, {"edge": 0}, {"edge": 1}]))
    assert r.status == "optimal" and r.check.agrees
    assert agree(r.objective.value, 1.3)
    assert sorted(f.edge for f in r.fingers) == [0, 1, 3]


def test_prehension_several_collinear_vertices_on_several_edges():
    verts = insert(TRAPEZOID, {0: [0.2, 0.5, 0.9], 1: [0.5], 2: [0.3, 0.6], 3: [0.5]})
    kw = dict(object={"center_of_mass": G_TRAP}, friction=0.7)
    assert_same_answer(solve_problem(make_problem("prehension", TRAPEZOID, **kw)),
                       solve_problem(make_problem("prehension", verts, **kw)), verts)


def test_collinear_vertex_is_not_a_vertex_contact():
    verts = insert(TRAPEZOID, {0: [0.5]})
    with pytest.raises(Exception, match="not reflex"):
        make_problem("prehension", verts, contacts=[{"vertex": 1}, {"edge": 2}, {"edge": 3}])


def test_two_contacts_on_one_line_are_rejected_as_one_edge():
    verts = insert(TRAPEZOID, {0: [0.5]})
    with pytest.raises(Exception, match="one line"):
        make_problem("friction-grasp", verts, contacts=2, fingers=[{"edge": 0}, {"edge": 1}])


SEARCHES = [
    dict(problem="semiclosure"),
    dict(problem="semiclosure", objective="max"),
    dict(problem="friction-grasp", contacts=2, friction=0.5),
    dict(problem="friction-grasp", contacts=3, friction=0.3),
]


@pytest.mark.slow
@pytest.mark.parametrize("keys", SEARCHES, ids=lambda k: "-".join(map(str, k.values())))
def test_searches_unchanged_by_collinear_vertices(keys):
    verts = insert(TRAPEZOID, {0: [0.5, 0.75], 1: [1 / 3], 3: [0.6]})
    kw = dict(keys, object={"center_of_mass": [4.2, 0.9]})
    kind = kw.pop("problem")
    assert_same_answer(solve_problem(make_problem(kind, TRAPEZOID, **kw)),
                       solve_problem(make_problem(kind, verts, **kw)), verts)


@pytest.mark.slow
def test_force_closure_search_unchanged_by_collinear_vertices():
    verts = insert(TRAPEZOID, {0: [0.5, 0.75], 1: [1 / 3], 3: [0.6]})
    kw = dict(object={"center_of_mass": [4.2, 0.9]})
    assert_same_answer(solve_problem(make_problem("force-closure", TRAPEZOID, **kw)),
                       solve_problem(make_problem("force-closure", verts, **kw)), verts)


def test_fixed_fingers_keep_the_user_edges_and_fractions():
    # force closure with every finger fixed: the same points, named on the user's edges
    verts = insert(TRAPEZOID, {0: [0.5]})
    plain = [{"edge": 0, "at": 0.1}, {"edge": 0, "at": 0.9}, {"edge": 1, "at": 0.5}, {"edge": 3, "at": 0.5}]
    split = [{"edge": 0, "at": 0.2}, {"edge": 1, "at": 0.8}, {"edge": 2, "at": 0.5}, {"edge": 4, "at": 0.5}]
    a = solve_problem(make_problem("force-closure", TRAPEZOID, fingers=plain))
    b = solve_problem(make_problem("force-closure", verts, fingers=split))
    assert agree(b.objective.value, a.objective.value)
    assert [(f.edge, round(f.at, 12)) for f in b.fingers] == [(0, 0.2), (1, 0.8), (2, 0.5), (4, 0.5)]


def test_semiclosure_fixed_edges_on_a_split_line_match_the_whole_line():
    verts = insert(TRAPEZOID, {0: [0.5]})
    a = solve_problem(make_problem("semiclosure", TRAPEZOID, edges=[0, 0, 1, 3],
                                   object={"center_of_mass": [4.2, 0.9]}))
    b = solve_problem(make_problem("semiclosure", verts, edges=[0, 1, 2, 4], object={"center_of_mass": [4.2, 0.9]}))
    assert b.status == "optimal"
    # restricted to the halves the answer can only be as good; here the unrestricted optimum has one finger
    # on each half, so it is the same
    assert agree(b.objective.value, a.objective.value) and b.check.agrees
    assert sorted(f.edge for f in b.fingers) == [0, 1, 2, 4]


def test_edge_map_round_trip():
    rng = np.random.default_rng(3)
    verts = insert(TRAPEZOID, {0: [0.3, 0.7], 2: [0.5]})
    em = EdgeMap.build(np.array(verts) - np.array(verts).mean(0), 1e-9)
    for edge in range(len(verts)):
        for at in rng.uniform(0, 1, 5):
            L, t = em.to_line(edge, at)
            assert em.to_edge(L, t, prefer=edge) == (edge, pytest.approx(at))


def test_prehension_reflex_vertex_keeps_its_user_index():
    from tests.conftest import L_PLATE

    split = insert(L_PLATE, {0: [0.5], 2: [0.5]})  # the reflex corner (1.5, 1.2) is user vertex 5 now
    kw = dict(object={"center_of_mass": [1.4, 1.1]}, friction=0.5)
    a = solve_problem(make_problem("prehension", L_PLATE, **kw))
    b = solve_problem(make_problem("prehension", split, **kw))
    assert_same_answer(a, b, split)
    assert [f.vertex for f in a.fingers if f.vertex is not None] == [3]
    assert [f.vertex for f in b.fingers if f.vertex is not None] == [5]
    fixed = [{"vertex": 5} if c.get("vertex") == 3 else {"edge": c["edge"] + (c["edge"] >= 0) + (c["edge"] >= 2)}
             for c in ({"vertex": f.vertex} if f.vertex is not None else {"edge": f.edge} for f in a.fingers)]
    c = solve_problem(make_problem("prehension", split, contacts=fixed, **kw))
    assert agree(c.objective.value, a.objective.value)


@pytest.mark.parametrize("at, free_edge", [(0.8, 0), (0.2, 1)])
def test_fourth_finger_on_a_split_edge(at, free_edge):
    # the free finger's best place on the bottom line is at 0.38 (at = 0.8) or 0.62 (at = 0.2) of it:
    # on the user's edge 0 or 1 of the split line, which the fourth finger is then free on
    verts = insert(TRAPEZOID, {0: [0.5]})
    plain = [{"edge": 1, "at": at}, {"edge": 2, "at": at}, {"edge": 3, "at": at}, {"edge": 0}]
    split = [{"edge": 2, "at": at}, {"edge": 3, "at": at}, {"edge": 4, "at": at}, {"edge": free_edge}]
    a = solve_problem(make_problem("fourth-finger", TRAPEZOID, fingers=plain))
    b = solve_problem(make_problem("fourth-finger", verts, fingers=split))
    assert a.status == b.status == "optimal" and a.check.agrees and b.check.agrees
    assert agree(b.objective.value, a.objective.value)
    assert b.fingers[3].edge == free_edge
    assert np.allclose(b.fingers[3].point, a.fingers[3].point, atol=1e-6)
