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


def test_reporting_names_no_kind():
    """The grip panel is drawn without knowing kinds: no problem kind appears in reporting's plot code."""
    text = "\n".join(p.read_text(encoding="utf-8") for p in (ROOT / "reporting" / "plots").glob("*.py"))
    for kind in registry.kinds():
        assert f'"{kind}"' not in text, kind
