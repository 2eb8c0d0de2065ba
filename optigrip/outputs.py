"""Where the commands write: output paths checked before any solve, and the JSON-lines file of a batch.

A batch's ``--out`` file is written by one batch at a time (an ``fcntl.lockf`` lock on ``FILE.lock``,
kept beside it), one flushed and synced row per finished problem.  A write that fails (disk full) stops
the batch with a message saying how many rows are in the file; the row it cut is removed.  Resuming
rewrites the file only through a temporary file renamed over it, so a kill at any moment leaves
either the old rows or the new ones.
"""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

from optigrip.models.errors import InputError


def check_out_file(out: Path, key: str = "--out") -> None:
    """Refuse an output file that cannot be written: a folder, a device, a missing or read-only folder."""
    if out.is_dir():
        raise InputError(f"{out} is a folder; give a file in it, e.g. {out / 'results.jsonl'}", key=key)
    if out.exists() and not out.is_file():
        raise InputError(f"{out} is not a regular file (a device or a pipe); give a file name, e.g. "
                         "results.jsonl", key=key)
    folder = out.parent
    if not folder.is_dir():
        raise InputError(f"cannot write {out}: the folder {folder} does not exist; create it first or give "
                         "another file", key=key)
    if not os.access(folder, os.W_OK | os.X_OK) or (out.exists() and not os.access(out, os.W_OK)):
        raise InputError(f"{out} cannot be written (permission denied); give a file in a folder you can "
                         "write", key=key)


def check_out_folder(out: Path, key: str = "--out") -> None:
    """Refuse an output folder that is a file or cannot be created or written (it is created later)."""
    if out.exists() and not out.is_dir():
        raise InputError(f"{out} is a file, not a folder; give a folder (it is created if missing)", key=key)
    existing = out
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(f"{out} cannot be created: {existing} is a file, not a folder", key=key)
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(f"{out} cannot be written (permission denied on {existing}); give a folder you can "
                         "write", key=key)


def read_rows(out: Path) -> tuple[list[dict], bool]:
    """The complete JSON rows of ``out`` and whether anything else (a line cut by a kill) was there."""
    if not out.exists():
        return [], False
    rows, other = [], False
    for line in out.read_text(encoding="utf-8").splitlines(keepends=True):
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            other = True
            continue
        if line.endswith("\n") and isinstance(row, dict):
            rows.append(row)
        else:
            other = True
    return rows, other


def rewrite_rows(out: Path, rows: Iterable[dict]) -> None:
    """Replace ``out`` by ``rows``: a temporary file beside it, synced, then renamed over it."""
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.writelines(json.dumps(row) + "\n" for row in rows)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, out)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def resume_rows(out: Path, retry_failed: bool = False) -> list[dict]:
    """The rows of ``out`` a resumed batch keeps; the file is rewritten (atomically) to hold just them.

    A last line cut off by an interrupted run is dropped (it would otherwise glue onto the next row);
    with ``retry_failed`` the ``failed`` rows are dropped too, so their files are solved again.
    """
    rows, other = read_rows(out)
    keep = [r for r in rows if not (retry_failed and r.get("status") == "failed")]
    if other or len(keep) != len(rows):
        rewrite_rows(out, keep)
    return keep


class Lock:
    """An exclusive lock on ``FILE.lock`` for the batch writing ``FILE``; a second batch is refused."""

    def __init__(self, out: Path):
        self.path = out.with_name(out.name + ".lock")
        self.fh = None
        try:
            import fcntl
        except ImportError:  # no fcntl (Windows): no lock
            return
        self.fh = open(self.path, "a")  # noqa: SIM115 - held until release()
        try:
            # a POSIX record lock, not flock: forked workers do not inherit it, so it ends with this process
            fcntl.lockf(self.fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.fh.close()
            self.fh = None
            raise InputError(f"another optigrip batch is writing {out} (it holds {self.path}); wait for it to "
                             "end or give another --out", key="--out") from None

    def release(self) -> None:
        if self.fh is not None:
            self.fh.close()  # closing the descriptor releases the lock
            self.fh = None


class Sink:
    """Appends one flushed, synced JSON line per finished problem to ``path`` (nothing without one)."""

    def __init__(self, path: Path | None):
        self.path, self.rows = path, 0
        self.file = open(path, "ab", buffering=0) if path is not None else None  # noqa: SIM115
        self.size = os.fstat(self.file.fileno()).st_size if self.file is not None else 0

    def write(self, row: dict) -> None:
        """Append ``row``; a failed write (disk full) removes what it wrote and raises :class:`InputError`."""
        if self.file is None:
            return
        data = (json.dumps(row) + "\n").encode("utf-8")
        try:
            view = memoryview(data)
            while view:
                view = view[self.file.write(view):]
            os.fsync(self.file.fileno())
        except OSError as exc:
            with contextlib.suppress(OSError):
                os.ftruncate(self.file.fileno(), self.size)  # no half row left behind
            raise InputError(f"writing {self.path} failed after {self.rows} row(s) of this run "
                             f"({exc.strerror or exc}); the batch stopped. Free space, then run again with "
                             "--resume to solve the rest", key="--out") from None
        self.size += len(data)
        self.rows += 1

    def close(self) -> None:
        if self.file is not None:
            with contextlib.suppress(OSError):
                self.file.close()
            self.file = None


def row_ok(row: dict) -> bool:
    """Whether a JSON row is a solved, verified answer (what :attr:`Result.ok` says of a result)."""
    check, expect = row.get("check") or {}, row.get("expect")
    return (row.get("status") in ("optimal", "infeasible") and not row.get("error") and check.get("agrees") is True
            and (expect is None or expect.get("met") is True))
