"""Contact regions' plot hook (declared in :mod:`.family`): each finger's region as a band on its edge
and the worst corner's grip.  Imported only when a figure is drawn; matplotlib only through ``ax``."""
from __future__ import annotations

import numpy as np

BAND = "#27ae60"
WORST = "#c0392b"


def draw(ax, problem, result, panel) -> None:
    """Bands for the regions, crosses at the worse corner, a note with the level and the certificate."""
    ex = result.extras
    for f in result.fingers:
        r = f.extras
        (x0, y0), (x1, y1) = r.region_points
        ax.plot([x0, x1], [y0, y1], color=BAND, lw=8, alpha=0.6, solid_capstyle="butt", zorder=3, gid="region")
        panel.obstacles.segment((x0, y0), (x1, y1), soft=True)
    for p in ex.worst_corner_points or ():
        ax.plot(p[0], p[1], marker="x", color=WORST, markersize=8, mew=2, zorder=8, linestyle="none",
                gid="worst-corner")
        panel.obstacles.point(np.asarray(p, float))
    panel.handle("contact region (any point of each gives ε ≥ t)", color=BAND, lw=8, alpha=0.6)
    panel.handle(f"worst grip of the regions (every finger at its {ex.worst_corner} end)", color=WORST,
                 marker="x", linestyle="none", mew=2)
    rule = f"{panel.fmt(ex.fraction)} × the edges' best ε {panel.fmt(ex.best_epsilon)}" if ex.fraction else "given"
    panel.notes.append(f"Level t = {panel.fmt(ex.level)} ({rule}); worst grip of the regions: ε = "
                       f"{panel.fmt(ex.worst_corner_epsilon)} (exact, corner theorem, docs/theory.md §5). "
                       f"{result.objective.name} = {panel.fmt(result.objective.value)}, certified by SOCP.")
