"""The closure sign test's closed form for at most one free fraction (fixed fingers plus a fourth one
on its edge) against the HiGHS LP it replaces there, on random fingers."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.models import closure
from optigrip.models.closure import FingerLine, signed_dets_affine


def _lines(rng, free: int):
    out = []
    for k in range(4):
        a = rng.uniform(0, 2 * np.pi)
        lo = rng.uniform(0, 1)
        hi = min(1.0, lo + rng.uniform(0.05, 1)) if k < free else lo
        out.append(FingerLine(np.array([np.cos(a), np.sin(a)]), rng.uniform(-1, 1), rng.uniform(-1, 1), lo, hi))
    return out


@pytest.mark.parametrize("free", [0, 1])
def test_closed_form_margin_equals_the_lp(free):
    rng = np.random.default_rng(11 + free)
    for _ in range(200):
        lines = _lines(rng, free)
        A, b = signed_dets_affine(lines, 0.7)
        lo, hi = np.array([ln.lo for ln in lines]), np.array([ln.hi for ln in lines])
        for s in (1, -1):
            ok_lp, at_lp, d_lp = closure._margin_lp(A, b, lo, hi, s)
            ok_cf, at_cf, d_cf = closure._margin_1d(A, b, lo, hi, s)
            assert ok_lp and ok_cf
            assert d_cf == pytest.approx(d_lp, abs=1e-9 * (1 + abs(d_lp)))
            assert np.all(at_cf >= lo - 1e-12) and np.all(at_cf <= hi + 1e-12)
            assert min(1.0, float((s * (A @ at_cf + b)).min())) == pytest.approx(d_cf, abs=1e-12)
