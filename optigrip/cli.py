"""optigrip command line (``optigrip`` and ``python solve.py`` run this).

``optigrip``                      solve the bundled demo problems and print a summary
``optigrip solve FILE…``          solve (files or directories; --json, --plot, --workers)
``optigrip compare FILE…``        solver comparison report (--solvers, --repeat, --out)
``optigrip check DIR…``           regression run over YAML files with ``expect`` blocks
``optigrip compile FILE``         show the compiled NLP (--emit casadi|c --out DIR)

Exit codes: see :data:`optigrip.parser.EXIT_CODES`.  Output conventions: results on stdout (``--json``: one JSON
array and nothing else), input errors and logs on stderr, one line per input error.
"""
from __future__ import annotations

import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from rich.console import Console

from optigrip.models.errors import InputError
from optigrip.parser import build_parser


def demo_dir() -> Path:
    """The bundled demo problems: package data, wherever optigrip is installed."""
    from importlib.util import find_spec

    return Path(find_spec("optigrip.problems").submodule_search_locations[0])

#: What a directory stands for: its YAML files.  Not ``.json``: ``solve dir --json > dir/out.json`` must
#: not feed its own output to the next run (a JSON problem file given by name is still read).
YAML_SUFFIXES = (".yaml", ".yml")




def expand_paths(paths: Sequence[str]) -> list[str]:
    """Files as given; a directory stands for the ``*.yaml`` / ``*.yml`` files in it (sorted)."""
    out = []
    for p in paths:
        path = Path(p)
        if path.is_dir():
            out.extend(str(f) for f in sorted(path.iterdir()) if f.suffix.lower() in YAML_SUFFIXES and f.is_file())
        else:
            out.append(p)
    return out


def _plain(value):
    """JSON-ready copy: ``-0.0`` becomes ``0.0`` and a stray non-finite float ``null`` (strict JSON)."""
    if isinstance(value, float):
        return (value + 0.0) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def write_json(data) -> None:
    """``data`` as one strict JSON document on stdout."""
    sys.stdout.write(json.dumps(_plain(data), indent=2, allow_nan=False) + "\n")


def error_entry(path: str, message: str) -> dict:
    """The JSON object of a file that stopped at an input error."""
    return {"file": path, "name": Path(path).stem, "status": "error", "error": message}


def solve_files(paths: Sequence[str], solver: str | None = None, top: int = 5, progress: bool | None = None,
                workers: int = 1, exhaustive: bool = False, verbose: bool = False):
    """Load, solve and cross-check each file; returns (results, input errors as (file, message))."""
    from optigrip.batch import solve_many

    return _split(solve_many(paths, solver, top, workers=workers, progress=progress, exhaustive=exhaustive,
                             verbose=verbose))


def _split(outcomes):
    """(results, input errors as (file, message)) from batch outcomes, in file order."""
    return ([o.result for o in outcomes if o.result is not None],
            [(o.path, o.error) for o in outcomes if o.error is not None])


def exit_code(results, errors) -> int:
    """2 on any input error, else 1 if any result is not solved-and-verified (``Result.ok``), else 0."""
    if errors:
        return 2
    return 0 if all(r.ok for r in results) else 1


class _Console(Console):
    """rich's Console, but a closed stdout raises BrokenPipeError for :func:`main` (rich exits 1 itself)."""

    def on_broken_pipe(self) -> None:
        raise BrokenPipeError


def console(stderr: bool = False, width: int = 80) -> Console:
    """A rich console: a terminal's own width, else ``width`` columns (optigrip's tables fit 80)."""
    c = _Console(stderr=stderr)
    return c if c.is_terminal else _Console(stderr=stderr, width=width)


def _err(message: str) -> None:
    """One input error on stderr, on one line (control characters escaped; paths and keys stay whole)."""
    from optigrip.reporting.text import safe

    Console(stderr=True, soft_wrap=True).print(f"[red]input error[/red]: {safe(message, 2000)}", highlight=False)


def _files(args) -> list[str] | None:
    paths = expand_paths(args.files)
    if not paths:
        _err("no problem files given (a directory stands for its *.yaml and *.yml files)")
    return paths or None


def _progress(args) -> bool | None:
    """None: a bar only on a terminal; False with --no-progress or -q."""
    off = any(getattr(args, k, False) for k in ("no_progress", "quiet", "verbose"))  # -v: logs, not a bar
    return False if off else None


def write_plots(pattern: str, results, allow_outside: bool = False) -> list[Path]:
    """One figure per result: ``pattern`` itself for one result, ``stem-NAME.suffix`` for several."""
    from optigrip.models.spec import load_problem
    from optigrip.reporting import plot

    written, seen = [], set()
    for r in results:
        path = plot.path_for(pattern, r.name, many=len(results) > 1)
        if path in seen:  # two files with one name: keep both figures
            path = path.with_name(f"{path.stem}-{len(seen)}{path.suffix}")
        seen.add(path)
        written.append(plot.save(load_problem(r.source, allow_outside=allow_outside), r, path))
    return written


def cmd_solve(args) -> int:
    paths = _files(args)
    if paths is None:
        return 2
    if args.plot:
        from optigrip.reporting.plot import plot_format
        try:
            plot_format(args.plot)
        except InputError as err:
            _err(str(err))
            return 2
    outcomes = _solve_outcomes(args, paths)  # stdin, executors, --out/--resume/--timeout
    if outcomes is None:
        return 2
    results, errors = _split(outcomes)
    for _, message in errors:
        _err(message)
    if args.json:
        write_json([o.result.to_json() if o.result is not None else error_entry(o.path, o.error)
                    for o in outcomes])
    else:
        from optigrip.reporting.text import print_detail, summary_table
        out = console()
        if not args.quiet:
            for r in results:
                print_detail(out, r)
        if len(outcomes) > 1 or args.quiet:
            out.print(summary_table(results, errors))
    if args.plot and results and paths == ["-"]:
        _plot_stdin(args.plot, results[0])
    elif args.plot and results:
        written = write_plots(args.plot, results, args.allow_outside)
        if not args.quiet:
            Console(stderr=True).print("plots: " + ", ".join(str(p) for p in written), highlight=False)
    return exit_code(results, errors)


# --- solve: stdin, executors, JSON-lines output (issue 11) ------------------------------------------
_STDIN_PROBLEM = {}


def _solve_outcomes(args, paths):
    """Outcomes of ``solve``: ``-`` reads one problem from stdin; --executor/--out/--resume/--timeout go
    through :mod:`optigrip.executors`; otherwise the plain batch.  None after an input error."""
    if "-" in paths:
        if paths != ["-"]:
            _err("'-' (a problem on stdin) must be the only file given")
            return None
        from optigrip.executors import solve_text

        outcome, problem = solve_text(sys.stdin.read(), args.solver, args.top, args.exhaustive)
        _STDIN_PROBLEM["problem"] = problem
        return [outcome]
    if args.executor == "local" and not (args.out or args.resume or args.timeout or args.scheduler):
        from optigrip.batch import solve_many

        return solve_many(paths, args.solver, args.top, workers=args.workers, exhaustive=args.exhaustive,
                          progress=_progress(args), verbose=args.verbose)
    from optigrip.executors import run_batch

    try:
        run = run_batch(paths, executor=args.executor, workers=args.workers, scheduler=args.scheduler,
                        out=args.out, resume=args.resume, timeout=args.timeout, solver=args.solver,
                        top=args.top, exhaustive=args.exhaustive)
    except InputError as err:
        _err(str(err))
        return None
    if run.skipped:
        print(f"optigrip: skipped {len(run.skipped)} file(s) already in {args.out}", file=sys.stderr)
    return list(run.outcomes)


def _plot_stdin(pattern: str, result) -> None:
    from optigrip.reporting import plot

    path = plot.save(_STDIN_PROBLEM["problem"], result, plot.path_for(pattern, result.name, many=False))
    Console(stderr=True).print(f"plots: {path}", highlight=False)


# --- end of issue 11 --------------------------------------------------------------------------------


def cmd_check(args) -> int:
    paths = _files(args)
    if paths is None:
        return 2
    from optigrip.batch import solve_many
    from optigrip.reporting.text import check_table

    outcomes = solve_many(paths, args.solver, workers=args.workers, exhaustive=args.exhaustive,
                          progress=_progress(args), verbose=args.verbose)
    results, errors = _split(outcomes)
    for _, message in errors:
        _err(message)
    missing = sum(r.expect is None for r in results)
    code = exit_code(results, errors)
    if args.json:
        write_json([o.result.to_json() if o.result is not None else error_entry(o.path, o.error)
                    for o in outcomes])
    else:
        out = console()
        if not args.quiet:
            out.print(check_table(results, errors, title=f"optigrip check: {len(paths)} file(s)"))
        passed = sum(r.ok for r in results)
        out.print(f"{passed} passed, {len(results) - passed} failed, {len(errors)} input error(s)"
                      + (f"; {missing} without an expect block" if missing else ""))
    return code


def cmd_compare(args) -> int:
    paths = _files(args)
    if paths is None:
        return 2
    from optigrip.compare import compare
    from optigrip.formulations.backend import available_solvers
    from optigrip.formulations.plugins import plugins as known_plugins
    from optigrip.models.spec import load_problem
    from optigrip.reporting.report import rich_tables, write_reports

    bad = []
    for p in paths:  # input errors stop before any solve
        try:
            load_problem(p, allow_outside=args.allow_outside)
        except InputError as err:
            bad.append(str(err.located(file=p)))
    for message in bad:
        _err(message)
    if bad:
        return 2
    solvers = [s.strip() for s in args.solvers.split(",") if s.strip()] if args.solvers else list(available_solvers())
    # a real plugin that does not load here is an "unavailable" row of the report; a name that is no
    # plugin at all (a typo) is an input error
    unknown = [s for s in solvers if s not in available_solvers() and s not in known_plugins()]
    if unknown or not solvers:
        what = f"unknown solver(s) {', '.join(map(repr, unknown))}" if unknown else "no solver given"
        _err(f"--solvers: {what}; available here: {', '.join(available_solvers())}")
        return 2
    reports = compare(paths, solvers, repeat=args.repeat, timeout=args.timeout or None)
    if not args.quiet:
        out = console(stderr=args.json)
        for table in rich_tables(reports):
            out.print(table)
    if args.json:
        from optigrip.reporting.report import flat_rows
        write_json(flat_rows(reports))
    if args.out:
        written = write_reports(reports, args.out, args.repeat)
        Console(stderr=True).print("report: " + ", ".join(str(p) for p in written.values()), highlight=False)
    return 0


def cmd_compile(args) -> int:
    from optigrip.models.spec import load_problem
    from optigrip.pipeline import family_module
    from optigrip.reporting.compile_view import emit, print_structure

    try:
        problem = load_problem(args.file, allow_outside=args.allow_outside)
    except InputError as err:
        _err(str(err.located(file=args.file)))
        return 2
    if args.emit and not args.out:
        _err("--emit needs --out DIR")
        return 2
    nlps = family_module(problem.kind).nlps(problem)
    out = console()
    out.print(f"[bold]{problem.name}[/bold] ({problem.kind}): {len(nlps)} compiled structure(s)")
    for i, (nlp, inst) in enumerate(nlps):
        print_structure(out, nlp, inst, i)
    if args.emit:
        from optigrip.reporting.quiet import solver_output
        with solver_output():
            written = emit(nlps, args.emit, args.out, args.solver)
        out.print("wrote: " + ", ".join(str(p) for p in written), highlight=False)
    return 0


def cmd_schema(args) -> int:
    """Print the JSON Schema of a problem file (``--result``: of the JSON result format)."""
    if args.result:
        from optigrip.models.result_schema import result_schema
        schema = result_schema()
    else:
        from optigrip.models.spec import spec_schema
        schema = spec_schema()
    sys.stdout.write(json.dumps(schema, indent=2) + "\n")
    return 0


def cmd_demo(args) -> int:
    from optigrip.reporting.text import summary_table

    paths = expand_paths([str(demo_dir())])
    results, errors = solve_files(paths, progress=_progress(args), verbose=getattr(args, "verbose", False))
    console().print(summary_table(results, errors, title="optigrip: the bundled demo problems"))
    return exit_code(results, errors)


def _stdout_gone() -> int:
    """The reader of stdout went away (``| head -1``): drop what is left, quietly."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # the interpreter's final flush must not fail again
        os.close(devnull)
    except (OSError, ValueError):
        pass
    return 141  # 128 + SIGPIPE, what a shell reports for a writer killed by a closed pipe


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default: ``sys.argv[1:]``); returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
        commands = {"solve": cmd_solve, "compare": cmd_compare, "check": cmd_check, "compile": cmd_compile,
                    "schema": cmd_schema}
        code = cmd_demo(args) if args.command is None else commands[args.command](args)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit (which would print)
        return code
    except BrokenPipeError:
        return _stdout_gone()
    except KeyboardInterrupt:
        print("optigrip: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
