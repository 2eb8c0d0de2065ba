"""The records of a solver comparison: one :class:`Row` per (problem, solver), one :class:`ProblemReport`
per problem.  ``optigrip compare`` fills them; :mod:`reporting.report` draws them."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

from optigrip.models.result import Result
from optigrip.models.spec import Problem


@dataclass(frozen=True)
class Row:
    """One line of the comparison table."""

    problem: str
    kind: str
    solver: str
    status: str
    objective: float | None
    reference: float | None
    gap: float | None
    iterations: int | None
    time: float | None  # median seconds inside the NLP solves
    wall: float | None  # median seconds of the whole solve_problem call (search + checks)
    success: bool
    raw_status: str = ""
    note: str = ""
    worst_case: float | None = None  #: the grip's worst case under placement error (``robustness``, docs/theory.md §5)

    def to_json(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class ProblemReport:
    """All rows of one problem, plus a representative result and the problem (for its figure)."""

    name: str
    kind: str
    source: str
    reference_method: str | None
    reference: float | None
    rows: tuple[Row, ...]
    result: Result | None = field(default=None, compare=False)
    problem: Problem | None = field(default=None, compare=False, repr=False)
    skipped: tuple[tuple[str, str], ...] = ()  #: (plugin, why) not run because it does not apply to the kind

    @property
    def failures(self) -> tuple[Row, ...]:
        """The solver rows that failed where the reference succeeded (none when the reference failed)."""
        if not self.rows or not self.rows[0].success:
            return ()
        return tuple(r for r in self.rows[1:] if not r.success)
