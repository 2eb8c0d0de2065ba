"""The one definition of agreement: relative to the reference plus the problem's own scale, named
tolerances, None and non-finite handled; invariant under rescaling the problem."""
from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from optigrip.formulations import agreement as ag


def test_band_is_relative_to_the_reference_and_the_scale():
    assert ag.agree(1.0 + 0.9e-5, 1.0) and not ag.agree(1.0 + 1.1e-5, 1.0)
    assert ag.agree(0.9e-5, 0.0, scale=1.0) and not ag.agree(0.9e-5, 0.0)  # near 0 only the scale helps
    assert ag.agree(None, None) and not ag.agree(None, 1.0) and not ag.agree(1.0, None)
    assert not ag.agree(math.nan, math.nan) and not ag.agree(math.inf, math.inf)


def test_above_below_within():
    assert ag.above(1.0 + 2e-5, 1.0) and not ag.above(1.0 + 0.5e-5, 1.0)
    assert ag.below(1.0 - 2e-5, 1.0) and not ag.below(1.0 - 0.5e-5, 1.0)
    assert ag.within(0.5, 0.5 + 0.4e-5, 0.6) and not ag.within(0.5, 0.5 + 1e-4, 0.6)
    assert ag.within(0.6 + 0.5e-5, 0.5, 0.6) and not ag.within(0.61, 0.5, 0.6)


def test_friction_tolerances_are_the_issue_12_gap():
    assert ag.BRACKET_RTOL == 1e-6
    # the bisection bracket end may differ by 1e-9 of ε's unit scale plus the relative gap
    assert not ag.above(0.5 + 0.5e-6 + 0.9e-9, 0.5, ag.BRACKET_RTOL, ag.BISECTION_SCALE)
    assert ag.above(0.5 + 0.5e-6 + 2e-9, 0.5, ag.BRACKET_RTOL, ag.BISECTION_SCALE)


@given(st.floats(0.1, 10), st.floats(-3, 3), st.floats(1e-3, 1e3), st.floats(0, 2))
def test_a_verdict_does_not_depend_on_the_unit(ref, rel, unit, scale):
    value = ref * (1 + rel * 1e-5)
    same = ag.agree(value, ref, ag.RTOL, scale)
    scaled = ag.agree(value * unit, ref * unit, ag.RTOL, scale * unit)
    if abs(abs(value - ref) - ag.band(ref, ag.RTOL, scale)) > 1e-12 * ref:  # not on the boundary itself
        assert same == scaled


@pytest.mark.parametrize("module", ["force_closure", "semiclosure", "friction", "prehension.search"])
def test_no_family_keeps_a_private_agreement(module):
    import importlib

    mod = importlib.import_module(f"optigrip.formulations.{module}")
    for name in ("AGREE_TOL", "_close"):
        assert not hasattr(mod, name), f"{module}.{name}"
