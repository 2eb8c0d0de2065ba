"""Fuzz the CLI with random mutations of the bundled problems (issue 8, Deliver 5).

Whatever the document — keys deleted, duplicated or renamed, values retyped, huge, NaN or infinite
numbers, unicode, deep nesting, aliases, truncation — ``optigrip solve`` must end with exit code 0, 1
or 2, never a traceback, and with ``--json`` print strict JSON (no NaN/Infinity) with one entry for
the file whose status agrees with the exit code.  The default run is short (quick base problems, a
few dozen examples, searches over four fingers refused by a lowered limit); the long run under
``@pytest.mark.slow`` mutates every bundled problem with the real limits.
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from optigrip import cli
from tests.conftest import PROBLEMS_DIR, ROOT

QUICK = ("fourth-finger-case1", "fourth-finger-case3", "fourth-finger-hexagon", "prehension-trapezoid",
         "prehension-triangle", "semiclosure-square-infeasible")
ALL = tuple(sorted(p.stem for p in PROBLEMS_DIR.glob("*.yaml")))
BASES = {name: yaml.safe_load((PROBLEMS_DIR / f"{name}.yaml").read_text()) for name in ALL}
STATUSES = {"optimal", "infeasible", "failed", "error"}

ODD_STRINGS = ("1:30", "1_000", "yes", "no", "0x1F", "0o17", "010", "~", "-0.0", "1e999", "-.inf", ".nan",
               "prehension", "force-closure", "ipopt", "", " ", "é\u0301", "\u202e\u200b", "日本語", "\x00",
               "line\nbreak", "[red]x[/red]", "*alias", "&anchor", "!!binary", "{a: 1}", "[1, 2]", "- x")
KEYS = ("problem", "object", "vertices", "center_of_mass", "friction", "weight", "objective", "contacts",
        "margin", "edges", "torque_weight", "fingers", "wrenches", "free", "expect", "solver", "name", "edge",
        "at", "vertex", "angle", "torque", "torque_range", "value", "tolerance", "status", "options", "bogus")

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.integers(-10**40, 10**40),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from((0.0, -0.0, 1e-300, 1e300, 5e-324)),
    st.text(max_size=12), st.sampled_from(ODD_STRINGS), st.sampled_from(KEYS),
)
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.sampled_from(KEYS), inner, max_size=3)),
                      max_leaves=8)


def _paths(node, prefix=()):
    """Every (path, value) in a parsed document; a path is a tuple of keys and indices."""
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


def _set(doc, path, value):
    if not path:
        return value
    parent = doc
    for step in path[:-1]:
        parent = parent[step]
    parent[path[-1]] = value
    return doc


def _delete(doc, path):
    if not path:
        return doc
    parent = doc
    for step in path[:-1]:
        parent = parent[step]
    del parent[path[-1]]
    return doc


@st.composite
def mutated(draw, bases=QUICK) -> bytes:
    """A bundled problem, mutated in its data and then in its text."""
    doc = json.loads(json.dumps(BASES[draw(st.sampled_from(bases))]))  # a deep copy
    for _ in range(draw(st.integers(1, 3))):
        where = list(_paths(doc))
        path, node = draw(st.sampled_from(where))
        op = draw(st.sampled_from(("delete", "retype", "wrap", "rename", "add", "grow")))
        if op == "delete" and path:
            doc = _delete(doc, path)
        elif op == "retype":
            doc = _set(doc, path, draw(values))
        elif op == "wrap":
            doc = _set(doc, path, [node] if draw(st.booleans()) else {draw(st.sampled_from(KEYS)): node})
        elif op == "rename" and path and isinstance(path[-1], str):
            doc = _delete(doc, path)
            doc = _set(doc, (*path[:-1], draw(st.sampled_from(KEYS))), node)
        elif op == "add" and isinstance(node, dict):
            node[draw(st.sampled_from(KEYS))] = draw(values)
        elif op == "grow" and isinstance(node, list) and node:
            node.extend(node[: draw(st.integers(1, 3))])  # more vertices / fingers / contacts
    text = yaml.safe_dump(doc, allow_unicode=True, sort_keys=False) if draw(st.booleans()) else json.dumps(doc)
    edit = draw(st.sampled_from(("none", "none", "truncate", "insert", "duplicate", "alias", "nest", "bytes")))
    lines = text.splitlines(keepends=True)
    if edit == "truncate":
        text = text[: draw(st.integers(0, len(text)))]
    elif edit == "insert":
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.text(max_size=8)) + text[at:]
    elif edit == "duplicate" and lines:
        i = draw(st.integers(0, len(lines) - 1))
        text = "".join(lines[: i + 1] + lines[i:])
    elif edit == "alias":
        n = draw(st.integers(1, 9))
        bomb = 'z0: &z0 ["a", "b", "c", "d", "e", "f", "g", "h", "i"]\n' + "".join(
            f"z{i}: &z{i} [" + ", ".join([f"*z{i - 1}"] * 9) + "]\n" for i in range(1, n))
        text = bomb + text if not text.lstrip().startswith("{") else text
    elif edit == "nest":
        depth = draw(st.sampled_from((3, 63, 64, 65, 500, 3000)))
        text = text + "\nextra: " + "[" * depth + "]" * depth + "\n"
    raw = text.encode("utf-8", errors="surrogatepass")
    if edit == "bytes":
        at = draw(st.integers(0, len(raw)))
        raw = raw[:at] + draw(st.binary(max_size=4)) + raw[at:]
    return raw


def _strict(text: str):
    def refuse(token):
        raise ValueError(f"not strict JSON: {token}")
    return json.loads(text, parse_constant=refuse)


def check_once(raw: bytes, folder: Path, capsys) -> None:
    path = folder / "fuzz.yaml"
    path.write_bytes(raw)
    code = cli.main(["solve", str(path), "--json"])
    out, err = capsys.readouterr()
    assert code in (0, 1, 2), (code, err)
    assert "Traceback" not in out + err and "internal error" not in err, err
    data = _strict(out)
    assert isinstance(data, list) and len(data) == 1 and data[0]["status"] in STATUSES, out[:500]
    assert (code == 2) == (data[0]["status"] == "error"), (code, data[0]["status"])
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("input error: "), err
    code_text = cli.main(["solve", str(path), "-q"])  # text mode: same exit code, no traceback
    out, err = capsys.readouterr()
    assert code_text == code and "Traceback" not in out + err


@pytest.fixture
def folder():
    with tempfile.TemporaryDirectory() as d:
        yield Path(d)


@pytest.fixture
def small_searches(monkeypatch):
    """The default run keeps four-finger searches out (they take seconds each): they become input errors."""
    from optigrip.formulations.force_closure import family as fc
    from optigrip.formulations.prehension import family as pre
    from optigrip.formulations.semiclosure import family as semi

    monkeypatch.setattr(semi, "SEARCH_LIMIT", 0)
    monkeypatch.setattr(fc, "SEARCH_LIMIT", 0)
    monkeypatch.setattr(pre, "SEARCH_LIMIT", 6)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                   HealthCheck.too_slow])
@given(raw=mutated())
def test_fuzz_cli_quick(raw, folder, capsys, small_searches):
    check_once(raw, folder, capsys)


@pytest.mark.slow
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                    HealthCheck.too_slow])
@given(raw=mutated(bases=ALL))
def test_fuzz_cli_long(raw, folder, capsys):
    check_once(raw, folder, capsys)


def test_fuzz_smoke_in_a_subprocess(tmp_path):
    """A few fixed mutations through ``python solve.py`` itself: real descriptors, real exit codes."""
    docs = {"ok.yaml": (PROBLEMS_DIR / "fourth-finger-case1.yaml").read_bytes(),
            "list-kind.yaml": b"problem: [prehension]\n",
            "deep.yaml": b"a: " + b"[" * 2000 + b"]" * 2000 + b"\n",
            "bytes.yaml": b"problem: \xff\xfe\n",
            "nan.yaml": b"problem: prehension\nobject: {vertices: [[0, 0], [1, 0], [.nan, 1]]}\n"}
    for name, raw in docs.items():
        (tmp_path / name).write_bytes(raw)
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "solve", str(tmp_path), "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    data = _strict(proc.stdout)
    status = {Path(d["file"]).name: d["status"] for d in data}
    assert status == {"bytes.yaml": "error", "deep.yaml": "error", "list-kind.yaml": "error", "nan.yaml": "error",
                      "ok.yaml": "optimal"}
    assert len(proc.stderr.strip().splitlines()) == 4
