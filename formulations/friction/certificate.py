"""The bisection certificate of SPEC §3 for two frictional contacts (L1), jaw limit included.

The four primitive wrenches form a tetrahedron whose face normals and signed determinants are affine in
the torques (:func:`optigrip.formulations.force_closure.certificate.affine_faces`), hence affine in the
two fractions (each contact's two wrenches share one fraction).  ``{a : t·‖n_m(a)‖ ≤ s·D_m(a)}`` is convex
(second-order cones) and so is the jaw limit ``‖p_1(a_1) − p_2(a_2)‖ ≤ W``, so bisection on t over conic
feasibility problems (cvxpy + Clarabel) brackets the global maximum of ε for the edge pair.
"""
from __future__ import annotations

import numpy as np

from optigrip.formulations.force_closure.certificate import affine_faces
from optigrip.formulations.friction.geometry import Grip
from optigrip.formulations.lazy import cvxpy as cp


def certify_pair(grip: Grip, max_width: float | None = None, tol: float = 1e-9,
                 t_max: float | None = None) -> dict:
    """``{"lower", "upper", "orientation", "witness"}`` for the best ε of a two-contact grip's edge pair."""
    N0, N1w, D0, D1w = affine_faces(grip.D, grip.Z0, grip.Z1, 1.0)
    N1 = np.stack([N1w[:, :, 0] + N1w[:, :, 1], N1w[:, :, 2] + N1w[:, :, 3]], axis=-1)
    D1 = np.stack([D1w[:, 0] + D1w[:, 1], D1w[:, 2] + D1w[:, 3]], axis=-1)
    lo, hi = grip.lo, grip.hi
    t_max = float(np.linalg.norm(grip.D, axis=1).max()) if t_max is None else t_max  # ε ≤ the force radius
    c0, c1 = grip.contacts
    best = {"lower": None, "upper": None, "orientation": None, "witness": None, "steps": 0}
    for s in (1, -1):
        a, delta, t = cp.Variable(2), cp.Variable(), cp.Parameter(nonneg=True)
        cons = [a >= lo, a <= hi, delta <= 1.0]
        cons += [t * cp.norm(N0[m] + N1[m] @ a) + delta <= s * (D0[m] + D1[m] @ a) for m in range(4)]
        if max_width is not None:
            cons.append(cp.norm(c0.start + a[0] * c0.vector - c1.start - a[1] * c1.vector) <= max_width)
        prob = cp.Problem(cp.Maximize(delta), cons)

        def feasible(value: float):
            t.value = value
            try:
                prob.solve(solver=cp.CLARABEL)
            except cp.error.SolverError:
                return None
            if prob.status in ("optimal", "optimal_inaccurate") and delta.value is not None \
                    and delta.value >= (1e-9 if value == 0.0 else 0.0):
                return np.clip(np.asarray(a.value, dtype=float), lo, hi)
            return None

        wit = feasible(0.0)
        best["steps"] += 1
        if wit is None:
            continue
        lo_t, hi_t = 0.0, t_max
        while hi_t - lo_t > tol * max(1.0, lo_t):
            mid = 0.5 * (lo_t + hi_t)
            x = feasible(mid)
            best["steps"] += 1
            if x is None:
                hi_t = mid
            else:
                lo_t, wit = mid, x
        upper = hi_t if best["upper"] is None else max(best["upper"], hi_t)
        if best["lower"] is None or lo_t > best["lower"]:
            best.update(lower=lo_t, orientation=s, witness=wit)
        best["upper"] = upper
    return best
