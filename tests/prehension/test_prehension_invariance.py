"""Prehension optimum invariant under rotation, mirror, translation up to 1e8, scaling 1e-9..1e9 (forces
scale with W only), vertex-order reversal, cyclic shift and contact reordering, searches included,
concave parts with two and three reflex vertices included (hypothesis; short here, long under slow)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from optigrip.pipeline import Settings, solve_problem
from tests.conftest import L_PLATE, make_problem
from tests.prehension.test_prehension_certified import T_SHAPE, concave

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")

PARTS = {"L": (np.array(L_PLATE, float), [1.4, 1.1]), "T": (np.array(T_SHAPE), [1.9, 1.9]),
         "concave2": (concave(8, 2), [0.05, -0.02]), "concave3": (concave(9, 3, 1), [0.0, 0.1])}

def moves(log_scale: float, log_offset: float):
    """Transformations; scale 10**[-log_scale, log_scale], offset up to 10**log_offset part sizes."""
    return st.fixed_dictionaries({
        "part": st.sampled_from(sorted(PARTS)), "objective": st.sampled_from(["total", "max"]),
        "theta": st.floats(0, 2 * np.pi), "mirror": st.booleans(), "reverse": st.booleans(),
        "shift": st.integers(0, 7), "log_scale": st.floats(-log_scale, log_scale),
        "log_offset": st.floats(-2, log_offset), "direction": st.floats(0, 2 * np.pi),
        "explicit_G": st.booleans()})

_BASE: dict = {}


def _base(part, objective):
    key = (part, objective)
    if key not in _BASE:
        V, G = PARTS[part]
        _BASE[key] = solve_problem(make_problem("prehension", V, objective=objective,
                                                object={"center_of_mass": G}), Settings(top=1, progress=False))
    return _BASE[key]


def _moved(m):
    V, G = PARTS[m["part"]]
    c, s = np.cos(m["theta"]), np.sin(m["theta"])
    R = np.array([[c, -s], [s, c]]) @ (np.diag([-1.0, 1.0]) if m["mirror"] else np.eye(2))
    scale = 10.0 ** m["log_scale"]
    offset = 10.0 ** m["log_offset"] * np.array([np.cos(m["direction"]), np.sin(m["direction"])])

    def f(p):
        return (np.asarray(p, float) @ R.T) * scale + offset * scale
    W = f(V)
    if m["reverse"]:
        W = W[::-1]
    W = np.roll(W, m["shift"] % len(W), axis=0)
    return W, list(f(G)), scale


def _check(m):
    base = _base(m["part"], m["objective"])
    W, G, _ = _moved(m)
    extra = {"object": {"center_of_mass": G}} if m["explicit_G"] else {}
    res = solve_problem(make_problem("prehension", W, objective=m["objective"], **extra),
                        Settings(top=1, progress=False))
    assert res.status == "optimal" and res.check.agrees, res.check
    assert res.search.failed == 0
    if m["explicit_G"]:
        assert res.objective.value == pytest.approx(base.objective.value, rel=1e-7)


# The short run stays inside what polygon validation accepts on this branch (offsets to 1e4 part sizes,
# scales 1e-3..1e3); the full ranges (translation 1e8, scale 1e-9..1e9) need the local-frame polygon
# validation of the models branch and run under the slow marker.
@settings(max_examples=4, deadline=None, derandomize=True, phases=[Phase.generate])
@given(moves(3, 4))
def test_search_invariance_short(m):
    _check(m)


# Offsets to 1e8 part sizes: there the coordinates carry the shape to ~1e-8 only, and the no-grip proofs
# use that precision (``geometry.normal_uncertainty``) — with 1e-9 they failed from about 1e7 on.
@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(moves(9, 8))
def test_search_invariance_long(m):
    _check(m)


def test_default_centroid_search_matches_explicit_centroid():
    """The default G (the other engineer's centroid) against an explicit one at a moderate offset."""
    V, _ = PARTS["concave2"]
    W = V * 3.0 + [1e3, -2e3]
    ex = solve_problem(make_problem("prehension", V * 3.0), Settings(top=1, progress=False))
    moved = solve_problem(make_problem("prehension", W), Settings(top=1, progress=False))
    assert ex.check.agrees and moved.check.agrees
    assert moved.objective.value == pytest.approx(ex.objective.value, rel=1e-7)


def test_contact_reordering_leaves_the_fixed_solve_unchanged():
    kw = {"friction": 0.3829, "weight": 3.2624, "objective": "max"}
    contacts = [{"edge": 4}, {"vertex": 2}, {"vertex": 7}]
    ref = solve_problem(make_problem("prehension", T_SHAPE, contacts=contacts, **kw))
    for perm in ((1, 0, 2), (2, 1, 0), (1, 2, 0)):
        res = solve_problem(make_problem("prehension", T_SHAPE, contacts=[contacts[k] for k in perm], **kw))
        assert res.check.agrees
        assert res.objective.value == pytest.approx(ref.objective.value, rel=1e-7)
        assert [res.fingers[k].force for k in range(3)] == pytest.approx(
            [ref.fingers[k].force for k in perm], rel=1e-6)


def test_far_from_origin_reproducer_is_certified():
    """Issue 8's last case: the T turned by 2.5 rad and moved by 1e8 part sizes, objective max.  The
    coordinates carry its shape to ~1e-8, so edges parallel in the drawing are not parallel in the
    numbers; with 1e-9 no-grip proofs a vertex triple failed and the answer was not certified."""
    m = {"part": "T", "objective": "max", "theta": 2.5, "mirror": False, "reverse": False, "shift": 0,
         "log_scale": 0.0, "log_offset": 8.0, "direction": 0.7, "explicit_G": True}
    W, G, _ = _moved(m)
    res = solve_problem(make_problem("prehension", W, objective="max", object={"center_of_mass": G}),
                        Settings(top=1, progress=False))
    assert res.status == "optimal" and res.check.agrees and res.search.failed == 0
    assert res.objective.value == pytest.approx(_base("T", "max").objective.value, rel=1e-7)
    details = res.to_dict()["search_details"]
    assert details["proofs_within_input_precision"] > 0 and details["normal_uncertainty"] > 1e-9
