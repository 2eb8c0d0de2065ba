"""Solver settings for the prehension NLPs, declared as ordered attempts (plugin, options, fallbacks)
that the backend runs — so no code here or in the searches branches on solver names."""
from __future__ import annotations

from collections.abc import Mapping

from optigrip.formulations.plugins import Attempt, attempts, merge_options

#: Ipopt settings for these small, often ill-conditioned NLPs: start near the given point (small
#: barrier), and tight constraint tolerances because contact-triangle areas can be tiny.
IPOPT_DEFAULTS = {"ipopt": {"tol": 1e-12, "constr_viol_tol": 1e-14, "mu_init": 1e-6, "bound_push": 1e-8,
                            "bound_frac": 1e-8}}


#: CasADi's SQP with an L-BFGS Hessian: about 8x faster than Ipopt on these 3-variable NLPs; when it
#: does not report success, :func:`grips.solve_nlp` re-solves the instance with Ipopt.
SQP_DEFAULTS = {"hessian_approximation": "limited-memory", "max_iter": 200, "min_step_size": 1e-16}


#: Tuned options per plugin, under the user's own.
PER_PLUGIN = {"ipopt": IPOPT_DEFAULTS, "sqpmethod": SQP_DEFAULTS}
#: When the fast path stalls, Ipopt from the same start.
FALLBACKS = {"sqpmethod": (Attempt("ipopt", IPOPT_DEFAULTS),)}


def nlp_options(solver: str, options: Mapping) -> dict:
    """The plugin options used for prehension NLPs: the tuned defaults under the user's options."""
    return merge_options(PER_PLUGIN.get(solver, {}), options)


def nlp_attempts(solver: str, options: Mapping) -> tuple[Attempt, ...]:
    """The ordered attempts for one prehension NLP with the user's ``solver`` and ``options``."""
    return attempts(solver, options, PER_PLUGIN, FALLBACKS.get(solver, ()))
