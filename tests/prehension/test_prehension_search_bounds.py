"""The prehension search's sharper bounds (issue 9, point 4) against dense sampling, and pruned =
exhaustive on the outlines they were made for (elongated, noisy concave with many reflex vertices).

* off-strip bound of edge triples whose closed-form H* misses its edges (:func:`bounds.off_strip_excess`),
* empty-strip proofs (:func:`bounds.empty_strips`),
* cell bounds of triples with reflex vertices (:mod:`arc_bounds`) at every refinement level.

The sampled values come from the independent evaluator of ``test_prehension_certified`` (world
coordinates, its own projections and barycentrics): a bound above a sampled achievable force is a bug.
"""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.edges import EdgeArrays
from optigrip.formulations.prehension import arc_bounds, bounds
from optigrip.formulations.prehension.search import REFINE
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import make_problem, random_convex_polygon
from tests.prehension.test_prehension_certified import _assert_same, _both, _sampled, elongated, sampling_setup

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def noisy_concave(n: int, seed: int, jitter: float = 0.08):
    """A round n-gon with radial noise: many shallow reflex vertices (like a scanned contour)."""
    rng = np.random.default_rng(seed)
    a = np.linspace(0, 2 * np.pi, n + 1)[:-1]
    r = 1 + jitter * rng.uniform(-1, 1, n)
    r[::5] *= 0.7
    return np.c_[r * np.cos(a), r * np.sin(a)]


def _values(q, smax, objective):
    good = q > 0
    return (1 / q[good]) if objective == "total" else smax[good] / q[good]


def _check_edges(V, objective, limit=None):
    edges, _, world, H = sampling_setup(V, 161)
    et = bounds.edge_triples(EdgeArrays.of(edges), bounds.index_triples(len(edges)))
    lb = et.lower_bound(objective)
    rows = np.flatnonzero(et.spans & ~et.lands)
    rows = rows[np.argsort(-et.excess[rows])][:limit]
    sharper = empties = 0
    for m in rows:
        q, smax = _sampled([world[("E", edges[i].index)] for i in et.idx[m]], H)
        if et.empty[m]:
            assert not (q > 0).any(), f"empty-strip proof contradicted for {et.idx[m]}"
            empties += 1
            continue
        vals = _values(q, smax, objective)
        if len(vals):
            assert lb[m] <= vals.min() * (1 + 1e-9), (et.idx[m], lb[m], vals.min())
            sharper += et.excess[m] > 1e-3
    return sharper, empties


@pytest.mark.parametrize("objective", ["total", "max"])
def test_off_strip_bound_and_empty_strips_never_contradict_sampling(objective):
    sharper, empties = _check_edges(elongated(9, 4), objective, limit=60)
    assert sharper > 0 and empties > 0   # the new bound and proof were exercised


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["total", "max"])
@pytest.mark.parametrize("seed", range(4))
def test_off_strip_bound_never_contradicts_sampling_many(seed, objective):
    rng = np.random.default_rng(seed)
    V = random_convex_polygon(rng, 10) * np.array([3.0 + seed, 1.0])
    _check_edges(V, objective)


def _check_vertices(V, objective, limit):
    edges, verts, world, H = sampling_setup(V, 161)
    feats = list(edges) + list(verts)
    idx = bounds.index_triples(len(feats))
    idx = idx[idx[:, 2] >= len(edges)]
    rng = np.random.default_rng(0)
    idx = idx[rng.permutation(len(idx))[:limit]]
    lbs = [arc_bounds.arc_lower_bounds(feats, idx, objective, cells=k) for k in REFINE]
    informative = 0
    for m, row in enumerate(idx):
        q, smax = _sampled([world[(feats[k].kind, feats[k].index)] for k in row], H)
        vals = _values(q, smax, objective)
        for lb in lbs:
            if np.isinf(lb[m]):
                assert not len(vals), f"cell bound says no grip, sampling found one: {row}"
            elif len(vals):
                assert lb[m] <= vals.min() * (1 + 1e-9), (row, lb[m], vals.min())
        informative += bool(len(vals)) and lbs[-1][m] > (1.0 if objective == "total" else 1 / 3) + 1e-3
    return informative


@pytest.mark.parametrize("objective", ["total", "max"])
def test_vertex_cell_bounds_never_above_sampled_forces(objective):
    assert _check_vertices(noisy_concave(10, 1), objective, limit=40) > 0


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["total", "max"])
@pytest.mark.parametrize("seed", range(3))
def test_vertex_cell_bounds_never_above_sampled_forces_many(seed, objective):
    _check_vertices(noisy_concave(13, 10 + seed), objective, limit=400)


def test_sin_range_is_exact_on_a_dense_grid():
    rng = np.random.default_rng(5)
    lo = rng.uniform(-10, 10, 200)
    hi = lo + rng.uniform(0, 3, 200)
    smin, smax = arc_bounds.sin_range(lo, hi)
    t = lo[:, None] + (hi - lo)[:, None] * np.linspace(0, 1, 2001)[None]
    s = np.sin(t)
    assert np.all(smin <= s.min(axis=1) + 1e-12) and np.all(smax >= s.max(axis=1) - 1e-12)
    assert np.allclose(smin, s.min(axis=1), atol=1e-5) and np.allclose(smax, s.max(axis=1), atol=1e-5)


@pytest.mark.parametrize("objective", ["total", "max"])
def test_pruned_equals_exhaustive_on_a_noisy_concave_outline(objective):
    pruned, full = _both(noisy_concave(9, 2), objective)
    _assert_same(pruned, full)
    assert pruned.check.details["search"]["verified"] is True


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["total", "max"])
@pytest.mark.parametrize("n", [12, 16])
def test_pruned_equals_exhaustive_on_noisy_and_elongated_outlines(n, objective):
    for V in (noisy_concave(n, n), elongated(n, 100 + n)):
        _assert_same(*_both(V, objective))


def test_off_strip_theorem_pointwise_on_random_lines():
    """``tau(H) >= 1 + |M (H - H*)| / ((1 - sigma_min) D(H))`` at every H (D: the contacts' diameter),
    with tau from the sampled evaluator and H*, M solved here from ``sum sigma_i P_i(H) = G``."""
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(40):
        ang = np.sort(rng.uniform(0, 2 * np.pi, 3))
        n = np.c_[np.cos(ang), np.sin(ang)]
        c = np.array([n[(i + 1) % 3, 0] * n[(i + 2) % 3, 1] - n[(i + 1) % 3, 1] * n[(i + 2) % 3, 0]
                      for i in range(3)])
        if not ((c > 1e-3).all() or (c < -1e-3).all()):
            continue
        sig = np.abs(c) / np.abs(c).sum()
        a = -n * rng.uniform(0.2, 1.0, (3, 1)) + rng.normal(0, 0.2, (3, 2))   # a point of each line
        u = np.c_[-n[:, 1], n[:, 0]]
        feats = [("E", a[i] - 50 * u[i], 100 * u[i], n[i]) for i in range(3)]  # long edges: no strip limit
        M = sum(sig[i] * np.outer(u[i], u[i]) for i in range(3))
        rhs = -sum(sig[i] * (a[i] - np.outer(u[i], u[i]) @ a[i]) for i in range(3))
        Hs = np.linalg.solve(M, rhs)
        H = Hs + rng.normal(0, 0.5, (400, 2))
        q, _ = _sampled(feats, H)
        P = np.stack([a[i] + ((H - a[i]) @ u[i])[:, None] * u[i] for i in range(3)], 1)
        D = np.max([np.linalg.norm(P[:, i] - P[:, j], axis=1) for i in range(3) for j in range(3)], axis=0)
        good = q > 0
        tau = 1 / q[good]
        bound = 1 + np.linalg.norm((H[good] - Hs) @ M, axis=1) / ((1 - sig.min()) * D[good])
        assert np.all(tau >= bound * (1 - 1e-9)), (tau / bound).min()
        checked += good.sum()
    assert checked > 1000


@pytest.mark.parametrize("n,seed", [(12, 5), (16, 7)])
def test_top_five_equals_exhaustive_and_stays_pruned(n, seed):
    """``top = 5`` (the CLI's default) under ``total`` on elongated outlines where fewer than five grips
    reach W/μ: the five ranked forces equal the exhaustive search's, and the 5th best is proved by the
    sharper edge-triple bounds rather than by enumerating every triple whose bound is the theorem's 1."""
    pb = make_problem("prehension", elongated(n, seed))
    pruned = solve_problem(pb, Settings(top=5, progress=False))
    full = solve_problem(pb, Settings(top=5, progress=False, exhaustive=True))
    assert pruned.check.agrees and full.check.agrees
    ours, theirs = ([r.total_force for r in res.extras.ranking] for res in (pruned, full))
    assert len(ours) == 5 and sum(abs(f - 1.0) <= 1e-9 for f in theirs) < 5
    assert ours == pytest.approx(theirs, rel=1e-7)
    assert pruned.search.solved <= 0.1 * pruned.search.candidates < full.search.solved
