"""optigrip benchmark suite: ``python benchmarks/run.py [--quick] [--solvers a,b] [--out FILE]``.

One run, medians, printed as Markdown (paste it into the README):

1. the families' own rows (``rows()`` of ``benchmarks/bench_<family>.py`` when they exist);
2. per bundled problem: the NLP's value against the analytic/certified value, NLP time and whole-pipeline time;
3. per compiled structure: compile once and reuse vs rebuild the solver every solve;
4. per compiled structure: the CasADi plugins against SciPy SLSQP on the same formulation;
5. search time as the polygon grows (n = 4 … 24, regular and random convex) for every search kind.
"""
from __future__ import annotations

import argparse
import importlib
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for entry in (ROOT, ROOT / "benchmarks"):
    if str(entry) not in sys.path:
        sys.path.insert(0, str(entry))

import numpy as np  # noqa: E402

import optigrip  # noqa: E402  (the public API only: optigrip.*, optigrip.backends)

#: Benchmarks beside the families' own (declared in their registrations): start-up cost and batches.
EXTRA_BENCHES = {"bench_startup": {}, "bench_batch": {"parts": 40}}


def family_benches() -> dict[str, dict]:
    """Benchmark script stem -> keyword arguments of its ``rows``: every family's declared bench, then the extras."""
    return {**{f.bench: {} for f in optigrip.families().values() if f.bench}, **EXTRA_BENCHES}


def searches() -> dict:
    """Search kinds -> YAML keys of a search problem on a polygon, as the families declare them."""
    return {kind: keys for fam in optigrip.families().values() for kind, keys in fam.searches.items()}


def median_time(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    """Median wall time of ``fn()`` over ``repeat`` calls, and the last return value."""
    times, out = [], None
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def markdown(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    def cell(v):
        if v is None:
            return "—"
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v).replace("|", "\\|")
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def ms(seconds: float | None) -> float | None:
    return None if seconds is None else 1e3 * seconds


def kinds_available() -> list[str]:
    out = []
    for fam in optigrip.families().values():
        try:
            mod = fam.solver_module()
        except ImportError:
            continue
        if hasattr(mod, "solve") and hasattr(mod, "nlps"):  # a package still being written has neither
            out.extend(fam.kinds)
    return sorted(out)


# --- 1. the families' benchmarks -----------------------------------------------------------------
def family_rows(quick: bool) -> str:
    """Each ``bench_<family>.rows()`` as its own table (the families measure different things)."""
    parts, missing = [], []
    for name, kwargs in family_benches().items():
        if not (ROOT / "benchmarks" / f"{name}.py").exists():
            missing.append(name)
            continue
        mod = importlib.import_module(name)
        try:
            got = [dict(r) for r in mod.rows(quick=quick, **kwargs)]
        except TypeError:
            got = [dict(r) for r in mod.rows(**kwargs)]
        keys = [k for k in dict.fromkeys(k for r in got for k in r) if any(r.get(k) is not None for r in got)]
        parts.append(f"**{name.removeprefix('bench_')}** (`benchmarks/{name}.py`)\n\n"
                     + markdown(keys, [[r.get(k) for k in keys] for r in got]))
    if missing:
        parts.append(f"(not present: {', '.join(missing)})")
    return "\n\n".join(parts) if parts else "no family benchmarks found"


# --- 2. NLP vs analytic per bundled problem -----------------------------------------------------
def bundled(repeat: int, kinds: Sequence[str]) -> str:
    rows = []
    for path in sorted((ROOT / "problems").glob("*.yaml")):
        problem = optigrip.load(path)
        if problem.kind not in kinds:
            continue
        optigrip.solve(problem)  # warm: compile outside the timing
        wall, r = median_time(lambda: optigrip.solve(problem), repeat)
        gap = None if r.objective.value is None or r.check.value is None else abs(r.objective.value - r.check.value)
        rows.append([problem.name, problem.kind, r.status, r.objective.value, r.check.value, gap,
                     r.check.method, r.solver.solves, ms(r.solver.seconds), ms(wall), "yes" if r.ok else "NO"])
    return markdown(["problem", "kind", "status", "NLP value", "reference value", "|gap|", "reference method",
                     "NLP solves", "NLP time [ms]", "pipeline time [ms]", "ok"], rows)


# --- 3. + 4. per structure: compile once vs rebuild; plugins vs SLSQP ------------------------------
def representatives(kinds: Sequence[str]):
    """(label, nlp, instance) per kind from the first bundled problem of that kind."""
    seen, out = set(), []
    for path in sorted((ROOT / "problems").glob("*.yaml")):
        problem = optigrip.load(path)
        if problem.kind in seen or problem.kind not in kinds:
            continue
        seen.add(problem.kind)
        nlp, inst = optigrip.backends.nlps(problem)[0]
        out.append((f"{problem.kind} ({problem.name})", nlp, inst))
    return out


def compile_vs_rebuild(reps, repeat: int) -> str:
    from optigrip.backends import build_solver, run, solver_output

    rows = []
    with solver_output():
        for label, nlp, inst in reps:
            build, fn = median_time(lambda: build_solver(nlp, "ipopt"), repeat)
            cached, _ = median_time(lambda: run(fn, nlp, inst, "ipopt"), 5 * repeat)
            rebuild, _ = median_time(lambda: run(build_solver(nlp, "ipopt"), nlp, inst, "ipopt"), repeat)
            rows.append([label, nlp.key, nlp.nx, nlp.ng, ms(build), ms(cached), ms(rebuild),
                         f"{rebuild / cached:.1f}x" if cached > 0 else None])
    return markdown(["structure", "key", "nx", "ng", "compile [ms]", "solve, compiled once [ms]",
                     "rebuild + solve [ms]", "rebuild / once"], rows)


def solvers_vs_slsqp(reps, solvers: Sequence[str], repeat: int) -> str:
    from optigrip.backends import compile, run, solver_output

    rows = []
    with solver_output():
        for label, nlp, inst in reps:
            row, values = [label], []
            for s in solvers:
                try:
                    fn = compile(nlp, s)
                    t, sol = median_time(lambda: run(fn, nlp, inst, s), 5 * repeat)
                    values.append(sol.f if sol.ok else None)
                    row.append(f"{ms(t):.3g} ({sol.status}, {sol.iterations} it)")
                except Exception as exc:  # a plugin that will not build is a cell saying so
                    values.append(None)
                    row.append(f"error: {type(exc).__name__}")
            ok = [v for v in values if v is not None]
            row.append(f"{max(ok) - min(ok):.1e}" if len(ok) > 1 else None)
            rows.append(row)
    return markdown(["structure", *[f"{s} [ms]" for s in solvers], "objective spread"], rows)


# --- 5. search time as the polygon grows ---------------------------------------------------------
def polygons(n: int, family: str, seed: int = 0) -> np.ndarray:
    if family == "regular":
        a = 0.1 + 2 * np.pi * np.arange(n) / n
        return np.c_[np.cos(a), np.sin(a)]
    rng = np.random.default_rng(seed + n)
    while True:  # random convex n-gon: sorted angles on a jittered ellipse
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        if np.diff(np.r_[ang, ang[0] + 2 * np.pi]).max() < 0.9 * np.pi and np.diff(ang).min() > 0.5 / n:
            break
    return np.c_[rng.uniform(0.7, 1.3) * np.cos(ang), rng.uniform(0.7, 1.3) * np.sin(ang)]


def timed_search(fn: Callable[[], object], repeat: int, single: float = 5.0) -> tuple[float, object]:
    """Median of ``repeat`` runs, but one run only when the first already takes ``single`` s or more."""
    times = []
    for _ in range(max(1, repeat)):
        t, out = median_time(fn, 1)
        times.append(t)
        if times[0] >= single:
            break
    return statistics.median(times), out


def growth(kinds: Sequence[str], sizes: Sequence[int], repeat: int, budget: float) -> str:
    """Median search time per n; a kind stops growing once one search takes longer than ``budget`` s."""
    from optigrip.backends import solver_output

    rows = []
    search_keys = searches()
    for kind in [k for k in search_keys if k in kinds]:
        for family in ("regular", "random"):
            row, over = [kind, family], False
            for n in sizes:
                if over:
                    row.append("skipped")
                    continue
                data = {"problem": kind, "object": {"vertices": polygons(n, family).tolist()}, **search_keys[kind]}
                problem = optigrip.from_dict(data, f"growth-{kind}-{family}-{n}.yaml")
                try:
                    with solver_output():
                        t, r = timed_search(lambda: optigrip.solve(problem, top=1), repeat)
                except Exception as exc:  # one kind failing must not hide the others
                    row.append(f"error: {type(exc).__name__}")
                    over = True
                    continue
                verdict = "" if r.ok else f", {r.status}{'' if r.check.agrees else ', check disagrees'}"
                cands = f"{r.search.candidates} cand., " if r.search is not None else ""
                row.append(f"{t:.3g} s ({cands}{r.solver.solves} NLPs{verdict})")
                over = t > budget
            rows.append(row)
    return markdown(["search", "polygon", *[f"n={n}" for n in sizes]], rows)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="few repeats, n = 4, 8, 12 only")
    parser.add_argument("--solvers", default="ipopt,sqpmethod,slsqp", help="plugins for section 4")
    parser.add_argument("--out", help="also write the Markdown to this file")
    args = parser.parse_args(argv)
    available_solvers = optigrip.available_solvers

    kinds = kinds_available()
    repeat = 1 if args.quick else 5
    sizes = (4, 8, 12) if args.quick else (4, 8, 12, 16, 20, 24)
    budget = 2.0 if args.quick else 60.0
    solvers = [s for s in args.solvers.split(",") if s in available_solvers()]
    t0 = time.perf_counter()
    reps = representatives(kinds)
    sections = [
        ("Family benchmarks (benchmarks/bench_*.py)", lambda: family_rows(args.quick)),
        ("NLP vs analytic/certified reference, bundled problems (medians)", lambda: bundled(repeat, kinds)),
        ("Compile once vs rebuild per solve (ipopt, medians)", lambda: compile_vs_rebuild(reps, repeat)),
        ("CasADi plugins vs SciPy SLSQP on the same formulation (median solve time)",
         lambda: solvers_vs_slsqp(reps, solvers, repeat)),
        (f"Search time as the polygon grows (median of {min(repeat, 3)}, one run when a search takes > 5 s; "
         f"a kind stops after a search > {budget:g} s)",
         lambda: growth(kinds, sizes, min(repeat, 3), budget)),
    ]
    text = [f"# optigrip benchmarks{' (--quick)' if args.quick else ''}", "",
            f"kinds: {', '.join(kinds) or 'none'}; python {sys.version.split()[0]}", ""]
    print("\n".join(text), flush=True)
    for title, make in sections:
        try:
            body = make()
        except Exception as exc:  # one broken section must not hide the others
            body = f"section failed: {type(exc).__name__}: {exc}"
        text += [f"## {title}", "", body, ""]
        print("\n".join(text[-4:]), flush=True)
    text.append(f"total benchmark time: {time.perf_counter() - t0:.1f} s")
    print(text[-1])
    if args.out:
        Path(args.out).write_text("\n".join(text) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
