"""A newcomer's first run (issue 24 §1, §7): ``python -m optigrip``, the typed wheel, ``optigrip demos DIR``
and folders of JSON problem files."""
from __future__ import annotations

import ast
import json
import subprocess
import sys
from fnmatch import fnmatch

import pytest
import yaml

from tests.conftest import PROBLEMS_DIR, ROOT

CASE1, CASE3 = PROBLEMS_DIR / "fourth-finger-case1.yaml", PROBLEMS_DIR / "fourth-finger-case3.yaml"


def _main(argv, capsys):
    from optigrip import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _package_data() -> dict[str, list[str]]:
    """setup.py's ``package_data``, read from its source (a literal), not by running setuptools."""
    call = next(n for n in ast.walk(ast.parse((ROOT / "setup.py").read_text()))
                if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "setup")
    return ast.literal_eval(next(k.value for k in call.keywords if k.arg == "package_data"))


def _expected_demo_files() -> set[str]:
    """Every bundled problem file and every outline file one of them reads (``object.file``)."""
    names = {p.name for p in PROBLEMS_DIR.glob("*.yaml")}
    for p in PROBLEMS_DIR.glob("*.yaml"):
        obj = (yaml.safe_load(p.read_text()) or {}).get("object") or {}
        if isinstance(obj, dict) and obj.get("file"):
            names.add(obj["file"])
    return names


def test_main_module_is_the_cli_and_exits_with_its_code(tmp_path, monkeypatch, capsys):
    """``optigrip/__main__.py`` run as ``__main__`` (what ``python -m optigrip`` does), in-process."""
    import runpy

    (tmp_path / "a-file").write_text("x")
    monkeypatch.setattr(sys, "argv", ["optigrip", "demos", str(tmp_path / "a-file")])
    with pytest.raises(SystemExit) as info:
        runpy.run_module("optigrip", run_name="__main__")
    assert info.value.code == 2 and "a-file is a file" in capsys.readouterr().err


@pytest.mark.slow
def test_python_dash_m_runs_the_cli_and_returns_its_exit_code(tmp_path):
    """``python -m optigrip`` is the CLI: here its ``demos`` command refusing a file, exit 2 passed through."""
    (tmp_path / "a-file").write_text("x")
    bad = subprocess.run([sys.executable, "-m", "optigrip", "demos", tmp_path / "a-file"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "a-file is a file" in bad.stderr and "Traceback" not in bad.stderr


def test_the_wheel_ships_py_typed_and_every_demo_file():
    data = _package_data()
    assert (ROOT / "optigrip" / "py.typed").is_file()
    assert any(fnmatch("py.typed", pattern) for pattern in data["optigrip"])
    missing = [n for n in _expected_demo_files() if not any(fnmatch(n, p) for p in data["optigrip.problems"])]
    assert not missing, f"demo files not in package_data: {missing}"


def test_demos_copies_every_problem_and_outline_and_refuses_to_overwrite(tmp_path, capsys):
    target = tmp_path / "new" / "demos"
    code, out, _ = _main(["demos", target], capsys)
    assert code == 0 and "optigrip solve" in out
    copied = {p.name for p in target.iterdir()}
    assert copied == _expected_demo_files()
    assert all((target / n).read_bytes() == (PROBLEMS_DIR / n).read_bytes() for n in copied)

    edited = target / CASE3.name
    edited.write_text("# mine\n")
    code, out, err = _main(["demos", target], capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "--force" in err
    assert edited.read_text() == "# mine\n"  # nothing copied
    code, _, _ = _main(["demos", target, "--force", "-q"], capsys)
    assert code == 0 and edited.read_bytes() == CASE3.read_bytes()


def test_copied_demos_read_their_outline_files_from_the_copy(tmp_path, capsys):
    import optigrip

    assert _main(["demos", tmp_path, "-q"], capsys)[0] == 0
    copy = optigrip.load(tmp_path / "l-bracket-dxf.yaml")
    here = optigrip.load(PROBLEMS_DIR / "l-bracket-dxf.yaml")
    assert copy.polygon.vertices.tolist() == here.polygon.vertices.tolist()


def test_a_folder_stands_for_its_json_problem_files_too(tmp_path, capsys):
    from optigrip.cli import expand_paths

    doc = yaml.safe_load(CASE3.read_text())
    (tmp_path / "case3.json").write_text(json.dumps(doc, indent="\t"))  # tabs: valid JSON, not YAML
    (tmp_path / "case1.yaml").write_text(CASE1.read_text())
    (tmp_path / "notes.txt").write_text("not a problem")
    assert [p.rsplit("/", 1)[-1] for p in expand_paths([str(tmp_path)])] == ["case1.yaml", "case3.json"]
    code, out, _ = _main(["solve", "--json", "-q", tmp_path], capsys)
    rows = {r["name"]: r for r in json.loads(out)}
    assert code == 0 and set(rows) == {"fourth-finger-case1", "fourth-finger-case3"}
    # paper 001, Section IV: Case 3's optimum Q = 0.1674 (the file's expect block, met)
    assert abs(rows["fourth-finger-case3"]["objective"]["value"] - 0.1674) < 1e-4


def test_a_results_file_in_the_folder_is_an_input_error_naming_it(tmp_path, capsys):
    (tmp_path / "case3.yaml").write_text(CASE3.read_text())
    (tmp_path / "out.json").write_text(json.dumps([{"name": "x", "status": "optimal"}]))
    code, out, err = _main(["solve", "-q", tmp_path], capsys)
    assert code == 2 and "out.json" in err and "fourth-finger-case3" in out
