"""The forces family's plot hook (declared in :mod:`.family`).

``friction-requirement``: the grip with each contact's cone at μ* (the common panel draws a finger's
``cone``), and beside it ε against μ from μ* to the problem's μ.  ``contact-forces``: each contact's
optimal force vector (normal and tangential parts), its cone, the contacts about to slip, the load; and,
when asked, the resistance polar (largest load held per direction at the force limit) on polar axes.

Imported only when a figure is drawn; nothing of ``optigrip.reporting`` is imported here.
"""
from __future__ import annotations

import numpy as np


def panels(result) -> tuple[str, ...]:
    """``mu-epsilon`` beside a requirement's grip (when there is a curve), ``polar`` beside a force grip."""
    ex = result.extras
    if getattr(ex, "epsilon_curve", None):
        return ("mu-epsilon",)
    if getattr(ex, "polar", None) is not None:
        return ("polar",)
    return ()


def projection(name: str) -> str | None:
    """The axes projection a panel needs."""
    return "polar" if name == "polar" else None


def draw(ax, problem, result, panel) -> None:
    """What the kind adds to the grip panel."""
    panel.label("G", problem.center, "black", 9, (-1, -1), gid="g-label")
    ex = result.extras
    if hasattr(ex, "friction_required"):
        mu = ex.friction_required
        own = [f for f in result.fingers if getattr(f.extras, "own_friction", False)]
        text = (f"μ* = {panel.fmt(mu)}: the least friction coefficient at which these contacts close "
                f"(cones drawn at μ*; the problem's μ = {panel.fmt(ex.friction)}, "
                f"{'enough' if ex.holds else 'not enough'}).")
        if own:
            text += f" {len(own)} contact(s) keep their own μ."
        panel.notes.append(text)
        return
    colour = panel.colours["force"]
    vectors = [np.asarray(g.extras.force_vector, float) for g in result.fingers
               if getattr(g.extras, "force_vector", None) is not None]
    top = max((float(np.hypot(*v)) for v in vectors if np.all(np.isfinite(v))), default=1.0) or 1.0
    for f in result.fingers:
        fx = getattr(f.extras, "force_vector", None)
        if f.point is None or fx is None or not np.all(np.isfinite(fx)):
            continue
        p = np.asarray(f.point, float)
        v = np.asarray(fx, float)
        tail = p - v / top * panel.arrow_length * panel.size
        panel.arrow(tail, p, panel.colours["push"] if f.extras.on_edge else colour, lw=1.4, gid="contact-force")
        panel.keep_in_view(tail)
    panel.handle("contact force (purple: on its cone's edge, about to slip)", color=panel.colours["push"], lw=1.4)
    for ans in ex.loads[:1]:
        w = np.asarray(ans.wrench, float)
        loads = problem.spec.loads or (problem.spec.load,)
        at = loads[0].at if loads[0].force is not None and loads[0].at is not None else problem.center
        q = np.asarray(at, float)
        d = w[:2] / (np.linalg.norm(w[:2]) or 1.0)
        panel.arrow(q, q + d * panel.arrow_length * panel.size, panel.colours["H"], lw=2.0, gid="load")
        panel.keep_in_view(q + d * panel.arrow_length * panel.size)
    panel.handle("load (its force part)", color=panel.colours["H"], lw=2.0)
    if result.objective.value is not None:
        panel.notes.append(f"{result.objective.name} = {panel.fmt(result.objective.value)}: certified by the LP "
                           f"dual (HiGHS); {sum(f.extras.on_edge for f in result.fingers)} contact(s) on their "
                           "cone's edge.")


def draw_panel(name: str, ax, problem, result) -> list:
    """An extra panel: ε against μ, or the resistance polar; returns legend handles."""
    ex = result.extras
    if name == "mu-epsilon":
        pts = np.asarray(ex.epsilon_curve, float)
        ax.plot(pts[:, 0], pts[:, 1], color="black", lw=2, label="ε(μ) of this grasp (L1, qhull)")
        ax.axvline(pts[0, 0], color="#c0392b", ls="--", lw=1, label=f"μ* = {pts[0, 0]:.4g}")
        ax.set_xlabel("friction coefficient μ")
        ax.set_ylabel(f"ε (λ = {ex.torque_weight.value:.4g})")
        ax.set_title(f"{result.name}: quality against friction", fontsize=10)
        ax.grid(True, color="#eeeeee")
        return ax.get_legend_handles_labels()[0]
    pol = ex.polar
    ang = np.r_[pol.angles, pol.angles[0]]
    val = np.r_[pol.values, pol.values[0]]
    ax.plot(ang, val, color="#2980b9", lw=2, label=f"largest load held (normal forces ≤ {pol.force_limit:.4g})")
    ax.fill(ang, val, color="#2980b9", alpha=0.15)
    ax.set_title(f"{result.name}: resistance polar", fontsize=10)
    return ax.get_legend_handles_labels()[0]
