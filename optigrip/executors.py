"""Batches of problem files on local processes or on Dask distributed, streamed to a JSON-lines file.

The unit of work is :func:`optigrip.batch.run_job` (it never raises), run by the one guarded runner
(:mod:`optigrip.runner`): forked workers, each the leader of its own process group, so a per-problem
timeout really stops the solve and all it started, and a crash costs that problem's row only.  On Dask
each worker thread keeps one such forked worker, which also works in the daemonic worker a nanny starts
after one was killed; the tasks a killed worker held are run again elsewhere.  Around
that: rows written (flushed) to ``--out`` as problems finish, one writer per file, ``--resume`` (and
``--retry-failed``), and output checks before any solve (:mod:`optigrip.outputs`).  Dask is imported
only when ``executor="dask"``.
"""
from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterable, Sequence
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

from optigrip.batch import Job, Outcome, check_solver_arg, failed_outcome, pool_size, preload, run_job, settle
from optigrip.models.errors import InputError
from optigrip.outputs import Lock, Sink, check_out_file, resume_rows, row_ok
from optigrip.runner import run_all, run_guarded

EXECUTORS = ("local", "dask")


@dataclass(frozen=True)
class BatchRun:
    """What one batch did: the outcomes of the files it solved (in the order given), the files it
    skipped because ``--resume`` found them in the output already, and those earlier rows."""

    outcomes: tuple[Outcome, ...]
    skipped: tuple[str, ...] = ()
    earlier: tuple[dict, ...] = ()

    @property
    def earlier_errors(self) -> int:
        """Earlier rows that are input errors."""
        return sum(r.get("status") == "error" for r in self.earlier)

    @property
    def earlier_failures(self) -> int:
        """Earlier rows that are not solved-and-verified answers (and not input errors)."""
        return sum(r.get("status") != "error" and not row_ok(r) for r in self.earlier)


def _key(path: str) -> str:
    return str(Path(path).resolve())


def done_files(out: Path, retry_failed: bool = False) -> set[str]:
    """Resolved paths of the files that ``out`` already has a row for (see :func:`.outputs.resume_rows`)."""
    return {_key(r["file"]) for r in resume_rows(Path(out), retry_failed) if isinstance(r.get("file"), str)}


# --- executors -----------------------------------------------------------------------------------
def _local(jobs: list[Job], size: int, timeout: float | None, task: Callable) -> Iterable[Outcome]:
    preload()
    for i, value in run_all(task, jobs, size, timeout):
        yield settle(jobs[i], value)


def _dask(jobs: list[Job], size: int, timeout: float | None, task: Callable, scheduler: str | None,
          processes: bool) -> Iterable[Outcome]:
    from distributed import Client, LocalCluster
    from distributed import as_completed as dask_completed

    if scheduler:
        cluster, client = None, Client(scheduler, timeout="20s")
    else:
        cluster = LocalCluster(n_workers=size, threads_per_worker=1, processes=processes,
                               dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
    try:
        futures = {client.submit(run_guarded, task, job, timeout, keep=True, pure=False): job for job in jobs}
        for future in dask_completed(list(futures)):
            job = futures[future]
            try:
                yield settle(job, future.result())
            except Exception as exc:  # KilledWorker and the like: that problem's failed row
                yield failed_outcome(job.path, f"dask: {type(exc).__name__}: {exc}", None, job.solver)
            future.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _check_arguments(paths, workers, timeout) -> None:
    if isinstance(paths, (str, bytes, os.PathLike)) or not isinstance(paths, Iterable):
        raise TypeError(f"run_batch: paths must be a list of problem files, got {type(paths).__name__} "
                        f"{paths!r:.80}; for one file pass [path]")
    bad = [p for p in paths if not isinstance(p, (str, os.PathLike))]
    if bad:
        raise TypeError(f"run_batch: paths must hold file paths (str or os.PathLike), got {bad[0]!r:.80}")
    if isinstance(workers, bool) or not isinstance(workers, int):
        raise TypeError(f"run_batch: workers must be an int >= 1, got {type(workers).__name__} {workers!r:.40}")
    if workers < 1:
        raise ValueError(f"run_batch: workers must be >= 1 (got {workers})")
    if timeout is not None and not (isinstance(timeout, (int, float)) and timeout > 0):
        raise InputError(f"must be a number of seconds > 0 (got {timeout!r})", key="--timeout")


def run_batch(paths: Sequence[str], *, executor: str = "local", workers: int = 1, scheduler: str | None = None,
              out: str | Path | None = None, resume: bool = False, retry_failed: bool = False,
              timeout: float | None = None, solver: str | None = None, top: int = 5, exhaustive: bool = False,
              allow_outside: bool = False, task: Callable = run_job, processes: bool = True) -> BatchRun:
    """Solve ``paths`` on ``executor`` and stream each outcome to ``out`` (JSON lines) as it finishes.

    Parameters
    ----------
    paths
        A list of problem files (a single ``str`` is refused: pass ``[path]``).
    executor : {"local", "dask"}
        ``local``: processes of this machine, ``workers`` at a time; ``dask``: Dask distributed at
        ``scheduler``, or a ``LocalCluster`` of ``workers`` (``processes=False``: threads in this process)
        when none is given.  ``workers`` is capped at the number of files and of this machine's processors.
    out, resume, retry_failed
        JSON-lines file appended to, one synced row per finished problem, by one batch at a time; its
        folder must exist.  With ``resume`` the files that already have a row are skipped (with
        ``retry_failed`` the ``failed`` ones are solved again and their old rows removed).
    timeout
        Seconds per problem; a problem past it is stopped with everything it started and becomes its
        ``failed`` row.
    allow_outside
        Let problem files read outline files outside their own folder.
    task
        The unit of work, ``task(job, on_problem) -> Outcome`` (see :func:`optigrip.batch.run_job`).
    """
    _check_arguments(paths, workers, timeout)
    paths = [os.fspath(p) for p in paths]
    if executor not in EXECUTORS:
        raise InputError(f"unknown executor {executor!r}; allowed: {', '.join(EXECUTORS)}", key="--executor")
    if resume and out is None:
        raise InputError("--resume needs --out FILE.jsonl (the rows to resume from)", key="--resume")
    if retry_failed and not resume:
        raise InputError("--retry-failed needs --resume (it retries the failed rows of --out)", key="--retry-failed")
    if scheduler and executor != "dask":
        raise InputError("--scheduler needs --executor dask", key="--scheduler")
    check_solver_arg(solver)
    out_path = Path(out) if out is not None else None
    lock = None
    if out_path is not None:
        check_out_file(out_path)
        if not resume and out_path.exists() and out_path.stat().st_size:
            raise InputError(f"{out_path} exists; add --resume to continue it, or remove it", key="--out")
        lock = Lock(out_path)
    try:
        earlier = resume_rows(out_path, retry_failed) if resume else []
        done = {_key(r["file"]) for r in earlier if isinstance(r.get("file"), str)}
        jobs = [Job(p, solver, top, exhaustive, allow_outside=allow_outside) for p in paths if _key(p) not in done]
        skipped = tuple(p for p in paths if _key(p) in done)
        sink = Sink(out_path)
        got: dict[str, Outcome] = {}
        try:
            if jobs:
                size = pool_size(workers, len(jobs))
                stream = (_local(jobs, size, timeout, task) if executor == "local"
                          else _dask(jobs, size, timeout, task, scheduler, processes))
                with closing(stream):  # a failed write stops the children and the cluster now
                    for outcome in stream:
                        sink.write(outcome.to_json())
                        got[outcome.path] = outcome
        finally:
            sink.close()
    finally:
        if lock is not None:
            lock.release()
    return BatchRun(tuple(got[j.path] for j in jobs if j.path in got), skipped, tuple(earlier))
