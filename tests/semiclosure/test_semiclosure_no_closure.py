"""The semiclosure search's sign-test stage: quadruples that cannot be in strict closure anywhere in their
torque box are pruned (their grips are flat, priced by the best flat grip), and the check re-verifies them.

References are independent of :func:`bounds.closure_possible`: the per-quadruple corner test built on
``models.closure.signed_dets_affine`` (another expansion of the determinants), dense sampling of the
fractions with ``numpy.linalg.det``, and the check's own corner evaluation from the raw vertices."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.semiclosure import bounds, pruned, search_check
from optigrip.formulations.semiclosure.search import quadruple
from optigrip.models.polygon import Polygon
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import make_problem


def _round(n, seed, stretch=1.0):
    rng = np.random.default_rng(seed)
    a = 2 * np.pi * (np.arange(n) + rng.uniform(-0.35, 0.35, n)) / n
    r = 1 + 0.1 * rng.uniform(-1, 1, n)
    return np.c_[stretch * r * np.cos(a), r * np.sin(a)]


def _signed_dets(d, tau):
    """``(-1)^m det(others_m)`` of wrenches ``(d_k, tau_k)``: ``d`` (4, 2), ``tau`` (S, 4) -> (S, 4)."""
    w = np.concatenate([np.broadcast_to(d, tau.shape + (2,)), tau[..., None]], axis=-1)
    return np.stack([(-1) ** m * np.linalg.det(np.delete(w, m, axis=1)) for m in range(4)], axis=-1)


def test_closure_possible_against_sampling():
    """Where the vectorised test says an orientation is impossible, no sampled torque vector of the box is
    in strict closure with it; where sampling finds closure the test says possible."""
    rng = np.random.default_rng(21)
    M = 300
    ang = np.pi / 2 * np.arange(4) + rng.uniform(-0.8, 0.8, (M, 4))
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    a, b = rng.uniform(-1, 1, (M, 4)), rng.uniform(-1, 1, (M, 4))
    a[rng.uniform(size=(M, 4)) < 0.3] *= 0.0  # some fingers able to push through G
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    possible = bounds.closure_possible(d, lo, hi)
    counts = {True: 0, False: 0}
    for i in range(M):
        tau = lo[i] + rng.uniform(0, 1, (4000, 4)) * (hi[i] - lo[i])
        dets = _signed_dets(d[i], tau)
        for col, s in enumerate((1, -1)):
            sampled = bool(np.any(np.all(s * dets > 0, axis=1)))
            if sampled:
                assert possible[i, col], (i, s)
            counts[bool(possible[i, col])] += 1
    assert counts[False] >= 100 and counts[True] >= 100  # both outcomes exercised


@pytest.mark.parametrize("stretch", [1.0, 3.0])
def test_closure_possible_matches_the_per_quadruple_corner_test(stretch):
    """On every quadruple of a polygon: the vectorised test equals the search's per-quadruple corner test
    (``signed_dets_affine`` of :mod:`models.closure`), and the check's re-verification flags exactly the
    quadruples that can close."""
    poly = Polygon.from_vertices(_round(12, 4, stretch))
    G = poly.centroid
    E = pruned.admissible_edges(poly, G)
    Q = pruned.quadruple_array(len(E.index))
    a, b = E.tau0[Q] + E.flo[Q] * E.tau1[Q], E.tau0[Q] + E.fhi[Q] * E.tau1[Q]
    possible = bounds.closure_possible(E.normal[Q], np.minimum(a, b), np.maximum(a, b))
    ref = np.array([[pruned._orientation_possible(quadruple(poly, G, E.index[q]), s) for s in (1, -1)] for q in Q])
    assert (possible == ref).all()
    shut = ~possible.any(axis=1)
    assert 0 < shut.sum() < len(Q)
    assert search_check.verify_no_closure(poly.vertices, G, 0.0, E.index[Q[shut]]) == 0
    opened = E.index[Q[~shut][:50]]
    assert search_check.verify_no_closure(poly.vertices, G, 0.0, opened) == len(opened)


def test_no_closure_stage_in_the_search_check():
    """A random round 24-gon (total force): the stage prunes, the check re-verifies it with 0 violations,
    and the counts add up to the candidates."""
    r = solve_problem(make_problem("semiclosure", _round(24, 24), objective="total"), Settings(top=1, progress=False))
    sd = r.check.details["search"]
    assert r.check.agrees, r.check.details
    stage = sd["pruned_by_stage"]["no-closure"]
    assert stage["pruned"] > 0 and stage["violations"] == 0
    assert sum(v["pruned"] for v in sd["pruned_by_stage"].values()) + sd["pruned_by_socp"] + sd["solved"] \
        == sd["candidates"]
