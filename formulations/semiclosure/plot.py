"""Semiclosure's plot hook (declared in :mod:`.family`): the worst unit push through G, on the fingers'
force scale, and the fingers' answer to it in the notes.

Imported only when a figure is drawn; nothing of ``optigrip.reporting`` is imported here.
"""
from __future__ import annotations

import numpy as np


def force_scale_floor(result) -> float:
    """The unit push shares the fingers' arrow scale, so the scale covers force 1."""
    return 1.0 if result.extras.worst_direction is not None else 0.0


def draw(ax, problem, result, panel) -> None:
    """Draw the worst push at G and say how the four fingers answer it."""
    g, fmt, push = problem.center, panel.fmt, panel.colours["push"]
    u = result.extras.worst_direction
    panel.label("G", g, "black", 9, (-1, -1), gid="g-label")
    if u is None:
        return
    u = np.asarray(u, float) / (np.linalg.norm(u) or 1.0)
    fmax = max([f.force for f in result.fingers if f.force is not None] + [1.0])
    tip = g + panel.arrow_length * panel.size * u / fmax  # the unit push on the fingers' scale
    panel.arrow(g, tip, push, lw=2.5, gid="push-arrow")
    panel.keep_in_view(tip)
    panel.label("worst push", tip, push, 8, u, gid="push-label")
    panel.handle("worst unit push through G", color=push, lw=2.5, marker=">")
    panel.handle("finger idle against this push", color=panel.colours["force"], lw=1.5, linestyle=":")
    forces = ", ".join(f"{k + 1}: {fmt(f.force)}" for k, f in enumerate(result.fingers))
    panel.notes.append(f"Worst unit push at G: direction ({u[0]:.3f}, {u[1]:.3f}). The four fingers' answer "
                       f"to it: {forces}; total {fmt(sum(f.force or 0 for f in result.fingers))}.")
    idle = [str(k + 1) for k, f in enumerate(result.fingers) if not f.force]
    if idle:
        panel.notes.append(f"Finger(s) {', '.join(idle)} push 0 against this push; they answer pushes from "
                           "other directions (all four are needed for semiclosure).")
    panel.notes.append(f"{result.objective.name} = {fmt(result.objective.value)} per unit push "
                       f"(cross-check {result.check.method}: {fmt(result.check.value)}).")
