"""The benchmark suite's sections render real measurements (no timing assertions: the machine is shared)."""
from __future__ import annotations

import sys

import pytest

from tests.conftest import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import run as bench  # noqa: E402


def _cells(md: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")] for line in md.splitlines()[2:]]


def test_markdown_table_shape():
    md = bench.markdown(["a", "b"], [[1.23456, None], ["x|y", 3]])
    assert md.splitlines() == ["| a | b |", "|---|---|", "| 1.235 | — |", "| x\\|y | 3 |"]


def test_kinds_have_the_family_contract():
    for kind in bench.kinds_available():
        from optigrip.pipeline import family_module
        mod = family_module(kind)
        assert callable(mod.solve) and callable(mod.nlps)


def test_structure_sections_agree_across_solvers():
    reps = bench.representatives(bench.kinds_available())
    assert reps
    rows = _cells(bench.solvers_vs_slsqp(reps[:1], ["ipopt", "slsqp"], 1))
    assert len(rows) == 1 and "optimal" in rows[0][1] and "optimal" in rows[0][2]
    assert float(rows[0][3]) < 1e-5  # ipopt and SLSQP reach the same objective on the same NLP
    rows = _cells(bench.compile_vs_rebuild(reps[:1], 1))
    assert rows[0][1] == reps[0][1].key and float(rows[0][4]) > 0


@pytest.mark.parametrize("family", ["regular", "random"])
def test_growth_row_per_search_kind(family):
    kinds = [k for k in bench.searches() if k in bench.kinds_available()]
    md = bench.growth(kinds, (4,), 1, budget=30.0)
    rows = [r for r in _cells(md) if r[1] == family]
    assert [r[0] for r in rows] == kinds
    for r in rows:
        assert "NLPs" in r[2] and "error" not in r[2]


def test_random_polygons_are_convex_and_sized():
    import numpy as np
    from shapely.geometry import Polygon

    for n in (4, 12, 24):
        v = bench.polygons(n, "random")
        assert v.shape == (n, 2)
        poly = Polygon(v)
        assert poly.is_valid and abs(poly.convex_hull.area - poly.area) < 1e-9 * max(1.0, poly.area)
        assert np.all(np.linalg.norm(np.diff(np.r_[v, v[:1]], axis=0), axis=1) > 1e-3)
