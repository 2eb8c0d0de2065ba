"""Regenerate the note's pictures in docs/: three grip figures and a screenshot of the comparison report.

    python docs/make_figures.py            # figures only (a few seconds)
    python docs/make_figures.py --report   # also compare problems/ and screenshot report.html (minutes)

The report is written to ``build/report/`` (not committed); the screenshot needs Chromium on PATH.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

FIGURES = {"prehension-l-plate.yaml": "prehension-l-plate.png", "semiclosure-octagon.yaml": "semiclosure-octagon.png",
           "force-closure-hexagon.yaml": "force-closure-hexagon.png"}
SOLVERS = "ipopt,sqpmethod,sleqp,alpaqa,scpgen,slsqp"


def figures() -> None:
    from optigrip.models.spec import load_problem
    from optigrip.pipeline import Settings, solve_problem
    from optigrip.reporting import plot

    for src, name in FIGURES.items():
        problem = load_problem(ROOT / "problems" / src)
        print(plot.save(problem, solve_problem(problem, Settings(progress=False)), ROOT / "docs" / name))


def report() -> None:
    out = ROOT / "build" / "report"
    subprocess.run([sys.executable, str(ROOT / "solve.py"), "compare", str(ROOT / "problems"), "--solvers", SOLVERS,
                    "--repeat", "1", "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        sys.exit("chromium not found: install it (apt-get install -y chromium) for the screenshot")
    shot = ROOT / "docs" / "report-screenshot.png"
    subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    "--virtual-time-budget=8000", "--window-size=1400,1500", f"--screenshot={shot}",
                    (out / "report.html").as_uri()], check=True, capture_output=True)
    print(shot)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report", action="store_true", help="also run compare and screenshot the report")
    args = parser.parse_args()
    figures()
    if args.report:
        report()
