"""Collinear runs of edges: the lines and true corners of a polygon, and the map between the user's edges
and the lines the families search (issue 20 §1).

Consecutive collinear edges are one physical line: a vertex in the middle of a straight run is not a
corner (no normal cone, no vertex contact, no margin kept free there).  :func:`find_lines` groups the
user's edges into maximal runs; :class:`EdgeMap` converts a user edge and fraction to its line and the
line's fraction, and back (a point on a line maps to the user edge that contains it).

Collinearity is decided with a length tolerance made of the input's own round-off (coordinates of
magnitude ``R`` are known to about ``eps · R``) and a relative floor of the part's size: a vertex lies on
the run's line when its distance from the chord between the run's end corners is within it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Relative floor (of the part's size) of the collinearity tolerance: a vertex this close to the line
#: through its run is on it; far below any physical feature and the agreement tolerance (1e-5).
COLLINEAR_RTOL = 1e-10
#: Multiple of the coordinates' round-off ``eps · max |x|`` that still counts as on the line.
ROUNDOFF_FACTOR = 64.0


def collinear_tolerance(vertices: np.ndarray, size: float) -> float:
    """The length under which a vertex counts as lying on a line through its neighbours."""
    reach = float(np.abs(np.asarray(vertices, dtype=float)).max())
    return max(COLLINEAR_RTOL * size, ROUNDOFF_FACTOR * np.finfo(float).eps * reach)


def _off_line(local: np.ndarray, a: int, b: int, inner: list[int]) -> float:
    """Largest distance of the ``inner`` vertices from the line through vertices ``a`` and ``b``, or inf
    when one of them does not lie between ``a`` and ``b`` along it (a run turns back on itself)."""
    p, q = local[a], local[b]
    d = q - p
    L2 = float(d @ d)
    worst = 0.0
    for k in inner:
        r = local[k] - p
        t = float(r @ d) / L2
        if not 0.0 < t < 1.0:
            return float("inf")
        worst = max(worst, abs(float(d[0] * r[1] - d[1] * r[0])) / np.sqrt(L2))
    return worst


def find_lines(local: np.ndarray, tol: float) -> tuple[tuple[int, ...], ...]:
    """Maximal runs of consecutive collinear edges, each as the tuple of its user edge indices.

    The runs start at a true corner and go round the ring in edge order; their concatenation is every
    edge once.  A vertex is dropped (joins its two edges into one run) when it and every vertex already
    in the run lie within ``tol`` of the chord between the run's end vertices.
    """
    n = len(local)

    def collinear(j: int) -> bool:
        return _off_line(local, (j - 1) % n, (j + 1) % n, [j]) <= tol

    flat = [collinear(j) for j in range(n)]
    if all(flat):  # cannot happen for a polygon of non-zero area; keep every vertex
        return tuple((i,) for i in range(n))
    start = next(j for j in range(n) if not flat[j])
    runs: list[tuple[int, ...]] = []
    run = [start]
    for step in range(1, n):
        j = (start + step) % n  # the vertex that would join edge j-1 and edge j
        if flat[j]:
            if _off_line(local, run[0], (j + 1) % n, [*run[1:], j]) <= tol:
                run.append(j)
                continue
        runs.append(tuple(run))
        run = [j]
    runs.append(tuple(run))
    return tuple(runs)


@dataclass(frozen=True)
class EdgeMap:
    """The user's edges and vertices against the lines and corners of the same polygon.

    Attributes
    ----------
    lines
        Line ``L`` as the tuple of the user edges it is made of, in order.
    corners
        The user vertex index of each corner; corner ``L`` starts line ``L``.
    breaks
        For each line, the line fractions where its user edges start, and 1.0 at the end
        (``len(lines[L]) + 1`` numbers from 0 to 1).
    n
        The user's vertex count.
    """

    lines: tuple[tuple[int, ...], ...]
    corners: tuple[int, ...]
    breaks: tuple[tuple[float, ...], ...]
    n: int

    @classmethod
    def build(cls, local: np.ndarray, tol: float) -> EdgeMap:
        lines = find_lines(local, tol)
        n = len(local)
        breaks = []
        for run in lines:
            a, b = local[run[0]], local[(run[-1] + 1) % n]
            d = b - a
            ts = [float((local[e] - a) @ d / (d @ d)) for e in run[1:]]
            breaks.append((0.0, *ts, 1.0))
        return cls(lines, tuple(run[0] for run in lines), tuple(breaks), n)

    @property
    def identity(self) -> bool:
        """True when every vertex is a corner (nothing to merge)."""
        return len(self.lines) == self.n

    @property
    def collinear_vertices(self) -> tuple[int, ...]:
        """User vertices in the middle of a straight run (not corners), sorted."""
        return tuple(sorted(e for run in self.lines for e in run[1:]))

    def line_of(self, edge: int) -> tuple[int, int]:
        """``(line, position of the edge in the line)``."""
        for L, run in enumerate(self.lines):
            if edge in run:
                return L, run.index(edge)
        raise IndexError(edge)

    def window(self, edge: int) -> tuple[int, float, float]:
        """``(line, t0, t1)``: the line fractions the user edge covers."""
        L, k = self.line_of(edge)
        return L, self.breaks[L][k], self.breaks[L][k + 1]

    def to_line(self, edge: int, at: float) -> tuple[int, float]:
        """A user edge and fraction as its line and the line's fraction."""
        L, t0, t1 = self.window(edge)
        return L, t0 + at * (t1 - t0)

    def to_edge(self, line: int, t: float, prefer: int | None = None, slack: float = 1e-7) -> tuple[int, float]:
        """A line fraction as ``(user edge, fraction on it)``; the edge ``prefer`` wins when ``t`` is on it
        within ``slack`` (a line fraction: an NLP's relaxed bound), else the edge that contains ``t``."""
        br, run = self.breaks[line], self.lines[line]
        if prefer is not None and prefer in run:
            k = run.index(prefer)
            if br[k] - slack <= t <= br[k + 1] + slack:
                return prefer, self._frac(line, k, t)
        k = int(np.clip(np.searchsorted(br, t, side="right") - 1, 0, len(run) - 1))
        return run[k], self._frac(line, k, t)

    def _frac(self, line: int, k: int, t: float) -> float:
        br = self.breaks[line]
        return float(np.clip((t - br[k]) / (br[k + 1] - br[k]), 0.0, 1.0))

    def corner_of(self, vertex: int) -> int | None:
        """The corner index of a user vertex, None for a collinear vertex."""
        return self.corners.index(vertex) if vertex in self.corners else None

    def label(self, line: int) -> str:
        """How a line is named to the user: its edge, or its edges ``a–b`` when it has several."""
        run = self.lines[line]
        return str(run[0]) if len(run) == 1 else f"{run[0]}–{run[-1]}"
