"""Friction grasps' plot hook (declared in :mod:`.family`): each contact's friction cone on the grip, and
beside it the wrench-space set whose inscribed ball is ε — the hull of the primitive wrenches (L1) or the
Minkowski sum of the contacts' truncated cones conv{0, ω+, ω−} (L∞).

Imported only when a figure is drawn; nothing of ``optigrip.reporting`` is imported here.
"""
from __future__ import annotations

from itertools import product

import numpy as np


def panels(result) -> tuple[str, ...]:
    """The wrench hull beside the grip, when there is a grip."""
    return ("hull",) if result.status == "optimal" and getattr(result.extras, "wrenches", None) else ()


def hull_points(result) -> tuple[np.ndarray, str, float]:
    """The points whose hull the wrench panel draws, what they are, and λ.

    L1: the primitive wrenches ``(d±, λ·cross(p − G, d±))``.  L∞: every sum over the contacts of one of
    ``0, ω+, ω−`` (the vertices of the Minkowski sum are among them).
    """
    ex = result.extras
    w = np.asarray(ex.wrenches, dtype=float)
    if ex.quality != "linf":
        return w, "conv{ω}: the primitive wrenches of the friction cones' edges", float(ex.torque_weight)
    per = len(w) // ex.contacts
    options = [np.vstack([np.zeros(3), w[c * per:(c + 1) * per]]) for c in range(ex.contacts)]
    sums = np.array([sum(choice) for choice in product(*options)])
    return sums, "Σ conv{0, ω+, ω−}: the Minkowski sum of the contacts' cones (L∞)", float(ex.torque_weight)


def draw(ax, problem, result, panel) -> None:
    """The two edges ``n ± μt`` of each contact's friction cone, outside the part (where the finger is)."""
    panel.label("G", problem.center, "black", 9, (-1, -1), gid="g-label")
    ex = result.extras
    colour = panel.colours["normal"]
    drawn = False
    for f in result.fingers:
        edges = getattr(f.extras, "cone_edges", None)
        if f.point is None or edges is None:
            continue
        p = np.asarray(f.point, float)
        for e in edges:
            e = np.asarray(e, float) / (np.linalg.norm(e) or 1.0)
            q = p - e * 0.22 * panel.size
            ax.plot([q[0], p[0]], [q[1], p[1]], color=colour, lw=1.2, linestyle="-.", zorder=5, gid="cone")
            panel.obstacles.segment(q, p, soft=True)
            drawn = True
    if drawn:
        panel.handle(f"friction cone edges n ± μt (μ = {panel.fmt(ex.friction)})", color=colour, lw=1.2,
                     linestyle="-.")
    quality = "L∞ (Minkowski sum of the cones)" if ex.quality == "linf" else "L1 (hull of the cone edges)"
    panel.notes.append(f"{ex.contacts} contacts with friction μ = {panel.fmt(ex.friction)}: each finger may push "
                       "in any direction inside its cone (dash-dot edges). Arrows: the inward normals.")
    if result.objective.value is not None:
        text = (f"ε = {panel.fmt(result.objective.value)} ({quality}, λ = {panel.fmt(ex.torque_weight.value)}): the "
                "largest wrench ball the grip resists in every direction (right).")
        b = ex.bracket
        if b is not None:
            text += (f" Certified: {panel.fmt(b.lower)} ≤ max ε ≤ {panel.fmt(b.upper)} (gap {b.gap:.1e}) over "
                     "every contact placement.")
        panel.notes.append(text)
