"""Placement error on the grip panel (docs/theory.md §5): each finger's ``±δ`` interval as a band along its edge and
the worst corner's finger positions, for any result carrying a ``robustness`` record."""
from __future__ import annotations

import numpy as np

BAND = "#f39c12"
WORST = "#c0392b"


def draw(ax, result, panel) -> None:
    """Bands for the intervals, crosses at the worst corner, one note with the numbers."""
    rb = result.robustness
    if rb is None:
        return
    lw = 7.0
    for iv in rb.intervals:
        a, b = np.asarray(iv.start, float), np.asarray(iv.end, float)
        if np.allclose(a, b):
            continue
        ax.plot([a[0], b[0]], [a[1], b[1]], color=BAND, lw=lw, alpha=0.55, solid_capstyle="butt", zorder=3,
                gid="tolerance-band")
        panel.obstacles.segment(a, b, soft=True)
    for p in rb.corner_points:
        ax.plot(p[0], p[1], marker="x", color=WORST, markersize=8, mew=2, zorder=8, linestyle="none",
                gid="worst-corner")
        panel.obstacles.point(p)
    panel.handle(f"finger position ± δ (δ = {panel.fmt(rb.tolerance)})", color=BAND, lw=lw, alpha=0.55)
    panel.handle(f"worst corner (every finger at its {rb.worst_corner} end)", color=WORST, marker="x",
                 linestyle="none", mew=2)
    worst = "∞ (closure lost)" if rb.worst_case is None else panel.fmt(rb.worst_case)
    panel.notes.append(f"Placement error ±{panel.fmt(rb.tolerance)}: worst {rb.quality} = {worst} "
                       f"({100 * rb.relative_loss:.3g} % lost), exact at the {rb.worst_corner} corner "
                       "(docs/theory.md §5: one of the two corners where every finger slides the same way round).")
