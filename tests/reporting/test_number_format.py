"""Tables print 0 where a value is -0 or round-off below the table's precision (issue 24 §7)."""
from __future__ import annotations

import dataclasses
import re

import pytest
from rich.console import Console

from optigrip.models.result import Finger
from optigrip.reporting.report import cells
from optigrip.reporting.text import finger_table, number
from tests.conftest import solve_file

ROUND_OFF = re.compile(r"e-1\d|(?<![\w.])-0(?![\w.])")


@pytest.mark.parametrize(("value", "digits", "scale", "shown"), [
    (-0.0, 6, None, "0"),
    (-2.4553e-15, 5, 1.0, "0"),           # round-off beside values of order 1
    (-2.4553e-15, 5, 1e-14, "-2.4553e-15"),  # a quantity of that size is shown
    (1.29953e-06, 6, 1.0, "1.29953e-06"),  # above the column's precision: kept
    (3e-4, 5, 2.0, "0.0003"),
    ([1, 2.32261e-08, 0.997056], 6, 1.0, "[1, 0, 0.997056]"),
])
def test_number_rounds_off_below_the_scale_only(value, digits, scale, shown):
    assert number(value, digits, scale) == shown


def _table(result, fingers) -> str:
    console = Console(record=True, width=200)
    console.print(finger_table(dataclasses.replace(result, fingers=fingers)))
    return console.export_text()


@pytest.fixture(scope="module")
def result():
    return solve_file("fourth-finger-case3.yaml")[1]


def _through_g(offset: float) -> list[Finger]:
    """Two jaws pushing through G on a 4 × 1 plate: torques are round-off (as the contact-regions demo
    prints them), the x part of the vertical directions too."""
    return [Finger(0, None, 0.5, (2.0 + offset, offset), (-1e-17, 1.0), 1.7764e-15, 0.5),
            Finger(2, None, 0.5, (2.0 + offset, 1.0 + offset), (1e-17, -1.0), -1.7764e-15, 0.5)]


def test_finger_table_prints_round_off_torques_and_directions_as_0(result):
    text = _table(result, _through_g(0.0))
    assert not ROUND_OFF.search(text), text
    assert "(0, 1)" in text and "(0, -1)" in text


def test_finger_table_keeps_small_real_torques_and_is_frame_free(result):
    small = [dataclasses.replace(f, torque=t) for f, t in zip(_through_g(0.0), (3e-4, -3e-4))]
    assert "0.0003" in _table(result, small) and "-0.0003" in _table(result, small)
    far = _table(result, _through_g(1000.0))  # the same grip far from the origin: torques still round-off
    assert not re.search(r"e-1\d", far)


def test_compare_cells_never_print_minus_0():
    from optigrip.reporting.comparison import Row

    fields = {f.name: None for f in dataclasses.fields(Row)}
    row = Row(**{**fields, "solver": "ipopt", "status": "ok", "objective": -0.0, "note": "", "success": True})
    assert cells(row)[2] == "0"
    row = dataclasses.replace(row, objective=-2.4553e-15)
    assert cells(row, scale=1.5)[2] == "0" and cells(row)[2] == "-2.4553e-15"
