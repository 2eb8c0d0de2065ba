"""NLP vs Proposition 3 vs qhull on random fourth-finger instances, all through one compiled solver."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.backend import CACHE, compiled
from optigrip.formulations.force_closure.nlp import epsilon_nlp
from optigrip.formulations.force_closure.verify import epsilon_qhull
from optigrip.models.closure import directions_can_close
from optigrip.models.polygon import Polygon
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import HEXAGON, make_problem, random_convex_polygon, regular_polygon, solver_params


def raw_instance(rng: np.random.Generator):
    """Random raw-form data: four directions that positively span, torques, a torque range, λ."""
    while True:
        ang = rng.uniform(0, 2 * np.pi, 4)
        if directions_can_close(np.c_[np.cos(ang), np.sin(ang)]):
            break
    lo = rng.uniform(-3, 2)
    return dict(wrenches=[{"angle": float(a), "torque": float(t)} for a, t in zip(ang[:3], rng.uniform(-1.5, 1.5, 3))],
                free={"angle": float(ang[3]), "torque_range": [float(lo), float(lo + rng.uniform(0.2, 3))]},
                torque_weight=float(rng.choice([1.0, rng.uniform(0.4, 2.5)])))


def polygon_instance(rng: np.random.Generator):
    """Random convex polygon, three fixed fingers and one free on distinct random edges."""
    while True:
        verts = random_convex_polygon(rng, int(rng.integers(4, 8)))
        n = len(verts)
        edges = rng.choice(n, 4, replace=False)
        d = [np.roll(verts, -1, 0)[e] - verts[e] for e in edges]
        if directions_can_close([(v[1], -v[0]) for v in d]) and np.linalg.norm(d[3]) > 0.2:
            break
    fingers = [{"edge": int(e), "at": float(rng.uniform(0, 1))} for e in edges[:3]] + [{"edge": int(edges[3])}]
    return verts, dict(fingers=fingers, margin=float(rng.choice([0.0, 0.05])))


def _assert_consistent(res, where):
    d = res.to_dict()
    chk = d["check"]
    assert chk["method"] == "proposition3+qhull", where
    assert res.check.agrees, (where, d["objective"], chk)
    if res.status == "infeasible":
        assert chk["value"] is None and d["objective"]["value"] is None, where
        return False
    assert res.status == "optimal", where
    eps = d["objective"]["value"]
    assert abs(eps - chk["value"]) <= 1e-5 * (1 + eps), (where, eps, chk)
    # qhull recomputed here from the reported wrenches (and from the reported torques)
    W = np.array(d["wrenches"])
    assert abs(epsilon_qhull(W) - eps) <= 1e-5 * (1 + eps), where
    tau4 = d["fingers"][d["free_finger"]]["torque"]
    lo, hi = d["torque_range"]["lower"], d["torque_range"]["upper"]
    assert lo - 1e-7 <= tau4 <= hi + 1e-7, where
    # the torque is unique unless the fixed face D_123 is the binding one (a plateau of ε)
    if chk["D_fixed_face"] > eps + 1e-4 and chk["case"] is not None:
        assert abs(tau4 - chk["tau_opt"]) <= 2e-3 * (1 + abs(tau4)), (where, tau4, chk["tau_opt"])
    return True


#: instances per solver; about half the random data admit no closure, so ipopt sees > 200 feasible ones
COUNTS = {"ipopt": 440, "sqpmethod": 60}


@pytest.mark.parametrize("solver", solver_params())
def test_random_fourth_finger(solver):
    count = COUNTS[solver]
    rng = np.random.default_rng(20240501)
    settings = Settings(solver=solver, progress=False)
    compiled(epsilon_nlp(), solver)  # compile (or reuse) the one structure
    builds = CACHE.builds
    feasible = cases = 0
    seen_cases = set()
    for k in range(count):
        if k % 4 == 3:
            verts, keys = polygon_instance(rng)
            problem = make_problem("fourth-finger", verts, **keys)
        else:
            problem = make_problem("fourth-finger", **raw_instance(rng))
        res = solve_problem(problem, settings)
        ok = _assert_consistent(res, (k, problem.spec.model_dump()))
        feasible += ok
        cases += 1
        if ok:
            seen_cases.add(res.check.details["case"])
    assert CACHE.builds == builds, "the fourth-finger NLP must be compiled once and reused"
    assert feasible >= (200 if count >= 400 else 0.3 * count)
    assert seen_cases == {1, 2, 3, 4} or count < 100


def test_degenerate_directions():
    """Parallel and anti-parallel forces (centrally symmetric polygons, two fingers on one edge): the
    paper's generic-position argument has ties here (missing or coinciding R_fc candidates, an
    ambiguous C_ij); Proposition 3 must still agree with the NLP and qhull."""
    rng = np.random.default_rng(77)
    shapes = [regular_polygon(4, phase=0.3), regular_polygon(6), regular_polygon(8, phase=0.05),
              [[0, 0], [3, 0], [3, 1], [0, 1]], HEXAGON]
    feasible = 0
    for k in range(60):
        verts = np.asarray(shapes[k % len(shapes)], dtype=float)
        n = len(verts)
        normals = [Polygon.from_vertices(verts).inward_normal(e) for e in range(n)]
        while True:
            edges = [int(e) for e in rng.integers(0, n, 4)]
            if len(set(edges)) >= 3 and directions_can_close([normals[e] for e in edges]):
                break
        fingers = [{"edge": e, "at": float(rng.uniform(0, 1))} for e in edges[:3]] + [{"edge": edges[3]}]
        res = solve_problem(make_problem("fourth-finger", verts, fingers=fingers), Settings(progress=False))
        feasible += _assert_consistent(res, (k, edges, fingers))
    assert feasible >= 20
