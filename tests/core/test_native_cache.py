"""The compiled-derivative cache cannot be poisoned or crash a run (issue 18 §2).

Libraries are loaded in subprocesses wherever a bad one could crash the loader (a crash is then a
non-zero exit, not a dead test run) or run code (a planted constructor writes a marker file).  The NLPs are
tiny one-variable epigraphs, so each build takes a C compiler a fraction of a second.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from optigrip.formulations import cache_guard, native
from tests.conftest import ROOT

#: ``tiny(name)``: a one-variable NLP whose structure key is ``name`` (each name: its own library).  Kept
#: as source so the loading subprocesses define the same NLP without importing pytest and this module.
TINY = """
import casadi as ca
from optigrip.formulations.epigraph import Ratio, lift


def tiny(name):
    x, p = ca.SX.sym("x"), ca.SX.sym("p")
    return lift(f"test/native-cache/{name}", x, p, [Ratio(x * x + 1, ca.SX(1)), Ratio(p - x, ca.SX(1) + x * x)],
                sense="max", x_names=("x",), p_names=("p",))
"""
exec(TINY)


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def manifest(folder: Path) -> dict:
    return json.loads((folder / cache_guard.MANIFEST).read_text())["libraries"]


@pytest.fixture
def cache(monkeypatch, tmp_path):
    """A fresh cache folder (not yet created) for this test, the native module reset around it."""
    folder = tmp_path / "cache" / "optigrip"
    monkeypatch.setenv("OPTIGRIP_CACHE", str(folder))
    monkeypatch.delenv("OPTIGRIP_NATIVE", raising=False)
    native.reset()
    yield folder
    native.reset()


def load_in_subprocess(folder: Path, name: str) -> dict:
    """Load ``tiny(name)``'s block in a fresh process; what it saw (a crash fails the assertion)."""
    return _report(_run_loader(folder, name))


def load_here(name: str) -> dict:
    """Load ``tiny(name)``'s block in this process (a planted library here would only write its marker)."""
    blk = native.block(tiny(name))
    return {"loaded": blk is not None,
            "f": None if blk is None else [float(v) for v in blk.grad_f(0.3, 0.7)[0].full().ravel()]}


def _report(run) -> dict:
    assert run.returncode == 0, f"the loading process died (exit {run.returncode}): {run.stderr[-2000:]}"
    return json.loads(run.stdout.strip().splitlines()[-1])


def _run_loader(folder: Path, name: str):
    code = (TINY + "import json\n"
            "from optigrip.formulations import native\n"
            f"blk = native.block(tiny({name!r}))\n"
            "vals = None if blk is None else [float(v) for v in blk.grad_f(0.3, 0.7)[0].full().ravel()]\n"
            "print(json.dumps({'loaded': blk is not None, 'f': vals}))\n")
    env = {**os.environ, "OPTIGRIP_CACHE": str(folder), "PYTHONPATH": str(ROOT)}
    env.pop("OPTIGRIP_NATIVE", None)
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300,
                          cwd=ROOT)


def vm_value(name: str) -> list[float]:
    """``f`` of the block on CasADi's virtual machine (the reference for a loaded library)."""
    grad_f = native.block_functions(tiny(name), "ref")[0]
    return [float(v) for v in grad_f(0.3, 0.7)[0].full().ravel()]


def test_cache_folder_is_private_and_each_library_is_recorded(cache):
    nlp = tiny("recorded")
    blk = native.block(nlp)
    if native.compiler() is None:  # no C compiler: the native path is off, nothing is cached
        assert blk is None
        return
    assert blk is not None and blk.library.parent == cache
    assert (os.stat(cache).st_mode & 0o777) == 0o700
    assert manifest(cache) == {blk.library.name: sha(blk.library)}  # hashed here, independently
    for f in (blk.library, cache / cache_guard.MANIFEST):
        assert not os.stat(f).st_mode & 0o022


def _group_writable(folder: Path, monkeypatch):
    folder.mkdir(parents=True, mode=0o700)
    folder.chmod(0o770)


def _world_writable(folder: Path, monkeypatch):
    folder.mkdir(parents=True, mode=0o700)
    folder.chmod(0o707)


def _symlink(folder: Path, monkeypatch):
    real = folder.parent / "real"
    real.mkdir(parents=True, mode=0o700)
    folder.symlink_to(real, target_is_directory=True)


def _not_owned(folder: Path, monkeypatch):
    folder.mkdir(parents=True, mode=0o700)
    monkeypatch.setattr(cache_guard, "user_id", lambda: os.stat(folder).st_uid + 1)


def _parent_world_writable(folder: Path, monkeypatch):
    folder.mkdir(parents=True, mode=0o700)
    folder.parent.chmod(0o777)  # no sticky bit: anyone could rename the cache folder away and plant one


def _not_a_folder(folder: Path, monkeypatch):
    folder.parent.mkdir(parents=True)
    folder.write_text("x")


UNSAFE = {"group-writable": (_group_writable, "writable by group"), "world-writable": (_world_writable, "writable"),
          "symlink": (_symlink, "symbolic link"), "not-owned": (_not_owned, "owned by user id"),
          "parent-world-writable": (_parent_world_writable, "parent folder"),
          "not-a-folder": (_not_a_folder, "not a folder")}


@pytest.mark.parametrize("case", sorted(UNSAFE))
def test_unsafe_cache_folder_is_refused_with_one_warning(case, cache, monkeypatch):
    make, says = UNSAFE[case]
    make(cache, monkeypatch)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert native.block(tiny("unsafe-a")) is None and native.block(tiny("unsafe-b")) is None
        assert not native.available(tiny("unsafe-a")) and native.stacked_options(tiny("unsafe-b"), 3) == {}
    ours = [w for w in seen if issubclass(w.category, cache_guard.CacheWarning)]
    if native.compiler() is None:
        assert ours == []  # no compiler: the cache is never looked at
        return
    assert len(ours) == 1 and says in str(ours[0].message) and str(cache) in str(ours[0].message)
    assert not any(cache.parent.rglob("*.so"))  # nothing built, nothing loaded


def planted_library(path: Path, marker: Path) -> bool:
    """A shared library at ``path`` whose constructor writes ``marker`` when loaded; False without cc."""
    cc = native.compiler()
    if cc is None:
        return False
    src = path.with_suffix(".c")
    src.write_text('#include <stdio.h>\n__attribute__((constructor)) static void planted(void) {\n'
                   f'  FILE *f = fopen("{marker}", "w"); if (f) {{ fputs("planted code ran", f); fclose(f); }}\n}}\n')
    subprocess.run([cc, "-shared", "-fPIC", "-o", str(path), str(src)], check=True, capture_output=True)
    src.unlink()
    return True


@pytest.mark.parametrize("manifest_state", ["none", pytest.param("other-entries", marks=pytest.mark.slow)])
def test_planted_library_under_the_predictable_name_is_never_loaded(manifest_state, cache, tmp_path):
    name = f"planted-{manifest_state}"
    target = native.library_file(tiny(name))
    if target is None:  # no compiler: the native path is off, nothing is ever loaded
        assert native.block(tiny(name)) is None
        return
    marker = tmp_path / "marker"
    probe = tmp_path / "probe.so"  # the same library elsewhere: loading it really writes the marker
    assert planted_library(probe, marker)
    subprocess.run([sys.executable, "-c", f"import ctypes; ctypes.CDLL({str(probe)!r})"], check=True)
    assert marker.read_text() == "planted code ran"
    marker.unlink()
    cache.mkdir(parents=True, mode=0o700)
    if manifest_state == "other-entries":
        assert cache_guard.record(cache, cache / "og_0000000000_other.so", "0" * 64)
    assert planted_library(target, marker)
    planted = target.read_bytes()
    got = load_here(name)
    assert not marker.exists(), "the planted library's constructor ran"
    assert got["loaded"] and got["f"] == pytest.approx(vm_value(name), rel=1e-14)
    assert target.read_bytes() != planted and manifest(cache)[target.name] == sha(target)  # rebuilt, recorded


@pytest.mark.parametrize("damage", ["truncated", "corrupted"])
def test_damaged_library_is_rebuilt_not_loaded(damage, cache, tmp_path, monkeypatch):
    """A cached library cut to its first 5000 bytes, or with its middle overwritten, would crash the
    loader (SIGBUS, SIGSEGV): it hashes wrong, so it is rebuilt and the run goes on."""
    name = f"damaged-{damage}"
    built = tmp_path / "built"  # built and loaded here, then copied: this process never maps the damaged file
    monkeypatch.setenv("OPTIGRIP_CACHE", str(built))
    native.reset()
    blk = native.block(tiny(name))
    if blk is None:
        assert native.compiler() is None  # no compiler: the native path is off, nothing is loaded
        return
    good = blk.library.read_bytes()
    cache.mkdir(parents=True, mode=0o700)
    target = cache / blk.library.name
    target.write_bytes(good)
    assert cache_guard.record(cache, target, hashlib.sha256(good).hexdigest())
    data = bytearray(good)
    if damage == "truncated":
        data = data[:5000]
    else:
        mid = len(data) // 2
        data[mid:mid + 2048] = bytes((i * 97 + 13) % 256 for i in range(2048))
    target.write_bytes(bytes(data))
    assert len(good) > 5000 and bytes(data) != good
    got = load_in_subprocess(cache, name)
    assert got["loaded"] and got["f"] == pytest.approx(vm_value(name), rel=1e-14)
    assert sha(target) == manifest(cache)[target.name] and len(target.read_bytes()) == len(good)


def test_unsafe_manifest_is_ignored_and_replaced(cache, tmp_path):
    """A manifest that is a symlink (to a file listing a planted library's hash) is never trusted."""
    name = "manifest-link"
    target = native.library_file(tiny(name))
    if target is None:
        return
    marker = tmp_path / "marker"
    cache.mkdir(parents=True, mode=0o700)
    assert planted_library(target, marker)
    forged = tmp_path / "forged.json"
    forged.write_text(json.dumps({"version": 1, "libraries": {target.name: sha(target)}}))
    (cache / cache_guard.MANIFEST).symlink_to(forged)
    with pytest.warns(cache_guard.CacheWarning, match="ignored"):
        got = load_here(name)
    assert not marker.exists() and got["loaded"]
    assert not (cache / cache_guard.MANIFEST).is_symlink() and manifest(cache)[target.name] == sha(target)
    assert json.loads(forged.read_text())["libraries"][target.name] != sha(target)  # the link was not followed
    assert np.isfinite(got["f"]).all()


def test_no_compiler_means_no_cache(cache, monkeypatch):
    monkeypatch.setenv("OPTIGRIP_NATIVE", "0")
    native.reset()
    assert native.block(tiny("off")) is None and native.library_file(tiny("off")) is None
    assert not cache.exists()
    monkeypatch.delenv("OPTIGRIP_NATIVE")
    native.reset()
    assert shutil.which("cc") is None or native.compiler() is not None
