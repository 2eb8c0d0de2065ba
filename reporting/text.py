"""Readable terminal output: one summary table for many results, a detail block for one.

Every table fits the console it is printed on (laid out when printed, at the console's width; 80
columns still fit): short headers that never fold, numbers to 6 significant digits (no ``-0``),
booleans as yes/no, long text cells wrapped at spaces only when the page is too narrow.  Names and paths come from the user
and are shown through :func:`safe`: control characters escaped, length bounded, rich markup inert.
"""
from __future__ import annotations

import math
import unicodedata
from collections.abc import Mapping, Sequence
from dataclasses import fields
from pathlib import Path

from rich import box
from rich.cells import cell_len
from rich.console import Console, ConsoleOptions, RenderResult
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from optigrip.models.result import Result, Units

#: Longest name or path shown in a table cell; longer ones keep their start and end.
MAX_SHOWN = 60

#: Ranking-table headers, shortened so that no header has to fold.
_SHORT = {"total_force": "total", "max_force": "max", "worst_case_total_force": "total",
          "worst_case_max_force": "max", "check_value": "checked", "agrees": "ok", "epsilon": "ε"}
#: Columns shown with fewer digits: how far a grip stays from the boundary is a magnitude, not a result.
_DIGITS = {"clearance": 3}


def safe(text, limit: int = MAX_SHOWN) -> str:
    """``text`` fit to print: control characters as escapes (``\\n``), at most ``limit`` characters, no markup."""
    s = "".join(ascii(ch)[1:-1] if unicodedata.category(ch)[0] == "C" else ch for ch in str(text))
    if len(s) > limit:
        keep = max(limit - 1, 2)
        s = s[: keep - keep // 3] + "…" + s[len(s) - keep // 3:]
    return escape(s)


def number(value, digits: int = 6, scale: float | None = None) -> str:
    """A number to ``digits`` significant digits; yes/no for booleans; ``—`` for none; never ``-0``.

    ``scale``: the size of the column's quantity (1 for fractions and unit directions, the part's size for
    lengths and torques); a value below ``scale·10^-digits`` is round-off at the table's precision and
    prints ``0`` (``-2.4553e-15`` beside values of order 1)."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(number(v, digits, scale) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{safe(k)}: {_num(v, digits)}" for k, v in value.items()) + "}"
    if isinstance(value, int):
        return str(value)
    try:
        x = float(value)
    except (TypeError, ValueError):
        return safe(value)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if scale is not None and abs(x) < abs(scale) * 10.0 ** -digits:
        return "0"
    text = f"{x:.{digits}g}"
    return "0" if text in ("-0", "0") else text


_num = number  # the short name this module's tables use


def length_scale(points) -> float | None:
    """The size of a grip for its table: the largest distance between two of its points (a torque of a unit
    force about G is of this order); None without two points."""
    pts = [p for p in points if p is not None]
    if len(pts) < 2:
        return None
    return max(math.dist(a, b) for a in pts for b in pts) or None


#: The page width a table is laid out for when it is not printed on a console (its natural size up to this).
PAGE = 80


def _longest_word(cells: Sequence[str]) -> int:
    words = [w for c in cells for w in Text.from_markup(c).plain.split()]
    return max((cell_len(w) for w in words), default=1)


class FitTable:
    """A compact table laid out when printed, to the console's width (:func:`layout`).

    A rich renderable: ``console.print(fit_table(...))`` uses the whole page of that console, so a wide
    terminal or a wide ``--width`` keeps rows on one line; :meth:`table` lays it out for a given page.
    """

    def __init__(self, title: str, columns: Sequence[tuple], rows: Sequence[Sequence[str]]):
        self.title, self.columns, self.rows = title, tuple(columns), tuple(tuple(r) for r in rows)

    def table(self, page: int = PAGE) -> Table:
        """The rich Table laid out for ``page`` columns."""
        return layout(self.title, self.columns, self.rows, page)

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        yield self.table(options.max_width)

    @property
    def row_count(self) -> int:
        return len(self.rows)


def fit_table(title: str, columns: Sequence[tuple], rows: Sequence[Sequence[str]]) -> FitTable:
    """A compact table that fits the page it is printed on (see :func:`layout`)."""
    return FitTable(title, columns, rows)


def layout(title: str, columns: Sequence[tuple], rows: Sequence[Sequence[str]], page: int = PAGE) -> Table:
    """A compact table that fits ``page`` columns.

    Each column is (header, kind) or (header, kind, floor): ``num`` (right-aligned, never wrapped) or
    ``text`` (wrapped at spaces).  A text column is kept as wide as its longest word while the page has
    room, so words fold only when they cannot fit, and never narrower than ``floor``; headers never fold.
    """
    table = Table(title=title, title_justify="left", box=box.SIMPLE_HEAD, show_edge=False, pad_edge=False,
                  padding=(0, 1, 0, 0))
    natural = [max([cell_len(header)] + [cell_len(Text.from_markup(r[i]).plain) for r in rows])
               for i, (header, *_) in enumerate(columns)]
    room = page - 2 * (len(columns) - 1) - sum(w for w, (_, k, *_) in zip(natural, columns) if k == "num")
    text = [i for i, (_, k, *_) in enumerate(columns) if k == "text"]
    # a text column may narrow down to its longest word (words stay whole), and below that to 10
    floor = {i: max(cell_len(columns[i][0]), min(_longest_word([r[i] for r in rows]), 10),
                    min(natural[i], *columns[i][2:3] or [0])) for i in text}
    longest = {i: max(floor[i], _longest_word([r[i] for r in rows])) for i in text}
    while text and sum(natural[i] for i in text) > room:  # first wrap at spaces, widest column first
        i = max(text, key=lambda j: natural[j] - longest[j])
        if natural[i] <= longest[i]:
            break
        natural[i] -= 1
    while text and sum(natural[i] for i in text) > room:  # narrow the widest text column first
        i = max(text, key=lambda j: natural[j] - floor[j])
        if natural[i] <= floor[i]:
            break
        natural[i] -= 1
    for (header, kind, *_), width in zip(columns, natural):
        if kind == "num":
            table.add_column(header, justify="right", no_wrap=True, min_width=width)
        else:
            table.add_column(header, justify="left", overflow="fold", min_width=width, max_width=width)
    for row in rows:
        table.add_row(*row)
    return table


def _status(r: Result) -> str:
    """The status, green when the result is ok, else red with what went wrong."""
    return f"[green]{r.status}[/green]" if r.ok else f"[red]{r.status}[/red]: {_verdict(r)}"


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


def _method(text: str) -> str:
    """A check method's name, breakable after each ``+`` so a narrow column wraps it between parts."""
    return safe(text, 200).replace("+", "+ ")


def summary_table(results: Sequence[Result], errors: Sequence[tuple[str, str]] = (), title: str = "optigrip"
                  ) -> FitTable:
    """One row per problem: kind, objective value, whether the independent check agrees, the wall time of
    the whole problem (:attr:`Result.seconds`: search, NLPs and checks), and the status (red, with the
    reasons — solver failed, check disagrees, expect missed — unless all
    is well).

    Input errors are rows too; their messages are on stderr, whole.
    """
    rows = []
    for r in results:
        rows.append([safe(r.name), r.problem, _num(r.objective.value), _num(r.check.agrees),
                     f"{wall_seconds(r):.2f}", _status(r)])
    for source, _message in errors:
        rows.append([safe(Path(source).name), "—", "—", "—", "—", "[red]input error[/red]"])
    return fit_table(safe(title, 200), [("problem", "text"), ("kind", "num"), ("value", "num"), ("check", "num"),
                                     ("s", "num"), ("status", "text", 10)], rows)


def wall_seconds(r: Result) -> float:
    """The whole problem's wall time; a result made without the pipeline has only its NLP solver's time."""
    return r.seconds if r.seconds is not None else r.solver.seconds


def _in(unit: str | None) -> str:
    return f" \\[{safe(unit, 20)}]" if unit else ""


def _pair(p, digits: int = 5, scale: float | None = None) -> str:
    return "—" if p is None else f"({_num(p[0], digits, scale)}, {_num(p[1], digits, scale)})"


def finger_table(r: Result) -> FitTable:
    """The fingers of one grip in the user's terms (headers carry the result's units, when it has any)."""
    rows, size = [], length_scale([f.point for f in r.fingers])  # round-off below the part's size prints 0
    torques = max((abs(f.torque) for f in r.fingers if f.torque is not None), default=None)
    size = size or torques  # raw wrench form: no points, the torques' own size
    coords = max((abs(c) for f in r.fingers if f.point is not None for c in f.point), default=None)
    forces = max((abs(f.force) for f in r.fingers if f.force is not None), default=None)
    for i, f in enumerate(r.fingers):
        on = f"edge {f.edge}" if f.edge is not None else (f"vertex {f.vertex}" if f.vertex is not None else "—")
        rows.append([str(i + 1), on, _num(f.at, 5, 1.0), _pair(f.point, 5, coords), _pair(f.direction, 4, 1.0),
                     _num(f.torque, 5, size), _num(f.force, 5, forces)])
    u = r.units or Units()
    return fit_table(f"{safe(r.name)}: fingers", [("#", "num"), ("on", "num"), ("at", "num"),
                                                (f"point{_in(u.length)}", "text"), ("direction", "text"),
                                                (f"torque{_in(u.torque)}", "num"), (f"force{_in(u.force)}", "num")],
                     rows)


def ranking_table(r: Result) -> FitTable | None:
    """The ranked runners-up of a search, when the result has them."""
    rows = getattr(r.extras, "ranking", None)
    if not rows:
        return None
    keys = [f.name for f in fields(rows[0])]  # a family's ranked-row record: one column per field

    def kind(k) -> str:
        sample = [getattr(row, k) for row in rows]
        return "num" if all(isinstance(v, (int, float)) or v is None for v in sample) else "text"

    cells = [[_method(v) if isinstance(v, str) and k == "check" else safe(v, 200) if isinstance(v, str) else
              _num(v, _DIGITS.get(k, 6), 1.0 if k == "at" else None)
              for k, v in ((k, getattr(row, k)) for k in keys)] for row in rows]
    return fit_table(f"{safe(r.name)}: best grips", [(safe(_SHORT.get(k, str(k)), 20), kind(k)) for k in keys], cells)


def _details(details: Mapping) -> str:
    return ", ".join(f"{safe(k)}={_num(v)}" for k, v in details.items())


def check_line(r: Result) -> str:
    """The check's verdict in one plain line: its method, whether it agrees, and the gap between the
    solve's value and the check's (the details are in ``-v`` and in the JSON)."""
    agree = "[green]agrees[/green]" if r.check.agrees else "[red]DISAGREES[/red]"
    gap = None
    if r.objective.value is not None and r.check.value is not None:
        try:
            gap = abs(float(r.objective.value) - float(r.check.value))
        except (TypeError, ValueError):
            gap = None
    return (f"check: {safe(r.check.method, 200)} {agree}" + (f", gap {_num(gap, 3)}" if gap is not None else ""))


def torque_weight_line(r: Result) -> str | None:
    """``torque weight λ = …`` with how it was chosen and its units, for kinds that use one."""
    lam = getattr(r.extras, "torque_weight", None)
    if lam is None:
        return None
    value, mode, units = (getattr(lam, k, None) for k in ("value", "mode", "units"))
    if value is None:  # a bare number (an extras record from outside optigrip)
        value = lam
    said = "; ".join(str(x) for x in (mode, units) if x)
    return f"torque weight λ = {_num(value)}" + (f" ({safe(said, 200)})" if said else "")


def print_detail(console: Console, r: Result, verbose: bool = False) -> None:
    """Everything a user wants to read about one result (``verbose``: the check's details too)."""
    u = r.units or Units()
    console.print(f"[bold]{safe(r.name)}[/bold] ({r.problem}): {r.status}, {r.objective.name} = "
                  f"{_num(r.objective.value)}  \\[{safe(r.solver.name)}: {safe(r.solver.status, 200)}, "
                  f"{r.solver.iterations} it; {wall_seconds(r):.3f} s in all]", highlight=False)
    if u.length or u.force:
        console.print(f"units: length {safe(u.length or '(as given)', 20)}, force {safe(u.force or '(as given)', 20)}"
                      + (f", torque {safe(u.torque, 40)}" if u.torque else ""), highlight=False)
    if r.error is not None:
        console.print(f"[red]error[/red]: {safe(r.error, 2000)}", highlight=False)
    if r.fingers:
        console.print(finger_table(r))
    ranking = ranking_table(r)
    if ranking is not None:
        console.print(ranking)
    console.print(check_line(r), highlight=False)
    details = _details(r.check.details)
    if verbose and details:
        console.print(f"  value {_num(r.check.value)}; {details}", highlight=False)
    lam = torque_weight_line(r)
    if lam is not None:
        console.print(lam, highlight=False)
    if r.robustness is not None:  # placement error (docs/theory.md §5), one line
        console.print(safe(r.robustness.summary(), 400), highlight=False)
    for warning in r.warnings:
        console.print(f"[yellow]warning[/yellow]: {safe(warning, 400)}", highlight=False)
    if r.expect is not None:
        console.print("expect: " + ("[green]met[/green]" if r.expect.met
                                    else f"[red]missed[/red]: {safe(r.expect.reason, 400)}"), highlight=False)
    console.print()


def check_table(results: Sequence[Result], errors: Sequence[tuple[str, str]] = (), title: str = "optigrip check"
                ) -> FitTable:
    """Regression view: what each file got (its value, or its status when there is none), what it expects,
    and the verdict (pass, or why not: solver failed, check disagrees, expect missed and by how much)."""
    rows = []
    for r in results:
        e = r.expect
        if e is None:
            expected = "—"
        else:
            expected = f"{_num(e.value)} ± {_num(e.tolerance, 3)}" if e.value is not None else (e.status or "—")
        if e is None:
            verdict = "[green]pass[/green] (no expect)" if r.ok else _verdict(r)
        else:
            verdict = "[green]pass[/green]" if r.ok else _verdict(r) + (f" {safe(e.reason, 400)}" if e.reason else "")
        got = _num(r.objective.value) if r.status == "optimal" else r.status
        file = Path(r.source).name if r.source else r.name
        rows.append([safe(file), got, expected, verdict])
    for source, _message in errors:
        rows.append([safe(Path(source).name), "error", "—", "[red]input error[/red]"])
    return fit_table(safe(title, 200), [("file", "text"), ("value", "num"), ("expected", "text"),
                                     ("verdict", "text", 16)], rows)


def compare_notes(reports, failures, allowed: bool) -> list[str]:
    """``compare``'s lines under its tables: the plugins each problem skipped (and why), and the solver
    runs that failed where the reference succeeded (``failures``: (problem name, row) pairs)."""
    lines = [f"{safe(rep.name)}: skipped " + "; ".join(f"{safe(s)} ({safe(why, 300)})" for s, why in rep.skipped)
             for rep in reports if rep.skipped]
    if failures:
        what = "allowed by --allow-failures" if allowed else "exit 1; --allow-failures to accept"
        lines.append(f"[red]{len(failures)} solver run(s) failed where the reference succeeded[/red] ({what}): "
                     + ", ".join(f"{safe(row.solver)} on {safe(name)}" for name, row in failures))
    return lines
