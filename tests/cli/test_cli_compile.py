"""`solve.py compile`: the structure shown, and emitted files that load and compute the right thing.

The saved nlpsol is loaded back with ``casadi.Function.load`` and solved: it must reach paper 001's
Case 3 optimum (Q = 0.1674).  The generated C is compiled with the system C compiler and loaded via
``casadi.external``; its values must equal the symbolic functions' values.
"""
from __future__ import annotations

import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest

from optigrip.formulations.force_closure.solver import nlps
from optigrip.models.spec import load_problem
from tests.conftest import PROBLEMS_DIR, run_cli

CASE3 = PROBLEMS_DIR / "fourth-finger-case3.yaml"


def _structure():
    return nlps(load_problem(CASE3))[0]


def test_shows_variables_parameters_constraints_sparsity():
    nlp, _ = _structure()
    proc = run_cli("compile", CASE3)
    assert proc.returncode == 0, proc.stderr
    assert repr(nlp.key) in proc.stdout
    for name in (*nlp.x_names, *nlp.p_names):
        assert name in proc.stdout
    assert "constraint Jacobian sparsity" in proc.stdout and "Lagrangian Hessian sparsity" in proc.stdout
    jac = ca.jacobian(nlp.g, nlp.x).sparsity()
    assert f"nnz {jac.nnz()}" in proc.stdout


def test_emit_casadi_loads_and_solves(tmp_path):
    nlp, inst = _structure()
    proc = run_cli("compile", CASE3, "--emit", "casadi", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    saved = sorted(tmp_path.glob("*.casadi"))
    assert saved
    solver = ca.Function.load(str(next(p for p in saved if p.name.endswith("_ipopt.casadi"))))
    out = solver(x0=inst.x0, p=inst.p, lbx=inst.lbx, ubx=inst.ubx, lbg=nlp.lbg, ubg=nlp.ubg)
    assert -float(out["f"]) == pytest.approx(0.1674, abs=1e-4)
    fg = ca.Function.load(str(next(p for p in saved if p.name.endswith("_fg.casadi"))))
    f, g = fg(inst.x0, inst.p)
    assert np.isfinite(float(f)) and np.asarray(g).size == nlp.ng


def test_emit_c_compiles_and_matches_symbolic(tmp_path):
    nlp, inst = _structure()
    proc = run_cli("compile", CASE3, "--emit", "c", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    (source,) = tmp_path.glob("*.c")
    assert (tmp_path / (source.stem + ".h")).exists()
    text = source.read_text()
    assert "_jac_g" in text and "_hess_lag" in text
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        return  # nothing to compile with; the text checks above stand
    lib = tmp_path / "libnlp.so"
    subprocess.run([cc, "-shared", "-fPIC", "-O0", str(source), "-o", str(lib), "-lm"], check=True, timeout=120)
    ext = ca.external(f"{source.stem}_jac_g", str(lib))
    x = np.clip(inst.x0 + 0.1, inst.lbx, np.where(np.isfinite(inst.ubx), inst.ubx, 1e9))
    want = ca.Function("j", [nlp.x, nlp.p], [ca.jacobian(nlp.g, nlp.x)])(x, inst.p)
    assert np.allclose(np.asarray(ca.densify(ext(x, inst.p))), np.asarray(ca.densify(want)), atol=1e-12)


def test_emit_needs_out():
    assert run_cli("compile", CASE3, "--emit", "c").returncode == 2


@pytest.mark.parametrize("name", ["prehension-l-plate.yaml", "semiclosure-obtuse.yaml", "fourth-finger-case1.yaml"])
def test_every_kind_shows_its_structures(name, capsys):

    from optigrip import cli as solve
    from optigrip.pipeline import family_module

    problem = load_problem(PROBLEMS_DIR / name)
    structures = family_module(problem.kind).nlps(problem)
    assert solve.main(["compile", str(PROBLEMS_DIR / name)]) == 0
    out = capsys.readouterr().out
    assert f"{len(structures)} compiled structure(s)" in out
    for nlp, _ in structures:
        hess = ca.hessian(nlp.f + ca.dot(ca.SX.sym("l", nlp.ng), nlp.g), nlp.x)[0].sparsity()
        assert repr(nlp.key) in out and f"hess_lag {nlp.nx}x{nlp.nx} nnz {hess.nnz()}" in out
