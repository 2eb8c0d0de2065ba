"""The force-closure and jaw certificates call Clarabel directly (issue 24 §1): against the same programs
stated in cvxpy (the statement they replaced, kept here), on real edge quadruples and jaw pairs, the
bisection brackets agree.  cvxpy is a test-only extra: without it these comparisons do not run."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.force_closure import certificate as fc_cert
from optigrip.formulations.force_closure import grip as fc_grip
from optigrip.formulations.friction import certificate as fr_cert
from optigrip.formulations.friction.geometry import contact, make_grip
from optigrip.models.polygon import Polygon
from tests.conftest import HEXAGON, TRIANGLE, make_problem, regular_polygon

cp = pytest.importorskip("cvxpy")


def cvxpy_face_level_test(N0, N1, D0, D1, lo, hi, s, extra=()):
    """The certificates' level test as cvxpy states it (the code the direct Clarabel program replaced)."""
    at, delta, t = cp.Variable(len(lo)), cp.Variable(), cp.Parameter(nonneg=True)
    cons = [at >= lo, at <= hi, delta <= 1.0]
    cons += [t * cp.norm(N0[m] + N1[m] @ at) + delta <= s * (D0[m] + D1[m] @ at) for m in range(len(N0))]
    cons += [cp.norm(c.b[1:] - c.A[1:] @ at) <= c.b[0] - c.A[0] @ at for c in extra]
    prob = cp.Problem(cp.Maximize(delta), cons)

    def feasible(value):
        t.value = value
        try:
            prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return None
        if prob.status in ("optimal", "optimal_inaccurate") and delta.value is not None \
                and delta.value >= (1e-9 if value == 0.0 else 0.0):
            return np.clip(np.asarray(at.value, dtype=float), lo, hi)
        return None

    return feasible


QUADRUPLES = [(HEXAGON, (0, 1, 3, 4)), (HEXAGON, (0, 2, 3, 5)), (HEXAGON, (0, 1, 2, 3)),
              (regular_polygon(5, 2.0), (0, 1, 2, 4)), (regular_polygon(8, 3.0, phase=0.3), (0, 2, 4, 6))]


def _cases(n):
    """The first case in the default tier, the rest in the slow one (cvxpy's canonicalisation is slow)."""
    return [pytest.param(i, marks=() if i == 0 else pytest.mark.slow) for i in range(n)]


@pytest.mark.parametrize("case", _cases(len(QUADRUPLES)))
def test_force_closure_bracket_equals_the_cvxpy_statement(case, monkeypatch):
    vertices, edges = QUADRUPLES[case]
    problem = make_problem("force-closure", vertices, torque_weight=1.0, fingers=[{"edge": e} for e in edges])
    fingers = fc_grip.from_problem(problem)
    ours = fc_cert.certify(fingers.lines, fingers.torque_weight)
    monkeypatch.setattr(fc_cert, "face_level_test", cvxpy_face_level_test)
    ref = fc_cert.certify(fingers.lines, fingers.torque_weight)
    assert (ours.lower is None) == (ref.lower is None)
    if ref.lower is None:
        assert case == 2  # three consecutive hexagon edges and one more: checked infeasible by both
        return
    kappa = fingers.epsilon_scale
    assert ours.orientation == ref.orientation
    assert abs(ours.lower - ref.lower) <= 1e-7 * kappa and abs(ours.upper - ref.upper) <= 1e-7 * kappa
    assert ours.lower <= ours.witness_epsilon * (1 + 1e-9) + 1e-12


#: (part, edges, μ, jaw opening): free, binding (the unlimited optimum is 1.902 and 2.162 wide), and
#: excluding every closing grip; the first ones close, the triangle's adjacent pair at μ = 0.4 does not.
JAWS = [(regular_polygon(5, 1.0), (0, 2), 0.5, None), (regular_polygon(5, 1.0), (0, 2), 0.5, 1.85),
        (TRIANGLE, (0, 1), 0.8, 2.1), (HEXAGON, (0, 3), 0.3, 2.9), (TRIANGLE, (0, 2), 0.4, None)]
FEASIBLE = (True, True, True, False, False)


@pytest.mark.parametrize("case", _cases(len(JAWS)))
def test_jaw_bracket_equals_the_cvxpy_statement(case, monkeypatch):
    vertices, edges, mu, width = JAWS[case]
    poly = Polygon.from_vertices(np.asarray(vertices, float))
    center = poly.centroid
    grip = make_grip([contact(poly, e, 0.0) for e in edges], mu, 1.0, center)
    ours = fr_cert.certify_pair(grip, width)
    monkeypatch.setattr(fr_cert, "face_level_test", cvxpy_face_level_test)
    ref = fr_cert.certify_pair(grip, width)
    assert (ours["lower"] is not None) == (ref["lower"] is not None) == FEASIBLE[case]
    assert ours["orientation"] == ref["orientation"]
    if FEASIBLE[case]:
        scale = max(1.0, ref["upper"])
        assert abs(ours["lower"] - ref["lower"]) <= 1e-7 * scale and abs(ours["upper"] - ref["upper"]) <= 1e-7 * scale
        if width is not None:  # the witness respects the jaw's opening
            p = grip.points(ours["witness"])
            assert np.linalg.norm(p[0] - p[1]) <= width * (1 + 1e-7)
