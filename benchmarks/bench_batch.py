"""Batch benchmark (issue 11): a catalog of generated parts solved on the local process pool and on Dask
(a LocalCluster of the same number of worker processes), same answers, times and ratio.

``python benchmarks/bench_batch.py [--parts 200] [--workers 2]`` prints the table; :func:`rows` returns
it for the suite runner.  Times on a shared machine are noisy: both executors run in one go, side by side.
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import optigrip  # noqa: E402

KINDS = ({"problem": "prehension", "friction": 0.5}, {"problem": "semiclosure"})


def write_catalog(folder: Path, parts: int, seed: int = 11) -> list[str]:
    """``parts`` random triangles (half prehension, half semiclosure; every third as a closed WKT ring)."""
    rng = np.random.default_rng(seed)
    paths = []
    for i in range(parts):
        ang = np.sort(rng.uniform(0, 2 * math.pi, 3))
        while np.diff(np.r_[ang, ang[0] + 2 * math.pi]).max() >= 0.8 * math.pi:
            ang = np.sort(rng.uniform(0, 2 * math.pi, 3))
        r = rng.uniform(20, 120)  # mm-sized parts
        v = np.c_[r * np.cos(ang), r * np.sin(ang)]
        kind = KINDS[i % 2]
        extra = "".join(f"{k}: {val}\n" for k, val in kind.items())
        if i % 3 == 0:
            ring = ", ".join(f"{x:.6f} {y:.6f}" for x, y in [*v, v[0]])
            obj = f"object:\n  wkt: 'POLYGON (({ring}))'\n  units: mm\n"
        else:
            obj = f"object:\n  vertices: {np.round(v, 6).tolist()}\n  units: mm\n"
        path = folder / f"part-{i:04d}.yaml"
        path.write_text(f"name: part-{i:04d}\n{extra}{obj}", encoding="utf-8")
        paths.append(str(path))
    return paths


def _values(run) -> dict[str, float | None]:
    return {o.path: (o.result.objective.value if o.result is not None else None) for o in run.outcomes}


def rows(parts: int = 200, workers: int = 2) -> list[dict]:
    """One row per executor: parts, seconds, parts per second, failures, agreement with the local pool."""
    with tempfile.TemporaryDirectory() as tmp:
        paths = write_catalog(Path(tmp), parts)
        out = []
        ref = None
        for executor in ("local", "dask"):
            t0 = time.perf_counter()
            run = optigrip.run_batch(paths, executor=executor, workers=workers, out=Path(tmp) / f"{executor}.jsonl")
            seconds = time.perf_counter() - t0
            vals = _values(run)
            ref = ref or vals
            worst = max((abs(vals[p] - ref[p]) / max(1.0, abs(ref[p])) for p in paths
                         if vals.get(p) is not None and ref.get(p) is not None), default=0.0)
            same = all((vals.get(p) is None) == (ref.get(p) is None) for p in paths)
            bad = sum(o.result is None or o.result.status == "failed" or not o.result.check.agrees
                      for o in run.outcomes)
            out.append({"executor": executor, "parts": parts, "workers": workers, "seconds": seconds,
                        "parts_per_s": parts / seconds, "failed_or_disagreeing": bad,
                        "max_rel_diff_vs_local": worst, "same_statuses": same})
        for r in out:
            r["time_ratio_vs_local"] = r["seconds"] / out[0]["seconds"]
        return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--parts", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    table = rows(args.parts, args.workers)
    keys = list(table[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in table:
        print("| " + " | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in r.values()) + " |")


if __name__ == "__main__":
    main()
