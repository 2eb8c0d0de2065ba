"""Batches on Dask (a 2-worker LocalCluster in threads) and on the local pool: streamed JSON lines,
resume, per-problem timeout and crash, same answers as a plain serial solve."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from optigrip.batch import Job, run_job
from optigrip.executors import done_files, run_batch
from tests.conftest import PROBLEMS_DIR, ROOT

TRIANGLE = "name: {name}\nproblem: prehension\nobject: {{vertices: [[0, 0], [3, 0], [1, 2]]}}\nfriction: 1.0\n"


def flaky_task(job, on_problem=None):
    """The unit of work, except that files named hang*/crash* hang or kill their process."""
    name = os.path.basename(job.path)
    if name.startswith("hang"):
        time.sleep(60)
    if name.startswith("crash"):
        os._exit(3)
    return run_job(job, on_problem)


@pytest.fixture
def catalog(tmp_path):
    for name in ("a", "b", "hang", "crash"):
        (tmp_path / f"{name}.yaml").write_text(TRIANGLE.format(name=name))
    (tmp_path / "bad.yaml").write_text("problem: prehension\nobject: {vertices: [[0, 0], [1, 0]]}\n")
    return tmp_path


def _rows(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.mark.parametrize("executor", ["dask", "local"])
def test_timeout_and_crash_are_rows_and_the_batch_goes_on(catalog, executor):
    pytest.importorskip("distributed" if executor == "dask" else "optigrip.runner")
    paths = [str(catalog / f"{n}.yaml") for n in ("a", "hang", "crash", "b", "bad")]
    out = catalog / f"{executor}.jsonl"
    run = run_batch(paths, executor=executor, workers=2, out=out, timeout=3.0, task=flaky_task, processes=False)
    rows = {os.path.basename(r["file"]): r for r in _rows(out)}
    assert set(rows) == {"a.yaml", "hang.yaml", "crash.yaml", "b.yaml", "bad.yaml"}
    assert rows["a.yaml"]["status"] == rows["b.yaml"]["status"] == "optimal"
    # the same answer as a plain serial solve of the same file
    assert rows["a.yaml"]["objective"]["value"] == pytest.approx(run_job(Job(paths[0])).result.objective.value,
                                                                 rel=1e-9)
    assert rows["hang.yaml"]["status"] == "failed" and "timeout" in rows["hang.yaml"]["error"]
    assert rows["crash.yaml"]["status"] == "failed" and "exit code 3" in rows["crash.yaml"]["error"]
    assert rows["bad.yaml"]["status"] == "error" and "object.vertices" in rows["bad.yaml"]["error"]
    assert [o.path for o in run.outcomes] == paths  # returned in the order given


def test_resume_keeps_rows_drops_a_cut_line_and_skips_done_files(catalog):
    pytest.importorskip("distributed")
    a, b = str(catalog / "a.yaml"), str(catalog / "b.yaml")
    out = catalog / "r.jsonl"
    run_batch([a], executor="dask", workers=2, out=out, processes=False)
    with open(out, "a") as f:
        f.write('{"file": "' + b + '", "status": "opt')  # an interrupted write
    assert done_files(out) == {os.path.realpath(a)} and out.read_text().endswith("}\n")
    run = run_batch([a, b], executor="dask", workers=2, out=out, resume=True, processes=False)
    assert run.skipped == (a,) and [o.path for o in run.outcomes] == [b]
    assert [os.path.basename(r["file"]) for r in _rows(out)] == ["a.yaml", "b.yaml"]


def test_cli_batch_options_and_stdin(tmp_path):
    cmd = [sys.executable, str(ROOT / "solve.py"), "solve"]
    bad = subprocess.run(cmd + [str(PROBLEMS_DIR / "prehension-triangle.yaml"), "--resume"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "--resume needs --out" in bad.stderr and "Traceback" not in bad.stderr
    # paper 000's Example 1 (problems/prehension-triangle.yaml) as a closed WKT ring: total force W / mu = 4
    text = "problem: prehension\nobject:\n  wkt: 'POLYGON ((-1 0, 1 0, 0 2.5, -1 0))'\nfriction: 0.5\nweight: 2.0\n"
    run = subprocess.run(cmd + ["-", "--json"], input=text, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    (row,) = json.loads(run.stdout)
    assert row["name"] == "stdin" and row["outline"]["closing_repeat_dropped"] is True
    assert row["objective"]["value"] == pytest.approx(4.0, rel=1e-6)
    err = subprocess.run(cmd + ["-"], input="problem: prehension\nobject: {file: nope.dxf}\n", capture_output=True,
                         text=True, timeout=120)
    assert err.returncode == 2 and "<stdin>: key 'object.file'" in err.stderr and "Traceback" not in err.stderr


def worker_killing_task(job, on_problem=None):
    """The unit of work, slowed down; the first run of a file named kill* kills the Dask worker holding it."""
    name = os.path.basename(job.path)
    if name.startswith("kill"):
        marker = job.path + ".killed"
        if not os.path.exists(marker):
            open(marker, "w").close()
            os.kill(os.getppid(), 9)  # the guarded child's parent is the worker process
            time.sleep(60)
    time.sleep(0.5)  # the batch outlasts the nanny's restart, so its replacement worker gets tasks too
    return run_job(job, on_problem)


@pytest.mark.slow
def test_a_killed_dask_worker_costs_at_most_the_problems_it_held(tmp_path):
    """Issue 18 §5: after a worker process is killed, its nanny's replacement is daemonic; tasks must still
    run there (they fork their guarded child with os.fork), and the killed worker's tasks run again."""
    pytest.importorskip("distributed")
    names = ["kill"] + [f"p{i}" for i in range(9)]
    paths = []
    for name in names:
        (tmp_path / f"{name}.yaml").write_text(TRIANGLE.format(name=name))
        paths.append(str(tmp_path / f"{name}.yaml"))
    out = tmp_path / "r.jsonl"
    run = run_batch(paths, executor="dask", workers=2, out=out, timeout=60, task=worker_killing_task)
    rows = {os.path.basename(r["file"]): r for r in _rows(out)}
    assert os.path.exists(paths[0] + ".killed") and set(rows) == {f"{n}.yaml" for n in names}
    failed = [n for n, r in rows.items() if r["status"] != "optimal"]
    assert len(failed) <= 1, [rows[n]["error"] for n in failed]  # at most the one problem the worker held
    assert all("daemonic" not in (r.get("error") or "") for r in rows.values())
    assert [o.path for o in run.outcomes] == paths
