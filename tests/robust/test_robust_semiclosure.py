"""``objective: robust`` on semiclosure (docs/theory.md §5): the robust worst-case total force is never below the
nominal optimum F, equals it at δ = 0, and is the exact worst case of its own box — by the dual vertices
at all 2^4 corners and by the primal LP over push directions (scipy's linprog, no project code); no sampled
centre's box does better (it is the minimum)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from optigrip.pipeline import solve_problem
from tests.conftest import make_problem
from tests.robust.test_robust_corners import ref_semiclosure_lp, ref_semiclosure_vertices, ref_wrenches

HEX = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
EDGES = (1, 2, 4, 5)
DELTA = 0.1


def semi(**keys):
    return make_problem("semiclosure", HEX, edges=list(EDGES), **keys)


def box_worst(centre, delta, every=True):
    """max F over the corners of the ±delta box (all 2^4, or only the two co-rotational ones)."""
    L = np.array([np.linalg.norm(np.subtract(HEX[(e + 1) % 6], HEX[e])) for e in EDGES])
    h = delta / L
    bits = itertools.product((0, 1), repeat=4) if every else [(0,) * 4, (1,) * 4]
    G = semi().center
    return max(ref_semiclosure_vertices(ref_wrenches(HEX, G, 1.0, 0.0, EDGES, centre + np.where(np.array(b, bool), h, -h)))
               for b in bits)


@pytest.fixture(scope="module")
def nominal():
    return solve_problem(semi(placement_tolerance=0))


@pytest.fixture(scope="module")
def robust():
    return solve_problem(semi(objective="robust", placement_tolerance=DELTA))


def test_robust_semiclosure_equals_nominal_at_zero_tolerance(nominal):
    r = solve_problem(semi(objective="robust", placement_tolerance=0))
    assert r.ok and r.objective.name == "robust_worst_case_total_force" and r.check.agrees
    assert r.objective.value == pytest.approx(nominal.objective.value, rel=1e-7)


def test_robust_semiclosure_is_its_boxs_exact_worst_case_and_not_below_nominal(nominal, robust):
    r = robust
    assert r.ok and r.check.agrees and r.objective.sense == "min"
    assert r.objective.value >= nominal.objective.value * (1 - 1e-9)
    centre = np.array([f.at for f in r.fingers])
    assert box_worst(centre, DELTA) == pytest.approx(r.objective.value, rel=1e-7)  # all 16 corners
    assert r.robustness.worst_case == pytest.approx(r.objective.value, rel=1e-7)  # the post-step agrees
    assert r.check.details["lower"] <= r.objective.value * (1 + 1e-7)


def test_no_sampled_centre_has_a_smaller_worst_case(robust):
    L = np.array([np.linalg.norm(np.subtract(HEX[(e + 1) % 6], HEX[e])) for e in EDGES])
    h = DELTA / L
    rng = np.random.default_rng(3)
    centre = np.array([f.at for f in robust.fingers])
    tries = [box_worst(h + rng.random(4) * (1 - 2 * h), DELTA, every=False) for _ in range(10)]
    tries += [box_worst(np.clip(centre + rng.normal(0, 0.01, 4), h, 1 - h), DELTA, every=False) for _ in range(10)]
    assert min(tries) >= robust.objective.value * (1 - 1e-9)


def test_flat_nominal_optimum_loses_semiclosure_under_any_placement_error(nominal):
    """The nominal optimum pushes through G (zero torques, a flat grip): sliding every finger the same way
    gives every torque one sign, so no finger forces balance a push — F is infinite at that corner."""
    assert all(abs(f.torque) < 1e-9 for f in nominal.fingers)
    r = solve_problem(semi(placement_tolerance=1e-3))
    assert r.robustness.worst_case is None and r.robustness.relative_loss == 1.0
    corner = np.array(r.robustness.corner_at)
    W = ref_wrenches(HEX, semi().center, 1.0, 0.0, EDGES, corner)
    assert ref_semiclosure_lp(W, directions=4) == np.inf


@pytest.mark.slow
def test_robust_semiclosure_matches_the_primal_lp_at_both_corners(robust):
    L = np.array([np.linalg.norm(np.subtract(HEX[(e + 1) % 6], HEX[e])) for e in EDGES])
    h = DELTA / L
    centre = np.array([f.at for f in robust.fingers])
    G = semi().center
    lp = max(ref_semiclosure_lp(ref_wrenches(HEX, G, 1.0, 0.0, EDGES, c), directions=720)
             for c in (centre - h, centre + h))
    assert lp == pytest.approx(robust.objective.value, rel=1e-4)  # sampled pushes: from below, dense


@pytest.mark.slow
def test_robust_semiclosure_search_is_not_below_the_nominal_search():
    n = solve_problem(make_problem("semiclosure", HEX, placement_tolerance=0))
    r = solve_problem(make_problem("semiclosure", HEX, objective="robust", placement_tolerance=DELTA))
    assert r.ok and r.check.agrees
    assert r.objective.value >= n.objective.value * (1 - 1e-9)


def test_compile_shows_the_robust_two_corner_nlp():
    """``optigrip compile`` of a robust problem shows the robust NLP, not the nominal one (it used to fail
    for semiclosure: the nominal NLP has no 'robust' objective)."""
    from optigrip.backends import nlps

    (structure, inst), = nlps(semi(objective="robust", placement_tolerance=DELTA))
    assert structure.key == "robust/semiclosure-total" and len(inst.x0) == 5
    assert np.all(inst.lbx[:4] <= inst.x0[:4]) and np.all(inst.x0[:4] <= inst.ubx[:4])
