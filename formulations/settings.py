"""How to solve, as the families receive it: the NLP plugin and its options, how many runners-up to rank,
whether to prune, progress reporting.

It lives here, below the families, so that a family can name the type it is handed without importing the
pipeline above it (:mod:`optigrip.pipeline`, which builds one per solve); ``optigrip.Settings`` is this
class.  Importing this module loads no solver code.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

#: The NLP plugin used when neither the problem file nor the caller names one.
DEFAULT_SOLVER = "ipopt"

#: ``progress(done, total, label)``: called by long searches as they advance.
ProgressCallback = Callable[[int, int, str], None]


@dataclass(frozen=True)
class Settings:
    """How to solve: the NLP plugin and its options, how many runners-up to rank, progress reporting.

    ``progress`` is ``None`` (no reports) or a :data:`ProgressCallback` that long searches call as they
    advance (the CLI passes one drawing a rich bar on a terminal; a library user passes their own).
    """

    solver: str = DEFAULT_SOLVER
    options: Mapping[str, Any] = field(default_factory=dict)
    top: int = 5
    progress: ProgressCallback | None = None
    exhaustive: bool = False  # searches: solve every candidate instead of pruning by bounds

    @classmethod
    def for_problem(cls, problem, solver: str | None = None, **kw) -> Settings:
        """Settings from the problem's (:class:`~optigrip.models.spec.Problem`) ``solver`` block, a CLI
        ``--solver`` overriding its name."""
        name = solver or problem.spec.solver.name
        options = problem.spec.solver.options if solver in (None, problem.spec.solver.name) else {}
        return cls(solver=name, options=dict(options), **kw)
