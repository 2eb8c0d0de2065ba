"""The unit tier says what it needs: ``tests/unit`` passes with CasADi not installed.

A stand-in ``casadi`` package that refuses to import is put first on ``PYTHONPATH`` (inherited by any
subprocess a test starts), and the folder's default tier is run against it.
"""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT


@pytest.mark.slow
def test_the_unit_tier_runs_without_casadi(tmp_path):
    fake = tmp_path / "casadi"
    fake.mkdir()
    (fake / "__init__.py").write_text('raise ImportError("casadi is not installed (the unit tier must not need it)")\n')
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
    probe = subprocess.run([sys.executable, "-c", "import casadi"], env=env, capture_output=True, text=True)
    assert probe.returncode != 0 and "not installed" in probe.stderr  # the stand-in is what imports
    out = subprocess.run([sys.executable, "-m", "pytest", "tests/unit", "-o", "addopts=", "-m", "not slow", "-n", "0",
                          "-q", "-p", "no:cacheprovider"], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=900)
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
    assert " passed" in out.stdout and "error" not in out.stdout.splitlines()[-1]
