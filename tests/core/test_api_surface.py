"""The public surface below the problem level (``optigrip.backends``, ``optigrip.references``) and the
benchmarks' use of nothing else."""
from __future__ import annotations

import ast
import subprocess
import sys

import numpy as np
import pytest

import optigrip
from tests.conftest import ROOT

PUBLIC = {"optigrip", "optigrip.backends", "optigrip.references"}
#: Every benchmark script (issue 10: benchmarks use only the public API).
BENCHES = tuple(sorted(p.name for p in (ROOT / "benchmarks").glob("*.py")))


def test_all_lists_the_surface_and_import_stays_lean():
    for name in ("backends", "references", "families", "run_batch", "solve", "from_polygon"):
        assert name in optigrip.__all__
    out = subprocess.run([sys.executable, "-c", "import sys, optigrip; optigrip.__all__; "
                          "print(sorted(m for m in ('casadi', 'matplotlib', 'cvxpy', 'scipy') if m in sys.modules))"],
                         cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("name", BENCHES)
def test_benchmarks_import_only_the_public_api(name):
    tree = ast.parse((ROOT / "benchmarks" / name).read_text(encoding="utf-8"))
    used = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("optigrip"):
            used.add(node.module)
        elif isinstance(node, ast.Import):
            used |= {a.name for a in node.names if a.name.startswith("optigrip")}
    assert used <= PUBLIC, used - PUBLIC
    assert "optigrip.formulations" not in (ROOT / "benchmarks" / name).read_text(encoding="utf-8")


def test_backends_run_the_problems_own_structure():
    from optigrip import backends

    problem = optigrip.load(ROOT / "problems" / "fourth-finger-case1.yaml")
    (nlp, inst), = backends.nlps(problem)
    sol = backends.run(backends.compile(nlp, "ipopt"), nlp, inst, "ipopt")
    stacked = backends.solve_stacked(nlp, [inst] * 4, k=4)
    ref = optigrip.solve(problem)  # its check: paper 001's Proposition 3 (paper: Q = 0.0383)
    assert sol.ok and -sol.f == pytest.approx(ref.check.value, rel=1e-5)
    assert all(s.ok and s.f == pytest.approx(sol.f, rel=1e-6) for s in stacked)


def test_proposition3_reproduces_paper_001_case1():
    from optigrip.references import proposition3

    e = proposition3([0.0, 4.9574, 2.7744], [-0.2, 0.5, 1.0], 4.1123, (-2.4630, -0.1609))
    assert e.Q == pytest.approx(0.0383, abs=1e-4) and e.tau_opt == pytest.approx(-2.4630, abs=1e-4)


def test_contact_sampler_scores_the_solved_grip_as_the_solver_does():
    from optigrip.references import contact_sampler

    for kind, keys in (("force-closure", {}), ("friction-grasp", {"contacts": 2, "friction": 0.5})):
        a = 0.1 + 2 * np.pi * np.arange(6) / 6
        problem = optigrip.from_polygon(np.c_[np.cos(a), 1.4 * np.sin(a)], kind, **keys)
        r = optigrip.solve(problem)
        sampler = contact_sampler(problem)
        edges = np.array([[f.edge for f in r.fingers]])
        at = np.array([[f.at for f in r.fingers]])
        assert sampler.contacts == len(r.fingers) and sampler.n_edges == 6
        # independent of the NLP: the vectorised exact ε at the reported grip is the reported ε
        assert float(sampler.epsilon(edges, at)[0]) == pytest.approx(r.objective.value, rel=1e-6)


def test_backends_instances_are_a_searchs_own_nlps():
    """``optigrip.backends.instances``: same-structure NLPs of a force-closure search.  Scored by the
    independent vectorised ε (``references.contact_sampler``) at each solution, none beats the search's
    certified answer, and the best-bounded ones include it."""
    import numpy as np

    import optigrip
    from optigrip import backends
    from optigrip.references import contact_sampler

    a = np.linspace(0, 2 * np.pi, 9)[:-1]
    problem = optigrip.from_polygon(np.c_[1.4 * np.cos(a), np.sin(a)], "force-closure")
    res = optigrip.solve(problem, top=1)
    nlp, insts, edges = backends.instances(problem, 40)
    sols = backends.solve_stacked(nlp, insts)
    assert len(insts) == len(edges) == 40 and sum(s.ok for s in sols) >= 36
    eps = contact_sampler(problem).epsilon(edges, np.array([s.x[:4] for s in sols]))
    best = res.objective.value
    assert eps.max() <= best * (1 + 1e-7) and eps.max() >= best * (1 - 1e-7)
