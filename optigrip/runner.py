"""The one guarded runner: each unit of work in a forked child process of its own process group.

Every way optigrip runs a problem apart from the caller (``solve``/``check`` with ``--workers`` or
``--timeout``, the local and Dask executors, ``compare``'s cells) goes through :func:`run_all`:

- the child is forked with :func:`os.fork`, not :mod:`multiprocessing`, so it also starts inside a
  daemonic process (a Dask nanny's replacement worker, where ``multiprocessing`` refuses children);
- the child leads a process group of its own; when its answer is in, when it overruns ``timeout`` or
  when the caller stops, the whole group is killed, so nothing it started (a compiler, a helper) is
  left behind; on Linux the child also dies with the process that forked it;
- a child that dies or overruns gives a :class:`Stopped` (with the problem, if it had read it), never
  an exception, so one problem costs one row.

A task is ``task(job, on_problem) -> value``: ``on_problem(problem)`` is called by the task as soon as
the problem is parsed, so a failed row can be built from it without reading the file again.
"""
from __future__ import annotations

import os
import pickle
import signal
import sys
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
    except Exception:  # not Linux: the child ends with its pipe instead (a write to it fails)
        pass
    if os.getppid() != parent:  # the parent ended before the request took effect
        os._exit(1)


def _child(task: Task, job: Any, conn: Connection, parent: int) -> None:  # pragma: no cover - in the child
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
                conn.send(("problem", problem))
            except Exception:  # a problem that does not pickle: the failed row goes without it
                pass

        try:
            value = task(job, on_problem)
        except Exception as exc:  # the task itself raised: that job's failure, said in its own words
            conn.send(("raised", f"{type(exc).__name__}: {exc}"))
            return
        try:
            data = pickle.dumps(("value", value))
        except Exception:  # e.g. a family's extras holding foreign objects: their JSON data instead
            data = pickle.dumps(("value", value.portable()))
        conn.send_bytes(data)
    except BaseException:
        code = 70
        try:
            import traceback

            traceback.print_exc()
        except BaseException:
            pass
    finally:
        os._exit(code)


class _Running:
    """One forked child: its pipe, its start time and what it has sent so far."""

    def __init__(self, task: Task, job: Any):
        read, write = os.pipe()
        parent = os.getpid()
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child
            os.close(read)
            _child(task, job, Connection(write, readable=False), parent)
        os.close(write)
        try:
            os.setpgid(pid, pid)  # also here: the group exists before the parent may have to kill it
        except OSError:  # the child already did it (EACCES) or already ended (ESRCH)
            pass
        self.pid, self.conn, self.started = pid, Connection(read, writable=False), time.monotonic()
        self.problem: Any = None

    def end(self) -> int | None:
        """Kill the child's process group (the child, reaped, and all it started); its exit code."""
        try:  # the child is not reaped yet, so its pid (the group's id) cannot have been reused
            os.killpg(self.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        self.conn.close()
        try:
            _, status = os.waitpid(self.pid, 0)
        except ChildProcessError:
            return None
        return os.waitstatus_to_exitcode(status)

    def crashed(self) -> Stopped:
        """The child closed its pipe without an answer: wait for its exit (unreaped), then end it."""
        try:
            os.waitid(os.P_PID, self.pid, os.WEXITED | os.WNOWAIT)
        except (ChildProcessError, OSError):
            pass
        code = self.end()
        return Stopped("crashed", f"worker died (exit code {code})", self.problem, code)


def run_all(task: Task, jobs: Sequence[Any], workers: int = 1, timeout: float | None = None
            ) -> Iterator[tuple[int, Any]]:
    """``(index, task(job) or Stopped)`` for each job as it finishes, at most ``workers`` at a time.

    Each job runs in its own forked child (see the module docstring); one past ``timeout`` seconds is
    stopped with its whole process group.  Leaving the iteration early (an exception, Ctrl-C, a closed
    generator) kills every child still running.
    """
    if not can_isolate():
        for i, job in enumerate(jobs):
            yield i, task(job, None)
        return
    pending = list(enumerate(jobs))[::-1]
    running: dict[Connection, tuple[int, _Running]] = {}
    try:
        while pending or running:
            while pending and len(running) < max(1, workers):
                i, job = pending.pop()
                child = _Running(task, job)
                running[child.conn] = (i, child)
            wait_for = None
            if timeout is not None:
                first = min(child.started for _, child in running.values())
                wait_for = max(0.0, first + timeout - time.monotonic())
            for conn in wait(list(running), wait_for):
                i, child = running[conn]
                try:
                    kind, value = conn.recv()
                except (EOFError, OSError, pickle.UnpicklingError):
                    del running[conn]
                    yield i, child.crashed()
                    continue
                if kind == "problem":
                    child.problem = value
                    continue
                del running[conn]
                code = child.end()
                yield i, (Stopped("crashed", value, child.problem, code) if kind == "raised" else value)
            if timeout is not None:
                now = time.monotonic()
                for conn, (i, child) in list(running.items()):
                    if now - child.started >= timeout and not conn.poll():
                        del running[conn]
                        child.end()
                        yield i, Stopped("timeout", f"timeout: no answer within {timeout:g} s; the solve was "
                                                    "stopped", child.problem)
    finally:
        for _, child in running.values():
            child.end()


def run_guarded(task: Task, job: Any, timeout: float | None = None, isolate: bool = True) -> Any:
    """``task(job)`` in a guarded child (:func:`run_all` with one job), or in this process when
    ``isolate`` is false and there is no ``timeout``; a :class:`Stopped` when the child gave no answer."""
    if not isolate and timeout is None:
        return task(job, None)
    return next(run_all(task, [job], 1, timeout))[1]
