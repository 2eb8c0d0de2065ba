"""One certified best-first search driver for every family that searches candidates (feature triples, edge
quadruples, edge tuples ...): candidates in, the true top K and the proof that nothing discarded can win out.

The driver knows no geometry.  A family gives it

* ``candidates``: an iterable of blocks.  A block is a :class:`Block` (``items`` with their ``bounds``,
  one per item), a bare sequence or array of items (then ``bound(items)`` is called once per block:
  vectorise it), or a :class:`Family` (one bound for a whole group of candidates, expanded into blocks
  only when that bound reaches the top of the queue: a triple's bound pruning all its quadruples).
  A bound is *valid* when no value of its candidate beats it: ``bound >= value`` for ``sense="max"``,
  ``bound <= value`` for ``sense="min"``.  Blocks are bounded as they arrive, so they may be streamed.
* ``solve(picks)``: a list of :class:`Pick` (one, or up to ``stack`` for a stacked NLP batch) mapped to
  one :class:`Solved` each: the value found (``None``: nothing), a ``key`` grouping candidates that are
  one answer (a quadruple solved in two orientations), the NLP solves spent, and any payload.
* optionally ``known`` values found before the search (closed forms) and ``refine(pick, level)``: a
  tighter bound for a candidate that reached the top of the queue (``None`` when there is none left).

Candidates are taken best bound first (ties: arrival order); the search stops by the one rule of
:func:`beats`: **the K-th best value known beats every remaining bound**.  Every candidate is then solved,
proved out by ``solve`` (``status="proved"``: no grip, or none better than the K-th value ``Pick.kth``),
failed (reported, with its bound), or discarded by a bound the K-th value beats, so the best K keys found
are the true top K.  :class:`SearchStats` records the counts and the proof (the best discarded bound
beside the K-th value, :attr:`SearchStats.certified`).  With ``ctx.exhaustive`` every candidate is solved
and nothing is refined.

The result, :class:`SearchOutcome`: ``top`` (best ``(pick, solved)`` per key), ``solved`` (everything
solved, ``known`` first), ``stats``, ``left`` and :meth:`SearchOutcome.discarded` (what the stop rule left
in the queue, best first, for a family's audit or certificate).  :class:`SearchContext` carries the knobs
(``top``, ``exhaustive``, ``progress``, ``stack_k``, ``rtol``, ...); :meth:`SearchContext.from_settings`
builds it from a family's ``Settings`` over :data:`DEFAULT`, which tests patch.

Examples
--------
>>> import numpy as np
>>> vals = np.array([3.0, 1.0, 4.0, 1.5, 9.0, 2.6])
>>> out = best_first([Block(np.arange(6), vals + 0.5)], lambda picks: [Solved(vals[p.item]) for p in picks],
...                  SearchContext(top=2), sense="max")
>>> [float(s.value) for _, s in out.top], out.stats.certified
([9.0, 4.0], True)
"""
from __future__ import annotations

import bisect
import heapq
from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

#: ``progress(done, total, label)``: called as a search advances.
ProgressCallback = Callable[[int, int, str], None]


@dataclass(frozen=True)
class SearchContext:
    """How a search runs: how many keys to rank (``top``), ``exhaustive`` (solve every candidate),
    ``progress`` reports (shown only when at least ``min_total`` candidates are queued), ``stack_k``
    (candidates per stacked NLP batch; ``None``: the backend's ``STACK_K``), ``rtol`` (a bound within
    this relative distance of the K-th value cannot beat it), ``assert_bounds`` (raise
    :class:`InvalidBound` when a solved value beats its own bound) and the progress ``label``."""

    top: int = 5
    exhaustive: bool = False
    progress: ProgressCallback | None = None
    stack_k: int | None = None
    rtol: float = 0.0
    assert_bounds: bool = False
    min_total: int = 50
    label: str = "search"

    @classmethod
    def from_settings(cls, settings, **knobs) -> SearchContext:
        """The context of a :class:`~optigrip.formulations.Settings`, over :data:`DEFAULT`'s knobs."""
        base = {k: getattr(DEFAULT, k) for k in cls.__dataclass_fields__}
        base.update(top=max(1, int(settings.top)), exhaustive=bool(settings.exhaustive),
                    progress=settings.progress if callable(settings.progress) else None)
        return cls(**{**base, **knobs})


#: The knobs every search starts from (tests patch this, e.g. ``replace(DEFAULT, stack_k=8)``).
DEFAULT = SearchContext()


class InvalidBound(AssertionError):
    """A solved value beat its candidate's bound: the bound is not valid (raised with ``assert_bounds``)."""


@dataclass(frozen=True)
class Block:
    """Candidates ``items`` (indexable, ``len``) and one valid bound per item."""

    items: Any
    bounds: np.ndarray


@dataclass(frozen=True)
class Family:
    """``size`` candidates under one valid ``bound``; ``expand()`` yields their blocks when needed."""

    bound: float
    expand: Callable[[], Iterable]
    size: int


@dataclass(frozen=True)
class Pick:
    """A candidate taken from the queue: its arrival ``index``, the block's row ``item``, its ``bound``, and
    ``kth``, the K-th best value known when it was taken (``None``: fewer than K), which ``solve`` may use
    to prove cheaply that the candidate cannot enter the top K (``status="proved"``)."""

    index: int
    item: Any
    bound: float
    kth: float | None = None


@dataclass(frozen=True)
class Solved:
    """What solving one candidate gave: ``value`` (``None``: no grip found), the ``key`` it counts under
    in the top K (``None``: the candidate itself), NLP solves spent, ``status`` (``"solved"``; ``"failed"``:
    a grip may exist but none was found; ``"proved"``: proved unable to enter the top K, e.g. empty, or no
    grip better than ``Pick.kth``) and the family's ``payload``.  Only ``"solved"`` values are ranked."""

    value: float | None
    key: Hashable = None
    nlps: int = 0
    status: str = "solved"
    payload: Any = None


@dataclass(frozen=True)
class SearchStats:
    """Counts and proof: ``best_discarded`` (best bound of any discarded candidate, ``None``: none) must
    not beat ``kth`` (the K-th best value, ``None``: fewer than K found) — see :attr:`certified`."""

    candidates: int
    bounded: int
    pruned: int
    solved: int
    nlps: int
    failed: int
    proved: int
    seeded: int
    refined: int
    best_discarded: float | None
    kth: float | None
    exhaustive: bool
    sense: str
    rtol: float = 0.0

    @property
    def certified(self) -> bool:
        """Nothing discarded can enter the top K."""
        return self.best_discarded is None or (self.kth is not None and beats(self.kth, self.best_discarded,
                                                                              self.sense, self.rtol))

    @property
    def gap(self) -> float | None:
        """How far the best discarded bound lies beyond the K-th value (``<= 0``: proven)."""
        if self.best_discarded is None or self.kth is None:
            return None
        d = self.best_discarded - self.kth
        return float(d if self.sense == "max" else -d)


@dataclass(frozen=True)
class Left:
    """Candidates still queued when the search stopped: ``rows`` of ``block`` (best first) and their
    arrival indices."""

    block: Block
    rows: np.ndarray
    index: np.ndarray

    def picks(self) -> Iterator[Pick]:
        for r, i in zip(self.rows, self.index):
            yield Pick(int(i), self.block.items[int(r)], float(self.block.bounds[int(r)]))


@dataclass(frozen=True)
class SearchOutcome:
    """``top``: the best ``(pick, solved)`` per key, best first (ties: solved first; ``pick`` is ``None``
    for a ``known`` value); ``solved``: every candidate solved (``known`` first), in order; ``left``: what
    the stop rule discarded from the queue (candidates discarded as they streamed in are only counted)."""

    top: tuple[tuple[Pick | None, Solved], ...]
    solved: tuple[tuple[Pick | None, Solved], ...]
    stats: SearchStats
    left: tuple[Left, ...] = field(default=())

    def discarded(self, sense: str = "max") -> Iterator[Pick]:
        """The candidates the stop rule discarded from the queue, best bound first (ties: arrival order)."""
        sign = -1.0 if sense == "max" else 1.0
        return (p for _, _, p in heapq.merge(*(((sign * p.bound, p.index, p) for p in lf.picks())
                                               for lf in self.left)))


def beats(kth: float | None, bound: float, sense: str = "max", rtol: float = 0.0) -> bool:
    """THE stop rule: the K-th best value ``kth`` beats ``bound`` (nothing with that bound can enter the
    top K); a bound within ``rtol`` (relative to ``kth``) of it cannot beat it either."""
    sign = -1.0 if sense == "max" else 1.0
    t = _threshold(None if kth is None else sign * kth, rtol)
    return t is not None and bool(sign * bound >= t)


def _threshold(order_kth: float | None, rtol: float) -> float | None:
    """The order value (``-value`` for max, ``value`` for min: smaller is better) at and beyond which a
    bound is beaten by the K-th value ``order_kth``."""
    if order_kth is None or order_kth != order_kth:
        return None
    if not np.isfinite(order_kth) or rtol == 0.0:
        return order_kth
    return order_kth * (1.0 - rtol) if order_kth > 0 else order_kth * (1.0 + rtol)  # kth * (1 -+ rtol)


def best_first(candidates: Iterable, solve: Callable[[list[Pick]], Sequence[Solved]], ctx: SearchContext, *,
               sense: str = "max", bound: Callable[[Any], np.ndarray] | None = None, known: Iterable[Solved] = (),
               refine: Callable[[Pick, int], float | None] | None = None, stack: int = 1) -> SearchOutcome:
    """Run the certified best-first search (module docstring); ``stack > 1`` hands ``solve`` up to that many
    candidates at once, all still able to enter the top K (only without ``refine``)."""
    if sense not in ("max", "min"):
        raise ValueError(f"sense must be 'max' or 'min', not {sense!r}")
    sign, top, exh = (-1.0 if sense == "max" else 1.0), max(1, int(ctx.top)), ctx.exhaustive
    best: dict[Hashable, tuple[float, int]] = {}  # key -> (order value, position in ``solved``) of its best
    ranked: list[float] = []                      # sorted order values of ``best``
    solved: list[tuple[Pick | None, Solved]] = []
    heap: list = []                               # (order bound, index, kind, payload)
    n = {"cand": 0, "bounded": 0, "pruned": 0, "nlps": 0, "failed": 0, "proved": 0, "refined": 0, "seq": 0}
    worst: list[float] = []                       # the best discarded order bound, once there is one

    def kth() -> float | None:
        return None if len(ranked) < top else sign * ranked[top - 1]

    def thr() -> float | None:  # discard at order bounds >= thr() (never while exhaustive)
        return None if exh or len(ranked) < top else _threshold(ranked[top - 1], ctx.rtol)

    def cut(ob: float) -> bool:
        t = thr()
        return t is not None and ob >= t

    def discard(ob: float, count: int) -> None:
        n["pruned"] += count
        worst[:] = [min(worst[0], ob)] if worst else [ob]

    def record(pick: Pick | None, s: Solved) -> None:
        solved.append((pick, s))
        n["nlps"] += s.nlps
        n["failed"] += s.status == "failed"
        n["proved"] += s.status == "proved"
        if s.value is None or s.status != "solved":
            return
        v = sign * float(s.value)
        if ctx.assert_bounds and pick is not None and v < sign * pick.bound - 1e-9 * max(1.0, abs(pick.bound)):
            raise InvalidBound(f"candidate {pick.index} ({pick.item!r}): value {s.value} beats its bound "
                               f"{pick.bound} ({sense})")
        key = s.key if s.key is not None else ("pick", pick.index) if pick is not None else ("known", len(solved))
        if key in best:
            if v >= best[key][0]:
                return
            del ranked[bisect.bisect_left(ranked, best[key][0])]
        best[key] = (v, len(solved) - 1)
        bisect.insort(ranked, v)

    def push(entry) -> None:
        if isinstance(entry, Family):
            n["cand"] += entry.size
            if cut(sign * entry.bound):
                discard(sign * entry.bound, entry.size)
            else:
                heapq.heappush(heap, (sign * entry.bound, n["seq"], "family", entry))
            n["seq"] += max(1, entry.size)
            return
        blk = entry if isinstance(entry, Block) else Block(entry, np.asarray(bound(entry), dtype=float))
        b = sign * np.asarray(blk.bounds, dtype=float).reshape(-1)
        n["cand"] += len(b)
        n["bounded"] += len(b)
        order = np.argsort(b, kind="stable")
        t = thr()  # streamed: what the K-th known value already beats never enters the queue
        keep = len(order) if t is None else int(np.searchsorted(b[order], t, side="left"))
        if keep < len(order):
            discard(float(b[order[keep]]), len(order) - keep)
        if keep:
            base = n["seq"]
            heapq.heappush(heap, (float(b[order[0]]), base + int(order[0]), "block", (blk, b, order[:keep], 0, base)))
        n["seq"] += len(b)

    def pop() -> tuple[Pick, int]:
        ob, idx, kind, data = heapq.heappop(heap)
        if kind == "refined":
            return replace(data[0], kth=kth()), data[1]
        blk, b, order, pos, base = data
        if pos + 1 < len(order):
            nxt = int(order[pos + 1])
            heapq.heappush(heap, (float(b[nxt]), base + nxt, "block", (blk, b, order, pos + 1, base)))
        return Pick(idx, blk.items[int(order[pos])], sign * ob, kth()), 0

    for s in known:
        record(None, s)
    seeded = len(solved)
    for entry in candidates:
        push(entry)
    total, done = n["cand"], 0
    report = ctx.progress if callable(ctx.progress) and total >= ctx.min_total else None

    def tell(decided: int) -> None:  # candidates decided (solved or pruned by a bound) of all queued
        best_value = None if not ranked else sign * ranked[0]
        label = f"{ctx.label}: {len(solved) - seeded} solved, {n['nlps']} NLPs" + (
            "" if best_value is None else f", best {best_value:.4g}")
        report(min(decided, n["cand"]), n["cand"], label)

    while heap:
        if report:
            tell(done + n["pruned"])
        if cut(heap[0][0]):
            break
        if heap[0][2] == "family":
            fam = heapq.heappop(heap)[3]
            before = n["cand"]
            for blk in fam.expand():
                push(blk)
            n["cand"] = before  # its candidates were counted by the family's size
            continue
        pick, level = pop()
        if refine is not None and not exh:
            tighter = refine(pick, level)
            if tighter is not None:
                n["refined"] += 1
                ob = max(sign * pick.bound, sign * float(tighter))  # a refined bound never loosens
                heapq.heappush(heap, (ob, pick.index, "refined", (Pick(pick.index, pick.item, sign * ob), level + 1)))
                continue
        picks = [pick]
        while refine is None and len(picks) < stack and heap and heap[0][2] == "block" and not cut(heap[0][0]):
            picks.append(pop()[0])
        results = list(solve(picks))
        if len(results) != len(picks):
            raise ValueError(f"solve returned {len(results)} results for {len(picks)} candidates")
        for p, s in zip(picks, results):
            record(p, s)
        done += len(picks)
    left = []
    for ob, idx, kind, data in heap:
        if kind == "family":
            discard(ob, data.size)
        elif kind == "refined":
            p = data[0]
            left.append(Left(Block([p.item], np.array([p.bound])), np.zeros(1, int), np.array([p.index])))
            discard(ob, 1)
        else:
            blk, b, order, pos, base = data
            rows = np.asarray(order[pos:])
            left.append(Left(blk, rows, base + rows))
            discard(float(b[rows[0]]), len(rows))
    if report:  # the rest is pruned by the bound: every candidate is decided
        tell(n["cand"])
    tops = sorted(best.values())[:top]
    stats = SearchStats(n["cand"], n["bounded"], n["pruned"], len(solved) - seeded, n["nlps"], n["failed"],
                        n["proved"], seeded, n["refined"], None if not worst else sign * worst[0],
                        kth(), exh, sense, ctx.rtol)
    return SearchOutcome(tuple(solved[i] for _, i in tops), tuple(solved), stats, tuple(left))
