"""Readable terminal output: one summary table for many results, a detail block for one."""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from optigrip.models.result import Result
from rich.console import Console
from rich.markup import escape
from rich.table import Table


def _num(value, digits: int = 6) -> str:
    if value is None:
        return "—"
    if isinstance(value, (int,)) and not isinstance(value, bool):
        return str(value)
    try:
        return f"{float(value):.{digits}g}"
    except (TypeError, ValueError):
        return str(value)


def _verdict(r: Result) -> str:
    if r.ok:
        return "[green]ok[/green]"
    reasons = []
    if r.status == "failed":
        reasons.append("solver failed")
    if not r.check.agrees:
        reasons.append("check disagrees")
    if r.expect is not None and not r.expect.met:
        reasons.append("expect missed")
    return "[red]" + ", ".join(reasons) + "[/red]"


def summary_table(results: Sequence[Result], errors: Sequence[tuple[str, str]] = (), title: str = "optigrip"
                  ) -> Table:
    """One row per problem: kind, status, objective, check, expectation, time."""
    table = Table(title=title, title_justify="left")
    for col in ("problem", "kind", "status", "objective", "value", "check", "expect", "time [s]", "verdict"):
        table.add_column(escape(col), justify="right" if col in ("value", "time [s]") else "left")
    for r in results:
        check = f"{r.check.method}: {_num(r.check.value)}" if r.check.value is not None else r.check.method
        expect = "—" if r.expect is None else ("met" if r.expect.met else f"missed ({r.expect.reason})")
        table.add_row(r.name, r.problem, r.status, r.objective.name, _num(r.objective.value), check, expect,
                      f"{r.solver.seconds:.3f}", _verdict(r))
    for source, message in errors:
        table.add_row(source, "—", "input error", "—", "—", "—", "—", "—", f"[red]{escape(message)}[/red]")
    return table


def finger_table(r: Result) -> Table:
    """The fingers of one grip in the user's terms."""
    table = Table(title=f"{r.name}: fingers", title_justify="left")
    for col in ("#", "edge", "vertex", "at", "point", "direction", "torque", "force"):
        table.add_column(col, justify="right")
    for i, f in enumerate(r.fingers):
        point = "—" if f.point is None else f"({_num(f.point[0], 5)}, {_num(f.point[1], 5)})"
        direc = "—" if f.direction is None else f"({_num(f.direction[0], 4)}, {_num(f.direction[1], 4)})"
        table.add_row(str(i + 1), _num(f.edge), _num(f.vertex), _num(f.at, 5), point, direc, _num(f.torque, 5),
                      _num(f.force, 5))
    return table


def ranking_table(r: Result) -> Table | None:
    """The ranked runners-up of a search, when the result has them."""
    rows = r.extra.get("ranking") if r.extra else None
    if not rows:
        return None
    table = Table(title=f"{r.name}: best grips", title_justify="left")
    keys = list(rows[0].keys())
    for k in keys:
        table.add_column(str(k), justify="right")
    for row in rows:
        table.add_row(*[_num(row[k]) if not isinstance(row[k], (list, tuple)) else str(list(row[k])) for k in keys])
    return table


def print_detail(console: Console, r: Result) -> None:
    """Everything a user wants to read about one result."""
    console.print(f"[bold]{r.name}[/bold] ({r.problem}): {r.status}, {r.objective.name} = {_num(r.objective.value)}"
                  f"  [{r.solver.name}: {r.solver.status}, {r.solver.iterations} it, {r.solver.seconds:.3f} s]")
    if r.fingers:
        console.print(finger_table(r))
    ranking = ranking_table(r)
    if ranking is not None:
        console.print(ranking)
    details = ", ".join(f"{k}={_num(v) if not isinstance(v, (list, tuple, dict)) else v}"
                        for k, v in r.check.details.items())
    agree = "[green]agrees[/green]" if r.check.agrees else "[red]DISAGREES[/red]"
    console.print(f"check: {r.check.method} = {_num(r.check.value)} {agree}" + (f" ({details})" if details else ""))
    if r.expect is not None:
        console.print("expect: " + ("[green]met[/green]" if r.expect.met else f"[red]missed[/red]: {r.expect.reason}"))
    console.print()


def check_table(results: Sequence[Result], errors: Sequence[tuple[str, str]] = (), title: str = "optigrip check"
                ) -> Table:
    """Regression view: what each file expects, what it got, and whether that is a pass."""
    table = Table(title=title, title_justify="left")
    for col in ("file", "kind", "status", "value", "expected", "tol", "check", "verdict"):
        table.add_column(col, justify="right" if col in ("value", "expected", "tol") else "left")
    for r in results:
        e = r.expect
        expected = "—" if e is None else (_num(e.value) if e.value is not None else (e.status or "—"))
        if e is None:
            verdict = "[green]pass[/green] (no expect)" if r.ok else _verdict(r)
        else:
            verdict = "[green]pass[/green]" if r.ok else _verdict(r) + (f" {escape(e.reason)}" if e.reason else "")
        check = "[green]agrees[/green]" if r.check.agrees else "[red]disagrees[/red]"
        file = Path(r.source).name if r.source else r.name
        table.add_row(file, r.problem, r.status, _num(r.objective.value), expected,
                      "—" if e is None else _num(e.tolerance, 3), check, verdict)
    for source, message in errors:
        table.add_row(source, "—", "input error", "—", "—", "—", "—", f"[red]{escape(message)}[/red]")
    return table
