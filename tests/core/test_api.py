"""The public API as a library user meets it: one namespace, problems from files, text, dicts, shapely
polygons and numpy arrays, typed results, the registry, and a toy family added from outside."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml

import optigrip
from tests.conftest import PROBLEMS_DIR, ROOT, TRIANGLE


def test_namespace_lists_the_api_and_imports_no_solver_stack():
    assert optigrip.__version__ and set(optigrip.__all__) >= {"load", "loads", "from_dict", "from_polygon", "solve",
                                                             "Result", "InputError", "available_solvers"}
    code = ("import sys, optigrip; heavy = [m for m in ('casadi', 'cvxpy', 'scipy', 'matplotlib') if m in sys.modules];"
            " print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_the_same_problem_from_every_source_gives_the_same_answer(tmp_path):
    import shapely.geometry

    data = {"name": "tri", "problem": "prehension", "friction": 0.5, "object": {"vertices": TRIANGLE}}
    path = tmp_path / "tri.yaml"
    path.write_text(yaml.safe_dump(data))
    problems = [optigrip.load(path), optigrip.loads(yaml.safe_dump(data)), optigrip.loads(json.dumps(data)),
                optigrip.from_dict(data),
                optigrip.from_polygon(shapely.geometry.Polygon(TRIANGLE), "prehension", friction=0.5),
                optigrip.from_polygon(np.array(TRIANGLE, dtype=float), "prehension", friction=0.5)]
    values = []
    for p in problems:
        r = optigrip.solve(p)
        assert isinstance(r, optigrip.Result) and r.status == "optimal" and r.check.agrees
        values.append(r.objective.value)
    # W/μ = 2 is the prehension bound (docs/theory.md §2) and this triangle attains it
    assert values == pytest.approx([1.0 / 0.5] * len(values), rel=1e-7)


def test_bad_input_is_an_input_error_naming_the_key():
    with pytest.raises(optigrip.InputError) as err:
        optigrip.from_dict({"problem": "prehension", "object": {"vertices": TRIANGLE}, "friction": -1})
    assert err.value.key == "friction"
    with pytest.raises(optigrip.InputError):
        optigrip.loads("problem: [unclosed")


def test_settings_reach_the_solver_and_progress_is_a_callback():
    calls = []
    r = optigrip.solve(PROBLEMS_DIR / "force-closure-l-plate.yaml", solver="sqpmethod", top=2,
                       progress=lambda done, total, label: calls.append((done, total)))
    assert r.solver.name == "sqpmethod" and r.check.agrees
    assert calls and all(0 <= d <= t for d, t in calls)
    assert "ipopt" in optigrip.available_solvers() and "slsqp" in optigrip.available_solvers()
    with pytest.raises(optigrip.InputError):
        optigrip.solve(PROBLEMS_DIR / "force-closure-l-plate.yaml", solver="no-such-solver")


def test_schema_covers_every_kind_and_accepts_every_bundled_file():
    from jsonschema import Draft202012Validator

    schema = optigrip.schema()
    assert set(schema["discriminator"]["mapping"]) == set(optigrip.problem_kinds())
    validator = Draft202012Validator(schema)
    for path in sorted(PROBLEMS_DIR.glob("*.yaml")):
        doc = yaml.safe_load(path.read_text())
        if isinstance(doc.get("object"), dict) and "file" in doc["object"]:
            continue  # an outline read from a drawing: the schema checks the keys, the reader the file
        errors = [e.message for e in validator.iter_errors(doc)]
        assert not errors, (path.name, errors[:3])
    assert list(validator.iter_errors({"problem": "prehension", "friction": "much"}))
