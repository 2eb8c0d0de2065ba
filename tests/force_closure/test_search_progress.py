"""Issue 24 §3: a long search reports what it really does, as it goes, and the bar's line is ended
before the result prints."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys

import pytest

import optigrip
from tests.conftest import ROOT, regular_polygon

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


def _polygon_problem(n: int):
    return optigrip.from_dict({"name": f"gon{n}", "problem": "force-closure",
                               "object": {"vertices": [list(map(float, v)) for v in regular_polygon(n)]}})


@pytest.mark.slow  # a 16-gon search: ~0.5 s
@pytest.mark.parametrize("n", [12, 16])
def test_callback_sees_the_search_advance_to_its_total(n):
    calls = []
    r = optigrip.solve(_polygon_problem(n), progress=lambda done, total, label: calls.append((done, total, label)))
    assert r.ok
    done = [d for d, _, _ in calls]
    totals = {t for _, t, _ in calls}
    assert len(calls) >= 3 and len(set(done)) >= 3  # reported as it goes, not once at zero
    assert done == sorted(done) and done[0] == 0 and len(totals) == 1 and done[-1] == totals.pop()
    solved = [int(m.group(1)) for m in (re.search(r": (\d+) solved", label) for _, _, label in calls)]
    assert solved == sorted(solved) and solved[-1] > 0  # the NLPs solved, as they are
    assert "best " in calls[-1][2] and f"best {r.objective.value:.4g}" in calls[-1][2]  # the incumbent


@pytest.mark.slow  # a subprocess on a pseudo-terminal
@pytest.mark.skipif(shutil.which("script") is None or sys.platform != "linux", reason="needs util-linux script")
def test_result_starts_on_its_own_line_after_the_bar(tmp_path):
    path = tmp_path / "gon16.yaml"
    verts = ", ".join(f"[{float(x)!r}, {float(y)!r}]" for x, y in regular_polygon(16))
    path.write_text(f"name: gon16\nproblem: force-closure\nobject:\n  vertices: [{verts}]\n")
    log = tmp_path / "typescript"
    cmd = f"{sys.executable} {ROOT / 'solve.py'} solve {path}"
    subprocess.run(["script", "-qc", cmd, str(log)], capture_output=True, timeout=300, cwd=tmp_path,
                   env={**os.environ, "COLUMNS": "120", "LINES": "40"})
    raw = log.read_text(errors="replace")
    start = raw.index("(force-closure): ")  # the result's first line: "gon16 (force-closure): optimal, ..."
    assert "force-closure pairs" in raw[:start]  # the bar was drawn on the terminal ...
    assert "force-closure pairs" not in raw[start:]  # ... and removed before the result
    before = raw[:start]
    line = before[max(before.rfind("\n"), before.rfind("\r")) + 1:]
    assert ANSI.sub("", line) == "gon16 "  # nothing of the bar is left on the result's line
