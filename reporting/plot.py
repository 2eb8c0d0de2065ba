"""Figures of a grip (matplotlib, headless): the polygon, G, the contacts, force arrows scaled by
magnitude, H for prehension, and for the fourth finger the ε(τ4) curve of paper 001's Figures 4–5.

The face distances of the curve are recomputed here with numpy from the unit wrenches the force-closure
family reports (``extra["wrenches"]``), not taken from its code.
"""
from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: never open a window, whatever the environment says

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from optigrip.models.result import Result  # noqa: E402
from optigrip.models.spec import Problem  # noqa: E402

FORMATS = {".png": "png", ".svg": "svg"}


def plot_format(path: str | Path) -> str:
    """``png`` or ``svg`` from a file name; anything else is an input error."""
    from optigrip.models.errors import InputError

    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise InputError(f"plot file must end in .png or .svg, got {str(path)!r}", key="--plot")
    return fmt


def path_for(path: str | Path, name: str, many: bool) -> Path:
    """The plot file of problem ``name``: ``path`` itself for one problem, else ``stem-name.suffix``."""
    path = Path(path)
    if not many:
        return path
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
    return path.with_name(f"{path.stem}-{safe}{path.suffix}")


# --- wrench-space geometry (independent numpy) ----------------------------------------------------
def face_distances(w: np.ndarray) -> np.ndarray:
    """Distance from the origin to the plane of each face of the tetrahedron of the 4 wrenches ``w``.

    Entry m is the face opposite wrench m (through the other three, in index order).
    """
    out = np.empty(4)
    for m in range(4):
        a, b, c = (w[i] for i in range(4) if i != m)
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n)
        out[m] = abs(float(n @ a)) / norm if norm > 0 else 0.0
    return out


def closes(w: np.ndarray) -> bool:
    """Force closure: (−1)^m det(others) has one strict sign for all m (origin inside the hull)."""
    dets = np.array([(-1) ** m * np.linalg.det(np.delete(w, m, axis=0)) for m in range(4)])
    scale = max(1.0, float(np.abs(dets).max()))
    return bool(np.all(dets > 1e-12 * scale) or np.all(dets < -1e-12 * scale))


def epsilon_curve(wrenches: Sequence[Sequence[float]], free: int, taus: np.ndarray, weight: float = 1.0):
    """Face distances D_m(τ) (shape len(taus) x 4) and ε(τ) (0 where the grip does not close).

    ``weight`` is λ: the free wrench's third entry is λ·τ.
    """
    w = np.array(wrenches, dtype=float)
    dist = np.empty((len(taus), 4))
    eps = np.empty(len(taus))
    for i, tau in enumerate(taus):
        w[free, 2] = weight * tau
        dist[i] = face_distances(w)
        eps[i] = dist[i].min() if closes(w) else 0.0
    return dist, eps


def _interval(value: Any) -> tuple[float, float] | None:
    """(lo, hi) from a [lo, hi] pair whose ends may be None/±inf; None when absent or empty."""
    if value is None:
        return None
    if isinstance(value, dict):
        value = (value.get("lo", value.get("low")), value.get("hi", value.get("high")))
    if len(value) == 2 and not isinstance(value[0], (list, tuple)):
        lo, hi = (-math.inf if value[0] is None else float(value[0]), math.inf if value[1] is None else float(value[1]))
        return (lo, hi) if lo <= hi else None
    return None


# --- drawing ------------------------------------------------------------------------------------
def _draw_grip(ax, problem: Problem, result: Result) -> None:
    poly = problem.polygon
    v = np.asarray(poly.vertices, dtype=float)
    ax.fill(v[:, 0], v[:, 1], facecolor="#dde6f0", edgecolor="#34495e", linewidth=1.5, zorder=1)
    for i, (x, y) in enumerate(v):
        ax.annotate(str(i), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7, color="#7f8c8d")
    size = float(np.ptp(v, axis=0).max()) or 1.0
    for i in range(poly.n):  # edge numbers just outside the edge midpoints
        mid = 0.5 * (v[i] + v[(i + 1) % poly.n]) - 0.035 * size * np.asarray(poly.inward_normal(i), float)
        ax.annotate(f"e{i}", mid, fontsize=7, color="#2980b9", ha="center", va="center", alpha=0.8)
    g = problem.center
    if g is not None:
        ax.plot(g[0], g[1], marker="o", color="black", markersize=6, zorder=5)
        ax.annotate("G", (g[0], g[1]), textcoords="offset points", xytext=(5, -10), fontsize=9)
    forces = [f.force for f in result.fingers if f.force is not None and np.isfinite(f.force)]
    fmax = max(forces) if forces else None
    h = result.extra.get("H") if result.extra else None
    for k, f in enumerate(result.fingers):
        if f.point is None or f.direction is None:
            continue
        p, d = np.asarray(f.point, float), np.asarray(f.direction, float)
        scale = (f.force / fmax) if (fmax and f.force is not None and fmax > 0) else 1.0
        length = 0.3 * size * max(scale, 0.05)
        tail = p - d * length
        ax.annotate("", xy=p, xytext=tail, zorder=6,
                    arrowprops={"arrowstyle": "-|>", "color": "#c0392b", "lw": 2, "shrinkA": 0, "shrinkB": 0})
        ax.plot(*p, marker="o", color="#c0392b", markersize=5, zorder=7)
        ax.update_datalim([tail])  # keep whole arrows in view
        label = f"{k + 1}" + (f": {f.force:.3g}" if f.force is not None else "")
        ax.annotate(label, p, textcoords="offset points", xytext=tuple(-16 * d + (2, -4)), fontsize=8,
                    color="#c0392b", ha="right" if d[0] > 0.3 else "left", annotation_clip=False)
        if h is not None:
            ax.plot([p[0], h[0]], [p[1], h[1]], linestyle="--", color="#e67e22", linewidth=0.8, zorder=3)
    if has_curve(result):
        _draw_free_segment(ax, problem, result)
    if h is not None:
        ax.plot(h[0], h[1], marker="x", color="#e67e22", markersize=9, mew=2, zorder=8)
        ax.annotate("H", (h[0], h[1]), textcoords="offset points", xytext=(5, 5), fontsize=9, color="#e67e22")
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.2)
    ax.set_title(f"{result.name}: {result.objective.name} = {_fmt(result.objective.value)}", fontsize=10)


def _draw_free_segment(ax, problem: Problem, result: Result) -> None:
    """Paper 001's Fig. 4b/5b: where on its edge the free finger gives closure (τ ∈ R4 ∩ R_fc)."""
    ex = result.extra
    free = int(ex["free_finger"])
    rng, rfc = _interval(ex.get("torque_range")), _interval(ex.get("R_fc"))
    if rng is None or rfc is None or free >= len(result.fingers) or result.fingers[free].edge is None:
        return
    lo, hi = max(rng[0], rfc[0]), min(rng[1], rfc[1])
    if lo > hi:
        return
    edge = result.fingers[free].edge
    tau0, tau1 = problem.polygon.torque_line(edge, problem.center)
    ats = np.clip(sorted([(lo - tau0) / tau1, (hi - tau0) / tau1]), 0.0, 1.0)
    pts = np.array([problem.polygon.point(edge, a) for a in ats])
    ax.plot(pts[:, 0], pts[:, 1], color="black", linewidth=5, solid_capstyle="butt", zorder=4,
            label="free finger: closure range")
    ax.legend(fontsize=7, loc="best")


def _fmt(value) -> str:
    return "—" if value is None else f"{value:.6g}"


def _draw_curve(ax, problem: Problem, result: Result) -> None:
    ex = result.extra
    free = int(ex["free_finger"])
    rng = _interval(ex.get("torque_range"))
    rfc = _interval(ex.get("R_fc"))
    tau_opt = ex.get("tau_opt")
    weight = float(ex.get("torque_weight", 1.0))  # the λ the solve used (auto resolved)
    lo, hi = rng if rng is not None else (-3.0, 3.0)
    pad = 0.6 * max(hi - lo, 1.0)
    finite = [x for x in (rfc or ()) if np.isfinite(x)]
    a, b = min([lo - pad, *finite]), max([hi + pad, *finite])
    taus = np.linspace(a, b, 1201)
    dist, eps = epsilon_curve(ex["wrenches"], free, taus, weight)
    for m in range(4):
        style = ":" if m == free else "-"
        label = f"D{m + 1} (face opposite {m + 1}{', fixed' if m == free else ''})"
        ax.plot(taus, dist[:, m], style, linewidth=1, label=label)
    ax.plot(taus, eps, color="black", linewidth=2.2, label="ε(τ4) (0 outside R_fc)")
    if rfc is not None:
        ax.axvspan(max(rfc[0], a), min(rfc[1], b), color="#2ecc71", alpha=0.12, label="R_fc")
    if rng is not None:
        ax.axvline(lo, color="#7f8c8d", linestyle="--", linewidth=1)
        ax.axvline(hi, color="#7f8c8d", linestyle="--", linewidth=1, label="edge range R4")
        if rfc is not None and max(lo, rfc[0]) <= min(hi, rfc[1]):  # the paper's dark segment R4 ∩ R_fc
            ax.plot([max(lo, rfc[0]), min(hi, rfc[1])], [0, 0], color="black", linewidth=5, solid_capstyle="butt",
                    label="R4 ∩ R_fc")
    if tau_opt is not None:
        w = np.array(ex["wrenches"], dtype=float)
        w[free, 2] = weight * float(tau_opt)
        q = face_distances(w).min() if closes(w) else 0.0
        ax.plot([tau_opt], [q], marker="o", markersize=9, markerfacecolor="white", markeredgecolor="black",
                zorder=9, label=f"optimum τ4 = {float(tau_opt):.4g}, ε = {q:.4g}")
    top = float(np.nanmax(dist[np.isfinite(dist)])) if np.isfinite(dist).any() else 1.0
    ax.set_ylim(0, 1.1 * top)
    ax.set_xlim(a, b)
    ax.set_xlabel("τ4 (torque of the free finger)")
    ax.set_ylabel("distance to face")
    ax.set_title("fourth finger: ε(τ4)", fontsize=10)
    ax.legend(fontsize=7, loc="best")


def has_curve(result: Result) -> bool:
    ex = result.extra or {}
    return result.problem == "fourth-finger" and "wrenches" in ex and "free_finger" in ex


def figure_for(problem: Problem, result: Result) -> Figure:
    """The figure of one result: the grip, and the ε(τ4) curve for a fourth-finger problem."""
    panels = []
    if problem.polygon is not None:
        panels.append(_draw_grip)
    if has_curve(result):
        panels.append(_draw_curve)
    if not panels:  # raw form without the wrenches: say so rather than draw nothing
        fig = Figure(figsize=(5, 3))
        ax = fig.add_subplot()
        ax.text(0.5, 0.5, f"{result.name}: nothing to draw ({result.status})", ha="center", va="center")
        ax.set_axis_off()
        return fig
    fig = Figure(figsize=(6 * len(panels), 5), layout="constrained")
    for i, draw in enumerate(panels):
        draw(fig.add_subplot(1, len(panels), i + 1), problem, result)
    return fig


def save(problem: Problem, result: Result, path: str | Path) -> Path:
    """Write the figure of ``result`` to ``path`` (PNG or SVG by suffix)."""
    path = Path(path)
    fmt = plot_format(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure_for(problem, result).savefig(path, format=fmt, dpi=110)
    return path


def to_bytes(fig: Figure, fmt: str = "png") -> bytes:
    """The figure encoded as PNG or SVG bytes (for embedding in reports)."""
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=100)
    return buf.getvalue()
