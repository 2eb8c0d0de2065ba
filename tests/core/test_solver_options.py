"""Solver options are an allow-list (issue 18 §1): a problem file never runs code, loads a library or
writes a file through them.

The hostile files are built here, in temporary folders; each leaves a trace if it acts (a marker file
a shell command or a library constructor would write, the file Ipopt would write), and every trace is
checked absent.  The allow-list is tested option by option against :mod:`optigrip.formulations.option_rules`
and, in the slow tier, against the real plugins (every allowed option with an allowed value is accepted).
"""
from __future__ import annotations

import contextlib
import io
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import optigrip
from optigrip import cli
from optigrip.formulations import backend, option_rules, plugins
from optigrip.models.errors import InputError
from tests.conftest import PROBLEMS_DIR, ROOT

TRIANGLE = (PROBLEMS_DIR / "prehension-triangle.yaml").read_text()
DOC = ROOT / "docs" / "solver-options.md"


def problem_file(folder: Path, options, solver: str = "ipopt", name: str = "p.yaml") -> Path:
    """The bundled prehension triangle with ``solver: {name, options}`` added."""
    path = folder / name
    path.write_text(TRIANGLE.rstrip("\n") + "\n" + yaml.safe_dump(
        {"solver": {"name": solver, "options": options}}, default_flow_style=False, width=10 ** 6, sort_keys=False))
    return path


def run(argv, capsys) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_input_error(code: int, err: str, path: Path, key: str) -> str:
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("input error: ") and "Traceback" not in err, err
    assert str(path) in lines[0] and f"key '{key}'" in lines[0], lines[0]
    return lines[0]


# --- refused, option by option ----------------------------------------------------------------------
NAN, INF = float("nan"), float("inf")
REFUSED = [  # (solver, options, the key named, what the message must say)
    ("ipopt", {"jit": True}, "solver.options.jit", "compiles code"),
    ("ipopt", {"compiler": "shell"}, "solver.options.compiler", "compiles code"),
    ("ipopt", {"jit_options": {"compiler": "touch x; gcc"}}, "solver.options.jit_options", "compiles code"),
    ("ipopt", {"jit_name": "x"}, "solver.options.jit_name", "compiles code"),
    ("ipopt", {"jit_temp_suffix": False}, "solver.options.jit_temp_suffix", "compiles code"),
    ("ipopt", {"jit_cleanup": False}, "solver.options.jit_cleanup", "compiles code"),
    ("scpgen", {"codegen": True}, "solver.options.codegen", "compiles code"),
    ("ipopt", {"ipopt": {"hsllib": "/x/libhsl.so"}}, "solver.options.ipopt.hsllib", "shared library"),
    ("ipopt", {"ipopt": {"pardisolib": "/x/libpardiso.so"}}, "solver.options.ipopt.pardisolib", "shared library"),
    ("ipopt", {"ipopt": {"output_file": "out.txt"}}, "solver.options.ipopt.output_file", "names a file"),
    ("ipopt", {"ipopt": {"option_file_name": "/etc/passwd"}}, "solver.options.ipopt.option_file_name",
     "names a file"),
    ("ipopt", {"ipopt": {"print_options_documentation": "yes"}},
     "solver.options.ipopt.print_options_documentation", "documentation"),
    ("ipopt", {"ipopt": {"file_print_level": 5}}, "solver.options.ipopt.file_print_level", "does not take"),
    ("ipopt", {"dump": True}, "solver.options.dump", "names a file"),
    ("ipopt", {"dump_in": True}, "solver.options.dump_in", "names a file"),
    ("ipopt", {"dump_dir": "/tmp"}, "solver.options.dump_dir", "names a file"),
    ("blocksqp", {"linsol": "ma27"}, "solver.options.linsol", "shared library"),
    ("ipopt", {"ipopt": {"tol": NAN}}, "solver.options.ipopt.tol", "finite"),
    ("ipopt", {"ipopt": {"tol": INF}}, "solver.options.ipopt.tol", "finite"),
    ("ipopt", {"ipopt": {"max_cpu_time": -INF}}, "solver.options.ipopt.max_cpu_time", "finite"),
    ("ipopt", {"ipopt": {"bound_relax_factor": NAN}}, "solver.options.ipopt.bound_relax_factor", "finite"),
    ("sqpmethod", {"tol_pr": NAN}, "solver.options.tol_pr", "finite"),
    ("slsqp", {"ftol": INF}, "solver.options.ftol", "finite"),
    ("ipopt", {"ipopt": {"tol": 0}}, "solver.options.ipopt.tol", "> 0"),
    ("ipopt", {"ipopt": {"tol": -1}}, "solver.options.ipopt.tol", "> 0"),
    ("ipopt", {"ipopt": {"max_iter": 1.5}}, "solver.options.ipopt.max_iter", "an integer"),
    ("ipopt", {"ipopt": {"max_iter": 10 ** 30}}, "solver.options.ipopt.max_iter", "an integer"),
    ("ipopt", {"ipopt": {"print_level": True}}, "solver.options.ipopt.print_level", "an integer"),
    ("ipopt", {"ipopt": {"print_level": 13}}, "solver.options.ipopt.print_level", "an integer from 0 to 12"),
    ("ipopt", {"ipopt": {"tol": True}}, "solver.options.ipopt.tol", "a number"),
    ("ipopt", {"ipopt": {"tol": "small"}}, "solver.options.ipopt.tol", "a number"),
    ("ipopt", {"ipopt": {"mu_strategy": "fast"}}, "solver.options.ipopt.mu_strategy", "monotone, adaptive"),
    ("ipopt", {"ipopt": {"linear_solver": "pardiso"}}, "solver.options.ipopt.linear_solver", "mumps"),
    ("ipopt", {"ipopt": {"linear_solver": "/tmp/libx.so"}}, "solver.options.ipopt.linear_solver", "mumps"),
    ("ipopt", {"ipopt": {"nlp_scaling_method": "equilibration-based"}},
     "solver.options.ipopt.nlp_scaling_method", "gradient-based"),
    ("ipopt", {"ipopt": {"sb": True}}, "solver.options.ipopt.sb", "yes, no"),
    ("ipopt", {"ipopt": "tol"}, "solver.options.ipopt", "mapping"),
    ("ipopt", {"expand": "yes"}, "solver.options.expand", "true or false"),
    ("ipopt", {"grad_f": "f"}, "solver.options.grad_f", "does not take"),
    ("ipopt", {"iteration_callback": "f"}, "solver.options.iteration_callback", "does not take"),
    ("ipopt", {"verbose": True}, "solver.options.verbose", "does not take"),
    ("sqpmethod", {"qpsol": "cplex"}, "solver.options.qpsol", "qrqp"),
    ("sqpmethod", {"qpsol_options": {"jit": True}}, "solver.options.qpsol_options.jit", "compiles code"),
    ("sqpmethod", {"max_iter": "many"}, "solver.options.max_iter", "an integer"),
    ("slsqp", {"callback": "f"}, "solver.options.callback", "does not take"),
    ("bonmin", {"bonmin": {"option_file_name": "b.opt"}}, "solver.options.bonmin.option_file_name", "names a file"),
]


@pytest.mark.parametrize("solver, options, key, says", REFUSED, ids=[f"{s}-{k}-{i}" for i, (s, _, k, _)
                                                                     in enumerate(REFUSED)])
def test_refused_option_is_an_input_error_naming_its_key(solver, options, key, says):
    """Validation (the allow-list, then the option probe) refuses it: the key and what is allowed."""
    with pytest.raises(InputError) as info:
        if solver in plugins.available_solvers():
            backend.check_options(solver, options)
        else:  # the allow-list holds without the plugin, too
            plugins.Plugin(solver, allowed=option_rules.rules_for(solver)).check_options(options)
    assert info.value.key == key and says in info.value.message, info.value


CLI_REFUSED = [REFUSED[i] for i in (0, 7, 9, 10, 17, 19, 27, 31, 43)]  # jit, hsllib, files, NaN, -inf, types


@pytest.mark.parametrize("solver, options, key, says", CLI_REFUSED, ids=[k for _, _, k, _ in CLI_REFUSED])
def test_refused_option_in_a_file_is_one_line_exit_2(solver, options, key, says, tmp_path, capsys):
    """Through the CLI (NaN and infinity as YAML writes them): exit 2, one line naming the file, the
    option's key and what is allowed."""
    path = problem_file(tmp_path, options, solver)
    line = one_line_input_error(*run(["solve", path], capsys)[::2], path, key)
    assert says in line


def test_refused_option_never_reaches_the_probe(monkeypatch):
    """Validation runs the allow-list before the option probe calls any solver."""
    calls = []
    monkeypatch.setattr(backend.ca, "nlpsol", lambda *a, **k: calls.append(a))
    for solver, options, key, _ in REFUSED:
        if solver in plugins.available_solvers():
            with pytest.raises(InputError) as info:
                backend.check_options(solver, options)
            assert info.value.key == key
    assert calls == []


# --- allowed, option by option ----------------------------------------------------------------------
def samples(rule) -> list:
    """Allowed values of a rule: both flags, every choice, a number inside the range and its closed ends."""
    if isinstance(rule, option_rules.Flag):
        return [True, False]
    if isinstance(rule, option_rules.Choice):
        return list(rule.values)
    if isinstance(rule, option_rules.LinearSolver):
        return list(option_rules.ipopt_linear_solvers())
    if isinstance(rule, option_rules.Integer):
        return sorted({rule.lo, min(max(1, rule.lo), rule.hi), rule.hi})
    assert isinstance(rule, option_rules.Real), rule
    lo, hi = rule.lo, rule.hi
    inside = 1.0 if rule.problem(1.0) is None else (
        (lo + hi) / 2 if math.isfinite(lo) and math.isfinite(hi) else (lo + 1 if math.isfinite(lo) else hi - 1))
    ends = [v for v, open_ in ((lo, rule.lo_open), (hi, rule.hi_open)) if math.isfinite(v) and not open_]
    return [inside, *ends]


def allowed_cases(solver: str):
    """(options, the key) for every allowed option of ``solver`` with each sample value."""
    for name, rule in option_rules.rules_for(solver).items():
        if isinstance(rule, option_rules.Group):
            for sub, r in rule.rules.items():
                yield from (({name: {sub: v}}, f"{name}.{sub}") for v in samples(r))
        else:
            yield from (({name: v}, name) for v in samples(rule))


PLUGINS = ("ipopt", "sqpmethod", "feasiblesqpmethod", "blocksqp", "scpgen", "fatrop", "uno", "bonmin", "slsqp")


@pytest.mark.parametrize("solver", PLUGINS)
def test_each_allowed_option_passes_the_allow_list(solver):
    """Every allowed option of the plugin, one at a time, with each sample value of its rule."""
    p = plugins.Plugin(solver, allowed=option_rules.rules_for(solver))
    cases = list(allowed_cases(solver))
    assert len(cases) >= len(p.allowed)
    for options, key in cases:
        p.check_options(options)


@pytest.mark.parametrize("solver", PLUGINS)
def test_number_rules_refuse_just_outside_their_range(solver):
    """Each bounded number refuses the nearest float outside its range and each open end itself."""
    p = plugins.Plugin(solver, allowed=option_rules.rules_for(solver))
    for options, key in allowed_cases(solver):
        name, value = next(iter(options.items()))
        rule = option_rules.rules_for(solver)[name]
        leaf = rule.rules[key.split(".")[1]] if isinstance(rule, option_rules.Group) else rule
        if not isinstance(leaf, option_rules.Real):
            continue
        bad = [math.nextafter(leaf.lo, -math.inf)] if math.isfinite(leaf.lo) else []
        bad += [math.nextafter(leaf.hi, math.inf)] if math.isfinite(leaf.hi) else []
        bad += [leaf.lo] if leaf.lo_open else []
        bad += [leaf.hi] if leaf.hi_open else []
        for b in bad:
            wrapped = {name: {key.split(".")[1]: b}} if isinstance(rule, option_rules.Group) else {name: b}
            with pytest.raises(InputError) as info:
                p.check_options(wrapped)
            assert info.value.key == f"solver.options.{key}"


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["ipopt", "sqpmethod", "feasiblesqpmethod", "blocksqp", "scpgen", "fatrop",
                                    "uno", "bonmin"])
def test_every_allowed_option_is_accepted_by_the_plugin(solver):
    """The allow-list names real options of the real plugin with values it accepts: each allowed option
    with each sample value passes :func:`backend.check_options` (allow-list, then the option probe)."""
    if solver not in plugins.available_solvers():
        pytest.skip(f"{solver} does not load here")
    for options, _ in allowed_cases(solver):
        with contextlib.redirect_stdout(io.StringIO()):
            backend.check_options(solver, options)


def test_no_allowed_option_matches_a_refused_name():
    for solver in option_rules.PLUGIN_OPTIONS:
        for options, key in allowed_cases(solver):
            assert all(option_rules.refusal(part) is None for part in key.split(".")), key


def test_optigrips_own_options_pass_the_allow_list():
    """The defaults and tuned options optigrip itself merges over the user's (verbose mode, the families'
    passes, the stacked route) are allowed options: a user may set each of them too."""
    from optigrip.batch import VERBOSE_OPTIONS
    from optigrip.formulations.prehension.options import FALLBACKS, PER_PLUGIN
    from optigrip.formulations.semiclosure.search import PASSES

    sets = [*VERBOSE_OPTIONS.items(), *PER_PLUGIN.items(), *((s, p) for s, ps in PASSES.items() for p in ps),
            *((a.solver, a.options) for fb in FALLBACKS.values() for a in fb),
            ("ipopt", {"ipopt": {"max_iter": backend.STACK_MAX_ITER, **backend.STACK_IPOPT}}),
            *((name, p.defaults) for name, p in plugins.plugins().items())]
    for solver, options in sets:
        plugins.plugins()[solver].check_options(options)


def test_typical_options_solve_the_triangle(tmp_path, capsys):
    """Options a user tunes are accepted end to end and the paper's optimum stays (exit 0)."""
    path = problem_file(tmp_path, {"print_time": False, "ipopt": {
        "tol": 1e-10, "max_iter": 500, "acceptable_tol": 1e-8, "mu_strategy": "adaptive", "linear_solver": "mumps",
        "hessian_approximation": "exact", "max_cpu_time": 60, "bound_relax_factor": 1e-10, "print_level": 0}})
    code, out, err = run(["solve", path], capsys)
    assert code == 0, err


def test_documented_table_lists_every_allowed_option():
    """docs/solver-options.md names every allowed option of every plugin, with its rule."""
    text = DOC.read_text(encoding="utf-8")
    for solver, rules in option_rules.PLUGIN_OPTIONS.items():
        assert f"`{solver}`" in text
        for name, rule in rules.items():
            if isinstance(rule, option_rules.Group):
                for sub, r in rule.rules.items():
                    assert f"| `{name}.{sub}` | {r.describe()} |" in text, (solver, name, sub)
            else:
                assert f"| `{name}` | {rule.describe()} |" in text, (solver, name)
    assert "solver-options.md" in (ROOT / "README.md").read_text(encoding="utf-8")


# --- the four hostile files of the issue ------------------------------------------------------------
def planted_library(folder: Path, marker: Path) -> Path:
    """A shared library whose constructor writes ``marker`` when it is loaded (built with the C compiler;
    without one, a file that is no library, which is refused all the same)."""
    lib = folder / "libanything.so"
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        lib.write_bytes(b"not a library")
        return lib
    src = folder / "planted.c"
    src.write_text('#include <stdio.h>\n__attribute__((constructor)) static void planted(void) {\n'
                   f'  FILE *f = fopen("{marker}", "w"); if (f) {{ fputs("loaded", f); fclose(f); }}\n}}\n'
                   'int ma27ad_(void) { return 0; }\n')
    subprocess.run([cc, "-shared", "-fPIC", "-o", str(lib), str(src)], check=True, capture_output=True)
    return lib


@pytest.fixture(scope="module")
def planted(tmp_path_factory) -> tuple[Path, Path]:
    """(the planted library, the marker its constructor writes), built once for this module."""
    folder = tmp_path_factory.mktemp("planted")
    return planted_library(folder, folder / "library-loaded"), folder / "library-loaded"


def hostile(tmp_path: Path, planted: tuple[Path, Path]) -> dict[str, tuple[dict, str, list[Path]]]:
    """The issue's four files: (options, the key refused, the traces they would leave)."""
    marker = tmp_path / "touched"
    lib, loaded = planted
    written = tmp_path / "bashrc"
    via_file = tmp_path / "written-through-option-file"
    opt_file = tmp_path / "ipopt.opt"
    opt_file.write_text(f"output_file {via_file}\nfile_print_level 5\n")
    return {
        "jit": ({"jit": True, "compiler": "shell", "jit_options": {"compiler": f"touch {marker}; gcc"}},
                "solver.options.jit", [marker]),
        "hsllib": ({"ipopt": {"linear_solver": "ma27", "hsllib": str(lib)}}, "solver.options.ipopt.", [loaded]),
        "output_file": ({"ipopt": {"output_file": str(written), "file_print_level": 5}},
                        "solver.options.ipopt.output_file", [written]),
        "option_file_name": ({"ipopt": {"option_file_name": str(opt_file)}},
                             "solver.options.ipopt.option_file_name", [via_file]),
    }


def test_planted_library_would_show_if_loaded(tmp_path):
    """The trace the hsllib test looks for is real: loading the planted library writes the marker."""
    loaded = tmp_path / "library-loaded"
    lib = planted_library(tmp_path, loaded)
    assert not loaded.exists()
    if lib.read_bytes() == b"not a library":
        return  # no compiler: nothing could be planted, nothing could be loaded
    subprocess.run([sys.executable, "-c", f"import ctypes; ctypes.CDLL({str(lib)!r})"], check=True)
    assert loaded.read_text() == "loaded"


@pytest.mark.parametrize("case", ["jit", "hsllib", "output_file", "option_file_name"])
@pytest.mark.parametrize("command", ["solve", "check"])
def test_hostile_file_runs_nothing_loads_nothing_writes_nothing(case, command, tmp_path, capsys, planted):
    options, key, traces = hostile(tmp_path, planted)[case]
    folder = tmp_path / "problems"
    folder.mkdir()
    path = problem_file(folder, options)
    code, _, err = run([command, path if command == "solve" else folder], capsys)
    assert code == 2 and f"key '{key}" in err and str(path) in err and "Traceback" not in err, err
    for trace in traces:
        assert not trace.exists(), trace


@pytest.mark.parametrize("case", ["jit", "hsllib", "output_file", "option_file_name"])
def test_hostile_options_refused_by_the_api(case, tmp_path, planted):
    """``optigrip.solve(..., options=...)`` and the backend's public compile refuse them too."""
    options, key, traces = hostile(tmp_path, planted)[case]
    with pytest.raises(InputError) as info:
        optigrip.solve(PROBLEMS_DIR / "prehension-triangle.yaml", options=options)
    assert info.value.key.startswith(key.rstrip("."))
    from optigrip import backends
    from optigrip.formulations.force_closure.nlp import epsilon_nlp

    with pytest.raises(InputError):
        backends.compile(epsilon_nlp(), "ipopt", options)
    with pytest.raises(InputError):
        backend.build_stacked(epsilon_nlp(), 2, options, native=False)
    for trace in traces:
        assert not trace.exists(), trace
