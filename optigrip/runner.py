"""The one guarded runner: each unit of work in a forked child process of its own process group.

Every way optigrip runs a problem apart from the caller (``solve``/``check`` with ``--workers`` or
``--timeout``, the local and Dask executors, ``compare``'s cells) goes through :func:`run_all`:

- a worker is forked with :func:`os.fork`, not :mod:`multiprocessing`, so it also starts inside a
  daemonic process (a Dask nanny's replacement worker, where ``multiprocessing`` refuses children);
- the worker leads a process group of its own and solves one problem at a time; it keeps its compiled
  solvers from one problem to the next (a fresh process per problem costs about 0.1 s of compiling);
- when a problem overruns ``timeout``, or its worker dies, or the caller stops, the worker's whole
  group is killed, so nothing the problem started (a compiler, a helper) is left behind, and a fresh
  worker takes the next problem; after each answer the worker ends whatever else the problem left in
  its group (Linux); on Linux a worker also dies with the process that forked it;
- a problem that kills its worker or overruns gives a :class:`Stopped` (with the problem, if it had
  been read), never an exception, so one problem costs one row.

A task is ``task(job, on_problem) -> value``: ``on_problem(problem)`` is called by the task as soon as
the problem is parsed, so a failed row can be built from it without reading the file again.
"""
from __future__ import annotations

import os
import pickle
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

#: ``task(job, on_problem) -> value``; ``on_problem`` may be None (the task runs in the caller's process).
Task = Callable[[Any, Callable[[Any], None] | None], Any]


@dataclass(frozen=True)
class Stopped:
    """A child that gave no answer: ``reason`` is ``"timeout"`` or ``"crashed"``."""

    reason: str
    message: str
    problem: Any = None  #: the parsed problem, when the child got that far
    exitcode: int | None = None


def can_isolate() -> bool:
    """Whether this platform can fork (POSIX); elsewhere tasks run in the caller's process."""
    return hasattr(os, "fork")


def _die_with_parent(parent: int) -> None:
    """Linux: the kernel sends SIGKILL to this child when the process that forked it ends."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except Exception:  # not Linux: the worker ends with its pipe instead (EOF on its next read)
        pass
    if os.getppid() != parent:  # the parent ended before the request took effect
        os._exit(1)


def _end_strays() -> None:
    """Kill the other members of this process's group: what the last problem started and left behind."""
    me = os.getpid()
    try:
        entries = os.listdir("/proc")
    except OSError:  # no /proc: the group is ended with the worker instead
        return
    for entry in entries:
        if not entry.isdigit() or int(entry) == me:
            continue
        try:
            with open(f"/proc/{entry}/stat", "rb") as fh:
                fields = fh.read().rsplit(b")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == me and fields[0] not in (b"Z", b"X"):  # fields: state, ppid, pgrp, ...
            try:
                os.kill(int(entry), signal.SIGKILL)
            except OSError:
                pass


def _serve(task: Task, jobs: Connection, answers: Connection, parent: int) -> None:  # pragma: no cover
    """The worker's loop: one job at a time from ``jobs``, its messages to ``answers``, until EOF/None."""
    code = 0
    try:
        os.setpgid(0, 0)
        _die_with_parent(parent)
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGPIPE):
            signal.signal(sig, signal.SIG_DFL)
        # fresh stream objects: a lock held by another thread of the parent at the fork stays held forever
        for name, fd in (("stdout", 1), ("stderr", 2)):
            try:
                setattr(sys, name, os.fdopen(fd, "w", closefd=False))
            except OSError:  # no such descriptor: keep the inherited object
                pass

        def on_problem(problem) -> None:
            try:
                answers.send(("problem", problem))
            except Exception:  # a problem that does not pickle: the failed row goes without it
                pass

        while True:
            try:
                job = jobs.recv()
            except EOFError:
                break
            if job is None:
                break
            try:
                value = task(job, on_problem)
                try:
                    data = pickle.dumps(("value", value))
                except Exception:  # e.g. a family's extras holding foreign objects: their JSON data instead
                    data = pickle.dumps(("value", value.portable()))
            except Exception as exc:  # the task itself raised: that job's failure, said in its own words
                data = pickle.dumps(("raised", f"{type(exc).__name__}: {exc}"))
            _end_strays()
            answers.send_bytes(data)
    except BaseException:
        code = 70
        try:
            import traceback

            traceback.print_exc()
        except BaseException:
            pass
    finally:
        os._exit(code)


class _Worker:
    """A forked worker process (leader of its own group): its pipes, and the job it runs, since when."""

    def __init__(self, task: Task):
        job_read, job_write = os.pipe()
        answer_read, answer_write = os.pipe()
        parent = os.getpid()
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the worker
            os.close(job_write)
            os.close(answer_read)
            _serve(task, Connection(job_read, writable=False), Connection(answer_write, readable=False), parent)
        os.close(job_read)
        os.close(answer_write)
        try:
            os.setpgid(pid, pid)  # also here: the group exists before the parent may have to kill it
        except OSError:  # the worker already did it (EACCES) or already ended (ESRCH)
            pass
        self.pid, self.task, self.owner = pid, task, parent
        self.jobs, self.conn = Connection(job_write, readable=False), Connection(answer_read, writable=False)
        self.index: int | None = None
        self.started = 0.0
        self.problem: Any = None

    def start(self, index: int, job: Any) -> None:
        self.index, self.started, self.problem = index, time.monotonic(), None
        self.jobs.send(job)

    def receive(self) -> tuple[str, Any]:
        """The worker's next message: ``("problem", p)``, ``("value", v)`` or ``("raised", text)``; the
        job's :class:`Stopped` (``("stopped", ...)``) when the worker died."""
        try:
            return self.conn.recv()
        except EOFError:  # the worker ended: its exit status says how
            code = self.end(wait_exit=True)
        except Exception as exc:  # an answer that cannot be read (it did not unpickle): end the worker
            self.end()
            return "stopped", Stopped("crashed", f"the worker's answer could not be read ({type(exc).__name__}: "
                                                 f"{exc})", self.problem)
        return "stopped", Stopped("crashed", f"worker died (exit code {code})", self.problem, code)

    def end(self, wait_exit: bool = False) -> int | None:
        """Kill the worker's process group (the worker, reaped, and all it started); its exit code.

        ``wait_exit``: the worker closed its pipe, so it is ending: wait for its own exit status first.
        """
        if wait_exit:
            try:
                os.waitid(os.P_PID, self.pid, os.WEXITED | os.WNOWAIT)
            except (ChildProcessError, OSError):
                pass
        try:  # the worker is not reaped yet, so its pid (the group's id) cannot have been reused
            os.killpg(self.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        for conn in (self.jobs, self.conn):
            conn.close()
        try:
            _, status = os.waitpid(self.pid, 0)
        except ChildProcessError:
            return None
        return os.waitstatus_to_exitcode(status)


def run_all(task: Task, jobs: Sequence[Any], workers: int = 1, timeout: float | None = None
            ) -> Iterator[tuple[int, Any]]:
    """``(index, task(job) or Stopped)`` for each job as it finishes, on at most ``workers`` worker
    processes (see the module docstring); jobs are sent to them pickled.

    A job past ``timeout`` seconds is stopped with its worker's whole process group.  Leaving the
    iteration early (an exception, Ctrl-C, a closed generator) kills every worker.
    """
    if not can_isolate():
        for i, job in enumerate(jobs):
            yield i, task(job, None)
        return
    pending = list(enumerate(jobs))[::-1]
    idle: list[_Worker] = []
    busy: dict[Connection, _Worker] = {}
    try:
        while pending or busy:
            while pending and len(busy) < max(1, workers):
                worker = idle.pop() if idle else _Worker(task)
                worker.start(*pending.pop())
                busy[worker.conn] = worker
            wait_for = None
            if timeout is not None:
                first = min(w.started for w in busy.values())
                wait_for = max(0.0, first + timeout - time.monotonic())
            for conn in wait(list(busy), wait_for):
                worker = busy[conn]
                kind, value = worker.receive()
                if kind == "problem":
                    worker.problem = value
                    continue
                del busy[conn]
                if kind == "stopped":
                    yield worker.index, value
                    continue
                idle.append(worker)
                yield worker.index, (Stopped("crashed", value, worker.problem) if kind == "raised" else value)
            if timeout is not None:
                now = time.monotonic()
                for conn, worker in list(busy.items()):
                    if now - worker.started >= timeout and not conn.poll():
                        del busy[conn]
                        worker.end()
                        yield worker.index, Stopped("timeout", f"timeout: no answer within {timeout:g} s; the "
                                                               "solve was stopped", worker.problem)
    finally:
        for worker in [*busy.values(), *idle]:
            worker.end()


_KEPT = threading.local()


def run_guarded(task: Task, job: Any, timeout: float | None = None, isolate: bool = True,
                keep: bool = False) -> Any:
    """``task(job)`` in a guarded worker (:func:`run_all` with one job), or in this process when
    ``isolate`` is false and there is no ``timeout``; a :class:`Stopped` when the worker gave no answer.

    ``keep``: reuse one worker per thread of this process from call to call (a Dask worker's tasks keep
    their compiled solvers); it ends with this process.
    """
    if not isolate and timeout is None:
        return task(job, None)
    if not keep or not can_isolate():
        return next(run_all(task, [job], 1, timeout))[1]
    worker = getattr(_KEPT, "worker", None)
    if worker is not None and (worker.task is not task or worker.owner != os.getpid()):
        if worker.owner == os.getpid():
            worker.end()
        worker = None
    if worker is None:
        worker = _KEPT.worker = _Worker(task)
    worker.start(0, job)
    deadline = None if timeout is None else worker.started + timeout
    while True:
        left = None if deadline is None else max(0.0, deadline - time.monotonic())
        if not worker.conn.poll(left):
            worker.end()
            _KEPT.worker = None
            return Stopped("timeout", f"timeout: no answer within {timeout:g} s; the solve was stopped",
                           worker.problem)
        kind, value = worker.receive()
        if kind == "problem":
            worker.problem = value
        elif kind == "stopped":
            _KEPT.worker = None
            return value
        else:
            return Stopped("crashed", value, worker.problem) if kind == "raised" else value
