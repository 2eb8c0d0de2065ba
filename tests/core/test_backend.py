"""formulations core: the epigraph lift, compile-once caching, the solver registry and status mapping."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from optigrip.formulations import backend
from optigrip.formulations.backend import Instance, map_status
from optigrip.formulations.epigraph import Ratio, lift
from optigrip.models.closure import FingerLine, closure_lp, multisets, signed_dets_affine
from optigrip.models.errors import InputError
from tests.conftest import solver_params


def _max_min_nlp():
    """max over x in [0,1]^2 of min(1 - x0, x0 + p0 x1, (2 - x1)/p1): a piecewise-linear max-min."""
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 2)
    pieces = [Ratio(1 - x[0], ca.SX(1)), Ratio(x[0] + p[0] * x[1], ca.SX(1)), Ratio(2 - x[1], p[1])]
    return lift("test/maxmin", x, p, pieces, sense="max", x_names=("a", "b"), p_names=("c", "d"))


def _closed_form(c, d):
    # for c > 0 the best x1 is 1 unless (2 - 1)/d binds; brute force over a fine grid is the reference
    g = np.linspace(0, 1, 801)
    a, b = np.meshgrid(g, g)
    return np.max(np.minimum.reduce([1 - a, a + c * b, (2 - b) / d]))


@pytest.mark.parametrize("solver", solver_params(("ipopt", "sqpmethod", "slsqp")))
def test_epigraph_max_min_matches_grid(solver):
    nlp = _max_min_nlp()
    for c, d in [(1.0, 1.0), (0.5, 4.0), (0.2, 10.0)]:
        inst = Instance(p=np.array([c, d]), x0=np.array([0.5, 0.5, 0.0]),
                        lbx=np.array([0, 0, -10.0]), ubx=np.array([1, 1, 10.0]))
        sol = backend.solve(nlp, inst, solver)
        assert sol.status == "optimal"
        assert -sol.f == pytest.approx(_closed_form(c, d), abs=2e-3)


def test_min_max_sense():
    x, p = ca.SX.sym("x"), ca.SX.sym("p")
    nlp = lift("test/minmax", x, p, [Ratio(x, ca.SX(1)), Ratio(p - x, ca.SX(1))], sense="min",
               x_names=("x",), p_names=("p",))
    sol = backend.solve(nlp, Instance(np.array([3.0]), np.array([0.0, 0.0]), np.array([-5, -10.0]),
                                      np.array([5, 10.0])))
    assert sol.x[0] == pytest.approx(1.5, abs=1e-6) and sol.f == pytest.approx(1.5, abs=1e-6)


def test_compiled_once_per_structure():
    backend.CACHE.clear()
    before = backend.CACHE.builds
    nlp = _max_min_nlp()
    for c in np.linspace(0.1, 2, 20):
        backend.solve(nlp, Instance(np.array([c, 2.0]), np.zeros(3), np.array([0, 0, -10.0]), np.array([1, 1, 10.0])))
    assert backend.CACHE.builds - before == 1
    # a rebuilt NLP object with the same structure key reuses the compiled solver
    backend.solve(_max_min_nlp(), Instance(np.array([1.0, 2.0]), np.zeros(3), np.array([0, 0, -10.0]),
                                           np.array([1, 1, 10.0])))
    assert backend.CACHE.builds - before == 1


def test_unknown_solver_is_an_input_error():
    with pytest.raises(InputError) as info:
        backend.check_solver("no-such-solver")
    assert info.value.key == "solver.name" and "ipopt" in info.value.message


def test_status_vocabulary():
    """Only convergence is optimal; a relaxed stop, a local infeasibility and a limit are told apart."""
    assert map_status("ipopt", {"return_status": "Solve_Succeeded", "success": True}) == "optimal"
    assert map_status("ipopt", {"return_status": "Solved_To_Acceptable_Level", "success": True}) == "acceptable"
    assert map_status("ipopt", {"return_status": "Infeasible_Problem_Detected"}) == "locally_infeasible"
    assert map_status("ipopt", {"return_status": "Maximum_Iterations_Exceeded"}) == "iteration_limit"
    assert map_status("sqpmethod", {"return_status": "Search_Direction_Becomes_Too_Small"}) == "failed"
    assert map_status("slsqp", {"return_status": "Solve_Succeeded", "success": True}) == "optimal"


def test_attempts_run_in_order_until_one_is_optimal():
    from optigrip.formulations.plugins import Attempt, attempts

    declared = attempts("sqpmethod", {"max_iter": 3}, {"sqpmethod": {"max_iter": 200, "tol": 1}},
                        (Attempt("ipopt", {"ipopt": {"tol": 1e-12}}), Attempt("sqpmethod")))
    assert [a.solver for a in declared] == ["sqpmethod", "ipopt"]
    assert declared[0].options == {"max_iter": 3, "tol": 1}  # the user's options over the structure's


def test_infeasible_nlp_reports_local_infeasibility():
    x, p = ca.SX.sym("x"), ca.SX.sym("p")
    nlp = lift("test/infeasible", x, p, [Ratio(x, ca.SX(1))], sense="max", x_names=("x",), p_names=("p",),
               extra_g=[x * x], extra_lbg=[2.0], extra_ubg=[3.0])
    sol = backend.solve(nlp, Instance(np.array([0.0]), np.array([0.5, 0.0]), np.array([0, -5.0]),
                                      np.array([1, 5.0])))
    assert sol.status == "locally_infeasible" and not sol.ok  # an NLP solver proves nothing


def test_signed_dets_affine_matches_numpy_determinants():
    rng = np.random.default_rng(3)
    for _ in range(20):
        lines = [FingerLine(np.array([np.cos(a), np.sin(a)]), rng.normal(), rng.normal())
                 for a in rng.uniform(0, 2 * np.pi, 4)]
        lam = rng.uniform(0.2, 3)
        A, b = signed_dets_affine(lines, lam)
        at = rng.uniform(0, 1, 4)
        W = np.array([[*ln.direction, lam * ln.torque(t)] for ln, t in zip(lines, at)])
        direct = [(-1) ** m * np.linalg.det(np.delete(W, m, axis=0).T) for m in range(4)]
        assert np.allclose(A @ at + b, direct)


def test_closure_lp_against_sampling():
    rng = np.random.default_rng(5)
    agree = 0
    for _ in range(30):
        lines = [FingerLine(np.array([np.cos(a), np.sin(a)]), rng.normal(), rng.normal())
                 for a in rng.uniform(0, 2 * np.pi, 4)]
        test = closure_lp(lines)
        A, b = signed_dets_affine(lines)
        samples = rng.uniform(0, 1, (4000, 4)) @ A.T + b
        sampled = bool(np.any(np.all(samples > 1e-9, axis=1) | np.all(samples < -1e-9, axis=1)))
        if sampled:
            assert test.feasible  # sampling found closure, so the LP must too
        if test.feasible:
            d = A @ test.witness + b
            assert np.all(test.orientation * d > 0)
        agree += sampled == test.feasible
    assert agree >= 25  # sampling may miss thin feasible sets, never the other way round


def test_multisets_have_three_distinct_edges():
    ms = multisets(5)
    assert all(len(set(m)) >= 3 for m in ms)
    # C(5,4) with 4 distinct + 5 * C(4,2) with one pair doubled
    assert len(ms) == 5 + 5 * 6


def test_an_unlisted_status_is_failed_whatever_its_wording():
    """No guess from a substring: text that merely mentions infeasibility or a limit is not classified."""
    for raw in ("Some_New_Infeasible_Status", "Iteration_Limit_Maybe", "Almost_Acceptable"):
        assert map_status("ipopt", {"return_status": raw}) == "failed"
    assert map_status("sleqp", {"return_status": "whatever it says", "success": True}) == "optimal"


def test_an_unknown_status_reaches_the_solution_as_failed_with_its_raw_text():
    """A solver function returning a status nobody mapped: the solution is ``failed`` and keeps its words."""
    from optigrip.formulations.plugins import Termination

    class Stub:  # nlpsol's calling convention
        def __call__(self, *, x0, p, lbx, ubx, lbg, ubg):
            return {"x": np.asarray(x0, float), "f": 0.0, "g": np.zeros(len(lbg)), "lam_g": np.zeros(len(lbg))}

        def stats(self):
            return {"return_status": "Infeasible_Problem_Detected_Probably", "iter_count": 3}

    nlp = _max_min_nlp()
    sol = backend.run(Stub(), nlp, Instance(np.array([0.5, 1.0]), np.zeros(nlp.nx), np.zeros(nlp.nx),
                                            np.ones(nlp.nx)), "ipopt")
    assert sol.status is Termination.FAILED and sol.raw_status == "Infeasible_Problem_Detected_Probably"
    assert not sol.ok and sol.iterations == 3


def test_plugins_say_why_they_are_unavailable_and_their_version():
    from importlib.metadata import version

    from optigrip.formulations.plugins import Plugin, plugins

    ipopt = plugins()["ipopt"]
    assert ipopt.available() and ipopt.unavailable_reason() is None and ipopt.version() == version("casadi")
    assert plugins()["slsqp"].version() == version("scipy")
    ghost = Plugin("no_such_nlpsol_plugin")
    reason = ghost.unavailable_reason()
    assert not ghost.available() and "no_such_nlpsol_plugin" in reason and ca.__version__ in reason
    missing = Plugin("py-ghost", casadi=False, package="no_such_package_for_optigrip")
    assert not missing.available() and "no_such_package_for_optigrip" in missing.unavailable_reason()
    assert missing.version() is None
