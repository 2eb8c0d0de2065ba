"""Progress shown to a person: a rich bar on stderr, as a callback for :func:`formulations.progress.track`."""
from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from optigrip.formulations.progress import MIN_TOTAL

T = TypeVar("T")


class RichBar:
    """A ``progress(done, total, label)`` callback drawing one transient rich bar per label on stderr."""

    def __init__(self):
        self._progress = None
        self._task = None
        self._label = None

    def __call__(self, done: int, total: int, label: str) -> None:
        if self._progress is None or label != self._label:
            self.close()
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                                      TimeElapsedColumn(), console=Console(stderr=True), transient=True)
            self._progress.start()
            self._task, self._label = self._progress.add_task(label, total=total), label
        self._progress.update(self._task, completed=done, total=total)
        if done >= total:
            self.close()

    def close(self) -> None:
        if self._progress is not None:
            self._progress.stop()
        self._progress = self._task = self._label = None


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
