"""Solver comparison output: a rich table on the terminal; Markdown, self-contained HTML, CSV and JSON files.

Every file starts with the environment record (:func:`environment`: optigrip, CasADi, Ipopt, Python,
NumPy, SciPy versions, the date and the machine) and a summary matrix (problem × solver: status, gap to
the reference, time), then one section per problem.  Where the record goes:

- ``report.md`` / ``report.html``: a table at the top;
- ``results.csv``: extra columns ``env_<key>`` repeated on every row (the file stays one plain table that
  any CSV reader takes; no comment lines);
- ``results.json``: an object ``{"environment": {...}, "summary": [...], "problems": [...]}``.

Unknown numbers (no reference, a plugin that reports no iteration count) are "—", never 0.  Error
messages are kept whole: folded in ``<details>`` in the HTML, listed in full under the table in the
Markdown.  The HTML embeds its figures as base64 PNG (one file to mail around); the Markdown links PNG
files written beside it.
"""
from __future__ import annotations

import base64
import csv
import datetime
import glob
import html
import json
import os
import platform
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from rich.markup import escape
from rich.table import Table

from optigrip.models.result import Result
from optigrip.reporting.comparison import ProblemReport, Row

COLUMNS = ("solver", "status", "objective", "gap", "iter", "time [s]", "wall [s]", "success", "worst case", "note")


def environment() -> dict[str, str]:
    """Where and with what the comparison ran: versions, UTC date, machine."""
    import casadi
    import numpy
    import scipy

    import optigrip

    return {"optigrip": optigrip.__version__, "casadi": casadi.__version__, "ipopt": ipopt_version(),
            "python": platform.python_version(), "numpy": numpy.__version__, "scipy": scipy.__version__,
            "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M:%S UTC"),
            "machine": f"{platform.node()} ({platform.platform()}, {platform.machine()}, "
                       f"{os.cpu_count()} CPUs)"}


def ipopt_version() -> str:
    """The Ipopt CasADi loads, from the versioned library file shipped beside it (libipopt.so.3.14.19)."""
    import casadi

    names = glob.glob(os.path.join(os.path.dirname(casadi.__file__), "*ipopt*"))
    found = sorted({m.group(1) for n in names if (m := re.search(r"libipopt[.-](?:so\.)?(\d+\.\d+\.\d+)",
                                                                    os.path.basename(n)))})
    return found[-1] if found else "unknown (no versioned libipopt beside casadi)"


def matrix(reports: Sequence[ProblemReport]) -> tuple[list[str], list[tuple[str, list[Row | None]]]]:
    """The summary: solver names (columns, in order of appearance) and per problem its row of cells."""
    solvers: list[str] = []
    for rep in reports:
        for row in rep.rows[1:]:
            if row.solver not in solvers:
                solvers.append(row.solver)
    out = []
    for rep in reports:
        by = {row.solver: row for row in rep.rows[1:]}
        out.append((rep.name, [by.get(s) for s in solvers]))
    return solvers, out


def cell_text(row: Row | None) -> str:
    """One summary cell: ok/FAIL, status, gap, time."""
    if row is None:
        return "—"
    gap = "gap —" if row.gap is None else f"gap {row.gap:+.1e}"
    t = "—" if row.time is None else f"{row.time:.3g} s"
    return f"{'ok' if row.success else 'FAIL'} {row.status}, {gap}, {t}"


def _num(value, digits: int = 6, scale: float | None = None) -> str:
    """As the text tables (:func:`optigrip.reporting.text.number`): never ``-0``, round-off below ``scale``'s
    precision ``0``; booleans yes/NO."""
    from optigrip.reporting.text import number

    if isinstance(value, bool):
        return "yes" if value else "NO"
    return number(value, digits, scale)


def cells(row: Row, scale: float | None = None) -> list[str]:
    """A row as display strings, in :data:`COLUMNS` order; ``scale``: the size of the problem's objective
    (its reference value), below whose precision a value prints 0."""
    gap = "—" if row.gap is None else f"{row.gap:+.2e}"
    return [row.solver, row.status, _num(row.objective, 6, scale), gap, _num(row.iterations), _num(row.time, 3),
            _num(row.wall, 3), _num(row.success), _num(row.worst_case, 6, scale), row.note]


def rich_tables(reports: Sequence[ProblemReport]) -> list[Table]:
    """One terminal table per problem."""
    from optigrip.reporting.text import fit_table  # laid out at the width of the console it is printed on

    short = {"objective": "value", "time [s]": "solve s", "wall [s]": "wall s", "success": "ok", "worst case": "worst"}
    columns = [(escape(short.get(col, col)), "text" if col in ("solver", "status", "note") else "num")
               for col in COLUMNS]
    tables = []
    for rep in reports:
        rows = []
        for row in rep.rows:
            c = [escape(x) for x in cells(row, rep.reference)]  # plugin messages may hold [brackets]
            c[7] = "[green]yes[/green]" if row.success else "[red]NO[/red]"
            rows.append(c)
        title = f"{rep.name} ({rep.kind}) — reference {rep.reference_method}: {_num(rep.reference)}"
        tables.append(fit_table(escape(title), columns, rows))
    return tables


def flat_rows(reports: Sequence[ProblemReport]) -> list[dict]:
    return [row.to_json() for rep in reports for row in rep.rows]


def write_csv(reports: Sequence[ProblemReport], path: Path, env: dict[str, str] | None = None) -> Path:
    """One row per cell; the environment as ``env_<key>`` columns on every row (see the module docstring)."""
    env = environment() if env is None else env
    rows = flat_rows(reports)
    fields = list(Row.__dataclass_fields__)
    extra = {f"env_{k}": v for k, v in env.items()}
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields + list(extra))
        writer.writeheader()
        for row in rows:
            writer.writerow({**{k: ("" if row[k] is None else row[k]) for k in fields}, **extra})
    return path


def write_json(reports: Sequence[ProblemReport], path: Path, env: dict[str, str] | None = None) -> Path:
    """``{"environment", "summary" (problem -> solver -> ok/status/gap/time), "problems" (all rows)}``."""
    solvers, grid = matrix(reports)
    summary = [{"problem": name, "cells": {s: None if r is None else {"success": r.success, "status": r.status,
                "gap": r.gap, "time": r.time, "note": r.note} for s, r in zip(solvers, cells_)}}
               for name, cells_ in grid]
    data = {"environment": environment() if env is None else env, "summary": summary,
            "problems": [{"name": r.name, "problem": r.kind, "file": r.source,
                          "reference": {"method": r.reference_method, "value": r.reference},
                          "rows": [row.to_json() for row in r.rows]} for r in reports]}
    path.write_text(json.dumps(data, indent=2, allow_nan=False, default=_finite))
    return path


def _finite(value):
    return None if isinstance(value, float) and not np.isfinite(value) else str(value)


def representative(problem, first_runs: Mapping[str, Result | None], fallback: Result | None = None):
    """The result whose grip the report draws: the run of the solver ``solve`` uses for ``problem`` (its
    ``solver`` block, default ipopt) when that run is ok, so ``compare`` and ``solve`` draw the same grip
    where optima tie; else the first ok run in the order given; else ``fallback``.

    ``first_runs`` maps each solver to its first run's result (None: the cell gave none)."""
    own = first_runs.get(problem.spec.solver.name)
    if own is not None and own.ok:
        return own
    return next((r for r in first_runs.values() if r is not None and r.ok), fallback)


def _figures(rep: ProblemReport) -> list[tuple[str, bytes]]:
    """(caption, PNG bytes) for one problem: its grip and the solvers' times."""
    from optigrip.reporting import plot

    out = []
    if rep.result is not None and rep.problem is not None:
        try:
            out.append((f"{rep.name}: grip", plot.to_bytes(plot.figure_for(rep.problem, rep.result))))
        except Exception as exc:  # a figure must never cost the report
            out.append((f"{rep.name}: grip not drawn ({type(exc).__name__}: {exc})", b""))
    timed = [r for r in rep.rows if r.time is not None]
    if timed:
        out.append((f"{rep.name}: solver times", plot.to_bytes(timing_figure(rep.name, timed))))
    return out


def timing_figure(name: str, timed: Sequence[Row]):
    """The solvers' median times as horizontal bars on a log axis, each bar labelled with its value; the
    axis spans whole decades and labels only them (no minor-tick labels to overlap), with room on the
    right for the values."""
    import math

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import LogLocator, NullFormatter

    times = [max(float(r.time), 1e-6) for r in timed]
    fig = Figure(figsize=(6, 0.45 * len(timed) + 1.2), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    bars = ax.barh([r.solver for r in timed], times, color=["#27ae60" if r.success else "#c0392b" for r in timed])
    ax.set_xscale("log")
    lo = 10.0 ** math.floor(math.log10(min(times)))
    hi = 10.0 ** (math.ceil(math.log10(max(times))) + 1)  # a decade of room for the values
    ax.set_xlim(lo, hi)
    ax.xaxis.set_major_locator(LogLocator(base=10, numticks=8))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.bar_label(bars, labels=[f"{t:.3g} s" for t in times], padding=3, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("median time in NLP solves [s] (green: success)")
    ax.set_title(f"{name}: solver times", fontsize=10)
    return fig


SHORT = 90  # characters of a note shown before it is folded


def _short(note: str) -> str:
    first = note.strip().splitlines()[0] if note.strip() else ""
    return first if len(first) <= SHORT and "\n" not in note.strip() else first[:SHORT].rstrip() + " …"


def _md_table(rows: Sequence[Row]) -> str:
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for row in rows:
        c = cells(row)
        c[-1] = _short(row.note) + (" (in full below)" if _short(row.note) != row.note.strip() else "")
        lines.append("| " + " | ".join(x.replace("|", "\\|") for x in c) + " |")
    full = [r for r in rows if _short(r.note) != r.note.strip()]
    for r in full:
        lines += ["", f"<details><summary>{r.solver}: full message</summary>", "", "```text", r.note.strip(), "```",
                  "", "</details>"]
    return "\n".join(lines)


def _md_env(env: dict[str, str]) -> list[str]:
    return ["| environment | |", "|---|---|", *[f"| {k} | {v} |" for k, v in env.items()], ""]


def _md_matrix(reports: Sequence[ProblemReport]) -> list[str]:
    solvers, grid = matrix(reports)
    out = ["| problem | " + " | ".join(solvers) + " |", "|---|" + "---|" * len(solvers)]
    out += ["| " + name + " | " + " | ".join(cell_text(r) for r in row) + " |" for name, row in grid]
    return out + [""]


def write_reports(reports: Sequence[ProblemReport], out: str | Path, repeat: int) -> dict[str, Path]:
    """Write report.md (+ PNGs), report.html (figures embedded), results.csv and results.json to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    env = environment()
    intro = (f"Each problem solved by each NLP plugin ({repeat} repeat(s); times are medians inside the NLP "
             "solves). `gap` is objective minus the analytic/certified reference; `success` (ok) means solved, "
             "cross-check agreeing and |gap| ≤ 1e-4·max(1, |reference|). — marks an unknown number.")
    md = ["# optigrip solver comparison", "", *_md_env(env), "## Summary", "", intro, "", *_md_matrix(reports)]
    body = []
    for rep in reports:
        figs = _figures(rep)
        md += [f"## {rep.name} ({rep.kind})", "", f"File `{rep.source}`; reference ({rep.reference_method}): "
               f"{_num(rep.reference)}", "", _md_table(rep.rows), ""]
        section = [f'<h2 id="{_safe(rep.name)}">{html.escape(rep.name)} ({html.escape(rep.kind)})</h2>',
                   f"<p>File <code>{html.escape(rep.source)}</code>; reference "
                   f"({html.escape(str(rep.reference_method))}): {_num(rep.reference)}</p>", f'<div class="wide">{_html_table(rep.rows)}</div>']
        for i, (caption, png) in enumerate(figs):
            if not png:
                md += [f"*{caption}*", ""]
                section.append(f"<p><em>{html.escape(caption)}</em></p>")
                continue
            name = f"{_safe(rep.name)}-{i}.png"
            (out / name).write_bytes(png)
            md += [f"![{caption}]({name})", ""]
            section.append(f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,'
                           f'{base64.b64encode(png).decode()}"><figcaption>{html.escape(caption)}</figcaption>'
                           "</figure>")
        body.append("\n".join(section))
    paths = {"markdown": out / "report.md", "html": out / "report.html", "csv": out / "results.csv",
             "json": out / "results.json"}
    paths["markdown"].write_text("\n".join(md))
    paths["html"].write_text(_HTML.format(env=_html_env(env), summary=_html_matrix(reports),
                                          intro=html.escape(intro.replace("`", "")),
                                          body="\n".join(body)))
    write_csv(reports, paths["csv"], env)
    write_json(reports, paths["json"], env)
    return paths


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def _html_note(note: str) -> str:
    short = _short(note)
    if short == note.strip():
        return html.escape(note)
    return f"<details><summary>{html.escape(short)}</summary><pre>{html.escape(note.strip())}</pre></details>"


def _html_table(rows: Sequence[Row]) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in COLUMNS)
    body = []
    for row in rows:
        cls = "ok" if row.success else "bad"
        c = cells(row)
        tds = "".join(f"<td>{html.escape(x)}</td>" for x in c[:-1]) + f"<td>{_html_note(row.note)}</td>"
        body.append(f'<tr class="{cls}">{tds}</tr>')
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _html_env(env: dict[str, str]) -> str:
    rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in env.items())
    return f'<table class="env"><tbody>{rows}</tbody></table>'


def _two_lines(text: str) -> str:
    return "<br>".join(html.escape(part) for part in text.split(", ", 1))


def _html_matrix(reports: Sequence[ProblemReport]) -> str:
    solvers, grid = matrix(reports)
    head = "<th>problem</th>" + "".join(f"<th>{html.escape(s)}</th>" for s in solvers)
    body = []
    for name, row in grid:
        tds = "".join(f'<td class="{"na" if r is None else "ok" if r.success else "bad"}" '
                      f'title="{html.escape(r.note if r else "")}">{_two_lines(cell_text(r))}</td>' for r in row)
        body.append(f'<tr><th><a href="#{_safe(name)}">{html.escape(name)}</a></th>{tds}</tr>')
    return f'<table class="matrix"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


_HTML = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>optigrip solver comparison</title>
<link rel="icon" href="data:,">
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em; max-width: 1400px; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; vertical-align: top; }}
td:first-child, td:nth-child(2), td:last-child {{ text-align: left; }}
tr.ok td:nth-child(8) {{ color: #1e8449; }} tr.bad td:nth-child(8) {{ color: #c0392b; font-weight: bold; }}
table.env th, table.matrix th {{ text-align: left; background: #f4f6f7; }}
table.matrix {{ font-size: 0.8em; }} table.matrix td {{ text-align: left; }}
table.matrix th {{ overflow-wrap: anywhere; }} th:last-child {{ text-align: left; }}
div.wide {{ max-width: 100%; overflow-x: auto; }}
table.matrix td.ok {{ background: #e9f7ef; }} table.matrix td.bad {{ background: #fdedec; color: #922b21; }}
details pre {{ white-space: pre-wrap; max-width: 60em; font-size: 0.85em; }}
figure {{ display: inline-block; margin: 0.5em; }} img {{ max-width: 100%; }}
</style></head><body>
<h1>optigrip solver comparison</h1>
{env}
<h2>Summary</h2>
<p>{intro}</p>
<div class="wide">{summary}</div>
{body}
</body></html>
"""
