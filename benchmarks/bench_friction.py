"""Friction-grasp benchmark: ``python benchmarks/bench_friction.py [--quick]``.

Rows: the full certified search (branch and bound + Ipopt + bracket) of parallel-jaw grasps on 24-, 48-
and 96-gons and of three-contact grasps on 12- and 24-gons (vertices on an ellipse 1.3 × 1, μ = 0.5, L1,
auto λ; the three-contact cases also with L∞), each beside a sampling baseline that gets the same wall
time: uniform edge tuples and fractions, ε exact and vectorised, reporting the fraction of the certified
optimum it reaches.  Times are wall medians on a shared machine (noisy).  ``rows()`` returns the table
as a list of dicts.

The second table compares, in the same run, the branch and bound's proof with the second-order bound
(``friction.solver.BOUND = "second"``, the default) and with the first-order bound alone (``"first"``, the
bound as built before) on the three-contact 12- and 24-gons and the bundled hexagon demo: time, nodes,
final gap.  The first-order runs are long (minutes): ``--old-reps`` repetitions (default 1).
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
from optigrip.references import contact_sampler, friction_bound  # noqa: E402

TARGETS_S = {(2, 48): 0.5, (2, 96): 2.0, (3, 12): 2.0, (3, 24): 10.0}
CASES = ((2, 24), (2, 48), (2, 96), (3, 12), (3, 24), (3, 12, "linf"), (3, 24, "linf"))
HEXAGON = ROOT / "problems" / "friction-hexagon-three.yaml"
MU = 0.5


def polygon(n: int) -> list[list[float]]:
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[1.3 * np.cos(a), np.sin(a)].tolist()


def problem(k: int, n: int, quality: str = "l1"):
    return optigrip.from_dict({"problem": "friction-grasp", "name": f"{k}-contacts-{n}-gon",
                               "object": {"vertices": polygon(n)}, "contacts": k, "friction": MU,
                               "quality": quality}, "bench")


def sampling(prob, k: int, seconds: float, seed: int = 0, chunk: int = 4096) -> tuple[float, int]:
    """Best exact ε over uniform random grips within ``seconds`` of wall time, and how many were drawn."""
    rng = np.random.default_rng(seed)
    poly = prob.polygon
    score = contact_sampler(prob).epsilon  # the exact ε, vectorised (μ, λ and quality of the problem)
    best, drawn, t0 = -np.inf, 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds or drawn == 0:
        if k == 2:
            e = np.sort(np.array([rng.choice(poly.n, 2, replace=False) for _ in range(chunk)]), axis=1)
        else:
            e = rng.integers(0, poly.n, (chunk, k))
        a = rng.random((chunk, k))
        best = max(best, float(score(e, a).max()))
        drawn += chunk
    return best, drawn


def rows(reps: int = 3, cases=CASES) -> list[dict]:
    out = []
    for k, n, *quality in cases:
        prob = problem(k, n, *quality)
        times, res = [], None
        for _ in range(reps):
            t0 = time.perf_counter()
            res = optigrip.solve(prob)
            times.append(time.perf_counter() - t0)
        med = statistics.median(times)
        eps = res.objective.value
        s_best, drawn = sampling(prob, k, med)
        label = f"{k} contacts, {n}-gon" + (f" {quality[0]}" if quality else "")
        out.append({"case": label, "candidates": res.search.candidates if res.search else None,
                    "median_s": med, "target_s": None if quality else TARGETS_S.get((k, n)), "epsilon": eps,
                    "gap": res.check.details.get("gap"), "agrees": res.check.agrees,
                    "bnb_nodes": res.check.details.get("bnb_nodes"), "sampling_drawn": drawn,
                    "sampling_fraction": s_best / eps if eps else None})
    return out


def timed(prob, bound: str, reps: int):
    """Median wall time of the whole solve with ``bound``, and the last result."""
    with friction_bound(bound):
        times, res = [], None
        for _ in range(max(1, reps)):
            t0 = time.perf_counter()
            res = optigrip.solve(prob)
            times.append(time.perf_counter() - t0)
        return statistics.median(times), res


def comparison(reps: int = 3, old_reps: int = 1) -> list[dict]:
    """Old (first-order) vs new (second-order) bound, side by side, on the three-contact cases."""
    out = []
    for label, prob in (("3 contacts, 12-gon", problem(3, 12)), ("3 contacts, 24-gon", problem(3, 24)),
                        ("hexagon demo", optigrip.load(HEXAGON))):
        row = {"case": label}
        for tag, bound, r in (("new", "second", reps), ("old", "first", old_reps)):
            med, res = timed(prob, bound, r)
            d = res.check.details
            row.update({f"{tag}_s": med, f"{tag}_reps": r, f"{tag}_nodes": d.get("bnb_nodes"),
                        f"{tag}_gap": d.get("gap"),
                        f"{tag}_agrees": res.check.agrees, f"{tag}_epsilon": res.objective.value})
        row["speedup"] = row["old_s"] / row["new_s"]
        out.append(row)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repetition, parallel-jaw cases only")
    ap.add_argument("--old-reps", type=int, default=1, help="repetitions of the (slow) first-order runs")
    ap.add_argument("--no-compare", action="store_true", help="skip the old-vs-new bound table")
    args = ap.parse_args(argv)
    table = rows(1, CASES[:3]) if args.quick else rows(3)
    head = f"{'case':<26}{'cands':>7}{'median s':>10}{'target':>8}{'epsilon':>11}{'gap':>10}{'agrees':>7}" \
           f"{'nodes':>9}{'samples':>10}{'sampled/opt':>12}"
    print(head)
    for r in table:
        tgt = "—" if r["target_s"] is None else f"{r['target_s']:.1f}"
        print(f"{r['case']:<26}{r['candidates']:>7}{r['median_s']:>10.3f}{tgt:>8}{r['epsilon']:>11.6f}"
              f"{r['gap']:>10.1e}{str(r['agrees']):>7}{r['bnb_nodes']:>9}{r['sampling_drawn']:>10}"
              f"{r['sampling_fraction']:>12.4f}")
    print("(wall-clock medians on a shared 2-core machine: noisy)")
    if args.quick or args.no_compare:
        return 0
    print()
    print(f"{'bound comparison':<20}{'new s':>8}{'old s':>9}{'ratio':>8}{'new nodes':>11}{'old nodes':>11}"
          f"{'new gap':>10}{'old gap':>10}{'new ok':>7}{'old ok':>7}")
    for r in comparison(3, args.old_reps):
        print(f"{r['case']:<20}{r['new_s']:>8.3f}{r['old_s']:>9.2f}{r['speedup']:>8.1f}{r['new_nodes']:>11}"
              f"{r['old_nodes']:>11}{r['new_gap']:>10.1e}{r['old_gap']:>10.1e}{str(r['new_agrees']):>7}"
              f"{str(r['old_agrees']):>7}")
    print(f"(new: median of 3; old: median of {args.old_reps}; same run, same machine, noisy)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
