"""The grip panel: the part, G, the contacts, force arrows scaled by magnitude, and what each family adds.

The common parts (outline, G, fingers, legend) are drawn here; what a kind adds (prehension's weight, H and
friction loads, semiclosure's worst push, force closure's normals, a fourth finger's closure range) is the
family's plot hook, found through the registry (:func:`optigrip.models.registry.plot_hook`) and handed the
axes and the :class:`Panel`, whose helpers (:meth:`Panel.label`, :meth:`Panel.arrow`, :meth:`Panel.handle`,
colours, ``size``) mean a hook needs nothing from this package.  Labels are not placed here: the panel
returns them with the obstacles they must avoid, and :mod:`.labels` places them once the layout is fixed.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Patch

from optigrip.models import registry
from optigrip.models.result import Extras, Result
from optigrip.models.spec import Problem
from optigrip.reporting.plots import robust
from optigrip.reporting.plots.labels import Label, Obstacles

FORCE = "#c0392b"
PUSH = "#8e44ad"
HCOL = "#e67e22"
NORMAL = "#16a085"
EDGE = "#2980b9"
#: longest force arrow as a fraction of the part's size
ARROW = 0.3
COLOURS = {"force": FORCE, "push": PUSH, "H": HCOL, "normal": NORMAL, "edge": EDGE}


@dataclass
class Panel:
    """What a drawn panel hands on: labels to place, obstacles, legend handles and lines of notes; and what
    a family's plot hook draws with (``ax``, the part's ``size``, the data ``bounds`` to keep in view, the
    colours, the arrow length :data:`ARROW`, and the helpers below)."""

    labels: list[Label] = field(default_factory=list)
    obstacles: Obstacles = field(default_factory=Obstacles)
    handles: list = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    ax: object = None
    size: float = 1.0
    bounds: list = field(default_factory=list)
    colours: dict = field(default_factory=lambda: dict(COLOURS))
    arrow_length: float = ARROW

    def label(self, text: str, anchor, color: str = "black", size: float = 8.0, prefer=(1.0, 1.0),
              gid: str = "label") -> None:
        """A text placed near ``anchor`` once the layout is fixed, preferably towards ``prefer``."""
        self.labels.append(Label(text, tuple(anchor), color, size, tuple(prefer), gid=gid))

    def arrow(self, tail, head, color: str, lw: float = 2.0, gid: str = "force-arrow"):
        """An arrow from ``tail`` to ``head`` that labels avoid."""
        patch = _arrow(self.ax, tail, head, color, lw=lw, gid=gid)
        self.obstacles.segment(tail, head)
        return patch

    def handle(self, label: str, **line) -> None:
        """A legend entry drawn as a line/marker (``Line2D`` keyword arguments)."""
        self.handles.append(Line2D([], [], label=label, **line))

    def keep_in_view(self, point) -> None:
        """Widen the panel's limits to include ``point``."""
        self.bounds.append(np.asarray(point, float)[None])

    def fmt(self, value) -> str:
        """A number as the figures print it (4 significant digits, ``—`` for None)."""
        return _fmt(value)


def units(problem: Problem, result: Result) -> str:
    """The length unit to print: the result's or problem's ``units`` if either carries one, else "length"."""
    given = getattr(problem.spec, "model_extra", None) or {}
    carried = getattr(result, "units", None)
    for unit in (getattr(carried, "length", None), getattr(result.extras, "units", None), given.get("units")):
        if unit:
            return str(unit)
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
    poly = problem.polygon
    v = np.asarray(poly.vertices, dtype=float)
    size = float(np.ptp(v, axis=0).max()) or 1.0
    panel = Panel(ax=ax, size=size)
    obs = panel.obstacles
    ax.fill(v[:, 0], v[:, 1], facecolor="#dde6f0", edgecolor="#34495e", linewidth=1.5, zorder=1)
    panel.handles.append(Patch(facecolor="#dde6f0", edgecolor="#34495e", label="part (vertex numbers grey, "
                               "edges e0, e1, … blue)"))
    holes = [np.asarray(h, dtype=float) for h in getattr(poly, "holes", ())]
    for h in holes:  # holes move G (the area centroid with them subtracted), so they are drawn
        ax.fill(h[:, 0], h[:, 1], facecolor="white", edgecolor="#34495e", linewidth=1.2, zorder=1.5, gid="hole")
        for a, b in zip(h, np.roll(h, -1, axis=0)):
            obs.segment(a, b, soft=True)
    if holes:
        panel.handles.append(Patch(facecolor="white", edgecolor="#34495e", label="hole"))
    centre = v.mean(axis=0)
    labelled = labelled_edges(v, {f.edge for f in result.fingers if f.edge is not None}, size)
    for i in range(poly.n):
        a, b = v[i], v[(i + 1) % poly.n]
        obs.segment(a, b, soft=True)
        if i not in labelled:
            continue
        out = -np.asarray(poly.inward_normal(i), float)
        panel.labels.append(Label(f"e{i}", tuple(0.5 * (a + b)), EDGE, 7, tuple(out), gid="edge-label"))
        radial = a - centre
        panel.labels.append(Label(str(i), tuple(a), "#7f8c8d", 7, tuple(radial / (np.linalg.norm(radial) or 1)),
                                  gid="vertex-label"))
    if len(labelled) < poly.n:
        panel.notes.append(f"Short edges (a flattened arc) are labelled sparsely: {len(labelled)} of {poly.n} "
                           "edges carry their number (every edge with a finger does).")
    bounds = panel.bounds
    bounds.append(v)
    # a result without its family's record (objective: robust) gets no family decorations
    hook = registry.plot_hook(result.problem) if type(result.extras) is not Extras else None
    g = problem.center
    if g is not None:
        ax.plot(g[0], g[1], marker="o", color="black", markersize=6, zorder=9, gid="point", linestyle="none")
        obs.point(g)
        panel.handles.append(Line2D([], [], marker="o", color="black", linestyle="none", label="G: centre of mass"))

    if result.status != "optimal" or not result.fingers:
        _no_grip(ax, result, panel, hook)
        if hook is not None and hasattr(hook, "draw_no_grip"):  # what the problem fixed, and why it fails
            hook.draw_no_grip(ax, problem, result, panel)
    else:
        _fingers(ax, problem, result, panel, size, bounds, hook)
        if hook is not None:
            hook.draw(ax, problem, result, panel)
        robust.draw(ax, result, panel)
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


#: Edges at least this fraction of the part's size always carry their label; shorter ones (a flattened
#: arc) only once this much boundary has passed since the last label.
LABEL_EDGE = 0.08


def labelled_edges(v: np.ndarray, keep: set[int], size: float) -> set[int]:
    """The edges whose ``e<i>`` (and vertex) labels are drawn: every edge of at least :data:`LABEL_EDGE`
    of the part's size, every edge in ``keep`` (those with a finger), and of the runs of shorter edges
    one every :data:`LABEL_EDGE` of boundary, so a flattened arc's labels do not pile up."""
    lengths = np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1)
    long = lengths >= LABEL_EDGE * size
    out, since = set(), np.inf
    for i, length in enumerate(lengths):
        if long[i] or i in keep or since >= LABEL_EDGE * size:
            out.add(i)
            since = 0.0
        since += length
    return out


def why_no_grip(result: Result, hook=None) -> str:
    """Why there is no grip: the family's own explanation (its hook's ``why_no_grip``), else the check's
    words (``proof``, ``error``, ``reason``), else the solver's status."""
    own = getattr(hook, "why_no_grip", lambda r: None)(result) if hook is not None else None
    details = dict(result.check.details or {})
    return (own or details.get("proof") or details.get("error") or details.get("reason")
            or getattr(result.extras, "reason", None) or result.solver.status)


def _no_grip(ax, result: Result, panel: Panel, hook=None) -> None:
    """Say that there is no grip and why, in the cross-check's own words (title and notes, not over the part)."""
    why = why_no_grip(result, hook)
    panel.notes.append(f"{result.status.upper()}: no grip to draw. Why ({result.check.method}): {why}")
    if panel.obstacles.points:  # G, drawn before
        panel.labels.append(Label("G", panel.obstacles.points[0], "black", 9, (-1, -1), gid="g-label"))


def _fingers(ax, problem: Problem, result: Result, panel: Panel, size: float, bounds: list, hook=None) -> None:
    forces = [f.force for f in result.fingers if f.force is not None and np.isfinite(f.force)]
    fmax = max(forces, default=0.0)
    # a hook may put another arrow on the fingers' scale (semiclosure: the unit push they answer)
    fmax = max(fmax, getattr(hook, "force_scale_floor", lambda r: 0.0)(result))
    pushes = getattr(hook, "pushing", lambda r, f: False)  # fingers drawn in the push colour (a free 4th)
    label = ("finger force (length ∝ magnitude; label: finger: force)" if forces else
             "finger at its contact, along the inward normal (label: finger)")  # ε grips carry no forces
    panel.handles.append(Line2D([], [], color=FORCE, lw=2, marker=">", label=label))
    cones = False
    for k, f in enumerate(result.fingers):
        if f.point is None or f.direction is None:
            continue
        p, d = np.asarray(f.point, float), np.asarray(f.direction, float)
        force = f.force if f.force is not None and np.isfinite(f.force) else None
        scale = force / fmax if (force is not None and fmax > 0) else 1.0
        colour = PUSH if pushes(result, f) else FORCE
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
        for e in cone_edges(getattr(f.extras, "cone", None), d):  # a finger record with a ``cone``: its edges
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
