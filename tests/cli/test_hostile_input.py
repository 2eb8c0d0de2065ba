"""Hostile and malformed input (issue 8, item 9): every one is an input error — exit 2, one line on stderr,
no traceback — and a bad file in a directory never costs the good files their results.

The CLI runs in-process (``optigrip.cli.main``); the expected outcomes come from YAML 1.2 itself (the
core schema's rules) and from the paper's values for the good files, not from the code under test.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from optigrip import cli
from optigrip.formulations.semiclosure.family import SEARCH_LIMIT as SEMICLOSURE_SEARCH_LIMIT
from optigrip.models import spec, yamlio
from optigrip.models.errors import InputError
from optigrip.models.yamlio import load_yaml_text
from tests.conftest import PROBLEMS_DIR

CASE1 = PROBLEMS_DIR / "fourth-finger-case1.yaml"
CASE3 = PROBLEMS_DIR / "fourth-finger-case3.yaml"
PAPER = {"fourth-finger-case1": 0.0383, "fourth-finger-case3": 0.1674}  # paper 001, Section IV
# a valid raw-form fourth-finger problem (the quickest to solve), without its comments and name
RAW = "".join(ln + "\n" for ln in CASE1.read_text().splitlines() if not ln.startswith(("#", "name:")))
TRIANGLE = "object: {vertices: [[0, 0], [3, 0], [1, 2]]}\n"


def _bomb(levels: int = 9) -> str:
    """The 'billion laughs' document: 9 ** levels strings from a few hundred bytes."""
    out = 'l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n'
    for i in range(1, levels):
        out += f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]\n"
    return out


def _regular(n: int) -> str:
    import numpy as np
    a = 2 * np.pi * np.arange(n) / n
    return "object: {vertices: [" + ", ".join(f"[{np.cos(t):.9f}, {np.sin(t):.9f}]" for t in a) + "]}\n"


def _nested(depth: int) -> str:
    return "problem: prehension\n" + TRIANGLE + "weight: " + "[" * depth + "1" + "]" * depth + "\n"


# (document, what the one-line message must contain)
HOSTILE = {
    "problem-list": ("problem: [prehension]\n" + TRIANGLE, "key 'problem'"),
    "problem-mapping": ("problem: {kind: prehension}\n" + TRIANGLE, "key 'problem'"),
    "complex-key": ("problem: prehension\n" + TRIANGLE + "? [a, b]\n: 1\n", "a key must be a plain"),
    "complex-mapping-key": ("problem: prehension\n" + TRIANGLE + "? {a: 1}\n: 1\n", "a key must be a plain"),
    "nesting-500": (_nested(500), "nested deeper than"),
    "nesting-5000": (_nested(5000), "nested deeper than"),
    "nesting-mappings": ("problem: prehension\n" + "a: {" * 300 + "}" * 300 + "\n", "nested deeper than"),
    "alias-bomb-solver-options": (RAW + "solver:\n  name: ipopt\n  options:\n"
                                  + "".join("    " + ln + "\n" for ln in _bomb().splitlines()), "aliases"),
    "alias-bomb-top": (_bomb() + RAW, "aliases"),
    "recursive-alias": (RAW + "solver: {name: ipopt, options: &a {x: *a}}\n", "recursive"),
    "sexagesimal": ("problem: prehension\n" + TRIANGLE + "weight: 1:30\n", "key 'weight'"),
    "underscore": ("problem: prehension\n" + TRIANGLE + "weight: 1_000\n", "key 'weight'"),
    "yaml11-bool": ("problem: prehension\n" + TRIANGLE + "friction: yes\n", "key 'friction'"),
    "timestamp": ("problem: prehension\n" + TRIANGLE + "weight: 2001-12-14\n", "key 'weight'"),
    "huge-int": ("problem: prehension\n" + TRIANGLE + "weight: " + "9" * 5000 + "\n", "digits"),
    "inf": ("problem: prehension\n" + TRIANGLE + "weight: .inf\n", "key 'weight'"),
    "nan": ("problem: prehension\n" + TRIANGLE + "friction: .nan\n", "key 'friction'"),
    "overflow-float": ("problem: prehension\n" + TRIANGLE + "weight: 1e999\n", "key 'weight'"),
    "binary-tag": ("problem: prehension\n" + TRIANGLE + "name: !!binary aGVsbG8=\n", "malformed YAML"),
    "python-tag": ("problem: !!python/object/apply:os.system [echo hi]\n", "malformed YAML"),
    "merge-key": ("problem: prehension\n" + TRIANGLE + "<<: {weight: 2}\n", "key '<<'"),
    "duplicate": ("problem: prehension\n" + TRIANGLE + "weight: 1\nweight: 2\n", "given twice"),
    "document-list": ("- problem: prehension\n", "must be a mapping"),
    "empty": ("", "empty file"),
    "two-documents": (RAW + "---\n" + RAW, "malformed YAML"),
    "truncated": (RAW[: RAW.index("torque")], "malformed YAML"),
    "long-name": ("name: " + "x" * (spec.MAX_NAME + 1) + "\n" + RAW, "key 'name'"),
    "too-many-vertices": ("problem: prehension\ncontacts: [{edge: 0}, {edge: 1}, {edge: 2}]\n"
                          + _regular(spec.MAX_VERTICES + 1), "simplify"),
    "search-too-large": ("problem: semiclosure\n" + _regular(SEMICLOSURE_SEARCH_LIMIT + 1),
                         "simplify"),
    "unknown-ipopt-option": (RAW + "solver: {name: ipopt, options: {ipopt: {no_such_option: 1}}}\n",
                             "key 'solver.options."),
    "bad-ipopt-value": (RAW + "solver: {name: ipopt, options: {ipopt: {tol: -1}}}\n", "key 'solver.options."),
    "ipopt-type-mismatch": (RAW + "solver: {name: ipopt, options: {ipopt: {print_level: loud}}}\n",
                            "key 'solver.options."),
    "unknown-casadi-option": (RAW + "solver: {name: ipopt, options: {no_such_option: 1}}\n",
                              "key 'solver.options."),
    "unknown-sqp-option": (RAW + "solver: {name: sqpmethod, options: {max_iter: many}}\n",
                           "key 'solver.options."),
}


def run(argv, capsys) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, *needles: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("input error: "), err
    for needle in needles:
        assert needle in lines[0], lines[0]


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_document_is_one_line_input_error(case, tmp_path, capsys):
    text, needle = HOSTILE[case]
    path = tmp_path / f"{case}.yaml"
    path.write_text(text, encoding="utf-8")
    code, out, err = run(["solve", path], capsys)
    assert_one_line_error(code, err, str(path), needle)
    code, out, err = run(["solve", path, "--json"], capsys)
    assert_one_line_error(code, err, needle)
    data = json.loads(out)
    assert data == [{"file": str(path), "name": case, "status": "error", "error": err.strip()[len("input error: "):]}]


def test_binary_and_oversized_files(tmp_path, capsys):
    latin = tmp_path / "latin1.yaml"
    latin.write_bytes(b"name: caf\xe9\n" + RAW.encode())
    code, _, err = run(["solve", latin], capsys)
    assert_one_line_error(code, err, "latin1.yaml", "UnicodeDecodeError")
    big = tmp_path / "big.yaml"
    big.write_text(RAW + "#" * yamlio.MAX_FILE_BYTES + "\n")
    code, _, err = run(["solve", big], capsys)
    assert_one_line_error(code, err, "big.yaml", "limit")
    with pytest.raises(InputError, match="limit"):
        load_yaml_text(" " * (yamlio.MAX_FILE_BYTES + 1))


@pytest.mark.parametrize("text, value", [
    ("1e-4", 1e-4), ("2E3", 2000.0), (".5", 0.5), ("5.", 5.0), ("-3", -3), ("010", 10), ("0o17", 15),
    ("0x1F", 31), ("-.inf", float("-inf")), ("true", True), ("FALSE", False), ("~", None), ("null", None),
    ("yes", "yes"), ("no", "no"), ("on", "on"), ("1:30", "1:30"), ("1_000", "1_000"), ("0b101", "0b101"),
    ("2001-12-14", "2001-12-14"), ("=", "="), ("!!float 3", 3.0), ("'12'", "12"),
])
def test_plain_scalars_follow_the_yaml_1_2_core_schema(text, value):
    """Values from YAML 1.2.2 §10.3.2 (core schema tag resolution): anything else is a string."""
    got = load_yaml_text(f"a: {text}")["a"]
    assert got == value and type(got) is type(value)


def test_aliases_within_the_bound_are_expanded():
    doc = load_yaml_text("a: &p [1, 2]\nb: *p\nc: {x: *p}\n")
    assert doc == {"a": [1, 2], "b": [1, 2], "c": {"x": [1, 2]}}
    small = load_yaml_text(_bomb(levels=3))  # 9 ** 3 = 729 strings: fine
    assert len(small["l2"]) == 9 and sum(len(x) for x in small["l2"]) == 81
    # the count follows every use of an alias: 9 ** 6 = 531441 leaves > MAX_NODES
    assert 9 ** 6 > yamlio.MAX_NODES
    with pytest.raises(InputError, match="aliases"):
        load_yaml_text(_bomb(levels=6))


def test_limits_accept_their_boundary(tmp_path, capsys):
    """Exactly at each limit is still accepted (the limits are '<=', and validation goes on past them)."""
    at_name = tmp_path / "name.yaml"
    at_name.write_text("name: " + "x" * spec.MAX_NAME + "\n" + RAW)
    code, out, _ = run(["solve", at_name, "--json"], capsys)
    assert code == 0 and json.loads(out)[0]["name"] == "x" * spec.MAX_NAME
    n = SEMICLOSURE_SEARCH_LIMIT
    from optigrip.models.spec import parse_problem
    parse_problem(load_yaml_text("problem: semiclosure\n" + _regular(n)))  # validates without raising


BAD = ("problem: [prehension]\n" + TRIANGLE, _nested(600), "problem: prehension\n? [a, b]\n: 1\n",
       RAW + "solver: {name: ipopt, options: {ipopt: {no_such_option: 1}}}\n", "weight: 1:30\n" + RAW)


@pytest.mark.parametrize("workers", [1, 2])
def test_bad_files_never_cost_the_good_ones(tmp_path, capsys, workers):
    folder = tmp_path / "batch"
    folder.mkdir()
    for src in (CASE1, CASE3):
        (folder / src.name).write_text(src.read_text())
    for i, text in enumerate(BAD):
        (folder / f"bad-{i}.yaml").write_text(text)
    code, out, err = run(["solve", folder, "--json", "--workers", workers], capsys)
    assert code == 2
    data = json.loads(out)
    by_name = {Path(d["file"]).stem: d for d in data}
    assert len(data) == 2 + len(BAD)
    for name, value in PAPER.items():
        assert by_name[name]["status"] == "optimal"
        assert by_name[name]["objective"]["value"] == pytest.approx(value, abs=1e-4)
    assert all(by_name[f"bad-{i}"]["status"] == "error" for i in range(len(BAD)))
    assert len(err.strip().splitlines()) == len(BAD) and "Traceback" not in err

    code, out, err = run(["solve", folder, "--workers", workers], capsys)  # text mode too
    assert code == 2 and "Traceback" not in out + err
    assert "0.0383147" in out and "0.167396" in out
    assert all(f"bad-{i}.yaml" in out for i in range(len(BAD)))


def test_names_are_sanitised_in_text_output(tmp_path, capsys):
    path = tmp_path / "evil.yaml"
    path.write_text('name: "line one\\nline two\\u001b[31m [bold]x[/bold]\\t"\n' + RAW)
    code, out, err = run(["solve", path], capsys)
    assert code == 0, err
    assert "\x1b" not in out and "\t" not in out
    assert "line one\\nline two\\x1b[31m [bold]x[/bold]\\t" in out  # escaped, markup shown literally
    assert not any(line.startswith("line two") for line in out.splitlines())
    code, out, _ = run(["solve", path, "--json"], capsys)  # JSON keeps the name exactly
    assert json.loads(out)[0]["name"] == "line one\nline two\x1b[31m [bold]x[/bold]\t"
