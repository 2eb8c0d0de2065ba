"""Start-up cost: ``import optigrip`` and one small solve end to end, the lean path beside the eager one.

``python benchmarks/bench_startup.py [--repeat N]`` prints a Markdown table. Each figure is the median
wall time of N fresh interpreters (this machine is shared: the two paths run interleaved in one run).
The eager row imports everything a solve could need (every family's solver module, Clarabel, matplotlib)
before solving, which is what a start-up without lazy imports costs.
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE3 = ROOT / "problems" / "fourth-finger-case3.yaml"

EAGER_IMPORTS = ("import optigrip, clarabel, matplotlib.pyplot; "
                 "[f.solver_module() for f in optigrip.families().values()]")
CASES = {
    "import optigrip": ([sys.executable, "-c", "import optigrip"], "≤ 0.5 s"),
    "import optigrip + every solver module, Clarabel, matplotlib (eager)": ([sys.executable, "-c", EAGER_IMPORTS],
                                                                          "(baseline)"),
    "optigrip solve fourth-finger-case3.yaml": ([sys.executable, "-m", "optigrip.cli", "solve", str(CASE3)],
                                                "≤ 1.0 s"),
    "eager imports, then the same solve": ([sys.executable, "-c", EAGER_IMPORTS + "; import sys; "
                                            "from optigrip.cli import main; sys.exit(main(['solve', "
                                            f"{str(CASE3)!r}]))"], "(baseline)"),
}


def wall(cmd) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0


def rows(repeat: int = 5, quick: bool = False) -> list[dict]:
    repeat = 3 if quick else repeat
    times: dict[str, list[float]] = {name: [] for name in CASES}
    for _ in range(repeat):  # interleaved, so load changes hit every path alike
        for name, (cmd, _) in CASES.items():
            times[name].append(wall(cmd))
    med = {name: statistics.median(ts) for name, ts in times.items()}
    names = list(CASES)
    out = []
    for i, name in enumerate(names):
        target = CASES[name][1]
        baseline = med[names[i + 1]] if target != "(baseline)" else None
        limit = float(target.split()[1]) if target.startswith("≤") else None
        out.append({"case": name, "median_s": round(med[name], 3), "target": target,
                    "met": None if limit is None else med[name] <= limit,
                    "eager / lean": None if baseline is None else f"{baseline / med[name]:.2f}x"})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    got = rows(args.repeat)
    keys = list(got[0])
    print("| " + " | ".join(keys) + " |\n|" + "---|" * len(keys))
    for r in got:
        print("| " + " | ".join("—" if r[k] is None else str(r[k]) for k in keys) + " |")


if __name__ == "__main__":
    main()
