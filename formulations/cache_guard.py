"""The compiled-derivative cache kept like ``~/.ssh``: only this user's optigrip writes it, and only what it
built is loaded.

A shared library in the cache runs in every optigrip process that loads it, so (issue 18 §2):

- the folder is created with mode 0700; a folder that is a symlink, is not owned by this user, or is
  writable by group or others, or sits under a folder others can rename it in (group/world-writable
  without the sticky bit, or owned by another user than this one or root), is refused: :func:`private_folder`
  warns once and :mod:`.native` falls back to CasADi's virtual machine;
- every library this user's optigrip builds is recorded with its sha256 in the folder's manifest
  (:func:`record`, under an exclusive lock, written to a temporary file and renamed into place);
- a library is loaded only when it is a regular file owned by this user, not writable by others, and its
  bytes hash to its manifest entry (:func:`verified`); anything else (planted under the predictable
  name, truncated, corrupted) is rebuilt, never loaded.  A manifest that breaks the same rules is
  ignored (one warning) and replaced by the next build.
"""
from __future__ import annotations

import hashlib
import hmac
import json
import os
import re
import stat
import tempfile
import warnings
from pathlib import Path

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no lock, see record()
    fcntl = None

MANIFEST = "manifest.json"
LOCK = "manifest.lock"
#: A manifest larger than this is not optigrip's (a few hundred entries of ~90 bytes).
MAX_MANIFEST = 1 << 20
_ENTRY = re.compile(r"[A-Za-z0-9_]{1,100}\.so")
_DIGEST = re.compile(r"[0-9a-f]{64}")


class CacheWarning(UserWarning):
    """The compiled-derivative cache was refused or ignored; the virtual machine serves."""


_warned: set[str] = set()


def _warn(path: Path, why: str, then: str = "CasADi's virtual machine serves (same numbers, slower)") -> None:
    """One warning per path and process."""
    if str(path) in _warned:
        return
    _warned.add(str(path))
    warnings.warn(f"optigrip: compiled-derivative cache {path}: {why}; {then}. Point OPTIGRIP_CACHE at a folder "
                  "only you can write, or set OPTIGRIP_NATIVE=0", CacheWarning, stacklevel=3)


def reset_warnings() -> None:
    """Warn again about a path already warned about (after :func:`optigrip.formulations.native.reset`)."""
    _warned.clear()


def user_id() -> int | None:
    """This process's user id (None where the platform has none: ownership cannot be checked)."""
    return os.getuid() if hasattr(os, "getuid") else None


def _unsafe(st: os.stat_result, what: str) -> str | None:
    """Why a file or folder with status ``st`` may not be trusted, or None."""
    uid = user_id()
    if uid is None:
        return "file ownership cannot be checked on this platform"
    if st.st_uid != uid:
        return f"{what} is owned by user id {st.st_uid}, not by this user ({uid})"
    if st.st_mode & 0o022:
        return f"{what} is writable by group or others (mode {stat.S_IMODE(st.st_mode):o})"
    return None


def _ancestors_unsafe(folder: Path) -> str | None:
    """Why a folder above ``folder`` (as the system resolves it) lets others replace it, or None."""
    uid = user_id()
    real = Path(os.path.realpath(folder.parent))
    for parent in (real, *real.parents):
        st = os.stat(parent)
        if st.st_uid not in (0, uid):
            return f"its parent folder {parent} is owned by user id {st.st_uid}"
        if st.st_mode & 0o022 and not st.st_mode & stat.S_ISVTX:
            return f"its parent folder {parent} is writable by group or others"
    return None


def private_folder(folder: Path) -> Path | None:
    """``folder``, created with mode 0700 if missing, when it is safe to load code from; else None (warned)."""
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        try:
            folder.mkdir(mode=0o700)
        except FileExistsError:
            pass
        st = os.lstat(folder)
        if stat.S_ISLNK(st.st_mode):
            why = "it is a symbolic link"
        elif not stat.S_ISDIR(st.st_mode):
            why = "it is not a folder"
        else:
            why = _unsafe(st, "it") or _ancestors_unsafe(folder)
    except OSError as exc:
        why = f"it cannot be used ({exc.strerror or exc})"
    if why is not None:
        _warn(folder, why)
        return None
    return folder


def _open_trusted(path: Path):
    """``path`` opened for reading if it is a regular file (no symlink) this user owns and only this user
    can write; else None, with the reason."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError as exc:
        return None, exc.strerror or str(exc)
    f = os.fdopen(fd, "rb")
    st = os.fstat(fd)
    why = "it is not a regular file" if not stat.S_ISREG(st.st_mode) else _unsafe(st, "it")
    if why is not None:
        f.close()
        return None, why
    return f, None


def sha256_file(path: Path) -> str:
    """The sha256 of the file at ``path`` (hex)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def manifest(folder: Path) -> dict[str, str]:
    """The recorded libraries of ``folder`` (file name -> sha256); empty if there is no trusted manifest."""
    path = folder / MANIFEST
    if not os.path.lexists(path):
        return {}
    f, why = _open_trusted(path)
    if f is None:
        _warn(path, why, "its entries are ignored and it is rewritten by the next build")
        return {}
    with f:
        text = f.read(MAX_MANIFEST + 1)
    try:
        data = json.loads(text) if len(text) <= MAX_MANIFEST else None
    except ValueError:
        data = None
    entries = data.get("libraries") if isinstance(data, dict) else None
    if not isinstance(entries, dict):
        return {}
    return {k: v for k, v in entries.items()
            if isinstance(k, str) and _ENTRY.fullmatch(k) and isinstance(v, str) and _DIGEST.fullmatch(v)}


def verified(folder: Path, library: Path) -> bool:
    """Whether ``library`` may be loaded: recorded in the manifest, a trusted regular file, and its bytes
    hash to the recorded sha256."""
    want = manifest(folder).get(library.name)
    if want is None:
        return False
    f, _ = _open_trusted(library)
    if f is None:
        return False
    h = hashlib.sha256()
    with f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return hmac.compare_digest(h.hexdigest(), want)


def record(folder: Path, library: Path, digest: str) -> bool:
    """Record ``library``'s sha256 in the manifest (under an exclusive lock, atomically); False if the
    manifest cannot be written."""
    try:
        fd = os.open(folder / LOCK, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o600)
    except OSError:
        return False
    try:
        if fcntl is not None:
            fcntl.flock(fd, fcntl.LOCK_EX)
        entries = {**manifest(folder), library.name: digest}
        tmp_fd, tmp = tempfile.mkstemp(dir=folder, prefix=".manifest-", suffix=".json")  # mode 0600
        try:
            with os.fdopen(tmp_fd, "w", encoding="utf-8") as out:
                json.dump({"version": 1, "libraries": entries}, out, indent=1, sort_keys=True)
            os.replace(tmp, folder / MANIFEST)
        except OSError:
            Path(tmp).unlink(missing_ok=True)
            return False
        return True
    finally:
        os.close(fd)  # releases the lock
