"""Wrench-space panels: the 3-D hull of the unit wrenches with its largest inscribed ball (what ε is), and
paper 001's ε(τ4) curve for a fourth finger.  Both recompute their geometry with :mod:`.geometry`.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np
from matplotlib.patches import Patch

from optigrip.models.result import Result
from optigrip.models.spec import Problem
from optigrip.reporting.plots.geometry import closes, epsilon_curve, face_distances, interval


def _hull_of(points: np.ndarray) -> tuple[list[np.ndarray], float]:
    """(triangles of the hull of ``points``, ε: the origin's distance to it, 0 when outside) by qhull."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(points)
    except QhullError:
        return [], 0.0
    offsets = -hull.equations[:, 3]  # outward unit normals: n·x + c <= 0 inside, so the origin's distance is -c
    return [points[s] for s in hull.simplices], float(offsets.min()) if np.all(offsets > 0) else 0.0


def draw_hull(ax, problem: Problem, result: Result) -> list[str]:
    """conv{ω} of the four unit wrenches (a tetrahedron) — or the points the family's plot hook gives
    (``hull_points``: a friction grasp's primitive wrenches or Minkowski sum) — and the ball of radius ε."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from optigrip.models import registry

    hook = registry.plot_hook(result.problem)
    if hasattr(hook, "hull_points"):
        return _draw_points(ax, *hook.hull_points(result), Poly3DCollection)
    w = np.array(result.extras.wrenches, dtype=float)
    eps = float(face_distances(w).min()) if closes(w) else 0.0
    faces = [w[list(c)] for c in combinations(range(len(w)), 3)]
    ax.add_collection3d(Poly3DCollection(faces, facecolor="#5dade2", edgecolor="#1b4f72", alpha=0.18, lw=0.8))
    ax.scatter(w[:, 0], w[:, 1], w[:, 2], color="#c0392b", s=18, depthshade=False)
    for k, p in enumerate(w):
        ax.text(*(1.12 * p), f"ω{k + 1}", fontsize=8, color="#c0392b")
    _ball_and_axes(ax, w, eps)
    ax.set_title(f"wrench hull conv{{ω}} and the inscribed ball ε = {eps:.4g}", fontsize=9)
    lam = float(result.extras.torque_weight.value)
    return [f"Right: the hull of the unit wrenches ω = (n_x, n_y, λτ), λ = {lam:.4g}; the "
            f"orange ball of radius ε = {eps:.4g} (recomputed from the faces) is the largest about the origin "
            "inside it."]


def touch_point(points: np.ndarray, eps: float) -> np.ndarray | None:
    """Where the ball of radius ε touches the hull of ``points``: ε times the unit normal of the nearest
    facet (qhull), None when the origin is not inside."""
    from scipy.spatial import ConvexHull, QhullError

    if not eps > 0:
        return None
    try:
        eq = ConvexHull(points).equations
    except QhullError:
        return None
    return eps * eq[int(np.argmin(-eq[:, 3])), :3]


def _ball_and_axes(ax, points: np.ndarray, eps: float) -> None:
    """The ball of radius ε about the origin, and the cube of axes that holds ``points``; the radius to
    where the ball touches the hull is drawn, its end marked and labelled, so a small ball stays visible."""
    if eps > 0:
        uu, vv = np.mgrid[0:2 * np.pi:24j, 0:np.pi:13j]
        ax.plot_surface(eps * np.cos(uu) * np.sin(vv), eps * np.sin(uu) * np.sin(vv), eps * np.cos(vv),
                        color="#f5b041", alpha=0.55, linewidth=0)
        touch = touch_point(points, eps)
        if touch is not None:
            ax.plot(*zip(np.zeros(3), touch), color="#d35400", lw=2.5, gid="eps-radius")
            ax.scatter(*touch, color="#f5b041", edgecolor="black", s=36, depthshade=False, zorder=10,
                       gid="eps-touch")
            r = float(np.abs(points).max())
            at = touch + 0.12 * r * touch / np.linalg.norm(touch)  # a little outside, so it is not covered
            ax.text(*at, f"ε = {eps:.3g}", fontsize=8, color="#a04000", gid="eps-label",
                    bbox={"facecolor": "white", "alpha": 0.75, "edgecolor": "none", "pad": 1})
    ax.scatter([0], [0], [0], color="black", s=10)
    r = float(np.abs(points).max()) * 1.15
    for set_lim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        set_lim(-r, r)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("force x", fontsize=8)
    ax.set_ylabel("force y", fontsize=8)
    ax.set_zlabel("λ·torque", fontsize=8)
    ax.tick_params(labelsize=6)
    ax.view_init(elev=22, azim=-58)


def _draw_points(ax, points: np.ndarray, caption: str, lam: float, Poly3DCollection) -> list[str]:
    faces, eps = _hull_of(points)
    ax.add_collection3d(Poly3DCollection(faces, facecolor="#5dade2", edgecolor="#1b4f72", alpha=0.14, lw=0.5))
    ax.scatter(points[:, 0], points[:, 1], points[:, 2], color="#c0392b", s=10, depthshade=False)
    _ball_and_axes(ax, points, eps)
    ax.set_title(f"wrench space and the inscribed ball ε = {eps:.4g}", fontsize=9)
    return [f"Right: {caption}, torques weighted by λ = {lam:.4g}; the orange ball of radius ε = {eps:.4g} "
            "(recomputed by qhull) is the largest about the origin inside it."]


def hull_handles() -> list:
    return [Patch(facecolor="#5dade2", alpha=0.4, label="conv{ω}: wrenches the grip can resist"),
            Patch(facecolor="#f5b041", alpha=0.7, label="largest ball inside: radius ε")]


def draw_curve(ax, problem: Problem, result: Result) -> list:
    """Paper 001's Fig. 4/5: D_m(τ4), ε(τ4), R_fc, the edge range R4, R4 ∩ R_fc below the axis, the optimum."""
    ex = result.extras
    free = int(ex.free.free_finger)
    rng = interval(ex.free.torque_range)
    rfc = interval(ex.free.R_fc)
    tau_opt = ex.free.tau_opt
    weight = float(ex.torque_weight.value)  # the λ the solve used (auto resolved)
    lo, hi = rng if rng is not None else (-3.0, 3.0)
    pad = 0.6 * max(hi - lo, 1.0)
    finite = [x for x in (rfc or ()) if np.isfinite(x)]
    a, b = min([lo - pad, *finite]), max([hi + pad, *finite])
    taus = np.linspace(a, b, 1201)
    dist, eps = epsilon_curve(ex.wrenches, free, taus, weight)
    for m in range(4):
        style = ":" if m == free else "-"
        ax.plot(taus, dist[:, m], style, linewidth=1, label=f"D{m + 1}: face opposite finger {m + 1}"
                + (" (the fixed fingers' face)" if m == free else ""))
    ax.plot(taus, eps, color="black", linewidth=2.2, label="ε(τ4) = min D (0 outside R_fc)")
    top = float(np.nanmax(dist[np.isfinite(dist)])) if np.isfinite(dist).any() else 1.0
    band = 0.07 * top  # R4 ∩ R_fc sits in its own strip below ε = 0, never on the curve
    if rfc is not None:
        ax.axvspan(max(rfc[0], a), min(rfc[1], b), color="#2ecc71", alpha=0.12, label="R_fc: τ4 that close")
    if rng is not None:
        ax.axvline(lo, color="#7f8c8d", linestyle="--", linewidth=1)
        ax.axvline(hi, color="#7f8c8d", linestyle="--", linewidth=1, label="R4: τ4 reachable on the edge")
        if rfc is not None and max(lo, rfc[0]) <= min(hi, rfc[1]):
            ax.fill_between([max(lo, rfc[0]), min(hi, rfc[1])], -1.3 * band, -0.5 * band, color="#222222",
                            label="R4 ∩ R_fc (strip below ε = 0)")
    if tau_opt is not None:
        w = np.array(ex.wrenches, dtype=float)
        w[free, 2] = weight * float(tau_opt)
        q = face_distances(w).min() if closes(w) else 0.0
        ax.plot([tau_opt], [q], marker="o", markersize=9, markerfacecolor="white", markeredgecolor="black",
                zorder=9, linestyle="none", label=f"optimum τ4 = {float(tau_opt):.4g}, ε = {q:.4g}")
    ax.axhline(0, color="#555555", linewidth=0.6)
    ax.set_ylim(-2.2 * band, 1.1 * top)
    ax.set_xlim(a, b)
    ax.set_xlabel("τ4: torque of the free finger about G (per unit force)")
    ax.set_ylabel("distance from the origin to the face")
    ax.set_title(f"{result.name}: ε(τ4) of the free finger {free + 1}", fontsize=10)
    return ax.get_legend_handles_labels()[0]
