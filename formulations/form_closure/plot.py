"""Form closure's plot hook (declared in :mod:`.family`): the load points coloured by their value, the worst
one's unit push drawn on the fingers' force scale, and the per-point table in the notes.

Imported only when a figure is drawn; nothing of ``optigrip.reporting`` is imported here.
"""
from __future__ import annotations

import numpy as np


def force_scale_floor(result) -> float:
    """The unit push shares the fingers' arrow scale, so the scale covers force 1."""
    return 1.0 if result.extras.worst_point is not None else 0.0


def draw(ax, problem, result, panel) -> None:
    """Draw every load point coloured by ``F_v``, the worst point's worst push, and the table as notes."""
    ex, fmt, push = result.extras, panel.fmt, panel.colours["push"]
    panel.label("G", problem.center, "black", 9, (-1, -1), gid="g-label")
    if ex.worst_point is None:
        return
    pts = np.array([p.point for p in ex.load_points])
    vals = np.array([p.value for p in ex.load_points])
    lo = float(np.min(vals))
    hi = max(float(np.max(vals)), lo * 1.01)  # an optimum often equalises several points: keep a readable scale
    sc = ax.scatter(pts[:, 0], pts[:, 1], c=vals, cmap="viridis", vmin=lo, vmax=hi, s=36, zorder=5,
                    edgecolors="black", linewidths=0.5, gid="load-points")
    cb = ax.figure.colorbar(sc, ax=ax, shrink=0.6, label="worst-case force at the load point")
    cb.formatter.set_useOffset(False)
    cb.update_ticks()
    w, u = np.asarray(ex.worst_point, float), np.asarray(ex.worst_direction, float)
    u = u / (np.linalg.norm(u) or 1.0)
    fmax = max([f.force for f in result.fingers if f.force is not None] + [1.0])
    tip = w + panel.arrow_length * panel.size * u / fmax
    panel.arrow(w, tip, push, lw=2.5, gid="push-arrow")
    panel.keep_in_view(tip)
    panel.label("worst push", tip, push, 8, u, gid="push-label")
    panel.handle("worst unit push (at the worst load point)", color=push, lw=2.5, marker=">")
    panel.notes.append(f"Worst load point ({w[0]:.4g}, {w[1]:.4g}), direction ({u[0]:.3f}, {u[1]:.3f}); "
                       f"{result.objective.name} = {fmt(result.objective.value)} per unit push.")
    for p in sorted(ex.load_points, key=lambda p: -p.value)[:8]:
        panel.notes.append(f"load point ({p.point[0]:.4g}, {p.point[1]:.4g}): F = {fmt(p.value)}")
