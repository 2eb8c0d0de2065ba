"""Paper 001's worked examples (Section IV) reproduced to its four digits, through the bundled problems."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from optigrip.formulations.force_closure.proposition3 import enumerate_case
from tests.conftest import PROBLEMS_DIR, solve_file, solver_params

# Paper 001, Section IV tables and "Procedure" lines.
CASE1 = dict(file="fourth-finger-case1.yaml", case=1, R_fc=(None, -1.7568), Q_f=0.1826, Q_f_side="f1f3",
             C_name="C23", C=0.4612, tau4=-2.4630, Q=0.0383)
CASE3 = dict(file="fourth-finger-case3.yaml", case=3, R_fc=(-2.8409, -0.4430), Q_f=0.4665, Q_f_side="f1f4",
             C_name="C12", C=0.1826, tau4=-0.9386, Q=0.1674)


def _digits4(x, paper) -> bool:
    """Equal to the paper's four decimals within one unit of the last digit (its inputs — angles,
    torques, ranges — are themselves rounded to four decimals)."""
    if paper is None or x is None:
        return paper is None and x is None
    return abs(x - paper) <= 1.0e-4 + 1e-12


@pytest.mark.parametrize("solver", solver_params())
@pytest.mark.parametrize("paper", [CASE1, CASE3], ids=["case1", "case3"])
def test_paper_table(paper, solver):
    _, res = solve_file(paper["file"], solver)
    d = res.to_dict()
    chk = d["check"]
    assert res.ok and d["status"] == "optimal" and chk["agrees"] and d["expect"]["met"]
    assert chk["case"] == paper["case"]
    assert all(_digits4(x, p) for x, p in zip((chk["R_fc"]["lower"], chk["R_fc"]["upper"]), paper["R_fc"]))
    assert _digits4(chk["Q_f"], paper["Q_f"]) and chk["Q_f_side"] == paper["Q_f_side"]
    assert chk["C"] == paper["C_name"] and _digits4(chk[paper["C_name"]], paper["C"])
    for q in (d["objective"]["value"], chk["value"], chk["qhull"]):
        assert round(q, 4) == paper["Q"]
    # the NLP's and Proposition 3's fourth torque
    assert abs(d["fingers"][3]["torque"] - chk["tau_opt"]) < 1e-5
    if paper is CASE1:
        assert _digits4(chk["tau_opt"], paper["tau4"])
        assert chk["tau_opt_unclipped"] is None and chk["R_fc"]["lower"] is None  # at the unbounded end
    else:  # see test_case3_tau_within_input_rounding
        assert abs(chk["tau_opt"] - paper["tau4"]) < 1.5e-4


def test_case3_procedure_lines():
    """Case 3, steps 5-8: D1(τ') = 0.3686, D2 = D3 = 0.1674 at τ'; ∂D3/∂τ4 = 0 at 1.1537 ∉ R_fc."""
    e = enumerate_case([0.0, 2.7744, 1.5708], [0.2, 1.0, 0.4], 4.1123, (-2.4630, -0.1609))
    (accepted,) = [c for c in e.candidates if c[3]]
    assert accepted[0] == "D2=D3" and accepted[1] == e.tau_opt
    stationary = [c for c in e.candidates if c[0] == "dD3/dtau=0"]
    assert len(stationary) == 1 and _digits4(stationary[0][1], 1.1537) and not stationary[0][3]
    # distances recomputed here with numpy (plane through three wrenches)
    w = {1: (0.0, 0.2), 2: (2.7744, 1.0), 3: (1.5708, 0.4), 4: (4.1123, e.tau_opt)}
    W = {k: np.array([math.cos(a), math.sin(a), t]) for k, (a, t) in w.items()}

    def D(rho):  # face through the two other fixed wrenches and w4
        a, b, c = (W[k] for k in (1, 2, 3, 4) if k != rho)
        n = np.cross(b - a, c - a)
        return abs(n @ a) / np.linalg.norm(n)

    assert _digits4(D(1), 0.3686)
    assert _digits4(D(2), 0.1674) and abs(D(2) - D(3)) < 1e-9

def test_case3_tau_within_input_rounding():
    """The paper's τ4 = −0.9386 vs −0.93871 here: the inputs are rounded to 4 decimals, and over that
    rounding box τ4opt spans [−0.93882, −0.93860], which reaches the paper's rounding interval
    [−0.93865, −0.93855]."""
    taus = []
    for d in itertools.product((-5e-5, 5e-5), repeat=4):
        e = enumerate_case([d[0], 2.7744 + d[1], 1.5708 + d[2]], [0.2, 1.0, 0.4], 4.1123 + d[3], (-2.4630, -0.1609))
        taus.append(e.tau_opt)
    assert min(taus) <= -0.9386 + 5e-5 and max(taus) >= -0.9386 - 5e-5
    assert max(taus) - min(taus) < 5e-4


def test_raw_form_result_shape():
    """docs/theory.md §4: raw-form fingers carry angle + torque and null geometry; plot data in the top level."""
    problem, res = solve_file(CASE1["file"])
    d = res.to_dict()
    for f, w in zip(d["fingers"], [*problem.spec.wrenches, problem.spec.free]):
        assert f["edge"] is None and f["at"] is None and f["point"] is None and f["direction"] is None
        assert f["angle"] == w.angle
    assert [f["torque"] for f in d["fingers"][:3]] == [-0.2, 0.5, 1.0]
    assert d["free_finger"] == 3
    assert [d["torque_range"]["lower"], d["torque_range"]["upper"]] == pytest.approx([-2.4630, -0.1609])
    assert d["R_fc"]["lower"] is None and d["R_fc"]["upper"] == pytest.approx(-1.7568, abs=1e-4)  # (−∞, −1.7568]
    assert d["tau_opt"] == pytest.approx(-2.4630)
    W = np.array(d["wrenches"])
    assert W.shape == (4, 3) and np.allclose(W[:, 2], [f["torque"] for f in d["fingers"]])
    beta = np.array([f["force"] for f in d["fingers"]])
    assert np.all(beta > 0) and abs(beta.sum() - 1) < 1e-9 and np.allclose(beta @ W, 0, atol=1e-9)


@pytest.mark.parametrize("file", sorted(p.name for p in PROBLEMS_DIR.glob("fo*-*.yaml")))
def test_bundled_problem_checked(file):
    problem, res = solve_file(file)
    assert res.ok and res.status == "optimal" and res.check.agrees
    assert res.solver.solves >= 1 and res.solver.name == "ipopt"


def test_paper_q_omits_the_fixed_face():
    """Proposition 3's Q(τ4) is the minimum over the three faces through ω4; the face ω1ω2ω3 is a face
    of the tetrahedron too.  On the bundled hexagon problem it is the binding one: ε = D_123."""
    _, res = solve_file("fourth-finger-hexagon.yaml")
    W = np.array(res.extras.wrenches)

    def D(idx):
        a, b, c = W[list(idx)]
        n = np.cross(b - a, c - a)
        return abs(n @ a) / np.linalg.norm(n)

    through_w4 = min(D(i) for i in [(1, 2, 3), (0, 2, 3), (0, 1, 3)])
    assert abs(res.objective.value - D((0, 1, 2))) < 1e-6 < through_w4 - res.objective.value
    assert res.check.agrees and abs(res.check.details["D_fixed_face"] - res.objective.value) < 1e-6
