"""The search panels: the ranked top-K grips as small multiples, and every ranked candidate's value as a
sorted bar chart, so the optimum can be seen against its alternatives.
"""
from __future__ import annotations

import re

import numpy as np

from optigrip.models.result import Result
from optigrip.models.spec import Problem

FEATURE = re.compile(r"(edge|vertex)\s+(\d+)")


def entries(result: Result) -> list[dict]:
    """The ranking as (label, value, features, points) dicts, best first; entries without a value dropped."""
    out = []
    name = result.objective.name
    for e in getattr(result.extras, "ranking", None) or ():
        value = next((v for v in (getattr(e, k, None) for k in ("value", name, "total_force")) if v is not None),
                     None)
        if value is None:
            continue
        edges = getattr(e, "edges", None)
        if edges is not None:
            feats = [("edge", int(i)) for i in edges]
            label = "e" + ",".join(str(i) for i in edges)
        else:
            feats = [(kind, int(i)) for kind, i in FEATURE.findall(str(getattr(e, "contacts", "")))]
            label = " ".join(("e" if k == "edge" else "v") + str(i) for k, i in feats)
        out.append({"rank": getattr(e, "rank", len(out) + 1), "label": label, "value": float(value),
                    "features": feats, "at": getattr(e, "at", None)})
    return out


def wanted(result: Result) -> bool:
    return len(entries(result)) >= 2


def draw_multiples(axes, problem: Problem, result: Result) -> None:
    """One small panel per ranked grip: the part, the features used (thick) and the contact points."""
    poly = problem.polygon
    v = np.asarray(poly.vertices, float)
    ranked = entries(result)
    best = ranked[0]["value"]
    for ax, e in zip(axes, ranked):
        ax.fill(v[:, 0], v[:, 1], facecolor="#eef2f6", edgecolor="#95a5a6", lw=0.8)
        for kind, i in e["features"]:
            if kind == "edge":
                a, b = v[i], v[(i + 1) % poly.n]
                ax.plot([a[0], b[0]], [a[1], b[1]], color="#2980b9", lw=2.5)
            else:
                ax.plot(*v[i], marker="s", color="#2980b9", markersize=5)
        if e["at"] is not None:
            pts = np.array([poly.point(i, a) for (_, i), a in zip(e["features"], e["at"])])
            ax.plot(pts[:, 0], pts[:, 1], "o", color="#c0392b", markersize=4)
        if problem.center is not None:
            ax.plot(*problem.center, "k.", markersize=4)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        rel = (e["value"] - best) / abs(best) if best else 0.0
        gap = "optimum" if e is ranked[0] else "tie" if abs(rel) < 1e-6 else f"{rel * 100:+.1f} %"
        ax.set_title(f"#{e['rank']} {e['label']}\n{e['value']:.4g} ({gap})", fontsize=7)
    for ax in axes[len(ranked):]:
        ax.set_axis_off()


def draw_bars(ax, result: Result) -> None:
    """Every ranked candidate's objective, sorted best first; the optimum highlighted."""
    ranked = entries(result)
    sense = result.objective.sense
    sign = -1.0 if sense == "max" else 1.0
    ranked = sorted(ranked, key=lambda e: (round(sign * e["value"], 9), e["rank"]))
    vals = [e["value"] for e in ranked]
    colours = ["#27ae60"] + ["#95a5a6"] * (len(vals) - 1)
    ax.barh(range(len(vals)), vals, color=colours)
    ax.set_yticks(range(len(vals)), [f"#{e['rank']} {e['label']}" for e in ranked], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel(f"{result.objective.name} ({'higher' if sense == 'max' else 'lower'} is better)", fontsize=8)
    ax.tick_params(axis="x", labelsize=7)
    ax.set_xlim(0, 1.25 * max(vals))
    for k, val in enumerate(vals):
        ax.text(val, k, f" {val:.4g}", va="center", ha="left", fontsize=7, gid="bar-value")
    counts = getattr(result.extras, "quadruples", None)
    searched = getattr(result.search, "candidates", None) or getattr(counts, "candidates", None)
    of = f" of {searched} candidates" if searched else " ranked grips"
    ax.set_title(f"top {len(vals)}{of}", fontsize=9)
