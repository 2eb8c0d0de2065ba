"""Batches of problem files on a local process pool or on Dask distributed, streamed to a JSON-lines file.

The unit of work is :func:`optigrip.batch.solve_one` (it never raises).  Around it this module
adds what a catalog of thousands of parts needs: a per-problem timeout that really stops the solve
(the worker process is killed), a crashed worker that becomes that problem's ``failed`` row instead of
the batch's end, rows written (and flushed) to ``--out`` as each problem finishes, and ``--resume``
that skips the files already there.  Dask is imported only when ``executor="dask"``.
"""
from __future__ import annotations

import json
import logging
import multiprocessing as mp
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures import as_completed
from dataclasses import dataclass
from pathlib import Path

from optigrip.batch import Outcome, preload, solve_one
from optigrip.models.errors import InputError

EXECUTORS = ("local", "dask")


@dataclass(frozen=True)
class BatchRun:
    """What one batch did: the outcomes of the files it solved (in the order given) and the files it
    skipped because ``--resume`` found them in the output already."""

    outcomes: tuple[Outcome, ...]
    skipped: tuple[str, ...] = ()


# --- rows and the JSON-lines file ----------------------------------------------------------------
def outcome_row(outcome: Outcome) -> dict:
    """The JSON object of one outcome (a result, or an input error as status ``error``)."""
    if outcome.result is not None:
        return outcome.result.to_json()
    return {"file": outcome.path, "name": Path(outcome.path).stem, "status": "error", "error": outcome.error}


def _key(path: str) -> str:
    return str(Path(path).resolve())


def done_files(out: Path) -> set[str]:
    """Resolved paths of the files that ``out`` already has a row for.

    A last line cut off by an interrupted run is dropped from the file (it would otherwise glue onto
    the next row); every complete row is kept.
    """
    if not out.exists():
        return set()
    text = out.read_text(encoding="utf-8")
    lines = text.splitlines(keepends=True)
    rows, keep = [], []
    for line in lines:
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if line.endswith("\n") and isinstance(row, dict):
            rows.append(row)
            keep.append(line)
    if len(keep) != len(lines):
        out.write_text("".join(keep), encoding="utf-8")
    return {_key(r["file"]) for r in rows if isinstance(r.get("file"), str)}


class _Sink:
    """Appends one flushed JSON line per finished problem (nothing when no path is given)."""

    def __init__(self, path: Path | None):
        self.file = open(path, "a", encoding="utf-8") if path is not None else None  # noqa: SIM115

    def write(self, outcome: Outcome) -> None:
        if self.file is not None:
            self.file.write(json.dumps(outcome_row(outcome)) + "\n")
            self.file.flush()
            os.fsync(self.file.fileno())

    def close(self) -> None:
        if self.file is not None:
            self.file.close()


# --- failures of the unit of work ----------------------------------------------------------------
def failed_outcome(path: str, message: str, solver: str | None) -> Outcome:
    """A ``failed`` row for a problem whose solve timed out or whose worker died."""
    from optigrip.models.spec import load_problem
    from optigrip.pipeline import failed_result

    try:
        problem = load_problem(path)
    except InputError as err:
        return Outcome(path, error=str(err.located(file=path)))
    return Outcome(path, result=failed_result(problem, message, solver or problem.spec.solver.name))


def _child(conn, task, path, args):
    try:
        conn.send(task(path, *args))
    finally:
        conn.close()


def run_guarded(task: Callable, path: str, args: tuple, timeout: float | None, solver: str | None) -> Outcome:
    """``task(path, *args)``, in a forked child killed after ``timeout`` seconds when one is given.

    Used inside Dask workers, where a hung task cannot otherwise be stopped; a child that dies or is
    killed gives that problem's ``failed`` outcome.
    """
    if timeout is None:
        return task(path, *args)
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(send, task, path, args), daemon=False)
    proc.start()
    send.close()
    try:
        if recv.poll(timeout):
            try:
                return recv.recv()
            except EOFError:
                pass
            proc.join()
            return failed_outcome(path, f"worker died (exit code {proc.exitcode})", solver)
        return failed_outcome(path, f"timeout: no answer within {timeout:g} s; the solve was stopped", solver)
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join()
        recv.close()


# --- executors -----------------------------------------------------------------------------------
def _local(paths, args, workers, timeout, solver, task) -> Iterable[Outcome]:
    from pebble import ProcessExpired, ProcessPool

    preload()
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    with ProcessPool(max_workers=workers, context=ctx) as pool:
        futures = {pool.schedule(task, args=(p, *args), timeout=timeout): p for p in paths}
        for future in as_completed(futures):
            path = futures[future]
            try:
                yield future.result()
            except FutureTimeout:
                yield failed_outcome(path, f"timeout: no answer within {timeout:g} s; the solve was stopped", solver)
            except ProcessExpired as exc:
                yield failed_outcome(path, f"worker died (exit code {exc.exitcode})", solver)
            except Exception as exc:  # the task itself raised: that problem's failure only
                yield failed_outcome(path, f"{type(exc).__name__}: {exc}", solver)


def _dask(paths, args, workers, timeout, solver, task, scheduler, processes) -> Iterable[Outcome]:
    import dask
    from distributed import Client, LocalCluster
    from distributed import as_completed as dask_completed

    # workers must be allowed children: the timeout runs each solve in a forked child
    with dask.config.set({"distributed.worker.daemon": False}):
        if scheduler:
            cluster, client = None, Client(scheduler, timeout="20s")
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=processes,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            client = Client(cluster)
    try:
        futures = {client.submit(run_guarded, task, p, args, timeout, solver, pure=False): p for p in paths}
        for future in dask_completed(list(futures)):
            path = futures[future]
            try:
                yield future.result()
            except Exception as exc:  # KilledWorker and the like: that problem's failed row
                yield failed_outcome(path, f"dask: {type(exc).__name__}: {exc}", solver)
            future.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_batch(paths: Sequence[str], *, executor: str = "local", workers: int = 1, scheduler: str | None = None,
              out: str | Path | None = None, resume: bool = False, timeout: float | None = None,
              solver: str | None = None, top: int = 5, exhaustive: bool = False,
              task: Callable = solve_one, processes: bool = True) -> BatchRun:
    """Solve ``paths`` on ``executor`` and stream each outcome to ``out`` (JSON lines) as it finishes.

    Parameters
    ----------
    executor : {"local", "dask"}
        ``local``: a process pool of ``workers``; ``dask``: Dask distributed at ``scheduler``, or a
        ``LocalCluster`` of ``workers`` (``processes=False``: threads in this process) when none is given.
    out, resume
        JSON-lines file appended to, one flushed row per finished problem; with ``resume`` files that
        already have a row are skipped.
    timeout
        Seconds per problem; a problem past it is stopped and becomes its ``failed`` row.
    task
        The unit of work, ``task(path, solver, top, progress, exhaustive) -> Outcome``.
    """
    if executor not in EXECUTORS:
        raise InputError(f"unknown executor {executor!r}; allowed: {', '.join(EXECUTORS)}", key="--executor")
    if timeout is not None and not timeout > 0:
        raise InputError(f"must be > 0 seconds (got {timeout:g})", key="--timeout")
    if resume and out is None:
        raise InputError("--resume needs --out FILE.jsonl (the rows to resume from)", key="--resume")
    if scheduler and executor != "dask":
        raise InputError("--scheduler needs --executor dask", key="--scheduler")
    out_path = Path(out) if out is not None else None
    if out_path is not None and not resume and out_path.exists() and out_path.stat().st_size:
        raise InputError(f"{out_path} exists; add --resume to continue it, or remove it", key="--out")
    done = done_files(out_path) if resume else set()
    todo = [p for p in paths if _key(p) not in done]
    skipped = tuple(p for p in paths if _key(p) in done)
    args = (solver, top, False, exhaustive)
    sink = _Sink(out_path)
    got: dict[str, Outcome] = {}
    try:
        if todo:
            stream = (_local(todo, args, workers, timeout, solver, task) if executor == "local"
                      else _dask(todo, args, workers, timeout, solver, task, scheduler, processes))
            for outcome in stream:
                sink.write(outcome)
                got[outcome.path] = outcome
    finally:
        sink.close()
    return BatchRun(tuple(got[p] for p in todo if p in got), skipped)


# --- one problem from stdin ----------------------------------------------------------------------
STDIN = "<stdin>"


def solve_text(text: str, solver: str | None = None, top: int = 5, exhaustive: bool = False):
    """Solve one problem given as YAML text (``solve -``); returns ``(outcome, problem or None)``.

    The problem's name defaults to ``stdin``; relative ``object.file`` paths are read from the working
    folder.  Like :func:`solve_one`, it never raises for bad input or a crashing solve.
    """
    from optigrip.formulations.backend import check_solver
    from optigrip.models.spec import parse_problem
    from optigrip.models.yamlio import load_yaml_text
    from optigrip.pipeline import Settings, failed_result, solve_problem
    from optigrip.reporting.quiet import solver_output

    try:
        data = load_yaml_text(text, STDIN)
        if isinstance(data, dict):
            data = {"name": "stdin", **data}
        problem = parse_problem(data, STDIN)
        settings = Settings.for_problem(problem, solver, top=top, progress=False, exhaustive=exhaustive)
        check_solver(settings.solver)
    except InputError as err:
        key = err.key if not (solver and err.key == "solver.name") else "--solver"
        return Outcome(STDIN, error=str(err.located(file=STDIN, key=key))), None
    try:
        with solver_output():
            return Outcome(STDIN, result=solve_problem(problem, settings)), problem
    except InputError as err:
        return Outcome(STDIN, error=str(err.located(file=STDIN))), problem
    except Exception as exc:  # reported as a failed solve, never a traceback
        return Outcome(STDIN, result=failed_result(problem, f"{type(exc).__name__}: {exc}", settings.solver)), problem
