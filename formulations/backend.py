"""Solver backend: compiles each NLP structure once per solver plugin (:mod:`.plugins`), solves instances
by parameters, stacks many instances of one structure into one Ipopt problem, and runs a structure's
ordered attempts. Statuses are :class:`~.plugins.Termination` values (``optimal`` only when converged)."""
from __future__ import annotations

import json
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from optigrip.formulations import native as native_code
from optigrip.formulations import plugins
from optigrip.formulations.epigraph import SymbolicNLP
from optigrip.formulations.plugins import Termination, merge_options
from optigrip.formulations.settings import DEFAULT_SOLVER
from optigrip.models.errors import InputError


def available_solvers() -> tuple[str, ...]:
    """The solver plugins that load on this machine, in registration order (:mod:`.plugins`)."""
    return plugins.available_solvers()


def check_solver(name: str) -> str:
    """Return ``name`` if it is an available plugin, else raise :class:`InputError` listing them."""
    return plugins.plugin(name).name


def stacks(solver: str) -> bool:
    """Whether many instances of one structure may be solved as one stacked problem with ``solver``
    (measured: Ipopt yes, 9.6x on force-closure candidates; the SQP plugins and SLSQP no)."""
    return plugins.plugin(solver).stacks


def _probe(solver: str, options: Mapping[str, Any]) -> None:
    x = ca.SX.sym("x")
    p = plugins.plugin(solver)
    p.check_options(options)  # never a solver call with an option the allow-list has not accepted
    fn = ca.nlpsol("optigrip_option_probe", solver, {"x": x, "f": (x - 1) ** 2, "g": x},
                   merge_options(p.defaults, options))
    fn(x0=0, lbg=-10, ubg=10)


def check_options(solver: str, options: Mapping[str, Any]) -> None:
    """Raise :class:`InputError` (key ``solver.options...``) if ``options`` are not allowed or refused.

    First the plugin's allow-list (:meth:`~.plugins.Plugin.check_options`: names, types, ranges; no
    option that compiles code or names a file or library); only options it accepts go on to the probe.
    CasADi refuses unknown or mistyped options when the solver is built; Ipopt refuses its own only
    when it is first called.  Both show on a one-variable probe NLP, which is built and solved with
    and without the user's options: only an error that the options alone cause is theirs.  Plugins
    may print while probed; callers silence stdout.
    """
    plugins.plugin(solver).check_options(options)
    if not options or not plugins.plugin(solver).casadi:
        return
    try:
        _probe(solver, options)
        return
    except InputError:
        raise
    except Exception as exc:  # any refusal, whatever its type, is checked against the defaults below
        error = exc
    try:
        _probe(solver, {})
    except Exception:  # the plugin cannot solve the probe at all: leave it to the real solve
        return
    lines = [re.sub(r"^.*?\.cpp:\d+:\s*", "", ln).strip() for ln in str(error).splitlines()]
    useful = [ln for ln in lines if ln and not ln.startswith(("Error calling", "Error in Function"))]
    reason = next((ln for ln in reversed(useful) if re.search(r"option|illegal|mismatch", ln, re.I)),
                  useful[0] if useful else type(error).__name__)
    raise InputError(f"{solver} refuses these options: {reason.rstrip('.')}; see the plugin's option list "
                     f"(casadi.nlpsol docs, or Ipopt's options reference)", key="solver.options")


def map_status(solver: str, stats: Mapping[str, Any]) -> Termination:
    """A plugin's raw stats in optigrip's words (:class:`~.plugins.Termination`, a ``StrEnum``)."""
    return plugins.plugin(solver).termination(stats)


@dataclass(frozen=True)
class Instance:
    """Numbers for one solve of a compiled structure."""

    p: np.ndarray
    x0: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray


@dataclass(frozen=True)
class Solution:
    """What a solver returned, with its status mapped to the small vocabulary."""

    x: np.ndarray
    f: float
    g: np.ndarray
    status: Termination  #: a plain string of one is converted
    raw_status: str
    iterations: int
    seconds: float
    solver: str
    extra: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if type(self.status) is not Termination:
            object.__setattr__(self, "status", Termination(self.status))

    @property
    def ok(self) -> bool:
        return self.status == Termination.OPTIMAL




class _Cache:
    """Compiled solvers keyed by (structure, plugin, options); counts builds so tests can see reuse."""

    def __init__(self):
        self._solvers: dict[tuple, ca.Function] = {}
        self.builds = 0

    def get(self, nlp: SymbolicNLP, solver: str, options: Mapping[str, Any]) -> ca.Function:
        key = (nlp.key, solver, json.dumps(options, sort_keys=True, default=str))
        fn = self._solvers.get(key)
        if fn is None:
            fn = build_solver(nlp, solver, options)
            self._solvers[key] = fn
            self.builds += 1
        return fn

    def clear(self) -> None:
        self._solvers.clear()


CACHE = _Cache()


def build_solver(nlp: SymbolicNLP, solver: str = DEFAULT_SOLVER, options: Mapping[str, Any] | None = None
                 ) -> ca.Function:
    """Compile ``nlp`` with ``solver`` (no caching: the benchmark's rebuild baseline uses this)."""
    return plugins.plugin(solver).build(nlp, options)


def compiled(nlp: SymbolicNLP, solver: str = DEFAULT_SOLVER, options: Mapping[str, Any] | None = None
             ) -> ca.Function:
    """The cached solver for ``nlp``'s structure, built on first use."""
    return CACHE.get(nlp, solver, dict(options or {}))


def run(fn: ca.Function, nlp: SymbolicNLP, inst: Instance, solver: str) -> Solution:
    """Solve one instance with an already compiled solver function."""
    t0 = time.perf_counter()
    try:
        out = fn(x0=inst.x0, p=inst.p, lbx=inst.lbx, ubx=inst.ubx, lbg=nlp.lbg, ubg=nlp.ubg)
        stats = fn.stats()
        error = None
    except RuntimeError as exc:  # a plugin that throws instead of returning a status
        out, stats, error = None, {"return_status": f"error: {exc}".splitlines()[0][:200]}, exc
    seconds = time.perf_counter() - t0
    if out is None:
        nan = np.full(nlp.nx, np.nan)
        return Solution(nan, float("nan"), np.full(nlp.ng, np.nan), "failed", stats["return_status"], 0,
                        seconds, solver, {"error": str(error)})
    x = np.asarray(out["x"]).ravel()
    g = np.asarray(out["g"]).ravel()
    status = map_status(solver, stats)
    if status == "optimal" and not np.all(np.isfinite(x)):
        status = "failed"
    return Solution(x=x, f=float(out["f"]), g=g, status=status, raw_status=str(stats.get("return_status", "")),
                    iterations=int(stats.get("iter_count", stats.get("n_iter", 0)) or 0), seconds=seconds,
                    solver=solver, extra={"lam_g": np.asarray(out["lam_g"]).ravel()})


def solve_attempts(nlp: SymbolicNLP, inst: Instance, attempts) -> Solution:
    """Run a structure's ordered attempts (:class:`~.plugins.Attempt`) until one is optimal; the answer
    names every plugin tried, in its raw status, and counts all their iterations and time."""
    tried: list[Solution] = []
    for attempt in attempts:
        sol = solve(nlp, inst, attempt.solver, attempt.options)
        tried.append(sol)
        if sol.ok:
            break
    if len(tried) == 1:
        return tried[0]
    chain = " -> ".join(f"{s.solver}: {s.raw_status}" for s in tried)
    return replace(tried[-1], raw_status=chain, iterations=sum(s.iterations for s in tried),
                   seconds=sum(s.seconds for s in tried))


def solve(nlp: SymbolicNLP, inst: Instance, solver: str = DEFAULT_SOLVER,
          options: Mapping[str, Any] | None = None) -> Solution:
    """Solve one instance of ``nlp``'s structure, compiling only on first use of the structure."""
    return run(compiled(nlp, solver, options), nlp, inst, solver)


# --- stacked batches ------------------------------------------------------------------------------------

#: Instances per stacked Ipopt solve: the prototype's best K was 50–100; here a rare hard block that
#: stalls its batch costs K single re-solves, and K = 25 measured best on the shared machine.
STACK_K = 25
#: Ipopt iterations allowed to a whole batch: one hard block must not stall the others.
STACK_MAX_ITER = 50
#: Ipopt options of the stacked solve (measured on force-closure candidates, K = 10...100, same optima to
#: 1e-7): no mandatory iterative-refinement step (Ipopt still refines when the residual ratio asks for it:
#: the same iterates, one backsolve fewer per step), and the constraint multipliers started at 0 rather
#: than at a least-squares estimate (one factorisation fewer per batch, 1-7 % fewer iterations in total),
#: and the batch stopped at Ipopt's ``tol`` 5e-8 rather than 1e-8.  A batch's error is the worst of its
#: blocks', and the slowest blocks are degenerate ones (a single active face leaves the fourth finger's
#: fraction free, so the optimum is a segment) whose last digits Ipopt polishes along that segment for
#: many iterations while ε moves by < 1e-7; stopping there cuts 7-11 % of the iterations (force-closure
#: candidates, K = 25 and 50, same optima as single solves to 1.8e-8).  Every block is still checked on
#: its own against ``BLOCK_TOL`` and the search scores the exact ε at the returned fractions.
STACK_IPOPT = {"min_refinement_steps": 0, "constr_mult_init_max": 0.0, "tol": 5e-8}
#: A batch with fewer real instances than this is solved one by one (padding would cost more).
STACK_MIN = 8
#: A block passes its own check when its scaled KKT residuals are below this (Ipopt's tol is 1e-8).
BLOCK_TOL = 1e-6
_S_MAX = 100.0  # Ipopt's s_max in its scaled dual and complementarity errors


@dataclass(frozen=True)
class _Stacked:
    """One compiled block-diagonal solver for K instances of a structure, and its per-block KKT map;
    ``native``: its derivatives run as compiled code (:mod:`.native`), not on CasADi's virtual machine."""

    solver: ca.Function
    kkt: ca.Function
    k: int
    native: bool = False


def build_stacked(nlp: SymbolicNLP, k: int, options: Mapping[str, Any], native: bool = True) -> _Stacked:
    """K copies of ``nlp`` side by side (``Function.map``), objective the sum of the blocks (no caching:
    :func:`compiled_stack` caches).  With ``native`` (and a C compiler) the derivatives Ipopt calls
    every iteration are the compiled block's (:mod:`.native`)."""
    # common subexpressions merged once per block: the derivatives Ipopt calls every iteration evaluate
    # fewer operations (the same ones, so the same numbers)
    one = ca.Function("block", [nlp.x, nlp.p], [ca.cse(nlp.f), ca.cse(nlp.g)])
    X, P = ca.SX.sym("X", nlp.nx, k), ca.SX.sym("P", nlp.np, k)
    f, g = one.map(k)(X, P)
    ipopt = plugins.plugin("ipopt")
    ipopt.check_options(options)  # the caller's options; the derivatives below are optigrip's own
    capped = merge_options(ipopt.defaults, {"ipopt": {"max_iter": STACK_MAX_ITER, **STACK_IPOPT}})
    opts = merge_options(capped, options)
    opts.setdefault("expand", True)
    opts.setdefault("calc_lam_p", False)  # the multipliers of the parameters are never read: skip them
    derivatives = native_code.stacked_options(nlp, k) if native else {}
    for name, fn in derivatives.items():
        opts.setdefault(name, fn)
    solver = ca.nlpsol(plugins.function_name(f"{nlp.key}_stack{k}", "ipopt"), "ipopt",
                       {"x": ca.vec(X), "p": ca.vec(P), "f": ca.sum2(f), "g": ca.vec(g)}, opts)
    lam_g, lam_x = ca.SX.sym("lam_g", nlp.ng), ca.SX.sym("lam_x", nlp.nx)
    lag = nlp.f + ca.dot(lam_g, nlp.g) + ca.dot(lam_x, nlp.x)
    kkt = ca.Function("kkt", [nlp.x, nlp.p, lam_g, lam_x], [ca.gradient(lag, nlp.x), nlp.f]).map(k)
    return _Stacked(solver, kkt, k, bool(derivatives))


def compiled_stack(nlp: SymbolicNLP, k: int = STACK_K, options: Mapping[str, Any] | None = None,
                   native: bool = True) -> _Stacked:
    """The cached stacked solver for ``(structure, K)``; counts as one build in ``CACHE.builds``."""
    options = dict(options or {})
    key = (nlp.key, f"ipopt-stack{k}{'' if native else '-vm'}", json.dumps(options, sort_keys=True, default=str))
    fn = CACHE._solvers.get(key)
    if fn is None:
        fn = build_stacked(nlp, k, options, native)
        CACHE._solvers[key] = fn
        CACHE.builds += 1
    return fn


def block_residuals(nlp: SymbolicNLP, x, g, lam_g, lam_x, lbx, ubx, stat) -> dict[str, np.ndarray]:
    """Per-block KKT errors (K,) from one batch's arrays (nx/ng, K), scaled as Ipopt scales them.

    ``primal``: bound and constraint violation; ``dual``: ``‖∇f + J_gᵀλ_g + λ_x‖∞ / s_d`` with
    ``s_d = max(s_max, ‖(λ_g, λ_x)‖₁ / (m + n)) / s_max``; ``compl``: ``max |λ (c − bound)|`` over the
    active sides of constraints and bounds, divided by ``s_c = max(s_max, ‖λ_x‖₁ / n) / s_max``.
    """
    lbg, ubg = nlp.lbg[:, None], nlp.ubg[:, None]
    viol = np.maximum.reduce([np.zeros_like(g), g - ubg, lbg - g])
    bviol = np.maximum.reduce([np.zeros_like(x), x - ubx, lbx - x])
    primal = np.maximum(viol.max(0, initial=0.0), bviol.max(0, initial=0.0))
    m, n = nlp.ng, nlp.nx
    s_d = np.maximum(_S_MAX, (np.abs(lam_g).sum(0) + np.abs(lam_x).sum(0)) / (m + n)) / _S_MAX
    s_c = np.maximum(_S_MAX, np.abs(lam_x).sum(0) / n) / _S_MAX
    dual = np.abs(stat).max(0) / s_d
    with np.errstate(invalid="ignore"):
        cg = np.where(lam_g > 0, lam_g * np.where(np.isfinite(ubg), ubg - g, 0.0),
                      -lam_g * np.where(np.isfinite(lbg), g - lbg, 0.0))
        cx = np.where(lam_x > 0, lam_x * np.where(np.isfinite(ubx), ubx - x, 0.0),
                      -lam_x * np.where(np.isfinite(lbx), x - lbx, 0.0))
    compl = np.maximum(np.abs(cg).max(0, initial=0.0), np.abs(cx).max(0, initial=0.0)) / s_c
    return {"primal": primal, "dual": dual, "compl": compl}


def _resolve_alone(nlp: SymbolicNLP, inst: Instance, x_batch: np.ndarray, fallback: str) -> Solution:
    """A block that failed its check, solved alone: first warm-started from the batch's point (most blocks
    of a stalled batch are nearly converged), then from its own start if that fails."""
    if np.all(np.isfinite(x_batch)):
        warm = solve(nlp, replace(inst, x0=np.clip(x_batch, inst.lbx, inst.ubx)), fallback)
        if warm.ok:
            return replace(warm, extra={**warm.extra, "route": "single-warm"})
    sol = solve(nlp, inst, fallback)
    return replace(sol, extra={**sol.extra, "route": "single"})


def solve_stacked(nlp: SymbolicNLP, instances, k: int = STACK_K, options: Mapping[str, Any] | None = None,
                  tol: float = BLOCK_TOL, fallback: str = DEFAULT_SOLVER, native: bool = True) -> list[Solution]:
    """Solve many instances of one structure through stacked Ipopt batches of ``k`` blocks.

    Every block is checked on its own afterwards (finite x and the residuals of
    :func:`block_residuals`, relative to the block's own variable scale); a block that fails is re-solved
    alone with :func:`solve` (``fallback`` solver, the normal route), so the answer never rests on the
    batch's joint convergence.  A short last batch is padded with copies of its last instance; one
    shorter than ``STACK_MIN`` is solved one by one.
    Each returned :class:`Solution` says in ``extra["route"]`` whether it is ``stacked``, ``single-warm``
    (re-solved alone from the batch's point) or ``single``.  ``native=False`` keeps the derivatives on
    CasADi's virtual machine even where a compiled block is available (:mod:`.native`).
    """
    instances = list(instances)
    out: list[Solution] = []
    if not instances:
        return out
    st = compiled_stack(nlp, k, options, native)
    lbg, ubg = np.tile(nlp.lbg, k), np.tile(nlp.ubg, k)  # the same for every batch

    def alone(chunk):
        return [replace(sol, extra={**sol.extra, "route": "single"})
                for sol in (solve(nlp, i, fallback) for i in chunk)]

    for start in range(0, len(instances), k):
        chunk = instances[start:start + k]
        if len(chunk) < min(STACK_MIN, k):
            out.extend(alone(chunk))
            continue
        pad = chunk + [chunk[-1]] * (k - len(chunk))
        # one concatenation per input: block b's entries are contiguous (column-major (rows, k) layout)
        x0, p, lbx, ubx = (np.concatenate([getattr(i, name) for i in pad]) for name in ("x0", "p", "lbx", "ubx"))
        t0 = time.perf_counter()
        try:
            res = st.solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
            stats = st.solver.stats()
        except RuntimeError:
            res, stats = None, {}
        seconds = (time.perf_counter() - t0) / len(chunk)
        if res is None:
            out.extend(alone(chunk))
            continue
        x, g, lam_g, lam_x = (np.asarray(res[name]).reshape(k, rows).T for name, rows in
                              (("x", nlp.nx), ("g", nlp.ng), ("lam_g", nlp.ng), ("lam_x", nlp.nx)))
        lbx2, ubx2 = lbx.reshape(k, nlp.nx).T, ubx.reshape(k, nlp.nx).T
        stat, fb = (np.asarray(v) for v in st.kkt(x, p.reshape(k, nlp.np).T, lam_g, lam_x))
        err = block_residuals(nlp, x, g, lam_g, lam_x, lbx2, ubx2, stat)
        bound = tol * (1.0 + np.abs(np.where(np.isfinite(x), x, 0.0)).max(0))
        good = (np.all(np.isfinite(x), axis=0) & (err["primal"] <= bound) & (err["dual"] <= bound)
                & (err["compl"] <= bound))
        iters = int(stats.get("iter_count", 0))
        raw = str(stats.get("return_status", ""))
        xs, gs, ls, fs = x.T.copy(), g.T.copy(), lam_g.T.copy(), fb[0].tolist()  # rows: one block each
        for b, inst in enumerate(chunk):
            if good[b]:
                out.append(Solution(xs[b], fs[b], gs[b], "optimal", raw, iters, seconds, "ipopt",
                                    {"lam_g": ls[b], "route": "stacked"}))
            else:
                out.append(_resolve_alone(nlp, inst, xs[b], fallback))
    return out
