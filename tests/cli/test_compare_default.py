"""Issue 24 §6: ``compare`` runs by default the plugins that apply to the problem's kind, says which it
skipped and why, runs a named plugin anyway, and exits 1 when a solver run fails where the reference
succeeds (unless ``--allow-failures``)."""
from __future__ import annotations

import pytest

from optigrip.formulations.plugins import plugins
from optigrip.models import registry
from optigrip.reporting.comparison import ProblemReport, Row
from tests.conftest import PROBLEMS_DIR, run_cli

CASE3 = PROBLEMS_DIR / "fourth-finger-case3.yaml"


def test_applicability_is_declared_data_on_the_plugins():
    from optigrip.compare import applicable

    for kind in registry.kinds():
        assert plugins()["scpgen"].skip_reason(kind)  # scpgen refuses SX functions: never by default
        assert plugins()["ipopt"].skip_reason(kind) is None
    run, skipped = applicable("fourth-finger", ["ipopt", "scpgen", "slsqp"])
    assert run == ["ipopt", "slsqp"] and [s for s, _ in skipped] == ["scpgen"] and "SX" in skipped[0][1]
    blocksqp = plugins()["blocksqp"]
    assert applicable("force-closure", ["blocksqp"])[1][0][1] == blocksqp.skip_reason("force-closure")
    assert applicable("prehension", ["blocksqp"]) == (["blocksqp"], [])


def _report(solver_ok: bool, reference_ok: bool = True) -> ProblemReport:
    ref = Row("p", "fourth-finger", "reference: x", "optimal", 1.0, 1.0, 0.0, None, None, None, reference_ok)
    row = Row("p", "fourth-finger", "ipopt", "optimal" if solver_ok else "failed", 1.0, 1.0, 0.0, 3, 0.1, 0.1,
              solver_ok)
    return ProblemReport("p", "fourth-finger", "p.yaml", "x", 1.0, (ref, row), skipped=(("scpgen", "no SX"),))


@pytest.mark.parametrize("solver_ok, reference_ok, flags, code", [
    (False, True, [], 1), (False, True, ["--allow-failures"], 0), (True, True, [], 0), (False, False, [], 0)])
def test_exit_code_says_a_failed_solver_run(monkeypatch, capsys, solver_ok, reference_ok, flags, code):
    import optigrip.compare
    from optigrip.cli import main

    seen = {}

    def fake(problems, solvers, **kw):
        seen.update(kw, solvers=list(solvers))
        return [_report(solver_ok, reference_ok)]

    monkeypatch.setattr(optigrip.compare, "compare", fake)
    assert main(["compare", str(CASE3), "--solvers", "ipopt", *flags]) == code
    assert seen["only_applicable"] is False and seen["solvers"] == ["ipopt"]  # a named plugin still runs
    out = capsys.readouterr().out
    assert "skipped scpgen (no SX)" in out
    assert ("failed where the reference succeeded" in out) == (not solver_ok and reference_ok)


def test_default_solvers_are_filtered_by_kind(monkeypatch, capsys):
    import optigrip.compare
    from optigrip.cli import main

    seen = {}
    monkeypatch.setattr(optigrip.compare, "compare", lambda p, s, **kw: seen.update(kw) or [_report(True)])
    assert main(["compare", str(CASE3)]) == 0
    assert seen["only_applicable"] is True


@pytest.mark.slow
def test_compare_cli_skips_scpgen_by_default_and_fails_when_it_is_named():
    named = run_cli("compare", CASE3, "--solvers", "ipopt,scpgen", "--repeat", "1", timeout=300)
    assert named.returncode == 1, named.stderr
    assert "scpgen on fourth-finger-case3" in " ".join(named.stdout.split())
    allowed = run_cli("compare", CASE3, "--solvers", "ipopt,scpgen", "--repeat", "1", "--allow-failures",
                      timeout=300)
    assert allowed.returncode == 0, allowed.stderr
