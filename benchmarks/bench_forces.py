"""Forces-family benchmark: ``python benchmarks/bench_forces.py [--quick]``.

Table 1, per problem: optigrip's whole solve (``optigrip.solve``: Ipopt on the NLP, HiGHS on the LP, the
dual certificate; for ``friction-requirement`` the bisection over the closure LP, the certificate, the
NLP and the ε curve) beside SciPy ``linprog`` (HiGHS behind SciPy's interface) on the same LP — the
contact-force LP in cone-edge weights, or the same closure-LP bisection — built here from the problem's
geometry.  ``loads: 100`` is one stacked Ipopt solve beside 100 ``linprog`` calls.

Table 2, search growth: friction-requirement searches (2 contacts on 13- to 97-gons, 3 contacts on 7- to
13-gons; vertices on an ellipse 1.3 × 1, odd counts so that no two edges are parallel and μ* > 0):
candidates, solved, pruned, seconds, μ*, check.

Times are wall medians on a shared machine (noisy); ``rows()`` returns both tables as dicts.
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
from scipy.optimize import linprog  # noqa: E402

import optigrip  # noqa: E402


def ellipse(n: int) -> list[list[float]]:
    a = np.linspace(0, 2 * np.pi, n, endpoint=False) + 0.1
    return np.c_[1.3 * np.cos(a), np.sin(a)].tolist()


def grasp(k: int, n: int = 12, seed: int = 0):
    rng = np.random.default_rng(seed)
    edges = sorted(rng.choice(n, size=k, replace=False).tolist())
    return [{"edge": int(e), "at": float(a)} for e, a in zip(edges, rng.uniform(0.2, 0.8, k))]


def cone_wrenches(prob, mu: float, lam: float) -> np.ndarray:
    """Primitive wrenches (unit normal part) of the problem's fingers, torque × λ: the LP's columns."""
    poly, G = prob.polygon, np.asarray(prob.center, float)
    rows = []
    for f in prob.spec.fingers:
        p, n, t = poly.point(f.edge, f.at), poly.inward_normal(f.edge), poly.edge_direction(f.edge)
        m = mu if f.friction is None else f.friction
        for d in ([n + m * t, n - m * t] if m > 0 else [n]):
            r = p - G
            rows.append([d[0], d[1], lam * (r[0] * d[1] - r[1] * d[0])])
    return np.array(rows)


def median_time(fn, reps: int) -> float:
    fn()  # warm: compile the structure, import the solvers
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def forces_rows(reps: int, quick: bool) -> list[dict]:
    out = []
    for k in ((3, 4) if quick else (3, 4, 6)):
        data = {"problem": "contact-forces", "name": f"forces-{k}", "object": {"vertices": ellipse(12)},
                "fingers": grasp(k, seed=k), "friction": 0.5, "load": {"wrench": [0.2, -1.0, 0.1]}}
        prob = optigrip.from_dict(data, "bench")
        lam = 1.0
        W = cone_wrenches(prob, 0.5, lam)
        w = np.array([0.2, -1.0, 0.1])
        res = optigrip.solve(prob)

        def lp():
            return linprog(np.ones(len(W)), A_eq=W.T, b_eq=-w, bounds=[(0, None)] * len(W), method="highs")
        ref = lp()
        out.append({"case": f"contact-forces, {k} contacts, 1 load",
                    "optigrip_s": median_time(lambda: optigrip.solve(prob), reps), "linprog_s": median_time(lp, reps), "value": res.objective.value,
                    "linprog_value": ref.fun if ref.status == 0 else None, "agrees": res.check.agrees})
    rng = np.random.default_rng(1)
    loads = [{"wrench": [float(a), float(b), float(c)]} for a, b, c in rng.normal(size=(100, 3))]
    data = {"problem": "contact-forces", "name": "forces-100-loads", "object": {"vertices": ellipse(12)},
            "fingers": grasp(4, seed=4), "friction": 0.5, "loads": loads}
    prob = optigrip.from_dict(data, "bench")
    W = cone_wrenches(prob, 0.5, 1.0)
    res = optigrip.solve(prob)

    def lps():
        return [linprog(np.ones(len(W)), A_eq=W.T, b_eq=-np.array(ld["wrench"]), bounds=[(0, None)] * len(W),
                        method="highs") for ld in loads]
    out.append({"case": "contact-forces, 4 contacts, 100 loads (stacked)",
                "optigrip_s": median_time(lambda: optigrip.solve(prob), max(1, reps // 2)),
                "linprog_s": median_time(lps, max(1, reps // 2)), "value": res.objective.value,
                "linprog_value": max((r.fun for r in lps() if r.status == 0), default=None),
                "agrees": res.check.agrees})
    for k in (3, 4):
        data = {"problem": "friction-requirement", "name": f"requirement-{k}", "object": {"vertices": ellipse(12)},
                "fingers": grasp(k, seed=10 + k)}
        prob = optigrip.from_dict(data, "bench")
        res = optigrip.solve(prob)

        def bisect_linprog():
            def closes(mu):
                U = cone_wrenches(prob, mu, 1.0)
                U = U / np.linalg.norm(U, axis=1, keepdims=True)
                m = len(U)
                A_eq = np.c_[U.T, np.zeros(3)]
                A_ub = np.vstack([np.r_[np.ones(m), 0.0], np.c_[-np.eye(m), np.ones(m)]])
                r = linprog(np.r_[np.zeros(m), -1.0], A_ub=A_ub, b_ub=np.r_[1.0, np.zeros(m)], A_eq=A_eq,
                            b_eq=np.zeros(3), bounds=[(None, None)] * (m + 1), method="highs")
                return r.status == 0 and -r.fun > 1e-12
            lo, hi = 0.0, 8.0
            while hi - lo > 1e-10 * hi:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if closes(mid) else (mid, hi)
            return hi
        ref = bisect_linprog()
        out.append({"case": f"friction-requirement, {k} fixed contacts", "optigrip_s": median_time(
                    lambda: optigrip.solve(prob), reps), "linprog_s": median_time(bisect_linprog, reps),
                    "value": res.objective.value, "linprog_value": ref, "agrees": res.check.agrees})
    return out


def growth_rows(quick: bool) -> list[dict]:
    pairs, triples = ((13, 25), (7,)) if quick else ((13, 25, 49, 97), (7, 9, 13))  # odd: no parallel edges
    cases = [(2, n) for n in pairs] + [(3, n) for n in triples]
    out = []
    for k, n in cases:
        prob = optigrip.from_dict({"problem": "friction-requirement", "name": f"search-{k}-{n}",
                                   "object": {"vertices": ellipse(n)}, "contacts": k}, "bench")
        t0 = time.perf_counter()
        res = optigrip.solve(prob)
        s = res.search
        out.append({"case": f"search, {k} contacts, {n}-gon", "candidates": s.candidates, "solved": s.solved,
                    "pruned": s.pruned_by_bound, "seconds": time.perf_counter() - t0, "mu_star": res.objective.value,
                    "agrees": res.check.agrees})
    return out


def rows(quick: bool = False, reps: int = 3) -> list[dict]:
    """Both tables' rows (per-problem times, then search growth)."""
    return forces_rows(1 if quick else reps, quick) + growth_rows(quick)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer cases, one repetition")
    args = ap.parse_args(argv)
    reps = 1 if args.quick else 3
    print("| case | optigrip s | linprog s | value | linprog value | agrees |\n|---|---|---|---|---|---|")
    for r in forces_rows(reps, args.quick):
        lv = "—" if r["linprog_value"] is None else f"{r['linprog_value']:.8g}"
        print(f"| {r['case']} | {r['optigrip_s']:.4f} | {r['linprog_s']:.4f} | {r['value']:.8g} | {lv} | "
              f"{r['agrees']} |")
    print("\n| search | candidates | solved | pruned | seconds | μ* | agrees |\n|---|---|---|---|---|---|---|")
    for r in growth_rows(args.quick):
        print(f"| {r['case']} | {r['candidates']} | {r['solved']} | {r['pruned']} | {r['seconds']:.3f} | "
              f"{r['mu_star']:.6g} | {r['agrees']} |")
    print("(wall-clock medians on a shared 2-core machine: noisy)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
