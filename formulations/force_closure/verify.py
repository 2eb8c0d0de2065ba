"""Independent ε: the Ferrari–Canny L1 radius recomputed from the convex hull of the wrenches by qhull
(scipy), sharing nothing with the NLP's determinant formulas."""
from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def epsilon_qhull(wrenches) -> float:
    """Signed distance from the origin to the nearest facet of conv{ω}: > 0 iff force closure.

    qhull's facet equations are unit outward normals ``n`` and offsets ``c`` with ``n·x + c ≤ 0``
    inside.  qhull's own precision is relative to the largest coordinate, so a hull whose torque
    coordinates are tiny (small ``λ``) or huge (large ``λ``) would be merged flat: the hull is taken of
    the wrenches with the torque axis scaled to O(1) by ``S = diag(1, 1, 1/z)``.  A linear map keeps the
    facets; facet ``n'·x' + c' = 0`` is ``(S n')·x + c' = 0`` in the user's coordinates, so the origin's
    distance to it is ``−c' / ‖S n'‖``.  A flat hull (no closure) is 0.
    """
    w = np.asarray(wrenches, dtype=float)
    zmax = float(np.abs(w[:, 2]).max()) if w.size else 0.0
    if not np.all(np.isfinite(w)) or zmax == 0.0:
        return 0.0
    scale = np.array([1.0, 1.0, 1.0 / zmax])
    try:
        hull = ConvexHull(w * scale)
    except QhullError:
        return 0.0
    normals = hull.equations[:, :3] * scale
    return float(np.min(-hull.equations[:, -1] / np.linalg.norm(normals, axis=1)))
