"""Old code beside new on the same outlines: ``python benchmarks/bench_old_new.py [--old /work/main] [--cases ...]``.

Each case runs in a fresh subprocess per tree (``cwd`` and ``sys.path`` at that tree's root, so the
tree's own ``optigrip`` is imported), after one warm-up solve of an 8-gon (compiling the family's NLP),
and reports the search's CPU time (``time.process_time``), wall time, the subprocess's peak resident
memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``: the whole process, warm-up included), the
optimum, the top-K values, the NLP solves and the check.  Prints a Markdown table; a case whose optimum
or top-K values differ between the trees is marked ``DIFFERS``.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: (family, shape, n, extra YAML keys) timed by default.
CASES = (("force-closure", "regular", 48, {}), ("force-closure", "random", 48, {}),
         ("force-closure", "regular", 96, {}), ("force-closure", "random", 96, {}),
         ("force-closure", "regular", 128, {}), ("force-closure", "random", 128, {}))

CHILD = r"""
import json, resource, sys, time
sys.path.insert(0, {root!r}); sys.path.insert(0, {bench!r})
import optigrip
from figures import random_convex, regular
kind, shape, n, keys = {kind!r}, {shape!r}, {n!r}, {keys!r}
v = regular(n) if shape == "regular" else random_convex(n)
optigrip.solve(optigrip.from_polygon(regular(8), kind, **keys))
problem = optigrip.from_polygon(v, kind, name=f"{{shape}}-{{n}}", **keys)
c0, t0 = time.process_time(), time.perf_counter()
res = optigrip.solve(problem, top=5)
cpu, wall = time.process_time() - c0, time.perf_counter() - t0
ranking = getattr(res.extras, "ranking", None) or ()
print(json.dumps({{"cpu": cpu, "wall": wall, "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "value": res.objective.value, "top": [r.value for r in ranking], "agrees": res.check.agrees,
                  "nlps": res.solver.solves, "solved": res.search.solved if res.search else None}}))
"""


def run(tree: Path, kind: str, shape: str, n: int, keys: dict, timeout: float = 900.0) -> dict:
    """One case in a subprocess on ``tree``'s code (the benchmark outlines come from this tree)."""
    code = CHILD.format(root=str(tree), bench=str(ROOT / "benchmarks"), kind=kind, shape=shape, n=n, keys=keys)
    try:
        out = subprocess.run([sys.executable, "-c", code], cwd=tree, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"over {timeout:g} s"}
    if out.returncode:
        return {"error": (out.stderr.strip().splitlines() or ["?"])[-1][:80]}
    return json.loads(out.stdout.strip().splitlines()[-1])


def _same(a: dict, b: dict) -> bool:
    if "error" in a or "error" in b or a["value"] is None or b["value"] is None:
        return False
    vals = [(a["value"], b["value"])] + list(zip(a["top"], b["top"]))
    return len(a["top"]) == len(b["top"]) and all(abs(x - y) <= 1e-5 * max(abs(x), abs(y)) for x, y in vals)


def _cell(r: dict) -> str:
    if "error" in r:
        return r["error"]
    return f"{r['cpu']:.2f} s CPU, {r['wall']:.2f} s wall, {r['rss_mb']:.0f} MB, {r['nlps']} NLPs"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, default=Path("/work/main"), help="the tree with the old code")
    ap.add_argument("--cases", nargs="*", help="family:shape:n, e.g. force-closure:regular:128")
    args = ap.parse_args(argv)
    cases = CASES if not args.cases else [(c.split(":")[0], c.split(":")[1], int(c.split(":")[2]), {})
                                          for c in args.cases]
    print("| search | outline | old | new | optimum, top 5 |")
    print("|---|---|---|---|---|")
    for kind, shape, n, keys in cases:
        old, new = run(args.old, kind, shape, n, keys), run(ROOT, kind, shape, n, keys)
        same = "same" if _same(old, new) else "DIFFERS"
        value = new.get("value")
        print(f"| {kind} | {shape} {n} | {_cell(old)} | {_cell(new)} | "
              f"{same}{'' if value is None else f' (ε = {value:.6g})'} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
