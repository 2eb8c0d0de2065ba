"""Problem factories and helpers shared across the tests (every tier: importing this loads no CasADi).

Tiers: ``unit/`` (no CasADi), ``core/`` (the shared pipeline), one folder per family, ``cli/``, ``reporting/``.
"""
from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from optigrip.models.spec import load_problem, parse_problem  # noqa: E402
from optigrip.pipeline import Settings, solve_problem  # noqa: E402

PROBLEMS_DIR = ROOT / "problems"

L_PLATE = [[0, 0], [4, 0], [4, 1.2], [1.5, 1.2], [1.5, 3], [0, 3]]
HEXAGON = [[np.cos(a) * 2, np.sin(a) * 1.5] for a in np.linspace(0, 2 * np.pi, 7)[:-1] + 0.2]
TRIANGLE = [[0, 0], [3, 0], [1, 2]]
#: Settings of a test solve: no progress reports.
QUIET = Settings(progress=False)


def make_problem(kind: str, vertices=None, source: str = "test.yaml", **keys):
    """A validated :class:`~models.spec.Problem` from keyword arguments (YAML keys)."""
    data = {"problem": kind, **keys}
    if vertices is not None:
        data["object"] = {"vertices": [list(map(float, v)) for v in vertices], **data.get("object", {})}
    return parse_problem(data, source)


def solved(kind: str, vertices=None, settings: Settings | None = None, **keys):
    """The result of the problem :func:`make_problem` builds (``settings``: default :data:`QUIET`)."""
    return solve_problem(make_problem(kind, vertices, **keys), settings or QUIET)


def solve_file(name: str, solver: str | None = None, **settings):
    """A bundled problem (``problems/<name>``) and its result, by its own solver block (``solver``: another
    plugin by name; ``settings``: further :class:`Settings` fields)."""
    problem = load_problem(PROBLEMS_DIR / name)
    return problem, solve_problem(problem, Settings.for_problem(problem, solver, **settings))


def run_cli(*args, cwd=None, timeout: float = 120) -> subprocess.CompletedProcess:
    """``solve.py`` with ``args`` in a subprocess, its output captured as text."""
    return subprocess.run([sys.executable, str(ROOT / "solve.py"), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


def write_yaml(tmp_path: Path, text: str, name: str = "bad.yaml") -> Path:
    """``text`` (dedented) as the file ``tmp_path / name``."""
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.fixture
def isolated_registry():
    """The family registry, for a test that registers families of its own: undone afterwards."""
    from optigrip.models import registry

    with registry.isolated():
        yield registry


def regular_polygon(n: int, radius: float = 1.0, phase: float = 0.1, center=(0.0, 0.0)):
    a = phase + 2 * np.pi * np.arange(n) / n
    return np.c_[center[0] + radius * np.cos(a), center[1] + radius * np.sin(a)]


def random_convex_polygon(rng: np.random.Generator, n: int, scale: float = 1.0):
    """A random convex n-gon: sorted random angles on a jittered ellipse, counter-clockwise."""
    while True:
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        if np.diff(np.r_[ang, ang[0] + 2 * np.pi]).max() < 0.9 * np.pi and np.diff(ang).min() > 0.05:
            break
    r = scale * (1 + 0.15 * rng.uniform(-1, 1))
    ax, ay = r * rng.uniform(0.6, 1.4), r * rng.uniform(0.6, 1.4)
    return np.c_[ax * np.cos(ang), ay * np.sin(ang)]


def solver_params(names=("ipopt", "sqpmethod")):
    """pytest params over NLP plugins, skipped where a plugin does not load."""
    from optigrip.formulations.backend import available_solvers

    have = set(available_solvers())
    return [pytest.param(n, marks=pytest.mark.skipif(n not in have, reason=f"{n} not available")) for n in names]
