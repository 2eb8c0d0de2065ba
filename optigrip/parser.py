"""The command line's arguments: ``optigrip [-v|-q] [--version] COMMAND …`` (dispatch is in :mod:`.cli`)."""
from __future__ import annotations

import argparse

EXIT_CODES = """exit codes:
  0    every problem solved (a proven infeasible problem is solved), checks agree, expectations met
  1    a solver failure, a disagreeing cross-check or a missed expectation; compare: a solver that was
       run fails where the reference succeeds (unless --allow-failures)
  2    an input error (bad file, key or option); the other files are still solved and reported
  130  interrupted (Ctrl-C)
  141  stdout closed early (e.g. piped into head); output stops quietly"""


def _add_batch_options(p) -> None:
    p.add_argument("--executor", choices=("local", "dask"), default="local",
                   help="local: --workers processes of this machine (default); dask: Dask distributed (--scheduler)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://host:8786 (default: a "
                   "LocalCluster of --workers processes)")
    p.add_argument("--out", metavar="FILE.jsonl", help="append one JSON row per problem as it finishes "
                   "(synced); one batch writes a file at a time (it holds FILE.lock)")
    p.add_argument("--resume", action="store_true", help="skip the files that --out already has a row for")
    p.add_argument("--retry-failed", action="store_true",
                   help="with --resume: solve the files whose row is 'failed' again (their old rows are removed)")
    p.add_argument("--timeout", type=float, metavar="SECONDS",
                   help="stop a problem (with all it started) after SECONDS; it becomes that problem's "
                   "failed row")


def _add_allow_outside(p) -> None:
    p.add_argument("--allow-outside", action="store_true",
                   help="read outline files (object.file) outside the problem file's folder too (refused by default)")


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("must be >= 1")
    return value


def _common(parser: argparse.ArgumentParser, top: bool) -> None:
    """-v / -q / --no-progress, accepted before and after the command (``optigrip -q solve …`` or
    ``optigrip solve … -q``); the command's copies default to SUPPRESS so they do not reset the top's."""
    default = (lambda v: v) if top else (lambda v: argparse.SUPPRESS)
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-v", "--verbose", action="store_true", default=default(False),
                       help="solver logs (iterations, status) to stderr; the check's details in the text output")
    group.add_argument("-q", "--quiet", action="store_true", default=default(False),
                       help="only the summary (or the JSON) on stdout and errors on stderr; no progress bar")
    parser.add_argument("--no-progress", action="store_true", default=default(False),
                        help="no progress bar (it is drawn only when stderr is a terminal anyway)")
    parser.add_argument("--width", type=_positive, metavar="N", default=default(None),
                        help="lay tables out for N columns (default: the terminal's width; piped or "
                        "redirected: each table at its full width, unwrapped)")


def build_parser() -> argparse.ArgumentParser:
    from optigrip import __version__

    parser = argparse.ArgumentParser(
        prog="optigrip", formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EXIT_CODES,
        description="Optimal, certified finger placements on planar polygonal parts.\n\n"
                    "Without a command, optigrip solves the bundled demo problems and prints one summary "
                    "table.\nEach answer is cross-checked by an independent method. "
                    "See 'optigrip COMMAND -h' for a command's options.")
    parser.add_argument("--version", action="version", version=f"optigrip {__version__}")
    _common(parser, top=True)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser("solve", help="solve problem files (YAML or JSON) and cross-check the answers")
    p.add_argument("files", nargs="+", help="problem files, or directories of them; '-' reads one from stdin")
    p.add_argument("--json", action="store_true", help="print one JSON array on stdout and nothing else there")
    p.add_argument("--solver", help="NLP plugin (overrides the files' solver.name), e.g. ipopt, sqpmethod")
    p.add_argument("--top", type=_positive, default=5, help="runners-up to rank in a search (default 5)")
    p.add_argument("--plot", metavar="PATH", help="draw the grip to PATH (.png or .svg); with several files "
                   "each goes to PATH's stem + '-' + problem name + suffix, e.g. out-l-plate.png")
    p.add_argument("--workers", type=_positive, default=1,
                   help="solve files in N processes (default 1; at most one per file and per processor)")
    p.add_argument("--exhaustive", action="store_true", help="searches: solve every candidate, no bound pruning")
    _add_batch_options(p)
    _add_allow_outside(p)

    p = sub.add_parser("compare", help="solver comparison report: every solver against the reference")
    p.add_argument("files", nargs="+", help="problem files, or directories of them")
    p.add_argument("--solvers", help="comma-separated plugins (default: every plugin that loads here and applies "
                   "to the problem's kind; the others are listed as skipped, with why)")
    p.add_argument("--allow-failures", action="store_true",
                   help="exit 0 even when a solver asked for fails where the reference succeeds")
    p.add_argument("--repeat", type=_positive, default=3, help="solves per solver; times are medians (default 3)")
    p.add_argument("--out", metavar="DIR", help="write report.md, report.html, results.csv, results.json to DIR")
    p.add_argument("--timeout", type=float, default=60.0,
                   help="seconds per (problem, solver) in a worker process; 0 = in-process, no timeout")
    p.add_argument("--json", action="store_true", help="rows as JSON on stdout (tables go to stderr)")
    _add_allow_outside(p)

    p = sub.add_parser("check", help="regression run: solve files and compare with their expect blocks")
    p.add_argument("files", nargs="+", metavar="DIR", help="directories (or files) of YAML or JSON problems")
    p.add_argument("--solver", help="NLP plugin (overrides the files' solver.name)")
    p.add_argument("--workers", type=_positive, default=1,
                   help="solve files in N processes (default 1; at most one per file and per processor)")
    p.add_argument("--json", action="store_true", help="print the results as one JSON array")
    p.add_argument("--exhaustive", action="store_true", help="searches: solve every candidate, no bound pruning")
    _add_allow_outside(p)

    p = sub.add_parser("compile", help="show the compiled NLP(s) of a problem; optionally save them")
    p.add_argument("file", help="a problem file")
    p.add_argument("--emit", choices=("casadi", "c"), help="casadi: Function.save files; c: generated C source")
    p.add_argument("--out", metavar="DIR", help="directory for --emit")
    p.add_argument("--solver", default="ipopt", help="plugin of the saved nlpsol with --emit casadi (default ipopt)")
    _add_allow_outside(p)

    p = sub.add_parser("schema", help="print the JSON Schema of problem files (for editors), or of results")
    p.add_argument("--result", action="store_true", help="the schema of the JSON result format instead")
    p = sub.add_parser("demos", help="copy the bundled demo problems (YAML and outline files) into a directory")
    p.add_argument("dir", metavar="DIR", help="where to copy them (created if missing); then: optigrip solve DIR")
    p.add_argument("--force", action="store_true", help="overwrite files of the same name already in DIR")
    for p in sub.choices.values():
        _common(p, top=False)
    return parser
