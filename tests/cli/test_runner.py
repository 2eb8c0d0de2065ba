"""The one guarded runner and the batch around it (issue 18 §5, issue 19 §2): process groups, daemonic
parents, workers, output paths, the lock, disk full, resume and its exit code, retry of failed rows."""
from __future__ import annotations

import ast
import errno
import json
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from optigrip import cli
from optigrip.batch import STDIN, Job, load_job, pool_size, run_job
from optigrip.executors import run_batch
from optigrip.models.errors import InputError
from optigrip.runner import Stopped, run_guarded
from tests.conftest import ROOT

TRIANGLE = "name: {name}\nproblem: prehension\nobject: {{vertices: [[0, 0], [3, 0], [1, 2]]}}\nfriction: 1.0\n"


@pytest.fixture
def files(tmp_path):
    paths = []
    for name in ("a", "b"):
        (tmp_path / f"{name}.yaml").write_text(TRIANGLE.format(name=name))
        paths.append(str(tmp_path / f"{name}.yaml"))
    return paths


def _main(argv, capsys):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie waiting for a reaper that is not its parent counts as ended)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state not in ("Z", "X")


# --- process groups and daemonic parents ---------------------------------------------------------
def grandchild_task(job, on_problem=None):
    """A unit of work that starts a helper sleeping forever (like a hung compiler), then hangs itself."""
    helper = subprocess.Popen(["sleep", "1000"])
    Path(job.path).with_suffix(".pid").write_text(str(helper.pid))
    time.sleep(1000)


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads /proc")
def test_a_timeout_ends_the_whole_process_group(files):
    run = run_batch(files[:1], timeout=0.5, task=grandchild_task)
    (outcome,) = run.outcomes
    assert "timeout" in (outcome.failure or outcome.result.error)
    pid = int(Path(files[0]).with_suffix(".pid").read_text())
    deadline = time.monotonic() + 5
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(pid), "the problem's helper process outlived the timeout"


def leaving_task(job, on_problem=None):
    """A unit of work that answers but leaves a helper running."""
    helper = subprocess.Popen(["sleep", "1000"])
    Path(job.path).with_suffix(".pid").write_text(str(helper.pid))
    return run_job(job, on_problem)


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads /proc")
def test_what_a_problem_leaves_behind_ends_with_it(files):
    run = run_batch(files, workers=1, task=leaving_task)  # one worker: the second problem runs after it
    assert [o.result.status for o in run.outcomes] == ["optimal", "optimal"]
    pids = [int(Path(f).with_suffix(".pid").read_text()) for f in files]
    deadline = time.monotonic() + 5
    while any(map(_alive, pids)) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(map(_alive, pids))


def _answer(job, on_problem=None):
    return ("answered", os.getpid(), os.getpgid(0))


def _in_daemon(queue):
    queue.put(run_guarded(_answer, Job("x"), timeout=30))


def test_the_guarded_runner_works_inside_a_daemonic_process():
    """A Dask nanny's replacement worker is daemonic: multiprocessing refuses it children, the runner not."""
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_in_daemon, args=(queue,), daemon=True)
    proc.start()
    kind, pid, group = queue.get(timeout=60)
    proc.join(30)
    assert kind == "answered" and pid != proc.pid and group == pid  # a child leading its own group


def _raise(job, on_problem=None):
    on_problem("the parsed problem")
    raise RuntimeError("boom")


def test_a_raising_task_is_stopped_with_its_message_and_problem():
    value = run_guarded(_raise, Job("x"), timeout=30)
    assert isinstance(value, Stopped) and value.reason == "crashed" and value.message == "RuntimeError: boom"
    assert value.problem == "the parsed problem"


def vanishing_task(job, on_problem=None):
    """Parse the file, remove it, then hang: the failed row must come from the parsed problem."""
    on_problem(load_job(job))
    os.remove(job.path)
    time.sleep(1000)


def test_a_timed_out_row_is_built_from_the_parsed_problem_not_the_file(tmp_path):
    path = tmp_path / "gone.yaml"
    path.write_text(TRIANGLE.format(name="named-in-the-file"))
    (outcome,) = run_batch([str(path)], timeout=0.5, task=vanishing_task).outcomes
    assert outcome.error is None and outcome.problem is not None
    assert outcome.result.status == "failed" and outcome.result.name == "named-in-the-file"
    assert outcome.result.problem == "prehension" and "timeout" in outcome.result.error


def test_stdin_problem_travels_with_its_outcome():
    outcome = run_job(Job(STDIN, text="problem: prehension\nobject: {vertices: [[0, 0], [3, 0], [1, 2]]}\n"))
    assert outcome.problem is not None and outcome.problem.name == "stdin" and outcome.result.name == "stdin"
    assert "_STDIN_PROBLEM" not in vars(cli)


# --- workers --------------------------------------------------------------------------------------
def test_workers_are_capped_and_checked(files, capsys):
    assert pool_size(100000, 1) == 1 and pool_size(100000, 10**6) == len(os.sched_getaffinity(0))
    with pytest.raises(ValueError, match="workers"):
        run_batch(files, workers=0)
    with pytest.raises(TypeError, match="workers"):
        run_batch(files, workers=2.5)
    with pytest.raises(TypeError, match="paths.*\\[path\\]"):
        run_batch(files[0])
    code, out, _ = _main(["solve", files[0], "--workers", 100000, "--json"], capsys)
    assert code == 0 and json.loads(out)[0]["status"] == "optimal"


# --- output paths, checked before any solve -------------------------------------------------------
@pytest.fixture
def no_solve(monkeypatch):
    def refuse(*_a, **_k):
        raise AssertionError("a problem was solved before the output path was checked")

    monkeypatch.setattr("optigrip.batch.run_job", refuse)
    monkeypatch.setattr("optigrip.compare.run_cell", refuse)


@pytest.mark.parametrize("where", ["folder", "device", "missing"])
def test_bad_out_files_are_one_line_exit_2(files, tmp_path, capsys, no_solve, where):
    out = {"folder": tmp_path, "device": Path("/dev/full"), "missing": tmp_path / "nope" / "r.jsonl"}[where]
    code, stdout, err = _main(["solve", files[0], "--out", out], capsys)
    assert code == 2 and stdout == "" and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "--out" in err and str(out) in err


@pytest.mark.parametrize("command", ["compile", "compare"])
def test_out_folder_naming_a_file_is_one_line_exit_2(files, tmp_path, capsys, no_solve, command):
    taken = tmp_path / "taken"
    taken.write_text("keep me")
    extra = ["--emit", "c"] if command == "compile" else ["--solvers", "ipopt"]
    code, stdout, err = _main([command, files[0], *extra, "--out", taken], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "is a file, not a folder" in err
    assert taken.read_text() == "keep me"


def test_disk_full_says_how_many_rows_and_stops_cleanly(files, tmp_path, monkeypatch, capsys):
    real, calls = os.fsync, []

    def full_after_one(fd):
        calls.append(fd)
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, "No space left on device")
        real(fd)

    monkeypatch.setattr(os, "fsync", full_after_one)
    out = tmp_path / "r.jsonl"
    code, _, err = _main(["solve", *files, "--out", out], capsys)
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "after 1 row(s)" in err and "No space left on device" in err and "--resume" in err
    lines = out.read_text().splitlines(keepends=True)
    assert len(lines) == 1 and lines[0].endswith("\n") and json.loads(lines[0])["status"] == "optimal"


def test_a_second_writer_of_the_same_out_is_refused(files, tmp_path, capsys, no_solve):
    from optigrip.outputs import Lock

    out = tmp_path / "r.jsonl"
    ready_r, ready_w = os.pipe()
    done_r, done_w = os.pipe()
    pid = os.fork()
    if pid == 0:  # another batch: takes the lock, holds it until told
        try:
            held = Lock(out)  # noqa: F841 - held until this process ends
            os.write(ready_w, b"x")
            os.read(done_r, 1)
        finally:
            os._exit(0)
    try:
        assert os.read(ready_r, 1) == b"x"
        code, _, err = _main(["solve", *files, "--out", out], capsys)
        with pytest.raises(InputError, match="another optigrip batch"):
            run_batch(files, out=out)
    finally:
        os.write(done_w, b"x")
        os.waitpid(pid, 0)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "another optigrip batch is writing" in err
    assert not out.exists() or out.read_text() == ""
    assert [o.result.status for o in run_batch(files, out=out).outcomes] == ["optimal", "optimal"]  # released


# --- resume ---------------------------------------------------------------------------------------
KILL_AT_FIRST_WRITE = """
import os, signal, sys
from pathlib import Path
sys.path.insert(0, {root!r})
from optigrip.outputs import resume_rows

def hook(frame, event, arg):
    if event == "c_call" and getattr(arg, "__name__", "") in ("write", "writelines"):
        os.kill(os.getpid(), signal.SIGKILL)

sys.setprofile(hook)
resume_rows(Path({out!r}))
"""


def test_a_kill_during_the_resume_rewrite_loses_no_row(tmp_path):
    rows = [{"file": str(tmp_path / f"{i}.yaml"), "status": "optimal"} for i in range(3)]
    out = tmp_path / "r.jsonl"
    text = "".join(json.dumps(r) + "\n" for r in rows)
    out.write_text(text + '{"file": "cut')  # a row cut by an earlier kill: resume rewrites the file
    proc = subprocess.run([sys.executable, "-c", KILL_AT_FIRST_WRITE.format(root=str(ROOT), out=str(out))],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL  # killed in the middle of the rewrite
    assert out.read_text().startswith(text)  # every complete row is still there


def _failed_row(path: str) -> dict:
    return {"file": path, "name": Path(path).stem, "status": "failed", "error": "worker died (exit code -9)"}


def test_resume_retries_failed_rows_only_when_asked(files, tmp_path):
    out = tmp_path / "r.jsonl"
    out.write_text(json.dumps(_failed_row(files[0])) + "\n")
    run = run_batch(files, out=out, resume=True)
    assert run.skipped == (files[0],) and [o.path for o in run.outcomes] == [files[1]]
    assert run.earlier_failures == 1
    run = run_batch(files, out=out, resume=True, retry_failed=True)
    assert [o.path for o in run.outcomes] == [files[0]] and run.earlier_failures == 0
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert sorted((Path(r["file"]).name, r["status"]) for r in rows) == [("a.yaml", "optimal"), ("b.yaml", "optimal")]
    with pytest.raises(InputError, match="--retry-failed needs --resume"):
        run_batch(files, out=out, retry_failed=True)


def test_the_exit_code_of_a_resumed_batch_counts_the_earlier_rows(files, tmp_path, capsys):
    out = tmp_path / "r.jsonl"
    out.write_text(json.dumps(_failed_row(files[0])) + "\n")
    code, _, err = _main(["solve", *files, "--out", out, "--resume"], capsys)
    assert code == 1 and "skipped 1 file(s)" in err  # b solved now, but a's earlier row failed
    out.write_text(json.dumps({"file": files[0], "name": "a", "status": "error", "error": "bad key"}) + "\n")
    assert _main(["solve", *files, "--out", out, "--resume"], capsys)[0] == 2
    code, _, _ = _main(["solve", *files, "--out", out, "--resume", "--retry-failed"], capsys)
    assert code == 2  # an input error is not retried: the file is still wrong


# --- structure ------------------------------------------------------------------------------------
def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return names


def test_reporting_does_not_import_the_runners_above_it():
    above = {"optigrip.compare", "optigrip.batch", "optigrip.executors", "optigrip.cli", "optigrip.runner"}
    for path in sorted((ROOT / "reporting").glob("*.py")):
        assert not _imports(path) & above, f"{path.name} imports a runner above reporting"


def test_one_guarded_runner():
    """Only optigrip/runner.py starts processes; no other runner (pools, pebble, multiprocessing) is left."""
    for path in sorted((ROOT / "optigrip").glob("*.py")):
        text, names = path.read_text(), _imports(path)
        if path.name != "runner.py":
            assert "os.fork" not in text and not {"multiprocessing", "pebble", "concurrent.futures"} & names, path


def test_allow_outside_reaches_the_loader_in_the_worker(files, monkeypatch):
    """The unit of work carries ``allow_outside`` to ``load_problem`` in the worker process (batch and Dask)."""
    def loader(path, **keys):
        raise InputError(f"loader got {sorted(keys.items())}")

    monkeypatch.setattr("optigrip.models.spec.load_problem", loader)
    (outcome,) = run_batch(files[:1], allow_outside=True).outcomes
    assert "loader got [('allow_outside', True)]" in outcome.error
    (outcome,) = run_batch(files[:1]).outcomes
    assert "loader got" in outcome.error and "('allow_outside', True)" not in outcome.error
