"""Solver comparison output: a rich table on the terminal; Markdown, self-contained HTML, CSV and JSON files.

The HTML embeds its figures as base64 PNG (one file to mail around); the Markdown links PNG files
written beside it.
"""
from __future__ import annotations

import base64
import csv
import html
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from optigrip.reporting.compare import ProblemReport, Row
from rich.markup import escape
from rich.table import Table

COLUMNS = ("solver", "status", "objective", "gap", "iter", "time [s]", "wall [s]", "success", "note")


def _num(value, digits: int = 6) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "NO"
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}g}"


def cells(row: Row) -> list[str]:
    """A row as display strings, in :data:`COLUMNS` order."""
    gap = "—" if row.gap is None else f"{row.gap:+.2e}"
    return [row.solver, row.status, _num(row.objective), gap, _num(row.iterations), _num(row.time, 3),
            _num(row.wall, 3), _num(row.success), row.note]


def rich_tables(reports: Sequence[ProblemReport]) -> list[Table]:
    """One terminal table per problem."""
    tables = []
    for rep in reports:
        t = Table(title=f"{rep.name} ({rep.kind}) — reference {rep.reference_method}: {_num(rep.reference)}",
                  title_justify="left")
        for col in COLUMNS:
            col = escape(col)
            if col == "note":
                t.add_column(col, overflow="ellipsis", no_wrap=True, max_width=36)
            else:
                t.add_column(col, justify="left" if col in ("solver", "status") else "right", no_wrap=True)
        for row in rep.rows:
            c = [escape(x) for x in cells(row)]  # plugin messages may hold [brackets]
            c[7] = "[green]yes[/green]" if row.success else "[red]NO[/red]"
            t.add_row(*c)
        tables.append(t)
    return tables


def flat_rows(reports: Sequence[ProblemReport]) -> list[dict]:
    return [row.to_json() for rep in reports for row in rep.rows]


def write_csv(reports: Sequence[ProblemReport], path: Path) -> Path:
    rows = flat_rows(reports)
    fields = list(Row.__dataclass_fields__)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row[k] is None else row[k]) for k in fields})
    return path


def write_json(reports: Sequence[ProblemReport], path: Path) -> Path:
    data = [{"name": r.name, "problem": r.kind, "file": r.source, "reference": {"method": r.reference_method,
             "value": r.reference}, "rows": [row.to_json() for row in r.rows]} for r in reports]
    path.write_text(json.dumps(data, indent=2, allow_nan=False, default=_finite))
    return path


def _finite(value):
    return None if isinstance(value, float) and not np.isfinite(value) else str(value)


def _figures(rep: ProblemReport) -> list[tuple[str, bytes]]:
    """(caption, PNG bytes) for one problem: its grip and the solvers' times."""
    from matplotlib.figure import Figure
    from optigrip.models.spec import load_problem
    from optigrip.reporting import plot

    out = []
    if rep.result is not None:
        try:
            out.append((f"{rep.name}: grip", plot.to_bytes(plot.figure_for(load_problem(rep.source), rep.result))))
        except Exception as exc:  # a figure must never cost the report
            out.append((f"{rep.name}: grip not drawn ({type(exc).__name__}: {exc})", b""))
    timed = [r for r in rep.rows if r.time is not None]
    if timed:
        fig = Figure(figsize=(6, 0.45 * len(timed) + 1.2), layout="constrained")
        ax = fig.add_subplot()
        ax.barh([r.solver for r in timed], [max(r.time, 1e-6) for r in timed],
                color=["#27ae60" if r.success else "#c0392b" for r in timed])
        ax.set_xscale("log")
        ax.invert_yaxis()
        ax.set_xlabel("median time in NLP solves [s] (green: success)")
        ax.set_title(f"{rep.name}: solver times", fontsize=10)
        out.append((f"{rep.name}: solver times", plot.to_bytes(fig)))
    return out


def _md_table(rows: Sequence[Row]) -> str:
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for row in rows:
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells(row)) + " |")
    return "\n".join(lines)


def write_reports(reports: Sequence[ProblemReport], out: str | Path, repeat: int) -> dict[str, Path]:
    """Write report.md (+ PNGs), report.html (figures embedded), results.csv and results.json to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    md = ["# optigrip solver comparison", "",
          f"Each problem solved by each NLP plugin ({repeat} repeat(s); times are medians). `gap` is objective "
          "minus the analytic/certified reference; `success` means solved, cross-check agreeing and "
          "|gap| ≤ 1e-4·max(1, |reference|).", ""]
    body = []
    for rep in reports:
        figs = _figures(rep)
        md += [f"## {rep.name} ({rep.kind})", "", f"File `{rep.source}`; reference ({rep.reference_method}): "
               f"{_num(rep.reference)}", "", _md_table(rep.rows), ""]
        section = [f"<h2>{html.escape(rep.name)} ({html.escape(rep.kind)})</h2>",
                   f"<p>File <code>{html.escape(rep.source)}</code>; reference "
                   f"({html.escape(str(rep.reference_method))}): {_num(rep.reference)}</p>", _html_table(rep.rows)]
        for i, (caption, png) in enumerate(figs):
            if not png:
                md += [f"*{caption}*", ""]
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
    paths["html"].write_text(_HTML.format(body="\n".join(body), repeat=repeat))
    write_csv(reports, paths["csv"])
    write_json(reports, paths["json"])
    return paths


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def _html_table(rows: Sequence[Row]) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in COLUMNS)
    body = []
    for row in rows:
        cls = "ok" if row.success else "bad"
        body.append(f'<tr class="{cls}">' + "".join(f"<td>{html.escape(c)}</td>" for c in cells(row)) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


_HTML = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>optigrip solver comparison</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em; max-width: 1200px; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }}
td:first-child, td:nth-child(2), td:last-child {{ text-align: left; }}
tr.ok td:nth-child(8) {{ color: #1e8449; }} tr.bad td:nth-child(8) {{ color: #c0392b; font-weight: bold; }}
figure {{ display: inline-block; margin: 0.5em; }} img {{ max-width: 100%; }}
</style></head><body>
<h1>optigrip solver comparison</h1>
<p>{repeat} repeat(s) per solver; times are medians. <em>gap</em> = objective − analytic/certified reference.</p>
{body}
</body></html>
"""
