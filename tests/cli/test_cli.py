"""The CLI as a user runs it: `solve --json` (pure JSON on stdout), batches, `--workers`, `check`, errors.

These run ``python solve.py`` in a subprocess, so plugin output written at the C level would show up
in the captured stdout and break the JSON parse.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import PROBLEMS_DIR, ROOT, run_cli

SOLVE = [sys.executable, str(ROOT / "solve.py")]
# raw-form fourth-finger problems: paper 001's two examples, the quickest bundled problems
CASE1 = PROBLEMS_DIR / "fourth-finger-case1.yaml"
CASE3 = PROBLEMS_DIR / "fourth-finger-case3.yaml"
PAPER = {"fourth-finger-case1": 0.0383, "fourth-finger-case3": 0.1674}  # paper 001, Section IV


def same(a, b, path="") -> list[str]:
    """Differences between two results' JSON, ignoring timings; numbers equal to 1e-6 (relative).

    The tolerance absorbs certificate bisections that stop a few ulps apart in another process.
    """
    if isinstance(a, dict) and isinstance(b, dict):
        keys = {k for k in a.keys() | b.keys() if "seconds" not in k and "time" not in k}
        return [d for k in sorted(keys) for d in same(a.get(k), b.get(k), f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in same(x, y, f"{path}[{i}]")]
    if isinstance(a, float) and isinstance(b, float):
        return [] if a == pytest.approx(b, rel=1e-6, abs=1e-9) else [f"{path}: {a} != {b}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def test_json_stdout_is_one_array_with_one_object_per_file():
    proc = run_cli("solve", CASE1, CASE3, "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)  # nothing else on stdout
    assert [d["name"] for d in data] == ["fourth-finger-case1", "fourth-finger-case3"]
    for d in data:
        assert d["status"] == "optimal" and d["check"]["agrees"] is True
        assert d["objective"]["value"] == pytest.approx(PAPER[d["name"]], abs=1e-4)


def test_chatty_plugin_stays_off_json_stdout():
    """feasiblesqpmethod prints debug lines from C++ whatever its options; --json must stay parseable."""
    proc = run_cli("solve", CASE3, "--json", "--solver", "feasiblesqpmethod")
    data = json.loads(proc.stdout)
    assert len(data) == 1 and data[0]["solver"]["name"] == "feasiblesqpmethod"


def test_directory_and_workers_match_serial(tmp_path):
    """A directory with one quick problem of each kind, serially and over two worker processes (the whole
    bundled directory is solved by the `check` smoke test in test_bundled.py)."""
    for name in ("fourth-finger-case1.yaml", "fourth-finger-case3.yaml", "prehension-trapezoid.yaml",
                 "semiclosure-equilateral.yaml", "force-closure-l-plate.yaml"):
        (tmp_path / name).write_text((PROBLEMS_DIR / name).read_text())
    files = sorted(p.name for p in tmp_path.glob("*.yaml"))
    serial = run_cli("solve", tmp_path, "--json")
    parallel = run_cli("solve", tmp_path, "--json", "--workers", "2")
    assert serial.returncode == parallel.returncode == 0, parallel.stderr
    a, b = json.loads(serial.stdout), json.loads(parallel.stdout)
    assert [Path(x["file"]).name for x in a] == files
    assert [same(x, y) for x, y in zip(a, b)] == [[]] * len(a)


def test_input_error_exits_2_and_stays_in_json(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("problem: fourth-finger\nwrenches: [{angle: 0, torque: 0}]\nbogus: 1\n")
    proc = run_cli("solve", CASE1, bad, "--json")
    assert proc.returncode == 2
    data = json.loads(proc.stdout)
    assert [d["status"] for d in data] == ["optimal", "error"]
    assert "bad.yaml" in data[1]["error"]
    assert run_cli("solve", CASE1, "--plot", tmp_path / "x.gif").returncode == 2  # plot suffix checked first


def _with_expect(src: Path, dst: Path, value: float) -> Path:
    data = yaml.safe_load(src.read_text())
    data["expect"] = {"value": value, "tolerance": 1e-4}
    dst.write_text(yaml.safe_dump(data))
    return dst


def test_check_passes_right_and_fails_wrong_expect(tmp_path):
    good = tmp_path / "good"
    good.mkdir()
    _with_expect(CASE3, good / "case3.yaml", PAPER["fourth-finger-case3"])
    proc = run_cli("check", good)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "1 passed, 0 failed" in proc.stdout

    wrong = tmp_path / "wrong"
    wrong.mkdir()
    _with_expect(CASE3, wrong / "case3.yaml", PAPER["fourth-finger-case3"])
    _with_expect(CASE1, wrong / "case1-wrong.yaml", 0.05)  # paper 001: Q = 0.0383, so this must miss
    proc = run_cli("check", wrong)
    assert proc.returncode == 1
    assert "1 passed, 1 failed" in proc.stdout and "expect missed" in proc.stdout


def test_check_input_error_exits_2(tmp_path):
    (tmp_path / "broken.yaml").write_text("problem: nonsense\n")
    assert run_cli("check", tmp_path).returncode == 2


def test_demo_summary_on_a_small_demo_dir(tmp_path, monkeypatch, capsys):
    """`python solve.py` with no arguments: the summary over the demo directory (here two quick files)."""
    from optigrip import cli as solve

    for src in (CASE1, CASE3):
        (tmp_path / src.name).write_text(src.read_text())
    monkeypatch.setattr(solve, "demo_dir", lambda: tmp_path)
    assert solve.main([]) == 0
    out = capsys.readouterr().out
    assert "fourth-finger-case1" in out and "fourth-finger-case3" in out and "0.0383" in out


# --- CLI conventions (issue 11, item 4) ------------------------------------------------------------
NEG_ZERO = re.compile(r"(?<![\w.])-0(?:\.0*)?(?![\w.])")  # -0, -0.0 as a whole number, not -0.5 or 1e-05


def main(argv, capsys) -> tuple[int, str, str]:
    """The CLI in-process: (exit code, stdout, stderr)."""
    from optigrip import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_version_and_help(capsys):
    import optigrip
    from optigrip import cli

    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"optigrip {optigrip.__version__}"
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "Without a command, optigrip solves the bundled demo problems" in text
    for code in ("0 every problem solved", "1 a solver failure", "2 an input error", "141 stdout closed"):
        assert code in text


def test_verbose_sends_solver_log_to_stderr_and_quiet_prints_only_the_summary(capfd):
    from optigrip import cli

    assert cli.main(["solve", str(CASE3), "--json", "-v"]) == 0
    out, err = capfd.readouterr()
    assert json.loads(out)[0]["status"] == "optimal"  # stdout stays pure JSON
    assert "Ipopt" in err and "iter" in err  # Ipopt's banner and iteration table
    assert cli.main(["-v", "solve", str(CASE3), "--json"]) == 0  # before the command too
    assert "iter" in capfd.readouterr().err
    assert cli.main(["solve", str(CASE3), "--json"]) == 0
    assert "iter" not in capfd.readouterr().err  # silent by default
    assert cli.main(["solve", str(CASE3)]) == 0
    loud = capfd.readouterr().out
    assert cli.main(["solve", str(CASE3), "-q"]) == 0
    quiet = capfd.readouterr().out
    assert "fingers" in loud and "check:" in loud
    assert "fingers" not in quiet and "check:" not in quiet and "fourth-finger-case3" in quiet


def test_no_progress_turns_the_bar_off(monkeypatch, capsys, tmp_path):
    import sys as _sys

    from optigrip.reporting import progress

    seen = []
    real = progress.track

    def spy(items, total, description, enabled=None):
        seen.append(enabled)
        return real(items, total, description, enabled=False)

    monkeypatch.setattr(progress, "track", spy)
    monkeypatch.setattr(_sys.stderr, "isatty", lambda: True, raising=False)
    for src in (CASE1, CASE3):
        (tmp_path / src.name).write_text(src.read_text())
    assert main(["solve", tmp_path, "--json"], capsys)[0] == 0
    assert main(["solve", tmp_path, "--json", "--no-progress"], capsys)[0] == 0
    assert main(["--no-progress", "check", tmp_path], capsys)[0] == 0
    assert seen == [True, False, False]


class _ClosedPipe:
    """A stdout whose reader has gone: every write and flush raises BrokenPipeError."""

    encoding = "utf-8"

    def write(self, *_):
        raise BrokenPipeError(32, "Broken pipe")

    flush = write

    def isatty(self):
        return False

    def fileno(self):
        import io
        raise io.UnsupportedOperation("no descriptor in-process")


@pytest.mark.parametrize("flags", [["--json"], ["-q"], []])
def test_closed_pipe_ends_quietly_in_process(flags, monkeypatch, capsys):
    from optigrip import cli

    monkeypatch.setattr(sys, "stdout", _ClosedPipe())
    assert cli.main(["solve", str(CASE1), *flags]) == 141
    assert capsys.readouterr().err == ""


def test_closed_pipe_ends_quietly():
    """The reader goes away before optigrip writes (``| head -1``): no traceback, not exit 1."""
    proc = subprocess.Popen([*SOLVE, "solve", str(CASE1), str(CASE3), "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    code = proc.wait(timeout=120)
    assert code == 141, err
    assert "Traceback" not in err and "Exception ignored" not in err and "Error" not in err


def test_check_json_reports_every_file_input_errors_included(tmp_path, capsys):
    _with_expect(CASE3, tmp_path / "case3.yaml", PAPER["fourth-finger-case3"])
    (tmp_path / "broken.yaml").write_text("problem: nonsense\n")
    code, out, err = main(["check", tmp_path, "--json"], capsys)
    assert code == 2
    data = json.loads(out)
    assert [Path(d["file"]).name for d in data] == ["broken.yaml", "case3.yaml"]
    assert data[0]["status"] == "error" and data[0]["name"] == "broken" and "key 'problem'" in data[0]["error"]
    assert data[1]["status"] == "optimal" and data[1]["expect"]["met"] is True
    assert err.strip() == "input error: " + data[0]["error"]  # also on stderr, whole, one line


def test_folders_take_yaml_yml_and_json(tmp_path, capsys):
    (tmp_path / "a.yaml").write_text(CASE1.read_text())
    (tmp_path / "b.yml").write_text(CASE3.read_text())
    code, out, _ = main(["solve", tmp_path, "--json"], capsys)
    assert code == 0
    (tmp_path / "out.json").write_text(out)  # `solve dir --json > dir/out.json`: an array, not a problem
    (tmp_path / "notes.txt").write_text("not a problem")
    code, again, err = main(["solve", tmp_path, "--json"], capsys)
    rows = {Path(d["file"]).name: d["status"] for d in json.loads(again)}
    assert code == 2 and rows == {"a.yaml": "optimal", "b.yml": "optimal", "out.json": "error"}
    assert "out.json" in err and "notes.txt" not in again
    problem_json = tmp_path / "problem.json"  # a JSON problem file given by name is read
    problem_json.write_text(json.dumps(yaml.safe_load(CASE1.read_text())))
    code, out, _ = main(["solve", problem_json, "--json"], capsys)
    assert code == 0 and json.loads(out)[0]["objective"]["value"] == pytest.approx(PAPER["fourth-finger-case1"],
                                                                                    abs=1e-4)


def test_compare_refuses_an_unknown_solver(capsys):
    from optigrip.formulations.backend import available_solvers

    code, out, err = main(["compare", CASE1, "--solvers", "ipopt,no_such_solver", "--timeout", "0"], capsys)
    assert code == 2 and out == ""
    assert "'no_such_solver'" in err and all(s in err for s in available_solvers())
    assert len(err.strip().splitlines()) == 1


def test_no_negative_zero_in_json(monkeypatch, capsys):
    from optigrip import batch
    from optigrip.formulations.force_closure.extras import ForceClosureExtras, RankedAssignment, TorqueWeight
    from optigrip.models.result import Finger
    from optigrip.models.spec import load_problem
    from optigrip.pipeline import failed_result

    base = failed_result(load_problem(CASE1), "synthetic")
    from dataclasses import replace
    r = replace(base, fingers=(Finger(0, None, -0.0, (-0.0, 1.0), (-0.0, -1.0), -0.0, 0.5),),
                extras=ForceClosureExtras(TorqueWeight(1.0, "given", "none"),
                                          ranking=(RankedAssignment(1, (0, 1), (-0.0, 0.5), None, "failed"),)))
    monkeypatch.setattr(batch, "solve_many", lambda *a, **k: [batch.Outcome(str(CASE1), result=r)])
    code, out, _ = main(["solve", CASE1, "--json"], capsys)
    assert code == 1  # a failed result
    assert not NEG_ZERO.search(out)
    finger = json.loads(out)[0]["fingers"][0]
    assert finger["point"] == [0.0, 1.0] and finger["direction"] == [0.0, -1.0]
    code, text, _ = main(["solve", CASE1], capsys)
    assert not NEG_ZERO.search(text) and "(0, -1)" in text


def _render(*renderables) -> str:
    import io

    from rich.console import Console

    c = Console(width=80, file=io.StringIO(), color_system=None)
    for r in renderables:
        c.print(r)
    return c.file.getvalue()


def _synthetic_results():
    """Results shaped like each family's, with awkward numbers: long floats, -0.0, 1e-14, bools, lists."""
    from dataclasses import replace

    from optigrip.formulations.force_closure.extras import ForceClosureExtras, RankedAssignment, TorqueWeight
    from optigrip.formulations.prehension.extras import PrehensionExtras, RankedGrip
    from optigrip.models.result import Check, Finger, Objective, Result, SolverInfo

    def extras(rows):  # the family's typed records, built from the rows' fields
        if "edges" in rows[0]:
            return ForceClosureExtras(TorqueWeight(1.0, "given", "none"), ranking=tuple(
                RankedAssignment(**{**r, "edges": tuple(r["edges"]), "at": tuple(r["at"])}) for r in rows))
        return PrehensionExtras(1.0, ranking=tuple(RankedGrip(**r) for r in rows))

    def result(name, problem, ranking):
        fingers = tuple(Finger(e, None if e is not None else 3, 0.1234567891 if e is not None else None,
                               (-1234.56789012, -0.0), (-0.51289999, -0.858500001), -1.79123456789, 0.4999999999998695)
                        for e in (0, 5, None))
        check = Check("antiparallel-closed-form+boundary-enumeration", 0.4999999999998695, True,
                      {"bound_attained": True, "R_fc": [-1.756799056779794, 0.5], "nested": {"ok": False}})
        return Result(name, problem, "optimal", Objective("worst_case_total_force", "min", 0.4999999999998695),
                      fingers, check, SolverInfo("ipopt", "Solve_Succeeded", 14, 0.0021), extras(ranking))

    pre = [{"rank": i + 1, "contacts": "edge 0 + edge 5 + vertex 3", "total_force": 2.6133333333333333,
            "max_force": 1.3066666666666666, "check": "antiparallel-closed-form+boundary-enumeration",
            "check_value": 2.6133333333333333, "agrees": True, "clearance": 9.766059999e-14} for i in range(3)]
    fc = [{"rank": i + 1, "edges": [1, 2, 4, 5], "at": [0.7792485195346611, 1.5755926965216945e-08,
                                                         0.7994395829750306, -0.0], "value": 0.4346481234567,
           "status": "optimal"} for i in range(3)]
    long_name = "a-rather-long-problem-name-for-a-bracket-of-some-kind-v2"
    a = result(long_name, "semiclosure", pre)
    b = result("force-closure-hexagon", "force-closure", fc)
    c = replace(result("prehension-l-plate", "prehension", pre), status="failed",
                check=Check("bisection-certificate+qhull", None, False, {}))
    return [a, b, c]


def test_text_tables_fit_80_columns_round_and_say_yes_no():
    from rich.cells import cell_len

    from optigrip.reporting.text import check_table, finger_table, ranking_table, summary_table

    results = _synthetic_results()
    errors = [("/some/where/broken-file-with-a-long-name.yaml", "key 'problem': must be one name")]
    tables = [summary_table(results, errors), check_table(results, errors)]
    for r in results:
        tables += [finger_table(r), ranking_table(r)]
    text = _render(*tables)
    assert max(cell_len(line) for line in text.splitlines()) <= 80
    header_words = {"problem", "kind", "value", "check", "status", "file", "expected", "verdict",
                    "on", "at", "point", "direction", "torque", "force", "rank", "contacts", "total", "max",
                    "checked", "ok", "clearance", "edges"}
    words = set(text.split())
    assert header_words <= words, header_words - words  # every header whole, none folded
    assert "…" not in text
    for raw in ("0.4999999999998695", "0.7792485195346611", "2.6133333333333333", "True", "False"):
        assert raw not in text, raw
    assert not NEG_ZERO.search(text)
    assert "0.5" in text and "2.61333" in text and "0.779249" in text and "yes" in words
    assert "(-1234.6," in words and "1234.57" not in text  # 5 digits in the finger table's point


def test_detail_block_rounds_check_details():
    import io

    from rich.console import Console

    from optigrip.reporting.text import print_detail

    c = Console(width=80, file=io.StringIO(), color_system=None)
    for r in _synthetic_results():
        print_detail(c, r, verbose=True)
    text = c.file.getvalue()
    assert "R_fc=[-1.7568, 0.5]" in " ".join(text.split())
    assert "bound_attained=yes" in text and "1.756799056779794" not in text
