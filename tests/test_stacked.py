"""Stacked Ipopt batches: the same optima as one Ipopt call per instance, one build per (structure, K),
and a block that fails its own KKT check re-solved alone."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations import backend
from optigrip.formulations.backend import CACHE, solve, solve_stacked
from optigrip.formulations.force_closure import grip, search
from optigrip.formulations.force_closure.nlp import epsilon_nlp
from optigrip.models.closure import directions_can_close, multisets
from optigrip.models.polygon import Polygon
from tests.conftest import random_convex_polygon


def _instances(count: int, seed: int = 3):
    """Real force-closure search candidates (LP witness starts) of a random convex 9-gon."""
    rng = np.random.default_rng(seed)
    poly = Polygon.from_vertices(random_convex_polygon(rng, 9))
    out = []
    for edges in multisets(poly.n):
        if not directions_can_close([poly.inward_normal(e) for e in edges]):
            continue
        fingers = grip.on_edges(poly, poly.centroid, edges, 0.0, 1.0)
        for wit in search.closure_witnesses(fingers):
            out.append(grip.instance(fingers, wit.orientation, wit.at))
        if len(out) >= count:
            return out[:count]
    return out


def test_stacked_matches_single_and_builds_once():
    nlp = epsilon_nlp()
    insts = _instances(30)
    single = [solve(nlp, inst) for inst in insts]  # the single solver is built (or cached) here
    before = CACHE.builds
    stacked = solve_stacked(nlp, insts, k=13)
    assert CACHE.builds == before + 1  # one stacked solver for (structure, K = 13); the last 4 go singly
    stacked_again = solve_stacked(nlp, insts[:22], k=13)
    assert CACHE.builds == before + 1  # reused; the last 9 of 22 go through the same padded solver
    assert len(stacked) == len(insts)
    for a, b, c in zip(single, stacked, stacked_again):
        assert a.ok and b.ok and c.ok
        assert abs(a.x[-1] - b.x[-1]) <= 1e-7 * max(1.0, abs(a.x[-1]))
        assert abs(b.x[-1] - c.x[-1]) <= 1e-7 * max(1.0, abs(a.x[-1]))
    assert sum(s.extra["route"] == "stacked" for s in stacked) >= len(insts) // 2


def test_failed_block_is_resolved_alone(monkeypatch):
    """With the batch capped at 2 iterations no block can pass its own check: every one is re-solved alone
    and the answers still equal the single solves."""
    nlp = epsilon_nlp()
    insts = _instances(10, seed=5)
    monkeypatch.setattr(backend, "STACK_MAX_ITER", 2)
    CACHE.clear()
    stacked = solve_stacked(nlp, insts, k=10)
    assert all(s.extra["route"] in ("single", "single-warm") for s in stacked)
    for inst, sol in zip(insts, stacked):
        ref = solve(nlp, inst)
        assert sol.ok and abs(sol.x[-1] - ref.x[-1]) <= 1e-7 * max(1.0, abs(ref.x[-1]))
    CACHE.clear()


def test_block_residuals_flag_a_wrong_point():
    """The per-block check: a converged batch passes, the same batch with one block's x moved fails there."""
    nlp = epsilon_nlp()
    insts = _instances(8, seed=7)
    sols = [solve(nlp, inst) for inst in insts]
    x = np.column_stack([s.x for s in sols])
    g = np.column_stack([s.g for s in sols])
    lam_g = np.column_stack([s.extra["lam_g"] for s in sols])
    lbx = np.column_stack([i.lbx for i in insts])
    ubx = np.column_stack([i.ubx for i in insts])
    x_bad = x.copy()
    x_bad[-1, 3] += 0.05 * (1 + abs(x[-1, 3]))  # t above the epigraph: primal infeasible
    g_bad = g.copy()
    g_bad[:, 3] = np.asarray(backend.ca.Function("g", [nlp.x, nlp.p], [nlp.g])(x_bad[:, 3], insts[3].p)).ravel()
    zero = np.zeros_like(x)
    err = backend.block_residuals(nlp, x_bad, g_bad, lam_g, zero, lbx, ubx, zero)
    assert err["primal"][3] > 1e-3 and np.all(np.delete(err["primal"], 3) <= 1e-7)


@pytest.mark.parametrize("k", [8, 25])
def test_stacked_any_k(k):
    nlp = epsilon_nlp()
    insts = _instances(25, seed=11)
    for a, b in zip((solve(nlp, i) for i in insts), solve_stacked(nlp, insts, k=k)):
        assert abs(a.x[-1] - b.x[-1]) <= 1e-7 * max(1.0, abs(a.x[-1]))


def test_stacked_ipopt_options_keep_the_optima():
    """The stacked route's own Ipopt options (no mandatory refinement step, zero initial constraint
    multipliers, the batch stopped at tol 5e-8) against Ipopt's defaults restored through ``options`` and
    against single solves: the same ε to 1e-7 on every block."""
    nlp = epsilon_nlp()
    insts = _instances(24, seed=11)
    restored = {"ipopt": {"min_refinement_steps": 1, "constr_mult_init_max": 1000.0, "tol": 1e-8}}
    assert set(restored["ipopt"]) == set(backend.STACK_IPOPT)
    ours = solve_stacked(nlp, insts, k=12)
    ipopt_defaults = solve_stacked(nlp, insts, k=12, options=restored)
    for inst, a, b in zip(insts, ours, ipopt_defaults):
        ref = solve(nlp, inst)
        assert a.ok and b.ok and ref.ok
        for sol in (a, b):
            assert abs(sol.x[-1] - ref.x[-1]) <= 1e-7 * max(1.0, abs(ref.x[-1]))
    assert sum(s.extra["route"] == "stacked" for s in ours) == len(insts)
