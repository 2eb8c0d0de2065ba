"""Frame and scale independence (issue 8, Deliver 2; issue 11, Deliver 2) for force closure, the fourth
finger and the shared geometry.

Metamorphic relations: rotating, mirroring, translating (up to 1e8), scaling (1e-9 … 1e9, with ``λ``
scaled or ``auto``), reversing the vertex order, shifting it cyclically and reordering the finger list
describe the same physical grip, so the optimum must not move by more than 1e-7 relative.  The
geometry itself is checked against exact rational arithmetic (``fractions``), an independent route.
"""
from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from optigrip.formulations.force_closure import grip, search
from optigrip.models.closure import multisets
from optigrip.models.polygon import Polygon
from optigrip.pipeline import solve_problem
from tests.conftest import QUIET, make_problem, random_convex_polygon

REL = 1e-7
FAST = settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
LONG = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: A concave part with two reflex vertices (a T) and one with three (a three-pointed star).
T_SHAPE = [[0.75, 0.0], [3.26, 0.0], [3.26, 1.32], [3.7, 1.32], [3.7, 2.94], [0.0, 2.94], [0.0, 1.32],
           [0.75, 1.32]]
STAR = [[0, 0], [2, 0.8], [4, 0], [2.6, 2], [2, 4], [1.4, 2]]


# --- transformations of (vertices, fingers) ----------------------------------------------------------
def rotate(v, f, angle):
    c, s = np.cos(angle), np.sin(angle)
    return v @ np.array([[c, s], [-s, c]]), f


def mirror(v, f):
    return v * np.array([-1.0, 1.0]), f


def translate(v, f, offset):
    return v + np.asarray(offset), f


def scale(v, f, factor):
    return v * factor, f


def reverse(v, f):
    """Vertex order reversed: edge i (v_i → v_i+1) is edge n-2-i, walked the other way (at → 1-at)."""
    n = len(v)
    out = [{"edge": (n - 2 - x["edge"]) % n, **({"at": 1.0 - x["at"]} if "at" in x else {})} for x in f]
    return v[::-1].copy(), out


def shift(v, f, k):
    """Vertex list rotated by k: vertex j+k becomes vertex j, so edge i becomes edge i-k."""
    n = len(v)
    return np.roll(v, -k, axis=0), [{**x, "edge": (x["edge"] - k) % n} for x in f]


def permute(v, f, order):
    return v, [f[i] for i in order]


def _transforms(draw, n, with_permutation=True):
    """One of each transformation with random parameters, as ``(name, function, offset)``."""
    offset = np.array([draw(st.floats(-1e8, 1e8)), draw(st.floats(-1e8, 1e8))])
    angle, k = draw(st.floats(0.01, 6.2)), draw(st.integers(1, n - 1))
    out = [("rotate", lambda v, f: rotate(v, f, angle), None),
           ("mirror", mirror, None),
           ("translate", lambda v, f: translate(v, f, offset), offset),
           ("reverse", reverse, None),
           ("shift", lambda v, f: shift(v, f, k), None)]
    if with_permutation:
        order = draw(st.permutations(range(4)))
        out.append(("permute", lambda v, f: permute(v, f, order), None))
    return out


# --- problems -----------------------------------------------------------------------------------------
def _closing_edges(verts, rng):
    """A 4-multiset of edges that admits force closure (the sign test) and a closure witness, or None."""
    poly = Polygon.from_vertices(verts)
    sets = multisets(poly.n)
    for idx in rng.permutation(len(sets)):
        wit = search.closure_witnesses(grip.on_edges(poly, poly.centroid, sets[idx], 0.0, 1.0))
        if wit:
            return sets[idx], wit[0].at
    return None


def _fingers(rng, edges, witness, n_fixed):
    """Fingers on ``edges``; the fixed ones at the witness's fractions, so closure stays reachable."""
    fixed = set(rng.choice(4, size=n_fixed, replace=False).tolist())
    return [{"edge": int(e), "at": float(np.clip(witness[k], 0, 1))} if k in fixed else {"edge": int(e)}
            for k, e in enumerate(edges)]


def _epsilon(kind, verts, fingers, lam):
    keys = {"fingers": fingers}
    if lam != "auto":
        keys["torque_weight"] = lam
    res = solve_problem(make_problem(kind, verts, **keys), QUIET)
    assert res.status == "optimal" and res.check.agrees, (res.status, res.check)
    return res.objective.value


def _assert_same(a, b, what, floor=0.0):
    """``|a − b| ≤ 1e-7·|a|`` plus, for a translation, float64's floor (see :func:`_translation_floor`)."""
    assert abs(a - b) <= REL * abs(a) + floor, f"{what}: {a!r} vs {b!r} (rel {abs(a - b) / abs(a):.2e})"


def _translation_floor(verts, offset) -> float:
    """float64's floor for a part moved by ``offset``: each coordinate is rounded to half an ulp of the
    offset, i.e. the part itself changes by ``δ ≈ 1.1e-16·|T|/size`` of its size, and ε (≤ κ ≤ 1) moves
    by about ``κ·δ`` times a modest factor (10 here).  For |T|/size ≤ 1e7 this is below 1e-8."""
    size = float(np.ptp(np.asarray(verts, dtype=float), axis=0).max())
    return 10 * np.finfo(float).eps * float(np.abs(offset).max()) / size


@st.composite
def instances(draw, kind):
    seed = draw(st.integers(0, 10_000))
    rng = np.random.default_rng(seed)
    verts = random_convex_polygon(rng, int(rng.integers(4, 7)))
    found = _closing_edges(verts, rng)
    if found is None:
        return None
    n_fixed = 3 if kind == "fourth-finger" else int(rng.integers(0, 3))
    lam = draw(st.one_of(st.just("auto"), st.floats(-9, 3).map(lambda e: 10.0 ** e)))  # λ from 1e-9 to 1e3
    return verts, _fingers(rng, *found, n_fixed), lam, _transforms(draw, len(verts))


def _check_instance(kind, inst):
    if inst is None:
        return
    verts, fingers, lam, transforms = inst
    base = _epsilon(kind, verts, fingers, lam)
    for name, t, offset in transforms:
        v2, f2 = t(np.asarray(verts, dtype=float), fingers)
        floor = 0.0 if offset is None else _translation_floor(verts, offset)
        _assert_same(base, _epsilon(kind, v2, f2, lam), name, floor)


def _check_scaling(kind, inst, factor):
    """Scaling by ``factor`` with λ scaled by 1/factor (or auto) leaves ε unchanged."""
    if inst is None:
        return
    verts, fingers, lam, _ = inst
    base = _epsilon(kind, verts, fingers, lam)
    lam2 = lam if lam == "auto" else lam / factor
    _assert_same(base, _epsilon(kind, np.asarray(verts) * factor, fingers, lam2), f"scale {factor:g}")


@FAST
@given(inst=instances("fourth-finger"), factor=st.floats(-9, 9).map(lambda e: 10.0 ** e))
def test_fourth_finger_invariance(inst, factor):
    _check_instance("fourth-finger", inst)
    _check_scaling("fourth-finger", inst, factor)


@settings(max_examples=1, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(inst=instances("force-closure"), factor=st.floats(-9, 9).map(lambda e: 10.0 ** e))
def test_force_closure_invariance(inst, factor):
    _check_instance("force-closure", inst)
    _check_scaling("force-closure", inst, factor)


@pytest.mark.slow
@LONG
@given(inst=instances("fourth-finger"), factor=st.floats(-9, 9).map(lambda e: 10.0 ** e))
def test_fourth_finger_invariance_long(inst, factor):
    _check_instance("fourth-finger", inst)
    _check_scaling("fourth-finger", inst, factor)


@pytest.mark.slow
@LONG
@given(inst=instances("force-closure"), factor=st.floats(-9, 9).map(lambda e: 10.0 ** e))
def test_force_closure_invariance_long(inst, factor):
    _check_instance("force-closure", inst)
    _check_scaling("force-closure", inst, factor)


def _search_epsilon(verts, margin=0.0):
    res = solve_problem(make_problem("force-closure", verts, margin=margin), QUIET)
    assert res.status == "optimal" and res.check.agrees, res.check
    return res.objective.value


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(data=st.data(), which=st.sampled_from(["T", "star"]))
def test_search_invariance_concave(data, which):
    """The whole search (auto λ) on parts with two and three reflex vertices, under every transform."""
    verts = np.array(T_SHAPE if which == "T" else STAR, dtype=float)
    assert len(Polygon.from_vertices(verts).reflex_vertices) == (2 if which == "T" else 3)
    base = _search_epsilon(verts)
    for name, t, offset in _transforms(data.draw, len(verts), with_permutation=False):
        v2, _ = t(verts, [])
        floor = 0.0 if offset is None else _translation_floor(verts, offset)
        _assert_same(base, _search_epsilon(v2), name, floor)
    factor = 10.0 ** data.draw(st.floats(-9, 9))
    _assert_same(base, _search_epsilon(verts * factor), f"scale {factor:g}")


# --- shared geometry against exact rational arithmetic ------------------------------------------------
def _exact_centroid(v):
    """Area centroid of the polygon with vertices ``v`` in exact rational arithmetic."""
    q = [(Fraction(float(x)), Fraction(float(y))) for x, y in v]
    a = cx = cy = Fraction(0)
    for (x0, y0), (x1, y1) in zip(q, q[1:] + q[:1]):
        c = x0 * y1 - x1 * y0
        a += c
        cx += (x0 + x1) * c
        cy += (y0 + y1) * c
    return np.array([float(cx / (3 * a)), float(cy / (3 * a))])


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), offset=st.tuples(st.floats(-1e8, 1e8), st.floats(-1e8, 1e8)),
       factor=st.floats(-9, 9).map(lambda e: 10.0 ** e))
def test_centroid_is_exact_far_from_origin(seed, offset, factor):
    """The local frame keeps the centroid as exact as the coordinates: error ≤ a few ulps of the offset.

    The offset is up to 1e8 times the part's size (beyond that float64 cannot tell the vertices apart).
    """
    rng = np.random.default_rng(seed)
    v = (random_convex_polygon(rng, int(rng.integers(3, 9))) + np.asarray(offset)) * factor
    poly = Polygon.from_vertices(v)
    exact = _exact_centroid(v)
    size = np.ptp(v, axis=0).max()
    floor = 8 * np.finfo(float).eps * (np.abs(v).max() + size)
    assert np.all(np.abs(poly.centroid - exact) <= floor), (poly.centroid, exact, floor)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), offset=st.floats(-1e8, 1e8), factor=st.floats(-9, 9))
def test_torques_scale_and_translate(seed, offset, factor):
    """Torque lines about G: translation leaves them, scaling by s multiplies them by s (to 1e-7 plus
    float64's floor for the offset, ~1e-16 of it)."""
    rng = np.random.default_rng(seed)
    v = random_convex_polygon(rng, int(rng.integers(3, 8)))
    s = 10.0 ** factor
    a, b = Polygon.from_vertices(v), Polygon.from_vertices((v + offset) * s)  # offset ≤ 1e8 sizes
    for i in range(a.n):
        t0, t1 = a.torque_line(i, a.centroid)
        u0, u1 = b.torque_line(i, b.centroid)
        scale_t = max(abs(t0), abs(t1), a.radius_about(a.centroid))
        tol = REL * scale_t + 10 * np.finfo(float).eps * abs(offset)
        assert abs(u0 / s - t0) <= tol and abs(u1 / s - t1) <= tol
    assert abs(b.radius_about(b.centroid) / s - a.radius_about(a.centroid)) <= REL * a.radius_about(a.centroid)


def test_polygon_with_hole_centroid_exact():
    """Holes count for the area centroid: an off-centre square hole in a square, in exact arithmetic."""
    outer = [[0, 0], [4, 0], [4, 4], [0, 4]]
    hole = [[2.5, 2.5], [3.5, 2.5], [3.5, 3.5], [2.5, 3.5]]
    poly = Polygon.from_vertices(np.array(outer) + 1e7, holes=[np.array(hole) + 1e7])
    # (16·(2, 2) − 1·(3, 3)) / 15, then the offset
    want = np.array([(Fraction(32) - 3) / 15, (Fraction(32) - 3) / 15], dtype=float) + 1e7
    assert np.allclose(poly.centroid, want, rtol=0, atol=1e-15 * 1e7 * 8)
    assert poly.area == pytest.approx(15.0, rel=1e-12)
    assert len(poly.holes) == 1 and poly.n == 4  # fingers only see the outer boundary's edges
