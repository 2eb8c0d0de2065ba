"""Tolerances relative to the problem's own scale (issue 8, items 2–5): the reproducers, each as a test.

References are closed forms (the unit square's ε = λ/2), dense sampling of ε with plane distances in
plain numpy (not qhull, not the NLP's faces), or exact geometry — never optigrip's own answer.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from optigrip.formulations.force_closure.proposition3 import enumerate_case
from optigrip.models.spec import parse_problem
from tests.conftest import ROOT, solved

SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]
FREE4 = [{"edge": 0}, {"edge": 1}, {"edge": 2}, {"edge": 3}]
CASE3 = {"wrenches": [{"angle": 0.0, "torque": 0.2}, {"angle": 2.7744, "torque": 1.0},
                      {"angle": 1.5708, "torque": 0.4}],
         "free": {"angle": 4.1123, "torque_range": [-2.4630, -0.1609]}}
HEXAGON = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]


def plane_epsilon(w) -> float:
    """ε of four wrenches by plane distances: the signed distance to the nearest face (plain numpy).

    Each face's normal is turned away from the opposite vertex; the origin's signed distance inside
    is then ``n·a / ‖n‖`` (positive for every face exactly when the origin is inside).
    """
    w = np.asarray(w, dtype=float)
    d = []
    for m in range(4):
        a, b, c = w[[k for k in range(4) if k != m]]
        n = np.cross(b - a, c - a)
        if np.dot(n, w[m] - a) > 0:
            n = -n
        d.append(float(np.dot(n, a)) / float(np.linalg.norm(n)))
    return min(d)


def raw_wrenches(spec, tau4, lam):
    rows = [(math.cos(x["angle"]), math.sin(x["angle"]), lam * x["torque"]) for x in spec["wrenches"]]
    a = spec["free"]["angle"]
    return rows + [(math.cos(a), math.sin(a), lam * tau4)]


def dense_raw(spec, lam, k=4001):
    """max ε over the free finger's range: a dense grid, then a bounded scalar search around its best."""
    lo, hi = spec["free"]["torque_range"]
    grid = np.linspace(lo, hi, k)
    vals = [plane_epsilon(raw_wrenches(spec, t, lam)) for t in grid]
    i = int(np.argmax(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, k - 1)]
    res = minimize_scalar(lambda t: -plane_epsilon(raw_wrenches(spec, t, lam)), bounds=(a, b), method="bounded",
                          options={"xatol": 1e-13 * (1 + abs(a))})
    return max(vals[i], -res.fun)


# --- item 3: small torque weights -----------------------------------------------------------------
@pytest.mark.parametrize("lam", [1e-6, 1e-7, 1e-8, 1e-9, 1e-12])
def test_unit_square_small_torque_weight(lam):
    """Four free fingers on the unit square: ε = λ/2 (to O(λ²)) at fractions (0, 1, 0, 1) or the mirror."""
    res = solved("force-closure", SQUARE, fingers=FREE4, torque_weight=lam)
    assert res.status == "optimal" and res.check.agrees
    assert res.objective.value == pytest.approx(lam / 2, rel=1e-7)
    # the certificate's bracket is relative too: it contains λ/2
    lower, upper = res.check.lower, res.check.upper
    assert lower <= lam / 2 * (1 + 1e-9) and upper >= lam / 2 * (1 - 1e-9) and upper - lower <= 1e-6 * lam


# --- item 5: large torques --------------------------------------------------------------------------
@pytest.mark.parametrize("lam", [1000.0, 30.0])
def test_case3_large_torque_weight(lam):
    """Case 3 with λ = 1000: NLP 0.22915470 = qhull, and Proposition 3 now finds it (agrees)."""
    res = solved("fourth-finger", torque_weight=lam, **CASE3)
    ref = dense_raw(CASE3, lam)
    assert res.status == "optimal" and res.check.agrees and res.ok
    assert res.objective.value == pytest.approx(ref, rel=1e-6)
    assert res.check.value == pytest.approx(ref, rel=1e-6)
    if lam == 1000.0:
        assert res.objective.value == pytest.approx(0.22915470, abs=1e-8)


@settings(max_examples=8, deadline=None)
@given(exponent=st.floats(-9, 3))
def test_proposition3_any_torque_weight(exponent):
    """Proposition 3 on the paper's Case 3 for λ from 1e-9 to 1e3 matches dense plane sampling."""
    lam = 10.0 ** exponent
    w = CASE3["wrenches"]
    e = enumerate_case([x["angle"] for x in w], [x["torque"] for x in w], CASE3["free"]["angle"],
                       CASE3["free"]["torque_range"], lam)
    ref = dense_raw(CASE3, lam, 401)
    assert e.feasible and e.Q >= ref * (1 - 1e-6)  # the sampled grid cannot beat the analytic optimum
    assert e.Q <= ref * (1 + 1e-7)  # and the refined grid reaches it


# --- ε near zero ------------------------------------------------------------------------------------
def test_near_boundary_grasp_is_force_closure():
    """A grasp with ε = 1e-9 (relative to κ = 1): force closure, optimal, and its check agrees.

    The free finger's range is a sliver just inside R_fc's upper end of Case 3 (τ = −0.4430579…);
    the reference is the plane-distance ε at the range's inner end, where it is largest.
    """
    e = enumerate_case([0.0, 2.7744, 1.5708], [0.2, 1.0, 0.4], 4.1123, (-2.4630, -0.1609))
    end = e.R_fc[1]
    slope = (plane_epsilon(raw_wrenches(CASE3, end - 1e-6, 1.0)) - 0.0) / 1e-6
    delta = 1e-9 / slope
    spec = {**CASE3, "free": {"angle": 4.1123, "torque_range": [end - 2 * delta, end - delta]}}
    ref = plane_epsilon(raw_wrenches(spec, end - 2 * delta, 1.0))
    assert 3e-10 < ref < 3e-9
    res = solved("fourth-finger", **spec)
    assert res.status == "optimal" and res.check.agrees, res.check
    # Proposition 3 is analytic: it finds the sliver's optimum to high relative accuracy
    assert res.check.value == pytest.approx(ref, rel=1e-6)
    # the NLP is accurate to ~1e-8 of κ = 1 (Ipopt's tolerance on ε/κ): a positive ε, never above the max
    assert 0.0 < res.objective.value <= ref * (1 + 1e-6) and abs(res.objective.value - ref) <= 1e-8


# --- item 2: centre of mass far from the origin ------------------------------------------------------
def test_fourth_finger_hexagon_translated():
    """The bundled hexagon moved by 1e5 keeps ε = 0.0933392 (was 0.0933531)."""
    fingers = [{"edge": 0, "at": 0.3}, {"edge": 2, "at": 0.5}, {"edge": 4, "at": 0.6}, {"edge": 3}]
    base = solved("fourth-finger", HEXAGON, fingers=fingers, torque_weight=1.0).objective.value
    moved = solved("fourth-finger", np.array(HEXAGON) + 1e5, fingers=fingers, torque_weight=1.0)
    assert moved.check.agrees
    assert moved.objective.value == pytest.approx(base, rel=1e-8)
    assert moved.objective.value == pytest.approx(0.0933392, abs=5e-8)


def test_semiclosure_triangle_translated():
    """The semiclosure triangle of item 2 moved by (1e4, −3e4): 53.63756 both times (was 53.62410)."""
    v = np.array([[1.376856, -1.614314], [1.702022, -1.130221], [1.711902, 2.328444]])
    base = solved("semiclosure", v, edges=[0, 2, 1, 0]).objective.value
    moved = solved("semiclosure", v + [1e4, -3e4], edges=[0, 2, 1, 0]).objective.value
    assert base == pytest.approx(53.63756, rel=1e-6)
    assert moved == pytest.approx(base, rel=1e-7)


# --- item 4: validation closeness tests ----------------------------------------------------------------
def _bundled_polygons():
    out = []
    for path in sorted((ROOT / "problems").glob("*.yaml")):
        data = yaml.safe_load(Path(path).read_text())
        if isinstance(data.get("object"), dict) and "vertices" in data["object"]:
            out.append(pytest.param(data, id=path.stem))
    return out


@pytest.mark.parametrize("data", _bundled_polygons())
@pytest.mark.parametrize("how", ["scale 1e-9", "translate 1e6", "scale 1e9"])
def test_bundled_polygons_valid_at_any_scale(data, how):
    """Every bundled polygon scaled by 1e-9 / 1e9 or moved by 1e6 is still a valid part (no "repeats")."""
    v = np.array(data["object"]["vertices"], dtype=float)
    g = data["object"].get("center_of_mass")
    g = None if g is None else np.array(g, dtype=float)
    if how.startswith("scale"):
        f = float(how.split()[1])
        v, g = v * f, None if g is None else g * f
    else:
        v, g = v + 1e6, None if g is None else g + 1e6
    obj = {"vertices": v.tolist(), **({} if g is None else {"center_of_mass": g.tolist()})}
    lengths = {"margin": data["margin"] * f} if how.startswith("scale") and "margin" in data else {}  # a length too
    problem = parse_problem({**data, **lengths, "object": obj})
    assert problem.polygon.n == len(v)
    assert np.allclose(problem.polygon.vertices, v, rtol=0, atol=0)
