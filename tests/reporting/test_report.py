"""Solver comparison report: the files exist and hold the rows; broken or missing solvers are rows."""
from __future__ import annotations

import csv
import functools
import json
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import casadi
import pytest

import optigrip
from optigrip.compare import run_cell
from optigrip.formulations.backend import available_solvers
from tests.conftest import PROBLEMS_DIR, ROOT

CASE3 = PROBLEMS_DIR / "fourth-finger-case3.yaml"
PAPER_Q = 0.1674  # paper 001, Section IV, Case 3
SOLVERS = [s for s in ("ipopt", "sqpmethod", "slsqp") if s in available_solvers()]
#: A plugin that loads here but cannot solve these NLPs (scpgen refuses SX functions): a failed row.
FAILING = "scpgen"


@functools.cache
def comparison_report():
    """Run ``compare --out`` once per test process (shared with the browser tests); (process, out dir)."""
    out = Path(tempfile.mkdtemp(prefix="optigrip-report-"))
    solvers = ",".join(SOLVERS + [FAILING])
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "compare", str(CASE3), "--solvers", solvers,
                           "--repeat", "2", "--out", str(out), "--allow-failures"], capture_output=True, text=True,
                          timeout=300)  # scpgen, named, fails: --allow-failures keeps the exit 0
    return proc, out


@pytest.fixture(scope="session")
def report():
    return comparison_report()


def test_terminal_table(report):
    proc, _ = report
    assert proc.returncode == 0, proc.stderr
    for s in SOLVERS:
        assert s in proc.stdout
    assert FAILING in proc.stdout and "reference" in proc.stdout


def test_csv_and_json_hold_every_row(report):
    _, out = report
    with (out / "results.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["solver"] for r in rows][1:] == SOLVERS + [FAILING]
    assert rows[0]["solver"].startswith("reference")
    assert float(rows[0]["objective"]) == pytest.approx(PAPER_Q, abs=1e-4)  # the analytic reference
    for r in rows[1:-1]:  # every real solver reaches the paper's optimum on this problem
        assert r["status"] == "optimal" and r["success"] == "True"
        assert float(r["objective"]) == pytest.approx(PAPER_Q, abs=1e-4)
        assert abs(float(r["gap"])) < 1e-6
        assert float(r["time"]) >= 0 and int(r["iterations"]) >= 0
    assert rows[-1]["status"] not in ("optimal", "infeasible") and rows[-1]["success"] == "False"
    assert rows[-1]["note"].strip()  # a failed row says why
    for r in rows:  # the environment record, on every row
        assert r["env_casadi"] == casadi.__version__ and r["env_python"] == platform.python_version()
        assert r["env_optigrip"] == optigrip.__version__ and r["env_ipopt"][0].isdigit() and r["env_date"]

    data = json.loads((out / "results.json").read_text())
    problems = data["problems"]
    assert len(problems) == 1 and problems[0]["name"] == "fourth-finger-case3"
    assert [r["solver"] for r in problems[0]["rows"]] == [r["solver"] for r in rows]
    assert problems[0]["reference"]["value"] == pytest.approx(PAPER_Q, abs=1e-4)
    assert data["environment"]["casadi"] == casadi.__version__
    cells = data["summary"][0]["cells"]
    assert list(cells) == SOLVERS + [FAILING]
    assert all(cells[s]["success"] for s in SOLVERS) and not cells[FAILING]["success"]


def test_markdown_and_selfcontained_html(report):
    _, out = report
    md = (out / "report.md").read_text()
    assert "| solver | status | objective | gap |" in md
    for s in SOLVERS:
        assert f"| {s} | optimal |" in md
    assert "](fourth-finger-case3-0.png)" in md and (out / "fourth-finger-case3-0.png").stat().st_size > 1000
    assert md.index("## Summary") < md.index("## fourth-finger-case3")  # the matrix comes first
    assert f"| casadi | {casadi.__version__} |" in md and "| ipopt | " in md
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 2  # grip + solver times, embedded
    assert html.count('<table class="matrix">') == 1 and html.index('class="matrix"') < html.index("<h2 id=")
    assert f"<td>{casadi.__version__}</td>" in html
    rows_html = html.split("<table>", 1)[1].split("</table>", 1)[0]
    assert rows_html.count("<tr") == 1 + len(SOLVERS) + 2


def test_crashing_and_hanging_cells_are_rows():
    if "scpgen" in available_solvers():  # scpgen refuses SX functions at init: a plugin that raises
        cell = run_cell(optigrip.load(CASE3), "scpgen", 1, timeout=60)
        assert "error" in cell and "scpgen" in cell["error"].lower()
    cell = run_cell(optigrip.load(CASE3), "ipopt", 1000, timeout=0.05)  # cannot finish: killed, not awaited
    assert cell["status"] == "timeout"


def test_compare_json_in_process_rows():
    """--json: rows on stdout (tables on stderr); --timeout 0 runs the cells in-process."""
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "compare", str(CASE3), "--solvers", "ipopt",
                           "--repeat", "1", "--timeout", "0", "--json"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)
    assert [r["solver"] for r in rows][1:] == ["ipopt"]
    assert rows[1]["success"] is True and rows[1]["objective"] == pytest.approx(PAPER_Q, abs=1e-4)
    assert "ipopt" in proc.stderr


def _result(value, status="optimal", agrees=True):
    from optigrip.models.result import Check, Objective, Result, SolverInfo

    return Result("p", "prehension", status, Objective("total_force", "min", value), (),
                  Check("bound-W/mu", 2.0, agrees), SolverInfo("sleqp", "optimal", 0, 0.1))


def test_failed_rows_say_why_and_unknown_counts_are_dashes():
    from optigrip.compare import _row
    from optigrip.reporting.report import cells

    local = _row("p", "prehension", "sleqp", {"runs": [(_result(2.45), 0.1)], "counts_iterations": False}, 2.0)
    assert not local.success and local.note.startswith("local optimum 2.45 vs certified 2")
    assert local.iterations is None and cells(local)[4] == "—"
    disagree = _row("p", "prehension", "x", {"runs": [(_result(2.0, agrees=False), 0.1)]}, 2.0)
    assert not disagree.success and "disagrees" in disagree.note
    good = _row("p", "prehension", "ipopt", {"runs": [(_result(2.0 + 1e-9), 0.1)]}, 2.0)
    assert good.success and good.note == "" and good.iterations == 0


def test_whole_error_messages_are_kept_and_folded():
    from optigrip.compare import Row
    from optigrip.reporting.report import _html_table, _md_table

    long = "RuntimeError: .../casadi/core/function.cpp:1655:\nError in Function::call: the real cause " + "x" * 200
    row = Row("p", "k", "scpgen", "error", None, 1.0, None, None, None, None, False, note=long)
    page = _html_table([row])
    assert "<details>" in page and "the real cause" in page and "x" * 200 in page
    md = _md_table([row])
    assert "the real cause" in md and "x" * 200 in md
