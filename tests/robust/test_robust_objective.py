"""``objective: robust`` (docs/theory.md §5, issue 21 part 2): never above the nominal optimum, equal at δ = 0, and
its value is the exact worst case of its own box — checked with qhull over rebuilt wrenches, and no
sampled centre's box does better."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from optigrip.models.errors import InputError
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem
from tests.robust.test_robust_corners import ref_epsilon, ref_wrenches

HEX = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
EDGES = (1, 2, 4, 5)


def fc(**keys):
    return make_problem("force-closure", HEX, fingers=[{"edge": e} for e in EDGES], **keys)


def box_worst(V, G, lam, mu, edges, centre, delta):
    """min over every corner of the ±delta box (the reference, all 2^k corners by qhull)."""
    L = np.array([np.linalg.norm(np.subtract(V[(e + 1) % len(V)], V[e])) for e in edges])
    h = delta / L
    return min(ref_epsilon(ref_wrenches(V, G, lam, mu, edges, centre + np.where(np.array(b, bool), h, -h)))
               for b in itertools.product((0, 1), repeat=len(edges)))


@pytest.fixture(scope="module")
def nominal():
    return solve_problem(fc(placement_tolerance=0))


def test_robust_equals_nominal_at_zero_tolerance(nominal):
    r = solve_problem(fc(objective="robust", placement_tolerance=0))
    assert r.ok and r.objective.name == "robust_epsilon"
    assert r.objective.value == pytest.approx(nominal.objective.value, rel=1e-7)


def test_robust_value_is_its_boxs_exact_worst_case_and_no_sampled_centre_beats_it(nominal):
    p = fc(objective="robust", placement_tolerance=0.1)
    r = solve_problem(p)
    assert r.ok and r.objective.value < nominal.objective.value
    lam = 1.0 / p.polygon.radius_about(p.center)
    centre = np.array([f.at for f in r.fingers])
    assert box_worst(HEX, p.center, lam, 0.0, EDGES, centre, 0.1) == pytest.approx(r.objective.value, rel=1e-7)
    assert r.robustness.worst_case == pytest.approx(r.objective.value, rel=1e-7)  # the post-step agrees
    rng = np.random.default_rng(1)
    L = np.array([np.linalg.norm(np.subtract(HEX[(e + 1) % 6], HEX[e])) for e in EDGES])
    h = 0.1 / L
    tries = [box_worst(HEX, p.center, lam, 0.0, EDGES, h + rng.random(4) * (1 - 2 * h), 0.1) for _ in range(16)]
    tries += [box_worst(HEX, p.center, lam, 0.0, EDGES, np.clip(centre + rng.normal(0, 0.01, 4), h, 1 - h), 0.1)
              for _ in range(8)]
    assert max(tries) <= r.objective.value * (1 + 1e-9)


@pytest.mark.slow
def test_robust_value_falls_with_the_tolerance():
    values = [solve_problem(fc(objective="robust", placement_tolerance=d)).objective.value for d in (0.02, 0.2)]
    assert values[0] > values[1] > 0


def test_robust_parallel_jaw_and_its_limits():
    V = [[0, 0], [4, 0], [4, 1], [0, 1]]
    p = make_problem("friction-grasp", V, contacts=2, friction=0.5, fingers=[{"edge": 0}, {"edge": 2}],
                     objective="robust", placement_tolerance=0.2)
    r = solve_problem(p)
    assert r.ok
    lam = 1.0 / p.polygon.radius_about(p.center)
    centre = np.array([f.at for f in r.fingers])
    assert box_worst(V, p.center, lam, 0.5, [0, 2], centre, 0.2) == pytest.approx(r.objective.value, rel=1e-7)
    with pytest.raises(InputError, match="objective"):
        solve_problem(make_problem("friction-grasp", V, contacts=3, friction=0.5, objective="robust"))
    with pytest.raises(InputError, match="max_width"):
        solve_problem(make_problem("friction-grasp", V, contacts=2, friction=0.5, objective="robust", max_width=2))


def test_robust_result_draws_without_its_familys_record():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from optigrip.reporting.plots import extra_panels, grip

    p = make_problem("fourth-finger", HEX, objective="robust", placement_tolerance=0.2,
                     fingers=[{"edge": 1, "at": 0.5}, {"edge": 2, "at": 0.3}, {"edge": 4, "at": 0.5}, {"edge": 0}])
    r = solve_problem(p)
    assert r.ok and extra_panels(r) == ()
    fig, ax = plt.subplots()
    grip.draw(ax, p, r)
    bands = [ln for ln in ax.lines if ln.get_gid() == "tolerance-band"]
    plt.close(fig)
    assert len(bands) == 1  # only the free finger moves
