"""Issue 24 §2: output a person reads — piped tables at full width (or ``--width``), one plain check
line, the torque weight printed whole."""
from __future__ import annotations

import io
from dataclasses import replace

from rich.cells import cell_len
from rich.console import Console

from optigrip.models.result import Check, Finger, Objective, Result, SolverInfo, Units
from optigrip.models.wrench import TorqueWeight

METHOD = "antiparallel-closed-form+boundary-enumeration"
SHOWN = "antiparallel-closed-form+ boundary-enumeration"  # the table may break a method after its "+"


def _ranked_result() -> Result:
    from optigrip.formulations.prehension.extras import PrehensionExtras, RankedGrip

    rows = tuple(RankedGrip(rank=i + 1, contacts="edge 0 + edge 5 + vertex 3", total_force=2.6133333,
                            max_force=1.3066667, check=METHOD, check_value=2.6133333, agrees=True,
                            clearance=0.25) for i in range(3))
    fingers = (Finger(0, None, 0.5, (1.0, 0.0), (0.0, 1.0), 0.25, 1.5),)
    check = Check(METHOD, 2.6133333, True, {"tau_opt_unclipped": 753691.0, "candidates": [1, 2, 3]})
    return Result("a-long-problem-name-for-a-bracket", "prehension", "optimal",
                  Objective("total_force", "min", 2.6133334), fingers, check,
                  SolverInfo("ipopt", "Solve_Succeeded", 14, 0.002), PrehensionExtras(1.0, ranking=rows))


def _print(console_, r: Result, verbose: bool = False) -> str:
    from optigrip.reporting.text import print_detail

    print_detail(console_, r, verbose=verbose)
    return console_.file.getvalue()


def _ranking_lines(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if "vertex" in ln]


def test_piped_console_keeps_each_ranking_row_on_one_line():
    from optigrip.cli import console

    out = console()  # under pytest stdout is captured: no terminal, as when piped
    assert not out.is_terminal
    out.file = io.StringIO()
    text = _print(out, _ranked_result())
    rows = _ranking_lines(text)
    assert len(rows) == 3 and all(SHOWN in ln and "edge 0 + edge 5 + vertex 3" in ln for ln in rows)
    # at 80 columns the same table folds its text columns (what piped output used to get)
    narrow = _print(Console(width=80, file=io.StringIO(), color_system=None), _ranked_result())
    assert not any(SHOWN in ln for ln in narrow.splitlines())


def test_width_option_lays_tables_out_for_that_page():
    from optigrip.cli import console

    out = console(width=60)
    out.file = io.StringIO()
    text = _print(out, _ranked_result())
    assert max(cell_len(ln) for ln in text.splitlines() if ln.strip()) <= 60


def test_width_is_a_cli_option_before_and_after_the_command():
    from optigrip.parser import build_parser

    assert build_parser().parse_args(["--width", "120", "solve", "x.yaml"]).width == 120
    assert build_parser().parse_args(["solve", "x.yaml", "--width", "50"]).width == 50
    assert build_parser().parse_args(["solve", "x.yaml"]).width is None


def test_default_check_line_is_one_verdict_details_only_with_verbose():
    r = _ranked_result()
    quiet = _print(Console(width=200, file=io.StringIO(), color_system=None), r)
    lines = [ln for ln in quiet.splitlines() if ln.startswith("check:")]
    assert len(lines) == 1
    assert METHOD in lines[0] and "agrees" in lines[0] and "gap 1e-07" in lines[0]
    assert "tau_opt_unclipped" not in quiet and "candidates" not in quiet
    loud = _print(Console(width=200, file=io.StringIO(), color_system=None), r, verbose=True)
    assert "tau_opt_unclipped=753691" in loud
    bad = _print(Console(width=200, file=io.StringIO(), color_system=None),
                 replace(r, check=replace(r.check, agrees=False)))
    assert "DISAGREES" in [ln for ln in bad.splitlines() if ln.startswith("check:")][0]


def test_torque_weight_prints_value_mode_and_units_never_none():
    from optigrip.formulations.friction.extras import FrictionExtras
    from optigrip.reporting.text import torque_weight_line

    lam = TorqueWeight(0.5, "auto", "1/length (length: the unit of object.vertices)", 2.0)
    r = replace(_ranked_result(), problem="friction-grasp", extras=FrictionExtras(0.3, lam, "l1", 3, None))
    line = torque_weight_line(r)
    assert line.startswith("torque weight λ = 0.5 (auto; 1/length") and "None" not in line
    assert r.extras.to_json()["torque_weight"] == 0.5 and r.extras.to_json()["torque_weight_mode"] == "auto"


def test_units_go_to_the_finger_table_headers():
    from optigrip.reporting.text import finger_table

    r = replace(_ranked_result(), units=Units("mm", "N"))
    text = Console(width=200, file=io.StringIO(), color_system=None)
    text.print(finger_table(r))
    header = text.file.getvalue()
    assert "point [mm]" in header and "torque [N·mm]" in header and "force [N]" in header


def test_a_solve_that_raises_still_has_its_wall_seconds(monkeypatch):
    import optigrip.pipeline
    from optigrip.batch import Job, run_job
    from tests.conftest import PROBLEMS_DIR

    def boom(problem, settings=None):
        raise RuntimeError("plugin exploded")

    monkeypatch.setattr(optigrip.pipeline, "solve_problem", boom)
    out = run_job(Job(str(PROBLEMS_DIR / "prehension-triangle.yaml")))
    assert out.result.status == "failed" and "plugin exploded" in out.result.error
    assert out.result.seconds is not None and out.result.seconds > 0 and out.result.to_dict()["seconds"] > 0
