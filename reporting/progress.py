"""Progress shown to a person: a rich bar on stderr, as a callback for :func:`formulations.progress.track`."""
from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from rich.markup import escape

from optigrip.formulations.progress import MIN_TOTAL

T = TypeVar("T")


class RichBar:
    """A ``progress(done, total, label)`` callback drawing a transient rich bar on stderr.

    One bar per run of reports: its label (a search's name, what it has solved and its incumbent) and its
    total follow the latest report; it is removed, and its line ended, once ``done`` reaches ``total`` or
    :meth:`close` is called, so what is printed next starts on a line of its own.
    """

    def __init__(self):
        self._progress = None
        self._task = None

    def __call__(self, done: int, total: int, label: str) -> None:
        if self._progress is None:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                                      TimeElapsedColumn(), console=Console(stderr=True), transient=True)
            self._progress.start()
            self._task = self._progress.add_task(escape(label), total=total)
        self._progress.update(self._task, completed=done, total=total, description=escape(label))
        if done >= total:
            self.close()

    def close(self) -> None:
        """Remove the bar (if one is drawn) and leave the cursor at the start of a clean line."""
        if self._progress is not None:
            self._progress.stop()
        self._progress = self._task = None


def callback(enabled: bool | None):
    """The callback a CLI run passes in ``Settings.progress``: a bar when enabled (``None``: on a terminal)."""
    show = sys.stderr.isatty() if enabled is None else bool(enabled)
    return RichBar() if show else None


def track(items: Iterable[T], total: int, description: str, enabled: bool | None = None) -> Iterator[T]:
    """Yield ``items`` with a bar over them (the CLI's own loops, e.g. over files)."""
    from optigrip.formulations.progress import track as report

    show = sys.stderr.isatty() and total >= MIN_TOTAL if enabled is None else enabled
    bar = RichBar() if show else None
    try:
        yield from report(items, total, description, bar, min_total=0)
    finally:
        if bar is not None:
            bar.close()
