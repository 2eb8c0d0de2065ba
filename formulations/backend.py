"""Solver backend: a registry of CasADi NLP plugins, one compiled ``nlpsol`` per structure, and one
small status vocabulary (optimal / infeasible / failed)."""
from __future__ import annotations

import json
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np
from optigrip.formulations.epigraph import SymbolicNLP
from optigrip.models.errors import InputError

_QUIET_QP = {"printLevel": "none"}

#: Default options per plugin: silent, and sensible for small dense NLPs.
PLUGIN_DEFAULTS: dict[str, dict[str, Any]] = {
    "ipopt": {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes"}},
    "sqpmethod": {"print_time": False, "print_header": False, "print_iteration": False, "print_status": False,
                  "qpsol": "qrqp", "qpsol_options": {"print_iter": False, "print_header": False,
                                                     "error_on_fail": False}, "error_on_fail": False},
    "feasiblesqpmethod": {"print_time": False, "print_header": False, "print_iteration": False,
                          "print_status": False, "qpsol": "qrqp",
                          "qpsol_options": {"print_iter": False, "print_header": False, "error_on_fail": False},
                          "error_on_fail": False},
    "blocksqp": {"print_time": False, "print_header": False, "print_iteration": False, "qpsol": "qpoases",
                 "error_on_fail": False},
    "bonmin": {"print_time": False, "bonmin": {"print_level": 0, "bb_log_level": 0, "nlp_log_level": 0,
                                               "sb": "yes"}},
    # "auto" structure detection needs a per-problem 'equality' option and fails to build without it
    "fatrop": {"print_time": False, "structure_detection": "none", "fatrop": {"print_level": 0}},
    "sleqp": {"print_time": False},
    "uno": {"print_time": False, "uno": {"logger": "SILENT"}},
    "alpaqa": {"print_time": False},
    "scpgen": {"print_time": False, "print_header": False, "qpsol": "qrqp"},
}

#: Plugins worth listing; ``available_solvers`` keeps those whose library loads here.
KNOWN_PLUGINS = ("ipopt", "sqpmethod", "feasiblesqpmethod", "blocksqp", "sleqp", "uno", "fatrop", "bonmin",
                 "alpaqa", "knitro", "snopt", "worhp", "madnlp", "scpgen")

DEFAULT_SOLVER = "ipopt"


def _loads(name: str) -> bool:
    try:
        return bool(ca.has_nlpsol(name))
    except Exception:  # a plugin whose shared library is broken raises instead of returning False
        return False


#: Non-CasADi baselines on the same symbolic formulation.
PY_PLUGINS = ("slsqp",)

_AVAILABLE = tuple(name for name in KNOWN_PLUGINS if _loads(name)) + PY_PLUGINS


def available_solvers() -> tuple[str, ...]:
    """CasADi NLP plugins that load on this machine, in the registry's order."""
    return _AVAILABLE


def check_solver(name: str) -> str:
    """Return ``name`` if it is an available plugin, else raise :class:`InputError` listing them."""
    if name in _AVAILABLE or _loads(name):
        return name
    raise InputError(f"unknown or unavailable NLP solver {name!r}; available here: {', '.join(_AVAILABLE)}",
                     key="solver.name")


def _probe(solver: str, options: Mapping[str, Any]) -> None:
    x = ca.SX.sym("x")
    opts = _merge(PLUGIN_DEFAULTS.get(solver, {"print_time": False}), options)
    fn = ca.nlpsol("optigrip_option_probe", solver, {"x": x, "f": (x - 1) ** 2, "g": x}, opts)
    fn(x0=0, lbg=-10, ubg=10)


def check_options(solver: str, options: Mapping[str, Any]) -> None:
    """Raise :class:`InputError` (key ``solver.options``) if ``options`` are refused by the plugin.

    CasADi refuses unknown or mistyped options when the solver is built; Ipopt refuses its own only
    when it is first called.  Both show on a one-variable probe NLP, which is built and solved with
    and without the user's options: only an error that the options alone cause is theirs.  Plugins
    may print while probed; callers silence stdout.
    """
    if not options or solver in PY_PLUGINS:
        return
    try:
        _probe(solver, options)
        return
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


def map_status(solver: str, stats: Mapping[str, Any]) -> str:
    """Map a plugin's raw return status to ``optimal`` / ``infeasible`` / ``failed``."""
    raw = str(stats.get("return_status", "")).lower()
    if "infeasib" in raw:
        return "infeasible"
    if stats.get("success", False) or raw in ("solve_succeeded", "solved_to_acceptable_level"):
        return "optimal"
    return "failed"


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
    status: str
    raw_status: str
    iterations: int
    seconds: float
    solver: str
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "optimal"


def _merge(base: Mapping, over: Mapping) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, Mapping) and isinstance(out.get(k), Mapping) else v
    return out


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
    check_solver(solver)
    if solver == "slsqp":
        from optigrip.formulations.scipy_backend import SlsqpFunction
        return SlsqpFunction(nlp, options or {})
    opts = _merge(PLUGIN_DEFAULTS.get(solver, {"print_time": False}), options or {})
    opts.setdefault("expand", True)
    return ca.nlpsol(_function_name(nlp.key, solver), solver, nlp.as_dict(), opts)


def _function_name(key: str, solver: str) -> str:
    """A valid CasADi function name (letters, digits, single underscores) for a structure key."""
    name = re.sub(r"[^A-Za-z0-9]+", "_", f"nlp_{key}_{solver}").strip("_")
    return re.sub(r"_+", "_", name)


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
#: A batch with fewer real instances than this is solved one by one (padding would cost more).
STACK_MIN = 8
#: A block passes its own check when its scaled KKT residuals are below this (Ipopt's tol is 1e-8).
BLOCK_TOL = 1e-6
_S_MAX = 100.0  # Ipopt's s_max in its scaled dual and complementarity errors


@dataclass(frozen=True)
class _Stacked:
    """One compiled block-diagonal solver for K instances of a structure, and its per-block KKT map."""

    solver: ca.Function
    kkt: ca.Function
    k: int


def _build_stacked(nlp: SymbolicNLP, k: int, options: Mapping[str, Any]) -> _Stacked:
    """K copies of ``nlp`` side by side (``Function.map``), objective the sum of the blocks."""
    one = ca.Function("block", [nlp.x, nlp.p], [nlp.f, nlp.g])
    X, P = ca.SX.sym("X", nlp.nx, k), ca.SX.sym("P", nlp.np, k)
    f, g = one.map(k)(X, P)
    opts = _merge(_merge(PLUGIN_DEFAULTS["ipopt"], {"ipopt": {"max_iter": STACK_MAX_ITER}}), options)
    opts.setdefault("expand", True)
    solver = ca.nlpsol(_function_name(f"{nlp.key}_stack{k}", "ipopt"), "ipopt",
                       {"x": ca.vec(X), "p": ca.vec(P), "f": ca.sum2(f), "g": ca.vec(g)}, opts)
    lam_g, lam_x = ca.SX.sym("lam_g", nlp.ng), ca.SX.sym("lam_x", nlp.nx)
    lag = nlp.f + ca.dot(lam_g, nlp.g) + ca.dot(lam_x, nlp.x)
    kkt = ca.Function("kkt", [nlp.x, nlp.p, lam_g, lam_x], [ca.gradient(lag, nlp.x), nlp.f]).map(k)
    return _Stacked(solver, kkt, k)


def compiled_stack(nlp: SymbolicNLP, k: int = STACK_K, options: Mapping[str, Any] | None = None) -> _Stacked:
    """The cached stacked solver for ``(structure, K)``; counts as one build in ``CACHE.builds``."""
    options = dict(options or {})
    key = (nlp.key, f"ipopt-stack{k}", json.dumps(options, sort_keys=True, default=str))
    fn = CACHE._solvers.get(key)
    if fn is None:
        fn = _build_stacked(nlp, k, options)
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
                  tol: float = BLOCK_TOL, fallback: str = DEFAULT_SOLVER) -> list[Solution]:
    """Solve many instances of one structure through stacked Ipopt batches of ``k`` blocks.

    Every block is checked on its own afterwards (finite x and the residuals of
    :func:`block_residuals`, relative to the block's own variable scale); a block that fails is re-solved
    alone with :func:`solve` (``fallback`` solver, the normal route), so the answer never rests on the
    batch's joint convergence.  A short last batch is padded with copies of its last instance; one
    shorter than ``STACK_MIN`` is solved one by one.
    Each returned :class:`Solution` says in ``extra["route"]`` whether it is ``stacked``, ``single-warm``
    (re-solved alone from the batch's point) or ``single``.
    """
    instances = list(instances)
    out: list[Solution] = []
    if not instances:
        return out
    st = compiled_stack(nlp, k, options)
    for start in range(0, len(instances), k):
        chunk = instances[start:start + k]
        if len(chunk) < min(STACK_MIN, k):
            out.extend(replace(sol, extra={**sol.extra, "route": "single"})
                       for sol in (solve(nlp, inst, fallback) for inst in chunk))
            continue
        pad = chunk + [chunk[-1]] * (k - len(chunk))
        col = lambda name: np.column_stack([getattr(i, name) for i in pad])  # noqa: E731
        lbx, ubx = col("lbx"), col("ubx")
        t0 = time.perf_counter()
        try:
            res = st.solver(x0=col("x0").ravel(order="F"), p=col("p").ravel(order="F"),
                            lbx=lbx.ravel(order="F"), ubx=ubx.ravel(order="F"),
                            lbg=np.tile(nlp.lbg, k), ubg=np.tile(nlp.ubg, k))
            stats = st.solver.stats()
        except RuntimeError:
            res, stats = None, {}
        seconds = (time.perf_counter() - t0) / len(chunk)
        if res is None:
            out.extend(replace(sol, extra={**sol.extra, "route": "single"})
                       for sol in (solve(nlp, inst, fallback) for inst in chunk))
            continue
        shape = lambda v, rows: np.asarray(v).reshape(rows, k, order="F")  # noqa: E731
        x, g = shape(res["x"], nlp.nx), shape(res["g"], nlp.ng)
        lam_g, lam_x = shape(res["lam_g"], nlp.ng), shape(res["lam_x"], nlp.nx)
        stat, fb = (np.asarray(v) for v in st.kkt(x, col("p"), lam_g, lam_x))
        err = block_residuals(nlp, x, g, lam_g, lam_x, lbx, ubx, stat)
        scale = 1.0 + np.abs(np.where(np.isfinite(x), x, 0.0)).max(0)
        good = (np.all(np.isfinite(x), axis=0) & (err["primal"] <= tol * scale) & (err["dual"] <= tol * scale)
                & (err["compl"] <= tol * scale))
        iters = int(stats.get("iter_count", 0))
        raw = str(stats.get("return_status", ""))
        for b, inst in enumerate(chunk):
            if good[b]:
                out.append(Solution(x[:, b].copy(), float(fb[0, b]), g[:, b].copy(), "optimal", raw, iters,
                                    seconds, "ipopt", {"lam_g": lam_g[:, b].copy(), "route": "stacked"}))
            else:
                out.append(_resolve_alone(nlp, inst, x[:, b], fallback))
    return out
