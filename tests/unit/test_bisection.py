"""The shared bisection against problems whose optimum is known in closed form."""
import math

import numpy as np
import pytest

from optigrip.formulations.bisection import Probe, bisect


def test_max_sense_brackets_a_known_optimum():
    opt = math.sqrt(2) / 3  # max of a concave function, known exactly
    b = bisect(lambda t: Probe(t <= opt, witness=t), 0.0, 1.0, sense="max", rtol=1e-12)
    assert b.status == "converged" and b.lower <= opt <= b.upper and b.gap <= 1e-12
    assert b.witness <= opt


def test_min_sense_with_unbounded_start_and_achieved_values():
    opt = 7.25
    # a probe that attains levels >= opt and reports a value it achieved (between opt and t)
    b = bisect(lambda t: Probe(t >= opt, value=0.5 * (opt + t) if t >= opt else None), 1.0, np.inf, sense="min",
               rtol=1e-10)
    assert b.status == "converged" and b.lower <= opt <= b.upper and b.gap <= 1e-10 * opt


def test_nothing_attained_is_reported_empty():
    b = bisect(lambda t: Probe(False), 0.0, 1.0, sense="max", rtol=1e-6, max_steps=40)
    assert b.status == "empty" and b.witness is None


def test_bad_sense():
    with pytest.raises(ValueError):
        bisect(lambda t: Probe(True), 0.0, 1.0, sense="up")


def test_a_solver_that_gives_up_keeps_the_proven_bracket():
    opt, calls = 0.3, []

    def probe(t):
        calls.append(t)
        if len(calls) == 3:
            return Probe(False, stop=True)
        return Probe(t <= opt, witness=t)

    b = bisect(probe, 0.0, 1.0, sense="max", rtol=1e-12)
    assert b.status == "stalled" and b.steps == 3 and b.lower <= opt <= b.upper
