"""Independent ε: the Ferrari–Canny L1 radius recomputed from the convex hull of the wrenches by qhull
(scipy), sharing nothing with the NLP's determinant formulas."""
from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def epsilon_qhull(wrenches) -> float:
    """Signed distance from the origin to the nearest facet of conv{ω}: > 0 iff force closure.

    qhull's facet equations are unit outward normals ``n`` and offsets ``c`` with ``n·x + c ≤ 0``
    inside, so the distance of the origin to facet ``f`` is ``-c_f``.  A flat hull (no closure) is 0.
    """
    w = np.asarray(wrenches, dtype=float)
    try:
        hull = ConvexHull(w)
    except QhullError:
        return 0.0
    return float(np.min(-hull.equations[:, -1]))


def agree(a: float | None, b: float | None, tol: float = 1e-5) -> bool:
    """``|a − b| ≤ tol·(1 + |b|)``; two Nones (both infeasible) agree."""
    if a is None or b is None:
        return a is None and b is None
    return bool(abs(a - b) <= tol * (1.0 + abs(b)))
