"""optigrip command line: ``python solve.py`` (the bundled demos) or ``python solve.py solve FILE…``.

Exit codes: 0 all solved (proven infeasible counts as solved); 2 input error; 1 solver failure,
failed cross-check or missed expectation.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # `python solve.py` from anywhere
    sys.path.insert(0, str(HERE))

from rich.console import Console  # noqa: E402

from models.errors import InputError  # noqa: E402

DEMO_DIR = HERE / "problems"
YAML_SUFFIXES = (".yaml", ".yml", ".json")


def expand_paths(paths: Sequence[str]) -> list[str]:
    """Files as given; a directory stands for the YAML files in it (sorted)."""
    out = []
    for p in paths:
        path = Path(p)
        if path.is_dir():
            out.extend(str(f) for f in sorted(path.iterdir()) if f.suffix in YAML_SUFFIXES)
        else:
            out.append(p)
    return out


def solve_files(paths: Sequence[str], solver: str | None = None, top: int = 5, progress: bool | None = None):
    """Load, solve and cross-check each file; returns (results, input errors as (file, message))."""
    from formulations import Settings, failed_result, solve_problem
    from models.spec import load_problem

    results, errors = [], []
    for path in paths:
        try:
            problem = load_problem(path)
            settings = Settings.for_problem(problem, solver, top=top, progress=progress)
            from formulations.backend import check_solver
            check_solver(settings.solver)
        except InputError as err:
            key = err.key if not (solver and err.key == "solver.name") else "--solver"
            errors.append((path, str(err.located(file=path, key=key))))
            continue
        try:
            results.append(solve_problem(problem, settings))
        except InputError as err:
            errors.append((path, str(err.located(file=path))))
        except Exception as exc:  # reported as a failed solve, never a traceback
            results.append(failed_result(problem, f"{type(exc).__name__}: {exc}", settings.solver))
    return results, errors


def exit_code(results, errors) -> int:
    if errors:
        return 2
    return max((r.exit_code for r in results), default=0)


def cmd_solve(args) -> int:
    paths = expand_paths(args.files)
    if not paths:
        print("optigrip: no problem files given (a directory held no .yaml/.yml/.json)", file=sys.stderr)
        return 2
    results, errors = solve_files(paths, args.solver, args.top)
    for _, message in errors:  # plain text: one message, one line, never re-wrapped
        print(f"optigrip: input error: {message}", file=sys.stderr)
    if args.json:
        out = [r.to_json() for r in results] + [
            {"file": src, "name": Path(src).stem, "status": "error", "error": msg} for src, msg in errors]
        print(json.dumps(out, indent=2))
    else:
        console = Console()
        for r in results:
            from reporting.text import print_detail
            print_detail(console, r)
    return exit_code(results, errors)


def cmd_demo(args) -> int:
    from reporting.text import summary_table

    paths = expand_paths([str(DEMO_DIR)])
    results, errors = solve_files(paths)
    Console().print(summary_table(results, errors, title=f"optigrip: the bundled problems in {DEMO_DIR.name}/"))
    return exit_code(results, errors)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="optigrip", description="Optimal finger placements on planar polygons.")
    sub = parser.add_subparsers(dest="command")
    p = sub.add_parser("solve", help="solve problem files (YAML) and cross-check the answers")
    p.add_argument("files", nargs="+", help="problem files, or directories of them")
    p.add_argument("--json", action="store_true", help="print one JSON array on stdout and nothing else there")
    p.add_argument("--solver", help="NLP plugin (overrides the files' solver.name), e.g. ipopt, sqpmethod")
    p.add_argument("--top", type=int, default=5, help="runners-up to rank in a search (default 5)")
    p.set_defaults(func=cmd_solve)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    if not argv:
        return cmd_demo(None)
    args = parser.parse_args(argv)
    if args.command is None:
        return cmd_demo(args)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
