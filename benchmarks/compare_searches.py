"""Before/after numbers of the four searches, for comparing two checkouts (issue 19 §1: the shared driver).

``python benchmarks/compare_searches.py ROOT OUT.json [FILTER]`` solves, with ROOT's code, every bundled
problem and a few growth-table rows (semiclosure at top 1 and 5, force closure, prehension, friction) and
writes per row: status, optimum, agreement, the ranked values, NLP solves and the search's counts.  Run it
once per checkout (e.g. a ``git archive`` of main in a temporary folder, then this branch) and diff the two
files.  Times are wall-clock on a shared machine: noisy.
"""
import json
import sys
import time
from pathlib import Path

root = Path(sys.argv[1]).resolve()
sys.path.insert(0, str(root))
import numpy as np

import optigrip


def reg(n, s=1.0):
    a = 0.1 + 2 * np.pi * np.arange(n) / n
    return np.c_[s * np.cos(a), np.sin(a)]

def rnd(n, seed):
    rng = np.random.default_rng(seed)
    a = 2 * np.pi * (np.arange(n) + rng.uniform(-0.35, 0.35, n)) / n + rng.uniform(0, 2 * np.pi)
    r = 1 + 0.1 * rng.uniform(-1, 1, n)
    return np.c_[r * np.cos(a), r * np.sin(a)]

def row(name, prob, top=5, exhaustive=False):
    t = time.perf_counter()
    r = optigrip.solve(prob, top=top, exhaustive=exhaustive)
    rk = getattr(r.extras, "ranking", None) or ()
    vals = []
    for x in rk:
        if hasattr(x, "total_force"):
            v = x.max_force if getattr(prob.spec, "objective", "") == "max" else x.total_force
            vals.append((x.contacts, None if v is None else float(v)))
        elif hasattr(x, "best_found"):
            vals.append((list(x.edges), float(x.best_found), float(x.upper_bound)))
        else:
            vals.append((list(getattr(x, "edges", ()) or ()), None if x.value is None else float(x.value)))
    st = r.search
    return {"name": name, "top": top, "status": r.status, "value": r.objective.value, "agrees": r.check.agrees,
            "ranking": vals, "nlps": r.solver.solves,
            "search": None if st is None else {k: getattr(st, k) for k in ("candidates", "pruned_by_bound", "solved", "failed", "bound_gap")},
            "seconds": round(time.perf_counter() - t, 2)}

out = []
for f in [f for f in sorted((root / "problems").glob("*.yaml")) if len(sys.argv) <= 3 or sys.argv[3] in f.name or sys.argv[3] in "l-bracket" and "bracket" in f.name]:
    try:
        prob = optigrip.load(str(f))
    except Exception as e:
        out.append({"name": f.name, "error": str(e)}); continue
    out.append(row(f.name, prob)); print(out[-1], flush=True)

def d(kind, V, **kw):
    return optigrip.from_dict({"problem": kind, "object": {"vertices": np.asarray(V).tolist()}, **kw}, "cmp.yaml")

cases = []
for obj in ("total", "max"):
    for n, V in (("reg12", reg(12)), ("rnd12", rnd(12, 12)), ("reg20", reg(20)), ("rnd16", rnd(16, 16))):
        cases.append((f"semiclosure {obj} {n}", d("semiclosure", V, objective=obj), 1))
        cases.append((f"semiclosure {obj} {n}", d("semiclosure", V, objective=obj), 5))
for n, V in (("reg12", reg(12)), ("rnd12", rnd(12, 3)), ("rnd24", rnd(24, 24)), ("reg32", reg(32))):
    for top in (1, 5):
        cases.append((f"force-closure {n}", d("force-closure", V), top))
for obj in ("total", "max"):
    for n, V in (("reg12", reg(12)), ("rnd16", rnd(16, 5)), ("ell24", reg(24, 3.0)), ("reg48", reg(48))):
        cases.append((f"prehension {obj} {n}", optigrip.from_dict({"problem": "prehension", "objective": obj, "friction": 0.5, "object": {"vertices": np.asarray(V).tolist(), "center_of_mass": [0.05, 0.02]}}, "cmp.yaml"), 5))
for k, n in ((2, 24), (3, 12)):
    V = np.c_[1.3 * np.cos(np.linspace(0, 2 * np.pi, n, endpoint=False)), np.sin(np.linspace(0, 2 * np.pi, n, endpoint=False))]
    cases.append((f"friction k={k} n={n}", d("friction-grasp", V, contacts=k, friction=0.5), 5))
flt = sys.argv[3] if len(sys.argv) > 3 else ""
for name, prob, top in cases:
    if flt not in name:
        continue
    try:
        out.append(row(name, prob, top))
    except Exception as e:
        out.append({"name": name, "top": top, "error": repr(e)})
    print(out[-1], flush=True)
Path(sys.argv[2]).write_text(json.dumps(out, indent=1, default=str))
