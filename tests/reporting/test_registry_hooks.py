"""Plot hooks through the registry: each family draws its own kind-specific parts, from a module that
imports neither matplotlib at import time nor anything of ``optigrip.reporting``."""
from __future__ import annotations

import ast
import subprocess
import sys

from optigrip.models import registry
from tests.conftest import ROOT


def test_declared_plot_hooks_resolve_and_draw():
    hooks = {name: registry.plot_hook(next(iter(fam.kinds))) for name, fam in registry.families().items()}
    for name, fam in registry.families().items():
        if fam.plot is None:
            assert hooks[name] is None
        else:
            assert callable(hooks[name].draw), name
    assert {"prehension", "semiclosure", "force_closure"} <= {n for n, h in hooks.items() if h is not None}


def test_hook_modules_are_light_and_point_down():
    mods = [fam.plot for fam in registry.families().values() if fam.plot]
    code = ("import sys\n" + "".join(f"import {m}\n" for m in mods) +
            "bad = [m for m in sys.modules if m.startswith(('matplotlib', 'optigrip.reporting'))]\n"
            "print(bad)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_no_formulations_module_imports_reporting():
    offenders = []
    for path in (ROOT / "formulations").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            offenders += [f"{path.relative_to(ROOT)}: {n}" for n in names if "reporting" in n.split(".")]
    assert not offenders, offenders


def test_no_private_name_is_imported_across_modules():
    """Issue 10.5: a module uses another's public names only (an underscore name is its own business)."""
    offenders = []
    for folder in ("formulations", "models", "reporting", "optigrip"):
        for path in (ROOT / folder).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("optigrip"):
                    offenders += [f"{path.relative_to(ROOT)}: {node.module}.{a.name}" for a in node.names
                                  if a.name.startswith("_") and not a.name.startswith("__")]
    assert not offenders, offenders


def test_light_family_packages_leave_the_solvers_unloaded():
    """Listing the families imports each family's package and declarations, never its solver."""
    code = ("import sys, optigrip\noptigrip.families()\n"
            "print(sorted(m for m in sys.modules if m.endswith('.solver') or m in ('casadi', 'scipy.spatial', "
            "'highspy')))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_reporting_names_no_kind():
    """The grip panel is drawn without knowing kinds: no problem kind appears in reporting's plot code."""
    text = "\n".join(p.read_text(encoding="utf-8") for p in (ROOT / "reporting" / "plots").glob("*.py"))
    for kind in registry.kinds():
        assert f'"{kind}"' not in text, kind


def test_a_new_family_brings_its_extras_and_plot_hook_and_nothing_else_changes(monkeypatch,
                                                                                      isolated_registry):
    """A family added from outside (its package = modules here): typed extras in the JSON and the text
    report's ranking, its plot hook drawing on the common grip panel — no edit of reporting/ or models/."""
    import io
    import sys
    import types
    from dataclasses import dataclass
    from typing import Literal

    import numpy as np
    from rich.console import Console

    from optigrip.models.result import Check, Extras, Finger, Objective, Result, SolverInfo
    from optigrip.models.spec import BaseProblemSpec, ObjectSpec, parse_problem, require_object
    from optigrip.pipeline import solve_problem
    from optigrip.reporting import plot, text
    from tests.conftest import TRIANGLE

    class WidthSpec(BaseProblemSpec):
        problem: Literal["toy-width"]
        object: ObjectSpec | None = None

    @dataclass(frozen=True)
    class Row(Extras):
        rank: int
        edges: tuple[int, ...]
        value: float

    @dataclass(frozen=True)
    class WidthExtras(Extras):
        width: float
        ranking: tuple[Row, ...]

    def solve(problem, settings):
        v = np.asarray(problem.polygon.vertices, float)
        width = float(np.ptp(v[:, 0]))
        fingers = tuple(Finger(e, None, 0.5, tuple(problem.polygon.point(e, 0.5)), (0.0, 1.0), 0.0, 1.0)
                        for e in (0, 1))
        return Result(problem.name, problem.kind, "optimal", Objective("width", "max", width), fingers,
                      Check("ptp", width, True), SolverInfo("none", "closed form", 0, 0.0),
                      WidthExtras(width, (Row(1, (0, 1), width), Row(2, (1, 2), 0.5 * width))))

    drawn = []

    def draw(ax, problem, result, panel):
        drawn.append(result.extras.width)
        panel.label("toy", problem.center, "black", 8, (1, 1), gid="toy-label")
        panel.notes.append(f"toy width {panel.fmt(result.extras.width)}")

    solver, hook = types.ModuleType("toy_width_solver"), types.ModuleType("toy_width_plot")
    solver.solve, solver.nlps, hook.draw = solve, (lambda problem: []), draw
    monkeypatch.setitem(sys.modules, "toy_width_solver", solver)
    monkeypatch.setitem(sys.modules, "toy_width_plot", hook)
    registry.register(registry.Family(name="toy_width", kinds={"toy-width": WidthSpec},
                                      objectives={("toy-width", None): ("width", "max")}, module="toy_width_solver",
                                      validate=lambda spec, data, geometry: require_object(spec, geometry),
                                      extras=(WidthExtras, Row), plot="toy_width_plot"))
    problem = parse_problem({"problem": "toy-width", "object": {"vertices": TRIANGLE}}, "toy.yaml")
    result = solve_problem(problem)
    doc = result.to_dict()
    assert doc["width"] == result.objective.value and doc["ranking"][1] == {"rank": 2, "edges": [1, 2],
                                                                           "value": 0.5 * result.objective.value}
    console = Console(file=io.StringIO(), width=100, color_system=None)
    console.print(text.ranking_table(result))
    assert "best grips" in console.file.getvalue()
    fig = plot.figure_for(problem, result)
    assert drawn == [result.extras.width] and not plot.has_hull(result) and not plot.has_curve(result)
    notes = [t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == "notes"]
    assert any("toy width" in n for n in notes)
