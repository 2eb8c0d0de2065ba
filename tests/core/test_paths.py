"""Outline files outside the problem's folder (issue 18, §4): refused unless the user allows them, and
no message ever quotes text read from a file.

The folders, symlinks and "secret" files are built here, in temporary folders.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import optigrip
from optigrip.models.errors import InputError
from optigrip.models.spec import load_problem, parse_problem
from tests.conftest import ROOT

WKT = "POLYGON ((0 0, 4 0, 4 3, 0 3, 0 0))"
SECRET = "root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n"


@pytest.fixture
def layout(tmp_path):
    """``parts/`` holds the problem files; ``outside/`` a good outline and a secret one."""
    parts, outside = tmp_path / "parts", tmp_path / "outside"
    parts.mkdir()
    outside.mkdir()
    (outside / "part.wkt").write_text(WKT)
    (outside / "secret.wkt").write_text(SECRET)
    (parts / "inside.wkt").write_text(WKT)
    return parts, outside


def _problem(folder: Path, file: str, name: str = "p") -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(f"problem: semiclosure\nedges: [0, 1, 2, 3]\nobject: {{file: '{file}'}}\n")
    return path


def _refused(path: Path, **kw) -> InputError:
    with pytest.raises(InputError) as info:
        load_problem(path, **kw)
    return info.value


@pytest.mark.parametrize("how", ["dotdot", "absolute", "symlink-file", "symlink-folder"])
def test_a_file_outside_the_problem_folder_is_refused_unless_allowed(layout, how):
    parts, outside = layout
    if how == "symlink-file":
        (parts / "link.wkt").symlink_to(outside / "part.wkt")
    elif how == "symlink-folder":
        (parts / "shared").symlink_to(outside, target_is_directory=True)
    file = {"dotdot": "../outside/part.wkt", "absolute": str(outside / "part.wkt"),
            "symlink-file": "link.wkt", "symlink-folder": "shared/part.wkt"}[how]
    path = _problem(parts, file)
    err = _refused(path)
    assert err.key == "object.file" and "outside the problem file's folder" in err.message
    assert "--allow-outside" in err.message and "allow_outside=True" in err.message
    assert load_problem(path, allow_outside=True).polygon.n == 4
    assert optigrip.load(path, allow_outside=True).polygon.n == 4
    with pytest.raises(InputError, match="outside"):
        optigrip.load(path)


def test_files_inside_the_folder_are_read(layout):
    parts, _ = layout
    (parts / "sub").mkdir()
    (parts / "sub" / "deep.wkt").write_text(WKT)
    for file in ("inside.wkt", "./inside.wkt", "sub/../inside.wkt", "sub/deep.wkt", str(parts / "inside.wkt")):
        assert load_problem(_problem(parts, file)).polygon.n == 4


def test_a_problem_without_a_folder_resolves_against_the_working_folder(layout, monkeypatch):
    """stdin, text and mappings: relative paths from the working folder, and the same rule."""
    parts, outside = layout
    monkeypatch.chdir(parts)
    data = {"problem": "semiclosure", "edges": [0, 1, 2, 3], "object": {"file": "inside.wkt"}}
    assert optigrip.from_dict(data).polygon.n == 4
    assert parse_problem(dict(data), "<stdin>").polygon.n == 4
    away = {**data, "object": {"file": "../outside/part.wkt"}}
    for call in (lambda **kw: optigrip.from_dict(away, **kw),
                 lambda **kw: optigrip.loads("problem: semiclosure\nedges: [0, 1, 2, 3]\n"
                                             "object: {file: ../outside/part.wkt}\n", **kw),
                 lambda **kw: parse_problem(dict(away), "<stdin>", **kw)):
        with pytest.raises(InputError, match="outside"):
            call()
        assert call(allow_outside=True).polygon.n == 4


@pytest.mark.parametrize("suffix, content", [
    (".wkt", SECRET), (".geojson", SECRET), (".svg", SECRET), (".dxf", SECRET),
    (".wkt", "POLYGON ((0 0, 4 0, 4 3, 0 3, root:x:0:0))"), (".geojson", '{"type": "root:x:0:0"}'),
])
def test_a_parse_error_never_echoes_the_file(layout, suffix, content):
    """A copy of a passwd file as the outline: the message names the file and where, never its text."""
    parts, _ = layout
    (parts / f"secret{suffix}").write_text(content)
    err = _refused(_problem(parts, f"secret{suffix}"))
    assert err.key == "object.file" and f"secret{suffix}" in err.message
    for word in ("root:x", "bin/bash", "daemon", "ROOT"):
        assert word not in str(err), str(err)
    if suffix == ".wkt":
        assert "line 1, column" in err.message and "expected" in err.message


def test_cli_allow_outside(layout, capsys):
    """compile and compare load the file themselves: refused (exit 2, one line), then allowed by the flag."""
    from optigrip import cli

    parts, _ = layout
    path = _problem(parts, "../outside/part.wkt")
    assert cli.main(["compile", str(path)]) == 2
    _, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "outside the problem file's folder" in lines[0] and "Traceback" not in err
    assert cli.main(["compile", "--allow-outside", str(path)]) == 0
    assert cli.main(["compare", str(path), "--solvers", "ipopt"]) == 2
    capsys.readouterr()
    parser = cli.build_parser()
    for command in ("solve", "check", "compile", "compare"):
        assert parser.parse_args([command, str(path)]).allow_outside is False
        assert parser.parse_args([command, "--allow-outside", str(path)]).allow_outside is True


@pytest.mark.slow
def test_cli_subprocess_refuses_a_symlink_out(layout):
    parts, outside = layout
    (parts / "link.wkt").symlink_to(outside / "secret.wkt")
    path = _problem(parts, "link.wkt")
    run = subprocess.run([sys.executable, str(ROOT / "solve.py"), "solve", str(path)], capture_output=True,
                         text=True, timeout=300, env={**os.environ, "NO_COLOR": "1"})
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "outside the problem file's folder" in lines[0] and "root:x" not in run.stderr
    assert "Traceback" not in run.stderr
