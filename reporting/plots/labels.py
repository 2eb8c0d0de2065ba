"""A label placement pass: put each text label where its box touches no arrow, point or other label.

Labels are anchored at a data point and offset in points; the pass tries offsets on rings of growing
radius around the anchor (the preferred direction first) and keeps the first whose rendered box (text
extent from the renderer) stays inside the axes and clear of every obstacle.  Obstacles are line
segments (arrows, polygon edges) and points (markers) in data coordinates.  It runs after the layout is
fixed (:func:`freeze`), so display coordinates do not move afterwards.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from matplotlib.patches import FancyArrowPatch
from matplotlib.path import Path
from matplotlib.transforms import Bbox

#: pixels kept free around a label box
PAD = 2.0
RADII = (7, 12, 18, 26, 36, 48, 62)  # points
ANGLES = 16


@dataclass(frozen=True)
class Label:
    """A text to place near ``anchor`` (data coordinates), preferably towards ``prefer`` (a unit vector)."""

    text: str
    anchor: tuple[float, float]
    color: str = "black"
    size: float = 8.0
    prefer: tuple[float, float] = (1.0, 1.0)
    gid: str = "label"
    weight: str = "normal"


@dataclass
class Obstacles:
    """What labels must not cover: segments and points (data coordinates), soft segments tried to avoid."""

    segments: list[tuple[tuple[float, float], tuple[float, float]]] = field(default_factory=list)
    points: list[tuple[float, float]] = field(default_factory=list)
    soft: list[tuple[tuple[float, float], tuple[float, float]]] = field(default_factory=list)

    def segment(self, a, b, soft: bool = False) -> None:
        (self.soft if soft else self.segments).append((tuple(map(float, a)), tuple(map(float, b))))

    def point(self, p) -> None:
        self.points.append(tuple(map(float, p)))


def freeze(fig) -> object:
    """Draw once so the layout settles, then switch the layout engine off; returns the renderer."""
    fig.canvas.draw()
    fig.set_layout_engine("none")
    return fig.canvas.get_renderer()


def _hits(box: Bbox, segs_px: Sequence[np.ndarray], pts_px: np.ndarray, point_r: float) -> bool:
    for seg in segs_px:
        if Path(seg).intersects_bbox(box, filled=False):
            return True
        if box.contains(*seg[0]) or box.contains(*seg[1]):
            return True
    if len(pts_px):
        grown = box.padded(point_r)
        inside = ((pts_px[:, 0] >= grown.x0) & (pts_px[:, 0] <= grown.x1)
                  & (pts_px[:, 1] >= grown.y0) & (pts_px[:, 1] <= grown.y1))
        if inside.any():
            return True
    return False


def _on_path(box: Bbox, path: Path) -> bool:
    if path.intersects_bbox(box, filled=False):
        return True
    return any(box.contains(v[-2], v[-1]) for v, code in path.iter_segments(simplify=False) if code != Path.CLOSEPOLY)


def _on_marker(box: Bbox, p, r: float) -> bool:
    near = box.padded(r)
    return near.x0 <= p[0] <= near.x1 and near.y0 <= p[1] <= near.y1


def _markers(ax, renderer) -> list[tuple[np.ndarray, float]]:
    out = []
    for line in ax.get_lines():
        if line.get_marker() in (None, "None", "", " "):
            continue
        xy = ax.transData.transform(np.c_[line.get_xdata(), line.get_ydata()])
        r = renderer.points_to_pixels(line.get_markersize() / 2)
        out += [(p, r) for p in xy]
    return out


def _offsets(prefer) -> list[tuple[float, float]]:
    base = math.atan2(prefer[1], prefer[0])
    order = sorted(range(ANGLES), key=lambda k: min(k, ANGLES - k))  # nearest the preferred angle first
    out = []
    for r in RADII:
        for k in order:
            for sign in ((1, -1) if 0 < k < ANGLES / 2 else (1,)):
                a = base + sign * 2 * math.pi * k / ANGLES
                out.append((r * math.cos(a), r * math.sin(a)))
    return out


def place(ax, labels: Sequence[Label], obstacles: Obstacles, renderer, taken: list[Bbox] | None = None) -> list:
    """Add ``labels`` to ``ax`` at clear offsets; returns the annotations (placed boxes go into ``taken``).

    A label that finds no clear spot goes to the spot with the fewest soft conflicts among those clear of
    hard obstacles, else to its preferred spot — and the figure tests then fail, as they should.
    """
    taken = [] if taken is None else taken
    to_px = ax.transData.transform
    hard = [to_px(np.array(s)) for s in obstacles.segments]
    soft = [to_px(np.array(s)) for s in obstacles.soft]
    # what is drawn, as drawn: arrow outlines (heads included) and markers (with their size)
    arrows = [p.get_transform().transform_path(p.get_path()) for p in ax.patches if isinstance(p, FancyArrowPatch)]
    markers = _markers(ax, renderer)
    pts = to_px(np.array(obstacles.points)) if obstacles.points else np.empty((0, 2))
    point_r = 4.0 * renderer.points_to_pixels(1.0)
    inner = ax.get_window_extent(renderer).padded(-PAD)
    out = []
    for lab in labels:
        ann = ax.annotate(lab.text, lab.anchor, xytext=(0, 0), textcoords="offset points", fontsize=lab.size,
                          color=lab.color, ha="center", va="center", annotation_clip=False, zorder=20,
                          fontweight=lab.weight, gid=lab.gid)
        best, fallback = None, None
        home = ann.get_window_extent(renderer)  # the box at offset 0; candidates are its translates
        for off in _offsets(lab.prefer):
            dx, dy = renderer.points_to_pixels(off[0]), renderer.points_to_pixels(off[1])
            box = Bbox.from_extents(home.x0 + dx, home.y0 + dy, home.x1 + dx, home.y1 + dy).padded(PAD)
            if not (inner.x0 <= box.x0 and box.x1 <= inner.x1 and inner.y0 <= box.y0 and box.y1 <= inner.y1):
                continue
            if (any(box.overlaps(t) for t in taken) or _hits(box, hard, pts, point_r)
                    or any(_on_path(box, a) for a in arrows) or any(_on_marker(box, m, r) for m, r in markers)):
                continue
            if not _hits(box, soft, np.empty((0, 2)), 0):
                best = off
                break
            fallback = fallback or off
        chosen = best or fallback or _offsets(lab.prefer)[0]
        ann.xyann = chosen
        box = ann.get_window_extent(renderer)
        if math.hypot(*chosen) > 20:  # far from its anchor: a thin leader line to the nearest side of the box
            a_px = to_px(lab.anchor)
            near = (min(max(a_px[0], box.x0), box.x1), min(max(a_px[1], box.y0), box.y1))
            ends = ax.transData.inverted().transform(np.array([a_px, near]))
            ax.plot(ends[:, 0], ends[:, 1], color=lab.color, lw=0.6, alpha=0.7, zorder=19, gid="leader")
        taken.append(ann.get_window_extent(renderer).padded(PAD))
        out.append(ann)
    return out
