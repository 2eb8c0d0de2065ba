"""One block's derivatives compiled to machine code, once per machine, for the stacked Ipopt batches.

In a stacked batch Ipopt evaluates the constraint Jacobian and the Lagrangian's Hessian of every block at
every iteration; on CasADi's SX virtual machine that is about 28 % of the batch's instructions (valgrind,
force-closure candidates).  Here the block's ``grad_f``, ``jac_g`` and upper-triangular Hessian are
generated as C by CasADi's :class:`casadi.CodeGenerator`, compiled by the machine's C compiler and kept
in a disk cache keyed by the hash of the source, the compiler and its flags, so a structure is compiled
once per machine (about 0.5 s) and loaded in milliseconds after that.  The stacked solver then maps the
compiled block over its K blocks (``Function.map``) and hands Ipopt the block-diagonal results through
``nlpsol``'s ``grad_f``, ``jac_g`` and ``hess_lag`` options; ``f`` and ``g`` stay symbolic, so CasADi
builds everything else (multipliers, the per-block check) from the same expressions as before.

The generated code evaluates the same expressions in the same order as the virtual machine; flags keep
IEEE semantics (no ``-ffast-math``, no contraction into fused multiply-adds), so the numbers match.  With
no compiler, an unwritable cache or ``OPTIGRIP_NATIVE=0`` the stacked solver uses the virtual machine as
before; :func:`available` says which.  Environment: ``OPTIGRIP_CC`` (else ``CC``, else ``cc``/``gcc``/
``clang`` on the path), ``OPTIGRIP_CACHE`` (else ``$XDG_CACHE_HOME/optigrip``, else ``~/.cache/optigrip``).

A library in the cache is code every later optigrip process runs, so the cache is kept like ``~/.ssh``
(:mod:`.cache_guard`): the folder is created with mode 0700, and a folder, library or manifest that is a
symlink, not owned by this user, or writable by group or others is refused (one warning; the virtual
machine serves).  Each library this user's optigrip builds is recorded with its sha256 in the folder's
manifest, and a library is loaded only when its bytes hash to the manifest's entry: a file planted under
the (predictable) name, a truncated or corrupted one is never loaded, it is rebuilt.
"""
from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import casadi as ca

from optigrip.formulations import cache_guard
from optigrip.formulations.epigraph import SymbolicNLP

#: Compiler flags: optimised, position-independent, strict IEEE arithmetic.
FLAGS = ("-O2", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math")


def compiler() -> str | None:
    """The C compiler to use, or None (``OPTIGRIP_NATIVE=0`` or none on the path)."""
    if os.environ.get("OPTIGRIP_NATIVE", "1").strip().lower() in ("0", "no", "false", "off"):
        return None
    for cand in (os.environ.get("OPTIGRIP_CC"), os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    return None


def cache_dir() -> Path:
    """Where compiled blocks are kept (created on first use)."""
    if os.environ.get("OPTIGRIP_CACHE"):
        return Path(os.environ["OPTIGRIP_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "optigrip"


def block_functions(nlp: SymbolicNLP, tag: str) -> tuple[ca.Function, ...]:
    """The block's symbolic ``grad_f`` ``(x, p) -> (f, ∇f)``, ``jac_g`` ``(x, p) -> (g, J)`` and ``hess``
    ``(x, p, lam_f, lam_g) -> triu ∇²(lam_f f + lam_gᵀ g)``, named ``<tag>_<what>``."""
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", nlp.ng)
    hess = ca.triu(ca.hessian(lam_f * nlp.f + ca.dot(lam_g, nlp.g), nlp.x)[0])
    return (ca.Function(f"{tag}_grad_f", [nlp.x, nlp.p], [nlp.f, ca.gradient(nlp.f, nlp.x)]),
            ca.Function(f"{tag}_jac_g", [nlp.x, nlp.p], [nlp.g, ca.jacobian(nlp.g, nlp.x)]),
            ca.Function(f"{tag}_hess", [nlp.x, nlp.p, lam_f, lam_g], [hess]))


@dataclass(frozen=True)
class Block:
    """A structure's compiled block functions (``grad_f``, ``jac_g``, ``hess``) and where they live."""

    grad_f: ca.Function
    jac_g: ca.Function
    hess: ca.Function
    library: Path


def compile_library(source: str, target: Path, cc: str) -> str:
    """Compile ``source`` to ``target`` through a temporary file in the same folder, then rename it into
    place, so that concurrent processes never load a half-written library; returns the library's sha256
    (hashed before the rename, so it is the compiler's output)."""
    with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
        c_file, so_file = Path(tmp) / "block.c", Path(tmp) / "block.so"
        c_file.write_text(source, encoding="utf-8")
        subprocess.run([cc, *FLAGS, "-o", str(so_file), str(c_file), "-lm"], check=True,
                       capture_output=True, timeout=120)
        digest = cache_guard.sha256_file(so_file)
        os.replace(so_file, target)
    return digest


def _external(fns, target: Path) -> Block:
    return Block(*(ca.external(fn.name(), str(target)) for fn in fns), library=target)


def _parts(nlp: SymbolicNLP, cc: str) -> tuple[tuple[ca.Function, ...], str, str]:
    """The block functions, their C source and the library's file name (keyed by the source's hash,
    the compiler, its flags, CasADi's version and the platform)."""
    tag = "og_" + hashlib.sha1(nlp.key.encode()).hexdigest()[:10]
    fns = block_functions(nlp, tag)
    gen = ca.CodeGenerator(f"{tag}.c")
    for fn in fns:
        gen.add(fn)
    source = gen.dump()
    stamp = (source, cc, *FLAGS, ca.__version__, platform.machine(), sys.platform)
    return fns, source, f"{tag}_{hashlib.sha256(chr(0).join(stamp).encode()).hexdigest()[:20]}.so"


def library_file(nlp: SymbolicNLP) -> Path | None:
    """Where the compiled block of ``nlp``'s structure is kept (built or not); None without a compiler."""
    cc = compiler()
    return None if cc is None else cache_dir() / _parts(nlp, cc)[2]


@cache
def _load(nlp: SymbolicNLP) -> Block | None:
    cc = compiler()
    if cc is None:
        return None
    folder = cache_guard.private_folder(cache_dir())
    if folder is None:
        return None  # refused (warned once): the virtual machine serves
    fns, source, name = _parts(nlp, cc)
    target = folder / name
    try:
        if cache_guard.verified(folder, target):  # built here by this user, bytes unchanged since
            try:
                return _external(fns, target)
            except RuntimeError:  # recorded but not loadable here (another machine's build): rebuild
                pass
        digest = compile_library(source, target, cc)
        if not cache_guard.record(folder, target, digest) or not cache_guard.verified(folder, target):
            return None
        return _external(fns, target)
    except (OSError, RuntimeError, subprocess.SubprocessError):
        return None  # no usable compiler or cache: the virtual machine serves, as without one


def reset() -> None:
    """Forget the blocks loaded in this process (after changing ``OPTIGRIP_NATIVE``, ``OPTIGRIP_CC`` or
    ``OPTIGRIP_CACHE``) and the cache warnings given; the disk cache stays."""
    _load.cache_clear()
    cache_guard.reset_warnings()


def block(nlp: SymbolicNLP) -> Block | None:
    """The compiled block of ``nlp``'s structure (compiled on first use per machine), or None."""
    return _load(nlp)


def available(nlp: SymbolicNLP) -> bool:
    """Whether stacked batches of ``nlp`` run on compiled derivatives here."""
    return block(nlp) is not None


def stacked_options(nlp: SymbolicNLP, k: int) -> dict:
    """``nlpsol`` options that give a K-block stacked NLP its derivatives from the compiled block: each
    function maps the block over the K columns and lays the results out block-diagonally (the stacked
    variables are block after block, as :func:`optigrip.formulations.backend.solve_stacked` orders them).
    Empty when no compiled block is available."""
    blk = block(nlp)
    if blk is None:
        return {}
    nx, npar, ng = nlp.nx, nlp.np, nlp.ng
    X, P = ca.MX.sym("x", nx * k), ca.MX.sym("p", npar * k)
    Xm, Pm = ca.reshape(X, nx, k), ca.reshape(P, npar, k)
    f, grad = blk.grad_f.map(k)(Xm, Pm)
    grad_f = ca.Function("nlp_grad_f", [X, P], [ca.sum2(f), ca.vec(grad)], ["x", "p"], ["f", "grad_f_x"])
    g, jac = blk.jac_g.map(k)(Xm, Pm)
    jac_g = ca.Function("nlp_jac_g", [X, P], [ca.vec(g), ca.diagcat(*ca.horzsplit(jac, nx))],
                        ["x", "p"], ["g", "jac_g_x"])
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng * k)
    hess = blk.hess.map(k, [False, False, True, False], [False])(Xm, Pm, lam_f, ca.reshape(lam_g, ng, k))
    hess_lag = ca.Function("nlp_hess_l", [X, P, lam_f, lam_g], [ca.diagcat(*ca.horzsplit(hess, nx))],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    return {"grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag}
