"""Every figure issues 9, 10 and 12 name, measured side by side in one run, as one markdown table.

Public API only (``import optigrip``; ``optigrip.backends`` for the stacked-vs-single Ipopt rows).  Each
figure is the median of ``--repeat`` runs (default 3; ``--quick``: 1) after one warm-up solve per family
(compiling the NLPs is not what the figures time).  A row is met when its time is within the target
*and* the answer's independent check agrees (and, for friction grasps, the certified gap is ≤ 1e-6).
Timings on a shared machine are noisy: compare rows of the same run, not runs of different days.

    python benchmarks/figures.py [--repeat N] [--quick]
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for _path in (ROOT, ROOT / "benchmarks"):  # the family benchmarks' outline generators
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

import numpy as np  # noqa: E402

import optigrip  # noqa: E402

CASE3 = ROOT / "problems" / "fourth-finger-case3.yaml"


def regular(n: int) -> np.ndarray:
    a = 0.1 + 2 * np.pi * np.arange(n) / n
    return np.c_[np.cos(a), np.sin(a)]


def random_convex(n: int, seed: int = 0) -> np.ndarray:
    """Sorted random angles with jittered radii (no gap over 0.9π, so G stays inside)."""
    rng = np.random.default_rng(1000 * n + seed)
    while True:
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        if np.diff(np.r_[a, a[0] + 2 * np.pi]).max() < 0.9 * np.pi and np.diff(a).min() > 0.2 / n:
            return np.c_[np.cos(a), np.sin(a)] * rng.uniform(0.9, 1.1, (n, 1))


def ellipse_regular(n: int) -> np.ndarray:
    """Equal angles on a 1.3 × 1 ellipse (the friction benchmark's outlines)."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[1.3 * np.cos(a), np.sin(a)]


def _median_solve(problem, repeat: int, top: int = 5) -> tuple[float, object]:
    times, res = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = optigrip.solve(problem, top=top)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), res


def _wall(cmd: list[str], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, capture_output=True, check=False)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def search_cases() -> list[tuple[str, str, np.ndarray, dict, float]]:
    """(issue, figure, vertices, YAML keys, target s) of every whole-polygon search figure."""
    fc, semi, pre = "force-closure", "semiclosure", "prehension"
    out = []
    for n, target in ((24, 0.5), (48, 3.0), (96, 15.0)):
        for shape, v in (("regular", regular(n)), ("random", random_convex(n))):
            out.append(("9", f"force closure {n}-gon {shape}", v, {"problem": fc}, target))
    for shape, v in (("regular", regular(128)), ("random", random_convex(128))):  # issue 25: at the search limit
        out.append(("25", f"force closure 128-gon {shape}", v, {"problem": fc}, 4.0))
    import bench_semiclosure  # the growth table's outlines: the figures are rows of it

    shapes = bench_semiclosure.SHAPES
    for objective in ("total", "max"):
        keys = {"problem": semi, "objective": objective}
        for shape in ("regular", "random"):
            out.append(("9", f"semiclosure 20-gon {shape} {objective}", shapes[shape](20), keys, 0.5))
        for shape in ("regular", "random"):
            out.append(("9", f"semiclosure 48-gon round ({shape}) {objective}", shapes[shape](48), keys, 2.0))
        out.append(("9", f"semiclosure 48-gon elongated 3:1 {objective}", shapes["elongated-3:1"](48), keys, 5.0))
    import bench_prehension  # the growth table's outlines (random: sorted random angles on a 1.2:0.8 ellipse)

    targets = {100: 1.0, 200: 3.0, 40: 3.0}
    for shape, n, v in bench_prehension.growth_polygons((100, 200)):
        for objective in ("total", "max"):
            out.append(("9", f"prehension {n}-gon {shape} {objective}", v, {"problem": pre, "objective": objective},
                        targets[n]))
    jaw, three = {"problem": "friction-grasp", "contacts": 2, "friction": 0.5}, {"problem": "friction-grasp",
                                                                                 "contacts": 3, "friction": 0.5}
    for shape, make in (("1.3:1 ellipse", ellipse_regular), ("regular", regular)):
        out.append(("12", f"parallel jaw 48-gon ({shape})", make(48), jaw, 0.5))
        out.append(("12", f"parallel jaw 96-gon ({shape})", make(96), jaw, 2.0))
        out.append(("12", f"three contacts 12-gon ({shape})", make(12), three, 2.0))
        out.append(("12", f"three contacts 24-gon ({shape})", make(24), three, 10.0))
    return out


def _gap(res) -> float | None:
    bracket = getattr(res.extras, "bracket", None)
    return None if bracket is None else float(bracket.gap)


def search_rows(repeat: int, cases=None, top: int = 5) -> list[dict]:
    """The search figures at ``optigrip.solve``'s (and the CLI's) default ``top = 5``: the certified optimum
    and four runners-up, the 5th best being the incumbent the stop rule must beat."""
    rows, warmed = [], set()
    for issue, name, v, keys, target in (search_cases() if cases is None else cases):
        keys = dict(keys)
        problem = optigrip.from_polygon(v, keys.pop("problem"), name=name.replace(" ", "-"), **keys)
        if problem.kind not in warmed:  # compile this family's NLPs before timing it
            optigrip.solve(optigrip.from_polygon(regular(8), problem.kind, **keys))
            warmed.add(problem.kind)
        sec, res = _median_solve(problem, repeat, top)
        gap = _gap(res)
        ok = res.check.agrees and res.status == "optimal" and (gap is None or gap <= 1e-6)
        st = res.search
        note = f"{st.candidates} candidates, {st.solved} solved" if st is not None else ""
        note += f", gap {gap:.1e}" if gap is not None else ""
        rows.append({"issue": issue, "figure": name, "measured": f"{sec:.3g} s ({note}; check "
                     f"{'agrees' if res.check.agrees else 'DISAGREES'})",
                     "target": f"≤ {target:g} s" if target else "— (information)",
                     "met": (ok and sec <= target) if target else None})
    return rows


STACK_KS = (25, 50, 100)


def stacked_rows(repeat: int) -> list[dict]:
    """Per-instance ms of one Ipopt call each, SciPy SLSQP each, and the stacked batch (the best of
    :data:`STACK_KS` blocks per solve), on the same instances."""
    import bench_semiclosure

    be = optigrip.backends
    # the instances a force-closure search of a random 16-gon solves first (bench_scale's stacked table)
    nlp, insts, _ = be.instances(optigrip.from_polygon(bench_semiclosure.random_round(16, 7), "force-closure"), 600)
    fn = be.compile(nlp, "ipopt")
    be.run(fn, nlp, insts[0], "ipopt")
    for k in STACK_KS:
        be.solve_stacked(nlp, insts[:k], k)  # compile the stacked solvers

    def per_instance(fn_all) -> tuple[float, list]:
        times, sols = [], None
        for _ in range(repeat):
            t0 = time.perf_counter()
            sols = fn_all()
            times.append(time.perf_counter() - t0)
        return 1e3 * statistics.median(times) / len(insts), sols

    single_ms, single = per_instance(lambda: [be.run(fn, nlp, i, "ipopt") for i in insts])
    by_k = {k: per_instance(lambda k=k: be.solve_stacked(nlp, insts, k)) for k in STACK_KS}
    best_k = min(by_k, key=lambda k: by_k[k][0])
    stacked_ms, stacked = by_k[best_k]
    slsqp_ms, _ = per_instance(lambda: [be.solve(nlp, i, "slsqp") for i in insts])
    # ε = the last variable; where one route ends outside closure (ε ≤ 0: another local optimum of this
    # nonconvex NLP, which the search re-solves from its LP witness) the two are not the same optimum
    both = [(a.x[-1], b.x[-1]) for a, b in zip(single, stacked) if a.ok and b.ok and a.x[-1] > 0 and b.x[-1] > 0]
    diff = max((abs(a - b) for a, b in both), default=float("nan"))
    same = len(both) >= 0.9 * len(insts) and diff <= 1e-7
    return [
        {"issue": "9", "figure": f"stacked Ipopt per instance ({len(insts)} force-closure candidates, best K = "
                                 f"{best_k} of {', '.join(map(str, STACK_KS))}; derivatives "
                                 f"{'compiled' if be.native_derivatives(nlp) else 'on the virtual machine'})",
         "measured": f"{stacked_ms:.3g} ms (single {single_ms:.3g} ms, SLSQP {slsqp_ms:.3g} ms)",
         "target": "≤ 0.2 ms", "met": stacked_ms <= 0.2},
        {"issue": "9", "figure": "stacked vs one Ipopt call per instance", "measured": f"{single_ms / stacked_ms:.2f}×",
         "target": "≥ 5×", "met": single_ms / stacked_ms >= 5},
        {"issue": "9", "figure": "stacked vs SciPy SLSQP per instance", "measured": f"{slsqp_ms / stacked_ms:.2f}×",
         "target": "≥ 5×", "met": slsqp_ms / stacked_ms >= 5},
        {"issue": "9", "figure": "stacked optima vs single", "measured": f"max abs Δε {diff:.1e} "
         f"({len(both)}/{len(insts)} both in closure)", "target": "≤ 1e-7", "met": same},
    ]


def startup_rows(repeat: int) -> list[dict]:
    imp = _wall([sys.executable, "-c", "import optigrip"], repeat)
    case3 = _wall([sys.executable, str(ROOT / "solve.py"), "solve", str(CASE3)], repeat)
    return [{"issue": "10", "figure": "import optigrip (wall)", "measured": f"{imp:.3g} s", "target": "≤ 0.5 s",
             "met": imp <= 0.5},
            {"issue": "10", "figure": "optigrip solve fourth-finger-case3.yaml (wall)", "measured": f"{case3:.3g} s",
             "target": "≤ 1.0 s", "met": case3 <= 1.0}]


def table(rows: list[dict]) -> str:
    lines = ["| issue | figure | measured | target | met |", "|---|---|---|---|---|"]
    lines += [f"| {r['issue']} | {r['figure']} | {r['measured']} | {r['target']} | "
              f"{'—' if r['met'] is None else 'yes' if r['met'] else 'NO'} |" for r in rows]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per figure (the median is reported)")
    ap.add_argument("--quick", action="store_true", help="one run per figure")
    args = ap.parse_args(argv)
    repeat = 1 if args.quick else max(1, args.repeat)
    rows = startup_rows(repeat) + stacked_rows(repeat) + search_rows(repeat)
    print(table(rows))
    scored = [r for r in rows if r["met"] is not None]
    print(f"\n{sum(bool(r['met']) for r in scored)}/{len(scored)} met (median of {repeat}; noisy shared machine)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
