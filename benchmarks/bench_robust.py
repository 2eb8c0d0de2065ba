"""Placement-error benchmark (issue 21 §4): ``python benchmarks/bench_robust.py [--quick]``.

Table 1, for four frictionless fingers (the bundled hexagon) and parallel jaws with friction (an L-plate,
μ = 0.5), on the edges of the nominal optimum, for δ = 0.01ρ and 0.05ρ:

- the nominal optimum's ε and its worst case over ``±δ`` (the ``robustness`` record: box clipped to the edge),
  and the worst case of the nominal grip moved δ inside the edges' ends (its box then lies on the edge, as
  the robust optimum's does);
- the robust optimum's worst case (:func:`optigrip.references.robust_optimum`, box inside
  the edge, certified by bisection over the contact-region SOCP) and its time;
- the robust optimum's own nominal ε and how far its fingers sit from the edges' ends (the closest, in δ),
  beside the nominal optimum's;
- a Dex-Net-style baseline at equal time: nominal grips sampled uniformly on the same edges (box inside the
  edge), each scored by the mean ε of 20 Monte Carlo perturbations within ``±δ``; the best-scored grip's
  exact worst case (two corners) is reported.

Table 2: contact regions (the bundled rectangle) against a grid search of intervals (centres on a grid,
the length by bisection, every candidate box scored exactly at its two corners).

Table 3 (:func:`growth_rows`): the same comparison on the growth-table outlines, whole-polygon searches,
for four frictionless fingers, parallel jaws and semiclosure.

Times are wall seconds on a shared machine (noisy).  ``rows()`` returns both tables' rows as one list of dicts.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _p in (ROOT, ROOT / "benchmarks"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

import numpy as np  # noqa: E402

import optigrip  # noqa: E402
from optigrip.references import box_quality, box_worst_case, placement_box, robust_optimum  # noqa: E402

L_PLATE = [[0, 0], [4, 0], [4, 1.2], [1.5, 1.2], [1.5, 3], [0, 3]]


def cases():
    yield "4 frictionless (hexagon)", optigrip.load(ROOT / "problems" / "force-closure-hexagon.yaml"), 0.0
    yield "parallel jaw μ=0.5 (L-plate)", optigrip.from_dict(
        {"problem": "friction-grasp", "contacts": 2, "friction": 0.5,
         "object": {"vertices": L_PLATE}}), 0.5


def dexnet_best(problem, edges, mu, lam, delta, seconds, rng, perturb=20):
    """Sample nominal grips (box inside the edge), score by the mean ε of Monte Carlo perturbations."""
    poly = problem.polygon
    lo = np.array([delta / poly.edge_length(e) for e in edges])
    hi = 1 - lo
    b0 = placement_box(problem, edges, 0.5 * (lo + hi), 0.0, "l1", mu, lam)
    best, best_score, n, t0 = None, -np.inf, 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds or best is None:
        x = lo + rng.random((64, len(edges))) * (hi - lo)
        d = np.array([delta / poly.edge_length(e) for e in edges])
        noise = (rng.random((64, perturb, len(edges))) * 2 - 1) * d
        scores = box_quality(b0, (x[:, None, :] + noise).reshape(-1, len(edges))).reshape(64, perturb).mean(1)
        j = int(np.argmax(scores))
        n += 64
        if scores[j] > best_score:
            best, best_score = x[j], scores[j]
    return box_worst_case(placement_box(problem, edges, best, delta, "l1", mu, lam)).value, n


def robust_rows(quick: bool = False):
    rng = np.random.default_rng(0)
    out = []
    for name, problem, mu in cases():
        t0 = time.perf_counter()
        nominal = optigrip.solve(problem)
        t_nom = time.perf_counter() - t0
        edges = [f.edge for f in nominal.fingers]
        lam = 1.0 / problem.polygon.radius_about(problem.center)
        rho = problem.polygon.radius_about(problem.center)
        for frac in ((0.01,) if quick else (0.01, 0.05)):
            delta = frac * rho
            at = np.array([f.at for f in nominal.fingers])
            clipped = box_worst_case(placement_box(problem, edges, at, delta, "l1", mu, lam)).value
            inner = np.array([delta / problem.polygon.edge_length(e) for e in edges])
            moved_in = box_worst_case(placement_box(problem, edges, np.clip(at, inner, 1 - inner), delta, "l1", mu,
                                                    lam)).value
            t0 = time.perf_counter()
            ro = robust_optimum(problem, edges, delta, mu, lam)
            t_rob = time.perf_counter() - t0
            exact = box_worst_case(placement_box(problem, edges, ro.centre, delta, "l1", mu, lam)).value
            dex, n = dexnet_best(problem, edges, mu, lam, delta, t_rob, rng)
            gap = min(min(c, 1 - c) * problem.polygon.edge_length(e) for c, e in zip(ro.centre, edges))
            gap0 = min(min(c, 1 - c) * problem.polygon.edge_length(e) for c, e in zip(at, edges))
            centre_eps = float(box_quality(placement_box(problem, edges, ro.centre, 0.0, "l1", mu, lam),
                                           ro.centre)[0])
            out.append({"case": name, "delta/rho": frac, "nominal eps": nominal.objective.value,
                        "nominal worst (clipped)": clipped,
                        "nominal moved δ inside, worst": moved_in, "robust worst": exact, "robust bracket": ro.upper - ro.lower,
                        "dexnet worst": dex, "dexnet grips": n, "nominal s": t_nom, "robust s": t_rob,
                        "robust nominal eps": centre_eps, "nominal corner gap / delta": gap0 / delta,
                        "robust corner gap / delta": gap / delta})
    return out


def regions_rows(quick: bool = False):
    problem = optigrip.load(ROOT / "problems" / "contact-regions-rectangle.yaml")
    t0 = time.perf_counter()
    r = optigrip.solve(problem)
    t_sol = time.perf_counter() - t0
    t = r.extras.level
    poly, edges = problem.polygon, list(r.extras.edges)
    lam = r.extras.torque_weight
    L = np.array([poly.edge_length(e) for e in edges])
    n = 11 if quick else 31
    t0 = time.perf_counter()
    best = 0.0
    for c0 in np.linspace(0, 1, n):
        for c1 in np.linspace(0, 1, n):
            c = np.array([c0, c1])
            lo, hi = 0.0, float(2 * min(min(c), 1 - min(c), max(c), 1 - max(c)) * L.min())
            for _ in range(30):
                ell = 0.5 * (lo + hi)
                box = placement_box(problem, edges, c, 0.5 * ell, "l1", 0.5, lam)  # equal edges: ±ℓ/2 each
                if box_worst_case(box).value >= t:
                    lo = ell
                else:
                    hi = ell
            best = max(best, lo)
    t_grid = time.perf_counter() - t0
    return [{"case": "contact regions, rectangle jaw", "level": t, "socp length": r.objective.value,
             "grid length": best, "grid centres": n * n, "solve s": t_sol, "grid s": t_grid}]


GROWTH_KINDS = (("4 frictionless", "force-closure", {}, 0.0, "l1"),
                ("jaw μ=0.5", "friction-grasp", {"contacts": 2, "friction": 0.5}, 0.5, "l1"),
                ("semiclosure F", "semiclosure", {}, 0.0, "total"))


def _corner_gap(problem, edges, at, delta):
    """The closest finger's distance to its edge's ends, in δ."""
    poly = problem.polygon
    return min(min(c, 1 - c) * poly.edge_length(e) for c, e in zip(at, edges)) / delta


def growth_rows(quick: bool = False) -> list[dict]:
    """Table 3, on the growth-table outlines (:func:`bench_scale.polygon`: regular, random, elongated 3:1
    n-gons), whole-polygon searches at δ = auto (0.01ρ): per kind the nominal optimum's ε (F) and worst
    case (box clipped to the edge; ``inf``: semiclosure lost), the worst case of the nominal grip moved δ
    inside the edges' ends, the robust optimum's worst case (``objective: robust``, searched over every
    edge assignment), its own nominal quality and what it costs against the nominal optimum, how far each
    grip's closest finger is from an edge's end (in δ), the Dex-Net-style sampler's best worst case at
    the robust solve's time (ε kinds only; sampled on the robust optimum's edges, which favours it), and
    both times."""
    from bench_scale import SHAPES, polygon

    out, rng = [], np.random.default_rng(1)
    for shape in SHAPES:
        for n in ((6,) if quick else (6, 8)):
            V = polygon(shape, n).tolist()
            for label, kind, keys, mu, quality in GROWTH_KINDS:
                data = {"problem": kind, "name": f"{shape}-{n}", "object": {"vertices": V}, **keys}
                problem = optigrip.from_dict(data)
                t0 = time.perf_counter()
                nominal = optigrip.solve(problem)
                t_nom = time.perf_counter() - t0
                t0 = time.perf_counter()
                robust = optigrip.solve(optigrip.from_dict({**data, "objective": "robust"}))
                t_rob = time.perf_counter() - t0
                rb, rr = nominal.robustness, robust.robustness
                delta = rb.tolerance
                edges, at = [f.edge for f in nominal.fingers], np.array([f.at for f in nominal.fingers])
                lam = 1.0 / problem.polygon.radius_about(problem.center)
                inner = np.array([delta / problem.polygon.edge_length(e) for e in edges])
                moved = box_worst_case(placement_box(problem, edges, np.clip(at, inner, 1 - inner), delta, quality,
                                                     mu, lam)).value
                redges, rat = [f.edge for f in robust.fingers], np.array([f.at for f in robust.fingers])
                dex = dexnet_best(problem, redges, mu, lam, delta, t_rob, rng)[0] if quality == "l1" else None
                worst_nom = np.inf if rb.worst_case is None else rb.worst_case
                cost = (1 - rr.nominal / nominal.objective.value if quality == "l1"
                        else rr.nominal / nominal.objective.value - 1)
                out.append({"outline": f"{shape}-{n}", "kind": label, "nominal": nominal.objective.value,
                            "nominal worst": worst_nom, "nominal moved δ in, worst": moved,
                            "robust worst": robust.objective.value, "robust agrees": robust.check.agrees,
                            "dexnet worst": "—" if dex is None else dex, "robust's nominal": rr.nominal,
                            "nominal cost": cost, "nominal gap/δ": _corner_gap(problem, edges, at, delta),
                            "robust gap/δ": _corner_gap(problem, redges, rat, delta),
                            "nominal s": t_nom, "robust s": t_rob})
    return out


def rows(quick: bool = False) -> list[dict]:
    """The tables' rows in one list (``benchmarks/run.py`` prints a family's rows as one table)."""
    return robust_rows(quick) + regions_rows(quick) + growth_rows(quick)


def _print(table):
    keys = list(table[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for row in table:
        print("| " + " | ".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in row.values()) + " |")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    for table in (robust_rows(args.quick), regions_rows(args.quick), growth_rows(args.quick)):
        _print(table)
        print()
