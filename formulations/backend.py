"""Solver backend: a registry of CasADi NLP plugins, one compiled ``nlpsol`` per structure, and one
small status vocabulary (optimal / infeasible / failed)."""
from __future__ import annotations

import json
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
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
