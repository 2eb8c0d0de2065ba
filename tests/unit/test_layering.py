"""The ground floor stays down: every project module's imports (module-level, inside functions, and
``importlib.import_module`` of a literal name) point down the layer order below, never up, never in a
circle; and a source checkout maps only the four sub-packages into ``optigrip``.

Read from the source with :mod:`ast` (nothing is imported), so the rule covers lazy imports too.
"""
from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

from tests.conftest import ROOT

#: The folders that are sub-packages of ``optigrip`` (setup.py's MAPPED), plus the package itself.
FOLDERS = ("models", "formulations", "reporting", "problems", "optigrip")
#: Layers from the ground up: (name, module prefixes). A module belongs to the layer of its longest
#: matching prefix and may import its own layer or any below it.
LAYERS = (
    ("spec/models", ("optigrip.models",)),
    ("formulations: shared core", ("optigrip.formulations", "optigrip.formulations.settings",
                                   "optigrip.formulations.epigraph", "optigrip.formulations.plugins",
                                   "optigrip.formulations.scipy_backend", "optigrip.formulations.native",
                                   "optigrip.formulations.agreement", "optigrip.formulations.bisection",
                                   "optigrip.formulations.lazy", "optigrip.formulations.progress",
                                   "optigrip.formulations.edges",
                                   "optigrip.formulations.tetrahedron")),
    ("backend", ("optigrip.formulations.backend",)),
    ("formulations: families", ("optigrip.formulations.force_closure", "optigrip.formulations.friction",
                                "optigrip.formulations.forces", "optigrip.formulations.robust",
                                "optigrip.formulations.contact_regions",
                                "optigrip.formulations.prehension", "optigrip.formulations.semiclosure",
                                "optigrip.formulations.form_closure")),
    ("result: the solve pipeline", ("optigrip.pipeline", "optigrip.flags")),
    ("reporting", ("optigrip.reporting",)),
    ("optigrip: API, CLI, runners", ("optigrip.api", "optigrip.backends", "optigrip.references", "optigrip.parser",
                                     "optigrip.cli", "optigrip.__main__", "optigrip.batch", "optigrip.executors",
                                     "optigrip.compare",
                                     "optigrip.runner", "optigrip.outputs",
                                     "optigrip.problems")),  # the demos, and the script solving one to draw it
)
#: The root package (its ``__version__``, the lazy public names) is the namespace every layer lives in.
ROOT_PACKAGE = "optigrip"
#: Upward imports still allowed; each must still exist, so an allowance no longer needed fails here and is
#: deleted (the report's import of the comparison went with reporting/comparison.py).
KNOWN_UPWARD: set[tuple[str, str]] = set()


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts if parts[0] == "optigrip" else ["optigrip", *parts])


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for folder in FOLDERS for p in sorted((ROOT / folder).rglob("*.py"))}


def _imports(name: str, source: str, is_package: bool, known: set[str]) -> set[str]:
    """Project modules ``name`` imports: ``from pkg import sub`` counts as ``pkg.sub`` when that is a module."""
    package = name if is_package else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, *([node.module] if node.module else [])])
            for a in node.names:
                out.add(f"{base}.{a.name}" if f"{base}.{a.name}" in known else base)
        elif (isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "import_module" and node.args
              and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
            out.add(node.args[0].value)
    return {m for m in out if m == ROOT_PACKAGE or m.startswith(ROOT_PACKAGE + ".")} - {name}


def _layer(name: str) -> int:
    best = max(((len(p), i) for i, (_, prefixes) in enumerate(LAYERS) for p in prefixes
                if name == p or name.startswith(p + ".")), default=None)
    assert best is not None, f"{name} is in no layer: add it to LAYERS"
    return best[1]


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    mods = _modules()
    return {name: _imports(name, path.read_text(encoding="utf-8"), path.name == "__init__.py", set(mods))
            for name, path in mods.items()}


def test_every_module_has_a_layer_and_imports_point_down(graph):
    upward = set()
    for name, targets in graph.items():
        if name == ROOT_PACKAGE:
            continue
        for t in targets - {ROOT_PACKAGE}:
            if _layer(t) > _layer(name):
                upward.add((name, t))
    unexpected = sorted(upward - KNOWN_UPWARD)
    assert not unexpected, "\n".join(f"{a} ({LAYERS[_layer(a)][0]}) imports {b} ({LAYERS[_layer(b)][0]})"
                                     for a, b in unexpected)
    assert KNOWN_UPWARD <= upward, f"no longer needed, delete from KNOWN_UPWARD: {KNOWN_UPWARD - upward}"


def test_no_import_circle(graph):
    """Tarjan-free: a depth-first search reporting the first back edge's cycle (edges of KNOWN_UPWARD
    left out, as above)."""
    edges = {a: {b for b in bs if b in graph and (a, b) not in KNOWN_UPWARD} for a, bs in graph.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state:
            cycle = visit(node)
            assert cycle is None, " -> ".join(cycle)


def test_the_root_package_imports_nothing_of_the_project_eagerly(graph):
    assert graph[ROOT_PACKAGE] == set()


def test_the_registry_imports_nothing_of_formulations(graph):
    assert not {m for m in graph["optigrip.models.registry"] if m.startswith("optigrip.formulations")}


def test_the_layer_rule_sees_an_upward_import():
    """The scanner itself: a models module importing the pipeline is caught."""
    source = "import numpy\nfrom . import spec\n\ndef f():\n    from optigrip.pipeline import solve_problem\n"
    found = _imports("optigrip.models.probe", source, False, set(_modules()))
    assert found == {"optigrip.models.spec", "optigrip.pipeline"}
    assert _layer("optigrip.pipeline") > _layer("optigrip.models.probe")


@pytest.mark.parametrize("name", ["optigrip.tests", "optigrip.optigrip", "optigrip.benchmarks", "optigrip.solve"])
def test_only_the_mapped_folders_import_under_optigrip(name):
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module(name)


@pytest.mark.parametrize("sub", ["models", "formulations", "reporting", "problems"])
def test_the_mapped_folders_import_from_this_checkout(sub):
    module = importlib.import_module(f"optigrip.{sub}")
    assert Path(module.__file__).resolve() == (ROOT / sub / "__init__.py").resolve()
