"""General form closure growth: the certified best-first search over edge quadruples, every candidate
decided by the bisection certificate over all hull vertices at once (docs/theory.md §9).

``python benchmarks/bench_form_closure.py [--quick] [--sizes 8,12,...] [--budget 120]`` prints a Markdown
table; ``rows()`` returns it as a list of dicts.  Per polygon (regular, random round, elongated 3:1,
concave star) and size: load points (hull vertices), candidate quadruples, without strict closure, pruned
by the box bound, decided by one SOCP at the K-th value, fully bisected, the optimum, whether the check
agrees, and the wall time of the whole solve (check included).  A size is skipped when the previous size
of the same shape, scaled by the growth of the candidate count, predicts more than ``budget`` seconds.
Times are wall-clock on a shared machine: noisy, compare the ratios within one run.
"""
from __future__ import annotations

import argparse
import sys
import time
from math import comb
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import optigrip  # noqa: E402
from benchmarks.bench_semiclosure import elongated, random_round, regular  # noqa: E402

SIZES = (8, 12, 16, 20, 24)
COLUMNS = ("shape", "n", "load points", "candidates", "no closure", "pruned", "proved by SOCP", "bisected",
           "F", "agrees", "seconds")


def concave_star(n: int) -> np.ndarray:
    """An n-gon (n even) with alternate radii 1 and 0.75: n/2 reflex vertices, hull = the outer ones."""
    a = 0.1 + 2 * np.pi * np.arange(n) / n
    r = np.where(np.arange(n) % 2 == 0, 1.0, 0.75)
    return np.c_[r * np.cos(a), r * np.sin(a)]


SHAPES = {"regular": regular, "random": random_round, "elongated-3:1": elongated, "concave-star": concave_star}


def _candidates(n: int) -> int:
    """4-multisets of n edges with at least three distinct edges."""
    return comb(n, 4) + n * comb(n - 1, 2)


def rows(sizes=SIZES, shapes=tuple(SHAPES), budget: float = 120.0, quick: bool = False,
         echo: bool = False) -> list[dict]:
    """The table's rows (``quick``: n = 8, 12; ``echo``: print each row as it is measured)."""
    sizes = (8, 12) if quick else sizes
    out = []
    for shape in shapes:
        last = None
        for n in sizes:
            if last is not None and last[1] * _candidates(n) / _candidates(last[0]) > budget:
                row = {"shape": shape, "n": n, "seconds": "skipped (predicted over budget)"}
                out.append(row)
                if echo:
                    print(_line(row), flush=True)
                continue
            v = SHAPES[shape](n)
            p = optigrip.from_dict({"problem": "form-closure", "object": {"vertices": v.tolist()}}, "bench.yaml")
            t0 = time.perf_counter()
            r = optigrip.solve(p, top=1)
            dt = time.perf_counter() - t0
            s = r.check.details.get("search", {})
            row = {"shape": shape, "n": n, "load points": r.check.details.get("load_points"),
                   "candidates": s.get("candidates"), "no closure": s.get("no_closure"),
                   "pruned": s.get("pruned_by_bound"), "proved by SOCP": s.get("proved_by_socp"),
                   "bisected": None if not s else s["decided_by_certificate"] - s["proved_by_socp"],
                   "F": r.objective.value, "agrees": r.check.agrees, "seconds": round(dt, 2)}
            last = (n, dt)
            out.append(row)
            if echo:
                print(_line(row), flush=True)
    return out


def _cell(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return "—" if v is None else str(v)


def _line(row: dict) -> str:
    return "| " + " | ".join(_cell(row.get(c)) for c in COLUMNS) + " |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)))
    ap.add_argument("--shapes", default=",".join(SHAPES))
    ap.add_argument("--budget", type=float, default=120.0, help="skip a size predicted above this (s)")
    ap.add_argument("--quick", action="store_true", help="n = 8, 12 only")
    a = ap.parse_args()
    sizes = (8, 12) if a.quick else tuple(int(x) for x in a.sizes.split(","))
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    rows(sizes, tuple(a.shapes.split(",")), a.budget, echo=True)


if __name__ == "__main__":
    main()
