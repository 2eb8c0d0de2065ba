"""Prehension's plot hook (declared in :mod:`.family`): the weight at G, H where the fingers' lines of
action meet, and each finger's friction load in the notes.

Imported only when a figure is drawn; matplotlib is reached through the panel's helpers, and nothing of
``optigrip.reporting`` is imported here (layers point one way).
"""
from __future__ import annotations

import numpy as np


def draw(ax, problem, result, panel) -> None:
    """Draw what a prehension grip adds to the grip panel (see :class:`~optigrip.reporting.plots.grip.Panel`)."""
    spec, g, fmt, hcol = problem.spec, problem.center, panel.fmt, panel.colours["H"]
    ax.plot(g[0], g[1], marker="o", markersize=11, markerfacecolor="none", markeredgecolor="black", zorder=8,
            gid="point", linestyle="none")
    ax.plot(g[0], g[1], marker="x", markersize=6, color="black", zorder=8, linestyle="none")
    panel.handle(f"weight W = {spec.weight:g} at G, into the page", marker="$\\otimes$", markersize=10,
                 color="black", linestyle="none")
    panel.label(f"G, W = {spec.weight:g}", g, "black", 8, (1, -1), gid="g-label")
    ex = result.extras
    if ex.H is not None:
        h = np.asarray(ex.H, float)
        for f in result.fingers:
            if f.point is not None:
                ax.plot([f.point[0], h[0]], [f.point[1], h[1]], linestyle="--", color=hcol, lw=0.8, zorder=3)
                panel.obstacles.segment(f.point, h, soft=True)
        ax.plot(h[0], h[1], marker="x", color=hcol, markersize=9, mew=2, zorder=8, gid="point", linestyle="none")
        panel.obstacles.point(h)
        panel.keep_in_view(h)
        panel.label("H", h, hcol, 9, (1, 1), gid="h-label")
        panel.handle("H: the fingers' lines of action meet here", marker="x", color=hcol, linestyle="--", lw=0.8,
                     mew=2)
    else:
        grip = ex.grip.kind if ex.grip is not None else ""
        panel.notes.append(f"No H: this is an {grip or 'other'} grip (two parallel lines of action never meet); "
                           "the fingers balance by the lever rule instead.")
    mu = float(spec.friction)
    panel.notes.append(f"Fingers squeeze in the plane; friction (μ = {mu:g}) carries the weight W = "
                       f"{spec.weight:g} perpendicular to it. Per finger: normal force N, vertical friction load, "
                       "its share of W, and how much of the friction cone μN it uses:")
    for k, f in enumerate(result.fingers):
        load, use = f.extras.vertical_load, f.extras.friction_share
        where = f"edge {f.edge} at {f.at:.3g}" if f.edge is not None else f"vertex {f.vertex}"
        share = f"{100 * load / spec.weight:.0f} % of W" if load is not None and spec.weight else "—"
        panel.notes.append(f"  {k + 1} ({where}): N = {fmt(f.force)}, load {fmt(load)} ({share}), "
                           f"uses {fmt(None if use is None else 100 * use)} % of μN")
    forces = [f.force for f in result.fingers if f.force is not None]
    total = fmt(sum(forces)) if forces else "—"
    if result.objective.name == "max_force":  # objective: max — the value is the largest single force
        panel.notes.append(f"Largest N = {fmt(result.objective.value)} (minimised; total N = {total}, its "
                           f"bound W/μ = {fmt(ex.bound_W_over_mu)}).")
    else:
        panel.notes.append(f"Total N = {fmt(result.objective.value)} (bound W/μ = {fmt(ex.bound_W_over_mu)}).")
