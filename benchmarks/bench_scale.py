"""Search growth at the scale of real outlines: ``python benchmarks/bench_scale.py [--quick] [--family F]``.

Prints Markdown tables (timings on a shared machine are noisy: compare the columns of one run, as ratios):

1. per search family in :data:`FAMILIES`, per shape (regular, random convex, elongated 3:1) and size n:
   candidates, NLPs solved, pruned search time, and the ``--exhaustive`` time of the same problem in the
   same run (a subprocess killed after :data:`EXHAUSTIVE_LIMIT_S`; skipped for larger n once one size
   has run out of time), whether the two optima agree, and the target;
2. force closure: a sampling baseline — uniform random contacts with the exact vectorised ε
   (:func:`optigrip.references.contact_sampler`), given the pruned search's time — and the
   fraction of the optimum it reaches;
3. stacked Ipopt vs one Ipopt call per instance vs SciPy SLSQP (CasADi derivatives), per-instance ms
   against K on the same force-closure search candidates, with the largest |Δε| against single Ipopt.

**Hook for other families**: add a :class:`Family` to :data:`FAMILIES` (the YAML keys of a search
problem on a polygon, the sizes, the targets in seconds); rows are timed through ``optigrip.solve`` on
the generated polygons, nothing family-specific needed.  ``rows(family, quick)`` returns the dicts.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import optigrip  # noqa: E402

EXHAUSTIVE_LIMIT_S = 60.0
SHAPES = ("regular", "random", "elongated")


@dataclass(frozen=True)
class Family:
    """A search family for the growth table: YAML keys of a search problem, sizes, targets (s)."""

    kind: str
    keys: Mapping = field(default_factory=dict)
    sizes: tuple[int, ...] = (8, 12, 16, 24, 32, 48, 64, 96)
    quick_sizes: tuple[int, ...] = (8, 12, 16, 24)
    targets_s: Mapping[int, float] = field(default_factory=dict)


#: Families timed by this script; the semiclosure and prehension engineers add theirs here.
FAMILIES: dict[str, Family] = {
    "force-closure": Family("force-closure", {}, targets_s={24: 0.5, 48: 3.0, 96: 15.0}),
}


def polygon(shape: str, n: int, seed: int = 0) -> np.ndarray:
    """A convex n-gon: regular, random (sorted random angles, jittered radii) or elongated 3:1."""
    if shape == "regular":
        a = 0.1 + 2 * np.pi * np.arange(n) / n
        return np.c_[np.cos(a), np.sin(a)]
    rng = np.random.default_rng(1000 * n + seed)
    while True:
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        if np.diff(np.r_[a, a[0] + 2 * np.pi]).max() < 0.9 * np.pi and np.diff(a).min() > 0.2 / n:
            break
    v = np.c_[np.cos(a), np.sin(a)] * rng.uniform(0.9, 1.1, (n, 1))
    if shape == "elongated":
        v = v * [3.0 / np.ptp(v[:, 0]), 1.0 / np.ptp(v[:, 1])]
    return v


def problem(kind: str, shape: str, n: int, keys: Mapping):
    data = {"problem": kind, "name": f"{shape}-{n}", "object": {"vertices": polygon(shape, n).tolist()},
            **dict(keys)}
    return optigrip.from_dict(data, f"{shape}-{n}.yaml")


def timed_solve(kind: str, shape: str, n: int, keys: Mapping, exhaustive: bool = False) -> dict:
    """Solve one generated problem; time, value, candidates, NLPs, check."""
    prob = problem(kind, shape, n, keys)
    t0 = time.perf_counter()
    res = optigrip.solve(prob, exhaustive=exhaustive)
    sec = time.perf_counter() - t0
    st = res.search
    return {"seconds": sec, "value": res.objective.value, "status": res.status, "agrees": res.check.agrees,
            "candidates": None if st is None else st.candidates, "nlps": res.solver.solves,
            "solved": None if st is None else st.solved, "pruned": None if st is None else st.pruned_by_bound,
            "failed": None if st is None else st.failed, "gap": None if st is None else st.bound_gap,
            "search_s": None if st is None else st.seconds}


def exhaustive_in_subprocess(kind: str, shape: str, n: int, limit: float = EXHAUSTIVE_LIMIT_S) -> dict | None:
    """The exhaustive solve in a fresh process (its compile is not timed), None when over ``limit``."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--one", kind, shape, str(n)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=limit + 30)
    except subprocess.TimeoutExpired:
        return None
    try:
        row = json.loads(out.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"seconds": None, "value": None, "error": out.stderr[-300:]}
    return row if row["seconds"] <= limit else None


def _warm(fam: Family) -> None:
    optigrip.solve(problem(fam.kind, "random", 10, fam.keys))


def growth_rows(fam: Family, quick: bool, shapes=SHAPES, exhaustive: bool = True) -> list[dict]:
    """Pruned vs exhaustive per shape and size (exhaustive where it finishes within the limit)."""
    _warm(fam)
    out = []
    for shape in shapes:
        over = False
        for n in fam.quick_sizes if quick else fam.sizes:
            r = timed_solve(fam.kind, shape, n, fam.keys)
            ex = None
            if exhaustive and not over:
                ex = exhaustive_in_subprocess(fam.kind, shape, n)
                over = ex is None
            target = fam.targets_s.get(n)
            same = None
            if ex is not None and ex.get("value") is not None and r["value"] is not None:
                same = abs(ex["value"] - r["value"]) <= 1e-6 * max(abs(ex["value"]), 1e-300)
            out.append({"family": fam.kind, "shape": shape, "n": n, **r,
                        "exhaustive_s": None if ex is None else ex.get("seconds"),
                        "exhaustive_value": None if ex is None else ex.get("value"), "same_optimum": same,
                        "target_s": target,
                        "met": None if target is None else (r["search_s"] or r["seconds"]) <= target})
    return out


def sampling_row(shape: str, n: int, budget: float, optimum: float, seed: int = 0) -> dict:
    """Uniform random contacts (4 random edges, uniform fractions) scored by the exact vectorised ε for
    ``budget`` seconds; the best value found as a fraction of the search's optimum."""
    from optigrip.references import contact_sampler

    prob = problem("force-closure", shape, n, {})
    ed = contact_sampler(prob)
    rng = np.random.default_rng(seed)
    best, samples, t0 = 0.0, 0, time.perf_counter()
    while time.perf_counter() - t0 < budget:
        edges = rng.integers(0, n, (20_000, 4))
        at = ed.lo[edges] + rng.uniform(0, 1, (20_000, 4)) * (ed.hi - ed.lo)[edges]
        best = max(best, float(ed.epsilon(edges, at).max()))
        samples += len(edges)
    return {"shape": shape, "n": n, "budget_s": budget, "samples": samples, "best": best, "optimum": optimum,
            "fraction": best / optimum if optimum else None}


def stacked_rows(quick: bool, ks=(10, 25, 50, 100), repeats: int = 3) -> list[dict]:
    """Per-instance ms: single Ipopt, SLSQP, stacked Ipopt at several K, on the same instances (the
    cell-centre starts of the candidates of a random 16-gon's pruned search); the median of ``repeats``
    interleaved runs of every route (wall clock)."""
    from optigrip import backends as backend

    nlp, insts, _ = backend.instances(problem("force-closure", "random", 16, {}), 200 if quick else 600)
    backend.solve(nlp, insts[0])
    backend.solve(nlp, insts[0], "slsqp")
    for k in ks:
        backend.solve_stacked(nlp, insts[:k], k)  # compile outside the timing

    def timed(run):
        """Wall and CPU seconds per instance (CPU time is less disturbed by the other users' load)."""
        t0, c0 = time.perf_counter(), time.process_time()
        out = run()
        return (time.perf_counter() - t0) / len(insts), (time.process_time() - c0) / len(insts), out

    # every route once per repeat, interleaved, so that the machine's load falls on all of them alike
    routes = {"single": lambda: [backend.solve(nlp, i) for i in insts],
              "slsqp": lambda: [backend.solve(nlp, i, "slsqp") for i in insts],
              **{k: (lambda k=k: backend.solve_stacked(nlp, insts, k)) for k in ks}}
    times: dict = {name: [] for name in routes}
    cpu: dict = {name: [] for name in routes}
    sols: dict = {}
    for _ in range(repeats):
        for name, run in routes.items():
            t, c, sols[name] = timed(run)
            times[name].append(t)
            cpu[name].append(c)
    med = {name: float(np.median(v)) for name, v in times.items()}
    med_cpu = {name: float(np.median(v)) for name, v in cpu.items()}
    t_single, t_slsqp, single, slsqp = med["single"], med["slsqp"], sols["single"], sols["slsqp"]
    ref = np.array([s.x[-1] for s in single])
    ok = np.array([s.ok for s in single])

    def dev(sols) -> float:
        """Largest |Δε| against single Ipopt where both report optimal and reach closure (ε > 0)."""
        val = np.array([s.x[-1] for s in sols])
        both = ok & np.array([s.ok for s in sols]) & (ref > 0) & (val > 0)
        return float(np.max(np.abs(val[both] - ref[both])))

    def outside(sols) -> int:
        """Instances where exactly one of the two routes ends outside closure (another local optimum of the
        nonconvex NLP; the search re-solves such a candidate from its sign-test LP witness)."""
        val = np.array([s.x[-1] if s.ok else -np.inf for s in sols])
        return int(np.sum((val > 0) != (np.where(ok, ref, -np.inf) > 0)))

    rows = [{"route": "Ipopt, one call per instance", "K": 1, "ms": 1e3 * t_single, "cpu_ms": 1e3 * med_cpu["single"],
             "max_dev": 0.0,
             "resolved": 0, "instances": len(insts), "failed": int((~ok).sum()), "outside": 0},
            {"route": "SciPy SLSQP (CasADi derivatives)", "K": 1, "ms": 1e3 * t_slsqp, "cpu_ms": 1e3 * med_cpu["slsqp"],
             "max_dev": dev(slsqp),
             "resolved": 0, "instances": len(insts), "failed": sum(not s.ok for s in slsqp),
             "outside": outside(slsqp)}]
    for k in ks:
        t, st = med[k], sols[k]
        rows.append({"route": "stacked Ipopt", "K": k, "ms": 1e3 * t, "cpu_ms": 1e3 * med_cpu[k], "max_dev": dev(st),
                     "resolved": sum(s.extra.get("route") != "stacked" for s in st), "instances": len(insts),
                     "failed": sum(not s.ok for s in st), "outside": outside(st), "vs_single": t_single / t,
                     "vs_slsqp": t_slsqp / t})
    return rows


def markdown(headers, rows) -> str:
    def cell(v):
        if v is None:
            return "—"
        if isinstance(v, bool):
            return "yes" if v else "NO"
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sizes up to 24, fewer stacked instances")
    ap.add_argument("--family", action="append", help="only these families (default: all in FAMILIES)")
    ap.add_argument("--no-exhaustive", action="store_true", help="skip the exhaustive column")
    ap.add_argument("--stacked-only", action="store_true", help="only the stacked-vs-single Ipopt table")
    ap.add_argument("--one", nargs=3, metavar=("KIND", "SHAPE", "N"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:  # child process of exhaustive_in_subprocess
        kind, shape, n = args.one
        fam = FAMILIES.get(kind, Family(kind))
        _warm(fam)
        print(json.dumps(timed_solve(kind, shape, int(n), fam.keys, exhaustive=True)))
        return 0
    print("Timings on a shared machine are noisy; compare columns of this one run.\n")
    for name in [] if args.stacked_only else args.family or list(FAMILIES):
        fam = FAMILIES[name]
        rows = growth_rows(fam, args.quick, exhaustive=not args.no_exhaustive)
        print(f"### {name}: search growth\n")
        print("(search s: the search alone, SearchStats.seconds; solve s: the whole solve_problem with the "
              "winner's certificate; exhaustive s: the whole solve with --exhaustive; target on search s)\n")
        print(markdown(["shape", "n", "candidates", "solved", "NLPs", "pruned", "failed", "search s", "solve s",
                        "exhaustive s", "same optimum", "check", "target s", "met"],
                       [[r["shape"], r["n"], r["candidates"], r["solved"], r["nlps"], r["pruned"], r["failed"],
                         r["search_s"], r["seconds"], r["exhaustive_s"] if r["exhaustive_s"] is not None else
                         f"> {EXHAUSTIVE_LIMIT_S:g}" if not args.no_exhaustive else None,
                         r["same_optimum"], r["agrees"], r["target_s"], r["met"]] for r in rows]))
        print()
        if name == "force-closure":
            samp = [sampling_row(r["shape"], r["n"], r["seconds"], r["value"]) for r in rows
                    if r["value"] and r["n"] in (16, 24, 48, 96)]
            print("### force-closure: random sampling of contacts with the search's time\n")
            print(markdown(["shape", "n", "budget s", "samples", "best sampled ε", "optimum", "fraction"],
                           [[s["shape"], s["n"], s["budget_s"], s["samples"], s["best"], s["optimum"],
                             s["fraction"]] for s in samp]))
            print()
    st = stacked_rows(args.quick)
    print("### stacked Ipopt vs single Ipopt vs SLSQP (force-closure candidates, per instance)\n")
    print("(medians of 3 interleaved repeats of every route; ms: wall clock, CPU ms: this process's CPU time; "
          "max |Δε|: against single Ipopt where both report optimal with ε > 0; other local optimum: one of "
          "the two ends outside closure; failed: reported failed)\n")
    print(markdown(["route", "K", "ms/instance", "CPU ms/instance", "× single", "× SLSQP", "max |Δε|",
                    "other local optimum", "re-solved alone", "failed", "instances"],
                   [[r["route"], r["K"], r["ms"], r["cpu_ms"], r.get("vs_single"), r.get("vs_slsqp"), r["max_dev"],
                     r["outside"], r["resolved"], r["failed"], r["instances"]] for r in st]))
    best = min((r for r in st if r["route"] == "stacked Ipopt"), key=lambda r: r["ms"])
    print(f"\nbest stacked K = {best['K']}: {best['ms']:.3g} ms/instance (target ≤ 0.2), "
          f"{best['vs_single']:.1f}× single (target ≥ 5), {best['vs_slsqp']:.1f}× SLSQP (target ≥ 5)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
