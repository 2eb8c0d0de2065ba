"""The grip panel: the part, G, the contacts, force arrows scaled by magnitude, and what each family adds.

Prehension adds the weight at G, H (where the lines of action meet) and each finger's friction load;
semiclosure the worst disturbing push at G; force closure the contact normals; a fourth finger the range
of its edge that closes the grip.  Labels are not placed here: the panel returns them with the obstacles
they must avoid, and :mod:`.labels` places them once the layout is fixed.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Patch

from optigrip.models.result import Result
from optigrip.models.spec import Problem
from optigrip.reporting.plots.geometry import interval
from optigrip.reporting.plots.labels import Label, Obstacles

FORCE = "#c0392b"
PUSH = "#8e44ad"
HCOL = "#e67e22"
NORMAL = "#16a085"
EDGE = "#2980b9"
#: longest force arrow as a fraction of the part's size
ARROW = 0.3


@dataclass
class Panel:
    """What a drawn panel hands on: labels to place, obstacles, legend handles and lines of notes."""

    labels: list[Label] = field(default_factory=list)
    obstacles: Obstacles = field(default_factory=Obstacles)
    handles: list = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def units(problem: Problem, result: Result) -> str:
    """The length unit to print: the result's or problem's ``units`` if either carries one, else "length"."""
    for source in (result.extra or {}, getattr(problem.spec, "model_extra", None) or {}):
        if source.get("units"):
            return str(source["units"])
    return "length"


def _fmt(value) -> str:
    return "—" if value is None else f"{value:.4g}"


def _arrow(ax, tail, head, color, lw=2.0, gid="force-arrow", style="-|>"):
    arrow = FancyArrowPatch(tuple(tail), tuple(head), arrowstyle=style, mutation_scale=14, color=color, lw=lw,
                            shrinkA=0, shrinkB=0, zorder=6, gid=gid)
    ax.add_patch(arrow)
    return arrow


def draw(ax, problem: Problem, result: Result) -> Panel:
    """Draw the grip of ``result`` on ``ax`` (fixed limits, equal aspect); returns labels, handles, notes."""
    panel = Panel()
    obs = panel.obstacles
    poly = problem.polygon
    v = np.asarray(poly.vertices, dtype=float)
    size = float(np.ptp(v, axis=0).max()) or 1.0
    ax.fill(v[:, 0], v[:, 1], facecolor="#dde6f0", edgecolor="#34495e", linewidth=1.5, zorder=1)
    panel.handles.append(Patch(facecolor="#dde6f0", edgecolor="#34495e", label="part (vertex numbers grey, "
                               "edges e0, e1, … blue)"))
    centre = v.mean(axis=0)
    for i in range(poly.n):
        a, b = v[i], v[(i + 1) % poly.n]
        obs.segment(a, b, soft=True)
        out = -np.asarray(poly.inward_normal(i), float)
        panel.labels.append(Label(f"e{i}", tuple(0.5 * (a + b)), EDGE, 7, tuple(out), gid="edge-label"))
        radial = a - centre
        panel.labels.append(Label(str(i), tuple(a), "#7f8c8d", 7, tuple(radial / (np.linalg.norm(radial) or 1)),
                                  gid="vertex-label"))
    bounds = [v]
    g = problem.center
    if g is not None:
        ax.plot(g[0], g[1], marker="o", color="black", markersize=6, zorder=9, gid="point", linestyle="none")
        obs.point(g)
        panel.handles.append(Line2D([], [], marker="o", color="black", linestyle="none", label="G: centre of mass"))

    if result.status != "optimal" or not result.fingers:
        _no_grip(ax, result, panel)
    else:
        _fingers(ax, problem, result, panel, size, bounds)
        {"prehension": _prehension, "semiclosure": _semiclosure, "force-closure": _normals,
         "fourth-finger": _fourth}.get(result.problem, lambda *a: None)(ax, problem, result, panel, size, bounds)
    pts = np.vstack(bounds)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.12 * size + 0.05 * (hi - lo)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_autoscale_on(False)
    unit = units(problem, result)
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"y [{unit}]")
    ax.grid(True, color="#eeeeee", linewidth=0.6, zorder=0)
    ax.set_title(_title(result), fontsize=10)
    return panel


def _title(result: Result) -> str:
    if result.status == "optimal":
        return f"{result.name}: {result.objective.name} = {_fmt(result.objective.value)}"
    return f"{result.name}: NO GRIP ({result.status})"


def _no_grip(ax, result: Result, panel: Panel) -> None:
    """Say that there is no grip and why, in the cross-check's own words (title and notes, not over the part)."""
    details = dict(result.check.details or {})
    why = details.get("proof") or details.get("error") or details.get("reason") or result.solver.status
    panel.notes.append(f"{result.status.upper()}: no grip to draw. Why ({result.check.method}): {why}")
    if panel.obstacles.points:  # G, drawn before
        panel.labels.append(Label("G", panel.obstacles.points[0], "black", 9, (-1, -1), gid="g-label"))


def _fingers(ax, problem: Problem, result: Result, panel: Panel, size: float, bounds: list) -> None:
    forces = [f.force for f in result.fingers if f.force is not None and np.isfinite(f.force)]
    fmax = max(forces, default=0.0)
    if result.problem == "semiclosure" and (result.extra or {}).get("worst_direction") is not None:
        fmax = max(fmax, 1.0)  # one scale for the fingers and the unit push they answer
    panel.handles.append(Line2D([], [], color=FORCE, lw=2, marker=">", label="finger force (length ∝ magnitude; "
                                "label: finger: force)"))
    cones = False
    for k, f in enumerate(result.fingers):
        if f.point is None or f.direction is None:
            continue
        p, d = np.asarray(f.point, float), np.asarray(f.direction, float)
        force = f.force if f.force is not None and np.isfinite(f.force) else None
        scale = force / fmax if (force is not None and fmax > 0) else 1.0
        fixed = (f.extras or {}).get("fixed")
        colour = FORCE if fixed is not False or result.problem != "fourth-finger" else PUSH
        if scale > 1e-9:
            tail = p - d * ARROW * size * scale
            _arrow(ax, tail, p, colour)
            panel.obstacles.segment(tail, p)
            bounds.append(tail[None])
        else:  # a finger that does not push for this answer: its contact normal, dotted
            tail = p - d * 0.08 * size
            ax.plot([tail[0], p[0]], [tail[1], p[1]], linestyle=":", color=colour, lw=1.5, zorder=6, gid="idle")
            panel.obstacles.segment(tail, p)
        ax.plot(*p, marker="o", color=colour, markersize=5, zorder=7, gid="point", linestyle="none")
        panel.obstacles.point(p)
        for e in cone_edges((f.extras or {}).get("cone"), d):  # friction grasps: the cone's two edges
            q = p - e * 0.18 * size
            ax.plot([q[0], p[0]], [q[1], p[1]], color=NORMAL, lw=1, linestyle="-.", zorder=5, gid="cone")
            panel.obstacles.segment(q, p, soft=True)
            cones = True
        text = f"{k + 1}: {_fmt(force)}" if force is not None else f"{k + 1}"
        panel.labels.append(Label(text, tuple(0.5 * (tail + p)), colour, 8, tuple(-d), gid="finger-label"))
    if cones:
        panel.handles.append(Line2D([], [], color=NORMAL, lw=1, linestyle="-.", label="friction cone edges"))


def cone_edges(cone, direction: np.ndarray) -> list[np.ndarray]:
    """The two unit edge directions of a contact's friction cone from a finger's ``cone`` extra.

    Accepted: two 2-vectors (the edges), a dict with ``edges`` or with ``half_angle``/``mu``, or a number
    (the half-angle in radians).  Anything else draws no cone.
    """
    if cone is None:
        return []
    if isinstance(cone, dict):
        if "edges" in cone:
            cone = cone["edges"]
        elif "half_angle" in cone:
            cone = float(cone["half_angle"])
        elif "mu" in cone:
            cone = float(np.arctan(float(cone["mu"])))
        else:
            return []
    if isinstance(cone, (int, float)):
        c, s = np.cos(cone), np.sin(cone)
        return [np.array([c * direction[0] - s * sign * direction[1], s * sign * direction[0] + c * direction[1]])
                for sign in (1, -1)]
    try:
        edges = [np.asarray(e, float) for e in cone]
    except (TypeError, ValueError):
        return []
    if len(edges) != 2 or any(e.shape != (2,) for e in edges):
        return []
    return [e / (np.linalg.norm(e) or 1.0) for e in edges]


def _prehension(ax, problem: Problem, result: Result, panel: Panel, size: float, bounds: list) -> None:
    spec = problem.spec
    g = problem.center
    ax.plot(g[0], g[1], marker="o", markersize=11, markerfacecolor="none", markeredgecolor="black", zorder=8,
            gid="point", linestyle="none")
    ax.plot(g[0], g[1], marker="x", markersize=6, color="black", zorder=8, linestyle="none")
    panel.handles.append(Line2D([], [], marker="$\\otimes$", markersize=10, color="black", linestyle="none",
                                label=f"weight W = {spec.weight:g} at G, into the page"))
    panel.labels.append(Label(f"G, W = {spec.weight:g}", tuple(g), "black", 8, (1, -1), gid="g-label"))
    h = (result.extra or {}).get("H")
    if h is not None:
        h = np.asarray(h, float)
        for f in result.fingers:
            if f.point is not None:
                ax.plot([f.point[0], h[0]], [f.point[1], h[1]], linestyle="--", color=HCOL, lw=0.8, zorder=3)
                panel.obstacles.segment(f.point, h, soft=True)
        ax.plot(h[0], h[1], marker="x", color=HCOL, markersize=9, mew=2, zorder=8, gid="point", linestyle="none")
        panel.obstacles.point(h)
        bounds.append(h[None])
        panel.labels.append(Label("H", tuple(h), HCOL, 9, (1, 1), gid="h-label"))
        panel.handles.append(Line2D([], [], marker="x", color=HCOL, linestyle="--", lw=0.8, mew=2,
                                    label="H: the fingers' lines of action meet here"))
    else:
        grip = (result.extra or {}).get("grip", "")
        panel.notes.append(f"No H: this is an {grip or 'other'} grip (two parallel lines of action never meet); "
                           "the fingers balance by the lever rule instead.")
    mu = float(spec.friction)
    panel.notes.append(f"Fingers squeeze in the plane; friction (μ = {mu:g}) carries the weight W = "
                       f"{spec.weight:g} perpendicular to it. Per finger: normal force N, vertical friction load, "
                       "its share of W, and how much of the friction cone μN it uses:")
    for k, f in enumerate(result.fingers):
        ex = f.extras or {}
        load, use = ex.get("vertical_load"), ex.get("friction_share")
        where = f"edge {f.edge} at {f.at:.3g}" if f.edge is not None else f"vertex {f.vertex}"
        share = f"{100 * load / spec.weight:.0f} % of W" if load is not None and spec.weight else "—"
        panel.notes.append(f"  {k + 1} ({where}): N = {_fmt(f.force)}, load {_fmt(load)} ({share}), "
                           f"uses {_fmt(None if use is None else 100 * use)} % of μN")
    panel.notes.append(f"Total N = {_fmt(result.objective.value)} (bound W/μ = "
                       f"{_fmt((result.extra or {}).get('bound_W_over_mu'))}).")


def _semiclosure(ax, problem: Problem, result: Result, panel: Panel, size: float, bounds: list) -> None:
    g = problem.center
    u = (result.extra or {}).get("worst_direction")
    panel.labels.append(Label("G", tuple(g), "black", 9, (-1, -1), gid="g-label"))
    if u is None:
        return
    u = np.asarray(u, float) / (np.linalg.norm(u) or 1.0)
    fmax = max([f.force for f in result.fingers if f.force is not None] + [1.0])
    tip = g + ARROW * size * u / fmax  # the unit push on the fingers' scale
    _arrow(ax, g, tip, PUSH, lw=2.5, gid="push-arrow")
    panel.obstacles.segment(g, tip)
    bounds.append(tip[None])
    panel.labels.append(Label("worst push", tuple(tip), PUSH, 8, tuple(u), gid="push-label"))
    panel.handles.append(Line2D([], [], color=PUSH, lw=2.5, marker=">", label="worst unit push through G"))
    panel.handles.append(Line2D([], [], color=FORCE, lw=1.5, linestyle=":", label="finger idle against this push"))
    forces = ", ".join(f"{k + 1}: {_fmt(f.force)}" for k, f in enumerate(result.fingers))
    panel.notes.append(f"Worst unit push at G: direction ({u[0]:.3f}, {u[1]:.3f}). The four fingers' answer "
                       f"to it: {forces}; total {_fmt(sum(f.force or 0 for f in result.fingers))}.")
    idle = [str(k + 1) for k, f in enumerate(result.fingers) if not f.force]
    if idle:
        panel.notes.append(f"Finger(s) {', '.join(idle)} push 0 against this push; they answer pushes from "
                           "other directions (all four are needed for semiclosure).")
    panel.notes.append(f"{result.objective.name} = {_fmt(result.objective.value)} per unit push "
                       f"(cross-check {result.check.method}: {_fmt(result.check.value)}).")


def _normals(ax, problem: Problem, result: Result, panel: Panel, size: float, bounds: list) -> None:
    panel.labels.append(Label("G", tuple(problem.center), "black", 9, (-1, -1), gid="g-label"))
    for f in result.fingers:
        if f.point is None or f.direction is None:
            continue
        p, d = np.asarray(f.point, float), np.asarray(f.direction, float)
        q = p + 0.25 * size * d
        ax.plot([p[0], q[0]], [p[1], q[1]], linestyle="--", color=NORMAL, lw=1, zorder=4, gid="normal")
        panel.obstacles.segment(p, q, soft=True)
    panel.handles.append(Line2D([], [], color=NORMAL, linestyle="--", lw=1, label="contact normal (inward)"))
    panel.notes.append(f"Frictionless fingers push along the inward contact normals. ε = "
                       f"{_fmt(result.objective.value)} is the radius of the largest ball about the origin inside "
                       "the hull of the four unit wrenches (right): the grip resists every wrench up to that size.")
    panel.notes.append("Finger labels: each finger's share β of a unit squeeze (Σβ = 1, Σβω = 0: the forces "
                       "that balance each other with no load).")


def _fourth(ax, problem: Problem, result: Result, panel: Panel, size: float, bounds: list) -> None:
    """Paper 001's Fig. 4b/5b: where on its edge the free finger gives closure (τ ∈ R4 ∩ R_fc)."""
    panel.labels.append(Label("G", tuple(problem.center), "black", 9, (-1, -1), gid="g-label"))
    ex = result.extra
    free = int(ex.get("free_finger", -1))
    panel.handles.append(Line2D([], [], color=PUSH, lw=2, marker=">", label="free (fourth) finger at its optimum"))
    rng, rfc = interval(ex.get("torque_range")), interval(ex.get("R_fc"))
    if rng is None or rfc is None or not 0 <= free < len(result.fingers) or result.fingers[free].edge is None:
        return
    lo, hi = max(rng[0], rfc[0]), min(rng[1], rfc[1])
    if lo > hi:
        panel.notes.append("No position on the free finger's edge closes the grip.")
        return
    edge = result.fingers[free].edge
    tau0, tau1 = problem.polygon.torque_line(edge, problem.center)
    ats = np.clip(sorted([(lo - tau0) / tau1, (hi - tau0) / tau1]), 0.0, 1.0)
    out = np.asarray(problem.polygon.inward_normal(edge), float) * 0.03 * size  # just inside the edge, not on it
    pts = np.array([problem.polygon.point(edge, a) for a in ats]) + out
    ax.plot(pts[:, 0], pts[:, 1], color="black", linewidth=5, solid_capstyle="butt", zorder=4, gid="range")
    panel.obstacles.segment(pts[0], pts[1])
    panel.handles.append(Line2D([], [], color="black", lw=5, label="free finger: closure range on its edge"))
    panel.notes.append(f"The free finger {free + 1} closes the grip anywhere on the black bar (edge {edge}, "
                       f"fractions {ats[0]:.3g}–{ats[1]:.3g}); ε is largest at the drawn position.")
