"""Progress of long searches, reported through a callback so no formulation knows how it is shown.

A search wraps its candidate loop in :func:`track`; the caller's ``Settings.progress`` decides what
happens: ``None``/``False`` nothing, a callable ``progress(done, total, label)`` is called as the loop
advances (the CLI passes one that draws a rich bar on a terminal; a library user passes their own).
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")

#: Loops shorter than this finish too fast for progress reports to help.
MIN_TOTAL = 50


def track(items: Iterable[T], total: int, label: str, progress: Callable[[int, int, str], None] | bool | None,
          min_total: int = MIN_TOTAL) -> Iterator[T]:
    """Yield ``items``, calling ``progress(done, total, label)`` before the first and after each item."""
    if not callable(progress) or total < min_total:
        yield from items
        return
    progress(0, total, label)
    for done, item in enumerate(items, 1):
        yield item
        progress(done, total, label)
