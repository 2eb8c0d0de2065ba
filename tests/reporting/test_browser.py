"""The HTML report as a person opens it: headless Chromium loads it without console errors and decodes
every embedded figure, and a screenshot of it is a real, non-blank image.

A copy of the page gets two small scripts: one at the top of <head> that records errors (uncaught
exceptions, resources that fail to load, console.error), one that on ``load`` writes the image count, the
decoded count (``img.complete && naturalWidth > 0``) and the errors into a ``data-probe`` attribute, which
``--dump-dom`` returns.  A negative control (a broken image and a thrown error) shows the probe can fail.

Chromium comes from the Debian package (``.ci/run`` installs it when absent); without it the test is
skipped and says so.
"""
from __future__ import annotations

import html
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from tests.reporting.test_report import report  # noqa: F401  (the session's comparison report, shared)

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install -y chromium; "
                                "the CI script .ci/run does this)")

HEAD = ('<script>window.__errors=[];window.addEventListener("error",e=>window.__errors.push('
        'String(e.message||("failed to load "+(e.target&&(e.target.src||e.target.href)||e.type)).slice(0,120))),'
        'true);const __ce=console.error;console.error=(...a)=>{window.__errors.push(a.join(" "));__ce(...a)};</script>')
TAIL = ('<script>window.addEventListener("load",()=>{const i=[...document.images];document.body.setAttribute('
        '"data-probe",JSON.stringify({images:i.length,decoded:i.filter(x=>x.complete&&x.naturalWidth>0).length,'
        'errors:window.__errors}))});</script>')
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--virtual-time-budget=8000"]


def probe(page: str, tmp_path) -> tuple[dict, str]:
    """Load ``page`` (HTML text) in Chromium; the probe's record and the console lines it logged."""
    path = tmp_path / "probe.html"
    path.write_text(page.replace("<head>", "<head>" + HEAD, 1).replace("</body>", TAIL + "</body>", 1))
    proc = subprocess.run([CHROMIUM, *FLAGS, "--enable-logging=stderr", "--v=0", "--dump-dom", path.as_uri()],
                          capture_output=True, text=True, timeout=120)
    m = re.search(r'data-probe="([^"]*)"', proc.stdout)
    assert m, f"the page never finished loading: {proc.stderr[-500:]}"
    console = "\n".join(line for line in proc.stderr.splitlines() if "CONSOLE" in line)
    return json.loads(html.unescape(m.group(1))), console


def test_probe_catches_broken_figures_and_errors(tmp_path):
    bad = ('<!DOCTYPE html><html><head><meta charset="utf-8"></head><body>'
           '<img src="data:image/png;base64,AAAA"><img src="missing.png"><script>throw new Error("boom")</script>'
           '</body></html>')
    record, _ = probe(bad, tmp_path)
    assert record["images"] == 2 and record["decoded"] == 0
    assert any("boom" in e for e in record["errors"])


def test_report_loads_clean_with_every_figure_decoded(report, tmp_path):  # noqa: F811
    _, out = report
    page = (out / "report.html").read_text()
    record, console = probe(page, tmp_path)
    assert record["images"] == page.count("<img ") >= 2
    assert record["decoded"] == record["images"], record
    assert record["errors"] == [] and console == "", (record, console)


def test_screenshot_is_a_real_picture(report, tmp_path):  # noqa: F811
    from matplotlib.image import imread

    _, out = report
    shot = tmp_path / "report.png"
    subprocess.run([CHROMIUM, *FLAGS, "--window-size=1400,1600", f"--screenshot={shot}",
                    (out / "report.html").as_uri()], capture_output=True, timeout=120, check=True)
    img = imread(shot)
    assert img.shape[0] == 1600 and img.shape[1] == 1400
    assert float(np.std(img[..., :3])) > 0.05  # not a blank page: text, tables and figures


@pytest.mark.slow
def test_report_of_every_bundled_problem_loads_clean(tmp_path):
    """The issue's own check: ``compare problems/ --out DIR`` (two plugins, one solve each) opens in
    Chromium with every figure decoded and no console error (``--allow-failures``: a red cell is part of a
    report that loads clean; compare's exit code for failures is tested in tests/cli)."""
    import sys

    from tests.conftest import PROBLEMS_DIR, ROOT

    out = tmp_path / "report"
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "compare", str(PROBLEMS_DIR), "--solvers",
                           "ipopt,sqpmethod", "--repeat", "1", "--out", str(out), "--allow-failures"],
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stderr[-2000:]
    page = (out / "report.html").read_text()
    record, console = probe(page, tmp_path)
    assert record["images"] == page.count("<img ") >= len(list(PROBLEMS_DIR.glob("*.yaml")))
    assert record["decoded"] == record["images"], record
    assert record["errors"] == [] and console == "", (record, console)
