"""A progress bar for long searches, shown only on an interactive terminal (stderr)."""
from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")

#: Searches with fewer candidates than this finish too fast for a bar to help.
MIN_TOTAL = 50


def track(items: Iterable[T], total: int, description: str, enabled: bool | None = None) -> Iterator[T]:
    """Yield ``items``, drawing a rich progress bar on stderr when it is a terminal."""
    show = sys.stderr.isatty() and total >= MIN_TOTAL if enabled is None else enabled
    if not show:
        yield from items
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                        TimeElapsedColumn(), console=Console(stderr=True), transient=True)
    with progress:
        task = progress.add_task(description, total=total)
        for item in items:
            yield item
            progress.advance(task)
