"""The solver options a problem file, the API or the CLI may set: a declared allow-list per plugin.

A problem file is data.  CasADi and the NLP plugins take options that generate and compile code
(``jit``, ``compiler``, ``jit_options``), load a shared library (Ipopt's ``hsllib``, ``pardisolib``),
write or read a file (``output_file``, ``option_file_name``): passed through, a problem file could run
any shell command, load any library or overwrite any file.  So options reach a solver only through the
rules here: each option a plugin accepts has a name and a type (a flag, a finite number in a range, an
integer in a range, a string from an enumeration, or a nested group with its own rules, such as
``ipopt: {...}``); anything else is an :class:`~optigrip.models.errors.InputError` naming the option's key
and what is allowed.  :func:`check` validates a whole option mapping and is called before any solver
sees it (the option probe of :func:`optigrip.formulations.backend.check_options` included).
The tables are documented in ``docs/solver-options.md``.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from typing import Any

from optigrip.models.errors import InputError


@dataclass(frozen=True)
class Flag:
    """A boolean (``true``/``false``)."""

    def problem(self, value: Any) -> str | None:
        return None if isinstance(value, bool) else "must be true or false"

    def describe(self) -> str:
        return "true/false"


@dataclass(frozen=True)
class Real:
    """A finite number (an integer is accepted) in ``[lo, hi]``; ``lo_open``/``hi_open`` leave the end out."""

    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False

    def problem(self, value: Any) -> str | None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f"must be a number, {self.describe()}"
        if isinstance(value, float) and not math.isfinite(value):
            return f"must be a finite number, {self.describe()}"
        below = value <= self.lo if self.lo_open else value < self.lo
        above = value >= self.hi if self.hi_open else value > self.hi
        return f"must be {self.describe()}" if below or above else None

    def describe(self) -> str:
        lo = "" if self.lo == -math.inf else f"{'>' if self.lo_open else '>='} {self.lo:g}"
        hi = "" if self.hi == math.inf else f"{'<' if self.hi_open else '<='} {self.hi:g}"
        return "a finite number " + (" and ".join(p for p in (lo, hi) if p) or "(any)")


@dataclass(frozen=True)
class Integer:
    """An integer in ``[lo, hi]``."""

    lo: int = 0
    hi: int = 10 ** 9

    def problem(self, value: Any) -> str | None:
        if isinstance(value, bool) or not isinstance(value, int) or not self.lo <= value <= self.hi:
            return f"must be {self.describe()}"
        return None

    def describe(self) -> str:
        return f"an integer from {self.lo} to {self.hi}"


@dataclass(frozen=True)
class Choice:
    """A string from an enumeration."""

    values: tuple[str, ...]

    def problem(self, value: Any) -> str | None:
        return None if isinstance(value, str) and value in self.values else f"must be one of {self.describe()}"

    def describe(self) -> str:
        return ", ".join(self.values)


@dataclass(frozen=True)
class Group:
    """A nested mapping of options (``ipopt: {...}``, ``qpsol_options: {...}``) with its own rules."""

    rules: Mapping[str, Any] = field(default_factory=dict)

    def problem(self, value: Any) -> str | None:
        return None if isinstance(value, Mapping) else "must be a mapping of options"

    def describe(self) -> str:
        return "a mapping of options"


#: Options refused by name, with the reason given to the user (checked before the allow-list, so the
#: message says why, not just "unknown").  Prefixes end in ``*``.
_CODEGEN = "generates and compiles code, which a problem file never does"
_FILES = "names a file or a shared library, which a problem file never does"
REFUSED = {
    "jit": _CODEGEN, "jit_*": _CODEGEN, "compiler": _CODEGEN, "codegen": _CODEGEN, "external_*": _CODEGEN,
    "hsllib": _FILES, "pardisolib": _FILES, "*lib": _FILES, "output_file": _FILES, "*_file": _FILES,
    "*_file_name": _FILES, "option_file_name": _FILES,
    "print_options_documentation": "prints the solver's whole documentation instead of solving",
    "dump": _FILES, "dump_*": _FILES, "linsol": _FILES,
}


def refusal(name: str) -> str | None:
    """Why ``name`` is refused outright, or None."""
    for pat, why in REFUSED.items():
        if pat == name or (pat.endswith("*") and name.startswith(pat[:-1])) or (
                pat.startswith("*") and name.endswith(pat[1:])):
            return why
    return None


@cache
def _hsl_present() -> bool:
    """Whether an HSL library is installed in the system's library path (found, never loaded here)."""
    from ctypes.util import find_library

    return any(find_library(n) for n in ("hsl", "coinhsl"))


def ipopt_linear_solvers() -> tuple[str, ...]:
    """Ipopt's ``linear_solver`` values allowed here: MUMPS (inside Ipopt), and the HSL solvers only
    where an HSL library is installed system-wide (a problem file never names one: ``hsllib`` is refused)."""
    return ("mumps", *(("ma27", "ma57", "ma77", "ma86", "ma97") if _hsl_present() else ()))


@dataclass(frozen=True)
class LinearSolver:
    """Ipopt's ``linear_solver``: one of :func:`ipopt_linear_solvers` (decided on this machine)."""

    def problem(self, value: Any) -> str | None:
        allowed = ipopt_linear_solvers()
        return None if isinstance(value, str) and value in allowed else (
            f"must be one of {', '.join(allowed)} here (the HSL solvers ma27, ma57, ma77, ma86, ma97 only where "
            "an HSL library is installed system-wide)")

    def describe(self) -> str:
        return "mumps; ma27, ma57, ma77, ma86, ma97 where an HSL library is installed system-wide"


POS = Real(0.0, lo_open=True)
NONNEG = Real(0.0)
UNIT = Real(0.0, 1.0)
YESNO = Choice(("yes", "no"))
ITER = Integer(0, 10 ** 7)

#: Ipopt's own options (``ipopt: {...}``): termination, output to the terminal, barrier, Hessian,
#: initialisation, restoration, scaling, MUMPS.
IPOPT = {
    **{k: POS for k in ("tol", "acceptable_tol", "dual_inf_tol", "constr_viol_tol", "compl_inf_tol",
                        "acceptable_dual_inf_tol", "acceptable_constr_viol_tol", "acceptable_compl_inf_tol",
                        "max_cpu_time", "max_wall_time", "mu_init", "mu_min", "mu_max", "bound_push",
                        "bound_mult_init_val", "warm_start_bound_push", "warm_start_mult_bound_push",
                        "warm_start_slack_bound_push", "nlp_scaling_max_gradient", "diverging_iterates_tol",
                        "s_max", "barrier_tol_factor")},
    **{k: NONNEG for k in ("acceptable_obj_change_tol", "mu_target", "bound_relax_factor", "constr_mult_init_max",
                           "kappa_d")},
    "bound_frac": Real(0.0, 0.5, lo_open=True), "warm_start_bound_frac": Real(0.0, 0.5, lo_open=True),
    "warm_start_slack_bound_frac": Real(0.0, 0.5, lo_open=True),
    "mu_superlinear_decrease_power": Real(1.0, 2.0, lo_open=True, hi_open=True),
    "required_infeasibility_reduction": Real(0.0, 1.0, hi_open=True),
    "mu_linear_decrease_factor": Real(0.0, 1.0, lo_open=True, hi_open=True),
    "obj_scaling_factor": Real(-1e20, 1e20), "nlp_lower_bound_inf": Real(-1e300, 0.0),
    "nlp_upper_bound_inf": Real(0.0, 1e300),
    "mumps_pivtol": UNIT, "mumps_pivtolmax": UNIT,
    **{k: ITER for k in ("max_iter", "acceptable_iter", "min_refinement_steps", "max_refinement_steps",
                         "max_soc", "watchdog_shortened_iter_trigger", "limited_memory_max_history",
                         "max_resto_iter")},
    "watchdog_trial_iter_max": Integer(1, 10 ** 7), "limited_memory_max_skipping": Integer(1, 10 ** 7),
    "mumps_mem_percent": Integer(0, 10 ** 5), "mumps_permuting_scaling": Integer(0, 7),
    "mumps_pivot_order": Integer(0, 7), "mumps_scaling": Integer(-2, 77),
    "print_level": Integer(0, 12), "print_frequency_iter": Integer(1, 10 ** 7),
    **{k: YESNO for k in ("sb", "print_info_string", "print_user_options", "honor_original_bounds",
                          "check_derivatives_for_naninf", "warm_start_init_point", "expect_infeasible_problem",
                          "start_with_resto", "accept_every_trial_step", "recalc_y", "jac_c_constant",
                          "jac_d_constant", "hessian_constant", "mehrotra_algorithm", "print_timing_statistics",
                          "skip_finalize_solution_call")},
    "mu_strategy": Choice(("monotone", "adaptive")),
    "mu_oracle": Choice(("probing", "loqo", "quality-function")),
    "fixed_mu_oracle": Choice(("probing", "loqo", "quality-function", "average_compl")),
    "adaptive_mu_globalization": Choice(("kkt-error", "obj-constr-filter", "never-monotone-mode")),
    "hessian_approximation": Choice(("exact", "limited-memory")),
    "limited_memory_update_type": Choice(("bfgs", "sr1")),
    "limited_memory_initialization": Choice(("scalar1", "scalar2", "scalar3", "scalar4", "constant")),
    "bound_mult_init_method": Choice(("constant", "mu-based")),
    "nlp_scaling_method": Choice(("none", "gradient-based")),  # equilibration-based needs HSL's MC19
    "fixed_variable_treatment": Choice(("make_parameter", "make_parameter_nodual", "make_constraint",
                                        "relax_bounds")),
    "alpha_for_y": Choice(("primal", "bound-mult", "min", "max", "full", "min-dual-infeas",
                           "safer-min-dual-infeas", "primal-and-full", "dual-and-full", "acceptor")),
    "inf_pr_output": Choice(("original", "internal")),
    "linear_solver": LinearSolver(),
}

#: Options every CasADi ``nlpsol`` plugin takes (CasADi's own, not the plugin's).
COMMON = {k: Flag() for k in ("print_time", "expand", "error_on_fail", "calc_lam_p", "calc_lam_x", "calc_f",
                              "calc_g", "bound_consistency", "warn_initial_bounds", "eval_errors_fatal")}

#: The SQP plugins' QP solver: CasADi's own ``qrqp`` (no external library; the defaults' ``qpsol_options``
#: are its options), and its options.
QPSOL = Choice(("qrqp",))
QPSOL_OPTIONS = Group({**{k: Flag() for k in ("print_iter", "print_header", "print_info", "print_time",
                                              "print_problem", "error_on_fail")},
                       "max_iter": ITER, "constr_viol_tol": POS, "dual_inf_tol": POS, "min_lam": NONNEG})

_SQP_COMMON = {
    **COMMON, **{k: Flag() for k in ("print_header", "print_iteration", "print_status", "init_feasible")},
    "max_iter": ITER, "min_iter": ITER, "tol_pr": POS, "tol_du": POS, "lbfgs_memory": Integer(1, 1000),
    "merit_memory": Integer(1, 1000), "hessian_approximation": Choice(("exact", "limited-memory")),
    "convexify_strategy": Choice(("none", "regularize", "eigen-reflect", "eigen-clip")),
    "convexify_margin": NONNEG, "max_iter_eig": POS, "qpsol": QPSOL, "qpsol_options": QPSOL_OPTIONS,
}

#: Allowed options per plugin (a plugin without an entry takes :data:`COMMON` only).
PLUGIN_OPTIONS: dict[str, Mapping[str, Any]] = {
    "ipopt": {**COMMON, "ipopt": Group(IPOPT), "clip_inactive_lam": Flag(), "max_iter_eig": POS,
              "convexify_strategy": Choice(("none", "regularize", "eigen-reflect", "eigen-clip")),
              "convexify_margin": NONNEG},
    "sqpmethod": {**_SQP_COMMON, "max_iter_ls": ITER, "min_step_size": POS, "beta": Real(0, 1, lo_open=True),
                  "c1": Real(0, 1, lo_open=True), "second_order_corrections": Flag(), "elastic_mode": Flag()},
    "feasiblesqpmethod": {**_SQP_COMMON, "feas_tol": POS, "optim_tol": POS, "tr_rad0": POS, "tr_rad_max": POS,
                          "tr_rad_min": NONNEG, "tr_tol": POS, "tr_eta1": UNIT, "tr_eta2": UNIT,
                          "tr_alpha1": POS, "tr_alpha2": POS, "tr_acceptance": UNIT, "watchdog": ITER,
                          "contraction_acceptance_value": POS, "max_inner_iter": POS, "use_anderson": Flag(),
                          "anderson_memory": Integer(1, 1000)},
    "blocksqp": {**COMMON, **{k: Flag() for k in ("print_header", "print_iteration", "print_maxit_reached",
                                                  "globalization", "restore_feas", "warmstart")},
                 "max_iter": ITER, "opttol": POS, "nlinfeastol": POS, "max_line_search": ITER,
                 "hess_update": Integer(0, 4), "hess_lim_mem": Integer(0, 1), "hess_memsize": Integer(1, 1000),
                 "qpsol": Choice(("qpoases",)), "qpsol_options": QPSOL_OPTIONS},
    "scpgen": {**COMMON, "print_header": Flag(), "max_iter": ITER, "max_iter_ls": ITER, "tol_pr": POS,
               "tol_du": POS, "tol_pr_step": POS, "tol_reg": POS, "regularize": Flag(),
               "hessian_approximation": Choice(("exact", "limited-memory")), "lbfgs_memory": Integer(1, 1000),
               "qpsol": QPSOL, "qpsol_options": QPSOL_OPTIONS},
    "uno": {**COMMON, "uno": Group({"logger": Choice(("SILENT", "WARNING", "INFO", "DEBUG"))})},
    "fatrop": {**COMMON, "structure_detection": Choice(("none",)),  # "auto" needs per-problem data
               "fatrop": Group({"print_level": Integer(0, 12), "max_iter": ITER, "tol": POS})},
    "bonmin": {**COMMON, "bonmin": Group({"print_level": Integer(0, 12), "bb_log_level": Integer(0, 5),
                                          "nlp_log_level": Integer(0, 2), "sb": YESNO, "max_iter": ITER,
                                          "tol": POS})},
    "slsqp": {"maxiter": Integer(1, 10 ** 7), "ftol": POS, "eps": POS, "disp": Flag()},
}


def rules_for(plugin: str) -> Mapping[str, Any]:
    """The allowed options of ``plugin`` (name -> rule); a plugin without its own table takes :data:`COMMON`."""
    return PLUGIN_OPTIONS.get(plugin, COMMON)


#: Longer option tables are named by their first entries and the documentation (one-line messages).
_LISTED = 16


def _allowed(rules: Mapping[str, Any]) -> str:
    names = list(rules)
    if len(names) <= _LISTED:
        return ", ".join(names) + " (docs/solver-options.md)"
    return ", ".join(names[:_LISTED]) + f" and {len(names) - _LISTED} more listed in docs/solver-options.md"


def check(plugin: str, options: Mapping[str, Any], key: str = "solver.options") -> None:
    """Raise :class:`InputError` (key: the option's path, e.g. ``solver.options.ipopt.hsllib``) unless
    every option in ``options`` is allowed for ``plugin`` with an allowed value (:data:`PLUGIN_OPTIONS`).
    Refused names (:data:`REFUSED`) say why; unknown names list what the plugin allows."""
    check_group(plugin, rules_for(plugin), options, key)


def check_group(where: str, rules: Mapping[str, Any], options: Mapping[str, Any], key: str) -> None:
    """:func:`check` for one group of options (``where``: the plugin or group, named in messages)."""
    if not isinstance(options, Mapping):
        raise InputError(f"{where} options must be a mapping of option names to values, not "
                         f"{type(options).__name__}", key=key)
    for name, value in options.items():
        path = f"{key}.{name}"
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,63}", name):
            raise InputError(f"an option name must be a plain identifier; {where} allows: {_allowed(rules)}",
                             key=key)
        why = refusal(name)
        if why is not None:
            raise InputError(f"option {name!r} is refused: it {why}; {where} allows: {_allowed(rules)}", key=path)
        rule = rules.get(name)
        if rule is None:
            raise InputError(f"{where} does not take option {name!r} from a problem file; allowed: "
                             f"{_allowed(rules)}", key=path)
        bad = rule.problem(value)
        if bad is not None:
            raise InputError(f"option {name!r} {bad}", key=path)
        if isinstance(rule, Group):
            check_group(f"{where}'s {name!r} group", rule.rules, value, path)
