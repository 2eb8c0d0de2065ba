"""A non-editable install from another directory: only `optigrip` lands in site-packages, and bare
`optigrip` solves the demos shipped as package data (slow: builds and installs a wheel)."""
from __future__ import annotations

import shutil
import subprocess
import sysconfig
import venv
from pathlib import Path

import pytest

from tests.conftest import ROOT


@pytest.mark.slow
def test_non_editable_install_ships_one_namespace_and_the_demos(tmp_path):
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    site = Path(subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    # the dependencies come from the environment running the tests (CI's fresh venv, not the system
    # python): its site folders go on the new venv's path after the venv's own, and a plain path entry in a
    # .pth file does not run the .pth files there, so the checkout's editable install stays invisible
    deps = {sysconfig.get_paths()[k] for k in ("purelib", "platlib")}
    (site / "_test_dependencies.pth").write_text("".join(f"{d}\n" for d in sorted(deps)))
    before = {p.name for p in site.iterdir()}
    src = tmp_path / "src"  # a copy, so the build leaves nothing in the checkout
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".git", "build", "*.egg-info", "__pycache__", ".*cache*"))
    subprocess.run([py, "-m", "pip", "install", "--quiet", "--no-deps", str(src)], cwd=tmp_path, check=True)
    new = {p.name for p in site.iterdir()} - before
    assert {n for n in new if not n.endswith(".dist-info")} == {"optigrip"}, new
    assert any(n.startswith("optigrip-") and n.endswith(".dist-info") for n in new)

    code = "import optigrip, sys; print(optigrip.__version__, optigrip.__file__); sys.exit(0)"
    out = subprocess.run([py, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True).stdout
    assert str(site) in out
    demo = subprocess.run([env_dir / "bin" / "optigrip"], cwd=tmp_path, capture_output=True, text=True)
    assert demo.returncode == 0, demo.stderr[-2000:]
    assert "fourth-finger-case3" in demo.stdout and "Traceback" not in demo.stderr
    assert (site / "optigrip" / "py.typed").is_file()  # type checkers read the typed results
    copied = subprocess.run([py, "-m", "optigrip", "demos", tmp_path / "demos"], cwd=tmp_path, capture_output=True,
                            text=True)
    assert copied.returncode == 0, copied.stderr[-2000:]
    solved = subprocess.run([env_dir / "bin" / "optigrip", "solve", "-q", tmp_path / "demos" / "l-bracket-dxf.yaml",
                             tmp_path / "demos" / "fourth-finger-case3.yaml"], cwd=tmp_path, capture_output=True,
                            text=True)
    assert solved.returncode == 0, solved.stderr[-2000:]
