"""Bad input: one clear message naming the key and what is allowed (the parser; the CLI's exit 2 and
message naming the file are in tests/cli/test_spec_cli.py)."""
from __future__ import annotations

import json

import pytest

from optigrip.models.errors import InputError
from optigrip.models.spec import load_problem, parse_problem
from tests.conftest import L_PLATE, TRIANGLE, write_yaml

SQUARE = [[0, 0], [2, 0], [2, 2], [0, 2]]


def _error(data: dict) -> InputError:
    with pytest.raises(InputError) as info:
        parse_problem(data, "p.yaml")
    return info.value


# --- one test per rule ---------------------------------------------------------------------------


def test_key_of_another_problem_kind_is_named():
    err = _error({"problem": "prehension", "object": {"vertices": TRIANGLE}, "edges": [0, 1, 2, 2]})
    assert err.key == "edges" and "semiclosure" in err.message


def test_unknown_nested_key():
    err = _error({"problem": "prehension", "object": {"vertices": TRIANGLE},
                  "contacts": [{"edge": 0}, {"edge": 1}, {"egde": 2}]})
    assert err.key == "contacts[2].egde" and "edge, vertex" in err.message


def test_unknown_problem_kind():
    err = _error({"problem": "grip", "object": {"vertices": TRIANGLE}})
    assert err.key == "problem" and all(k in err.message for k in ("prehension", "semiclosure", "force-closure",
                                                                      "fourth-finger"))


def test_missing_problem_key():
    assert _error({"object": {"vertices": TRIANGLE}}).key == "problem"


@pytest.mark.parametrize("data, key", [
    ({"friction": "high"}, "friction"),
    ({"friction": True}, "friction"),
    ({"weight": [1]}, "weight"),
    ({"object": {"vertices": [[0, 0], [1, "x"], [0, 1]]}}, "object.vertices[1][1]"),
    ({"object": {"vertices": [[0, 0, 0], [1, 0], [0, 1]]}}, "object.vertices[0]"),
    ({"contacts": [{"edge": 1.0}, {"edge": 0}, {"edge": 2}]}, "contacts[0].edge"),
    ({"objective": "sum"}, "objective"),
])
def test_wrong_types(data, key):
    base = {"problem": "prehension", "object": {"vertices": TRIANGLE}}
    err = _error({**base, **data})
    assert err.key == key, (err.key, err.message)
    assert str(err).startswith("p.yaml: key")


@pytest.mark.parametrize("data, key", [
    ({"problem": "prehension", "contacts": [{"edge": 0}, {"edge": 1}, {"edge": 3}]}, "contacts[2].edge"),
    ({"problem": "prehension", "contacts": [{"edge": 0}, {"edge": 1}, {"vertex": -1}]}, "contacts[2].vertex"),
    ({"problem": "semiclosure", "edges": [0, 1, 2, 7]}, "edges[3]"),
    ({"problem": "force-closure", "fingers": [{"edge": 0}, {"edge": 1}, {"edge": 2}, {"edge": 5}]},
     "fingers[3].edge"),
])
def test_index_out_of_range(data, key):
    err = _error({"object": {"vertices": TRIANGLE}, **data})
    assert err.key == key and "allowed: 0 … 2" in err.message


def test_vertex_contact_on_reflex_vertex_is_accepted():
    prob = parse_problem({"problem": "prehension", "object": {"vertices": L_PLATE},
                          "contacts": [{"edge": 1}, {"edge": 4}, {"vertex": 3}]}, "ok.yaml")
    assert prob.polygon.reflex_vertices == (3,)


@pytest.mark.parametrize("key, value", [("friction", 0), ("friction", -0.5), ("weight", 0), ("weight", -2)])
def test_friction_and_weight_must_be_positive(key, value):
    err = _error({"problem": "prehension", "object": {"vertices": TRIANGLE}, key: value})
    assert err.key == key and "> 0" in err.message


@pytest.mark.parametrize("value", [0, -1.0])
def test_torque_weight_must_be_positive(value):
    err = _error({"problem": "force-closure", "object": {"vertices": SQUARE}, "torque_weight": value})
    assert err.key == "torque_weight" and "> 0" in err.message


@pytest.mark.parametrize("data, key, fragment", [
    ({"problem": "prehension", "contacts": [{"edge": 0}, {"edge": 1}]}, "contacts", "exactly 3"),
    ({"problem": "semiclosure", "edges": [0, 1, 2]}, "edges", "exactly 4"),
    ({"problem": "semiclosure", "edges": [0, 0, 1, 1]}, "edges", "at least 3 distinct"),
    ({"problem": "force-closure", "fingers": [{"edge": 0}, {"edge": 1}, {"edge": 2}]}, "fingers", "exactly 4"),
    ({"problem": "fourth-finger", "fingers": [{"edge": 0, "at": 0.5}, {"edge": 1}, {"edge": 2}, {"edge": 3}]},
     "fingers", "exactly 3 fixed"),
])
def test_wrong_number_of_fingers_or_edges(data, key, fragment):
    err = _error({"object": {"vertices": SQUARE}, **data})
    assert err.key == key and fragment in err.message


def test_wrong_number_of_raw_wrenches():
    err = _error({"problem": "fourth-finger", "wrenches": [{"angle": 0.0, "torque": 0.2}],
                  "free": {"angle": 1.0, "torque_range": [0.0, 1.0]}})
    assert err.key == "wrenches" and "exactly 3" in err.message


@pytest.mark.parametrize("vertices, fragment", [
    ([[0, 0], [1, 1], [1, 0], [0, 1]], "not simple"),
    ([[0, 0], [1, 0]], "at least 3 vertices"),
    ([[0, 0], [1, 0], [1, 0], [0, 1]], "zero-length edge"),
    ([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 1]], "repeated vertex"),
    ([[0, 0], [1, 0], [2, 0]], "not simple"),
    ([[0, 0], [1, 0], [float("inf"), 1]], "finite"),
])
def test_bad_polygons(vertices, fragment):
    err = _error({"problem": "semiclosure", "object": {"vertices": vertices}})
    assert err.key.startswith("object.vertices") and fragment in err.message, err.message


def test_yaml12_numbers(tmp_path):
    p = write_yaml(tmp_path, """
        problem: fourth-finger
        wrenches: [{angle: 0, torque: 2E-1}, {angle: 2.7744, torque: 1e0}, {angle: 1.5708, torque: 4e-1}]
        free: {angle: 4.1123, torque_range: [-2.4630, -1.609e-1]}
        expect: {value: 0.1674, tolerance: 1e-4}
    """)
    prob = load_problem(p)
    assert prob.spec.wrenches[0].torque == pytest.approx(0.2)
    assert prob.spec.free.torque_range[1] == pytest.approx(-0.1609)
    assert prob.spec.expect.tolerance == pytest.approx(1e-4)


def test_json_input_is_accepted(tmp_path):
    p = tmp_path / "p.json"
    p.write_text(json.dumps({"problem": "semiclosure", "object": {"vertices": TRIANGLE}}))
    assert load_problem(p).polygon.n == 3


def test_raw_form_and_object_are_exclusive():
    err = _error({"problem": "fourth-finger", "object": {"vertices": SQUARE},
                  "wrenches": [{"angle": 0.0, "torque": 0.0}] * 3, "free": {"angle": 1.0, "torque_range": [0, 1]}})
    assert err.key == "object" and "either object + fingers or wrenches + free" in err.message


def test_margin_rules():
    err = _error({"problem": "prehension", "object": {"vertices": TRIANGLE}, "margin": -0.1})
    assert err.key == "margin"
    err = _error({"problem": "semiclosure", "object": {"vertices": SQUARE}, "margin": 1.5, "edges": [0, 1, 2, 3]})
    assert err.key == "edges[0]" and "no room" in err.message


def test_fingers_need_three_distinct_edges():
    err = _error({"problem": "force-closure", "object": {"vertices": SQUARE},
                  "fingers": [{"edge": 0}, {"edge": 0}, {"edge": 2}, {"edge": 2}]})
    assert err.key == "fingers" and "3 distinct" in err.message


def test_same_edge_twice_needs_antiparallel_partner():
    err = _error({"problem": "prehension", "object": {"vertices": TRIANGLE},
                  "contacts": [{"edge": 0}, {"edge": 0}, {"edge": 1}]})
    assert err.key == "contacts" and "anti-parallel" in err.message
    ok = parse_problem({"problem": "prehension", "object": {"vertices": SQUARE},
                        "contacts": [{"edge": 0}, {"edge": 0}, {"edge": 2}]}, "ok.yaml")
    assert ok.spec.contacts[1].edge == 0


def test_at_out_of_unit_interval():
    err = _error({"problem": "force-closure", "object": {"vertices": SQUARE},
                  "fingers": [{"edge": 0, "at": -0.1}, {"edge": 1}, {"edge": 2}, {"edge": 3}]})
    assert err.key == "fingers[0].at" and "greater than or equal to 0" in err.message


def test_input_is_not_changed():
    data = {"problem": "prehension", "object": {"vertices": [[0, 0], [3, 0], [1, 2]]}, "friction": 0.3}
    snapshot = json.loads(json.dumps(data))
    prob = parse_problem(data, "p.yaml")
    assert data == snapshot
    assert prob.spec.friction == 0.3 and prob.spec.object.vertices == ((0, 0), (3, 0), (1, 2))
    assert prob.name == "p"
