"""The bisection certificate of docs/theory.md §3 for two frictional contacts (L1), jaw limit included.

The four primitive wrenches form a tetrahedron whose face normals and signed determinants are affine in
the torques (:func:`optigrip.formulations.force_closure.certificate.affine_faces`), hence affine in the
two fractions (each contact's two wrenches share one fraction).  ``{a : t·‖n_m(a)‖ ≤ s·D_m(a)}`` is convex
(second-order cones) and so is the jaw limit ``‖p_1(a_1) − p_2(a_2)‖ ≤ W``, so bisection on t over conic
feasibility problems (Clarabel) brackets the global maximum of ε for the edge pair.
"""
from __future__ import annotations

import numpy as np

from optigrip.formulations.force_closure.certificate import Cone, affine_faces, bisect_level, face_level_test
from optigrip.formulations.friction.geometry import Grip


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
    # the jaw's opening: ‖(c0.start − c1.start) + a_0·c0.vector − a_1·c1.vector‖ ≤ max_width
    V = np.column_stack([c0.vector, -np.asarray(c1.vector, float)])
    jaw = () if max_width is None else (
        Cone(np.r_[max_width, np.asarray(c0.start, float) - c1.start], np.vstack([np.zeros(2), -V])),)

    for s in (1, -1):
        # the bisection's tolerance is relative to the level, as before: tol · max(1, t)
        found = bisect_level(face_level_test(N0, N1, D0, D1, lo, hi, s, jaw), t_max, tol * max(1.0, t_max))
        best["steps"] += 1 if found is None else found[3]
        if found is None:
            continue
        lo_t, hi_t, wit, _ = found
        upper = hi_t if best["upper"] is None else max(best["upper"], hi_t)
        if best["lower"] is None or lo_t > best["lower"]:
            best.update(lower=lo_t, orientation=s, witness=wit)
        best["upper"] = upper
    return best
