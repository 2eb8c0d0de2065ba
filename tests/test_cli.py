"""The CLI as a user runs it: `solve --json` (pure JSON on stdout), batches, `--workers`, `check`, errors.

These run ``python solve.py`` in a subprocess, so plugin output written at the C level would show up
in the captured stdout and break the JSON parse.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import PROBLEMS_DIR, ROOT

SOLVE = [sys.executable, str(ROOT / "solve.py")]
# raw-form fourth-finger problems: paper 001's two examples, the quickest bundled problems
CASE1 = PROBLEMS_DIR / "fourth-finger-case1.yaml"
CASE3 = PROBLEMS_DIR / "fourth-finger-case3.yaml"
PAPER = {"fourth-finger-case1": 0.0383, "fourth-finger-case3": 0.1674}  # paper 001, Section IV


def run(*args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([*SOLVE, *map(str, args)], capture_output=True, text=True, timeout=120, cwd=cwd)


def same(a, b, path="") -> list[str]:
    """Differences between two results' JSON, ignoring timings; numbers equal to 1e-6 (relative).

    The tolerance absorbs certificate bisections that stop a few ulps apart in another process.
    """
    if isinstance(a, dict) and isinstance(b, dict):
        keys = {k for k in a.keys() | b.keys() if "seconds" not in k and "time" not in k}
        return [d for k in sorted(keys) for d in same(a.get(k), b.get(k), f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in same(x, y, f"{path}[{i}]")]
    if isinstance(a, float) and isinstance(b, float):
        return [] if a == pytest.approx(b, rel=1e-6, abs=1e-9) else [f"{path}: {a} != {b}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def test_json_stdout_is_one_array_with_one_object_per_file():
    proc = run("solve", CASE1, CASE3, "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)  # nothing else on stdout
    assert [d["name"] for d in data] == ["fourth-finger-case1", "fourth-finger-case3"]
    for d in data:
        assert d["status"] == "optimal" and d["check"]["agrees"] is True
        assert d["objective"]["value"] == pytest.approx(PAPER[d["name"]], abs=1e-4)


def test_chatty_plugin_stays_off_json_stdout():
    """feasiblesqpmethod prints debug lines from C++ whatever its options; --json must stay parseable."""
    proc = run("solve", CASE3, "--json", "--solver", "feasiblesqpmethod")
    data = json.loads(proc.stdout)
    assert len(data) == 1 and data[0]["solver"]["name"] == "feasiblesqpmethod"


def test_directory_and_workers_match_serial():
    """The whole bundled directory (every kind), serially and over two worker processes."""
    files = sorted(p.name for p in PROBLEMS_DIR.glob("*.yaml"))
    serial = run("solve", PROBLEMS_DIR, "--json")
    parallel = run("solve", PROBLEMS_DIR, "--json", "--workers", "2")
    assert serial.returncode == parallel.returncode == 0, parallel.stderr
    a, b = json.loads(serial.stdout), json.loads(parallel.stdout)
    assert [Path(x["file"]).name for x in a] == files
    assert [same(x, y) for x, y in zip(a, b)] == [[]] * len(a)


def test_input_error_exits_2_and_stays_in_json(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("problem: fourth-finger\nwrenches: [{angle: 0, torque: 0}]\nbogus: 1\n")
    proc = run("solve", CASE1, bad, "--json")
    assert proc.returncode == 2
    data = json.loads(proc.stdout)
    assert [d["status"] for d in data] == ["optimal", "error"]
    assert "bad.yaml" in data[1]["error"]
    assert run("solve", CASE1, "--plot", tmp_path / "x.gif").returncode == 2  # plot suffix checked first


def _with_expect(src: Path, dst: Path, value: float) -> Path:
    data = yaml.safe_load(src.read_text())
    data["expect"] = {"value": value, "tolerance": 1e-4}
    dst.write_text(yaml.safe_dump(data))
    return dst


def test_check_passes_right_and_fails_wrong_expect(tmp_path):
    good = tmp_path / "good"
    good.mkdir()
    _with_expect(CASE3, good / "case3.yaml", PAPER["fourth-finger-case3"])
    proc = run("check", good)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "1 passed, 0 failed" in proc.stdout

    wrong = tmp_path / "wrong"
    wrong.mkdir()
    _with_expect(CASE3, wrong / "case3.yaml", PAPER["fourth-finger-case3"])
    _with_expect(CASE1, wrong / "case1-wrong.yaml", 0.05)  # paper 001: Q = 0.0383, so this must miss
    proc = run("check", wrong)
    assert proc.returncode == 1
    assert "1 passed, 1 failed" in proc.stdout and "expect missed" in proc.stdout


def test_check_input_error_exits_2(tmp_path):
    (tmp_path / "broken.yaml").write_text("problem: nonsense\n")
    assert run("check", tmp_path).returncode == 2


def test_demo_summary_on_a_small_demo_dir(tmp_path, monkeypatch, capsys):
    """`python solve.py` with no arguments: the summary over the demo directory (here two quick files)."""
    from optigrip import cli as solve

    for src in (CASE1, CASE3):
        (tmp_path / src.name).write_text(src.read_text())
    monkeypatch.setattr(solve, "demo_dir", lambda: tmp_path)
    assert solve.main([]) == 0
    out = capsys.readouterr().out
    assert "fourth-finger-case1" in out and "fourth-finger-case3" in out and "0.0383" in out
