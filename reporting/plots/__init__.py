"""Figures of a result, drawn headless on a :class:`matplotlib.figure.Figure` with an Agg canvas (no pyplot
state, no global backend switch, so importing this never changes a notebook's backend).

One figure per result, top to bottom: the grip (and beside it the wrench hull for force closure, or paper
001's ε(τ4) curve for a fourth finger); a strip with the legends and notes that say what is drawn; for a
search, the ranked grips as small multiples and every ranked candidate's value.  Labels are placed last,
after the layout is frozen, by :mod:`.labels`.
"""
from __future__ import annotations

import io
import textwrap

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from optigrip.models import registry
from optigrip.models.result import Extras, Result
from optigrip.models.spec import Problem
from optigrip.reporting.plots import grip, search, wrench
from optigrip.reporting.plots.geometry import closes, epsilon_curve, face_distances
from optigrip.reporting.plots.labels import freeze, place

__all__ = ["closes", "epsilon_curve", "face_distances", "figure_for", "has_curve", "has_hull", "to_bytes"]

NOTE_SIZE = 7.5
PANEL_W = 6.0


def extra_panels(result: Result) -> tuple[str, ...]:
    """The wrench-space panels the result's family asks for beside the grip (its plot hook's ``panels``)."""
    if type(result.extras) is Extras:  # no family record (objective: robust): no family panels
        return ()
    hook = registry.plot_hook(result.problem)
    return tuple(getattr(hook, "panels", lambda r: ())(result)) if hook is not None else ()


def has_curve(result: Result) -> bool:
    """The family asks for paper 001's ε(τ4) curve (a fourth finger with its wrenches and free finger)."""
    return "curve" in extra_panels(result)


def has_hull(result: Result) -> bool:
    """The family asks for the hull panel (a force-closure grip with four unit wrenches)."""
    return "hull" in extra_panels(result)


def _empty(result: Result) -> Figure:
    fig = Figure(figsize=(6, 3))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    why = (result.check.details or {}).get("proof") or (result.check.details or {}).get("error") or ""
    text = f"{result.name}: nothing to draw ({result.status}). {why}"
    ax.text(0.5, 0.5, "\n".join(textwrap.wrap(text, 70)), ha="center", va="center", fontsize=9)
    ax.set_axis_off()
    return fig


def figure_for(problem: Problem, result: Result) -> Figure:
    """The figure of one result (see the module docstring for what it holds)."""
    main = []
    if problem.polygon is not None:
        main.append("grip")
    wanted = extra_panels(result)
    if "hull" in wanted and problem.polygon is not None:
        main.append("hull")
    if "curve" in wanted:
        main.append("curve")
    hook = registry.plot_hook(result.problem)
    own = [name for name in wanted if name not in ("hull", "curve") and hasattr(hook, "draw_panel")]
    main += own  # a family's own panels, drawn by its hook's ``draw_panel(name, ax, problem, result)``
    if not main:
        return _empty(result)
    ranked = problem.polygon is not None and search.wanted(result)
    width = PANEL_W * len(main) + (2.5 if len(main) == 1 else 0.0)
    fig = Figure(figsize=(width, 1), layout="constrained")
    FigureCanvasAgg(fig)
    heights = [4.6, 1.0] + ([3.0] if ranked else [])
    gs = fig.add_gridspec(len(heights), 1, height_ratios=heights)
    top = gs[0].subgridspec(1, len(main))
    legends, notes, grip_panel, grip_ax = [], [], None, None
    for i, kind in enumerate(main):
        if kind == "grip":
            grip_ax = fig.add_subplot(top[0, i])
            grip_panel = grip.draw(grip_ax, problem, result)
            legends.append(grip_panel.handles)
            notes += grip_panel.notes
        elif kind == "hull":
            notes += wrench.draw_hull(fig.add_subplot(top[0, i], projection="3d"), problem, result)
            legends.append(wrench.hull_handles())
        elif kind == "curve":
            legends.append(wrench.draw_curve(fig.add_subplot(top[0, i]), problem, result))
        else:
            proj = getattr(hook, "projection", lambda name: None)(kind)
            legends.append(hook.draw_panel(kind, fig.add_subplot(top[0, i], projection=proj), problem, result))
    # the strip under the panels: one legend per panel, then the notes, each in its own axes (covers nothing)
    n_lines, chars = _note_lines(notes, width, len(legends))
    rows = max(max((len(h) for h in legends), default=0) * 0.2 + 0.2, n_lines * 0.15 + 0.2)
    heights[1] = rows
    gs.set_height_ratios(heights)
    fig.set_size_inches(width, sum(heights))
    strip = gs[1].subgridspec(1, len(legends) + (1 if notes else 0),
                              width_ratios=[1.0] * len(legends) + ([1.6] if notes else []))
    for i, handles in enumerate(legends):
        ax = fig.add_subplot(strip[0, i])
        ax.set_axis_off()
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0, 1), fontsize=NOTE_SIZE, frameon=False,
                  borderaxespad=0)
    if notes:
        ax = fig.add_subplot(strip[0, len(legends)])
        ax.set_axis_off()
        wrapped = "\n".join(line for note in notes for line in textwrap.wrap(note, chars, subsequent_indent="  "))
        ax.text(0, 1, wrapped, va="top", ha="left", fontsize=NOTE_SIZE, transform=ax.transAxes, gid="notes")
    if ranked:
        k = min(len(search.entries(result)), 5)
        row = gs[2].subgridspec(1, k + 2, width_ratios=[1] * k + [0.25, 2.2])
        search.draw_multiples([fig.add_subplot(row[0, j]) for j in range(k)], problem, result)
        spacer = fig.add_subplot(row[0, k])
        spacer.set_axis_off()
        search.draw_bars(fig.add_subplot(row[0, k + 1]), result)
    renderer = freeze(fig)
    if grip_panel is not None:
        place(grip_ax, grip_panel.labels, grip_panel.obstacles, renderer)
    return fig


def _note_lines(notes: list[str], width: float, n_legends: int) -> tuple[int, int]:
    """(wrapped line count, characters per line) of the notes in their share of the strip."""
    share = 1.6 / (n_legends + 1.6) * width
    chars = max(40, int(share * 72 / (NOTE_SIZE * 0.62)))
    return sum(len(textwrap.wrap(n, chars)) for n in notes), chars


def to_bytes(fig: Figure, fmt: str = "png") -> bytes:
    """The figure encoded as PNG or SVG bytes (for embedding in reports)."""
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=100)
    return buf.getvalue()
