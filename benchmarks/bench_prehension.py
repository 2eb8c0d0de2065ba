"""Prehension benchmarks (issues 3 and 9): edge-triple NLP per instance after compiling, the closed form,
whole-polygon searches, and the same triangle NLP with SciPy SLSQP from the same starting points.

``python benchmarks/bench_prehension.py`` prints the table (``--growth``: the search growth table,
pruned against ``--exhaustive`` side by side); :func:`rows` returns it for the suite runner.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import optigrip  # noqa: E402
from optigrip import backends  # noqa: E402
from optigrip.references import closed_forms, edge_triple_optimum  # noqa: E402

N_TRIANGLES = 200


def _triangles(rng, count):
    """Random triangles with G inside, each a prehension problem with one finger per edge, and the
    analytic optimum ``Q`` of each (the reference every NLP row is scored against)."""
    out = []
    while len(out) < count:
        V = rng.uniform(-1, 1, (3, 2))
        if abs(float(np.linalg.det(np.c_[V[1] - V[0], V[2] - V[0]]))) < 0.2:
            continue
        w = rng.dirichlet([2, 2, 2]) * 0.8 + 0.2 / 3
        pb = optigrip.from_polygon(V, "prehension", center_of_mass=w @ V,
                                   contacts=[{"edge": 0}, {"edge": 1}, {"edge": 2}])
        out.append((pb, edge_triple_optimum(pb).Q))
    return out


def _nlp_runs(cases, solver):
    """One solve per triangle from the family's own start (``backends.nlps``), through the family's own
    attempts (its tuned options; for sqpmethod, Ipopt re-solves when SQP stalls).  Returns (median ms,
    success rate); success means the solver reported success and its t (= Q for this structure) reaches
    the analytic optimum."""
    pairs = [backends.nlps(pb)[0] for pb, _ in cases]
    attempts = backends.family_attempts(cases[0][0], solver)
    for a in attempts:  # compile outside the timing
        backends.solve(pairs[0][0], pairs[0][1], a.solver, a.options)
    times, ok = [], 0
    for (nlp, inst), (_, Q) in zip(pairs, cases):
        sol = backends.solve_attempts(nlp, inst, attempts)
        times.append(1e3 * sol.seconds)
        ok += bool(sol.ok and abs(sol.x[-1] - Q) <= 1e-5 * Q)
    return float(np.median(times)), ok / len(cases)


def _user_slsqp(p, x0, lbx, ubx):
    """The same edge-triple NLP as a Python user writes it for SciPy: numpy callbacks, finite-difference
    derivatives (no CasADi).  ``p`` is the NLP's parameter vector (3 x edge block, G, o, sA)."""
    edges = [p[8 * k:8 * k + 8] for k in range(3)]
    G, o, sA = p[24:26], p[26], p[27]

    def cross(a, b):
        return a[0] * b[1] - a[1] * b[0]

    def area(a, b, c):
        return cross(b - a, c - a)

    dirs = [q[4:6] for q in edges]
    S = [o * cross(dirs[(i + 1) % 3], dirs[(i + 2) % 3]) for i in range(3)]
    total = sum(S)

    def cons(x):
        H, t = x[:2], x[2]
        fr = [q[2:4] @ (H - q[0:2]) / (q[2:4] @ q[2:4]) for q in edges]
        pts = [q[0:2] + f * q[2:4] for q, f in zip(edges, fr)]
        A = area(*pts)
        Ai = (area(G, pts[1], pts[2]), area(pts[0], G, pts[2]), area(pts[0], pts[1], G))
        rows = [S[i] * sA * A - sg * t * Ai[i] * total for i in range(3) for sg in (1, -1)]
        return np.array(rows + [f - q[6] for f, q in zip(fr, edges)] + [q[7] - f for f, q in zip(fr, edges)])

    return minimize(lambda x: -x[2], x0, method="SLSQP", bounds=list(zip(lbx, ubx)),
                    constraints=[{"type": "ineq", "fun": cons}], options={"maxiter": 200, "ftol": 1e-10})


def _user_slsqp_runs(cases):
    """Median ms and success of :func:`_user_slsqp` from the same starts as :func:`_nlp_runs`."""
    times, ok = [], 0
    for pb, Q in cases:
        _, inst = backends.nlps(pb)[0]
        t0 = time.perf_counter()
        res = _user_slsqp(inst.p, inst.x0, inst.lbx, inst.ubx)
        times.append(1e3 * (time.perf_counter() - t0))
        ok += bool(res.success and abs(res.x[2] - Q) <= 1e-5 * Q)
    return float(np.median(times)), ok / len(cases)


def _closed_form_us(cases, repeat=20):
    run = closed_forms([pb for pb, _ in cases])
    t0 = time.perf_counter()
    for _ in range(repeat):
        run()
    return (time.perf_counter() - t0) / (repeat * len(cases)) * 1e6


def _random_convex(rng, n):
    while True:
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        # the smallest gap scaled with n: a fixed 0.05 is (almost) never met by 100 random angles
        if np.diff(np.r_[ang, ang[0] + 2 * np.pi]).max() < 0.9 * np.pi and np.diff(ang).min() > min(
                0.05, 0.3 / n):
            break
    return np.c_[1.2 * np.cos(ang), 0.8 * np.sin(ang)]


def _concave12(rng):
    a = np.linspace(0, 2 * np.pi, 13)[:-1]
    r = np.where(np.arange(12) % 3 == 0, 0.55, 1.0) * (1 + 0.1 * rng.uniform(-1, 1, 12))
    return np.c_[r * np.cos(a), r * np.sin(a)]


def _search_seconds(vertices, repeat=3):
    pb = optigrip.from_dict({"problem": "prehension", "object": {"vertices": vertices.tolist()}}, "bench.yaml")
    optigrip.solve(pb)  # compile the structures once
    times, res = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = optigrip.solve(pb)
        times.append(time.perf_counter() - t0)
    assert res.status == "optimal" and res.check.agrees, res.check
    return min(times), pb


def rows() -> list[dict]:
    rng = np.random.default_rng(2024)
    cands = _triangles(rng, N_TRIANGLES)
    ipopt_ms, ipopt_ok = _nlp_runs(cands, "ipopt")
    sqp_ms, sqp_ok = _nlp_runs(cands, "sqpmethod")
    slsqp_ms, slsqp_ok = _nlp_runs(cands, "slsqp")
    user_ms, user_ok = _user_slsqp_runs(cands)
    cf_us = _closed_form_us(cands)
    s20, _ = _search_seconds(_random_convex(rng, 20))
    s12, pb12 = _search_seconds(_concave12(rng))
    n = f"of {N_TRIANGLES} triangles, one start each (the family's own)"
    return [
        {"benchmark": "edge-triple NLP, ipopt: median per instance", "value": ipopt_ms, "unit": "ms",
         "target": "<= 2", "ok": ipopt_ms <= 2.0, "note": f"success {ipopt_ok:.1%} {n}"},
        {"benchmark": "edge-triple NLP, sqpmethod (+ipopt if it stalls)", "value": sqp_ms, "unit": "ms",
         "target": "<= 2", "ok": sqp_ms <= 2.0, "note": f"success {sqp_ok:.1%} {n}"},
        {"benchmark": "edge-triple NLP, scipy SLSQP, same starts", "value": slsqp_ms, "unit": "ms",
         "target": "baseline", "ok": True, "note": f"success {slsqp_ok:.1%} {n}"},
        {"benchmark": "edge-triple NLP, scipy SLSQP as a user writes it (numpy, FD)", "value": user_ms,
         "unit": "ms", "target": "baseline", "ok": True, "note": f"success {user_ok:.1%} {n}"},
        {"benchmark": "speed-up vs SLSQP (CasADi derivatives): ipopt", "value": slsqp_ms / ipopt_ms, "unit": "x",
         "target": "info", "ok": True, "note": "Ipopt's per-solve overhead dominates 3-variable NLPs"},
        {"benchmark": "speed-up vs user SLSQP (numpy, FD): ipopt", "value": user_ms / ipopt_ms, "unit": "x",
         "target": ">= 5", "ok": user_ms / ipopt_ms >= 5 and ipopt_ok >= user_ok,
         "note": "and at least the same success"},
        {"benchmark": "speed-up vs SLSQP: optigrip (sqpmethod +ipopt)", "value": slsqp_ms / sqp_ms, "unit": "x",
         "target": ">= 5", "ok": slsqp_ms / sqp_ms >= 5 and sqp_ok >= slsqp_ok,
         "note": "and at least the same success"},
        {"benchmark": "closed form H* (edge triple)", "value": cf_us, "unit": "us", "target": "<= 20",
         "ok": cf_us <= 20},
        {"benchmark": "search: random convex 20-gon", "value": s20, "unit": "s", "target": "<= 1",
         "ok": s20 <= 1.0,
         "note": "C(20,3) = 1140 triples"},
        {"benchmark": "search: 12-vertex concave polygon", "value": s12, "unit": "s", "target": "<= 5",
         "ok": s12 <= 5.0, "note": f"{len(pb12.polygon.reflex_vertices)} reflex vertices"},
    ]


def _concave(rng, n, reflex, jitter=0.002):
    """n-gon with ``reflex`` vertices pulled in; a radial ``jitter`` of 5 % makes a noisy outline with
    many more reflex vertices (like a scanned contour)."""
    a = np.linspace(0, 2 * np.pi, n + 1)[:-1]
    r = 1 + jitter * rng.uniform(-1, 1, n)
    r[np.linspace(0, n, reflex, endpoint=False).astype(int) + 1] = 0.55
    return np.c_[r * np.cos(a), r * np.sin(a)]


def _reflex(vertices):
    return optigrip.from_polygon(vertices, "prehension").polygon.reflex_vertices


def _one_search(vertices, objective, exhaustive):
    pb = optigrip.from_dict({"problem": "prehension", "object": {"vertices": vertices.tolist()},
                             "objective": objective}, "bench.yaml")
    optigrip.solve(pb, top=1)  # compile once
    t0 = time.process_time()
    res = optigrip.solve(pb, top=1, exhaustive=exhaustive)
    return time.process_time() - t0, res


_CHILD = """
import sys, json, numpy as np
sys.path.insert(0, {root!r})
from benchmarks.bench_prehension import _one_search
t, r = _one_search(np.array(json.loads(sys.argv[1])), sys.argv[2], True)
print(json.dumps([t, r.objective.value, r.search.solved]))
"""


def _exhaustive_child(vertices, objective, timeout=60.0):
    """The exhaustive search in a child process (CPU seconds, value, solved), None past ``timeout``."""
    import json
    import subprocess

    try:
        out = subprocess.run([sys.executable, "-c", _CHILD.format(root=str(ROOT)), json.dumps(vertices.tolist()),
                              objective], capture_output=True, text=True, timeout=timeout, check=True)
    except (subprocess.TimeoutExpired, subprocess.CalledProcessError):
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


#: Largest n for which the exhaustive search is run beside (in a child, capped at 60 s).
EXHAUSTIVE_UP_TO = 48


GROWTH_SIZES = (8, 12, 16, 24, 32, 48, 64, 96, 100, 200)


def growth_polygons(sizes=GROWTH_SIZES) -> list[tuple[str, int, np.ndarray]]:
    """The growth table's polygons; each drawn from its own seed, so a row does not depend on the sizes
    asked for: regular, random and elongated 3:1 n-gons, two 40-vertex concave outlines (8 pulled-in
    vertices; a noisy one with 16 reflex vertices, like a scanned contour)."""
    polys = []
    for n in sizes:
        polys += [("regular", n, np.c_[np.cos(0.1 + 2 * np.pi * np.arange(n) / n),
                                        np.sin(0.1 + 2 * np.pi * np.arange(n) / n)]),
                  ("random", n, _random_convex(np.random.default_rng([7, n]), n)),
                  ("elongated 3:1", n, _random_convex(np.random.default_rng([8, n]), n) * [3.0 / 1.2, 1.0 / 0.8])]
    polys += [("concave 40", 40, _concave(np.random.default_rng(40), 40, 8)),
              ("noisy concave 40", 40, _concave(np.random.default_rng(NOISY_SEED), 40, 3, jitter=0.05))]
    return polys


#: Seed of the noisy concave 40-gon (16 reflex vertices).
NOISY_SEED = 44


def growth_rows(sizes=GROWTH_SIZES, objectives=("total", "max")) -> list[dict]:
    """Search growth: pruned (this code) against --exhaustive, side by side in one run (CPU seconds).

    The exhaustive search runs in a child capped at 60 s, only up to ``EXHAUSTIVE_UP_TO`` vertices
    (beyond, it is predicted to take longer: it grows as n^3 enumerations)."""
    out = []
    for kind, n, V in growth_polygons(sizes):
        for objective in objectives:
            t, res = _one_search(V, objective, False)
            d = res.to_dict()["search_details"]
            # predicted exhaustive CPU: ~1 ms per edge-triple enumeration, ~20 ms per vertex-triple NLP
            predicted = 1e-3 * d["edge_triples"] + 2e-2 * d["vertex_triples"]
            ex = _exhaustive_child(V, objective) if n <= EXHAUSTIVE_UP_TO and predicted <= 60 else None
            out.append({"polygon": kind, "n": n, "reflex": len(_reflex(V)), "objective": objective,
                        "candidates": res.search.candidates,
                        "solved": res.search.solved, "nlps": d.get("vertex_solved", 0),
                        "enumerated": d.get("enumerated", 0), "pruned": res.search.pruned_by_bound,
                        "failed": res.search.failed, "seconds": t, "value": res.objective.value,
                        "agrees": res.check.agrees,
                        "exhaustive_seconds": None if ex is None else ex[0],
                        "exhaustive_solved": None if ex is None else ex[2],
                        "same_optimum": None if ex is None else abs(ex[1] - res.objective.value) <= 1e-7 * ex[1]})
    return out


def _arg(name, default):
    return tuple(int(x) for x in sys.argv[sys.argv.index(name) + 1].split(",")) if name in sys.argv else default


def print_growth() -> int:
    from rich.console import Console
    from rich.table import Table

    table = Table(title="prehension search growth (CPU s; exhaustive in a child, 60 s cap)", title_justify="left")
    cols = ("polygon", "n", "reflex", "objective", "candidates", "solved", "nlps", "enumerated", "pruned",
            "failed", "seconds",
            "exhaustive_seconds", "exhaustive_solved", "same_optimum", "agrees")
    for col in cols:
        table.add_column(col)
    rows_ = growth_rows(_arg("--sizes", GROWTH_SIZES),
                        tuple(sys.argv[sys.argv.index("--objectives") + 1].split(","))
                        if "--objectives" in sys.argv else ("total", "max"))
    for r in rows_:
        table.add_row(*[("-" if r[c] is None else f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c]))
                        for c in cols])
    Console(width=240).print(table)
    return 0 if all(r["agrees"] and r["same_optimum"] is not False for r in rows_) else 1


def main() -> int:
    if "--growth" in sys.argv:
        return print_growth()
    from rich.console import Console
    from rich.table import Table

    table = Table(title="prehension benchmarks", title_justify="left")
    for col in ("benchmark", "value", "unit", "target", "ok", "note"):
        table.add_column(col, justify="right" if col == "value" else "left")
    out = rows()
    for r in out:
        table.add_row(r["benchmark"], f"{r['value']:.4g}", r["unit"], r["target"], "yes" if r["ok"] else "NO",
                      r.get("note", ""))
    Console().print(table)
    return 0 if all(r["ok"] for r in out) else 1


if __name__ == "__main__":
    sys.exit(main())
