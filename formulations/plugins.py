"""Solver plugins: one object per NLP solver, registered by name, each with its defaults, its
availability test, how it builds a solver for a structure, and an explicit status map.

The status vocabulary (:class:`Termination`) separates what a solver may claim:

- ``optimal``: converged to the solver's own tolerances (a local optimum; the families' independent
  checks say whether it is the global one);
- ``acceptable``: stopped at a point that met only relaxed tolerances — *not* reported as optimal;
- ``locally_infeasible``: the solver converged to a point of minimal infeasibility. An NLP solver never
  proves infeasibility; a proven infeasibility comes from a family's own certificate (an LP, a closed
  form), never from here;
- ``iteration_limit``, ``failed``: anything else, the raw status kept beside it.

Families never branch on solver names: a structure declares ordered :class:`Attempt` s (plugin and
options) and :func:`optigrip.formulations.backend.solve_attempts` runs them until one is optimal.
"""
from __future__ import annotations

import importlib
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from importlib import metadata
from typing import Any

from optigrip.formulations import option_rules
from optigrip.models.errors import InputError


class Termination(StrEnum):
    """Why a solver stopped, in optigrip's words (see the module docstring)."""

    OPTIMAL = "optimal"
    ACCEPTABLE = "acceptable"
    LOCALLY_INFEASIBLE = "locally_infeasible"
    ITERATION_LIMIT = "iteration_limit"
    FAILED = "failed"


def merge_options(base: Mapping, over: Mapping) -> dict:
    """``base`` updated by ``over``, nested option groups (``{"ipopt": {...}}``) merged key by key."""
    out = dict(base)
    for k, v in over.items():
        out[k] = merge_options(out[k], v) if isinstance(v, Mapping) and isinstance(out.get(k), Mapping) else v
    return out


@dataclass(frozen=True)
class Plugin:
    """An NLP solver optigrip can call.

    Attributes
    ----------
    name
        The name users give (``solver: {name: ...}``, ``--solver``).
    defaults
        Options merged under the user's (silent output, sensible settings for small dense NLPs).
    status_map
        Raw return status (lower case) -> :class:`Termination`; a status not listed is ``failed`` (its raw
        text kept in the solution), unless the solver's own ``success`` flag is set — never a guess from
        the wording.
    casadi
        True for a CasADi ``nlpsol`` plugin; False for a Python baseline built by ``factory``.
    factory
        For non-CasADi plugins: ``factory(nlp, options)`` returning a callable with ``nlpsol``'s interface.
    stacks
        Whether many instances of one structure are best solved as one stacked problem (Ipopt: its
        per-call set-up dominates small NLPs; one barrier over a block-diagonal problem amortises it).
    allowed
        The options a problem file, the API or the CLI may set (name -> rule of
        :mod:`.option_rules`); nothing else reaches the solver (:meth:`check_options`).
    applies_to
        The problem kinds the plugin is fit for (None: every kind); ``optigrip compare`` runs a plugin by
        default only where it applies (:meth:`skip_reason`), a plugin named with ``--solvers`` always.
    not_applicable
        Why it does not apply outside :attr:`applies_to` (shown beside the skipped plugin).
    """

    name: str
    defaults: Mapping[str, Any] = field(default_factory=dict)
    status_map: Mapping[str, Termination] = field(default_factory=dict)
    casadi: bool = True
    factory: Callable[..., Any] | None = None
    stacks: bool = False
    package: str = "casadi"  #: the distribution that provides the plugin (its version is the plugin's)
    allowed: Mapping[str, Any] = field(default_factory=lambda: dict(option_rules.COMMON))
    applies_to: frozenset[str] | None = None
    not_applicable: str = ""

    def skip_reason(self, kind: str) -> str | None:
        """None when the plugin applies to problems of ``kind``, else why it is not run on them by default."""
        if self.applies_to is not None and kind not in self.applies_to:
            return self.not_applicable or f"{self.name} is not declared for {kind} problems"
        return None

    def check_options(self, options: Mapping[str, Any], key: str = "solver.options") -> None:
        """Raise :class:`InputError` naming the option's key unless every option is in :attr:`allowed`
        with an allowed value; called before any solver sees the options."""
        option_rules.check_group(self.name, self.allowed, options, key)

    def available(self) -> bool:
        """Whether the plugin loads on this machine."""
        return self.unavailable_reason() is None

    def unavailable_reason(self) -> str | None:
        """None when the plugin loads on this machine, else why not, in words a user can act on."""
        if not self.casadi:
            try:
                importlib.import_module(self.package)
            except ImportError as exc:
                return f"{self.package} does not import ({exc}); install it to use {self.name}"
            return None
        import casadi as ca

        try:
            if ca.has_nlpsol(self.name):
                return None
            return (f"CasADi {ca.__version__} has no loadable nlpsol plugin {self.name!r} (its plugin library "
                    f"or the solver it wraps is not installed)")
        except Exception as exc:  # a plugin whose shared library is broken raises instead of returning False
            first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
            return f"CasADi's {self.name!r} plugin fails to load: {first[:200]}"

    def version(self) -> str | None:
        """The installed version of :attr:`package` (CasADi's, for its plugins), None when not installed."""
        try:
            return metadata.version(self.package)
        except metadata.PackageNotFoundError:
            return None

    def build(self, nlp, options: Mapping[str, Any] | None = None):
        """A compiled solver for ``nlp``'s structure (the caller caches it); ``options`` (the user's and a
        family's tuned ones, over :attr:`defaults`) pass :meth:`check_options` first."""
        self.check_options(options or {})
        opts = merge_options(self.defaults, options or {})
        if not self.casadi:
            return self.factory(nlp, opts)
        import casadi as ca

        opts.setdefault("expand", True)
        return ca.nlpsol(function_name(nlp.key, self.name), self.name, nlp.as_dict(), opts)

    def termination(self, stats: Mapping[str, Any]) -> Termination:
        """Map a solver's raw stats to a :class:`Termination`."""
        raw = str(stats.get("return_status", "")).strip().lower()
        if raw in self.status_map:
            return self.status_map[raw]
        return Termination.OPTIMAL if stats.get("success", False) else Termination.FAILED


def function_name(key: str, solver: str) -> str:
    """A valid CasADi function name (letters, digits, single underscores) for a structure key."""
    name = re.sub(r"[^A-Za-z0-9]+", "_", f"nlp_{key}_{solver}").strip("_")
    return re.sub(r"_+", "_", name)


_T = Termination
_IPOPT_STATUS = {
    "solve_succeeded": _T.OPTIMAL,
    "solved_to_acceptable_level": _T.ACCEPTABLE,
    "infeasible_problem_detected": _T.LOCALLY_INFEASIBLE,
    "maximum_iterations_exceeded": _T.ITERATION_LIMIT,
    "maximum_cputime_exceeded": _T.ITERATION_LIMIT,
    "search_direction_becomes_too_small": _T.FAILED,
    "restoration_failed": _T.FAILED,
    "error_in_step_computation": _T.FAILED,
    "diverging_iterates": _T.FAILED,
    "user_requested_stop": _T.FAILED,
    "invalid_number_detected": _T.FAILED,
    "not_enough_degrees_of_freedom": _T.FAILED,
    "invalid_option": _T.FAILED,
}
_SQP_STATUS = {
    "solve_succeeded": _T.OPTIMAL,
    "maximum_iterations_exceeded": _T.ITERATION_LIMIT,
    "search_direction_becomes_too_small": _T.FAILED,
    "qp_failed": _T.FAILED,
}
_QUIET_QP = {"print_iter": False, "print_header": False, "error_on_fail": False}
_SQP_DEFAULTS = {"print_time": False, "print_header": False, "print_iteration": False, "print_status": False,
                 "qpsol": "qrqp", "qpsol_options": _QUIET_QP, "error_on_fail": False}

_PLUGINS: dict[str, Plugin] = {}


def register_plugin(plugin: Plugin) -> Plugin:
    """Make a solver known by its name (a later registration of the same name replaces it)."""
    _PLUGINS[plugin.name] = plugin
    return plugin


def _slsqp_factory(nlp, options):
    from optigrip.formulations.scipy_backend import SlsqpFunction

    return SlsqpFunction(nlp, options)


_ALLOW = option_rules.PLUGIN_OPTIONS
#: The kinds blockSQP solves: on every other bundled demo (contact forces and regions, force closure, fourth
#: finger, friction grasp and requirement) it stops with "Error in Function::call" at its first iterate
#: (measured with ``optigrip compare problems/ --solvers blocksqp``, CasADi 3.7).
_BLOCKSQP_KINDS = frozenset({"prehension", "semiclosure"})
for _p in (
    Plugin("ipopt", {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes"}}, _IPOPT_STATUS, stacks=True,
           allowed=_ALLOW["ipopt"]),
    Plugin("sqpmethod", _SQP_DEFAULTS, _SQP_STATUS, allowed=_ALLOW["sqpmethod"]),
    Plugin("feasiblesqpmethod", _SQP_DEFAULTS, _SQP_STATUS, allowed=_ALLOW["feasiblesqpmethod"]),
    Plugin("blocksqp", {"print_time": False, "print_header": False, "print_iteration": False, "qpsol": "qpoases",
                        "error_on_fail": False}, allowed=_ALLOW["blocksqp"], applies_to=_BLOCKSQP_KINDS,
           not_applicable="blockSQP stops with 'Error in Function::call' on this kind's NLPs (it solves "
           "prehension and semiclosure)"),
    Plugin("sleqp", {"print_time": False}),
    Plugin("uno", {"print_time": False, "uno": {"logger": "SILENT"}}, allowed=_ALLOW["uno"]),
    # "auto" structure detection needs a per-problem 'equality' option and fails to build without it
    Plugin("fatrop", {"print_time": False, "structure_detection": "none", "fatrop": {"print_level": 0}},
           allowed=_ALLOW["fatrop"]),
    Plugin("bonmin", {"print_time": False, "bonmin": {"print_level": 0, "bb_log_level": 0, "nlp_log_level": 0,
                                                      "sb": "yes"}}, allowed=_ALLOW["bonmin"]),
    Plugin("alpaqa", {"print_time": False}),
    Plugin("knitro", {"print_time": False}),
    Plugin("snopt", {"print_time": False}),
    Plugin("worhp", {"print_time": False}),
    Plugin("madnlp", {"print_time": False}),
    Plugin("scpgen", {"print_time": False, "print_header": False, "qpsol": "qrqp"}, allowed=_ALLOW["scpgen"],
           applies_to=frozenset(), not_applicable="scpgen refuses the SX functions optigrip's NLPs are built "
           "from (it errors at initialisation on every problem)"),
    Plugin("slsqp", {"maxiter": 200, "ftol": 1e-10},
           {"solve_succeeded": _T.OPTIMAL, "infeasible_problem_detected": _T.LOCALLY_INFEASIBLE},
           casadi=False, factory=_slsqp_factory, package="scipy", allowed=_ALLOW["slsqp"]),
):
    register_plugin(_p)

_AVAILABLE: tuple[str, ...] | None = None


def plugins() -> Mapping[str, Plugin]:
    """Every registered plugin by name, available here or not."""
    return dict(_PLUGINS)


def available_solvers() -> tuple[str, ...]:
    """Registered plugins that load on this machine, in registration order (probed once)."""
    global _AVAILABLE
    if _AVAILABLE is None:
        _AVAILABLE = tuple(name for name, p in _PLUGINS.items() if p.available())
    return _AVAILABLE


def plugin(name: str) -> Plugin:
    """The plugin called ``name``; unknown or not loadable here is an input error listing the available."""
    p = _PLUGINS.get(name)
    if p is None:
        import casadi as ca

        if _loads(ca, name):  # a CasADi plugin optigrip has no defaults for still works by name
            return register_plugin(Plugin(name, {"print_time": False}))
    elif name in available_solvers() or p.available():
        return p
    raise InputError(f"unknown or unavailable NLP solver {name!r}; available here: {', '.join(available_solvers())}",
                     key="solver.name")


def _loads(ca, name: str) -> bool:
    try:
        return bool(ca.has_nlpsol(name))
    except Exception:
        return False


@dataclass(frozen=True)
class Attempt:
    """One try at solving an instance: a plugin and options over its defaults."""

    solver: str
    options: Mapping[str, Any] = field(default_factory=dict)


def attempts(solver: str, options: Mapping[str, Any], per_plugin: Mapping[str, Mapping[str, Any]] | None = None,
             fallbacks: tuple[Attempt, ...] = ()) -> tuple[Attempt, ...]:
    """The ordered attempts a structure declares: the user's solver with the structure's tuned options for
    that plugin (``per_plugin``) under the user's own, then the structure's fallbacks (other plugins)."""
    tuned = dict((per_plugin or {}).get(solver, {}))
    first = Attempt(solver, merge_options(tuned, options))
    return (first, *(a for a in fallbacks if a.solver != solver))
