"""Property tests: ε does not change when the polygon is rotated, translated or listed in reverse."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from optigrip.formulations.force_closure import grip, search
from optigrip.models.closure import multisets
from optigrip.models.polygon import Polygon
from optigrip.pipeline import solve_problem
from tests.conftest import QUIET, make_problem, random_convex_polygon


def _case(seed: int):
    """A random convex polygon and four fingers (edges that admit closure; some fixed, some free)."""
    rng = np.random.default_rng(seed)
    verts = random_convex_polygon(rng, int(rng.integers(4, 7)))
    poly = Polygon.from_vertices(verts)
    sets = multisets(poly.n)
    for idx in rng.permutation(len(sets)):
        if search.closure_witnesses(grip.on_edges(poly, poly.centroid, sets[idx], 0.0, 1.0)):
            edges = sets[idx]
            break
    else:
        return None
    fixed = rng.random(4) < 0.4
    fingers = [{"edge": int(e), "at": float(rng.uniform(0, 1))} if f else {"edge": int(e)}
               for e, f in zip(edges, fixed)]
    return verts, fingers, float(rng.uniform(0.5, 2.0))


def _eps(verts, fingers, lam):
    res = solve_problem(make_problem("force-closure", verts, fingers=fingers, torque_weight=lam), QUIET)
    assert res.check.agrees
    return res.objective.value


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), angle=st.floats(-np.pi, np.pi), shift=st.tuples(st.floats(-50, 50),
                                                                                      st.floats(-50, 50)))
def test_rigid_motion_and_reversal_keep_epsilon(seed, angle, shift):
    case = _case(seed)
    if case is None:
        return
    verts, fingers, lam = case
    base = _eps(verts, fingers, lam)
    c, s = np.cos(angle), np.sin(angle)
    moved = verts @ np.array([[c, s], [-s, c]]) + np.asarray(shift)
    n = len(verts)
    # reversed order: old edge i runs backwards as new edge n-2-i (mod n), so at -> 1 - at
    rev = [{"edge": (n - 2 - f["edge"]) % n, **({"at": 1.0 - f["at"]} if "at" in f else {})} for f in fingers]
    for value in (_eps(moved, fingers, lam), _eps(verts[::-1], rev, lam)):
        if base is None:
            assert value is None
        else:
            assert value is not None and abs(value - base) <= 1e-6 * (1 + base)
