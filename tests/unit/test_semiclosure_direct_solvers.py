"""The semiclosure cross-checks call their solvers directly (HiGHS for the primal game's LPs, Clarabel for
the certificate's SOCP); here each is compared with the same program stated through a modelling layer
(``scipy.optimize.linprog``; cvxpy), a different route to the same optimum."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.semiclosure import certificate, primal


def _quadruple(rng):
    ang = np.pi / 2 * np.arange(4) + rng.uniform(-0.6, 0.6, 4)
    d = np.c_[np.cos(ang), np.sin(ang)]
    a, b = rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 4)
    return d, np.minimum(a, b), np.maximum(a, b)


@pytest.mark.parametrize("objective", ["total", "max"])
def test_inner_lp_highs_equals_scipy(objective):
    """Value, forces' objective and the equality duals (which the ascent follows) agree with linprog."""
    rng = np.random.default_rng(5)
    solved = 0
    for _ in range(60):
        d, lo, hi = _quadruple(rng)
        W = primal.wrench_matrix(d, rng.uniform(lo, hi))
        f = rng.normal(size=2)
        f /= np.linalg.norm(f)
        b = np.r_[-f, 0.0]
        ours, ref = primal._inner_highs(W, b, objective), primal._inner_scipy(W, b, objective)
        assert (ours is None) == (ref is None)
        if ours is None:
            continue
        solved += 1
        scale = max(1.0, abs(ref[0]))
        assert ours[0] == pytest.approx(ref[0], rel=1e-9, abs=1e-12 * scale)
        assert np.allclose(W @ ours[1], b, atol=1e-9 * scale) and ours[1].min() >= -1e-12 * scale
        assert np.allclose(ours[2], ref[2], rtol=1e-7, atol=1e-9 * scale)
    assert solved >= 15


def _cvxpy_r(directions, lo, hi, s, objective, t):
    """``r*`` of the certificate's SOCP stated in cvxpy (``None`` when infeasible)."""
    cp = pytest.importorskip("cvxpy")
    N, L, A = certificate.linear_maps(directions, objective)
    scale = max(float(np.abs(np.r_[lo, hi]).max()), 1e-300)
    lo, hi = lo / scale, hi / scale
    tau, kappa, r = cp.Variable(4), cp.Variable(nonneg=True), cp.Variable()
    delta = s * A @ tau
    cons = [cp.sum(delta) == 1, tau >= kappa * lo, tau <= kappa * hi]
    cons += [cp.norm(Nq @ tau) + r <= t * delta[l] for Nq, l in zip(N, L)]
    prob = cp.Problem(cp.Maximize(r), cons)
    prob.solve(solver=cp.CLARABEL)
    return None if prob.status == "infeasible" else float(r.value)


@pytest.mark.parametrize("objective", ["total", "max"])
def test_certificate_socp_equals_cvxpy(objective):
    """``r*`` of the direct Clarabel program against the cvxpy statement, both orientations, several t."""
    rng = np.random.default_rng(9)
    compared = 0
    for _ in range(6):
        d, lo, hi = _quadruple(rng)
        for s in (1, -1):
            prog, _ = certificate._load(d, lo, hi, s, objective)
            for t in (1.2, 2.0, 5.0):
                ours = certificate._solve(prog, t)
                ref = _cvxpy_r(d, lo, hi, s, objective, t)
                if ref is None:
                    assert ours.status == "infeasible"
                    continue
                assert ours.status in ("optimal", "optimal_inaccurate")
                assert ours.r == pytest.approx(ref, abs=1e-6 * max(1.0, t))
                compared += 1
    assert compared >= 10
