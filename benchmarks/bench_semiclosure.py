"""Semiclosure search growth: the certified pruned search against the exhaustive one, side by side.

``python benchmarks/bench_semiclosure.py [--quick] [--sizes 8,12,...] [--budget 60]`` prints a Markdown
table; ``rows()`` returns it as a list of dicts.  Per polygon (regular, random round, elongated 3:1) and
objective: candidates, pruned by bound (F0 / box / cells / stop rule), by the sign test (no strict
closure in the torque box) and by SOCP, NLPs solved, the pruned search's time (whole ``solve_problem``,
check included, and the search alone) and the exhaustive search's time in the same run where it is
predicted to finish within the budget (from its measured time per quadruple on a smaller polygon), with
the two optima and their relative difference.
Times are wall-clock on a shared machine: noisy, compare the ratios within one run.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import optigrip  # noqa: E402

SIZES = (8, 12, 16, 20, 24, 32, 48)


def regular(n: int) -> np.ndarray:
    a = 0.1 + 2 * np.pi * np.arange(n) / n
    return np.c_[np.cos(a), np.sin(a)]


def random_round(n: int, seed: int | None = None) -> np.ndarray:
    """A random convex n-gon: jittered angles and radii."""
    rng = np.random.default_rng(n if seed is None else seed)
    a = 2 * np.pi * (np.arange(n) + rng.uniform(-0.35, 0.35, n)) / n + rng.uniform(0, 2 * np.pi)
    r = 1 + 0.1 * rng.uniform(-1, 1, n)
    return np.c_[r * np.cos(a), r * np.sin(a)]


def elongated(n: int) -> np.ndarray:
    """A random round n-gon stretched 3:1 (G projects onto few edges: the hard case for F0)."""
    return random_round(n, 1000 + n) * [3.0, 1.0]


SHAPES = {"regular": regular, "random": random_round, "elongated-3:1": elongated}


def _problem(vertices, objective: str):
    return optigrip.from_dict({"problem": "semiclosure", "objective": objective,
                               "object": {"vertices": [list(map(float, v)) for v in vertices]}}, "bench.yaml")


def _timed(problem, exhaustive: bool):
    t0 = time.perf_counter()
    r = optigrip.solve(problem, top=1, exhaustive=exhaustive)
    return time.perf_counter() - t0, r


def rows(sizes=SIZES, objectives=("total", "max"), budget: float = 60.0, quick: bool = False,
         echo: bool = False) -> list[dict]:
    """The table's rows (``quick``: n = 8, 12, 20; ``echo``: print each row as it is measured)."""
    sizes = (8, 12, 20) if quick else sizes
    _timed(_problem(regular(6), "total"), False)  # compile the NLPs and the SOCPs once
    _timed(_problem(regular(6), "max"), False)
    out = []
    per_quad: dict[str, float] = {}
    for objective in objectives:
        for shape, make in SHAPES.items():
            for n in sizes:
                prob = _problem(make(n), objective)
                t_new, r = _timed(prob, False)
                s, sd = r.search, r.check.details.get("search", {})
                stages = {k: v["pruned"] for k, v in sd.get("pruned_by_stage", {}).items()}
                row = {"objective": objective, "shape": shape, "n": n, "candidates": s.candidates,
                       "pruned_F0": stages.get("F0", 0),
                       "pruned_box_cells": sum(v for k, v in stages.items() if k not in ("F0", "no-closure")),
                       "pruned_sign_test": stages.get("no-closure", 0),
                       "pruned_socp": sd.get("pruned_by_socp", 0), "nlps": s.solved,
                       "value": r.objective.value, "agrees": r.check.agrees, "seconds": t_new,
                       "search_seconds": s.seconds, "exhaustive_seconds": None, "exhaustive_value": None,
                       "speedup": None, "rel_diff": None}
                predicted = per_quad.get(objective, 0.0) * s.candidates
                if budget > 0 and predicted <= budget:
                    t_old, old = _timed(prob, True)
                    per_quad[objective] = max(per_quad.get(objective, 0.0), t_old / max(old.search.candidates, 1))
                    row.update({"exhaustive_seconds": t_old, "exhaustive_value": old.objective.value,
                                "speedup": t_old / t_new,
                                "rel_diff": abs(old.objective.value - r.objective.value) / old.objective.value})
                out.append(row)
                if echo:
                    print(_line(row), flush=True)
    return out


COLUMNS = ("objective", "shape", "n", "candidates", "pruned_F0", "pruned_box_cells", "pruned_sign_test",
           "pruned_socp", "nlps", "value", "agrees", "seconds", "search_seconds", "exhaustive_seconds", "speedup",
           "rel_diff")


def _cell(v) -> str:
    if v is None:
        return "—"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _line(row: dict) -> str:
    return "| " + " | ".join(_cell(row[k]) for k in COLUMNS) + " |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)))
    ap.add_argument("--objectives", default="total,max")
    ap.add_argument("--budget", type=float, default=60.0, help="skip an exhaustive run predicted above this (s)")
    ap.add_argument("--quick", action="store_true", help="n = 8, 12, 20 only")
    args = ap.parse_args()
    sizes = (8, 12, 20) if args.quick else tuple(int(x) for x in args.sizes.split(","))
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    rows(sizes, tuple(args.objectives.split(",")), args.budget, echo=True)


if __name__ == "__main__":
    main()
