"""Force-closure / fourth-finger benchmark: ``python benchmarks/bench_force_closure.py [--quick]``.

Rows (medians per instance on random raw-form fourth-finger instances that admit closure):
the NLP with its solver compiled once, the NLP rebuilding its solver for every instance (and, for
information, the whole library solve of the instance: validation, NLP, Proposition 3 and qhull checks),
Proposition 3's analytic enumeration, and the full 4-free-finger search of a convex octagon, the pruned
search of a regular 24-gon; the NLP rows for Ipopt (the default) and, where it loads, sqpmethod.
``rows()`` returns the same table as a list of dicts for ``benchmarks/run.py``.  Public API only:
``optigrip``, ``optigrip.backends`` (the NLPs), ``optigrip.references`` (Proposition 3).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import optigrip  # noqa: E402
from optigrip.backends import build_solver, compile, nlps, run  # noqa: E402
from optigrip.references import proposition3  # noqa: E402

TARGETS_MS = {"nlp": 2.0, "analytic": 0.1, "octagon": 10_000.0, "24-gon": 500.0}
SPEEDUP_TARGET = 5.0


def _raw_problem(ang, tau, lo, hi):
    return optigrip.from_dict({"problem": "fourth-finger", "torque_weight": 1.0,
                               "wrenches": [{"angle": float(a), "torque": float(t)} for a, t in zip(ang[:3], tau)],
                               "free": {"angle": float(ang[3]), "torque_range": [float(lo), float(hi)]}})


def instances(count: int, seed: int = 1):
    """Random raw-form fourth-finger problems that admit closure (their solve is optimal with an agreeing
    check): (problem, (nlp, instance) at its closure-witness start, Proposition 3's arguments)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        ang = rng.uniform(0, 2 * np.pi, 4)
        tau = rng.uniform(-1.5, 1.5, 3)
        lo = rng.uniform(-3, 2)
        hi = lo + rng.uniform(0.2, 3)
        prob = _raw_problem(ang, tau, lo, hi)
        res = optigrip.solve(prob)
        if res.status == "optimal" and res.check.agrees:
            out.append((prob, nlps(prob)[0], (ang[:3].tolist(), tau.tolist(), float(ang[3]), (lo, hi))))
    return out


def _per_call(fn, reps: int) -> float:
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t0) / reps


def _nlp_rows(data, plugin: str, n_rebuild: int) -> list[dict]:
    """Compiled-once vs rebuilt solver for one NLP plugin on the same instances."""
    nlp = data[0][1][0]
    fn = compile(nlp, plugin)
    insts = [inst for _, (_, inst), _ in data]
    run(fn, nlp, insts[0], plugin)  # warm
    t_nlp = [_per_call(lambda i=i: run(fn, nlp, i, plugin), 1) for i in insts]
    t_reb = [_per_call(lambda i=i: run(build_solver(nlp, plugin), nlp, i, plugin), 1) for i in insts[:n_rebuild]]
    # the whole library call per instance: validate, NLP (compiled once), Proposition 3 and qhull checks
    t_naive = [_per_call(lambda p=p: optigrip.solve(p, solver=plugin), 1) for p, _, _ in data[:n_rebuild]]
    med_nlp, med_reb, med_naive = (1e3 * statistics.median(v) for v in (t_nlp, t_reb, t_naive))
    speedup = med_reb / med_nlp
    return [
        {"case": f"fourth-finger NLP ({plugin}), compiled once", "instances": len(t_nlp), "median_ms": med_nlp,
         "target": f"≤ {TARGETS_MS['nlp']} ms", "met": med_nlp <= TARGETS_MS["nlp"]},
        {"case": f"fourth-finger NLP ({plugin}), build_solver per instance", "instances": len(t_reb),
         "median_ms": med_reb, "target": f"≥ {SPEEDUP_TARGET:g}× compiled (got {speedup:.1f}×)",
         "met": speedup >= SPEEDUP_TARGET},
        {"case": f"fourth-finger optigrip.solve ({plugin}): NLP + checks per instance", "instances": len(t_naive),
         "median_ms": med_naive, "target": f"(info: {med_naive / med_nlp:.1f}× compiled)", "met": None},
    ]


def rows(quick: bool = False) -> list[dict]:
    """The benchmark table as dicts (``case, instances, median_ms, target, met``)."""
    n_inst, n_rebuild = (60, 8) if quick else (300, 30)
    data = instances(n_inst)
    out = _nlp_rows(data, "ipopt", n_rebuild)
    t_ana = [_per_call(lambda a=a: proposition3(*a), 20) for _, _, a in data]
    med_ana = 1e3 * statistics.median(t_ana)
    out.append({"case": "Proposition 3 enumeration", "instances": len(t_ana), "median_ms": med_ana,
                "target": f"≤ {TARGETS_MS['analytic']} ms", "met": med_ana <= TARGETS_MS["analytic"]})
    oct_vertices = [[float(np.cos(a)), float(1.2 * np.sin(a))] for a in 0.1 + 2 * np.pi * np.arange(8) / 8]
    octagon = optigrip.from_polygon(oct_vertices, "force-closure", name="octagon")
    t0 = time.perf_counter()
    res = optigrip.solve(octagon)
    t_oct = time.perf_counter() - t0
    out.append({"case": f"octagon search ({res.search.candidates} multisets, {res.solver.solves} NLP "
                        f"solves + certificate, ε={res.objective.value:.6f}, check "
                        f"{'agrees' if res.check.agrees else 'DISAGREES'})",
                "instances": 1, "median_ms": 1e3 * t_oct, "target": f"≤ {TARGETS_MS['octagon'] / 1e3:g} s",
                "met": t_oct * 1e3 <= TARGETS_MS["octagon"] and res.check.agrees})
    a24 = 0.1 + 2 * np.pi * np.arange(24) / 24
    gon = optigrip.from_polygon(np.c_[np.cos(a24), np.sin(a24)], "force-closure", name="24-gon")
    res = optigrip.solve(gon)
    st = res.search
    out.append({"case": f"24-gon pruned search alone ({st.candidates} multisets, {st.solved} solved, "
                        f"{st.pruned_by_bound} pruned by bound; see bench_scale.py for growth)",
                "instances": 1, "median_ms": 1e3 * st.seconds, "target": f"≤ {TARGETS_MS['24-gon'] / 1e3:g} s",
                "met": st.seconds * 1e3 <= TARGETS_MS["24-gon"] and res.check.agrees})
    if "sqpmethod" in optigrip.available_solvers():
        out += _nlp_rows(data, "sqpmethod", n_rebuild)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer instances")
    args = ap.parse_args(argv)
    table = rows(quick=args.quick)
    try:
        from rich.console import Console
        from rich.table import Table
        t = Table(title="force closure / fourth finger")
        for col in ("case", "instances", "median_ms", "target", "met"):
            t.add_column(col, justify="left" if col == "case" else "right")
        for r in table:
            met = "—" if r["met"] is None else ("yes" if r["met"] else "NO")
            t.add_row(r["case"], str(r["instances"]), f"{r['median_ms']:.4g}", r["target"], met)
        Console(width=130).print(t)
    except ImportError:  # plain text
        for r in table:
            print(f"{r['case']:<70} {r['instances']:>5} {r['median_ms']:>10.4g} ms  {r['target']:<24} {r['met']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
