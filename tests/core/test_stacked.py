"""Stacked Ipopt batches: the same optima as one Ipopt call per instance, one build per (structure, K),
and a block that fails its own KKT check re-solved alone."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations import backend, native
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


# --- compiled derivatives (formulations.native) ---------------------------------------------------------
def _stacked_sx(nlp, k):
    """The stacked NLP's derivatives by CasADi's own AD of the K-block SX expressions (the reference)."""
    ca = backend.ca
    X, P = ca.SX.sym("X", nlp.nx, k), ca.SX.sym("P", nlp.np, k)
    f, g = ca.Function("b", [nlp.x, nlp.p], [nlp.f, nlp.g]).map(k)(X, P)
    x, p, g = ca.vec(X), ca.vec(P), ca.vec(g)
    lam_f, lam_g = ca.SX.sym("lf"), ca.SX.sym("lg", nlp.ng * k)
    H = ca.triu(ca.hessian(lam_f * ca.sum2(f) + ca.dot(lam_g, g), x)[0])
    return ca.Function("ref", [x, p, lam_f, lam_g], [ca.gradient(ca.sum2(f), x), ca.jacobian(g, x), H])


def test_native_derivatives_equal_casadi_ad_of_the_stacked_nlp():
    """The compiled block, mapped and laid out block-diagonally, against CasADi's AD of the whole stacked
    expression at real instances with random multipliers: same sparsity, same numbers to 1e-12."""
    nlp, k = epsilon_nlp(), 5
    opts = native.stacked_options(nlp, k)
    if not native.available(nlp):
        assert opts == {} and native.compiler() is None or native.block(nlp) is None
        return
    insts = _instances(k, seed=5)
    rng = np.random.default_rng(2)
    x = np.concatenate([np.r_[rng.uniform(0, 1, nlp.nx - 1), rng.uniform(0, 0.5)] for _ in insts])
    p = np.concatenate([i.p for i in insts])
    lam_f, lam_g = 0.7, rng.normal(size=nlp.ng * k)
    grad, jac, hess = (backend.ca.DM(v) for v in _stacked_sx(nlp, k)(x, p, lam_f, lam_g))
    _, grad_n = opts["grad_f"](x, p)
    _, jac_n = opts["jac_g"](x, p)
    hess_n = opts["hess_lag"](x, p, lam_f, lam_g)
    for ref, got in ((grad, grad_n), (jac, jac_n), (hess, hess_n)):
        assert got.shape == ref.shape
        a, b = np.asarray(backend.ca.densify(ref)), np.asarray(backend.ca.densify(got))
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(a).max()))
    assert set(hess_n.sparsity().get_triplet()[0]) and all(r <= c for r, c in zip(*hess_n.sparsity().get_triplet()))


def test_native_stacked_solves_equal_the_virtual_machines():
    nlp, insts = epsilon_nlp(), _instances(24, seed=7)
    ours = solve_stacked(nlp, insts, k=12)
    vm = solve_stacked(nlp, insts, k=12, native=False)
    assert backend.compiled_stack(nlp, 12).native == native.available(nlp)
    assert not backend.compiled_stack(nlp, 12, native=False).native
    for a, b in zip(ours, vm):
        assert a.ok and b.ok and a.iterations == b.iterations
        assert np.allclose(a.x, b.x, rtol=1e-12, atol=1e-12)


def test_native_falls_back_and_reuses_its_disk_cache(monkeypatch, tmp_path):
    nlp, insts = epsilon_nlp(), _instances(9, seed=9)
    ref = [s.x[-1] for s in solve_stacked(nlp, insts, k=9, native=False)]
    monkeypatch.setenv("OPTIGRIP_CACHE", str(tmp_path))
    try:
        monkeypatch.setenv("OPTIGRIP_NATIVE", "0")
        native.reset()
        assert native.compiler() is None and not native.available(nlp) and native.stacked_options(nlp, 3) == {}
        monkeypatch.delenv("OPTIGRIP_NATIVE")
        native.reset()
        if native.compiler() is None:  # no C compiler on this machine: the virtual machine serves
            assert not native.available(nlp)
            return
        first = native.block(nlp)
        assert first is not None and first.library.parent == tmp_path and first.library.exists()
        native.reset()
        monkeypatch.setattr(native, "compile_library", lambda *a: (_ for _ in ()).throw(OSError("no")))
        again = native.block(nlp)            # loaded from the disk cache: nothing compiled
        assert again is not None and again.library == first.library
        native.reset()
        monkeypatch.setenv("OPTIGRIP_CACHE", str(tmp_path / "other"))
        assert native.block(nlp) is None      # the compiler fails and nothing is cached: fall back
        st = backend.build_stacked(nlp, 9, {}, native=True)
        assert not st.native
        got = st.solver(x0=np.concatenate([i.x0 for i in insts]), p=np.concatenate([i.p for i in insts]),
                        lbx=np.concatenate([i.lbx for i in insts]), ubx=np.concatenate([i.ubx for i in insts]),
                        lbg=np.tile(nlp.lbg, 9), ubg=np.tile(nlp.ubg, 9))
        t = np.asarray(got["x"]).reshape(9, nlp.nx)[:, -1]
        assert np.allclose(t, ref, rtol=1e-7)
    finally:
        native.reset()
