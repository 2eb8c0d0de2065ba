"""Semiclosure timings: NLP per quadruple (after compiling), certificate per quadruple, full octagon search.

``python benchmarks/bench_semiclosure.py`` prints the table; ``rows()`` returns it as a list of dicts.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from optigrip.formulations import Settings, solve_problem  # noqa: E402
from optigrip.formulations.semiclosure import certificate  # noqa: E402
from optigrip.formulations.semiclosure.search import quadruple, solve_quadruple  # noqa: E402
from optigrip.models.closure import directions_can_close, multisets  # noqa: E402
from optigrip.models.polygon import Polygon  # noqa: E402
from optigrip.models.spec import parse_problem  # noqa: E402

OCTAGON = [[np.cos(a) * 2.0, np.sin(a) * 1.3] for a in 2 * np.pi * np.arange(8) / 8 + 0.1]


def rows(objectives=("total", "max")) -> list[dict]:
    poly = Polygon.from_vertices(OCTAGON)
    quads = [quadruple(poly, poly.centroid, es) for es in multisets(8, 4, 3)]
    quads = [q for q in quads if directions_can_close(q.directions)][:60]
    out = []
    for objective in objectives:
        solve_quadruple(quads[0], objective, "ipopt", {})  # compile
        nlp_ms, quad_ms, cert_ms = [], [], []
        for q in quads:
            t0 = time.perf_counter()
            o = solve_quadruple(q, objective, "ipopt", {})
            quad_ms.append(1e3 * (time.perf_counter() - t0))
            nlp_ms.append(1e3 * sum(sol.seconds for sol in o.solutions))
            lo, hi = q.torque_box
            t0 = time.perf_counter()
            for s, test in zip((1, -1), o.tests):
                if test.feasible:
                    certificate.certify(q.directions, lo, hi, s, objective)
            cert_ms.append(1e3 * (time.perf_counter() - t0))
        prob = parse_problem({"problem": "semiclosure", "objective": objective, "object": {"vertices": OCTAGON}},
                             "octagon.yaml")
        t0 = time.perf_counter()
        r = solve_problem(prob, Settings(progress=False))
        search_s = time.perf_counter() - t0
        out.append({"benchmark": "semiclosure", "objective": objective, "quadruples": len(quads),
                    "nlp_median_ms": float(np.median(nlp_ms)), "nlp_target_ms": 5.0,
                    "quadruple_with_sign_tests_median_ms": float(np.median(quad_ms)),
                    "certificate_median_ms": float(np.median(cert_ms)),
                    "octagon_search_s": search_s, "octagon_target_s": 5.0,
                    "octagon_value": r.objective.value, "octagon_check_agrees": r.check.agrees})
    return out


def main() -> None:
    table = rows()
    keys = list(table[0])
    print(" | ".join(keys))
    for row in table:
        print(" | ".join(f"{row[k]:.4g}" if isinstance(row[k], float) else str(row[k]) for k in keys))


if __name__ == "__main__":
    main()
