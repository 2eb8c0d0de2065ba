"""Force closure's plot hook (declared in :mod:`.family`): the contact normals and, beside the grip, the
wrench hull (force closure) or paper 001's ε(τ4) curve (fourth finger); on the grip panel a fourth
finger's closure range on its edge (paper 001's Fig. 4b/5b).

Imported only when a figure is drawn; nothing of ``optigrip.reporting`` is imported here (the hull and
curve panels are reporting's wrench-space painters, named by :func:`panels`).
"""
from __future__ import annotations

import numpy as np


def panels(result) -> tuple[str, ...]:
    """The wrench-space panels beside the grip: the hull of a force-closure grip's four unit wrenches, or
    the ε(τ4) curve of a fourth finger whose result carries the wrenches and the free finger."""
    ex = result.extras
    wrenches = getattr(ex, "wrenches", None)
    if result.problem == "fourth-finger":
        return ("curve",) if wrenches is not None and getattr(ex, "free", None) is not None else ()
    if result.status == "optimal" and wrenches is not None and len(wrenches) == 4:
        return ("hull",)
    return ()


def pushing(result, finger) -> bool:
    """A fourth finger's free finger is drawn in the push colour."""
    return result.problem == "fourth-finger" and getattr(finger.extras, "fixed", None) is False


def draw(ax, problem, result, panel) -> None:
    """Force closure: the inward normals; a fourth finger: the range of its edge that closes the grip."""
    panel.label("G", problem.center, "black", 9, (-1, -1), gid="g-label")
    if result.problem == "fourth-finger":
        _fourth(ax, problem, result, panel)
    else:
        _normals(ax, result, panel)


def _normals(ax, result, panel) -> None:
    normal = panel.colours["normal"]
    for f in result.fingers:
        if f.point is None or f.direction is None:
            continue
        p, d = np.asarray(f.point, float), np.asarray(f.direction, float)
        q = p + 0.25 * panel.size * d
        ax.plot([p[0], q[0]], [p[1], q[1]], linestyle="--", color=normal, lw=1, zorder=4, gid="normal")
        panel.obstacles.segment(p, q, soft=True)
    panel.handle("contact normal (inward)", color=normal, linestyle="--", lw=1)
    panel.notes.append(f"Frictionless fingers push along the inward contact normals. ε = "
                       f"{panel.fmt(result.objective.value)} is the radius of the largest ball about the origin "
                       "inside the hull of the four unit wrenches (right): the grip resists every wrench up to "
                       "that size.")
    panel.notes.append("Finger labels: each finger's share β of a unit squeeze (Σβ = 1, Σβω = 0: the forces "
                       "that balance each other with no load).")


def _range(r) -> tuple[float, float] | None:
    return None if r is None or not r[0] <= r[1] else (float(r[0]), float(r[1]))


def _fourth(ax, problem, result, panel) -> None:
    free = result.extras.free
    panel.handle("free (fourth) finger at its optimum", color=panel.colours["push"], lw=2, marker=">")
    if free is None:
        return
    k = free.free_finger
    rng, rfc = _range(free.torque_range), _range(free.R_fc)
    if rng is None or rfc is None or not 0 <= k < len(result.fingers) or result.fingers[k].edge is None:
        return
    lo, hi = max(rng[0], rfc[0]), min(rng[1], rfc[1])
    if lo > hi:
        panel.notes.append("No position on the free finger's edge closes the grip.")
        return
    edge = result.fingers[k].edge
    size = panel.size
    tau0, tau1 = problem.polygon.torque_line(edge, problem.center)
    ats = np.clip(sorted([(lo - tau0) / tau1, (hi - tau0) / tau1]), 0.0, 1.0)
    out = np.asarray(problem.polygon.inward_normal(edge), float) * 0.03 * size  # just inside the edge, not on it
    pts = np.array([problem.polygon.point(edge, a) for a in ats]) + out
    ax.plot(pts[:, 0], pts[:, 1], color="black", linewidth=5, solid_capstyle="butt", zorder=4, gid="range")
    panel.obstacles.segment(pts[0], pts[1])
    panel.handle("free finger: closure range on its edge", color="black", lw=5)
    panel.notes.append(f"The free finger {k + 1} closes the grip anywhere on the black bar (edge {edge}, "
                       f"fractions {ats[0]:.3g}–{ats[1]:.3g}); ε is largest at the drawn position.")


def why_no_grip(result) -> str | None:
    """Why a fourth finger cannot close the grip, from Proposition 3's check details (paper 001): the
    fixed wrenches' face through the origin, the force-space side the four normals leave open (Q_f = 0),
    or a closing torque range R_fc that misses the free edge's range R_4."""
    if result.problem != "fourth-finger" or result.status != "infeasible":
        return None
    d = dict(result.check.details or {})
    rfc, r4 = d.get("R_fc"), d.get("R_4") or {}
    q_f, side = d.get("Q_f"), d.get("Q_f_side")
    if d.get("D_fixed_face") is not None and rfc is None and float(d["D_fixed_face"]) <= 1e-12:
        return ("the face of the three fixed wrenches ω1ω2ω3 passes through the origin (D_123 = 0): "
                "no fourth finger closes it")
    if q_f is not None and float(q_f) <= 1e-12 and side:
        return (f"the four inward normals leave a half-plane empty: the force polygon's side {side} passes "
                f"through the origin (Q_f = 0), so no finger pushes the other way")
    if rfc is None:
        return "no torque of the free finger closes the grip (R_fc is empty)"
    return (f"the closing torques R_fc = [{_num(rfc.get('lower'))}, {_num(rfc.get('upper'))}] miss the free "
            f"edge's torques R_4 = [{_num(r4.get('lower'))}, {_num(r4.get('upper'))}]")


def _num(x) -> str:
    return "-∞/+∞" if x is None else f"{float(x):.4g}"


def draw_no_grip(ax, problem, result, panel) -> None:
    """A fourth finger with no closing position: the three fixed fingers (along their inward normals) and
    the free finger's edge, so the picture shows what cannot be closed."""
    fingers = getattr(problem.spec, "fingers", None)
    if result.problem != "fourth-finger" or fingers is None or problem.polygon is None:
        return
    poly, size = problem.polygon, panel.size
    for k, f in enumerate(fingers):
        a, b = np.asarray(poly.point(f.edge, 0.0), float), np.asarray(poly.point(f.edge, 1.0), float)
        if f.at is None:  # the free finger: its whole edge
            ax.plot([a[0], b[0]], [a[1], b[1]], color=panel.colours["push"], lw=4, alpha=0.6, zorder=3,
                    gid="free-edge")
            panel.obstacles.segment(a, b)
            panel.label(f"{k + 1}: free (e{f.edge})", 0.5 * (a + b), panel.colours["push"], 8,
                        tuple(-np.asarray(poly.inward_normal(f.edge), float)), gid="finger-label")
            continue
        p = np.asarray(poly.point(f.edge, float(f.at)), float)
        d = np.asarray(poly.inward_normal(f.edge), float)
        tail = p - d * panel.arrow_length * size * 0.6
        panel.arrow(tail, p, panel.colours["force"])
        panel.keep_in_view(tail)
        ax.plot(*p, marker="o", color=panel.colours["force"], markersize=5, zorder=7, linestyle="none",
                gid="point")
        panel.obstacles.point(p)
        panel.label(f"{k + 1}", 0.5 * (tail + p), panel.colours["force"], 8, tuple(-d), gid="finger-label")
    panel.handle("fixed finger (along its inward normal)", color=panel.colours["force"], lw=2, marker=">")
    panel.handle("free finger's edge (no position closes)", color=panel.colours["push"], lw=4, alpha=0.6)
