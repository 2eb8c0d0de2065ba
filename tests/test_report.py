"""Solver comparison report: the files exist and hold the rows; broken or missing solvers are rows."""
from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest

from optigrip.formulations.backend import KNOWN_PLUGINS, available_solvers
from optigrip.reporting.compare import run_cell
from tests.conftest import PROBLEMS_DIR, ROOT

CASE3 = PROBLEMS_DIR / "fourth-finger-case3.yaml"
PAPER_Q = 0.1674  # paper 001, Section IV, Case 3
SOLVERS = [s for s in ("ipopt", "sqpmethod", "slsqp") if s in available_solvers()]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    # a real plugin that does not load here is an "unavailable" row (a name that is no plugin is exit 2)
    missing = next(p for p in KNOWN_PLUGINS if p not in available_solvers())
    solvers = ",".join(SOLVERS + [missing])
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "compare", str(CASE3), "--solvers", solvers,
                           "--repeat", "2", "--out", str(out)], capture_output=True, text=True, timeout=300)
    return proc, out


def test_terminal_table(report):
    proc, _ = report
    assert proc.returncode == 0, proc.stderr
    for s in SOLVERS:
        assert s in proc.stdout
    assert "unavailable" in proc.stdout and "reference" in proc.stdout


def test_csv_and_json_hold_every_row(report):
    _, out = report
    with (out / "results.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["solver"] for r in rows][1:] == SOLVERS + [next(p for p in KNOWN_PLUGINS if p not in available_solvers())]
    assert rows[0]["solver"].startswith("reference")
    assert float(rows[0]["objective"]) == pytest.approx(PAPER_Q, abs=1e-4)  # the analytic reference
    for r in rows[1:-1]:  # every real solver reaches the paper's optimum on this problem
        assert r["status"] == "optimal" and r["success"] == "True"
        assert float(r["objective"]) == pytest.approx(PAPER_Q, abs=1e-4)
        assert abs(float(r["gap"])) < 1e-6
        assert float(r["time"]) >= 0 and int(r["iterations"]) >= 0
    assert rows[-1]["status"] == "unavailable" and rows[-1]["success"] == "False"

    data = json.loads((out / "results.json").read_text())
    assert len(data) == 1 and data[0]["name"] == "fourth-finger-case3"
    assert [r["solver"] for r in data[0]["rows"]] == [r["solver"] for r in rows]
    assert data[0]["reference"]["value"] == pytest.approx(PAPER_Q, abs=1e-4)


def test_markdown_and_selfcontained_html(report):
    _, out = report
    md = (out / "report.md").read_text()
    assert "| solver | status | objective | gap |" in md
    for s in SOLVERS:
        assert f"| {s} | optimal |" in md
    assert "](fourth-finger-case3-0.png)" in md and (out / "fourth-finger-case3-0.png").stat().st_size > 1000
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 2  # grip + solver times, embedded
    assert "<table>" in html and html.count("<tr") == 1 + len(SOLVERS) + 2


def test_crashing_and_hanging_cells_are_rows():
    if "scpgen" in available_solvers():  # scpgen refuses SX functions at init: a plugin that raises
        cell = run_cell(str(CASE3), "scpgen", 1, timeout=60)
        assert "error" in cell and "scpgen" in cell["error"].lower()
    cell = run_cell(str(CASE3), "ipopt", 1000, timeout=0.05)  # cannot finish: killed, not awaited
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
