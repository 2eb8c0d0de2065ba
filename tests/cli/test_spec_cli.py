"""Bad input through the CLI: exit 2, one message naming the file, the key and what is allowed; no traceback
(the parser's rules themselves: tests/unit/test_spec.py)."""
from __future__ import annotations

from optigrip import cli as solve
from tests.conftest import L_PLATE, run_cli, write_yaml

SQUARE = [[0, 0], [2, 0], [2, 2], [0, 2]]


def _assert_cli_error(path, capsys, *fragments):
    code = solve.main(["solve", str(path)])
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err
    assert str(path) in err
    for frag in fragments:
        assert frag in err, err
    return err


def test_unknown_top_level_key_lists_allowed(tmp_path, capsys):
    p = write_yaml(tmp_path, """
        problem: prehension
        object: {vertices: [[0, 0], [3, 0], [1, 2]]}
        frction: 0.5
    """)
    _assert_cli_error(p, capsys, "'frction'", "allowed:", "friction")


def test_wrong_type_cli(tmp_path, capsys):
    p = write_yaml(tmp_path, """
        problem: prehension
        object: {vertices: [[0, 0], [3, 0], [1, 2]]}
        weight: heavy
    """)
    _assert_cli_error(p, capsys, "key 'weight'", "valid number")


def test_vertex_contact_on_convex_vertex(tmp_path, capsys):
    p = write_yaml(tmp_path, f"""
        problem: prehension
        object: {{vertices: {L_PLATE}}}
        contacts: [{{edge: 1}}, {{edge: 4}}, {{vertex: 2}}]
    """)
    _assert_cli_error(p, capsys, "key 'contacts[2].vertex'", "not reflex", "reflex vertices here: 3")


def test_mu_zero_cli(tmp_path, capsys):
    p = write_yaml(tmp_path, """
        problem: prehension
        object: {vertices: [[0, 0], [3, 0], [1, 2]]}
        friction: 0
    """)
    _assert_cli_error(p, capsys, "key 'friction'", "must be > 0")


def test_reversed_torque_range(tmp_path, capsys):
    p = write_yaml(tmp_path, """
        problem: fourth-finger
        wrenches: [{angle: 0.0, torque: 0.2}, {angle: 2.7744, torque: 1.0}, {angle: 1.5708, torque: 0.4}]
        free: {angle: 4.1123, torque_range: [-0.1609, -2.4630]}
    """)
    _assert_cli_error(p, capsys, "key 'free.torque_range'", "increasing")


def test_missing_file(tmp_path, capsys):
    missing = tmp_path / "nope.yaml"
    _assert_cli_error(missing, capsys, "no such file")


def test_malformed_yaml(tmp_path, capsys):
    p = write_yaml(tmp_path, "problem: prehension\nobject: {vertices: [[0, 0], [1, 0]\n")
    _assert_cli_error(p, capsys, "malformed YAML", "line")


def test_duplicate_key_is_refused_not_overwritten(tmp_path, capsys):
    p = write_yaml(tmp_path, """
        problem: prehension
        friction: 0.5
        friction: 0.7
        object: {vertices: [[0, 0], [3, 0], [1, 2]]}
    """)
    _assert_cli_error(p, capsys, "'friction' is given twice")


def test_document_must_be_a_mapping(tmp_path, capsys):
    _assert_cli_error(write_yaml(tmp_path, "- 1\n- 2\n"), capsys, "must be a mapping")
    _assert_cli_error(write_yaml(tmp_path, "", "empty.yaml"), capsys, "empty file")


def test_unknown_solver_lists_available(tmp_path, capsys):
    p = write_yaml(tmp_path, """
        problem: semiclosure
        object: {vertices: [[0, 0], [3, 0], [1, 2]]}
        solver: {name: cplex-nlp}
    """)
    _assert_cli_error(p, capsys, "key 'solver.name'", "available here:", "ipopt")


def test_subprocess_exit_code_two_without_traceback(tmp_path):
    p = write_yaml(tmp_path, "problem: prehension\nobject: {vertices: [[0, 0], [3, 0], [1, 2]]}\nweight: -1\n")
    out = run_cli("solve", p)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr and "key 'weight'" in out.stderr and str(p) in out.stderr
