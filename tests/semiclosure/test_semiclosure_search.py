"""Semiclosure search: the certified pruned search against the exhaustive one, the bounds against dense
sampling and the primal LP game, the margin and G-outside cases, and invariance under rigid motions,
scaling, reversal, cyclic shifts and reordering (hypothesis)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from optigrip.formulations.semiclosure import bounds, closed_form, primal, pruned
from optigrip.models.closure import multisets
from optigrip.models.errors import InputError
from optigrip.models.polygon import Polygon
from optigrip.pipeline import Settings, solve_problem
from tests.conftest import make_problem, solved

FAST = Settings(top=1, progress=False)
EXHAUSTIVE = Settings(top=1, progress=False, exhaustive=True)


def regular(n, phase=0.1):
    a = phase + 2 * np.pi * np.arange(n) / n
    return np.c_[np.cos(a), np.sin(a)]


def random_round(n, seed):
    """A random convex n-gon: jittered angles and radii (every gap well below pi)."""
    rng = np.random.default_rng(seed)
    a = 2 * np.pi * (np.arange(n) + rng.uniform(-0.35, 0.35, n)) / n + rng.uniform(0, 2 * np.pi)
    r = 1 + 0.1 * rng.uniform(-1, 1, n)
    return np.c_[r * np.cos(a), r * np.sin(a)]


def elongated(n, seed):
    return random_round(n, seed) * [3.0, 1.0]


def _solve(v, objective, how=FAST, **keys):
    r = solved("semiclosure", v, how, objective=objective, **keys)
    assert r.status == "optimal", (r.status, r.check.details)
    return r


# --- the two bugs ---------------------------------------------------------------------------------
def test_margin_ruling_out_the_short_edges_is_infeasible_not_a_crash():
    """10 x 1 rectangle, margin 0.6: only the two long (antiparallel) edges keep room, and two opposite
    normals cannot balance a sideways force: infeasible, proven by the margin rule."""
    r = solve_problem(make_problem("semiclosure", [[0, 0], [10, 0], [10, 1], [0, 1]], margin=0.6), FAST)
    assert r.status == "infeasible" and r.check.agrees and r.ok
    assert r.check.details["admissible_edges"] == [0, 2]


def test_margin_ruling_out_every_edge_is_an_input_error():
    """Issue 18: a margin that leaves no room on any edge is no search ("infeasible", exit 0) but an input
    error saying the allowed range: here up to half the longest edge, 10 / 2."""
    with pytest.raises(InputError) as info:
        make_problem("semiclosure", [[0, 0], [10, 0], [10, 1], [0, 1]], margin=5.5)
    assert info.value.key == "margin" and "≤ 5" in info.value.message
    r = solve_problem(make_problem("semiclosure", [[0, 0], [10, 0], [10, 1], [0, 1]], margin=5.0), FAST)
    assert r.check.agrees  # at the bound each long edge keeps one point: a real search


def test_margin_ruling_out_some_edges_solves_on_the_others():
    """A margin that removes the short edges of an elongated octagon: the search over the remaining
    edges equals the exhaustive one, and no finger sits on a removed edge."""
    v = regular(8, 0.0) * [3.0, 1.0]
    poly_len = np.linalg.norm(np.roll(v, -1, 0) - v, axis=1)
    margin = 0.5 * 0.5 * (poly_len.min() + np.sort(poly_len)[-1])
    short = {i for i, ln in enumerate(poly_len) if ln < 2 * margin}
    assert short and len(short) < 6
    for objective in ("total", "max"):
        a = _solve(v, objective, margin=float(margin))
        b = _solve(v, objective, EXHAUSTIVE, margin=float(margin))
        assert a.check.agrees and b.check.agrees
        assert a.objective.value == pytest.approx(b.objective.value, rel=1e-7)
        assert not short & {f.edge for f in a.fingers}


def test_G_outside_the_triangle_is_refused_and_off_side_projections_use_the_bound():
    """Issue 8 item 7: G = (5, 5) on the triangle (0,0), (2,0), (1,1.7) lies outside the part's hull, which
    is now an input error (issue 11). Inside an obtuse triangle, G can still project off a side: there the
    closed form 1/sin(α_min/2) is only a lower bound, and the answer rests on the certificate and game."""
    from optigrip.models.errors import InputError

    with pytest.raises(InputError) as err:
        _solve([[0, 0], [2, 0], [1, 1.7]], "total", object={"center_of_mass": [5.0, 5.0]})
    assert err.value.key == "object.center_of_mass"
    v, g = [[0, 0], [10, 0], [1, 1]], [8.0, 0.2]  # obtuse at (1, 1); G projects beyond it on side 2
    assert not closed_form.is_optimum(v, g)
    r = _solve(v, "total", object={"center_of_mass": g})
    assert r.check.agrees, r.check.details
    alpha = min(closed_form.triangle_angles(np.array(v, dtype=float)))
    assert r.check.details["closed_form"] == pytest.approx(1 / np.sin(alpha / 2), rel=1e-12)
    assert r.objective.value >= r.check.details["closed_form"] * (1 - 1e-9)


def test_closed_form_hypothesis_holds_for_acute_triangles_with_G_inside():
    rng = np.random.default_rng(3)
    for _ in range(20):
        v = rng.uniform(-1, 1, (3, 2))
        if closed_form.triangle_angles(v).max() >= np.pi / 2 - 1e-3:
            continue
        w = rng.dirichlet(np.ones(3))
        assert closed_form.is_optimum(v, w @ v)


@pytest.mark.slow
def test_concave_part_with_G_outside_pruned_equals_exhaustive():
    """A C-shaped part whose centroid lies in the notch (inside the hull, outside the part)."""
    v = [[0, 0], [4, 0], [4, 1], [1, 1], [1, 2], [4, 2], [4, 3], [0, 3]]
    poly = Polygon.from_vertices(v)
    G = [2.5, 1.5]
    assert not poly.contains(G)
    for objective in ("total", "max"):
        a = _solve(v, objective, object={"center_of_mass": G})
        b = _solve(v, objective, EXHAUSTIVE, object={"center_of_mass": G})
        assert a.check.agrees and b.check.agrees, (a.check.details, b.check.details)
        assert a.objective.value == pytest.approx(b.objective.value, rel=1e-7)


def test_concave_part_with_G_outside_is_certified():
    """The same C-shape, pruned search only: a certified answer with the search's proof."""
    v = [[0, 0], [4, 0], [4, 1], [1, 1], [1, 2], [4, 2], [4, 3], [0, 3]]
    r = _solve(v, "total", object={"center_of_mass": [2.5, 1.5]})
    assert r.check.agrees, r.check.details
    assert r.search.pruned_by_bound + r.search.solved == r.search.candidates
    assert r.check.details["search"]["unproven"] == []


# --- bounds against dense sampling and the primal LP game -----------------------------------------
@pytest.mark.parametrize("objective", ["total", "max"])
def test_bounds_never_exceed_achieved_values(objective):
    """For random quadruples and torque boxes: F0 <= box bound <= cell bound <= the value of every
    sampled grip (by the docs/theory.md §3 formulas) and of a few grips priced by the primal game (LPs)."""
    rng = np.random.default_rng(7)
    checked = 0
    for trial in range(24):
        ang = np.pi / 2 * np.arange(4) + rng.uniform(-0.7, 0.7, 4)
        d = np.c_[np.cos(ang), np.sin(ang)]
        tau0, tau1 = rng.uniform(-1, 1, 4), rng.uniform(-1.5, 1.5, 4)
        flo, fhi = np.zeros(4), np.ones(4)
        a, b = tau0, tau0 + tau1
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        f0, _ = bounds.f0(d[None], objective)
        box, _ = bounds.box_bound(d[None], lo[None], hi[None], objective)
        cell, _ = bounds.cell_bound(d[None], tau0[None], tau1[None], flo[None], fhi[None], objective, 2)
        if np.isfinite(f0[0]):
            assert f0[0] <= box[0] * (1 + 1e-12)
        assert box[0] <= cell[0] * (1 + 1e-12)
        at = rng.uniform(0, 1, (20000, 4))
        vals = bounds.game_values(np.broadcast_to(d, (len(at), 4, 2)), tau0 + at * tau1, objective)
        finite = np.isfinite(vals)
        if finite.any():
            assert vals[finite].min() >= cell[0] * (1 - 1e-9)
            if trial % 4 == 0:  # the grip sampled best, priced by the primal game (LPs, another route)
                x = at[finite][np.argmin(vals[finite])]
                assert primal.game(list(d), tau0 + x * tau1, objective).value >= cell[0] * (1 - 1e-7)
            checked += 1
    assert checked >= 12


@pytest.mark.parametrize("objective", ["total", "max"])
def test_f0_against_dense_directions(objective):
    """``F0 = 1 / min_u g(u)`` (g = max or sum of (d.u)+) against 40 000 sampled unit u: the closed form is
    never below the sampled value and within the sampling error above it."""
    rng = np.random.default_rng(2)
    a = rng.uniform(0, 2 * np.pi, (40, 4))
    d = np.stack([np.cos(a), np.sin(a)], -1)
    val, _ = bounds.f0(d, objective)
    u = np.linspace(0, 2 * np.pi, 40001)
    U = np.c_[np.cos(u), np.sin(u)]
    for k in range(len(d)):
        dots = np.maximum(d[k] @ U.T, 0)
        g = (dots.max(0) if objective == "total" else dots.sum(0)).min()
        if g <= 1e-9:
            assert np.isinf(val[k])
        else:
            assert 1 / g <= val[k] * (1 + 1e-12)
            if 1 / g < 10:  # away from a half-plane the sampling error is small
                assert val[k] <= (1 / g) * (1 + 1e-3)


def test_quadruple_array_is_the_multisets():
    for m in (3, 4, 7):
        assert (pruned.quadruple_array(m) == np.array(multisets(m, 4, 3))).all()


# --- pruned against exhaustive --------------------------------------------------------------------
def _compare(v, objective):
    a = _solve(v, objective)
    b = _solve(v, objective, EXHAUSTIVE)
    assert a.check.agrees, a.check.details
    assert b.check.agrees, b.check.details
    assert a.objective.value == pytest.approx(b.objective.value, rel=1e-7)
    assert a.search is not None and not a.search.exhaustive and b.search.exhaustive
    assert a.search.pruned_by_bound + a.search.solved >= a.search.candidates - 2 * a.search.solved
    assert a.check.details["search"]["unproven"] == []
    return a, b


@pytest.mark.parametrize("objective", ["total", "max"])
def test_pruned_equals_exhaustive_small(objective):
    a, b = _compare(random_round(5, 11), objective)
    assert a.search.solved < b.search.solved


SLOW_CASES = [(shape, n) for shape in ("regular", "random", "elongated") for n in (8, 12, 16)]


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["total", "max"])
@pytest.mark.parametrize("shape,n", SLOW_CASES)
def test_pruned_equals_exhaustive(shape, n, objective):
    v = {"regular": lambda: regular(n), "random": lambda: random_round(n, n),
         "elongated": lambda: elongated(n, 100 + n)}[shape]()
    _compare(v, objective)


# --- invariance (hypothesis) ----------------------------------------------------------------------
BASE = {k: random_round(5, 40 + k) for k in range(3)}
REF: dict = {}


def _reference(k, objective):
    if (k, objective) not in REF:
        v = BASE[k]
        REF[k, objective] = _solve(v, objective, object={"center_of_mass": v.mean(0).tolist()}).objective.value
    return REF[k, objective]


def _transform(v, G, angle, mirror, shift, scale, reverse, roll):
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    if mirror:
        R = R @ np.diag([1.0, -1.0])
    w, g = (v @ R.T) * scale + shift, (G @ R.T) * scale + shift
    if reverse:
        w = w[::-1]
    return np.roll(w, roll, axis=0), g


TRANSFORMS = dict(angle=st.floats(0, 2 * np.pi), mirror=st.booleans(),
                  shift=st.tuples(st.floats(-1e8, 1e8), st.floats(-1e8, 1e8)).map(np.array),
                  scale=st.floats(-9, 9).map(lambda e: 10.0 ** e), reverse=st.booleans(), roll=st.integers(0, 4))


NO_SHRINK = [Phase.explicit, Phase.reuse, Phase.generate]


def _explicit_G(objective, k, angle, mirror, shift, scale, reverse, roll):
    """The search itself (pruned, certified) on the transformed part with G transformed alongside.
    The polygon is built without the input validation, whose closeness tests are absolute today
    (issue 8 item 4, fixed elsewhere): this tests the search, not the validation."""
    v = BASE[k]
    # a translation is representable only relative to the part's size: up to 1e8 sizes for a unit part
    w, g = _transform(v, v.mean(0), angle, mirror, shift * min(scale, 1.0), scale, reverse, roll)
    found = pruned.search_pruned(Polygon(w), g, objective, "ipopt", {})
    assert not found.unproven
    assert found.ranked[0].grip.value == pytest.approx(_reference(k, objective), rel=1e-7)


@settings(max_examples=1, deadline=None, phases=NO_SHRINK)
@given(objective=st.sampled_from(["total", "max"]), k=st.integers(0, 2), **TRANSFORMS)
def test_search_invariance_explicit_G(**kw):
    _explicit_G(**kw)


@pytest.mark.slow
@settings(max_examples=25, deadline=None, phases=NO_SHRINK)
@given(objective=st.sampled_from(["total", "max"]), k=st.integers(0, 2), **TRANSFORMS)
def test_search_invariance_explicit_G_long(**kw):
    _explicit_G(**kw)


MODERATE = dict(angle=st.floats(0, 2 * np.pi), mirror=st.booleans(), reverse=st.booleans(), roll=st.integers(0, 4),
                shift=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)).map(np.array),
                scale=st.floats(-3, 3).map(lambda e: 10.0 ** e))


def _default_centroid(objective, k, angle, mirror, reverse, roll, shift, scale):
    """End to end with the default area centroid under moderate offsets (its precision far away is
    another fix)."""
    v = BASE[k]
    ref = _solve(v, objective).objective.value
    w, _ = _transform(v, v.mean(0), angle, mirror, shift, scale, reverse, roll)
    r = _solve(w, objective)
    assert r.check.agrees, r.check.details
    assert r.objective.value == pytest.approx(ref, rel=1e-7)


@pytest.mark.slow
@settings(max_examples=1, deadline=None, phases=NO_SHRINK)
@given(objective=st.sampled_from(["total", "max"]), k=st.integers(0, 2), **MODERATE)
def test_search_invariance_default_centroid(**kw):
    _default_centroid(**kw)


@pytest.mark.slow
@settings(max_examples=12, deadline=None, phases=NO_SHRINK)
@given(objective=st.sampled_from(["total", "max"]), k=st.integers(0, 2), **MODERATE)
def test_search_invariance_default_centroid_long(**kw):
    _default_centroid(**kw)


@pytest.mark.slow
@settings(max_examples=6, deadline=None, phases=NO_SHRINK)
@given(perm=st.permutations(range(4)), objective=st.sampled_from(["total", "max"]))
def test_fixed_edges_reordering(perm, objective):
    v = BASE[1]
    edges = [0, 1, 2, 3]
    ref = _solve(v, objective, edges=edges).objective.value
    r = _solve(v, objective, edges=[edges[i] for i in perm])
    assert r.check.agrees
    assert r.objective.value == pytest.approx(ref, rel=1e-7)


@pytest.mark.slow
def test_fixed_edges_reversed_list():
    v = BASE[1]
    a = _solve(v, "total", edges=[0, 1, 2, 3]).objective.value
    b = _solve(v, "total", edges=[3, 2, 1, 0]).objective.value
    assert a == pytest.approx(b, rel=1e-7)
