"""optigrip command line (``optigrip`` and ``python solve.py`` run this).

``optigrip``                      solve the bundled demo problems and print a summary
``optigrip solve FILE…``          solve (files or directories; --json, --plot, --workers)
``optigrip compare FILE…``        solver comparison report (--solvers, --repeat, --out, --allow-failures)
``optigrip check DIR…``           regression run over YAML files with ``expect`` blocks
``optigrip compile FILE``         show the compiled NLP (--emit casadi|c --out DIR)
``optigrip demos DIR``            copy the bundled demo problems (and their outline files) into DIR

Exit codes: see :data:`optigrip.parser.EXIT_CODES`.  Output conventions: results on stdout (``--json``: one JSON
array and nothing else), input errors and logs on stderr, one line per input error; tables at the terminal's
width, at their full width when piped or redirected, or at ``--width N``.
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

#: What a directory stands for: its problem files, YAML or JSON (JSON is read by the same bounded YAML
#: loader).  A results file written there (``solve dir --json > dir/out.json``) is a JSON array, which the
#: next run reports as an input error naming it, never as a problem.
PROBLEM_SUFFIXES = (".yaml", ".yml", ".json")

#: The files of the bundled demos that ``optigrip demos DIR`` copies: problems and the outlines they read.
DEMO_SUFFIXES = (".yaml", ".yml", ".json", ".dxf", ".svg", ".wkt", ".geojson")


def expand_paths(paths: Sequence[str]) -> list[str]:
    """Files as given; a directory stands for the ``*.yaml`` / ``*.yml`` / ``*.json`` files in it (sorted)."""
    out = []
    for p in paths:
        path = Path(p)
        if path.is_dir():
            out.extend(str(f) for f in sorted(path.iterdir())
                       if f.suffix.lower() in PROBLEM_SUFFIXES and f.is_file())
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


def exit_code(outcomes, run=None) -> int:
    """2 on any input error, else 1 if any problem is not solved-and-verified (``Result.ok``), else 0.

    A resumed batch (``run``) counts the rows it kept from before too.
    """
    if any(o.error is not None for o in outcomes) or (run is not None and run.earlier_errors):
        return 2
    bad = any(o.result is None or not o.result.ok for o in outcomes)
    return 1 if bad or (run is not None and run.earlier_failures) else 0


class _Console(Console):
    """rich's Console, but a closed stdout raises BrokenPipeError for :func:`main` (rich exits 1 itself)."""

    def on_broken_pipe(self) -> None:
        raise BrokenPipeError


#: The page of piped or redirected output: wide enough that no table has to wrap (lines are as long as
#: their content; nothing is padded to this width).
UNWRAPPED = 10_000


def console(stderr: bool = False, width: int | None = None) -> Console:
    """A rich console: ``width`` columns when given (``--width``), else a terminal's own width, else (piped
    or redirected) :data:`UNWRAPPED`, so tables keep each row on one line."""
    if width is not None:
        return _Console(stderr=stderr, width=width)
    c = _Console(stderr=stderr)
    return c if c.is_terminal else _Console(stderr=stderr, width=UNWRAPPED)


def _err(message: str, label: str = "input error") -> None:
    """One input error on stderr, on one line (control characters escaped; paths and keys stay whole)."""
    from optigrip.reporting.text import safe

    Console(stderr=True, soft_wrap=True).print(f"[red]{label}[/red]: {safe(message, 2000)}", highlight=False)


def _files(args) -> list[str] | None:
    paths = expand_paths(args.files)
    if not paths:
        _err("no problem files given (a directory stands for its *.yaml, *.yml and *.json files)")
    return paths or None


def _progress(args) -> bool | None:
    """None: a bar only on a terminal; False with --no-progress or -q."""
    off = any(getattr(args, k, False) for k in ("no_progress", "quiet", "verbose"))  # -v: logs, not a bar
    return False if off else None


def _output(args, data, render, outcomes=(), tables_with_json: bool = False) -> None:
    """The output of ``solve``, ``check`` and ``compare``: each input error (and each problem that failed
    before it was read) on stderr, one line; then ``--json``: ``data`` as one JSON document on stdout
    (``tables_with_json``: the tables drawn on stderr beside it); else ``render(console)`` on stdout."""
    for o in outcomes:
        if o.error is not None:
            _err(o.error)
        elif o.failure is not None:
            _err(f"{o.path}: {o.failure}", label="failed")
    width = getattr(args, "width", None)
    if args.json:
        if tables_with_json:
            render(console(stderr=True, width=width))
        write_json(data)
    else:
        render(console(width=width))


def _errors(outcomes) -> list[tuple[str, str]]:
    return [(o.path, o.error) for o in outcomes if o.error is not None]


def write_plots(pattern: str, outcomes) -> list[Path]:
    """One figure per result (drawn from its outcome's problem): ``pattern`` itself for one result,
    ``stem-NAME.suffix`` for several."""
    from optigrip.reporting import plot

    drawn = [o for o in outcomes if o.result is not None and o.problem is not None]
    written, seen = [], set()
    for o in drawn:
        path = plot.path_for(pattern, o.result.name, many=len(drawn) > 1)
        if path in seen:  # two files with one name: keep both figures
            path = path.with_name(f"{path.stem}-{len(seen)}{path.suffix}")
        seen.add(path)
        written.append(plot.save(o.problem, o.result, path))
    return written


def _jobs(args, paths: Sequence[str]):
    from optigrip.batch import STDIN, Job

    common = {"solver": args.solver, "top": getattr(args, "top", 5), "exhaustive": args.exhaustive,
              "verbose": args.verbose, "progress": _progress(args),
              "allow_outside": getattr(args, "allow_outside", False)}
    if paths == ["-"]:
        return [Job(STDIN, text=sys.stdin.read(), **common)]
    return [Job(p, **common) for p in paths]


def _outcomes(args, paths):
    """``(outcomes, batch run or None)`` of ``solve``/``check``, or None after an input error (printed).

    ``-`` reads one problem from stdin; --executor/--out/--resume/--timeout go through
    :func:`optigrip.executors.run_batch`; otherwise :func:`optigrip.batch.solve_many`.
    """
    if "-" in paths and paths != ["-"]:
        _err("'-' (a problem on stdin) must be the only file given")
        return None
    batch = getattr(args, "executor", "local") != "local" or any(
        getattr(args, k, None) for k in ("out", "resume", "retry_failed", "scheduler"))
    if batch and paths == ["-"]:
        _err("'-' (a problem on stdin) is solved here and printed: drop --executor, --scheduler, --out and --resume")
        return None
    timeout = getattr(args, "timeout", None)
    try:
        if not batch:
            from optigrip.batch import solve_many

            if timeout is not None and not timeout > 0:
                raise InputError(f"must be a number of seconds > 0 (got {timeout:g})", key="--timeout")
            return solve_many(_jobs(args, paths), workers=args.workers, timeout=timeout,
                              progress=_progress(args)), None
        from optigrip.executors import run_batch

        run = run_batch(paths, executor=args.executor, workers=args.workers, scheduler=args.scheduler,
                        out=args.out, resume=args.resume, retry_failed=args.retry_failed, timeout=timeout,
                        solver=args.solver, top=args.top, exhaustive=args.exhaustive,
                        allow_outside=getattr(args, "allow_outside", False))
    except InputError as err:
        _err(str(err))
        return None
    if run.skipped:
        print(f"optigrip: skipped {len(run.skipped)} file(s) already in {args.out}", file=sys.stderr)
    return list(run.outcomes), run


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
    got = _outcomes(args, paths)
    if got is None:
        return 2
    outcomes, run = got
    results = [o.result for o in outcomes if o.result is not None]

    def render(out) -> None:
        from optigrip.reporting.text import print_detail, summary_table

        if not args.quiet:
            for r in results:
                print_detail(out, r, verbose=args.verbose)
        if len(outcomes) > 1 or args.quiet:
            out.print(summary_table(results, _errors(outcomes)))

    _output(args, [o.to_json() for o in outcomes], render, outcomes)
    if args.plot and results:
        written = write_plots(args.plot, outcomes)
        if not args.quiet:
            Console(stderr=True).print("plots: " + ", ".join(str(p) for p in written), highlight=False)
    return exit_code(outcomes, run)


def cmd_check(args) -> int:
    paths = _files(args)
    if paths is None:
        return 2
    got = _outcomes(args, paths)
    if got is None:
        return 2
    outcomes, _ = got
    results = [o.result for o in outcomes if o.result is not None]

    def render(out) -> None:
        from optigrip.reporting.text import check_table

        errors = _errors(outcomes)
        if not args.quiet:
            out.print(check_table(results, errors, title=f"optigrip check: {len(paths)} file(s)"))
        passed, missing = sum(r.ok for r in results), sum(r.expect is None for r in results)
        out.print(f"{passed} passed, {len(results) - passed} failed, {len(errors)} input error(s)"
                  + (f"; {missing} without an expect block" if missing else ""))

    _output(args, [o.to_json() for o in outcomes], render, outcomes)
    return exit_code(outcomes)


def _compare_solvers(args) -> list[str]:
    """The solvers of ``compare``, checked once: a plugin that does not load here is an "unavailable" row
    of the report; a name that is no plugin at all (a typo) is an input error."""
    from optigrip.formulations.backend import available_solvers
    from optigrip.formulations.plugins import plugins as known_plugins

    here = available_solvers()
    solvers = [s.strip() for s in args.solvers.split(",") if s.strip()] if args.solvers else list(here)
    unknown = [s for s in solvers if s not in here and s not in known_plugins()]
    if unknown or not solvers:
        what = f"unknown solver(s) {', '.join(map(repr, unknown))}" if unknown else "no solver given"
        raise InputError(f"{what}; available here: {', '.join(here)}", key="--solvers")
    return solvers


def cmd_compare(args) -> int:
    paths = _files(args)
    if paths is None:
        return 2
    from optigrip.batch import Job, load_job
    from optigrip.compare import compare
    from optigrip.outputs import check_out_folder
    from optigrip.reporting.report import flat_rows, rich_tables, write_reports

    problems, bad = [], []
    for p in paths:  # input errors stop before any solve; each file is parsed once, here
        try:
            problems.append(load_job(Job(p, allow_outside=getattr(args, "allow_outside", False))))
        except InputError as err:
            bad.append(str(err.located(file=p)))
    try:
        if args.out:
            check_out_folder(Path(args.out))
        solvers = _compare_solvers(args)
    except InputError as err:
        bad.append(str(err))
    for message in bad:
        _err(message)
    if bad:
        return 2
    reports = compare(problems, solvers, repeat=args.repeat, timeout=args.timeout or None,
                      only_applicable=not args.solvers)
    failures = [(rep.name, row) for rep in reports for row in rep.failures]

    def render(out) -> None:
        from optigrip.reporting.text import compare_notes

        if not args.quiet:
            for table in rich_tables(reports):
                out.print(table)
        for line in compare_notes(reports, failures, args.allow_failures):
            out.print(line, highlight=False)

    _output(args, flat_rows(reports), render, tables_with_json=True)
    if args.out:
        written = write_reports(reports, args.out, args.repeat)
        Console(stderr=True).print("report: " + ", ".join(str(p) for p in written.values()), highlight=False)
    return 1 if failures and not args.allow_failures else 0


def cmd_compile(args) -> int:
    from optigrip.batch import Job, load_job
    from optigrip.reporting.compile_view import emit, print_structure

    try:
        problem = load_job(Job(args.file, allow_outside=getattr(args, "allow_outside", False)))
    except InputError as err:
        _err(str(err.located(file=args.file)))
        return 2
    if args.emit and not args.out:
        _err("--emit needs --out DIR")
        return 2
    if args.out:
        from optigrip.outputs import check_out_folder
        try:
            check_out_folder(Path(args.out))
        except InputError as err:
            _err(str(err))
            return 2
    from optigrip.backends import nlps as compiled

    nlps = compiled(problem)  # the robust objective's own NLP for objective: robust
    out = console(width=getattr(args, "width", None))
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
    from optigrip.batch import Job, solve_many
    from optigrip.reporting.text import summary_table

    jobs = [Job(p, verbose=args.verbose, progress=_progress(args)) for p in expand_paths([str(demo_dir())])]
    outcomes = solve_many(jobs, progress=_progress(args))
    results = [o.result for o in outcomes if o.result is not None]
    console(width=getattr(args, "width", None)).print(
        summary_table(results, _errors(outcomes), title="optigrip: the bundled demo problems"))
    return exit_code(outcomes)


def demo_files() -> list[Path]:
    """The bundled demo problems and the outline files they read (sorted by name)."""
    return sorted(f for f in demo_dir().iterdir() if f.is_file() and f.suffix.lower() in DEMO_SUFFIXES)


def cmd_demos(args) -> int:
    """Copy the bundled demos into ``args.dir`` (created if missing); existing files only with --force."""
    import shutil

    target = Path(args.dir)
    if target.exists() and not target.is_dir():
        _err(f"{target} is a file; give a directory to copy the demos into", label="demos")
        return 2
    files = demo_files()
    clash = [f.name for f in files if (target / f.name).exists()]
    if clash and not args.force:
        shown = ", ".join(clash[:3]) + (f" and {len(clash) - 3} more" if len(clash) > 3 else "")
        _err(f"{target} already has {shown}; nothing copied (use --force to overwrite)", label="demos")
        return 2
    target.mkdir(parents=True, exist_ok=True)
    for f in files:
        shutil.copyfile(f, target / f.name)
    if not args.quiet:
        print(f"copied {len(files)} demo files to {target}; solve them with: optigrip solve {target}")
    return 0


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
                    "schema": cmd_schema, "demos": cmd_demos}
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
